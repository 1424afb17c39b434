/* Test kernels for fluorescence.h: the re-radiation density, the light-side batch and the
 * crosstalk matrix, on the device with the tables the host built. All statistics are done
 * by the host test (tests/fluorescence_kernel_test.cpp). */
#include "rng.h"
#include "fluorescence.h"

/* out[i] = F(lx[i] → lo[i]) of material `mat`. */
kernel void fluorescence_eval(int n, global const float* table, global const DeviceMaterial* materials, int mat,
                              global const float* lx, global const float* lo, global float* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  out[i] = fluorescence_density(table, materials + mat, lx[i], lo[i]);
}

/* count light-side batches, batch i from u = rng_uniform(key(seed, i, 0), 0), and the
 * crosstalk of each to the camera batch camera[i·N .. i·N + N−1]:
 * lambda/pdf [i·N + j], X [(i·N + a)·N + b]. */
kernel void light_side_batches(uint seed, int count, global const float* table, global const DeviceMaterial* materials,
                               int mat, global const float* camera, global float* lambda, global float* pdf,
                               global float* X) {
  const int i = get_global_id(0);
  if (i >= count) return;
  global const DeviceMaterial* m = materials + mat;
  float lx[STOKES_NWL], px[STOKES_NWL], cam[STOKES_NWL], x[STOKES_NWL][STOKES_NWL];
  excitation_sample_batch(table, m, rng_uniform(rng_key(seed, (uint)i, 0u), 0u), lx, px);
  for (int a = 0; a < STOKES_NWL; ++a) cam[a] = camera[i * STOKES_NWL + a];
  crosstalk_matrix(table, m, cam, lx, px, x);
  for (int a = 0; a < STOKES_NWL; ++a) {
    lambda[i * STOKES_NWL + a] = lx[a];
    pdf[i * STOKES_NWL + a] = px[a];
    for (int b = 0; b < STOKES_NWL; ++b) X[((size_t)i * STOKES_NWL + a) * STOKES_NWL + b] = x[a][b];
  }
}

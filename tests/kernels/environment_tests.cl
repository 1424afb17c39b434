/* Test kernels for the image environment (kernels/environment.h through lights.h): light
 * samples drawn by the real light_sample from tables built by the host
 * (build_scene_tables), with the pdf the miss branch of sort.h would give the same
 * direction (light_environment_le). Binning and statistics: tests/environment_image_test.cpp. */
#include "rng.h"
#include "sampling.h"
#include "lights.h"

/* Per sample 8 floats: ok, pdf, wi.xyz, the texel, the lookup's pdf, Le at lane 0. */
kernel void environment_light_samples(global const DeviceLight* lights, uint count, global const float* spectra,
                                      int env, uint seed, int n, global float* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  float lambda[STOKES_NWL];
  for (int k = 0; k < STOKES_NWL; ++k) lambda[k] = 400.0f + 40.0f * k;
  const uint key = rng_key(seed, (uint)i, 0u);
  const float u0 = rng_uniform(key, 0u), u1 = rng_uniform(key, 1u), u2 = rng_uniform(key, 2u);
  global float* o = out + 8 * (size_t)i;
  for (int q = 0; q < 8; ++q) o[q] = 0.0f;
  LightSample ls;
  const int ok = light_sample(lights, count, spectra, 0, 0, (float3)(0.0f), lambda, u0, u1, u2, &ls, 0, 0, 0, 0);
  o[0] = (float)ok;
  if (!ok) return;
  o[1] = ls.pdf;
  o[2] = ls.wi.x;
  o[3] = ls.wi.y;
  o[4] = ls.wi.z;
  o[5] = (float)ls.texel;
  float pdf, dolp;
  float3 evec;
  const floatN le = light_environment_le(lights + env, spectra, ls.wi, vloadN(0, lambda), &pdf, &dolp, &evec);
  o[6] = pdf;
  float l[STOKES_NWL];
  vstoreN(le, 0, l);
  o[7] = l[0] - ls.Le.v[0]; /* the miss branch sees what the light sample carries */
}

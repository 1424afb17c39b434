/* Fluorescent re-radiation in the kernels (DESIGN.md, "Fluorescence"; the host side and
 * the units are in host/spectra/reradiation.h).
 *
 * A fluorescent material re-radiates light arriving at λ' into λ > λ' with the density
 *
 *   F(λ' → λ) = D_F(λ', λ) / Δλ   per nm of emission,
 *
 * D_F the fluorescent part of its Donaldson matrix (diagonal and anti-Stokes entries 0),
 * interpolated bilinearly on its grid (step Δλ), and exactly 0 unless λ > λ' and both lie
 * on the grids — the same function as ReradiationMatrix::fluorescence on the host. Both
 * lobes are Lambertian, so the reflected radiance at λ is
 *
 *   L_o(λ) = ∫ cosθ/π [ r(λ) L_i(λ, ω) + ∫ F(λ' → λ) L_i(λ', ω) dλ' ] dω.
 *
 * Light-side wavelengths. The λ' integral is estimated with a batch of N new wavelengths,
 * stratified with one offset u and importance-sampled from the material's excitation
 * density (host/render/fluorescence_tables.cpp designs it: where the material re-emits what
 * the sensor sees, weighted by the scene's light spectra, plus a defensive part wherever the
 * material re-emits at all). The kernels sample it through its inverse CDF tabulated at
 * M + 1 uniform points, Q_0 < Q_1 < … < Q_M, interpolated linearly — O(1) per wavelength,
 * no search — which defines the density actually sampled exactly:
 *
 *   λ'(u) = Q_m + t (Q_{m+1} − Q_m),  m = ⌊u M⌋, t = u M − m
 *   p_x(λ'(u)) = 1 / (M (Q_{m+1} − Q_m))           (constant on each u cell)
 *
 * and λ'_j = λ'((j + u)/N). It is positive on all of [Q_0, Q_M], which covers every
 * wavelength the designed density covers, and E[Σ_j g(λ'_j) / (N p_x(λ'_j))] = ∫ g dλ'
 * for any g that is 0 where p_x is (the stratified estimator of wavelength.h). The crosstalk between a camera-side lane i and a
 * light-side lane j is then
 *
 *   X_ij = F(λ'_j → λ_i) / (N p_x(λ'_j)),
 *
 * and light L_j found later along the light side reaches lane i as Σ_j X_ij L_j. The mean
 * converges to the continuous-wavelength integral, not to a quadrature on the batch's
 * spacing: the λ'_j are fresh random wavelengths, independent of the λ_i. */
#ifndef STOKES_FLUORESCENCE_H
#define STOKES_FLUORESCENCE_H

#include "shared/scene_layout.h"

#include "config.h"
#include "lanes.h"

/* The material's block in the fluorescence table (shared/scene_layout.h, DeviceMaterial):
 *   [0] ex_lo  [1] em_lo  [2] step (nm)  [3] M
 *   [4 … 4 + M]  the inverse CDF Q_0 … Q_M of the light-side density (nm)
 *   then the fluorescent part of the matrix, [emission][excitation] */
#define FLUO_HEADER 4
inline global const float* fluorescence_matrix(global const float* block) {
  return block + FLUO_HEADER + (int)block[3] + 1;
}

/* Where λ falls on a uniform grid of n points from lo, step apart: cell k in [0, n − 2] and
 * fraction t; 0 when outside the grid (then t is meaningless). */
inline int grid_locate(float lambda, float lo, float step, int n, int* k, float* t) {
  const float f = (lambda - lo) / step;
  if (!(f >= 0.0f && f <= (float)(n - 1))) return 0;
  *k = min((int)f, n - 2);
  *t = f - (float)*k;
  return 1;
}

/* F(λx → λo) per nm of emission (for tests and single evaluations; crosstalk_matrix does
 * the same for a whole batch). */
inline float fluorescence_density(global const float* table, global const DeviceMaterial* m, float lx, float lo) {
  if (!(lo > lx)) return 0.0f;
  global const float* block = table + m->fluo_offset;
  const int nx = m->fluo_excitation_count, no = m->fluo_emission_count;
  int i, o;
  float ti, to;
  if (!grid_locate(lx, block[0], block[2], nx, &i, &ti) || !grid_locate(lo, block[1], block[2], no, &o, &to))
    return 0.0f;
  global const float* r = fluorescence_matrix(block) + (size_t)o * nx + i;
  const float v = (1.0f - to) * ((1.0f - ti) * r[0] + ti * r[1]) + to * ((1.0f - ti) * r[nx] + ti * r[nx + 1]);
  return v / block[2];
}

/* The light-side batch: N stratified wavelengths from the material's inverse CDF and the
 * densities p_x (per nm) they were drawn with. */
inline void excitation_sample_batch(global const float* table, global const DeviceMaterial* m, float u, float* lambda,
                                    float* pdf) {
  global const float* block = table + m->fluo_offset;
  const int M = (int)block[3];
  global const float* Q = block + FLUO_HEADER;
  for (int j = 0; j < STOKES_NWL; ++j) {
    const float x = fmin(((float)j + u) * ((float)M / STOKES_NWL), (float)M);
    const int c = min((int)x, M - 1);
    const float q0 = Q[c], q1 = Q[c + 1];
    lambda[j] = mix(q0, q1, x - (float)c);
    pdf[j] = 1.0f / ((float)M * (q1 - q0));
  }
}

/* Where a light-side batch falls on the excitation grid (grid_locate): cell x[j] and
 * fraction t[j], in[j] 0 for a wavelength off the grid (then x[j] = 0, t[j] = 0). They
 * depend on the batch alone, so they are found once for all the rows of its crosstalk
 * (crosstalk_row). (Filled through a pointer: a struct return leaves
 * llvm.experimental.noalias.scope.decl behind, which Oclgrind cannot run.) */
typedef struct {
  int x[STOKES_NWL];
  float t[STOKES_NWL];
  int in[STOKES_NWL];
} ExcitationCells;

inline void excitation_locate(global const float* table, global const DeviceMaterial* m, const float* lx,
                              ExcitationCells* cells) {
  global const float* block = table + m->fluo_offset;
  const int nx = m->fluo_excitation_count;
  for (int j = 0; j < STOKES_NWL; ++j) {
    int x;
    float t;
    const int in = grid_locate(lx[j], block[0], block[2], nx, &x, &t);
    cells->in[j] = in;
    cells->x[j] = in ? x : 0;
    cells->t[j] = in ? t : 0.0f;
  }
}

/* D's bilinear blend at every lane of a batch: row Do of the matrix (an emission cell),
 * lane j's excitation cell x[j] at fraction t[j], then the next emission row at fraction
 * to, mix(mix(D_o,x, D_o,x+1, t), mix(D_o+1,x, D_o+1,x+1, t), to). Every lane reads its
 * cell (cell 0 for a lane off the grid: in the table either way) and the callers select
 * the lanes that count, so the arithmetic runs as vectors. */
inline floatN cell_blendN(global const float* Do, int nx, const int* x, const float* t, float to) {
  float d00[STOKES_NWL], d01[STOKES_NWL], d10[STOKES_NWL], d11[STOKES_NWL];
  for (int j = 0; j < STOKES_NWL; ++j) {
    global const float* r = Do + x[j];
    d00[j] = r[0];
    d01[j] = r[1];
    d10[j] = r[nx];
    d11[j] = r[nx + 1];
  }
  const floatN tx = vloadN(0, t);
  return mix(mix(vloadN(0, d00), vloadN(0, d01), tx), mix(vloadN(0, d10), vloadN(0, d11), tx), (floatN)(to));
}

/* out_j = F(lx_j → lambda) · w_j for one camera wavelength and a light-side batch whose
 * excitation cells are `cells` (excitation_locate of lx; the lanes whose λ'_j lies outside
 * the excitation grid give 0). */
inline void crosstalk_row(global const float* table, global const DeviceMaterial* m, float lambda, const float* lx,
                          const ExcitationCells* cells, const float* w, float* out) {
  global const float* block = table + m->fluo_offset;
  const int nx = m->fluo_excitation_count, no = m->fluo_emission_count;
  global const float* D = fluorescence_matrix(block);
  int o;
  float to;
  if (!grid_locate(lambda, block[1], block[2], no, &o, &to)) {
    for (int j = 0; j < STOKES_NWL; ++j) out[j] = 0.0f;
    return;
  }
  const float inv_step = 1.0f / block[2];
  const floatN v = cell_blendN(D + (size_t)o * nx, nx, cells->x, cells->t, to) * inv_step * vloadN(0, w);
  const intN on = ((floatN)(lambda) > vloadN(0, lx)) & (vloadN(0, cells->in) != 0);
  vstoreN(select((floatN)(0.0f), v, on), 0, out);
}

/* X_ij of the header comment, row i (camera lane) by column j (light-side lane). The grid
 * positions of every wavelength are found once, then each entry is four reads. */
inline void crosstalk_matrix(global const float* table, global const DeviceMaterial* m, const float* lambda,
                             const float* lx, const float* px, float X[STOKES_NWL][STOKES_NWL]) {
  global const float* block = table + m->fluo_offset;
  const int nx = m->fluo_excitation_count, no = m->fluo_emission_count;
  global const float* D = fluorescence_matrix(block);
  const float inv_step = 1.0f / block[2];
  int xi[STOKES_NWL], oi[STOKES_NWL];
  float xt[STOKES_NWL], ot[STOKES_NWL], w[STOKES_NWL];
  for (int j = 0; j < STOKES_NWL; ++j) {
    const int in = grid_locate(lx[j], block[0], block[2], nx, &xi[j], &xt[j]);
    w[j] = in ? inv_step / (STOKES_NWL * px[j]) : 0.0f;
    if (!in) { /* cell 0, fraction 0: read below (weight 0) like any lane */
      xi[j] = 0;
      xt[j] = 0.0f;
    }
  }
  for (int i = 0; i < STOKES_NWL; ++i) {
    const int in = grid_locate(lambda[i], block[1], block[2], no, &oi[i], &ot[i]);
    if (!in) oi[i] = -1;
  }
  for (int i = 0; i < STOKES_NWL; ++i) {
    if (oi[i] < 0) { /* off the emission grid: the row is 0 */
      for (int j = 0; j < STOKES_NWL; ++j) X[i][j] = 0.0f;
      continue;
    }
    const floatN v = cell_blendN(D + (size_t)oi[i] * nx, nx, xi, xt, ot[i]) * vloadN(0, w);
    vstoreN(select((floatN)(0.0f), v, (floatN)(lambda[i]) > vloadN(0, lx)), 0, X[i]);
  }
}

#endif

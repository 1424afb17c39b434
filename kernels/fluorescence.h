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
 * density p_x (host/render/scene_tables.cpp builds it: where the material re-emits what the
 * sensor sees, weighted by the scene's light spectra, plus a defensive part wherever the
 * material re-emits at all). p_x is constant on the 1 nm cells of the spectrum table; the
 * table row `fluo_cdf` holds its CDF at the 531 cell edges 300 … 830 nm, so
 *
 *   λ'_j = P⁻¹((j + u)/N),   p_x(λ'_j) = cdf[k + 1] − cdf[k]  (cell k holds λ'_j),
 *
 * and E[Σ_j g(λ'_j) / (N p_x(λ'_j))] = ∫ g dλ' for any g that is 0 where p_x is (the
 * stratified estimator of wavelength.h). The crosstalk between a camera-side lane i and a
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

#ifndef STOKES_NWL
#define STOKES_NWL 8
#endif

/* F(λx → λo) per nm of emission. */
inline float fluorescence_density(global const float* table, const DeviceMaterial* m, float lx, float lo) {
  if (!(lo > lx)) return 0.0f;
  global const float* block = table + m->fluo_offset;
  const float ex_lo = block[0], em_lo = block[1], step = block[2];
  const int nx = m->fluo_excitation_count, no = m->fluo_emission_count;
  const float fi = (lx - ex_lo) / step, fo = (lo - em_lo) / step;
  if (!(fi >= 0.0f && fi <= (float)(nx - 1) && fo >= 0.0f && fo <= (float)(no - 1))) return 0.0f;
  const int i = min((int)fi, nx - 2), o = min((int)fo, no - 2);
  const float ti = fi - (float)i, to = fo - (float)o;
  global const float* r = block + 3 + (size_t)o * nx + i;
  const float v = (1.0f - to) * ((1.0f - ti) * r[0] + ti * r[1]) + to * ((1.0f - ti) * r[nx] + ti * r[nx + 1]);
  return v / step;
}

/* The light-side batch: N stratified wavelengths from the material's excitation CDF and
 * their densities p_x (per nm). */
inline void excitation_sample_batch(global const float* spectra, const DeviceMaterial* m, float u, float* lambda,
                                    float* pdf) {
  global const float* cdf = spectra + (size_t)m->fluo_cdf * SPECTRUM_SAMPLES;
  for (int j = 0; j < STOKES_NWL; ++j) {
    const float uj = fmin(((float)j + u) * (1.0f / STOKES_NWL), 0x1.fffffep-1f);
    /* the first cell k whose upper edge lies above uj: cdf[k] <= uj < cdf[k + 1], so the
     * cell has positive probability */
    int lo = 0, hi = SPECTRUM_SAMPLES - 2;
    while (lo < hi) {
      const int mid = (lo + hi) >> 1;
      if (cdf[mid + 1] > uj) hi = mid;
      else lo = mid + 1;
    }
    const float c0 = cdf[lo], p = cdf[lo + 1] - c0;
    const float t = clamp((uj - c0) / p, 0.0f, 1.0f);
    lambda[j] = SPECTRUM_LAMBDA_MIN + (float)lo + t;
    pdf[j] = p;
  }
}

/* X_ij of the header comment, row i (camera lane) by column j (light-side lane). */
inline void crosstalk_matrix(global const float* table, const DeviceMaterial* m, const float* lambda,
                             const float* lx, const float* px, float X[STOKES_NWL][STOKES_NWL]) {
  for (int j = 0; j < STOKES_NWL; ++j) {
    const float w = 1.0f / (STOKES_NWL * px[j]);
    for (int i = 0; i < STOKES_NWL; ++i) X[i][j] = fluorescence_density(table, m, lx[j], lambda[i]) * w;
  }
}

#endif

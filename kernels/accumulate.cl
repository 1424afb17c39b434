/* Wavefront stage 6, accumulate: adds the radiance of every path of a pass to its pixel.
 * A pass holds at most one sample per pixel, so no two work-items touch one pixel and
 * the sum is the same whatever the work-group size or queue order.
 *
 * The batch estimator of ∫ g(λ) dλ is Σ_k g(λ_k) / (N p(λ_k)) (stratified importance
 * sampling, wavelength.h). Band b of width Δ receives the band average (1/Δ)∫_b L dλ;
 * XYZ receives ∫ L x̄ dλ / ∫ ȳ dλ (a constant spectral radiance 1 has Y = 1).
 * With Stokes output every pixel holds STOKES_ROWS components (S0..S3) of both.
 *
 * A fluorescent path's radiance is on its light side; its camera-side radiance is formed
 * here, once per path (shared/path_state.h): R_c,i + a_c,i Σ_j C_ij L_j at the camera's
 * wavelengths λ_i (N² work). */
#include "path_args.h"
#include "spectrum_table.h"
#include "wavelength.h"

#ifndef STOKES_NWL
#define STOKES_NWL 8
#endif
#ifndef STOKES_FLUORESCENCE
#define STOKES_FLUORESCENCE 0
#endif

kernel void accumulate_film(uint count, PATH_POOL_PARAMS, global const float* spectra, float band_start,
                            float band_step, int band_count, float inv_y_integral,
                            global float* film_bands, global float* film_xyz, FLUO_POOL_PARAMS) {
  const uint i = get_global_id(0);
  if (i >= count) return;
  const uint pixel = path_pixel[i];
#if STOKES_FLUORESCENCE
  const int fluorescent = (path_flags[i] & PATH_FLAG_FLUORESCENT) != 0;
  float light_side[STOKES_NWL]; /* Σ_j C_kj L_j */
  if (fluorescent)
    for (int k = 0; k < STOKES_NWL; ++k) {
      float s = 0.0f;
      for (int j = 0; j < STOKES_NWL; ++j) s += crosstalk[CROSSTALK(k, j, i)] * path_radiance[LANE(j, i)];
      light_side[k] = s;
    }
#endif
  for (int c = 0; c < STOKES_ROWS; ++c) {
    float X = 0.0f, Y = 0.0f, Z = 0.0f;
    for (int k = 0; k < STOKES_NWL; ++k) {
#if STOKES_FLUORESCENCE
      const float L = fluorescent ? fluo_radiance[COMP(c, k, i)] + fluo_column[COMP(c, k, i)] * light_side[k]
                                  : path_radiance[COMP(c, k, i)];
      const float lambda = fluorescent ? fluo_lambda[LANE(k, i)] : path_lambda[LANE(k, i)];
#else
      const float L = path_radiance[COMP(c, k, i)];
      const float lambda = path_lambda[LANE(k, i)];
#endif
      if (L == 0.0f || !isfinite(L)) continue;
      const float w = L / (STOKES_NWL * wavelength_pdf(lambda));
      const int b = (int)floor((lambda - band_start) / band_step);
      if (b >= 0 && b < band_count) film_bands[((size_t)pixel * STOKES_ROWS + c) * band_count + b] += w / band_step;
      X += w * spectrum_eval(spectra, SPECTRUM_CIE_X, lambda);
      Y += w * spectrum_eval(spectra, SPECTRUM_CIE_Y, lambda);
      Z += w * spectrum_eval(spectra, SPECTRUM_CIE_Z, lambda);
    }
    const size_t o = ((size_t)pixel * STOKES_ROWS + c) * 3;
    film_xyz[o + 0] += X * inv_y_integral;
    film_xyz[o + 1] += Y * inv_y_integral;
    film_xyz[o + 2] += Z * inv_y_integral;
  }
}

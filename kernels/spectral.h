/* Light and filter: the two spectral quantities of a path (DESIGN.md, "Light, filters
 * and the four path states"), kept as distinct types so they cannot be mixed up:
 *
 *   SpectralLight   light per wavelength of the batch: emitted or gathered radiance
 *                   (W·m⁻²·sr⁻¹·nm⁻¹), or a delta light's intensity/irradiance term
 *   SpectralFilter  what an interaction (or a whole path prefix: the throughput) does to
 *                   light passing through it, per wavelength
 *
 * A filter acts on light (filter_apply) and filters compose (filter_compose); light is
 * only ever added and scaled by scalars. These are the plain-state forms: the polarised
 * state replaces the light by Stokes vectors and the filter by Mueller rows, the
 * fluorescent state adds a crosstalk matrix between the wavelengths. */
#ifndef STOKES_SPECTRAL_H
#define STOKES_SPECTRAL_H

#include "config.h"

typedef struct {
  float v[STOKES_NWL];
} SpectralLight;

typedef struct {
  float v[STOKES_NWL];
} SpectralFilter;

inline SpectralFilter filter_identity(void) {
  SpectralFilter f;
  for (int k = 0; k < STOKES_NWL; ++k) f.v[k] = 1.0f;
  return f;
}

/* a ∘ b: light through b first, then through a */
inline SpectralFilter filter_compose(const SpectralFilter* a, const SpectralFilter* b) {
  SpectralFilter f;
  for (int k = 0; k < STOKES_NWL; ++k) f.v[k] = a->v[k] * b->v[k];
  return f;
}

inline SpectralLight filter_apply(const SpectralFilter* f, const SpectralLight* l) {
  SpectralLight r;
  for (int k = 0; k < STOKES_NWL; ++k) r.v[k] = f->v[k] * l->v[k];
  return r;
}

/* The largest per-wavelength transmission (Russian roulette's measure of a filter). */
inline float filter_max(const SpectralFilter* f) {
  float m = 0.0f;
  for (int k = 0; k < STOKES_NWL; ++k) m = fmax(m, f->v[k]);
  return m;
}

inline void filter_scale(SpectralFilter* f, float s) {
  for (int k = 0; k < STOKES_NWL; ++k) f->v[k] *= s;
}

inline void light_scale(SpectralLight* l, float s) {
  for (int k = 0; k < STOKES_NWL; ++k) l->v[k] *= s;
}

inline int light_is_black(const SpectralLight* l) {
  for (int k = 0; k < STOKES_NWL; ++k)
    if (l->v[k] > 0.0f) return 0;
  return 1;
}

/* Pool storage: entry k of path i at i * STOKES_NWL + k (LANE of path_args.h; `pool` is
 * not needed for that layout but kept in the signatures). */
inline SpectralFilter filter_load(global const float* buf, uint pool, int i) {
  SpectralFilter f;
  for (int k = 0; k < STOKES_NWL; ++k) f.v[k] = buf[(size_t)i * STOKES_NWL + k];
  return f;
}
inline void filter_store(global float* buf, uint pool, int i, const SpectralFilter* f) {
  for (int k = 0; k < STOKES_NWL; ++k) buf[(size_t)i * STOKES_NWL + k] = f->v[k];
}
inline void light_store(global float* buf, uint pool, int i, const SpectralLight* l) {
  for (int k = 0; k < STOKES_NWL; ++k) buf[(size_t)i * STOKES_NWL + k] = l->v[k];
}
inline void light_accumulate(global float* buf, uint pool, int i, const SpectralLight* l) {
  for (int k = 0; k < STOKES_NWL; ++k) buf[(size_t)i * STOKES_NWL + k] += l->v[k];
}

#endif

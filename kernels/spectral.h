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
#include "lanes.h"

typedef struct {
  float v[STOKES_NWL];
} SpectralLight;

typedef struct {
  float v[STOKES_NWL];
} SpectralFilter;

/* Each operation works on the whole batch as one vector (lanes.h). */
#define SPECTRAL_GET_(x) vloadN(0, (x)->v)
#define SPECTRAL_SET_(x, value) vstoreN((value), 0, (x).v)

inline SpectralFilter filter_identity(void) {
  SpectralFilter f;
  SPECTRAL_SET_(f, (floatN)(1.0f));
  return f;
}

/* a ∘ b: light through b first, then through a */
inline SpectralFilter filter_compose(const SpectralFilter* a, const SpectralFilter* b) {
  SpectralFilter f;
  SPECTRAL_SET_(f, SPECTRAL_GET_(a) * SPECTRAL_GET_(b));
  return f;
}

inline SpectralLight filter_apply(const SpectralFilter* f, const SpectralLight* l) {
  SpectralLight r;
  SPECTRAL_SET_(r, SPECTRAL_GET_(f) * SPECTRAL_GET_(l));
  return r;
}

/* The largest per-wavelength transmission (Russian roulette's measure of a filter). */
inline float filter_max(const SpectralFilter* f) { return fmax(0.0f, lanes_max(SPECTRAL_GET_(f))); }

inline void filter_scale(SpectralFilter* f, float s) { SPECTRAL_SET_(*f, SPECTRAL_GET_(f) * s); }

inline void light_scale(SpectralLight* l, float s) { SPECTRAL_SET_(*l, SPECTRAL_GET_(l) * s); }

inline int light_is_black(const SpectralLight* l) { return !lanes_any_positive(SPECTRAL_GET_(l)); }

/* Pool storage (path_args.h): a PER_LANE buffer holds lane k of entry i at i·N + k
 * (LANE), a PER_COMPONENT buffer component c at (i·ROWS + c)·N + k (COMP). */
inline SpectralFilter filter_load(global const float* buf, int i) {
  SpectralFilter f;
  SPECTRAL_SET_(f, vloadN(i, buf));
  return f;
}
inline void filter_store(global float* buf, int i, const SpectralFilter* f) {
  vstoreN(SPECTRAL_GET_(f), i, buf);
}
/* Light as component 0 (S0) of entry i of a PER_COMPONENT buffer. */
inline void light_store_s0(global float* buf, int i, const SpectralLight* l) {
  vstoreN(SPECTRAL_GET_(l), (size_t)i * STOKES_ROWS, buf);
}

#endif

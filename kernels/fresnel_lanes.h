/* The complex Fresnel reflection amplitudes of fresnel_polarised.h for every lane of a
 * batch at once (a kernel option, STOKES_NWL, sets the batch: this header is apart so that
 * fresnel_polarised.h stays free of kernel options for `stokes fresnel`). */
#ifndef STOKES_FRESNEL_LANES_H
#define STOKES_FRESNEL_LANES_H

#include "fresnel_polarised.h"
#include "lanes.h"

/* fresnel_reflection_amplitudes for every lane at once (one angle, η_k = n_k + i k_k): the complex
 * arithmetic as floatN vectors (lanes.h), each operation as in the scalar version (Smith's
 * division, the principal square root with the sign rules of c_sqrt), so a CPU device
 * runs it in SIMD instead of lane by lane. Results: the real and imaginary parts. */
typedef struct {
  floatN re, im;
} cfloatN;

inline cfloatN cN_mul(cfloatN a, cfloatN b) {
  cfloatN r;
  r.re = a.re * b.re - a.im * b.im;
  r.im = a.re * b.im + a.im * b.re;
  return r;
}
/* (each division of a lane's branch once: the branch's operands are selected before it, not
 * both branches' quotients after) */
inline cfloatN cN_div(cfloatN a, cfloatN b) {
  const intN real_major = fabs(b.re) >= fabs(b.im);
  const floatN r = select(b.re, b.im, real_major) / select(b.im, b.re, real_major);
  const floatN den = select(b.re * r + b.im, b.re + b.im * r, real_major);
  cfloatN q;
  q.re = select(a.re * r + a.im, a.re + a.im * r, real_major) / den;
  q.im = select(a.im * r - a.re, a.im - a.re * r, real_major) / den;
  return q;
}
inline cfloatN cN_sqrt(cfloatN a) {
  const floatN t = sqrt(0.5f * (fabs(a.re) + sqrt(a.re * a.re + a.im * a.im)));
  const intN zero = a.re == 0.0f && a.im == 0.0f, nonneg = a.re >= 0.0f;
  const floatN q = select(fabs(a.im), a.im, nonneg) / (2.0f * t);
  cfloatN r;
  r.re = select(q, t, nonneg);
  r.im = select(copysign(t, a.im), q, nonneg);
  r.re = select(r.re, (floatN)(0.0f), zero);
  r.im = select(r.im, a.im, zero);
  return r;
}

inline void fresnel_reflection_amplitudesN(float cos_i, floatN n, floatN k, cfloatN* rs, cfloatN* rp) {
  cos_i = clamp(cos_i, 0.0f, 1.0f);
  const float sin2_i = 1.0f - cos_i * cos_i;
  cfloatN eta, s2, one_minus, ci;
  eta.re = n;
  eta.im = k;
  s2.re = (floatN)(sin2_i);
  s2.im = (floatN)(0.0f);
  const cfloatN ratio = cN_div(s2, cN_mul(eta, eta));
  one_minus.re = 1.0f - ratio.re;
  one_minus.im = 0.0f - ratio.im; /* +0: see fresnel_amplitudes */
  const cfloatN cos_t = cN_sqrt(one_minus);
  const cfloatN eta_ct = cN_mul(eta, cos_t);
  cfloatN eta_ci, num, den;
  eta_ci.re = eta.re * cos_i;
  eta_ci.im = eta.im * cos_i;
  ci.re = (floatN)(cos_i);
  ci.im = (floatN)(0.0f);
  num.re = ci.re - eta_ct.re;
  num.im = ci.im - eta_ct.im;
  den.re = ci.re + eta_ct.re;
  den.im = ci.im + eta_ct.im;
  *rs = cN_div(num, den);
  num.re = eta_ci.re - cos_t.re;
  num.im = eta_ci.im - cos_t.im;
  den.re = eta_ci.re + cos_t.re;
  den.im = eta_ci.im + cos_t.im;
  *rp = cN_div(num, den);
}

#endif

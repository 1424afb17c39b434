/* Spectral sampling: wavelengths in nm over [STOKES_LAMBDA_MIN, STOKES_LAMBDA_MAX]
 * (kernel options; the host's default is the visible range [360, 830] of
 * shared/kernel_options.h), importance-sampled from the density pbrt-v4
 * uses for visible wavelengths (it follows the shape of the CIE Y curve and the sum of the
 * colour matching functions, with long tails).
 *
 * Derivation. With B = 0.0072 /nm, C = 538 nm and the range [a, b]:
 *
 *   p(λ) = A / cosh²(B (λ − C)) = A sech²(B (λ − C))   on [a, b], 0 elsewhere.
 *
 *   d/dλ tanh(B (λ − C)) = B sech²(B (λ − C)), so with T(λ) = tanh(B (λ − C)):
 *   ∫_a^λ sech²(B (x − C)) dx = (T(λ) − T(a)) / B.
 *
 *   Normalisation: A (T(b) − T(a)) / B = 1   =>   A = B / (T(b) − T(a)).
 *   CDF:           P(λ) = (T(λ) − T(a)) / (T(b) − T(a))        (P(a) = 0, P(b) = 1).
 *   Inverse CDF:   u = P(λ)  <=>  T(λ) = T(a) + u (T(b) − T(a))
 *                  <=>  λ(u) = C + atanh(T(a) + u (T(b) − T(a))) / B.
 *
 *   tanh is strictly increasing, so P is too and λ(u) is its inverse on [0, 1]. |T| < 1 on any
 *   finite range, so the atanh argument stays inside (−1, 1).
 *
 *   For [360, 830]: T(a) = tanh(−1.2816) = −0.8569106, T(b) = tanh(2.1024) = 0.9705913,
 *   T(b) − T(a) = 1.8275020, A = 0.0039398042 /nm; λ(u) = 538 − 138.888889 atanh(0.8569106 −
 *   1.8275020 u) (the same constants as pbrt-v4's SampleVisibleWavelengths and
 *   VisibleWavelengthsPDF).
 *
 * Cost: OpenCL compilers do not fold builtin calls on constants, so T(a) and T(b) come
 * from the host as literals (the kernel options STOKES_WL_TA / STOKES_WL_TB, computed in
 * host/device/kernel_config.cpp from the same range). The pdf of a sampled wavelength
 * needs no transcendental at all: sech² = 1 − tanh² = 1 − x², x the atanh argument; the
 * pdf of a given wavelength costs one exp (sech²(y) = 4e/(1 + e)², e = exp(−2|y|)). */
#ifndef STOKES_WAVELENGTH_H
#define STOKES_WAVELENGTH_H

#include "config.h"
#include "lanes.h"

#define STOKES_WL_B ((float)STOKES_WL_B_PER_NM) /* 1/nm (shared/kernel_options.h) */
#define STOKES_WL_C ((float)STOKES_WL_C_NM)     /* nm */

/* T(a), T(b) of the derivation above: the kernel options STOKES_WL_TA / STOKES_WL_TB,
 * computed by the host from the same range and constants (shared/kernel_options.h). */

/* Density per nm; zero outside [STOKES_LAMBDA_MIN, STOKES_LAMBDA_MAX] (and for NaN). */
inline float wavelength_pdf(float lambda) {
  if (!(lambda >= (float)(STOKES_LAMBDA_MIN) && lambda <= (float)(STOKES_LAMBDA_MAX))) return 0.0f;
  const float e = exp(-2.0f * fabs(STOKES_WL_B * (lambda - STOKES_WL_C)));
  return (STOKES_WL_B / (STOKES_WL_TB - STOKES_WL_TA)) * 4.0f * e / ((1.0f + e) * (1.0f + e));
}

/* The density at every lane of a batch (0 outside the range and for NaN). */
inline floatN wavelength_pdfN(floatN lambda) {
  const floatN e = exp(-2.0f * fabs(STOKES_WL_B * (lambda - STOKES_WL_C)));
  const floatN p = (STOKES_WL_B / (STOKES_WL_TB - STOKES_WL_TA)) * 4.0f * e / ((1.0f + e) * (1.0f + e));
  const intN inside = lambda >= (float)(STOKES_LAMBDA_MIN) && lambda <= (float)(STOKES_LAMBDA_MAX);
  return select((floatN)(0.0f), p, inside);
}

/* P(λ): 0 below the range, 1 above it. */
inline float wavelength_cdf(float lambda) {
  /* exact at the ends (T(a), T(b) are the host's literals, tanh here is the device's) */
  if (!(lambda > (float)(STOKES_LAMBDA_MIN))) return 0.0f;
  if (!(lambda < (float)(STOKES_LAMBDA_MAX))) return 1.0f;
  const float l = clamp(lambda, (float)(STOKES_LAMBDA_MIN), (float)(STOKES_LAMBDA_MAX));
  const float p = (tanh(STOKES_WL_B * (l - STOKES_WL_C)) - STOKES_WL_TA) / (STOKES_WL_TB - STOKES_WL_TA);
  return clamp(p, 0.0f, 1.0f);
}

/* λ(u), the inverse CDF, for u in [0, 1]; the result is clamped into the range so rounding
 * never yields a wavelength whose pdf is zero. */
inline float wavelength_sample(float u) {
  const float x = STOKES_WL_TA + u * (STOKES_WL_TB - STOKES_WL_TA);
  const float lambda = STOKES_WL_C + 0.5f * log((1.0f + x) / (1.0f - x)) * (1.0f / STOKES_WL_B);
  return clamp(lambda, (float)(STOKES_LAMBDA_MIN), (float)(STOKES_LAMBDA_MAX));
}

/* A stratified batch of n wavelengths from one uniform offset u in [0, 1):
 *   λ_k = λ((k + u) / n),  pdf_k = p(λ_k),   k = 0 .. n−1.
 * λ_k lies in stratum k, [λ(k/n), λ((k+1)/n)], the batch is in increasing order, and pdf_k
 * is the marginal density p (not n·p).
 *
 * Unbiasedness: with u uniform, (k + u)/n is uniform on [k/n, (k+1)/n), so λ_k has density
 * n·p restricted to stratum k, and E[f(λ_k) / (n p(λ_k))] = ∫_{stratum k} f dλ. Summing over
 * the strata, E[Σ_k f(λ_k) / (n p(λ_k))] = ∫_a^b f dλ: the batch estimator
 *   (1/n) Σ_k f(λ_k) / pdf_k
 * is unbiased for ∫ f, and stratification never increases its variance over n independent
 * samples from p. (The λ_k are not independent: don't treat them as n iid samples.) */
inline void wavelength_sample_batch(float u, int n, float* lambda, float* pdf) {
  const float ta = STOKES_WL_TA, tb = STOKES_WL_TB;
  const float a = STOKES_WL_B / (tb - ta);
  for (int k = 0; k < n; ++k) {
    /* ((n−1) + u)/n can round up to 1: λ(1) = b is the stratum's end point, still valid. */
    const float uk = fmin(((float)k + u) / (float)n, 1.0f);
    const float x = ta + uk * (tb - ta);
    lambda[k] = wavelength_sample(uk);
    /* sech² at λ_k = 1 − x² (exact up to the clamp at the range ends) */
    pdf[k] = a * (1.0f - x * x);
  }
}

/* The batch of STOKES_NWL lanes of wavelength_sample_batch, as vectors (the same values:
 * the same operations lane by lane). */
inline void wavelength_sample_batchN(float u, floatN* lambda, floatN* pdf) {
  const float ta = STOKES_WL_TA, tb = STOKES_WL_TB;
  const float a = STOKES_WL_B / (tb - ta);
  const floatN uk = fmin((LANE_INDEX + u) / (float)STOKES_NWL, 1.0f);
  const floatN x = ta + uk * (tb - ta);
  *lambda = clamp(STOKES_WL_C + 0.5f * log((1.0f + x) / (1.0f - x)) * (1.0f / STOKES_WL_B),
                  (float)(STOKES_LAMBDA_MIN), (float)(STOKES_LAMBDA_MAX));
  *pdf = a * (1.0f - x * x);
}

#endif

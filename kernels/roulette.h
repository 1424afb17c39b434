/* Russian roulette, written once for every shade kernel.
 *
 * A path leaving the vertex at depth d ≥ RR_START_DEPTH − 1 survives with probability
 *   q = min(0.95, m · η̃),
 * m its largest throughput lane after the vertex (what it can still bring to the sensor)
 * and η̃ = path_eta_scale, the product of η² over its refractions (η = n_t / n_i): radiance
 * transport scales throughput by 1/η² on entering a denser medium (and η² on leaving it),
 * which is not a loss of what the path can carry, so the roulette must not see it (pbrt-v4's
 * etaScale; without it paths inside glass of n = 1.5 die 2.25 times too often).
 * A survivor's throughput is divided by q, so the estimator stays unbiased. */
#ifndef STOKES_ROULETTE_H
#define STOKES_ROULETTE_H

#define RR_START_DEPTH 3

/* 1/q for a survivor, 0 for a path that ends here; `u` uniform in [0, 1). */
inline float roulette_weight(uint depth, float max_throughput, float eta_scale, float u) {
  if (depth + 1 < RR_START_DEPTH) return 1.0f;
  const float q = fmin(0.95f, max_throughput * eta_scale);
  return u < q ? 1.0f / q : 0.0f;
}

/* η̃ after a vertex: times η² for a refraction with relative index η. */
inline float eta_scale_after(float eta_scale, int transmitted, float eta) {
  return transmitted ? eta_scale * eta * eta : eta_scale;
}

#endif

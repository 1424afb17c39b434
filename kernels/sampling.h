/* Sampling routines shared by the stages: orthonormal bases, cosine-weighted hemisphere,
 * uniform points on triangles. Each maps uniform numbers in [0,1)² to a sample; pdfs are
 * given next to them. */
#ifndef STOKES_SAMPLING_H
#define STOKES_SAMPLING_H

#include "lanes.h"

#define STOKES_PI 3.14159265358979323846f

/* Tangent t and bitangent b completing the unit normal n to a right-handed frame
 * (t, b, n) without branches on the normal's direction (Duff et al., JCGT 2017). */
inline void onb_from_normal(float3 n, float3* t, float3* b) {
  const float s = copysign(1.0f, n.z);
  const float a = -1.0f / (s + n.z);
  const float c = n.x * n.y * a;
  *t = (float3)(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
  *b = (float3)(c, s + n.y * n.y * a, -n.y);
}

/* (cos 2πu, sin 2πu): cospi/sinpi need no argument reduction of 2πu, which makes them an
 * order of magnitude cheaper than cos/sin on CPU devices (measured on PoCL: 2 against 37 ns
 * per pair). */
inline float2 unit_circle(float u) { return (float2)(cospi(2.0f * u), sinpi(2.0f * u)); }

/* Cosine-weighted direction about n; pdf = cos θ / π. */
inline float3 sample_cosine_hemisphere(float3 n, float u1, float u2) {
  const float r = sqrt(u1);
  const float2 cs = unit_circle(u2);
  const float x = r * cs.x, y = r * cs.y;
  const float z = sqrt(fmax(0.0f, 1.0f - u1));
  float3 t, b;
  onb_from_normal(n, &t, &b);
  return normalize(x * t + y * b + z * n);
}

/* The same about the local normal (0, 0, 1), without the normalisation: (r cos φ, r sin φ, z)
 * with r² = u1 and z² = 1 − u1 is a unit vector to float rounding already (and the world
 * direction made from it is normalised again), so the square root and division of normalize
 * only moved its last bits. */
inline float3 sample_cosine_hemisphere_local(float u1, float u2) {
  const float r = sqrt(u1);
  const float2 cs = unit_circle(u2);
  return (float3)(r * cs.x, r * cs.y, sqrt(fmax(0.0f, 1.0f - u1)));
}

/* Uniform point on the triangle (p0, p1, p2); pdf = 1 / area. */
inline float3 sample_triangle(float3 p0, float3 p1, float3 p2, float u1, float u2) {
  const float su = sqrt(u1);
  const float b0 = 1.0f - su, b1 = u2 * su;
  return b0 * p0 + b1 * p1 + (1.0f - b0 - b1) * p2;
}

/* Origin for a ray leaving a surface at p with geometric normal n (facing the side the
 * ray leaves from): pushed off by a margin relative to the coordinates' magnitude. */
inline float3 offset_ray_origin(float3 p, float3 n) {
  const float scale = fmax(fmax(fabs(p.x), fabs(p.y)), fmax(fabs(p.z), 1.0f));
  return p + n * (1e-4f * scale);
}

/* ---- pdfs, spheres, cones and multiple importance sampling ---- */

/* The density of sample_cosine_hemisphere over solid angle: max(0, cos θ) / π. */
inline float cosine_hemisphere_pdf(float cos_theta) { return fmax(0.0f, cos_theta) * (1.0f / STOKES_PI); }

/* Uniform direction on the unit sphere; pdf = uniform_sphere_pdf() = 1 / (4π). */
inline float3 sample_uniform_sphere(float u1, float u2) {
  const float z = 1.0f - 2.0f * u1;
  const float r = sqrt(fmax(0.0f, (1.0f - z) * (1.0f + z)));
  const float2 cs = unit_circle(u2);
  return (float3)(r * cs.x, r * cs.y, z);
}

inline float uniform_sphere_pdf(void) { return 1.0f / (4.0f * STOKES_PI); }

/* Uniform direction inside the cone of half-angle θmax about the unit `axis`
 * (cos_theta_max in [−1, 1); −1 is the whole sphere); pdf = uniform_cone_pdf(cos_theta_max)
 * inside the cone, 0 outside. cos θ = 1 − u1 (1 − cos θmax); sin θ comes from
 * sin²θ = k (2 − k), k = 1 − cos θ, without the cancellation of 1 − cos²θ, so narrow cones
 * (small spherical lights) sample accurately. Sampler and pdf agree for any float
 * cos_theta_max; the cone itself is only as exact as that float: near 1 its spacing is
 * 6e-8, e.g. 0.5 % of 1 − cos θmax for the sun's half-angle of 0.27°. */
inline float3 sample_uniform_cone(float3 axis, float cos_theta_max, float u1, float u2) {
  const float k = u1 * (1.0f - cos_theta_max);
  const float cos_theta = 1.0f - k;
  const float sin_theta = sqrt(fmax(0.0f, k * (2.0f - k)));
  const float2 cs = unit_circle(u2);
  float3 t, b;
  onb_from_normal(axis, &t, &b);
  return (sin_theta * cs.x) * t + (sin_theta * cs.y) * b + cos_theta * axis;
}

/* 1 / (2π (1 − cos θmax)), the inverse of the cone's solid angle. */
inline float uniform_cone_pdf(float cos_theta_max) {
  return 1.0f / (2.0f * STOKES_PI * (1.0f - cos_theta_max));
}

/* Veach's power heuristic with β = 2: the MIS weight pf² / (pf² + pg²) of a sample drawn
 * from the strategy with density pf, when the other strategy has density pg (pass
 * n_f·pf, n_g·pg for several samples per strategy). Computed from the ratio so huge
 * densities (near-delta lobes) do not overflow: weight(inf, finite) = 1, weight(0, ·) = 0,
 * and NaN inputs give 0. */
inline float power_heuristic(float pf, float pg) {
  if (!(pf > 0.0f)) return 0.0f;
  if (!(pg > 0.0f)) return pg == 0.0f ? 1.0f : 0.0f;
  if (isinf(pf)) return isinf(pg) ? 0.5f : 1.0f;
  if (pf >= pg) {
    const float r = pg / pf;
    return 1.0f / (1.0f + r * r);
  }
  const float r = pf / pg;
  const float r2 = r * r;
  return r2 / (1.0f + r2);
}

/* The same for a batch of densities pg (one per lane), lane by lane. */
inline floatN power_heuristicN(float pf, floatN pg) {
  if (!(pf > 0.0f)) return (floatN)(0.0f);
  const floatN r_hi = pg / pf, r_lo = pf / pg;
  floatN w = select(r_lo * r_lo / (1.0f + r_lo * r_lo), 1.0f / (1.0f + r_hi * r_hi), pf >= pg);
  if (isinf(pf)) w = select((floatN)(1.0f), (floatN)(0.5f), isinf(pg));
  return select(w, select((floatN)(0.0f), (floatN)(1.0f), pg == 0.0f), !(pg > 0.0f));
}

#endif

/* Unpolarised Fresnel reflectance (the average of the s and p reflectances), used by
 * the plain path state. The polarised forms (amplitudes, retardance) live in the
 * Mueller header of the polarised state.
 *
 * cos_i is the cosine between the incident direction and the normal on the incident
 * side (>= 0); eta = n_transmitted / n_incident. */
#ifndef STOKES_FRESNEL_H
#define STOKES_FRESNEL_H

/* Dielectric interface; 1 under total internal reflection. */
inline float fresnel_dielectric(float cos_i, float eta) {
  cos_i = clamp(cos_i, 0.0f, 1.0f);
  const float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0f) return 1.0f;
  const float cos_t = sqrt(1.0f - sin2_t);
  const float rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const float rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5f * (rs * rs + rp * rp);
}

/* Cosine of the refracted direction for a dielectric (0 under TIR). */
inline float refracted_cos(float cos_i, float eta) {
  const float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
  return sin2_t >= 1.0f ? 0.0f : sqrt(1.0f - sin2_t);
}

/* Vacuum/conductor interface with complex index n + ik: exact |r_s|², |r_p|² from
 * a² + b² = sqrt((n² − k² − sin²θ)² + 4n²k²), a = sqrt((a²+b² + n² − k² − sin²θ)/2). */
/* The body, for float (here) and for the lanes' floatN (bsdf.h). */
#define STOKES_FRESNEL_CONDUCTOR(name, T)                                 \
  inline T name(float cos_i, T n, T k) {                                  \
    cos_i = clamp(cos_i, 0.0f, 1.0f);                                     \
    const float cos2 = cos_i * cos_i, sin2 = 1.0f - cos2;                 \
    const T t0 = n * n - k * k - sin2;                                    \
    const T a2b2 = sqrt(fmax(t0 * t0 + 4.0f * n * n * k * k, 0.0f));      \
    const T a = sqrt(fmax(0.5f * (a2b2 + t0), 0.0f));                     \
    const T t1 = a2b2 + cos2, t2 = 2.0f * cos_i * a;                      \
    const T rs = (t1 - t2) / fmax(t1 + t2, 1e-30f);                       \
    const T t3 = cos2 * a2b2 + sin2 * sin2, t4 = t2 * sin2;               \
    const T rp = rs * (t3 - t4) / fmax(t3 + t4, 1e-30f);                  \
    return clamp(0.5f * (rs + rp), 0.0f, 1.0f);                           \
  }
STOKES_FRESNEL_CONDUCTOR(fresnel_conductor, float)

/* Sellmeier ior at lambda (nm). */
inline float sellmeier_ior(const float b[3], const float c[3], float lambda_nm) {
  const float l2 = (lambda_nm * 1e-3f) * (lambda_nm * 1e-3f);
  const float n2 = 1.0f + b[0] * l2 / (l2 - c[0]) + b[1] * l2 / (l2 - c[1]) + b[2] * l2 / (l2 - c[2]);
  return sqrt(fmax(n2, 1e-6f));
}

#endif

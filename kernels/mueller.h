/* Stokes vectors and Mueller matrices: the algebra of the polarised path state.
 *
 * CONVENTIONS (every polarised quantity in stokes follows these; tests/mueller_test.cpp
 * checks each of them on the device):
 *
 *  1. A Stokes vector S = (S0, S1, S2, S3) describes light propagating along a unit
 *     direction d, relative to a reference frame vector x ⊥ d. The frame is right-handed:
 *     (x, y, d) with y = d × x. An observer looking toward the source (against d) with x
 *     pointing to their right sees y pointing up.
 *  2. S1 > 0: linear polarisation along x; S1 < 0: along y.
 *     S2 > 0: linear polarisation along (x + y)/√2, i.e. +45°, counter-clockwise from x as
 *     seen by the observer looking toward the source.
 *  3. Fields are phasors E = Re(A e^{−iωt}) (absorbing media have n + ik with k > 0), and
 *     S2 = 2 Re(A_x* A_y), S3 = 2 Im(A_x* A_y). S3 > 0: the electric field rotates from x
 *     toward y, counter-clockwise as seen by the observer looking toward the source —
 *     left-handed in the Born & Wolf naming (which the EXR attribute
 *     polarisationHandedness = "left" records).
 *  4. Frame rotation: re-expressing a Stokes vector in the frame x' = x cos θ + y sin θ
 *     (x rotated by θ counter-clockwise about d as seen by the observer looking toward the
 *     source) multiplies it by R(θ) = [1 0 0 0; 0 c s 0; 0 −s c 0; 0 0 0 1], c = cos 2θ,
 *     s = sin 2θ (stokes_rotate_frame).
 *  5. Retarder with fast axis along x and retardance δ: the y amplitude lags by δ,
 *     A_y → A_y e^{iδ}; Mueller [1 0 0 0; 0 1 0 0; 0 0 cos δ −sin δ; 0 0 sin δ cos δ].
 *  6. Fresnel amplitudes in the s/p basis: s = the unit vector ⊥ to the plane of incidence,
 *     and for each wave (incident, reflected, transmitted) p = d × s with that wave's d, as
 *     in 1. With this basis the textbook amplitudes hold unchanged:
 *       r_s = (n1 cos θi − n2 cos θt) / (n1 cos θi + n2 cos θt)
 *       r_p = (n2 cos θi − n1 cos θt) / (n2 cos θi + n1 cos θt)
 *     so at normal incidence r_p = −r_s (a mirror turns the p basis around). A Mueller
 *     matrix built from amplitudes a_s, a_p (mueller_from_amplitudes) is
 *       ½(|a_s|²+|a_p|²) ½(|a_s|²−|a_p|²)  0   0
 *       ½(|a_s|²−|a_p|²) ½(|a_s|²+|a_p|²)  0   0
 *       0                0                 c  −d
 *       0                0                 d   c        with c + id = a_s* a_p.
 *
 * Matrices are stored as four float4 rows (MuellerMatrix). The path tracer traces from the
 * camera, so a path carries ROWS of the product "sensor ← camera filters ← vertex 1 ← ..."
 * and multiplies them from the right (row_times_matrix); light (a Stokes vector) is only
 * met at the end: contribution = row · S.
 */
#ifndef STOKES_MUELLER_H
#define STOKES_MUELLER_H

#include "complex.h"

typedef float4 Stokes; /* (S0, S1, S2, S3) */

typedef struct {
  float4 r[4];
} MuellerMatrix;

inline MuellerMatrix mueller_identity(void) {
  MuellerMatrix m;
  m.r[0] = (float4)(1, 0, 0, 0);
  m.r[1] = (float4)(0, 1, 0, 0);
  m.r[2] = (float4)(0, 0, 1, 0);
  m.r[3] = (float4)(0, 0, 0, 1);
  return m;
}

inline MuellerMatrix mueller_scaled(MuellerMatrix m, float s) {
  for (int i = 0; i < 4; ++i) m.r[i] *= s;
  return m;
}

inline Stokes mueller_apply(const MuellerMatrix* m, Stokes s) {
  return (Stokes)(dot(m->r[0], s), dot(m->r[1], s), dot(m->r[2], s), dot(m->r[3], s));
}

/* row · M */
inline float4 row_times_matrix(float4 row, const MuellerMatrix* m) {
  return row.x * m->r[0] + row.y * m->r[1] + row.z * m->r[2] + row.w * m->r[3];
}

/* a · b */
inline MuellerMatrix mueller_mul(const MuellerMatrix* a, const MuellerMatrix* b) {
  MuellerMatrix m;
  for (int i = 0; i < 4; ++i) m.r[i] = row_times_matrix(a->r[i], b);
  return m;
}

/* Convention 4: the frame rotated by θ. (cos 2θ and sin 2θ as cospi and sinpi of 2θ/π: PoCL's
 * sincos reduces its argument in a library call, 37 ns a pair against 2 ns.) */
inline MuellerMatrix mueller_rotate_frame(float theta) {
  const float h = theta * 0.636619772f; /* 2θ/π */
  const float c2 = cospi(h), s2 = sinpi(h);
  MuellerMatrix m = mueller_identity();
  m.r[1] = (float4)(0, c2, s2, 0);
  m.r[2] = (float4)(0, -s2, c2, 0);
  return m;
}
inline Stokes stokes_rotate_frame(Stokes s, float theta) {
  float c2, s2 = sincos(2.0f * theta, &c2);
  return (Stokes)(s.x, c2 * s.y + s2 * s.z, -s2 * s.y + c2 * s.z, s.w);
}

/* An element given in its own frame (axis at angle θ from the frame's x, counter-
 * clockwise as seen toward the source) expressed in the frame: R(−θ) M R(θ). */
inline MuellerMatrix mueller_rotated_element(const MuellerMatrix* element, float theta) {
  const MuellerMatrix to = mueller_rotate_frame(theta), back = mueller_rotate_frame(-theta);
  const MuellerMatrix t = mueller_mul(element, &to);
  return mueller_mul(&back, &t);
}

/* Ideal linear polariser transmitting along x, scaled by the open-axis transmittance t;
 * a finite extinction ratio e (≥ 1: t_x / t_y of intensities) leaks t/e along y. */
inline MuellerMatrix mueller_linear_polariser(float t, float extinction) {
  const float tx = t, ty = extinction > 0.0f ? t / extinction : 0.0f;
  const float a = 0.5f * (tx + ty), b = 0.5f * (tx - ty), c = sqrt(tx * ty);
  MuellerMatrix m;
  m.r[0] = (float4)(a, b, 0, 0);
  m.r[1] = (float4)(b, a, 0, 0);
  m.r[2] = (float4)(0, 0, c, 0);
  m.r[3] = (float4)(0, 0, 0, c);
  return m;
}

/* Convention 5: linear retarder, fast axis along x, retardance delta (radians). */
inline MuellerMatrix mueller_linear_retarder(float delta) {
  float c, s = sincos(delta, &c);
  MuellerMatrix m = mueller_identity();
  m.r[2] = (float4)(0, 0, c, -s);
  m.r[3] = (float4)(0, 0, s, c);
  return m;
}

/* Optical activity / circular retarder: turns linear polarisation by `angle`
 * counter-clockwise as seen toward the source (a frame rotation by −angle). */
inline MuellerMatrix mueller_rotator(float angle) { return mueller_rotate_frame(-angle); }

/* Non-polarising filter of transmittance t. */
inline MuellerMatrix mueller_neutral(float t) { return mueller_scaled(mueller_identity(), t); }

/* Ideal depolariser that keeps a fraction t of the intensity. */
inline MuellerMatrix mueller_depolariser(float t) {
  MuellerMatrix m;
  m.r[0] = (float4)(t, 0, 0, 0);
  m.r[1] = m.r[2] = m.r[3] = (float4)(0, 0, 0, 0);
  return m;
}

/* Convention 6: from s and p amplitudes (times a radiometric factor `scale`). */
inline MuellerMatrix mueller_from_amplitudes(cfloat as, cfloat ap, float scale) {
  const float A = 0.5f * scale * (c_abs2(as) + c_abs2(ap));
  const float B = 0.5f * scale * (c_abs2(as) - c_abs2(ap));
  const cfloat z = c_mul(c_conj(as), ap);
  const float C = scale * z.x, D = scale * z.y;
  MuellerMatrix m;
  m.r[0] = (float4)(A, B, 0, 0);
  m.r[1] = (float4)(B, A, 0, 0);
  m.r[2] = (float4)(0, 0, C, -D);
  m.r[3] = (float4)(0, 0, D, C);
  return m;
}

/* Angle θ such that frame x_to = x_from rotated by θ about d (convention 4); both frames
 * unit and ⊥ d. */
inline float frame_angle(float3 x_from, float3 x_to, float3 d) {
  return atan2(dot(cross(x_from, x_to), d), dot(x_from, x_to));
}

/* R(θ) of convention 4 for the θ of frame_angle(x_from, x_to, d), from the frames'
 * cosine and sine directly (cos 2θ = c² − s², sin 2θ = 2cs): no atan2 and no sincos, the
 * costliest calls of a polarised vertex on CPU devices. */
inline MuellerMatrix mueller_rotate_frame_between(float3 x_from, float3 x_to, float3 d) {
  float c = dot(x_from, x_to), s = dot(cross(x_from, x_to), d);
  const float n2 = c * c + s * s;
  if (n2 > 0.0f) {
    const float inv = 1.0f / sqrt(n2); /* (rsqrt is a slow library call on PoCL) */
    c *= inv;
    s *= inv;
  } else {
    c = 1.0f;
    s = 0.0f;
  }
  MuellerMatrix m = mueller_identity();
  const float c2 = c * c - s * s, s2 = 2.0f * c * s;
  m.r[1] = (float4)(0, c2, s2, 0);
  m.r[2] = (float4)(0, -s2, c2, 0);
  return m;
}

/* A frame vector for direction d when nothing else defines one. */
inline float3 frame_any(float3 d) {
  const float3 a = fabs(d.x) < 0.9f ? (float3)(1, 0, 0) : (float3)(0, 1, 0);
  return normalize(cross(cross(d, a), d));
}

/* s vector of the plane containing the normal n and direction w (⊥ both); for w ∥ n any
 * vector ⊥ n. */
inline float3 frame_s(float3 n, float3 w) {
  const float3 s = cross(w, n);
  const float l2 = dot(s, s);
  return l2 > 1e-12f ? s * (1.0f / sqrt(l2)) : frame_any(n);
}

#endif

/* Test kernels for the polarisation algebra (mueller.h), the complex arithmetic
 * (complex.h) and the polarised Fresnel terms (fresnel_polarised.h). They only call the
 * header functions and hand the results back; every expected value is computed by the host
 * test (tests/mueller_test.cpp) in double precision, from Jones calculus and closed forms. */
#include "complex.h"
#include "mueller.h"
#include "fresnel_polarised.h"
#include "fresnel_lanes.h"

/* ---- Mueller matrices ---- */

#define OP_IDENTITY 0
#define OP_ROTATE_FRAME 1         /* mueller_rotate_frame(p.x) */
#define OP_ROTATE_FRAME_PRODUCT 2 /* mueller_rotate_frame(p.x) · mueller_rotate_frame(p.y) */
#define OP_POLARISER 3            /* mueller_linear_polariser(p.x, p.y) */
#define OP_POLARISER_ROTATED 4    /* mueller_rotated_element(polariser(p.x, p.y), p.z) */
#define OP_RETARDER 5             /* mueller_linear_retarder(p.x) */
#define OP_RETARDER_ROTATED 6     /* mueller_rotated_element(retarder(p.x), p.y) */
#define OP_ROTATOR 7              /* mueller_rotator(p.x) */
#define OP_NEUTRAL 8              /* mueller_neutral(p.x) */
#define OP_DEPOLARISER 9          /* mueller_depolariser(p.x) */
#define OP_FRESNEL_R 10           /* mueller_fresnel_reflection(p.x, (p.y, p.z)) */
#define OP_FRESNEL_T 11           /* mueller_fresnel_transmission(p.x, p.y) */
#define OP_FROM_AMPLITUDES 12     /* mueller_from_amplitudes((p.x, p.y), (p.z, p.w), 1) */
#define OP_CROSSED_POLARISERS 13  /* rotated(polariser(p.x, p.y), p.z) · polariser(p.x, p.y) */
#define OP_SCALED_RETARDER 14     /* mueller_scaled(retarder(p.x), p.y) */
#define OP_CIRCULAR_ANALYSER 15   /* polariser(1, 0) · rotated(retarder(π/2), π/4): docs/scene-format.md's */

inline MuellerMatrix make_op(int op, float4 p) {
  switch (op) {
    case OP_ROTATE_FRAME: return mueller_rotate_frame(p.x);
    case OP_ROTATE_FRAME_PRODUCT: {
      const MuellerMatrix a = mueller_rotate_frame(p.x), b = mueller_rotate_frame(p.y);
      return mueller_mul(&a, &b);
    }
    case OP_POLARISER: return mueller_linear_polariser(p.x, p.y);
    case OP_POLARISER_ROTATED: {
      const MuellerMatrix e = mueller_linear_polariser(p.x, p.y);
      return mueller_rotated_element(&e, p.z);
    }
    case OP_RETARDER: return mueller_linear_retarder(p.x);
    case OP_RETARDER_ROTATED: {
      const MuellerMatrix e = mueller_linear_retarder(p.x);
      return mueller_rotated_element(&e, p.y);
    }
    case OP_ROTATOR: return mueller_rotator(p.x);
    case OP_NEUTRAL: return mueller_neutral(p.x);
    case OP_DEPOLARISER: return mueller_depolariser(p.x);
    case OP_FRESNEL_R: return mueller_fresnel_reflection(p.x, c_make(p.y, p.z));
    case OP_FRESNEL_T: return mueller_fresnel_transmission(p.x, p.y);
    case OP_FROM_AMPLITUDES: return mueller_from_amplitudes(c_make(p.x, p.y), c_make(p.z, p.w), 1.0f);
    case OP_CROSSED_POLARISERS: {
      const MuellerMatrix first = mueller_linear_polariser(p.x, p.y);
      const MuellerMatrix second = mueller_rotated_element(&first, p.z);
      return mueller_mul(&second, &first);
    }
    case OP_SCALED_RETARDER: {
      const MuellerMatrix r = mueller_linear_retarder(p.x);
      return mueller_scaled(r, p.y);
    }
    case OP_CIRCULAR_ANALYSER: {
      const MuellerMatrix qwp = mueller_linear_retarder(1.57079632679f);
      const MuellerMatrix q45 = mueller_rotated_element(&qwp, 0.785398163397f);
      const MuellerMatrix pol = mueller_linear_polariser(1.0f, 0.0f);
      return mueller_mul(&pol, &q45);
    }
  }
  return mueller_identity();
}

/* Case i: out[7i .. 7i+3] = the rows of M = make_op(op[i], param[i]); out[7i+4] =
 * mueller_apply(M, s[i]); out[7i+5] = row_times_matrix(row[i], M); out[7i+6] =
 * stokes_rotate_frame(s[i], param[i].x). */
kernel void mueller_eval(int n, global const int* op, global const float4* param, global const float4* s,
                         global const float4* row, global float4* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const MuellerMatrix m = make_op(op[i], param[i]);
  global float4* o = out + 7 * i;
  for (int k = 0; k < 4; ++k) o[k] = m.r[k];
  o[4] = mueller_apply(&m, s[i]);
  o[5] = row_times_matrix(row[i], &m);
  o[6] = stokes_rotate_frame(s[i], param[i].x);
}

/* ---- frames ---- */

/* out[3i] = (frame_angle(x_from, x_to, d), stokes_rotate_frame(s, that angle).xyz — S0 is
 * not returned, it is unchanged); out[3i+1] = (frame_s(d, x_from), stokes_rotate_frame(s,
 * angle).w); out[3i+2] = (frame_any(d), 0). */
kernel void frame_eval(int n, global const float4* x_from, global const float4* x_to, global const float4* d,
                       global const float4* s, global float4* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float angle = frame_angle(x_from[i].xyz, x_to[i].xyz, d[i].xyz);
  const Stokes r = stokes_rotate_frame(s[i], angle);
  out[3 * i] = (float4)(angle, r.y, r.z, r.x);
  out[3 * i + 1] = (float4)(frame_s(d[i].xyz, x_from[i].xyz), r.w);
  out[3 * i + 2] = (float4)(frame_any(d[i].xyz), 0.0f);
}

/* ---- complex numbers ---- */

/* in[i] = (a, b): out[3i] = (c_sqrt(a), c_div(a, b)), out[3i+1] = (c_mul(a, b), c_conj(a)),
 * out[3i+2] = (c_abs2(a), c_arg(a), c_make(a.x, a.y)). */
kernel void complex_eval(int n, global const float4* in, global float4* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const cfloat a = in[i].xy, b = in[i].zw;
  out[3 * i] = (float4)(c_sqrt(a), c_div(a, b));
  out[3 * i + 1] = (float4)(c_mul(a, b), c_conj(a));
  out[3 * i + 2] = (float4)(c_abs2(a), c_arg(a), c_make(a.x, a.y));
}

/* ---- Fresnel ---- */

/* in[i] = (cos θi, Re η, Im η, unused): out[4i] = (r_s, r_p), out[4i+1] = (t_s, t_p),
 * out[4i+2] = (cos θt, 0, 0), out[4i+3] = fresnel_reflection_terms. */
kernel void fresnel_eval(int n, global const float4* in, global float4* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const cfloat eta = in[i].yz;
  const FresnelAmplitudes f = fresnel_amplitudes(in[i].x, eta);
  out[4 * i] = (float4)(f.rs, f.rp);
  out[4 * i + 1] = (float4)(f.ts, f.tp);
  out[4 * i + 2] = (float4)(f.cos_t, 0.0f, 0.0f);
  out[4 * i + 3] = fresnel_reflection_terms(in[i].x, eta);
}

/* out[i] = mueller_rotate_frame_between(x_from, x_to, d) · s: the rotation the polarised
 * shade kernels apply, built from the frames' cosine and sine without an angle. */
kernel void frame_rotation_eval(int n, global const float4* x_from, global const float4* x_to,
                                global const float4* d, global const float4* s, global float4* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const MuellerMatrix m = mueller_rotate_frame_between(x_from[i].xyz, x_to[i].xyz, d[i].xyz);
  out[i] = (float4)(dot(m.r[0], s[i]), dot(m.r[1], s[i]), dot(m.r[2], s[i]), dot(m.r[3], s[i]));
}

/* Item i: the batch (cos_i = p[i].x; lane k: η = p[i].y + k·p[i].w, k-part p[i].z) through
 * fresnel_reflection_amplitudesN against fresnel_reflection_amplitudes lane by lane:
 * out[i] = the largest |difference| of r_s, r_p over the lanes, relative to max(1, |r|). */
kernel void fresnel_lanes_eval(int n, global const float4* p, global float* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  float nn[STOKES_NWL], kk[STOKES_NWL];
  for (int l = 0; l < STOKES_NWL; ++l) {
    nn[l] = p[i].y + l * p[i].w;
    kk[l] = p[i].z;
  }
  cfloatN rs, rp;
  fresnel_reflection_amplitudesN(p[i].x, vloadN(0, nn), vloadN(0, kk), &rs, &rp);
  float a[STOKES_NWL], b[STOKES_NWL], c[STOKES_NWL], d[STOKES_NWL];
  vstoreN(rs.re, 0, a);
  vstoreN(rs.im, 0, b);
  vstoreN(rp.re, 0, c);
  vstoreN(rp.im, 0, d);
  float worst = 0.0f;
  for (int l = 0; l < STOKES_NWL; ++l) {
    cfloat s, q;
    fresnel_reflection_amplitudes(p[i].x, (cfloat)(nn[l], kk[l]), &s, &q);
    const float es = fmax(fabs(a[l] - s.x), fabs(b[l] - s.y)) / fmax(1.0f, length(s));
    const float ep = fmax(fabs(c[l] - q.x), fabs(d[l] - q.y)) / fmax(1.0f, length(q));
    worst = fmax(worst, isnan(es) || isnan(ep) ? INFINITY : fmax(es, ep));
  }
  out[i] = worst;
}

/* Path vertices at Fresnel surfaces in the polarised state, and at sheets (shade_polarised.cl
 * and trace.cl). The polarised vertex exists only when the scene has polarising parts and
 * polarisation is on (-D STOKES_POLARISATION=1); sheets are shaded in either state.
 *
 * A polarised path carries, per wavelength, the sensor's Mueller row and one reference
 * frame vector (mueller.h). A plain path that reaches a polarising interaction becomes
 * polarised there: its row starts as (β, 0, 0, 0), which means the same in every frame.
 * At a reflection or refraction about a (micro)normal m the row is re-expressed in the s
 * frame of the plane of incidence (s ⊥ m, ωo, ωi), multiplied by the Fresnel Mueller
 * matrix at m (times the same Fresnel-free BSDF factor the plain state uses), and the
 * new ray carries s as its frame. Unpolarised light (emission) meets the row at the end:
 * only its first column matters. */
#ifndef STOKES_SHADE_POLARISED_H
#define STOKES_SHADE_POLARISED_H

#include "shade_common.h"
#include "sample_dims.h"
#include "sampling.h"
#include "spectral.h"
#include "spectrum_table.h"
#include "lights.h"
#include "bsdf.h"
#include "texture.h"
#include "vertex.h"
#include "mueller.h"
#include "fresnel_polarised.h"
#include "fresnel_lanes.h"
#include "sheets.h"
#include "roulette.h"


/* Rows of a path, starting it in the polarised state when it is not: a plain path's rows
 * are β times those of the identity (row c = β e_c), or, after a depolarising event, only
 * row 0 = (β, 0, 0, 0) (the others are zero, and stay zero). */
STOKES_INLINE void rows_load(int path, uint pool, uint flags, global const float* path_beta,
                      global const float4* path_row, global const float4* path_frame, float3 wo_w,
                      float4 row[STOKES_ROWS][STOKES_NWL], float3* frame) {
  if (flags & PATH_FLAG_POLARISED) {
    for (int c = 0; c < STOKES_ROWS; ++c)
      for (int k = 0; k < STOKES_NWL; ++k) row[c][k] = path_row[COMP(c, k, path)];
    *frame = path_frame[path].xyz;
  } else {
    const int identity = !(flags & PATH_FLAG_DEPOLARISED);
    for (int c = 0; c < STOKES_ROWS; ++c)
      for (int k = 0; k < STOKES_NWL; ++k) {
        const float b = (c == 0 || identity) ? path_beta[LANE(k, path)] : 0.0f;
        row[c][k] = (float4)(c == 0 ? b : 0.0f, c == 1 ? b : 0.0f, c == 2 ? b : 0.0f, c == 3 ? b : 0.0f);
      }
    /* identity rows are in the sensor's frame, which generate stored; after a depolarising
     * event only row 0 is left and any frame will do */
    *frame = identity ? path_frame[path].xyz : frame_any(wo_w);
  }
}

STOKES_INLINE void rows_store(int path, uint pool, global float4* path_row, float4 row[STOKES_ROWS][STOKES_NWL]) {
  for (int c = 0; c < STOKES_ROWS; ++c)
    for (int k = 0; k < STOKES_NWL; ++k) path_row[COMP(c, k, path)] = row[c][k];
}

/* A row c of the path for every lane as four floatN, its components (x, y, z, w) across the
 * lanes, from the N float4 of the pool layout (COMP, path_args.h), and back: the polarised
 * vertex updates its rows on the lanes as vectors instead of lane by lane. The bodies are
 * macros for the two address spaces (the pool and a private copy). */
/* Two vectors' lanes interleaved by a constant mask: clang's builtin where the compiler has
 * it (PoCL turns OpenCL's shuffle2 into slower code: 3-6 % of the glass block's path kernel),
 * else shuffle2. */
#if defined(__has_builtin)
#if __has_builtin(__builtin_shufflevector)
#define ROWS_SHUFFLE2_(a, b, mask_type, ...) __builtin_shufflevector(a, b, __VA_ARGS__)
#endif
#endif
#ifndef ROWS_SHUFFLE2_
#define ROWS_SHUFFLE2_(a, b, mask_type, ...) shuffle2(a, b, (mask_type)(__VA_ARGS__))
#endif
#if STOKES_NWL == 4
#define ROWS_SPLIT_(src, x, y, z, w) \
  do {                                 \
    const float16 a_ = vload16(0, src); \
    *(x) = a_.s048c;                   \
    *(y) = a_.s159d;                   \
    *(z) = a_.s26ae;                   \
    *(w) = a_.s37bf;                   \
  } while (0)
#define ROWS_JOIN_(x, y, z, w, dst)                                                                          \
  do {                                                                                                     \
    const float8 xy_ = ROWS_SHUFFLE2_(x, y, uint8, 0, 4, 1, 5, 2, 6, 3, 7);                              \
    const float8 zw_ = ROWS_SHUFFLE2_(z, w, uint8, 0, 4, 1, 5, 2, 6, 3, 7);                              \
    vstore16(ROWS_SHUFFLE2_(xy_, zw_, uint16, 0, 1, 8, 9, 2, 3, 10, 11, 4, 5, 12, 13, 6, 7, 14, 15), 0, dst); \
  } while (0)
#elif STOKES_NWL == 8
#define ROWS_SPLIT_(src, x, y, z, w)                                \
  do {                                                              \
    const float16 a_ = vload16(0, src), b_ = vload16(1, src);       \
    *(x) = (float8)(a_.s048c, b_.s048c);                            \
    *(y) = (float8)(a_.s159d, b_.s159d);                            \
    *(z) = (float8)(a_.s26ae, b_.s26ae);                            \
    *(w) = (float8)(a_.s37bf, b_.s37bf);                            \
  } while (0)
#define ROWS_JOIN_(x, y, z, w, dst)                                                                                \
  do {                                                                                                           \
    const float16 xy_ = ROWS_SHUFFLE2_(x, y, uint16, 0, 8, 1, 9, 2, 10, 3, 11, 4, 12, 5, 13, 6, 14, 7, 15);      \
    const float16 zw_ = ROWS_SHUFFLE2_(z, w, uint16, 0, 8, 1, 9, 2, 10, 3, 11, 4, 12, 5, 13, 6, 14, 7, 15);      \
    vstore16(ROWS_SHUFFLE2_(xy_, zw_, uint16, 0, 1, 16, 17, 2, 3, 18, 19, 4, 5, 20, 21, 6, 7, 22, 23), 0, dst);  \
    vstore16(ROWS_SHUFFLE2_(xy_, zw_, uint16, 8, 9, 24, 25, 10, 11, 26, 27, 12, 13, 28, 29, 14, 15, 30, 31), 1, dst); \
  } while (0)
#else
#define ROWS_SPLIT_(src, x, y, z, w)                                             \
  do {                                                                           \
    const float16 a_ = vload16(0, src), b_ = vload16(1, src);                    \
    const float16 c_ = vload16(2, src), d_ = vload16(3, src);                    \
    *(x) = (float16)(a_.s048c, b_.s048c, c_.s048c, d_.s048c);                    \
    *(y) = (float16)(a_.s159d, b_.s159d, c_.s159d, d_.s159d);                    \
    *(z) = (float16)(a_.s26ae, b_.s26ae, c_.s26ae, d_.s26ae);                    \
    *(w) = (float16)(a_.s37bf, b_.s37bf, c_.s37bf, d_.s37bf);                    \
  } while (0)
#define ROWS_JOIN_(x, y, z, w, dst)                                                                                   \
  do {                                                                                                              \
    const float16 xy0_ = ROWS_SHUFFLE2_(x, y, uint16, 0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);      \
    const float16 xy1_ = ROWS_SHUFFLE2_(x, y, uint16, 8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31); \
    const float16 zw0_ = ROWS_SHUFFLE2_(z, w, uint16, 0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);      \
    const float16 zw1_ = ROWS_SHUFFLE2_(z, w, uint16, 8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31); \
    vstore16(ROWS_SHUFFLE2_(xy0_, zw0_, uint16, 0, 1, 16, 17, 2, 3, 18, 19, 4, 5, 20, 21, 6, 7, 22, 23), 0, dst);   \
    vstore16(ROWS_SHUFFLE2_(xy0_, zw0_, uint16, 8, 9, 24, 25, 10, 11, 26, 27, 12, 13, 28, 29, 14, 15, 30, 31), 1, dst); \
    vstore16(ROWS_SHUFFLE2_(xy1_, zw1_, uint16, 0, 1, 16, 17, 2, 3, 18, 19, 4, 5, 20, 21, 6, 7, 22, 23), 2, dst);   \
    vstore16(ROWS_SHUFFLE2_(xy1_, zw1_, uint16, 8, 9, 24, 25, 10, 11, 26, 27, 12, 13, 28, 29, 14, 15, 30, 31), 3, dst); \
  } while (0)
#endif

/* rows_load's rows as vectors: rx[c] (.x of row c for every lane), ry, rz, rw. */
STOKES_INLINE void rows_loadN(int path, uint flags, global const float* path_beta, global const float4* path_row,
                              global const float4* path_frame, float3 wo_w, floatN* rx, floatN* ry, floatN* rz,
                              floatN* rw, float3* frame) {
  if (flags & PATH_FLAG_POLARISED) {
    for (int c = 0; c < STOKES_ROWS; ++c)
      ROWS_SPLIT_((global const float*)&path_row[COMP(c, 0, path)], &rx[c], &ry[c], &rz[c], &rw[c]);
    *frame = path_frame[path].xyz;
  } else {
    const int identity = !(flags & PATH_FLAG_DEPOLARISED);
    const floatN b = vloadN(path, path_beta), bi = identity ? b : (floatN)(0.0f);
    for (int c = 0; c < STOKES_ROWS; ++c) {
      rx[c] = c == 0 ? b : (floatN)(0.0f);
      ry[c] = c == 1 ? bi : (floatN)(0.0f);
      rz[c] = c == 2 ? bi : (floatN)(0.0f);
      rw[c] = c == 3 ? bi : (floatN)(0.0f);
    }
    *frame = identity ? path_frame[path].xyz : frame_any(wo_w);
  }
}

#if STOKES_POLARISATION
/* 1: the path goes on (its next ray is set); 0: it ended here. */
inline int shade_pol_vertex(const int family, int path, WAVEFRONT_PARAMS) {
  ShadePoint sp;
  shade_point(path, &sp, WAVEFRONT_ARGS);
  const uint flags = sp.flags;
  const DeviceMaterial m = sp.m;
  const float3 wo_w = sp.wo_w, wo = sp.wo;
  const Vertex v = sp.v;

  float pa[STOKES_NWL], pb[STOKES_NWL];
  floatN rx[STOKES_ROWS], ry[STOKES_ROWS], rz[STOKES_ROWS], rw[STOKES_ROWS];
  float3 frame;
  rows_loadN(path, flags, path_beta, path_row, path_frame, wo_w, rx, ry, rz, rw, &frame);

  const int dispersive = material_lanes(family, &m, spectra, sp.lambda, v.entering, pa, pb);
  if (family == MATERIAL_DIFFUSE) texture_reflectance(&m, sp.tri, hit[path], sp.depth, dot(wo_w, v.ng), sp.lambda, pa,
                                                     TEXTURE_ARGS, TEXTURE_LOD_ARGS);
  if (family == MATERIAL_DIFFUSE) vertex_colour(&m, sp.tri, hit[path].y, hit[path].z, sp.lambda, pa, VERTEX_COLOUR_ARGS);
  float alive[STOKES_NWL];
  vstoreN(rx[0], 0, alive);
  const int single_lane = single_lane_of(flags, alive);
  if (single_lane == -2) return 0;
  if (family == MATERIAL_CONDUCTOR) /* a base colour texture's metal (material_textures.h) */
    conductor_texture_lanes(&m, sp.tri, hit[path], sp.depth, dot(wo_w, v.ng), sp.lambda, pa, pb, TEXTURE_ARGS,
                            TEXTURE_LOD_ARGS);

  const float alpha = m.roughness;
  const int delta_only = family != MATERIAL_DIFFUSE && alpha < SMOOTH_ALPHA;

  /* ---- next-event estimation: unpolarised light through the vertex's Mueller matrix ---- */
  {
    LightSample ls;
    if (!delta_only && shade_light_sample(&sp, &ls, WAVEFRONT_ARGS)) {
      const float3 wi = to_local(&v, ls.wi);
      const float gcos = dot(ls.wi, v.ng);
      float scale[STOKES_NWL], pdf_lane[STOKES_NWL];
      float3 wm[STOKES_NWL];
      int transmitted = 0;
      if (family == MATERIAL_DIFFUSE) {
        const int ok = wi.z > 0.0f && gcos > 0.0f;
        for (int k = 0; k < STOKES_NWL; ++k) {
          scale[k] = ok ? pa[k] * (1.0f / STOKES_PI) : 0.0f;
          wm[k] = (float3)(0.0f, 0.0f, 1.0f);
          pdf_lane[k] = cosine_hemisphere_pdf(wi.z);
        }
      } else if (family == MATERIAL_CONDUCTOR) {
        float s1, pdf;
        float3 m1;
        const int ok = conductor_eval_geometry(wo, wi, alpha, &s1, &m1, &pdf) && gcos > 0.0f;
        for (int k = 0; k < STOKES_NWL; ++k) {
          scale[k] = ok ? s1 : 0.0f;
          wm[k] = m1;
          pdf_lane[k] = pdf;
        }
      } else {
        transmitted = dielectric_eval_geometry(wo, wi, alpha, pa, single_lane, scale, wm, pdf_lane);
        if ((wi.z > 0.0f) != (gcos > 0.0f))
          for (int k = 0; k < STOKES_NWL; ++k) scale[k] = 0.0f;
      }
      float contrib[STOKES_ROWS][STOKES_NWL];
      int any = 0;
      const float cos_i = fabs(wi.z);
      /* one (micro)normal for every lane unless this is a dispersive refraction: then the
       * frame rotation is computed once */
      const int shared_wm = !transmitted || !dispersive;
      MuellerMatrix rot_shared;
      if (shared_wm && family != MATERIAL_DIFFUSE) {
        const float3 s = frame_s(to_world(&v, wm[single_lane >= 0 ? single_lane : 0]), wo_w);
        rot_shared = mueller_rotate_frame_between(s, frame, wo_w);
      }
      if (family == MATERIAL_DIFFUSE || (shared_wm && !(ls.dolp > 0.0f))) {
        /* unpolarised light and one (micro)normal: column 0 of the Mueller matrix, (F0, F1, 0, 0),
         * and the rows, for the lanes as vectors */
        float cm[STOKES_NWL];
        for (int k = 0; k < STOKES_NWL; ++k)
          cm[k] = scale[k] == 0.0f
                      ? 0.0f
                      : scale[k] * cos_i * (ls.delta ? 1.0f : power_heuristic(ls.pdf, pdf_lane[k])) / ls.pdf * ls.Le.v[k];
        const floatN common = vloadN(0, cm);
        const intN dead = vloadN(0, scale) == 0.0f;
        floatN f0 = (floatN)(1.0f), f1 = (floatN)(0.0f);
        float c2 = 1.0f, s2 = 0.0f;
        if (family != MATERIAL_DIFFUSE) {
          const int k0 = single_lane >= 0 ? single_lane : 0;
          const float dm = dot(wo, wm[k0]);
          c2 = rot_shared.r[1].y;
          s2 = rot_shared.r[1].z;
          if (transmitted) { /* a constant index: one matrix */
            const MuellerMatrix M = mueller_fresnel_transmission(dm, pa[k0]);
            f0 = (floatN)(M.r[0].x);
            f1 = (floatN)(M.r[1].x);
          } else {
            cfloatN rsN, rpN;
            fresnel_reflection_amplitudesN(dm, vloadN(0, pa), vloadN(0, pb), &rsN, &rpN);
            const floatN fs = rsN.re * rsN.re + rsN.im * rsN.im, fp = rpN.re * rpN.re + rpN.im * rpN.im;
            f0 = 0.5f * (fs + fp);
            f1 = 0.5f * (fs - fp);
          }
        }
        for (int c = 0; c < STOKES_ROWS; ++c) {
          floatN t;
          if (family == MATERIAL_DIFFUSE) /* depolarising: only S0 of the light counts */
            t = rx[c] * common;
          else /* (row · R(θ)) · column 0 */
            t = (rx[c] * f0 + (c2 * ry[c] - s2 * rz[c]) * f1) * common;
          vstoreN(select(t, (floatN)(0.0f), dead), 0, contrib[c]);
        }
        any = lanes_any_positive(vloadN(0, contrib[0]));
      } else {
      float4 row[STOKES_ROWS][STOKES_NWL]; /* polarised light, or a dispersive refraction: lane by lane */
      for (int c = 0; c < STOKES_ROWS; ++c) ROWS_JOIN_(rx[c], ry[c], rz[c], rw[c], (float*)&row[c][0]);
      for (int k = 0; k < STOKES_NWL; ++k) {
        for (int c = 0; c < STOKES_ROWS; ++c) contrib[c][k] = 0.0f;
        if (scale[k] == 0.0f) continue;
        const float w = ls.delta ? 1.0f : power_heuristic(ls.pdf, pdf_lane[k]);
        const float common = scale[k] * cos_i * w / ls.pdf * ls.Le.v[k];
        if (family == MATERIAL_DIFFUSE) { /* depolarising: only S0 of the light counts */
          for (int c = 0; c < STOKES_ROWS; ++c) contrib[c][k] = row[c][k].x * common;
          any |= contrib[0][k] > 0.0f;
          continue;
        }
        MuellerMatrix rot = rot_shared;
        if (!shared_wm) rot = mueller_rotate_frame_between(frame_s(to_world(&v, wm[k]), wo_w), frame, wo_w);
        const float dm = dot(wo, wm[k]);
        if (ls.dolp > 0.0f) {
          /* polarised light (the sky, lights.h): its Stokes vector (1, q, u, 0) in the incident
           * wave's s/p frame (x = s, y = (−wi) × s: mueller.h conventions 1 and 6) through
           * the whole Fresnel matrix */
          const float3 sv = frame_s(to_world(&v, wm[k]), wo_w);
          const float3 yv = cross(-ls.wi, sv);
          const float psi = atan2(dot(ls.evec, yv), dot(ls.evec, sv));
          const Stokes S = (Stokes)(1.0f, ls.dolp * cos(2.0f * psi), ls.dolp * sin(2.0f * psi), 0.0f);
          const MuellerMatrix M =
              transmitted ? mueller_fresnel_transmission(dm, pa[k]) : mueller_fresnel_reflection(dm, (cfloat)(pa[k], pb[k]));
          const Stokes MS = mueller_apply(&M, S);
          for (int c = 0; c < STOKES_ROWS; ++c) {
            const float4 rs = row_times_matrix(row[c][k], &rot);
            contrib[c][k] = dot(rs, MS) * common;
          }
          any |= contrib[0][k] > 0.0f;
          continue;
        }
        /* unpolarised light: only column 0 of the Mueller matrix */
        float2 col;
        if (transmitted) {
          const MuellerMatrix M = mueller_fresnel_transmission(dm, pa[k]);
          col = (float2)(M.r[0].x, M.r[1].x);
        } else {
          col = fresnel_reflection_column0(dm, (cfloat)(pa[k], pb[k]));
        }
        for (int c = 0; c < STOKES_ROWS; ++c) {
          const float4 rs = row_times_matrix(row[c][k], &rot);
          contrib[c][k] = (rs.x * col.x + rs.y * col.y) * common;
        }
        any |= contrib[0][k] > 0.0f;
      }
      }
      if (any) shadow_send(&ls, v.p, v.ng, gcos, path, STOKES_ROWS, &contrib[0][0], WAVEFRONT_ARGS);
    }
  }

  /* ---- BSDF sampling: the direction as in the plain state, the weight as a matrix ---- */
  BsdfSample bs;
  const float2 ub = shade_pair(&sp, DIM_BSDF_U);
  const float u1 = ub.x, u2 = ub.y;
  int ok;
  if (family == MATERIAL_DIFFUSE)
    ok = diffuse_sample(pa, u1, u2, &bs);
  else if (family == MATERIAL_CONDUCTOR)
    ok = conductor_sample_lobe(wo, alpha, pa, pb, u1, u2, 0, &bs);
  else
    ok = dielectric_sample(wo, alpha, pa, single_lane, dispersive, u1, u2, shade_uniform(&sp, DIM_BSDF_LOBE),
                           shade_uniform(&sp, DIM_BSDF_LANE), &bs);
  if (!ok) return 0;
  const float3 wi_w = normalize(to_world(&v, bs.wi));
  const float gcos = dot(wi_w, v.ng);
  if ((gcos > 0.0f) == (bs.transmitted != 0)) return 0;
  const float3 wm_w = normalize(to_world(&v, bs.wm));
  const float dm = dot(wo, bs.wm);
  const float3 s = family == MATERIAL_DIFFUSE ? frame_any(wi_w) : frame_s(wm_w, wo_w);
  const MuellerMatrix rot = mueller_rotate_frame_between(s, frame, wo_w);
  const float c2 = rot.r[1].y, s2 = rot.r[1].z; /* R(θ) of convention 4 */
  /* Every Fresnel matrix here has the form of mueller_from_amplitudes, [A B 0 0; B A 0 0;
   * 0 0 C −D; 0 0 D C]: its four entries per lane, times the lane's scale, as vectors. A
   * dielectric of constant index has one matrix for every lane; otherwise the reflection
   * amplitudes of every lane at once (one microfacet, one angle). */
  const floatN scale = vloadN(0, bs.scale);
  floatN A, B, C, D;
  if (family == MATERIAL_DIFFUSE) { /* the depolariser: every row keeps its S0 entry */
    A = scale;
    B = C = D = (floatN)(0.0f);
  } else if (family == MATERIAL_DIELECTRIC && !dispersive) {
    const MuellerMatrix M_all =
        bs.transmitted ? mueller_fresnel_transmission(dm, pa[0]) : mueller_fresnel_reflection(dm, (cfloat)(pa[0], 0.0f));
    A = M_all.r[0].x * scale;
    B = M_all.r[0].y * scale;
    C = M_all.r[2].z * scale;
    D = M_all.r[3].z * scale;
  } else if (!bs.transmitted) {
    cfloatN rsN, rpN;
    fresnel_reflection_amplitudesN(dm, vloadN(0, pa), vloadN(0, pb), &rsN, &rpN);
    const floatN fs = rsN.re * rsN.re + rsN.im * rsN.im, fp = rpN.re * rpN.re + rpN.im * rpN.im;
    A = 0.5f * (fs + fp) * scale;
    B = 0.5f * (fs - fp) * scale;
    C = (rsN.re * rpN.re + rsN.im * rpN.im) * scale;
    D = (rsN.re * rpN.im - rsN.im * rpN.re) * scale;
  } else { /* a dispersive refraction: a matrix per lane */
    float a[STOKES_NWL], b[STOKES_NWL], cc[STOKES_NWL], d[STOKES_NWL];
    for (int k = 0; k < STOKES_NWL; ++k) {
      const MuellerMatrix M = mueller_fresnel_transmission(dm, pa[k]);
      a[k] = M.r[0].x;
      b[k] = M.r[0].y;
      cc[k] = M.r[2].z;
      d[k] = M.r[3].z;
    }
    A = vloadN(0, a) * scale;
    B = vloadN(0, b) * scale;
    C = vloadN(0, cc) * scale;
    D = vloadN(0, d) * scale;
  }
  const intN dead = scale == 0.0f;
  for (int c = 0; c < STOKES_ROWS; ++c) {
    const floatN x = rx[c], y = ry[c], z = rz[c], w = rw[c];
    if (family == MATERIAL_DIFFUSE) {
      rx[c] = select(x * A, (floatN)(0.0f), dead);
      ry[c] = rz[c] = rw[c] = (floatN)(0.0f);
    } else {
      /* row · R(θ), then · M */
      const floatN yr = c2 * y - s2 * z, zr = s2 * y + c2 * z;
      rx[c] = select(A * x + B * yr, (floatN)(0.0f), dead);
      ry[c] = select(B * x + A * yr, (floatN)(0.0f), dead);
      rz[c] = select(C * zr + D * w, (floatN)(0.0f), dead);
      rw[c] = select(C * w - D * zr, (floatN)(0.0f), dead);
    }
  }
  const float maxr = fmax(0.0f, lanes_max(rx[0]));
  if (!(maxr > 0.0f)) return 0;
  const float eta_scale = eta_scale_after(path_eta_scale[path], bs.transmitted,
                                          pa[bs.kept_lane >= 0 ? bs.kept_lane : max(single_lane, 0)]);
  const float rr = roulette_weight(sp.depth, maxr, eta_scale, shade_uniform(&sp, DIM_ROULETTE));
  if (rr == 0.0f) return 0;
  for (int c = 0; c < STOKES_ROWS; ++c)
    ROWS_JOIN_(rx[c] * rr, ry[c] * rr, rz[c] * rr, rw[c] * rr, (global float*)&path_row[COMP(c, 0, path)]);
  path_eta_scale[path] = eta_scale;
  path_frame[path] = (float4)(s, 0.0f);
  path_continue_from(path, &sp, wi_w, gcos, bs.pdf, flags_after_sample(flags, bs.delta, bs.kept_lane) | PATH_FLAG_POLARISED,
                     WAVEFRONT_ARGS);
  return 1;
}

#endif

/* Sheets: the ray goes straight on, its light filtered by the element (1: it goes on). The element's
 * frame is its axis projected onto the sheet and then onto the plane ⊥ the ray. */
inline int sheet_vertex(const int family /* unused: sheets are one family */, int path, WAVEFRONT_PARAMS) {
  const uint depth = path_depth[path];
  uint flags = path_flags[path];
  const float4 d4 = ray_d[path], h = hit[path];
  const uint4 tri = triangles[as_int(h.w)];
  const DeviceMaterial m = materials[tri.w];
  const float3 d = d4.xyz, wo_w = -d;
  const float3 p0 = positions[tri.x].xyz, p1 = positions[tri.y].xyz, p2 = positions[tri.z].xyz;
  const float3 p = (1.0f - h.y - h.z) * p0 + h.y * p1 + h.z * p2;
  const float3 ng = normalize(cross(p1 - p0, p2 - p0));
  float lambda[STOKES_NWL];
  for (int k = 0; k < STOKES_NWL; ++k) lambda[k] = path_lambda[LANE(k, path)];
  float maxv = 0.0f;
#if STOKES_POLARISATION
  if (m.type != MATERIAL_FILTER || (flags & PATH_FLAG_POLARISED)) {
    float4 row[STOKES_ROWS][STOKES_NWL];
    float3 frame;
    rows_load(path, pool, flags, path_beta, path_row, path_frame, wo_w, row, &frame);
    const float3 axis = (float3)(m.axis[0], m.axis[1], m.axis[2]);
    const float3 on_sheet = axis - dot(axis, ng) * ng;
    float3 xe = on_sheet - dot(on_sheet, wo_w) * wo_w;
    xe = dot(xe, xe) > 1e-12f ? normalize(xe) : frame_any(wo_w);
    const MuellerMatrix rot = mueller_rotate_frame_between(xe, frame, wo_w);
    for (int k = 0; k < STOKES_NWL; ++k) {
      const MuellerMatrix M = sheet_mueller(&m, spectra, lambda[k]);
      for (int c = 0; c < STOKES_ROWS; ++c) {
        const float4 re = row_times_matrix(row[c][k], &rot);
        row[c][k] = row_times_matrix(re, &M);
      }
      maxv = fmax(maxv, row[0][k].x);
    }
    rows_store(path, pool, path_row, row);
    path_frame[path] = (float4)(xe, 0.0f);
    flags |= PATH_FLAG_POLARISED;
  } else
#endif
  {
    for (int k = 0; k < STOKES_NWL; ++k) {
      const float b = path_beta[LANE(k, path)] * sheet_unpolarised(&m, spectra, lambda[k]);
      path_beta[LANE(k, path)] = b;
      maxv = fmax(maxv, b);
    }
  }
  if (!(maxv > 0.0f)) return 0;
  path_flags[path] = flags | PATH_FLAG_THROUGH_SHEET;
  path_depth[path] = depth + 1;
  ray_o[path] = (float4)(offset_ray_origin(p, dot(d, ng) > 0.0f ? ng : -ng), 0.0f);
  return 1;
}

#include "plastic_polarised.h" /* the plastic family's vertex (SHADE_POL_PLASTIC), after rows_load */

#endif

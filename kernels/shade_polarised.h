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
  float4 row[STOKES_ROWS][STOKES_NWL];
  float3 frame;
  rows_load(path, pool, flags, path_beta, path_row, path_frame, wo_w, row, &frame);

  const int dispersive = material_lanes(family, &m, spectra, sp.lambda, v.entering, pa, pb);
  if (family == MATERIAL_DIFFUSE) texture_reflectance(&m, sp.tri, hit[path], sp.depth, dot(wo_w, v.ng), sp.lambda, pa,
                                                     TEXTURE_ARGS, TEXTURE_LOD_ARGS);
  if (family == MATERIAL_DIFFUSE) vertex_colour(&m, sp.tri, hit[path].y, hit[path].z, sp.lambda, pa, VERTEX_COLOUR_ARGS);
  float alive[STOKES_NWL];
  for (int k = 0; k < STOKES_NWL; ++k) alive[k] = row[0][k].x;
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
    ok = conductor_sample(wo, alpha, pa, pb, u1, u2, &bs);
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
  /* a dielectric of constant index has one Fresnel matrix for every lane */
  const int one_matrix = family == MATERIAL_DIELECTRIC && !dispersive;
  MuellerMatrix rot_M; /* then R(θ) · M once, not per lane and row */
  if (one_matrix) {
    const MuellerMatrix M_all =
        bs.transmitted ? mueller_fresnel_transmission(dm, pa[0]) : mueller_fresnel_reflection(dm, (cfloat)(pa[0], 0.0f));
    rot_M = mueller_mul(&rot, &M_all);
  }
  /* otherwise the reflection amplitudes of every lane at once (one microfacet, one angle) */
  float rs_re[STOKES_NWL], rs_im[STOKES_NWL], rp_re[STOKES_NWL], rp_im[STOKES_NWL];
  if (family != MATERIAL_DIFFUSE && !bs.transmitted && !one_matrix) {
    cfloatN rsN, rpN;
    fresnel_reflection_amplitudesN(dm, vloadN(0, pa), vloadN(0, pb), &rsN, &rpN);
    vstoreN(rsN.re, 0, rs_re);
    vstoreN(rsN.im, 0, rs_im);
    vstoreN(rpN.re, 0, rp_re);
    vstoreN(rpN.im, 0, rp_im);
  }
  float maxr = 0.0f;
  for (int k = 0; k < STOKES_NWL; ++k) {
    if (bs.scale[k] == 0.0f) {
      for (int c = 0; c < STOKES_ROWS; ++c) row[c][k] = (float4)(0.0f);
      continue;
    }
    if (family == MATERIAL_DIFFUSE) { /* the depolariser: every row keeps its S0 entry */
      for (int c = 0; c < STOKES_ROWS; ++c) row[c][k] = (float4)(row[c][k].x * bs.scale[k], 0.0f, 0.0f, 0.0f);
    } else {
      if (one_matrix) {
        for (int c = 0; c < STOKES_ROWS; ++c) row[c][k] = row_times_matrix(row[c][k], &rot_M) * bs.scale[k];
      } else {
        const MuellerMatrix M = bs.transmitted ? mueller_fresnel_transmission(dm, pa[k])
                                               : mueller_from_amplitudes((cfloat)(rs_re[k], rs_im[k]),
                                                                         (cfloat)(rp_re[k], rp_im[k]), 1.0f);
        for (int c = 0; c < STOKES_ROWS; ++c) {
          const float4 rs = row_times_matrix(row[c][k], &rot);
          row[c][k] = row_times_matrix(rs, &M) * bs.scale[k];
        }
      }
    }
    maxr = fmax(maxr, row[0][k].x);
  }
  if (!(maxr > 0.0f)) return 0;
  const float eta_scale = eta_scale_after(path_eta_scale[path], bs.transmitted,
                                          pa[bs.kept_lane >= 0 ? bs.kept_lane : max(single_lane, 0)]);
  const float rr = roulette_weight(sp.depth, maxr, eta_scale, shade_uniform(&sp, DIM_ROULETTE));
  if (rr == 0.0f) return 0;
  for (int c = 0; c < STOKES_ROWS; ++c)
    for (int k = 0; k < STOKES_NWL; ++k) row[c][k] *= rr;
  rows_store(path, pool, path_row, row);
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

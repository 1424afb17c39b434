/* A plastic vertex (kernels/plastic.h) in the polarised path state (SHADE_POL_PLASTIC: the
 * scene polarises and polarisation is on), with its full Mueller matrices: the coating's
 * Fresnel reflection at the (micro)normal, in the s frame of the plane of reflection, plus
 * the diffuse lobe's rank-one matrix ρ t t / (π η² (1 − ρ Fdr)) · a bᵀ, a = (1, δ(μo), 0, 0)
 * in the s/p frame of the exit plane (the shading normal and wo), b = (1, δ(μi), 0, 0) in
 * that of the entry plane (the normal and wi). The new ray's frame is the reflection's s
 * (rough coatings, whose two lobes add at every direction; b is turned into it) or, for a
 * smooth coating's diffuse sample, the entry plane's s. The rows and frames follow
 * shade_polarised.h (rows_load, mueller.h conventions). */
#ifndef STOKES_PLASTIC_POLARISED_H
#define STOKES_PLASTIC_POLARISED_H

#include "shade_common.h"
#include "sampling.h"
#include "mueller.h"
#include "fresnel_polarised.h"
#include "plastic.h"
#include "roulette.h"

#if STOKES_POLARISATION
/* 1: the path goes on (its next ray is set); 0: it ended here. rows_load, rows_store:
 * shade_polarised.h, which includes this file after them. */
inline int plastic_pol_vertex(const int family /* MATERIAL_PLASTIC */, int path, WAVEFRONT_PARAMS) {
  ShadePoint sp;
  shade_point(path, &sp, WAVEFRONT_ARGS);
  const uint flags = sp.flags;
  const float3 wo_w = sp.wo_w, wo = sp.wo;
  const Vertex v = sp.v;
  float4 row[STOKES_ROWS][STOKES_NWL];
  float3 frame;
  rows_load(path, pool, flags, path_beta, path_row, path_frame, wo_w, row, &frame);
  float rho[STOKES_NWL];
  plastic_lanes(spectra, &sp.m, sp.lambda, rho);
  texture_reflectance(&sp.m, sp.tri, hit[path], sp.depth, dot(wo_w, v.ng), sp.lambda, rho, TEXTURE_ARGS, TEXTURE_LOD_ARGS);
  PlasticLobes L;
  plastic_lobes(spectra, &sp.m, wo, rho, &L);

  /* every row seen through the exit: σ_c = row_c · R(s_o → frame) · a (the diffuse lobe
   * meets the path's rows only through this scalar) */
  const float3 s_o = frame_s(v.ns, wo_w);
  float sigma[STOKES_ROWS][STOKES_NWL];
  {
    const MuellerMatrix rot_o = mueller_rotate_frame_between(s_o, frame, wo_w);
    for (int c = 0; c < STOKES_ROWS; ++c)
      for (int k = 0; k < STOKES_NWL; ++k) {
        const float4 r = row_times_matrix(row[c][k], &rot_o);
        sigma[c][k] = r.x + L.delta_o * r.y;
      }
  }

  /* ---- next-event estimation: unpolarised light, column 0 of each lobe's matrix ---- */
  {
    LightSample ls;
    if (shade_light_sample(&sp, &ls, WAVEFRONT_ARGS)) {
      const float3 wi = to_local(&v, ls.wi);
      const float gcos = dot(ls.wi, v.ng);
      float spec, diff, delta_i, pdf;
      float3 wm;
      plastic_eval_geometry(spectra, &sp.m, &L, wo, wi, &spec, &wm, &diff, &delta_i, &pdf);
      if (gcos > 0.0f && (spec > 0.0f || diff > 0.0f)) {
        const float w = ls.delta ? 1.0f : power_heuristic(ls.pdf, pdf);
        const float common = fabs(wi.z) * w / ls.pdf;
        float2 col = (float2)(0.0f);
        MuellerMatrix rot;
        if (spec > 0.0f) {
          col = fresnel_reflection_column0(dot(wo, wm), (cfloat)(L.eta, 0.0f)) * spec;
          rot = mueller_rotate_frame_between(frame_s(to_world(&v, wm), wo_w), frame, wo_w);
        }
        float contrib[STOKES_ROWS][STOKES_NWL];
        int any = 0;
        for (int k = 0; k < STOKES_NWL; ++k) {
          const float d = diff * L.kd[k], le = common * ls.Le.v[k];
          for (int c = 0; c < STOKES_ROWS; ++c) {
            float x = sigma[c][k] * d;
            if (spec > 0.0f) {
              const float4 rs = row_times_matrix(row[c][k], &rot);
              x += rs.x * col.x + rs.y * col.y;
            }
            contrib[c][k] = x * le;
          }
          any |= contrib[0][k] > 0.0f;
        }
        if (any) shadow_send(&ls, v.p, v.ng, gcos, path, STOKES_ROWS, &contrib[0][0], WAVEFRONT_ARGS);
      }
    }
  }

  /* ---- BSDF sampling: the direction as in the plain state, the weight as matrices ---- */
  PlasticSample ps;
  const float2 ub = shade_pair(&sp, DIM_BSDF_U);
  if (!plastic_sample(spectra, &sp.m, &L, wo, ub.x, ub.y, shade_uniform(&sp, DIM_BSDF_LOBE), &ps)) return 0;
  const float3 wi_w = normalize(to_world(&v, ps.wi));
  const float gcos = dot(wi_w, v.ng);
  if (!(gcos > 0.0f)) return 0;
  const int has_spec = ps.spec > 0.0f;
  /* the new frame: the reflection's s, or the entry plane's for a diffuse-only sample */
  const float3 s_i = frame_s(v.ns, wi_w);
  const float3 s_new = has_spec ? frame_s(normalize(to_world(&v, ps.wm)), wo_w) : s_i;
  MuellerMatrix rot_M; /* R(s_new → frame) · M_R: the specular lobe's matrix for the row */
  if (has_spec) {
    const MuellerMatrix rot = mueller_rotate_frame_between(s_new, frame, wo_w);
    const MuellerMatrix M = mueller_fresnel_reflection(dot(wo, ps.wm), (cfloat)(L.eta, 0.0f));
    rot_M = mueller_mul(&rot, &M);
  }
  /* b in the new frame: bᵀ · R(s_new → s_i) for light travelling along −wi_w */
  float4 b = (float4)(1.0f, ps.delta_i, 0.0f, 0.0f);
  if (has_spec && ps.diff > 0.0f) {
    const MuellerMatrix rot_i = mueller_rotate_frame_between(s_new, s_i, -wi_w);
    b = row_times_matrix(b, &rot_i);
  }
  float maxr = 0.0f;
  for (int k = 0; k < STOKES_NWL; ++k) {
    const float d = ps.diff * L.kd[k];
    for (int c = 0; c < STOKES_ROWS; ++c) {
      float4 r = (sigma[c][k] * d) * b;
      if (has_spec) r += row_times_matrix(row[c][k], &rot_M) * ps.spec;
      row[c][k] = r;
    }
    maxr = fmax(maxr, row[0][k].x);
  }
  if (!(maxr > 0.0f)) return 0;
  const float eta_scale = path_eta_scale[path];
  const float rr = roulette_weight(sp.depth, maxr, eta_scale, shade_uniform(&sp, DIM_ROULETTE));
  if (rr == 0.0f) return 0;
  for (int c = 0; c < STOKES_ROWS; ++c)
    for (int k = 0; k < STOKES_NWL; ++k) row[c][k] *= rr;
  rows_store(path, pool, path_row, row);
  path_frame[path] = (float4)(s_new, 0.0f);
  path_continue_from(path, &sp, wi_w, gcos, ps.pdf, flags_after_sample(flags, ps.delta, -1) | PATH_FLAG_POLARISED,
                     WAVEFRONT_ARGS);
  return 1;
}
#endif

#endif

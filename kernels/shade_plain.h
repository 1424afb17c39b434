/* A path vertex in the plain path state (shade.cl's kernels, trace.cl's path kernel): next-
 * event estimation (a light sample, MIS-weighted, its shadow ray sent: shade_common.h),
 * the BSDF sample for the next ray and Russian roulette. The skeleton is shade_common.h;
 * the family is a literal constant, so the compiler keeps only that family's code. The
 * throughput is a spectral filter. */
#ifndef STOKES_SHADE_PLAIN_H
#define STOKES_SHADE_PLAIN_H

#include "shade_common.h"
#include "sampling.h"
#include "spectrum_table.h"
#include "spectral.h"
#include "bsdf.h"
#include "texture.h"
#include "roulette.h"

/* 1: the path goes on (its next ray is set); 0: it ended here. Forced inline (unlike the
 * other vertex functions, config.h): each family's case of trace.cl's shade_here gets its own
 * copy with only that family's code, where PoCL had kept one function testing the family at
 * run time (the Cornell box's path kernel about 4 % faster, its cold compile about 6 % longer;
 * with --polarization off, three copies: metals_glass's cold compile about 5 % longer). */
STOKES_INLINE int shade_vertex(const int family, int path, WAVEFRONT_PARAMS) {
  ShadePoint sp;
  shade_point(path, &sp, WAVEFRONT_ARGS);
  const Vertex v = sp.v;
  const float3 wo = sp.wo;
  float pa[STOKES_NWL], pb[STOKES_NWL];
  SpectralFilter beta = filter_load(path_beta, path); /* the throughput */
  /* per-lane material parameters: pa/pb = reflectance | (n, k) | eta */
  const int dispersive = material_lanes(family, &sp.m, spectra, sp.lambda, v.entering, pa, pb);
  if (family == MATERIAL_DIFFUSE) texture_reflectance(&sp.m, sp.tri, hit[path], sp.depth, dot(sp.wo_w, sp.v.ng), sp.lambda, pa,
                                                     TEXTURE_ARGS, TEXTURE_LOD_ARGS);
  if (family == MATERIAL_DIFFUSE) vertex_colour(&sp.m, sp.tri, hit[path].y, hit[path].z, sp.lambda, pa, VERTEX_COLOUR_ARGS);
  const int single_lane = single_lane_of(sp.flags, beta.v);
  if (single_lane == -2) return 0; /* a dispersed path with nothing left */
  if (family == MATERIAL_CONDUCTOR) /* a base colour texture's metal (material_textures.h) */
    conductor_texture_lanes(&sp.m, sp.tri, hit[path], sp.depth, dot(sp.wo_w, sp.v.ng), sp.lambda, pa, pb, TEXTURE_ARGS,
                            TEXTURE_LOD_ARGS);
  const float alpha = sp.m.roughness;
  const int delta_only = family != MATERIAL_DIFFUSE && alpha < SMOOTH_ALPHA;

  /* ---- next-event estimation ---- */
  LightSample ls;
  if (!delta_only && shade_light_sample(&sp, &ls, WAVEFRONT_ARGS)) {
    const float3 wi = to_local(&v, ls.wi);
    const float gcos = dot(ls.wi, v.ng);
    float f[STOKES_NWL], pdf_lane[STOKES_NWL];
    int ok;
    if (family == MATERIAL_DIFFUSE) {
      diffuse_eval(wi, pa, f, pdf_lane);
      ok = gcos > 0.0f;
    } else if (family == MATERIAL_CONDUCTOR) {
      float pdf;
      conductor_eval(wo, wi, alpha, pa, pb, f, &pdf);
      vstoreN((floatN)(pdf), 0, pdf_lane);
      ok = gcos > 0.0f;
    } else {
      dielectric_eval(wo, wi, alpha, pa, single_lane, f, pdf_lane);
      ok = (wi.z > 0.0f) == (gcos > 0.0f);
    }
    /* the light sample through this vertex's BSDF (MIS-weighted, over its pdf), then
     * through the path's throughput */
    SpectralFilter vertex;
    const floatN w = ls.delta ? (floatN)(1.0f) : power_heuristicN(ls.pdf, vloadN(0, pdf_lane));
    vstoreN(ok ? vloadN(0, f) * w * (fabs(wi.z) / ls.pdf) : (floatN)(0.0f), 0, vertex.v);
    const SpectralFilter through = filter_compose(&beta, &vertex);
    const SpectralLight contrib = filter_apply(&through, &ls.Le);
    if (!light_is_black(&contrib)) {
      shadow_send(&ls, v.p, v.ng, gcos, path, 1, contrib.v, WAVEFRONT_ARGS);
    }
  }

  /* ---- BSDF sampling for the next ray ---- */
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
  const int transmitted = bs.wi.z < 0.0f;
  if ((gcos > 0.0f) == transmitted) return 0; /* the shading normal sent it through the wrong side */

  SpectralFilter sampled; /* f·|cos θ|/pdf of the sampled direction */
  vstoreN(vloadN(0, bs.weight), 0, sampled.v);
  beta = filter_compose(&beta, &sampled);
  const float maxb = filter_max(&beta);
  if (!(maxb > 0.0f)) return 0;
  const float eta_scale = eta_scale_after(path_eta_scale[path], transmitted,
                                          pa[bs.kept_lane >= 0 ? bs.kept_lane : max(single_lane, 0)]);
  const float rr = roulette_weight(sp.depth, maxb, eta_scale, shade_uniform(&sp, DIM_ROULETTE));
  if (rr == 0.0f) return 0;
  filter_scale(&beta, rr);
  filter_store(path_beta, path, &beta);
  path_eta_scale[path] = eta_scale;
  uint nflags = flags_after_sample(sp.flags, bs.delta, bs.kept_lane);
  if (family == MATERIAL_DIFFUSE) nflags |= PATH_FLAG_DEPOLARISED;
  path_continue_from(path, &sp, wi_w, gcos, bs.pdf, nflags, WAVEFRONT_ARGS);
  return 1;
}

#include "plastic_shade.h" /* the plastic family's vertex (SHADE_PLASTIC) */

#endif

/* A plastic vertex (kernels/plastic.h) in the plain path state (SHADE_PLASTIC: built when
 * the polarised state is not, as the plain conductor and dielectric are): the first entry
 * of the material's Mueller matrices, i.e. the unpolarised Fresnel terms. The skeleton is
 * shade_plain.h's (shade_common.h: the set-up, the shadow ray, the continuation). */
#ifndef STOKES_PLASTIC_SHADE_H
#define STOKES_PLASTIC_SHADE_H

#include "shade_common.h"
#include "sampling.h"
#include "spectral.h"
#include "plastic.h"
#include "roulette.h"

/* 1: the path goes on (its next ray is set); 0: it ended here. */
inline int plastic_vertex(const int family /* MATERIAL_PLASTIC */, int path, WAVEFRONT_PARAMS) {
  ShadePoint sp;
  shade_point(path, &sp, WAVEFRONT_ARGS);
  const Vertex v = sp.v;
  const float3 wo = sp.wo;
  SpectralFilter beta = filter_load(path_beta, path);
  float rho[STOKES_NWL];
  plastic_lanes(spectra, &sp.m, sp.lambda, rho);
  texture_reflectance(&sp.m, sp.tri, hit[path], sp.depth, dot(sp.wo_w, v.ng), sp.lambda, rho, TEXTURE_ARGS, TEXTURE_LOD_ARGS);
  PlasticLobes L;
  plastic_lobes(spectra, &sp.m, wo, rho, &L);

  /* ---- next-event estimation ---- */
  LightSample ls;
  if (shade_light_sample(&sp, &ls, WAVEFRONT_ARGS)) {
    const float3 wi = to_local(&v, ls.wi);
    const float gcos = dot(ls.wi, v.ng);
    float f[STOKES_NWL], pdf;
    plastic_eval(spectra, &sp.m, &L, wo, wi, f, &pdf);
    SpectralFilter vertex;
    const float w = ls.delta ? 1.0f : power_heuristic(ls.pdf, pdf);
    vstoreN(gcos > 0.0f ? vloadN(0, f) * (w * fabs(wi.z) / ls.pdf) : (floatN)(0.0f), 0, vertex.v);
    const SpectralFilter through = filter_compose(&beta, &vertex);
    const SpectralLight contrib = filter_apply(&through, &ls.Le);
    if (!light_is_black(&contrib)) shadow_send(&ls, v.p, v.ng, gcos, path, 1, contrib.v, WAVEFRONT_ARGS);
  }

  /* ---- BSDF sampling for the next ray ---- */
  PlasticSample ps;
  const float2 ub = shade_pair(&sp, DIM_BSDF_U);
  if (!plastic_sample(spectra, &sp.m, &L, wo, ub.x, ub.y, shade_uniform(&sp, DIM_BSDF_LOBE), &ps)) return 0;
  const float3 wi_w = normalize(to_world(&v, ps.wi));
  const float gcos = dot(wi_w, v.ng);
  if (!(gcos > 0.0f)) return 0; /* the shading normal sent it below the surface */
  SpectralFilter sampled;
  plastic_sample_weight(&L, &ps, wo, sampled.v);
  beta = filter_compose(&beta, &sampled);
  const float maxb = filter_max(&beta);
  if (!(maxb > 0.0f)) return 0;
  const float eta_scale = path_eta_scale[path]; /* nothing refracts out of the vertex */
  const float rr = roulette_weight(sp.depth, maxb, eta_scale, shade_uniform(&sp, DIM_ROULETTE));
  if (rr == 0.0f) return 0;
  filter_scale(&beta, rr);
  filter_store(path_beta, path, &beta);
  path_continue_from(path, &sp, wi_w, gcos, ps.pdf, flags_after_sample(sp.flags, ps.delta, -1), WAVEFRONT_ARGS);
  return 1;
}

#endif

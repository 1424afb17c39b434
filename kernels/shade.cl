/* Wavefront stage 4, shade (plain path state): one kernel per material family over its
 * queue from the sort stage. Each path vertex does next-event estimation (a light
 * sample, MIS-weighted, queued as a shadow ray with its contribution), samples the
 * BSDF for the next ray, applies Russian roulette and queues the path for extension.
 * The three kernels share shade_vertex(); the family is a literal constant there, so
 * the compiler keeps only that family's code in each kernel. */
#include "path_args.h"
#include "rng.h"
#include "sample_dims.h"
#include "sampling.h"
#include "spectrum_table.h"
#include "spectral.h"
#include "lights.h"
#include "bsdf.h"
#include "vertex.h"
#include "roulette.h"


/* 1: the path goes on (queued for the next bounce); 0: it ended here. */
inline int shade_vertex(const int family, int path, WAVEFRONT_PARAMS) {
  const uint depth = path_depth[path];
  const uint flags = path_flags[path];
  const float4 o = ray_o[path], d4 = ray_d[path], h = hit[path];
  const int prim = as_int(h.w);
  const uint4 tri = triangles[prim];
  const DeviceMaterial m = materials[tri.w];
  const float3 wo_w = -d4.xyz;
  const Vertex v = vertex_make(positions, normals, tri, h, wo_w);
  const float3 wo = to_local(&v, wo_w);

  float lambda[STOKES_NWL], pa[STOKES_NWL], pb[STOKES_NWL];
  for (int k = 0; k < STOKES_NWL; ++k) lambda[k] = path_lambda[LANE(k, path)];
  SpectralFilter beta = filter_load(path_beta, pool, path); /* the throughput */
  /* per-lane material parameters: pa/pb = reflectance | (n, k) | eta */
  const int dispersive = material_lanes(family, &m, spectra, lambda, v.entering, pa, pb);
  int single_lane = -1;
  if (flags & PATH_FLAG_SINGLE_WAVELENGTH)
    for (int k = 0; k < STOKES_NWL; ++k)
      if (beta.v[k] != 0.0f) single_lane = k;
  if (single_lane < 0 && (flags & PATH_FLAG_SINGLE_WAVELENGTH)) return 0; /* nothing left */

  const uint key = rng_key(seed, path_pixel[path], path_sample[path]);
  const float alpha = m.roughness;
  const int delta_only = family != MATERIAL_DIFFUSE && alpha < SMOOTH_ALPHA;

  /* ---- next-event estimation ---- */
  if (!delta_only && light_count > 0) {
    LightSample ls;
    if (light_sample(lights, light_count, spectra, positions, triangles, v.p, lambda,
                     rng_uniform(key, DIM_VERTEX(depth, DIM_LIGHT_CHOICE)), rng_uniform(key, DIM_VERTEX(depth, DIM_LIGHT_U)),
                     rng_uniform(key, DIM_VERTEX(depth, DIM_LIGHT_V)), &ls)) {
      const float3 wi = to_local(&v, ls.wi);
      const float gcos = dot(ls.wi, v.ng);
      float f[STOKES_NWL], pdf_lane[STOKES_NWL];
      if (family == MATERIAL_DIFFUSE) {
        const float ok = (wi.z > 0.0f && gcos > 0.0f) ? 1.0f : 0.0f;
        for (int k = 0; k < STOKES_NWL; ++k) {
          f[k] = ok * pa[k] * (1.0f / STOKES_PI);
          pdf_lane[k] = cosine_hemisphere_pdf(wi.z);
        }
      } else if (family == MATERIAL_CONDUCTOR) {
        float pdf;
        conductor_eval(wo, wi, alpha, pa, pb, f, &pdf);
        const float ok = gcos > 0.0f ? 1.0f : 0.0f;
        for (int k = 0; k < STOKES_NWL; ++k) {
          f[k] *= ok;
          pdf_lane[k] = pdf;
        }
      } else {
        dielectric_eval(wo, wi, alpha, pa, single_lane, f, pdf_lane);
        const float ok = ((wi.z > 0.0f) == (gcos > 0.0f)) ? 1.0f : 0.0f;
        for (int k = 0; k < STOKES_NWL; ++k) f[k] *= ok;
      }
      /* the light sample through this vertex's BSDF (MIS-weighted, over its pdf), then
       * through the path's throughput */
      SpectralFilter vertex;
      const float cos_i = fabs(wi.z);
      const floatN w = ls.delta ? (floatN)(1.0f) : power_heuristicN(ls.pdf, vloadN(0, pdf_lane));
      vstoreN(vloadN(0, f) * w * (cos_i / ls.pdf), 0, vertex.v);
      const SpectralFilter through = filter_compose(&beta, &vertex);
      const SpectralLight contrib = filter_apply(&through, &ls.Le);
      const int any = !light_is_black(&contrib);
      if (any) {
        const int s = shadow_ray_push(&ls, v.p, v.ng, gcos, path, queue_counts, shadow_o, shadow_d, shadow_path);
        light_store_s0(shadow_contrib, pool, s, &contrib);
        for (int c = 1; c < STOKES_ROWS; ++c) /* unpolarised light through a plain path: S0 only */
          for (int k = 0; k < STOKES_NWL; ++k) shadow_contrib[COMP(c, k, s)] = 0.0f;
      }
    }
  }

  /* ---- BSDF sampling for the next ray ---- */
  BsdfSample bs;
  const float u1 = rng_uniform(key, DIM_VERTEX(depth, DIM_BSDF_U)), u2 = rng_uniform(key, DIM_VERTEX(depth, DIM_BSDF_V));
  int ok;
  if (family == MATERIAL_DIFFUSE) {
    bs.wi = sample_cosine_hemisphere((float3)(0.0f, 0.0f, 1.0f), u1, u2);
    bs.pdf = cosine_hemisphere_pdf(bs.wi.z);
    bs.delta = 0;
    bs.kept_lane = -1;
    for (int k = 0; k < STOKES_NWL; ++k) bs.weight[k] = pa[k];
    ok = bs.wi.z > 0.0f;
  } else if (family == MATERIAL_CONDUCTOR) {
    ok = conductor_sample(wo, alpha, pa, pb, u1, u2, &bs);
  } else {
    ok = dielectric_sample(wo, alpha, pa, single_lane, dispersive, u1, u2,
                           rng_uniform(key, DIM_VERTEX(depth, DIM_BSDF_LOBE)), rng_uniform(key, DIM_VERTEX(depth, DIM_BSDF_LANE)), &bs);
  }
  if (!ok) return 0;
  const float3 wi_w = normalize(to_world(&v, bs.wi));
  const float gcos = dot(wi_w, v.ng);
  const int transmitted = bs.wi.z < 0.0f;
  if ((gcos > 0.0f) == transmitted) return 0; /* the shading normal sent it through the wrong side */

  SpectralFilter sampled; /* f·|cos θ|/pdf of the sampled direction */
  for (int k = 0; k < STOKES_NWL; ++k) sampled.v[k] = bs.weight[k];
  beta = filter_compose(&beta, &sampled);
  const float maxb = filter_max(&beta);
  if (!(maxb > 0.0f)) return 0;
  const float eta_scale = eta_scale_after(path_eta_scale[path], transmitted,
                                          pa[bs.kept_lane >= 0 ? bs.kept_lane : max(single_lane, 0)]);
  const float rr = roulette_weight(depth, maxb, eta_scale, rng_uniform(key, DIM_VERTEX(depth, DIM_ROULETTE)));
  if (rr == 0.0f) return 0;
  filter_scale(&beta, rr);
  filter_store(path_beta, pool, path, &beta);
  path_eta_scale[path] = eta_scale;
  uint nflags = flags & ~(PATH_FLAG_SPECULAR | PATH_FLAG_THROUGH_SHEET);
  if (bs.delta) nflags |= PATH_FLAG_SPECULAR;
  if (bs.kept_lane >= 0) nflags |= PATH_FLAG_SINGLE_WAVELENGTH;
  if (family == MATERIAL_DIFFUSE) nflags |= PATH_FLAG_DEPOLARISED;
  path_flags[path] = nflags;
  path_prev_pdf[path] = bs.pdf;
  path_depth[path] = depth + 1;
  ray_o[path] = (float4)(offset_ray_origin(v.p, gcos > 0.0f ? v.ng : -v.ng), 0.0f);
  ray_d[path] = (float4)(wi_w, INFINITY);
  PATH_CONTINUE(path);
  return 1;
}

#define SHADE_KERNEL(name, family, queue)                          \
  kernel void name(WAVEFRONT_PARAMS) {                             \
    const int i = get_global_id(0);                                \
    if (i >= queue_counts[QUEUE_SHADE + queue]) return;            \
    const int path = SHADE_QUEUE(queue)[i];                        \
    if (!shade_vertex(family, path, WAVEFRONT_ARGS)) PATH_FINISH(path); \
  }

SHADE_KERNEL(shade_diffuse, MATERIAL_DIFFUSE, SHADE_DIFFUSE)
SHADE_KERNEL(shade_conductor, MATERIAL_CONDUCTOR, SHADE_CONDUCTOR)
SHADE_KERNEL(shade_dielectric, MATERIAL_DIELECTRIC, SHADE_DIELECTRIC)

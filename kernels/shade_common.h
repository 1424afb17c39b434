/* What every vertex function does around its BSDF, written once: the vertex set-up (the
 * hit point, its material and shading frame, the path's wavelengths and sample stream),
 * the light sample of next-event estimation and its shadow ray (traced or queued), and the
 * continuation (flags, the sample's pdf for MIS at the next emitter hit, the next ray).
 * Only the throughput algebra differs between the plain (spectral filter, shade_plain.h),
 * polarised (Mueller rows + frame, shade_polarised.h) and fluorescent (column + crosstalk,
 * shade_fluorescent.h) vertices; Russian roulette is roulette.h. */
#ifndef STOKES_SHADE_COMMON_H
#define STOKES_SHADE_COMMON_H

#ifndef STOKES_PATH_KERNEL
#define STOKES_PATH_KERNEL 0 /* 1 in trace.cl, which defines it before any include */
#endif

#include "path_args.h"
#include "rng.h"
#include "sample_dims.h"
#include "lights.h"
#include "vertex.h"
#include "bvh_traversal.h"
#include "material_textures.h"

typedef struct {
  uint depth, flags;
  uint4 tri;               /* v0, v1, v2, material */
  DeviceMaterial m;
  float3 wo_w, wo;         /* toward where the path came from: world, local frame */
  Vertex v;
  SampleStream stream;     /* the pixel sample's stream (rng.h) */
  float lambda[STOKES_NWL];
} ShadePoint;

/* (filled through a pointer, not returned: a large struct returned by value is passed as a
 * noalias pointer, whose forced inlining leaves llvm.experimental.noalias.scope.decl calls
 * that Oclgrind 21.10 cannot run) */
STOKES_INLINE void shade_point(int path, ShadePoint* s, WAVEFRONT_PARAMS) {
  /* written into *s field by field: a local ShadePoint copied out at the end cost a 384-byte
   * memcpy per vertex, and the first reads of s->m after it stalled on store forwarding */
  s->depth = path_depth[path];
  s->flags = path_flags[path];
  const float4 h = hit[path];
  s->tri = triangles[as_int(h.w)];
  s->m = materials[s->tri.w];
  material_at(&s->m, s->tri, h.y, h.z, MATERIAL_AT_ARGS); /* material_textures.h, as sort_queue's */
  s->wo_w = -ray_d[path].xyz;
  s->v = vertex_make(positions, normals, s->tri, h, s->wo_w);
  normal_map(&s->m, s->tri, h, s->wo_w, &s->v, normals, tangents, TEXTURE_ARGS); /* texture.h */
  s->wo = to_local(&s->v, s->wo_w);
  s->stream = sample_stream(seed, path_pixel[path], path_sample[path]);
  vstoreN(vloadN(path, path_lambda), 0, s->lambda);
}

/* The uniform number `which` (sample_dims.h) of this vertex. */
STOKES_INLINE float shade_uniform(const ShadePoint* s, int which) { return sample_uniform(s->stream, DIM_VERTEX(s->depth, which)); }
/* The pair of uniform numbers `first`, `first` + 1 (a pair of sample_dims.h). */
STOKES_INLINE float2 shade_pair(const ShadePoint* s, int first) { return sample_pair(s->stream, DIM_VERTEX(s->depth, first) / 2); }

/* The lane a dispersed path still carries (PATH_FLAG_SINGLE_WAVELENGTH: the last lane with
 * a non-zero throughput in `alive`), -1 for a path that carries every lane, -2 for a
 * dispersed path that carries nothing any more. */
STOKES_INLINE int single_lane_of(uint flags, const float* alive) {
  if (!(flags & PATH_FLAG_SINGLE_WAVELENGTH)) return -1;
  int lane = -2;
  for (int k = 0; k < STOKES_NWL; ++k)
    if (alive[k] != 0.0f) lane = k;
  return lane;
}

/* Next-event estimation's light sample from this vertex (0: none). */
STOKES_INLINE int shade_light_sample(const ShadePoint* s, LightSample* ls, WAVEFRONT_PARAMS) {
  if (light_count == 0) return 0;
  const float2 u = shade_pair(s, DIM_LIGHT_U);
  return light_sample(lights, light_count, spectra, positions, triangles, s->v.p, s->lambda,
                      shade_uniform(s, DIM_LIGHT_CHOICE), u.x, u.y, ls, TEXTURE_ARGS);
}

/* The flags after a BSDF sample: the last-vertex bits replaced by this sample's. */
STOKES_INLINE uint flags_after_sample(uint flags, int delta, int kept_lane) {
  uint f = flags & ~(PATH_FLAG_SPECULAR | PATH_FLAG_THROUGH_SHEET);
  if (delta) f |= PATH_FLAG_SPECULAR;
  if (kept_lane >= 0) f |= PATH_FLAG_SINGLE_WAVELENGTH;
  return f;
}

/* The path goes on from this vertex along wi_w (world, unit; gcos = wi_w · ng decides the
 * side the next ray leaves from) with `flags`, the sample's solid-angle pdf and one more
 * bounce. Where it goes next is the caller's: a shade kernel queues it for the next
 * bounce (SHADE_QUEUE_KERNEL), the path kernel of trace.cl extends it at once. */
STOKES_INLINE void path_continue_from(int path, const ShadePoint* s, float3 wi_w, float gcos, float pdf, uint flags,
                               WAVEFRONT_PARAMS) {
  path_flags[path] = flags;
  path_prev_pdf[path] = pdf;
  path_depth[path] = s->depth + 1;
  ray_o[path] = (float4)(offset_ray_origin(s->v.p, gcos > 0.0f ? s->v.ng : -s->v.ng), 0.0f);
  ray_d[path] = (float4)(wi_w, INFINITY);
}

/* The shadow ray of next-event estimation from p (geometric normal ng, gcos = wi · ng) and
 * the light it brings if unoccluded: `rows` Stokes components × STOKES_NWL lanes in
 * `contrib` (row-major; rows 1: S0 only, the other components 0), for path `target`
 * (path_radiance) or, as ~path, for the camera side of a fluorescent path (fluo_radiance).
 * In the path kernel (trace.cl, which defines STOKES_PATH_KERNEL) it is traced here and
 * the light added at once; in the shade kernels it is queued for connect (connect.cl),
 * which adds it after them. Either way the path's radiance receives the same sums, in
 * the same order but at a fluorescent path's second event (shade_fluorescent.h folds its
 * light side into fluo_radiance after its light sample: two additions swap, which moves
 * the result by float rounding). A first fluorescent event fixes its camera side before
 * its light sample for this reason. */
STOKES_INLINE void shadow_send(const LightSample* ls, float3 p, float3 ng, float gcos, int target, int rows,
                        const float* contrib, WAVEFRONT_PARAMS) {
#if STOKES_PATH_KERNEL
  float4 so, sd;
  shadow_ray_make(ls, p, ng, gcos, &so, &sd);
  if (!shadow_ray_clear(bvh_nodes, bvh_packs, so, sd, film_counters, ALPHA_ARGS)) return;
  global float* dst = path_radiance;
  int path = target;
#if STOKES_FLUORESCENCE
  if (target < 0) {
    path = ~target;
    dst = fluo_radiance;
  }
#endif
  for (int c = 0; c < rows; ++c) {
    const size_t o = (size_t)path * STOKES_ROWS + c;
    vstoreN(vloadN(o, dst) + vloadN(c, contrib), o, dst);
  }
#else
  const int s = shadow_ray_push(ls, p, ng, gcos, target, queue_counts, shadow_o, shadow_d, shadow_path);
  for (int c = 0; c < STOKES_ROWS; ++c)
    vstoreN(c < rows ? vloadN(c, contrib) : (floatN)(0.0f), (size_t)s * STOKES_ROWS + c, shadow_contrib);
#endif
}

/* A shade kernel: every entry of shade queue `queue` through `vertex(family, path, ...)`,
 * which returns 1 when the path goes on (queued for the next bounce); a path that does not
 * is finished. */
#define SHADE_QUEUE_KERNEL(name, vertex, family, queue)                                   \
  kernel void name(WAVEFRONT_PARAMS) {                                                    \
    const int i = get_global_id(0);                                                       \
    if (i >= queue_counts[QUEUE_SHADE + queue]) return;                                   \
    const int path = SHADE_QUEUE(queue)[i];                                               \
    if (vertex(family, path, WAVEFRONT_ARGS)) PATH_CONTINUE(path); else PATH_FINISH(path); \
  }

#endif

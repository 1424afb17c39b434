/* Wavefront stage 5, connect: the shadow rays of next-event estimation. An unoccluded ray
 * adds its contribution to its path's radiance (or, for a ray from a fluorescent vertex
 * marked ~path, to the camera-side radiance of the fluorescent state). One shadow ray per
 * path per bounce, so no two work-items touch the same path. A shadow ray that cannot be
 * traced (shadow_ray_clear) adds nothing.
 *
 * connect_any_hit is the same traversal without the path tracer: visibility only, for the
 * traversal tests and benchmarks. */
#include "path_args.h"
#include "bvh_traversal.h"

kernel void connect_shadow_rays(WAVEFRONT_PARAMS) {
  const int i = get_global_id(0);
  if (i >= queue_counts[QUEUE_SHADOW]) return;
  const float4 o = shadow_o[i];
  const float4 d = shadow_d[i];
  if (!shadow_ray_clear(bvh_nodes, bvh_packs, o, d, film_counters, ALPHA_ARGS)) return;
  int path = shadow_path[i];
  global float* target = path_radiance;
#if STOKES_FLUORESCENCE
  if (path < 0) {
    path = ~path;
    target = fluo_radiance;
  }
#endif
  for (int c = 0; c < STOKES_ROWS; ++c)
    for (int k = 0; k < STOKES_NWL; ++k) target[COMP(c, k, path)] += shadow_contrib[COMP(c, k, i)];
}

kernel void connect_any_hit(WAVEFRONT_PARAMS) {
  const int i = get_global_id(0);
  if (i >= queue_counts[QUEUE_SHADOW]) return;
  const float4 o = shadow_o[i];
  const float4 d = shadow_d[i];
  shadow_visible[i] = shadow_ray_clear(bvh_nodes, bvh_packs, o, d, film_counters, ALPHA_ARGS) ? 1u : 0u;
}

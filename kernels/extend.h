/* The extend stage's work for one path, shared by extend_closest_hit (extend.cl) and
 * the path kernel (trace.cl): the closest hit of its ray, stored in hit[path] as
 * (t, u, v, triangle bits; HIT_NONE on a miss) and returned.
 *
 * Every ray a path follows passes here, whoever made it (generate: the camera's; the shade
 * kernels' continuations; sheets), so this is where a ray that cannot be traced is caught:
 * a non-finite origin or direction (a camera without a basis, a NaN in a BSDF sample) or
 * a zero direction. It is not traversed; it is counted (FILM_INVALID_RAYS) and marked
 * HIT_INVALID, and sort ends its path with the radiance it gathered so far. */
#ifndef STOKES_EXTEND_H
#define STOKES_EXTEND_H

#include "path_args.h"
#include "bvh_traversal.h"

STOKES_INLINE float4 extend_path(int path, WAVEFRONT_PARAMS) {
  const float4 o = ray_o[path];
  const float4 d = ray_d[path];
  float4 h;
  if (ray_traceable(o.xyz, d.xyz)) {
    const Hit r = bvh_closest_hit_alpha(bvh_nodes, bvh_packs, o.xyz, d.xyz, o.w, d.w, ALPHA_ARGS);
    h = (float4)(r.t, r.u, r.v, as_float(r.prim));
  } else {
    atomic_inc(&film_counters[FILM_INVALID_RAYS]);
    h = (float4)(0.0f, 0.0f, 0.0f, as_float(HIT_INVALID));
  }
  hit[path] = h;
  return h;
}

#endif

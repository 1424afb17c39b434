/* The extend stage's work for one path, shared by extend_closest_hit (extend.cl) and
 * extend_and_sort (sort.cl): the closest hit of its ray, stored in hit[path] as
 * (t, u, v, triangle bits; HIT_NONE on a miss) and returned. */
#ifndef STOKES_EXTEND_H
#define STOKES_EXTEND_H

#include "path_args.h"
#include "bvh_traversal.h"

inline float4 extend_path(int path, WAVEFRONT_PARAMS) {
  const float4 o = ray_o[path];
  const float4 d = ray_d[path];
  const Hit r = bvh_closest_hit(bvh_nodes, bvh_packs, o.xyz, d.xyz, o.w, d.w);
  const float4 h = (float4)(r.t, r.u, r.v, as_float(r.prim));
  hit[path] = h;
  return h;
}

#endif

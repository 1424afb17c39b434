/* Wavefront stage 2, extend: closest hit for every path in the current ray queue. */
#include "path_args.h"
#include "bvh_traversal.h"

kernel void extend_closest_hit(WAVEFRONT_PARAMS) {
  const int i = get_global_id(0);
  if (i >= queue_counts[QUEUE_RAY]) return;
  const int path = RAY_QUEUE_IN[i];
  const float4 o = ray_o[path];
  const float4 d = ray_d[path];
  const Hit h = bvh_closest_hit(bvh_nodes, bvh_packs, o.xyz, d.xyz, o.w, d.w);
  hit[path] = (float4)(h.t, h.u, h.v, as_float(h.prim));
}

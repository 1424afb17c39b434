/* --aov normal,depth (RenderSettings::aov_normal, aov_depth): the first surface a camera ray
 * hits, added to the film by the sort (sort_queue, sort.h) before anything else happens to
 * the path. No two work-items add to one pixel: a pass starts one sample per pixel, and the
 * host draws one sample per pixel per run while AOVs are on (PathTracer::samples_per_run).
 * film_aov holds AOV_FLOATS floats per pixel: the sums, over the pixel's samples whose camera
 * ray hit a surface, of the shading normal (x, y, z: world space, unit, on the side the
 * camera sees: vertex.h), of the camera-space depth (the hit point's distance along the
 * camera's forward axis, scene units), and the count of those samples. The host divides
 * (host/film/band_estimator.h: resolve_film). Off (aov_enabled 0) this is one uniform
 * branch; no path state carries anything. */
#ifndef STOKES_AOV_H
#define STOKES_AOV_H

#include "vertex.h"

#define AOV_FLOATS 5

STOKES_INLINE void aov_first_hit(int path, uint depth, float4 h, WAVEFRONT_PARAMS) {
  if (!aov_enabled || depth != 0u) return;
  const int prim = as_int(h.w);
  if (prim < 0) return; /* a miss (or a ray not traced): no surface */
  const Vertex v = vertex_make(positions, normals, triangles[prim], h, -ray_d[path].xyz);
  global float* a = film_aov + (size_t)path_pixel[path] * AOV_FLOATS;
  a[0] += v.ns.x;
  a[1] += v.ns.y;
  a[2] += v.ns.z;
  a[3] += dot(v.p - cam_origin.xyz, normalize(cam_forward.xyz));
  a[4] += 1.0f;
}

#endif

/* Ray traversal of the 8-wide BVH of shared/bvh_layout.h: closest hit and any hit.
 *
 * Box test: the ordered slab test. Per axis the near plane is the low plane when the
 * ray's inverse direction is non-negative, otherwise the high plane; one vload8 reads
 * that plane for all 8 children, so a node costs 6 vector loads and ~20 float8 ops.
 * NaNs from 0·inf (a ray starting exactly on a plane with a zero direction component)
 * are dropped by fmin/fmax, which only makes the test conservative.
 *
 * Closest hit keeps a stack of (node, entry distance); hit children are pushed far to
 * near so the nearest is visited first, and popped entries beyond the best hit so far
 * are skipped. Triangles are tested 4 at a time (Möller–Trumbore in float4 lanes).
 *
 * Only a traceable ray (ray_traceable: finite origin, finite non-zero direction) is
 * traversed; any other gets no hit without touching the tree. That is what bounds the
 * loops: with a NaN in the ray every slab distance is NaN, fmin/fmax drop them all and
 * every slot, the unused ones (child 0, the root) included, would test as hit, so the
 * traversal would re-enter the root until the stack overflowed. For a traceable ray an
 * unused slot's planes give ±inf (never NaN: the origin is finite and 1/d is non-zero,
 * since |d|² is finite), the tree is entered only downwards, and each level leaves at most
 * BVH_WIDTH − 1 entries on the stack: (BVH_WIDTH − 1) · depth + 2 entries, what the host
 * compiles BVH_STACK_SIZE to (host/bvh: BvhStats::stack_size), always suffice.
 */
#ifndef STOKES_BVH_TRAVERSAL_H
#define STOKES_BVH_TRAVERSAL_H

#include "config.h"
#include "shared/bvh_layout.h"
#include "shared/path_state.h"
#include "shared/wavefront_params.h"
#include "texture.h"

typedef struct {
  float t;   /* distance along the (not necessarily unit) direction */
  int prim;  /* triangle index, HIT_NONE when nothing was hit */
  float u, v; /* barycentrics of v1 and v2 */
} Hit;

/* A ray the traversal accepts: origin finite, direction finite and not zero (|d|² finite
 * and positive, which also keeps every 1/d component non-zero). tmin and tmax may be
 * anything (tmax is INFINITY for extension rays). */
inline bool ray_traceable(float3 o, float3 d) {
  const float dd = dot(d, d);
  return all(isfinite(o)) && isfinite(dd) && dd > 0.0f;
}

/* The candidate hits of one pack: per-lane t, u, v and a lane mask of valid hits in
 * (tmin, tmax). */
inline int4 pack_intersect(global const float* pack, float3 o, float3 d, float tmin,
                           float tmax, float4* t_out, float4* u_out, float4* v_out) {
  const float4 v0x = vload4(0, pack), v0y = vload4(1, pack), v0z = vload4(2, pack);
  const float4 e1x = vload4(3, pack), e1y = vload4(4, pack), e1z = vload4(5, pack);
  const float4 e2x = vload4(6, pack), e2y = vload4(7, pack), e2z = vload4(8, pack);
  /* p = d × e2 */
  const float4 px = d.y * e2z - d.z * e2y;
  const float4 py = d.z * e2x - d.x * e2z;
  const float4 pz = d.x * e2y - d.y * e2x;
  const float4 det = e1x * px + e1y * py + e1z * pz;
  const float4 inv_det = 1.0f / det;
  const float4 sx = o.x - v0x, sy = o.y - v0y, sz = o.z - v0z;
  const float4 u = (sx * px + sy * py + sz * pz) * inv_det;
  /* q = s × e1 */
  const float4 qx = sy * e1z - sz * e1y;
  const float4 qy = sz * e1x - sx * e1z;
  const float4 qz = sx * e1y - sy * e1x;
  const float4 v = (d.x * qx + d.y * qy + d.z * qz) * inv_det;
  const float4 t = (e2x * qx + e2y * qy + e2z * qz) * inv_det;
  *t_out = t;
  *u_out = u;
  *v_out = v;
  return (det != 0.0f) & (u >= 0.0f) & (v >= 0.0f) & (u + v <= 1.0f) & (t > tmin) & (t < tmax);
}

/* Entry and exit distances of the ray into the 8 child boxes of a node. */
typedef struct {
  int near_x, near_y, near_z, far_x, far_y, far_z; /* plane offsets picked by direction sign */
  float3 o, inv_d;
} BoxRay;

inline BoxRay box_ray_make(float3 o, float3 d) {
  BoxRay r;
  r.o = o;
  r.inv_d = 1.0f / d;
  r.near_x = r.inv_d.x >= 0.0f ? BVH_OFF_LO_X : BVH_OFF_HI_X;
  r.far_x = r.inv_d.x >= 0.0f ? BVH_OFF_HI_X : BVH_OFF_LO_X;
  r.near_y = r.inv_d.y >= 0.0f ? BVH_OFF_LO_Y : BVH_OFF_HI_Y;
  r.far_y = r.inv_d.y >= 0.0f ? BVH_OFF_HI_Y : BVH_OFF_LO_Y;
  r.near_z = r.inv_d.z >= 0.0f ? BVH_OFF_LO_Z : BVH_OFF_HI_Z;
  r.far_z = r.inv_d.z >= 0.0f ? BVH_OFF_HI_Z : BVH_OFF_LO_Z;
  return r;
}

/* Returns the hit mask of the 8 children; their entry distances go to *tnear_out. */
inline int8 node_intersect(global const float* node, const BoxRay* r, float tmin, float tmax,
                           float8* tnear_out) {
  const float8 tnx = (vload8(0, node + r->near_x) - r->o.x) * r->inv_d.x;
  const float8 tny = (vload8(0, node + r->near_y) - r->o.y) * r->inv_d.y;
  const float8 tnz = (vload8(0, node + r->near_z) - r->o.z) * r->inv_d.z;
  const float8 tfx = (vload8(0, node + r->far_x) - r->o.x) * r->inv_d.x;
  const float8 tfy = (vload8(0, node + r->far_y) - r->o.y) * r->inv_d.y;
  const float8 tfz = (vload8(0, node + r->far_z) - r->o.z) * r->inv_d.z;
  const float8 tnear = fmax(fmax(tnx, tny), fmax(tnz, (float8)(tmin)));
  const float8 tfar = fmin(fmin(tfx, tfy), fmin(tfz, (float8)(tmax)));
  *tnear_out = tnear;
  return tnear <= tfar;
}

inline Hit bvh_closest_hit(global const float* nodes, global const float* packs, float3 o,
                           float3 d, float tmin, float tmax) {
  Hit best;
  best.t = tmax;
  best.prim = HIT_NONE;
  best.u = 0.0f;
  best.v = 0.0f;
  if (!ray_traceable(o, d)) return best;
  const BoxRay r = box_ray_make(o, d);

  int stack_ref[BVH_STACK_SIZE];
  float stack_t[BVH_STACK_SIZE];
  int sp = 0;
  int ref = 0; /* the root */

  for (;;) {
    if (ref >= 0) {
      global const float* node = nodes + (size_t)ref * BVH_NODE_FLOATS;
      float8 tnear8;
      const int8 mask8 = node_intersect(node, &r, tmin, best.t, &tnear8);
      if (any(mask8)) {
        float tn[8];
        int mask[8], child[8];
        vstore8(tnear8, 0, tn);
        vstore8(mask8, 0, mask);
        vstore8(as_int8(vload8(0, node + BVH_OFF_CHILD)), 0, child);
        /* Insert the hit children into the top of the stack, sorted by decreasing entry
         * distance; then continue with the nearest (the top). */
        const int base = sp;
        for (int k = 0; k < 8; ++k) {
          if (!mask[k]) continue;
          int j = sp++;
          while (j > base && stack_t[j - 1] < tn[k]) {
            stack_t[j] = stack_t[j - 1];
            stack_ref[j] = stack_ref[j - 1];
            --j;
          }
          stack_t[j] = tn[k];
          stack_ref[j] = child[k];
        }
        ref = stack_ref[--sp];
        continue;
      }
    } else {
      const int leaf = ~ref;
      const int first = leaf >> BVH_LEAF_COUNT_BITS;
      const int count = (leaf & (BVH_LEAF_MAX_PACKS - 1)) + 1;
      for (int p = first; p < first + count; ++p) {
        global const float* pack = packs + (size_t)p * BVH_PACK_FLOATS;
        float4 t4, u4, v4;
        const int4 ok = pack_intersect(pack, o, d, tmin, best.t, &t4, &u4, &v4);
        if (any(ok)) {
          float t[4], u[4], v[4];
          int m[4];
          vstore4(t4, 0, t);
          vstore4(u4, 0, u);
          vstore4(v4, 0, v);
          vstore4(ok, 0, m);
          const int4 prim4 = as_int4(vload4(0, pack + BVH_PACK_OFF_PRIM));
          int prim[4];
          vstore4(prim4, 0, prim);
          for (int k = 0; k < 4; ++k) {
            if (m[k] && t[k] < best.t) {
              best.t = t[k];
              best.u = u[k];
              best.v = v[k];
              best.prim = prim[k];
            }
          }
        }
      }
    }
    /* pop the next entry that may still hold something nearer than the best hit */
    for (;;) {
      if (sp == 0) return best;
      --sp;
      if (stack_t[sp] < best.t) break;
    }
    ref = stack_ref[sp];
  }
}

/* True when anything lies on the ray strictly between tmin and tmax (false for a ray
 * that is not traceable: the callers decide what such a ray means). */
inline bool bvh_any_hit(global const float* nodes, global const float* packs, float3 o, float3 d,
                        float tmin, float tmax) {
  if (!ray_traceable(o, d)) return false;
  const BoxRay r = box_ray_make(o, d);
  int stack_ref[BVH_STACK_SIZE];
  int sp = 0;
  int ref = 0;
  for (;;) {
    if (ref >= 0) {
      global const float* node = nodes + (size_t)ref * BVH_NODE_FLOATS;
      float8 tnear8;
      const int8 mask8 = node_intersect(node, &r, tmin, tmax, &tnear8);
      if (any(mask8)) {
        int mask[8], child[8];
        vstore8(mask8, 0, mask);
        vstore8(as_int8(vload8(0, node + BVH_OFF_CHILD)), 0, child);
        for (int k = 0; k < 8; ++k)
          if (mask[k]) stack_ref[sp++] = child[k];
      }
    } else {
      const int leaf = ~ref;
      const int first = leaf >> BVH_LEAF_COUNT_BITS;
      const int count = (leaf & (BVH_LEAF_MAX_PACKS - 1)) + 1;
      for (int p = first; p < first + count; ++p) {
        float4 t4, u4, v4;
        if (any(pack_intersect(packs + (size_t)p * BVH_PACK_FLOATS, o, d, tmin, tmax, &t4, &u4,
                               &v4)))
          return true;
      }
    }
    if (sp == 0) return false;
    ref = stack_ref[--sp];
  }
}

/* Alpha-masked materials (texture.h, alpha_cut). In a scene with any (alpha_masked > 0) a
 * hit where its material is cut out is no hit: the ray goes on beyond it, by a new closest-
 * hit traversal from there (tmin = the cut-out's t; hits count only strictly beyond tmin),
 * so that the traversal above, all that scenes without masks run, stays as it is. At most
 * ALPHA_MAX_LAYERS cut-outs are passed along one ray; a ray with more is taken to pass. */
#define ALPHA_MAX_LAYERS 64
/* The arguments of bvh_closest_hit_alpha and shadow_ray_clear a wavefront kernel passes on. */
#define ALPHA_ARGS alpha_masked, triangles, materials, TEXTURE_ARGS

inline Hit bvh_closest_hit_alpha(global const float* nodes, global const float* packs, float3 o, float3 d,
                                 float tmin, float tmax, uint alpha_masked, global const uint4* triangles,
                                 global const DeviceMaterial* materials, global const float2* texcoords,
                                 global const float2* texcoords1, global const DeviceTexture* textures,
                                 global const float4* texels) {
  Hit h = bvh_closest_hit(nodes, packs, o, d, tmin, tmax);
  if (alpha_masked == 0u) return h;
  for (int layer = 0; h.prim != HIT_NONE &&
                      alpha_cut(h.prim, h.u, h.v, triangles, materials, texcoords, texcoords1, textures, texels);
       ++layer) {
    if (layer == ALPHA_MAX_LAYERS) {
      h.prim = HIT_NONE;
      h.t = tmax;
      break;
    }
    h = bvh_closest_hit(nodes, packs, o, d, h.t, tmax);
  }
  return h;
}

/* A shadow ray (origin xyz, w = tmin; direction xyz, w = tmax) reaches its light: nothing
 * in between (cut-outs of alpha-masked materials let it pass), and the ray is traceable.
 * One that is not (say, a light point on the origin) is counted in
 * film_counters[FILM_INVALID_RAYS] and reported blocked, so its light is not added. */
inline bool shadow_ray_clear(global const float* nodes, global const float* packs, float4 o, float4 d,
                             global uint* film_counters, uint alpha_masked, global const uint4* triangles,
                             global const DeviceMaterial* materials, global const float2* texcoords,
                             global const float2* texcoords1, global const DeviceTexture* textures,
                             global const float4* texels) {
  if (!ray_traceable(o.xyz, d.xyz)) {
    atomic_inc(&film_counters[FILM_INVALID_RAYS]);
    return false;
  }
  if (alpha_masked == 0u) return !bvh_any_hit(nodes, packs, o.xyz, d.xyz, o.w, d.w);
  float tmin = o.w;
  for (int layer = 0; layer <= ALPHA_MAX_LAYERS; ++layer) {
    const Hit h = bvh_closest_hit(nodes, packs, o.xyz, d.xyz, tmin, d.w);
    if (h.prim == HIT_NONE) return true;
    if (!alpha_cut(h.prim, h.u, h.v, triangles, materials, texcoords, texcoords1, textures, texels)) return false;
    tmin = h.t;
  }
  return true;
}

#endif

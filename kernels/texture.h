/* Base colour textures (shared/scene_layout.h: DeviceTexture and the texel table). A
 * diffuse vertex (shade_plain.h, shade_polarised.h) calls texture_reflectance after
 * material_lanes: it looks the material's texture up at the hit's texture coordinates
 * (barycentric, then KHR_texture_transform, then the sampler's wrap modes and filter) and
 * evaluates the sigmoid-polynomial spectra (rgb_spectrum.h) of the one (NEAREST) or four
 * (bilinear) texels it reads per lane, summed by weight, so that a filtered reflectance is
 * the weighted mean of the texels' spectra and stays in [0, 1]. A STOKES_material
 * reflectance_texture (DeviceMaterial.reflectance_texture) multiplies the material's
 * reflectance spectrum by those spectra instead, in the diffuse and plastic vertices (after
 * plastic_lanes) and, for the elastic reflectance only, the fluorescent one. Untextured
 * materials pay a branch in those families only.
 *
 * glTF's texture coordinates: (0, 0) is the top-left corner of the image, u to the right,
 * v down; texel (x, y) covers [x, x + 1) / width × [y, y + 1) / height, its centre at
 * ((x + ½) / width, (y + ½) / height). Bilinear filtering interpolates between centres. */
#ifndef STOKES_TEXTURE_H
#define STOKES_TEXTURE_H

#include "rgb_spectrum.h"
#include "shared/scene_layout.h"
#include "vertex.h"

/* Texel index i into [0, n) by the wrap mode, for the i that texture_reduce's coordinates
 * give: in [-1, n] (repeat), [-1, 2n] (mirror), anything (clamp). No integer division. */
inline int texture_wrap(int i, int n, uint mode) {
  if (mode == TEXTURE_WRAP_CLAMP) return clamp(i, 0, n - 1);
  if (mode == TEXTURE_WRAP_MIRROR) {
    if (i < 0) i = -1 - i;
    if (i >= 2 * n) i -= 2 * n;
    return clamp(i < n ? i : 2 * n - 1 - i, 0, n - 1);
  }
  if (i < 0) i += n;
  if (i >= n) i -= n;
  return clamp(i, 0, n - 1);
}

/* A texture coordinate reduced by the wrap mode's period before it is scaled to texels (so
 * that large coordinates keep their fraction): repeat to [0, 1), mirror to [0, 2), clamp to
 * [-1, 2] (everything beyond an edge reads the edge texel); not finite: 0. */
inline float texture_reduce(float u, uint mode) {
  if (!isfinite(u)) return 0.0f;
  if (mode == TEXTURE_WRAP_REPEAT) return u - floor(u);
  if (mode == TEXTURE_WRAP_MIRROR) return u - 2.0f * floor(0.5f * u);
  return clamp(u, -1.0f, 2.0f);
}

/* The arguments of texture_reflectance and alpha_cut that a wavefront kernel passes on. */
#define TEXTURE_ARGS texcoords, texcoords1, textures, texels
/* ... and those texture_reflectance needs for the footprint of its mip level. */
#define TEXTURE_LOD_ARGS positions, cam_up, height

/* Mip levels: a texture's block holds level 0 (width × height), then each level box-filtered
 * from the one before at half the size (rounded down, at least 1) down to 1 × 1
 * (host/render/texture_tables.cpp); DeviceTexture.flags holds their count less one in its
 * bits 8–12. */
#define TEXTURE_LEVELS(flags) ((int)(((flags) >> 8) & 31u) + 1)
/* The footprint's spread angle that each bounce adds to the camera's pixel (radians): a
 * bounce off a diffuse surface spreads the ray cone widely; this keeps texture detail at
 * bounce hits at the scale a lobe of that width averages anyway, and their texel reads in
 * the small levels. (A choice, not a derived cone: see docs/scene-format.md, Textures.) */
#define TEXTURE_BOUNCE_SPREAD 0.1f

/* The mip level for a hit at distance dist (the ray's t: camera and bounce directions are
 * unit vectors) on triangle `tri`, seen at cosine cosv to its normal, after `depth` bounces:
 * half the log2 of the texels its footprint covers, the footprint a cone of the camera's
 * pixel angle (plus TEXTURE_BOUNCE_SPREAD per bounce) on the triangle, the texels per area
 * from the triangle's texture-coordinate and world areas. An orthographic camera (cam_up.w
 * = 1) starts the cone at the pixel's width instead: its rays are parallel, so their
 * footprint does not grow with the distance. */
inline float texture_lod(const DeviceTexture* t, uint4 tri, float dist, float cosv, uint depth,
                         global const float2* tc, global const float4* positions, float4 cam_up, uint height) {
  const float3 p0 = positions[tri.x].xyz;
  const float world = length(cross(positions[tri.y].xyz - p0, positions[tri.z].xyz - p0));
  const float2 a = tc[tri.y] - tc[tri.x], b = tc[tri.z] - tc[tri.x];
  const float det = t->transform[0] * t->transform[4] - t->transform[1] * t->transform[3];
  const float texels = fabs(a.x * b.y - a.y * b.x) * fabs(det) * (float)t->width * (float)t->height;
  const float spread = 2.0f * length(cam_up.xyz) / (float)height + (float)depth * TEXTURE_BOUNCE_SPREAD;
  const float w = cam_up.w > 0.5f ? 2.0f * length(cam_up.xyz) / (float)height + dist * (float)depth * TEXTURE_BOUNCE_SPREAD
                                   : dist * spread;
  const float n = w * w / fmax(fabs(cosv), 1e-3f) * texels / fmax(world, 1e-30f);
  const float lod = 0.5f * log2(fmax(n, 1.0f));
  return isfinite(lod) ? lod : 0.0f;
}

/* The texels that texture t reads at the hit (b1, b2) of triangle `tri` (glTF texture
 * coordinates -> KHR_texture_transform -> wrap -> filter): their indices in the texel table
 * and weights; NEAREST reads one (weights 1, 0, 0, 0, the same texel four times). */
inline void texture_taps(const DeviceTexture* t, uint4 tri, float b1, float b2, float lod,
                         global const float2* texcoords, global const float2* texcoords1, int* idx, float* w) {
  global const float2* tc = t->texcoord == 1 ? texcoords1 : texcoords;
  const float2 uv0 = (1.0f - b1 - b2) * tc[tri.x] + b1 * tc[tri.y] + b2 * tc[tri.z];
  const float u = texture_reduce(t->transform[0] * uv0.x + t->transform[1] * uv0.y + t->transform[2], t->wrap_s);
  const float v = texture_reduce(t->transform[3] * uv0.x + t->transform[4] * uv0.y + t->transform[5], t->wrap_t);
  /* the level nearest to lod, and where it lies in the block */
  const int level = clamp((int)(lod + 0.5f), 0, TEXTURE_LEVELS(t->flags) - 1);
  int offset = t->offset, width = t->width, height = t->height;
  for (int l = 0; l < level; ++l) {
    offset += width * height;
    width = max(1, width / 2);
    height = max(1, height / 2);
  }
  const float fw = (float)width, fh = (float)height;
  if (t->flags & TEXTURE_FLAG_NEAREST) {
    const int x = texture_wrap((int)floor(u * fw), width, t->wrap_s);
    const int y = texture_wrap((int)floor(v * fh), height, t->wrap_t);
    idx[0] = idx[1] = idx[2] = idx[3] = offset + y * width + x;
    w[0] = 1.0f;
    w[1] = w[2] = w[3] = 0.0f;
    return;
  }
  const float fx = u * fw - 0.5f, fy = v * fh - 0.5f;
  const float x0f = floor(fx), y0f = floor(fy);
  const float ax = fx - x0f, ay = fy - y0f;
  const int xa = texture_wrap((int)x0f, width, t->wrap_s), xb = texture_wrap((int)x0f + 1, width, t->wrap_s);
  const int ya = texture_wrap((int)y0f, height, t->wrap_t), yb = texture_wrap((int)y0f + 1, height, t->wrap_t);
  idx[0] = offset + ya * width + xa;
  idx[1] = offset + ya * width + xb;
  idx[2] = offset + yb * width + xa;
  idx[3] = offset + yb * width + xb;
  w[0] = (1.0f - ax) * (1.0f - ay);
  w[1] = ax * (1.0f - ay);
  w[2] = (1.0f - ax) * ay;
  w[3] = ax * ay;
}

/* Texture record ti's spectra per lane at the hit (t, b1, b2, prim) of triangle `tri`, into
 * pa: the filtered texels' spectra (multiply 0: a base colour texture, which replaces the
 * reflectance) or pa times them (multiply 1: a STOKES_material reflectance_texture, which
 * scales the reflectance spectrum per wavelength; a white texel leaves it as it is). */
inline void texture_lanes(int ti, int multiply, uint4 tri, float4 hit, uint depth, float cosv, const float* lambda,
                          float* pa, global const float2* texcoords, global const float2* texcoords1,
                          global const DeviceTexture* textures, global const float4* texels,
                          global const float4* positions, float4 cam_up, uint height) {
  const DeviceTexture t = textures[ti];
  const float lod = TEXTURE_LEVELS(t.flags) > 1
                        ? texture_lod(&t, tri, hit.x, cosv, depth, t.texcoord == 1 ? texcoords1 : texcoords,
                                      positions, cam_up, height)
                        : 0.0f;
  int idx[4];
  float w[4];
  texture_taps(&t, tri, hit.y, hit.z, lod, texcoords, texcoords1, idx, w);
  const floatN l = vloadN(0, lambda);
  /* each texel's spectrum with its weight in the scale slot (a reflectance's scale is 1) */
  float4 c = texels[idx[0]];
  c.w = w[0];
  floatN r = rgb_sigmoid_lanes(c, l);
  if (!(t.flags & TEXTURE_FLAG_NEAREST)) {
    for (int k = 1; k < 4; ++k) {
      c = texels[idx[k]];
      c.w = w[k];
      r += rgb_sigmoid_lanes(c, l);
    }
    r = fmin(r, (floatN)(1.0f));
  }
  if (multiply) r *= vloadN(0, pa);
  vstoreN(r, 0, pa);
}

/* A textured material's reflectance per lane at the hit (t, b1, b2, prim) of triangle `tri`,
 * into pa (which holds the untextured one: material_lanes, plastic_lanes): a diffuse one's
 * base colour texture replaces it, a reflectance_texture (diffuse, plastic, and fluorescent
 * shaded as diffuse) multiplies it; nothing for an untextured material. */
inline void texture_reflectance(const DeviceMaterial* m, uint4 tri, float4 hit, uint depth, float cosv,
                                const float* lambda, float* pa, global const float2* texcoords,
                                global const float2* texcoords1, global const DeviceTexture* textures,
                                global const float4* texels, global const float4* positions, float4 cam_up,
                                uint height) {
  const int multiply = m->reflectance_texture >= 0;
  const int ti = multiply ? m->reflectance_texture : m->base_texture;
  if (ti < 0) return;
  texture_lanes(ti, multiply, tri, hit, depth, cosv, lambda, pa, texcoords, texcoords1, textures, texels, positions,
                cam_up, height);
}

/* An emissive texture (DeviceMaterial.emission_texture, level 0) at the hit (b1, b2) of
 * triangle `tri`: the texels' coefficients, each with its filter weight in w. */
inline void emission_taps(const DeviceTexture* t, uint4 tri, float b1, float b2, global const float2* texcoords,
                          global const float2* texcoords1, global const float4* texels, float4* tap) {
  int idx[4];
  float w[4];
  texture_taps(t, tri, b1, b2, 0.0f, texcoords, texcoords1, idx, w);
  for (int k = 0; k < 4; ++k) {
    tap[k] = texels[idx[k]];
    tap[k].w = w[k];
  }
}

/* The emission's multiplier per lane from those taps: the texels' spectra, weighted, in [0, 1]. */
inline floatN emission_multiplier(const float4* tap, floatN l) {
  floatN r = rgb_sigmoid_lanes(tap[0], l);
  for (int k = 1; k < 4; ++k) r += rgb_sigmoid_lanes(tap[k], l);
  return fmin(r, (floatN)(1.0f));
}

/* ... at one wavelength. */
inline float emission_multiplier_at(const float4* tap, float lambda) {
  float r = 0.0f;
  for (int k = 0; k < 4; ++k) {
    const float x = clamp(mad(mad(tap[k].x, lambda, tap[k].y), lambda, tap[k].z), -1e18f, 1e18f);
    r += tap[k].w * (0.5f + 0.5f * x * rsqrt(1.0f + x * x));
  }
  return fmin(r, 1.0f);
}

/* A normal map (DeviceMaterial.normal_texture, level 0, tangent space) at the hit (t, b1,
 * b2) of triangle `tri`: the shading normal v->ns becomes T x + B y + N z of the filtered
 * texel (x, y, z), N the interpolated vertex normal, T its tangent (tangents: xyz made
 * orthogonal to N, w the sign of B = w N × T), on the side v->ns was on; the frame follows.
 * It falls back to the unmapped normal where the mapped one faces away from wo_w. */
inline void normal_map(const DeviceMaterial* m, uint4 tri, float4 hit, float3 wo_w, Vertex* v,
                       global const float4* normals, global const float4* tangents, global const float2* texcoords,
                       global const float2* texcoords1, global const DeviceTexture* textures,
                       global const float4* texels) {
  if (m->normal_texture < 0) return;
  const DeviceTexture t = textures[m->normal_texture];
  int idx[4];
  float w[4];
  texture_taps(&t, tri, hit.y, hit.z, 0.0f, texcoords, texcoords1, idx, w);
  const float3 c = w[0] * texels[idx[0]].xyz + w[1] * texels[idx[1]].xyz + w[2] * texels[idx[2]].xyz +
                   w[3] * texels[idx[3]].xyz;
  const float b0 = 1.0f - hit.y - hit.z;
  float3 n = b0 * normals[tri.x].xyz + hit.y * normals[tri.y].xyz + hit.z * normals[tri.z].xyz;
  const float4 ta = b0 * tangents[tri.x] + hit.y * tangents[tri.y] + hit.z * tangents[tri.z];
  if (!(dot(n, n) > 1e-12f)) return;
  n = normalize(n);
  float3 tt = ta.xyz - dot(ta.xyz, n) * n;
  if (!(dot(tt, tt) > 1e-12f)) return;
  tt = normalize(tt);
  const float3 bb = (tangents[tri.x].w < 0.0f ? -1.0f : 1.0f) * cross(n, tt);
  float3 ns = c.x * tt + c.y * bb + c.z * n;
  if (!(dot(ns, ns) > 1e-12f)) return;
  ns = normalize(ns);
  if (dot(n, v->ns) < 0.0f) ns = -ns; /* the side v->ns was turned to */
  if (dot(ns, wo_w) <= 1e-6f) return;
  v->ns = ns;
  onb_from_normal(ns, &v->t, &v->b);
}

/* The arguments of vertex_colour that a wavefront kernel passes on. */
#define VERTEX_COLOUR_ARGS vertex_colored, vertex_colors

/* COLOR_0 on a diffuse material: its reflectance per lane (pa, the base colour's, textured or
 * not) times the vertex colours' spectra interpolated at the hit (b1, b2) of triangle `tri`:
 * the three vertices' sigmoid-polynomial spectra evaluated per lane and weighted by the
 * barycentrics (not their coefficients), so that the product stays in [0, 1]. A scene without
 * vertex colours (vertex_colored 0, the same for every work-item) pays one branch. */
inline void vertex_colour(const DeviceMaterial* m, uint4 tri, float b1, float b2, const float* lambda, float* pa,
                          uint vertex_colored, global const float4* vertex_colors) {
  if (vertex_colored == 0u || m->type != MATERIAL_DIFFUSE) return;
  const floatN l = vloadN(0, lambda);
  float4 c = vertex_colors[tri.x];
  c.w = 1.0f - b1 - b2;
  floatN s = rgb_sigmoid_lanes(c, l);
  c = vertex_colors[tri.y];
  c.w = b1;
  s += rgb_sigmoid_lanes(c, l);
  c = vertex_colors[tri.z];
  c.w = b2;
  s += rgb_sigmoid_lanes(c, l);
  vstoreN(vloadN(0, pa) * clamp(s, (floatN)(0.0f), (floatN)(1.0f)), 0, pa);
}

/* 1 when the hit (b1, b2) of triangle `prim` is cut out: its material is alpha-masked and
 * the alpha there (the texture's filtered alpha times the factor's, or the factor's alone)
 * is below its cutoff. */
inline int alpha_cut(int prim, float b1, float b2, global const uint4* triangles,
                     global const DeviceMaterial* materials, global const float2* texcoords,
                     global const float2* texcoords1, global const DeviceTexture* textures,
                     global const float4* texels) {
  const uint4 tri = triangles[prim];
  global const DeviceMaterial* m = materials + tri.w;
  if (!(m->flags & MATERIAL_FLAG_ALPHA_MASK)) return 0;
  float alpha = m->alpha;
  if (m->base_texture >= 0) {
    const DeviceTexture t = textures[m->base_texture];
    int idx[4];
    float w[4];
    texture_taps(&t, tri, b1, b2, 0.0f, texcoords, texcoords1, idx, w); /* level 0 */
    alpha = w[0] * texels[idx[0]].w + w[1] * texels[idx[1]].w + w[2] * texels[idx[2]].w + w[3] * texels[idx[3]].w;
  }
  return alpha < m->alpha_cutoff;
}

#endif

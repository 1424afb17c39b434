/* Material parameters from textures, resolved at a hit (host/render/texture_tables.cpp builds
 * the blocks, docs/scene-format.md describes them):
 *
 *   material_at       the roughness texture (glTF metallicRoughnessTexture, STOKES_material
 *                     roughness_texture; DeviceMaterial.roughness_texture, level 0, texels
 *                     (B, G, 0, 0) of the image's raw channels) at the hit: a glTF metal's
 *                     metallic = metallic × B chooses the conductor (>= 0.5, the material
 *                     itself) or its diffuse variant (metal_twin), and the GGX alpha becomes
 *                     roughness × G (roughness × G² with MATERIAL_FLAG_ROUGHNESS_PERCEPTUAL,
 *                     glTF: roughness = roughnessFactor²). sort_queue (which shade queue)
 *                     and shade_point (the vertex's parameters) both call it on the same
 *                     hit, so they agree. A material without a roughness texture pays one
 *                     branch.
 *   conductor_texture_lanes  a conductor with a base colour texture (MATERIAL_FLAG_BASE_METAL,
 *                     a glTF metal): eta and k per lane from the texel's uplifted reflectance r
 *                     by Gulbrandsen's artist-friendly mapping with edge tint r (the host's
 *                     artist_friendly_metal, host/scene/gltf_loader.cpp, for the untextured
 *                     factor). */
#ifndef STOKES_MATERIAL_TEXTURES_H
#define STOKES_MATERIAL_TEXTURES_H

#include "texture.h"

/* The arguments of material_at that a wavefront kernel passes on. */
#define MATERIAL_AT_ARGS materials, spectra, TEXTURE_ARGS

/* *m (a copy of materials[tri.w]) at the hit (b1, b2) of triangle `tri`. */
inline void material_at(DeviceMaterial* m, uint4 tri, float b1, float b2, global const DeviceMaterial* materials,
                        global const float* spectra, global const float2* texcoords, global const float2* texcoords1,
                        global const DeviceTexture* textures, global const float4* texels) {
  if (m->roughness_texture < 0) return;
  const DeviceTexture t = textures[m->roughness_texture];
  int idx[4];
  float w[4];
  texture_taps(&t, tri, b1, b2, 0.0f, texcoords, texcoords1, idx, w);
  const float2 c = w[0] * texels[idx[0]].xy + w[1] * texels[idx[1]].xy + w[2] * texels[idx[2]].xy +
                   w[3] * texels[idx[3]].xy;
  if (m->metal_twin >= 0 && !(m->metallic * c.x >= 0.5f)) *m = materials[m->metal_twin];
  const float g = clamp(c.y, 0.0f, 1.0f);
  m->roughness *= (m->flags & MATERIAL_FLAG_ROUGHNESS_PERCEPTUAL) ? g * g : g;
  if (m->plastic_levels > 1) { /* a plastic: the albedo table and Fdr of the nearest level */
    const int level = clamp((int)(g * (float)(m->plastic_levels - 1) + 0.5f), 0, m->plastic_levels - 1);
    m->plastic_fdr = spectra[(size_t)(m->plastic_albedo + m->plastic_levels) * SPECTRUM_SAMPLES + (size_t)level];
    m->plastic_albedo = level == 0 ? SPECTRUM_NONE : m->plastic_albedo + level;
  }
}

/* Gulbrandsen's artist-friendly metal ("Artist Friendly Metallic Fresnel", JCGT 3(4), 2014)
 * per lane: the complex index n + ik whose normal-incidence reflectance is r, edge tint r. */
inline void artist_metal_lanes(const float* r, float* eta, float* k) {
  const floatN rr = clamp(vloadN(0, r), (floatN)(0.0f), (floatN)(0.99f));
  const floatN g = rr;
  const floatN sr = sqrt(rr);
  const floatN n = g * (1.0f - rr) / (1.0f + rr) + (1.0f - g) * (1.0f + sr) / (1.0f - sr);
  const floatN k2 = (rr * (n + 1.0f) * (n + 1.0f) - (n - 1.0f) * (n - 1.0f)) / (1.0f - rr);
  vstoreN(n, 0, eta);
  vstoreN(sqrt(fmax(k2, (floatN)(0.0f))), 0, k);
}

/* A conductor's eta (pa) and k (pb) per lane from its base colour texture at the hit, for
 * MATERIAL_FLAG_BASE_METAL; nothing otherwise (the spectrum rows of material_lanes stay). */
inline void conductor_texture_lanes(const DeviceMaterial* m, uint4 tri, float4 hit, uint depth, float cosv,
                                    const float* lambda, float* pa, float* pb, global const float2* texcoords,
                                    global const float2* texcoords1, global const DeviceTexture* textures,
                                    global const float4* texels, global const float4* positions, float4 cam_up,
                                    uint height) {
  if (!(m->flags & MATERIAL_FLAG_BASE_METAL)) return;
  float r[STOKES_NWL];
  texture_reflectance(m, tri, hit, depth, cosv, lambda, r, texcoords, texcoords1, textures, texels, positions, cam_up,
                      height);
  artist_metal_lanes(r, pa, pb);
}

#endif

#pragma once
// The base colour textures on the device (kernels/texture.h): one DeviceTexture record per
// (texture, material factor) that a rendered material uses, and the texel table, float4
// (c0, c1, c2, alpha) per texel, (c0, c1, c2) the sigmoid-polynomial uplift of the texel's
// linear-sRGB colour times the material's baseColorFactor (fit_sigmoid_polynomials).
#include <string>
#include <vector>

#include "kernels/shared/scene_layout.h"
#include "scene/scene.h"

namespace stokes {

struct TextureTables {
  std::vector<DeviceTexture> records;
  std::vector<float> texels;           // 4 floats per texel
  std::vector<int> material_texture;   // per material: its record, -1 for none
  std::vector<int> material_normal;    // per material: its normalTexture's record (level 0), -1 for none
  // per vertex, 4 floats (xyz, w the bitangent's sign) when a material has a normal map:
  // Scene::tangents: TANGENT where the file gives it, else MikkTSpace's (scene/tangent_space.h, which
  // the loader runs, splitting the vertices mirrored UV islands share)
  std::vector<float> tangents;
  std::vector<int> material_emission;  // per material: its emissiveTexture's record (level 0), -1 for none
  // per material: its STOKES_material reflectance_texture's record (factor 1, with mip levels), -1 for none
  std::vector<int> material_reflectance;
  // per material: its roughness texture's record (glTF metallicRoughnessTexture, STOKES_material
  // roughness_texture; level 0, texels (B, G, 0, 0) of the raw channels), -1 for none
  std::vector<int> material_roughness;
  // per record, for reports: the scene texture and the material it was made for
  struct Use {
    int texture = -1;
    std::string material;
    std::string role = "base colour";  // what the material reads it as
  };
  std::vector<Use> uses;
  // COLOR_0 (kernels/texture.h: vertex_colour): 4 floats per vertex of the scene,
  // (c0, c1, c2, 0) the uplift of its colour (white where a vertex has none); empty: none
  std::vector<float> vertex_colors;
  std::vector<std::string> warnings;   // textures that are not rendered, naming the materials
  double build_ms = 0.0;               // the uplift of every texel

  size_t texel_bytes() const { return texels.size() * sizeof(float); }
  size_t record_bytes() const { return records.size() * sizeof(DeviceTexture); }
};

TextureTables build_texture_tables(const Scene& scene);

// The mean over triangle `tri` of its material's emissive texture (the linear luminance of
// the texels a grid of 16 x 16 points reads, NEAREST, at level 0), for the light's power;
// 1 without an emissive texture.
double emission_texture_mean(const Scene& scene, const Triangle& tri);

}  // namespace stokes

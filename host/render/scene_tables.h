#pragma once
// Host-side conversion of a Scene's materials, spectra and lights into the flat tables
// the kernels read (kernels/shared/scene_layout.h): the spectrum table on the 1 nm grid,
// DeviceMaterial per material, DeviceLight per light with power-proportional pmf/cdf,
// and the triangle -> light map MIS needs at emitter hits.
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "kernels/shared/scene_layout.h"
#include "render/texture_tables.h"
#include "scene/scene.h"

namespace stokes {

struct SceneTables {
  std::vector<float> spectra;  // SPECTRUM_SAMPLES floats per row
  std::vector<DeviceMaterial> materials;
  std::vector<DeviceLight> lights;
  std::vector<int> prim_light;  // per triangle: its light, or -1
  int environment_light = -1;   // index into lights, -1 without an environment
  glm::vec4 scene_sphere{0.0f, 0.0f, 0.0f, 1.0f};  // bounding sphere: centre, radius
  double total_power = 0.0;     // Σ light power (W), for reports
  bool has_polarising = false;  // any material or camera filter that polarises (Fresnel
                                // surfaces, polarizers, retarders, rotators)
  bool has_sheets = false;      // any sheet material
  bool has_fluorescent = false; // any fluorescent material
  std::vector<float> fluorescence;  // the fluorescent materials' matrix blocks
                                    // (render/fluorescence_tables.h)
  std::vector<DeviceMaterial> camera_filters;  // the camera's filters, scene to sensor
  TextureTables textures;  // the base colour textures' records and texel table
  uint32_t alpha_masked = 0;  // materials with MATERIAL_FLAG_ALPHA_MASK
  std::vector<std::string> warnings;

  int spectrum_rows() const { return (int)(spectra.size() / SPECTRUM_SAMPLES); }
};

SceneTables build_scene_tables(const Scene& scene);

}  // namespace stokes

#pragma once
// glTF 2.0 (.gltf with external or data-URI buffers, .glb) -> Scene.
// docs/scene-format.md is the user-facing description of what is read and how.
#include <cstdint>
#include <filesystem>
#include <string>

#include "scene/scene.h"

namespace stokes {

struct LoadOptions {
  std::string camera_name;  // --camera: pick the camera (node or camera name); empty = first
  float default_aspect = 1.0f;  // aspect used to frame the scene when there is no camera
  // The most triangles the scene may have after instancing (each mesh's triangles times the
  // number of times the node graph places it), counted before anything is expanded.
  // --max-triangles N sets it; docs/scene-format.md, "Limits and hostile input".
  uint64_t max_triangles = kDefaultMaxTriangles;
  static constexpr uint64_t kDefaultMaxTriangles = 50'000'000;
};

// Throws InputError naming the file (and material/field, where it applies) on bad input.
Scene load_gltf(const std::filesystem::path& path, const LoadOptions& options = {});

}  // namespace stokes

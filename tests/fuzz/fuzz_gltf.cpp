// Fuzz target: the glTF loader (stokes::load_gltf) and the BVH built from what it loads, as
// `stokes render` does. Inputs starting with the GLB magic "glTF" are written as .glb, all
// others as .gltf (JSON). External buffers and images are resolved next to the input, in
// this process's scratch directory (with s.csv, d.csv, d.bfc of fuzz_support.h); data: URIs
// are the normal way to carry buffers and images.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "bvh/bvh.h"
#include "fuzz_support.h"
#include "scene/gltf_loader.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  stokes::fuzz::write_aux_files();  // s.csv, d.csv, d.bfc for inputs that name them
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  const bool glb = stokes::fuzz::starts_with(input, "glTF");
  auto path = stokes::fuzz::write_input(glb ? "input.glb" : "input.gltf", input);
  stokes::fuzz::expect_only_stokes_errors("load_gltf + build_bvh", [&] {
    stokes::Scene scene = stokes::load_gltf(path);
    if (!scene.triangles.empty()) {
      stokes::BvhBuildOptions options;
      options.threads = 1;
      stokes::build_bvh(scene.positions, scene.triangles, options);
    }
  });
  return 0;
}

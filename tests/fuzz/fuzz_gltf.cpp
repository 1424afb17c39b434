// Fuzz target: the glTF loader (stokes::load_gltf) and the BVH built from what it loads, as
// `stokes render` does. Inputs starting with the GLB magic "glTF" are written as .glb, all
// others as .gltf (JSON). External buffers and images are resolved next to the input, in
// this process's scratch directory (with s.csv, d.csv, d.bfc of fuzz_support.h); data: URIs
// are the normal way to carry buffers and images.
// Besides crashes, a scene that loads must have a usable camera (finite position, finite
// unit direction vectors, a field of view in (0, pi)): a camera built from a degenerate
// node transform would otherwise render NaN silently. That is reported as a finding too.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "bvh/bvh.h"
#include "fuzz_support.h"
#include "scene/gltf_loader.h"

namespace {

bool finite_unit(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) &&
         std::fabs(glm::length(v) - 1.0f) < 1e-3f;
}

void check_camera(const stokes::Camera& c) {
  const bool ok = std::isfinite(c.position.x) && std::isfinite(c.position.y) &&
                  std::isfinite(c.position.z) && finite_unit(c.forward) && finite_unit(c.up) &&
                  finite_unit(c.right) && c.yfov > 0.0f && c.yfov < 3.1416f &&
                  (c.projection != stokes::CameraProjection::kOrthographic ||
                   (std::isfinite(c.ymag) && c.ymag > 0.0f)) &&
                  std::isfinite(c.aperture_radius) && c.aperture_radius >= 0.0f &&
                  std::isfinite(c.focus_distance) && c.focus_distance >= 0.0f;
  if (!ok) {
    std::fprintf(stderr,
                 "stokes fuzz: load_gltf accepted an unusable camera '%s': position (%g, %g, %g) "
                 "forward (%g, %g, %g) up (%g, %g, %g) yfov %g ymag %g aperture %g focus %g\n",
                 c.name.c_str(), c.position.x, c.position.y, c.position.z, c.forward.x, c.forward.y,
                 c.forward.z, c.up.x, c.up.y, c.up.z, c.yfov, c.ymag, c.aperture_radius, c.focus_distance);
    std::abort();
  }
}

}  // namespace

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
    check_camera(scene.camera);
    if (!scene.triangles.empty()) {
      stokes::BvhBuildOptions options;
      options.threads = 1;
      stokes::build_bvh(scene.positions, scene.triangles, options);
    }
  });
  return 0;
}

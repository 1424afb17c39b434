#include "render/renderer.h"

#include "common/error.h"

namespace stokes {

Renderer::Renderer(ComputeDevice& device, const Scene& scene, const RenderSettings& settings) : settings_(settings) {
  if (settings.width <= 0 || settings.height <= 0) throw UsageError("the image size must be positive");
  const Bvh bvh = build_bvh(scene.positions, scene.triangles);
  bvh_stats_ = bvh.stats;
  buffers_ = std::make_unique<SceneBuffers>(upload_scene(device, scene, bvh));
  const int rows = settings.stokes ? 4 : 1;
  film_ = std::make_unique<DeviceFilm>(device, settings.width, settings.height, rows, settings.bands);
  tracer_ = std::make_unique<PathTracer>(device, *buffers_, scene.camera, settings, *film_);
}

void Renderer::render_pass() { tracer_->render_pass(); }

}  // namespace stokes

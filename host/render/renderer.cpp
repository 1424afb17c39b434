#include "render/renderer.h"

#include <cmath>

#include "common/error.h"

namespace stokes {

Renderer::Renderer(ComputeDevice& device, const Scene& scene, const RenderSettings& settings) : settings_(settings) {
  if (settings.width <= 0 || settings.height <= 0) throw UsageError("the image size must be positive");
  if (!(settings.clamp >= 0.0f) || std::isinf(settings.clamp)) throw UsageError("--clamp must be a positive number");
  init(device, scene, build_bvh(scene.positions, scene.triangles));
}

Renderer::Renderer(ComputeDevice& device, const Scene& scene, const Bvh& bvh, const RenderSettings& settings)
    : settings_(settings) {
  if (settings.width <= 0 || settings.height <= 0) throw UsageError("the image size must be positive");
  init(device, scene, bvh);
}

void Renderer::init(ComputeDevice& device, const Scene& scene, const Bvh& bvh) {
  device_ = &device;
  bvh_stats_ = bvh.stats;
  buffers_ = std::make_unique<SceneBuffers>(upload_scene(device, scene, bvh));
  const int rows = settings_.stokes ? 4 : 1;
  film_ = std::make_unique<DeviceFilm>(device, settings_.width, settings_.height, rows, settings_.bands, settings_.clamp,
                                       settings_.aov_normal || settings_.aov_depth);
  tracer_ = std::make_unique<PathTracer>(device, *buffers_, scene.camera, settings_, *film_);
}

void Renderer::render_pass() { tracer_->render_pass(); }

void Renderer::render_samples(uint32_t first, uint32_t count) {
  tracer_->set_next_sample(first);
  tracer_->render_samples(count);
}

}  // namespace stokes

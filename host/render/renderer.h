#pragma once
// The library's front door: a scene on a device, ready to render. Owns what a render is
// made of (the BVH's statistics, the scene's device buffers, the film and the path tracer),
// so the command line, the benchmarks and the tests all wire the pipeline the same way:
//
//   Renderer r(device, scene, settings);
//   for (...) r.render_pass();
//   FilmImage img = r.film();
#include <memory>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "device/device.h"
#include "film/film.h"
#include "render/device_film.h"
#include "render/integrator.h"
#include "render/scene_buffers.h"
#include "scene/scene.h"

namespace stokes {

class Renderer {
 public:
  // Builds the BVH, uploads the scene, makes the film and builds (and warms) the kernels.
  Renderer(ComputeDevice& device, const Scene& scene, const RenderSettings& settings);
  // With the scene's BVH built already (several devices share one build).
  Renderer(ComputeDevice& device, const Scene& scene, const Bvh& bvh, const RenderSettings& settings);

  void render_pass();  // one more sample per pixel
  // One more sample per pixel, the pixel samples of index `sample` (the random paths are
  // those of that index wherever it is drawn: shards, devices); the next render_pass()
  // draws sample + 1.
  void render_sample(uint32_t sample) { render_samples(sample, 1); }
  // The pixel samples of index first .. first + count − 1 (the film the same bit for bit as
  // from render_sample of each in turn; PathTracer::samples_per_run of them at a time).
  void render_samples(uint32_t first, uint32_t count);
  uint32_t samples_per_run() const { return tracer_->samples_per_run(); }
  uint32_t samples_per_pixel() const { return tracer_->samples_per_pixel(); }

  // The film so far (averaged); with Stokes output `layers` receives S1..S3.
  // With --aov (RenderSettings::aov_normal, aov_depth) `layers` receives those channels.
  FilmImage film(ExrLayers* layers = nullptr) const { return resolve_film(film_sums(), layers); }
  // The film's sums (film/band_estimator.h), for combining with other films before the
  // bands are resolved.
  FilmSums film_sums() const {
    FilmSums f = film_->sums(samples_per_pixel());
    f.aov_normal = settings_.aov_normal;
    f.aov_depth = settings_.aov_depth;
    return f;
  }
  // XYZ of every Stokes component: rows() × 3 floats per pixel, averaged.
  std::vector<float> stokes_xyz() const { return film_->stokes_xyz(samples_per_pixel()); }
  std::vector<uint32_t> sample_counts() const { return film_->sample_counts(); }
  // What the kernels dropped so far (samples with a non-finite value, rays that could not
  // be traced): one read of the device's counters, for the end of a render; film()
  // carries them too.
  FilmCounters film_counters() const { return film_->counters(); }

  const RenderSettings& settings() const { return settings_; }
  const BvhStats& bvh_stats() const { return bvh_stats_; }
  const SceneBuffers& scene_buffers() const { return *buffers_; }
  // Problems found while building the device tables (spectra clamped, ...).
  const std::vector<std::string>& warnings() const { return buffers_->tables.warnings; }
  ComputeDevice& device() { return *device_; }
  PathTracer& tracer() { return *tracer_; }
  const PathTracer& tracer() const { return *tracer_; }
  const RenderCounters& counters() const { return tracer_->counters(); }
  KernelTimes& kernel_times() { return tracer_->kernel_times(); }
  double build_ms() const { return tracer_->build_ms(); }
  int rows() const { return tracer_->rows(); }
  bool polarised() const { return tracer_->polarised(); }
  bool fluorescent() const { return tracer_->fluorescent(); }

 private:
  void init(ComputeDevice& device, const Scene& scene, const Bvh& bvh);

  RenderSettings settings_;
  BvhStats bvh_stats_;
  std::unique_ptr<SceneBuffers> buffers_;
  std::unique_ptr<DeviceFilm> film_;
  std::unique_ptr<PathTracer> tracer_;
  ComputeDevice* device_ = nullptr;
};

}  // namespace stokes

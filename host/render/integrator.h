#pragma once
// The spectral wavefront path tracer (DESIGN.md, "The wavefront loop"). One render pass
// adds one sample to every pixel; a pass runs the image through the path pool in runs
// of at most pool-size pixels, each run bounce by bounce:
//
//   generate -> [ extend -> sort -> shade (diffuse | conductor | dielectric) -> connect ]* -> accumulate
//
// Queue lengths live on the device; the host reads the counters once per bounce to know
// when a run is finished and to report queue occupancy.
#include <cstdint>
#include <memory>

#include "device/device.h"
#include "film/film.h"
#include "render/path_pool.h"
#include "render/scene_buffers.h"
#include "render/wavefront.h"
#include "scene/scene.h"

namespace stokes {

struct RenderSettings {
  int width = 512, height = 512;
  uint32_t max_depth = 8;   // scattering events along a path; 0 = emitters seen directly only
  uint32_t seed = 0;
  int wavelengths = 8;      // N of the batch: 4, 8 or 16
  BandLayout bands;         // film bands
  size_t local_size = 0;    // OpenCL work-group size; 0 = the implementation's choice
  size_t max_pool = size_t(1) << 20;  // path slots at most
  bool stokes = false;       // record S0..S3 (four Mueller rows per polarised path)
  bool depolarised_return = true;  // diffuse returns a polarised path to the plain state
                                   // (1 row only; false keeps it polarised, to measure it)
  bool fluorescence = true;  // the fluorescent path state, where the scene has fluorescent
                             // materials; false: they reflect their elastic part only (diffuse)
  bool state_stats = false;  // count the paths of each state per bounce (RenderCounters::state_paths)
  bool polarisation = true;  // the polarised path state, where the scene has polarising parts;
                             // false: the non-polarising renderer (unpolarised Fresnel,
                             // polarizers as grey filters, retarders/rotators transparent)
};

struct RenderCounters {
  uint64_t samples = 0;       // pixel samples finished
  uint64_t camera_rays = 0;
  uint64_t bounce_rays = 0;   // extension rays after the camera ray
  uint64_t shadow_rays = 0;
  uint64_t bounces = 0;       // extend launches
  double occupancy_sum = 0.0; // Σ over bounces of (rays in the queue / pool size)
  // Path vertices by state, with RenderSettings::state_stats: plain, polarised,
  // fluorescent, both (every path the sort stage sees, per bounce).
  uint64_t state_paths[4] = {};
  uint64_t shade_paths[QUEUE_SHADE_COUNT] = {};  // work items of each shade kernel
  uint64_t rays() const { return camera_rays + bounce_rays + shadow_rays; }
};

class PathTracer {
 public:
  PathTracer(ComputeDevice& device, const Scene& scene, const SceneBuffers& buffers, const RenderSettings& settings);

  // Adds one sample per pixel.
  void render_pass();
  uint32_t samples_per_pixel() const { return passes_; }
  // The film so far: sums divided by the samples per pixel. With Stokes output, `layers`
  // (when given) receives S1..S3 per band and their linear sRGB images (S1.R ... S3.B).
  FilmImage film(ExrLayers* layers = nullptr) const;
  int rows() const { return rows_; }
  // XYZ of every Stokes component: rows() × 3 floats per pixel, averaged.
  std::vector<float> stokes_xyz() const;

  const RenderCounters& counters() const { return counters_; }
  KernelTimes& kernel_times() { return stages_.times(); }
  double build_ms() const { return build_ms_; }
  size_t pool_size() const { return pool_.size; }
  bool polarised() const { return polarised_; }  // the polarised state is built and running
  bool fluorescent() const { return fluorescent_; }  // the fluorescent state is built and running

 private:
  void run(uint32_t first_sample, uint32_t count);

  bool polarised_;
  bool fluorescent_;
  int rows_;
  ComputeDevice& device_;
  const Scene& scene_;
  const SceneBuffers& buffers_;
  RenderSettings settings_;
  TraversalStages stages_;
  PathPool pool_;
  BuiltProgram sort_prog_, shade_prog_, shade_pol_prog_, shade_fluo_prog_, accumulate_prog_;
  cl::Kernel sort_, shade_[QUEUE_SHADE_COUNT], connect_, accumulate_, accumulate_fluo_;
  bool shade_used_[QUEUE_SHADE_COUNT] = {};  // which shade kernels this scene needs
  cl::Buffer film_bands_, film_xyz_;
  double build_ms_ = 0.0;
  uint32_t passes_ = 0;
  RenderCounters counters_;
};

}  // namespace stokes

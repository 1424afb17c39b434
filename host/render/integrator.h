#pragma once
// The spectral wavefront path tracer (docs/architecture.md, "The wavefront loop"). One
// render pass adds one sample to every pixel. The pool is kept full: every bounce,
// camera rays of the pass's next pixels start in the slots of the paths that ended
// (regeneration), until every pixel of the pass has started and every path has ended:
//
//   [ generate -> extend -> sort -> shade (one kernel per non-empty queue) -> connect
//     -> accumulate ]*
//
// Every launch is sized to its queue; the host writes the counter block once per bounce
// and reads it twice (after sort: the shade queues; at the end, when anything was shaded:
// the next ray queue). On CPU devices the path kernel replaces generate .. connect
// (StageFusion): every path of the bounce runs to its end in one launch.
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "device/device.h"
#include "device/kernel_config.h"
#include "render/device_film.h"
#include "render/path_pool.h"
#include "render/scene_buffers.h"
#include "render/stage.h"
#include "scene/scene.h"

namespace stokes {

// How a pass runs on the device (stokes render --kernels). kFused: the path kernel
// (kernels/trace.cl), one work-item per path from its camera ray to its end, its shadow rays
// traced where they are made: on a CPU a path's state stays in the core's caches and no
// queue is written between stages (measured: docs/performance.md). kSeparate: the wavefront
// stages, a kernel per stage over queues (what a GPU needs: small kernels, little
// divergence). kAuto: kFused on CPU devices. The image is the same bit for bit.
enum class StageFusion { kAuto, kSeparate, kFused };

// How a pass that is larger than the pool goes through it. kRegeneration: every bounce the
// slots of the paths that ended take the pass's next pixels, so the pool stays full (what a
// GPU needs to stay busy); the film is added to every bounce, in the order paths end.
// kChunks: the pass runs as pool-sized chunks of pixels, each drained before the next, and
// each added to the film at its end in pixel order; on a CPU the pool is then small enough
// to stay in the caches (launches are sized to their queues, so a draining pool costs no
// idle work-items there). Both give the same image bit for bit.
enum class PassSchedule { kAuto, kChunks, kRegeneration };

struct RenderSettings {
  int width = 512, height = 512;
  uint32_t max_depth = 8;   // scattering events along a path; 0 = emitters seen directly only
  uint32_t seed = 0;
  int wavelengths = 8;      // N of the batch: 4, 8 or 16
  BandLayout bands;         // film bands
  size_t local_size = 0;    // OpenCL work-group size; 0 = 64
  size_t max_pool = 0;      // path slots at most; 0 = the device's default (2^15 on CPUs, 2^18 else)
  uint32_t samples_per_run = 0;  // samples of a pixel a chunk draws together; 0 = kSamplesPerRun
                                 // (1 with regeneration or AOVs, whatever is asked)
  bool stokes = false;       // record S0..S3 (four Mueller rows per polarised path)
  bool depolarised_return = true;  // diffuse returns a polarised path to the plain state
                                   // (1 row only; false keeps it polarised, to measure it)
  bool fluorescence = true;  // the fluorescent path state, where the scene has fluorescent
                             // materials; false: they reflect their elastic part only (diffuse)
  bool state_stats = false;  // count the paths of each state per bounce (RenderCounters::state_paths)
  StageFusion fusion = StageFusion::kAuto;  // kAuto: fused on CPU devices
  PassSchedule schedule = PassSchedule::kAuto;  // kAuto: chunks on CPU devices
  // --clamp: each wavelength lane's spectral radiance (S0, W·m⁻²·sr⁻¹·nm⁻¹) at most this
  // where a sample reaches the film, its S1..S3 scaled alike (kernels/accumulate.cl); biased
  // (removes energy), for fireflies. 0 = off (the image unchanged bit for bit).
  float clamp = 0.0f;
  // --aov normal,depth: the EXR channels N.X N.Y N.Z (the first hit's shading normal) and Z
  // (its camera-space depth), means over the samples that hit a surface (kernels/aov.h)
  bool aov_normal = false, aov_depth = false;
  bool polarisation = true;  // the polarised path state, where the scene has polarising parts;
                             // false: the non-polarising renderer (unpolarised Fresnel,
                             // polarizers as grey filters, retarders/rotators transparent)
};

struct RenderCounters {
  uint64_t samples = 0;       // pixel samples finished
  uint64_t camera_rays = 0;
  uint64_t bounce_rays = 0;   // extension rays after the camera ray
  uint64_t shadow_rays = 0;
  uint64_t bounces = 0;       // loop iterations (extend launches)
  double occupancy_sum = 0.0; // Σ over bounces of (rays in the queue / pool size)
  uint64_t launched_items = 0;  // work-items launched (global sizes) by the loop
  uint64_t working_items = 0;   // of those, the ones with a queue entry to work on
  // Path vertices by state, with RenderSettings::state_stats: plain, polarised,
  // fluorescent, both (every path the sort stage sees, per bounce).
  uint64_t state_paths[4] = {};
  uint64_t shade_paths[QUEUE_SHADE_COUNT] = {};  // work items of each shade kernel
  uint64_t rays() const { return camera_rays + bounce_rays + shadow_rays; }
};

// Samples of a pixel a CPU chunk draws at most (PathTracer::samples_per_run): measured on
// the gold sphere with Stokes output, docs/performance.md.
constexpr uint32_t kSamplesPerRun = 8;

// The kernel configuration a scene and settings need (which path states run).
KernelConfig kernel_config_for(const RenderSettings& settings, const SceneBuffers& scene, const DeviceInfo& device);

class PathTracer {
 public:
  // Builds (and warms: compiles every launch configuration of) the stages this scene needs;
  // accumulates into `film` (the same size and rows as the settings).
  PathTracer(ComputeDevice& device, const SceneBuffers& scene, const Camera& camera, const RenderSettings& settings,
             DeviceFilm& film);

  // Adds one sample per pixel to the film.
  void render_pass() { render_samples(1); }
  // Adds `count` samples per pixel (indices next_sample() .. + count − 1), at most
  // samples_per_run() of them in each pixel's run: with chunks, a chunk then holds a pixel's
  // samples in consecutive slots and accumulates them one after another while the pixel's
  // part of the film is in the core's cache. The film is the same bit for bit as from
  // `count` passes.
  void render_samples(uint32_t count);
  // How many samples of a pixel a chunk draws at most: RenderSettings::samples_per_run
  // (kSamplesPerRun by default) with chunks (CPU devices) unless AOVs are recorded (the sort
  // stage adds them to the film at a camera ray's first hit, kernels/aov.h), else 1. With
  // fluorescent paths too: accumulate_film folds them (their crosstalk) itself, each in its
  // turn among its pixel's samples, so the film is the same bit for bit as one per run.
  uint32_t samples_per_run() const { return samples_per_run_; }
  uint32_t samples_per_pixel() const { return passes_; }
  // The sample index (within each pixel) of the next pass: 0 at first, then one more after
  // every pass. A shard or a device of several starts elsewhere; the random path of a
  // pixel sample depends only on (seed, pixel, sample index), wherever it is drawn.
  void set_next_sample(uint32_t sample) { next_sample_ = sample; }
  uint32_t next_sample() const { return next_sample_; }

  const RenderCounters& counters() const { return counters_; }
  KernelTimes& kernel_times() { return launcher_.times(); }
  double build_ms() const { return build_ms_; }  // programs built + first launches (compilation)
  size_t pool_size() const { return pool_.size; }
  int rows() const { return config_.rows; }
  bool polarised() const { return config_.polarisation; }  // the polarised state is built and running
  bool fluorescent() const { return config_.fluorescence; }  // the fluorescent state is built and running
  bool fused() const { return fused_; }  // the path kernel runs (StageFusion::kFused)
  bool chunked() const { return chunked_; }  // passes run in pool-sized chunks (no regeneration)
  const KernelConfig& config() const { return config_; }

 private:
  // `samples` samples (next_sample_ ..) for each of these pixels; more than one only when
  // count × samples fits in the pool
  void run_pixels(uint32_t first, uint32_t count, uint32_t samples);
  void write_control();
  void read_counts();

  ComputeDevice& device_;
  RenderSettings settings_;
  bool fused_;
  KernelConfig config_;
  PathPool pool_;
  DeviceFilm& film_;
  ProgramSet programs_;
  Launcher launcher_;
  Stage generate_, extend_, sort_, trace_, connect_, accumulate_, accumulate_fluo_;
  Stage shade_[QUEUE_SHADE_COUNT];
  std::vector<cl_int> control_, counts_;  // the counter block as written / as read
  std::vector<cl_int> free_stack_;        // the free slot stack of a pass's start
  bool chunked_ = false;
  uint32_t samples_per_run_ = 1;
  double build_ms_ = 0.0;
  uint64_t launched_base_ = 0;  // launcher_.launched_items() after the warm-up
  uint32_t passes_ = 0;
  uint32_t next_sample_ = 0;  // the sample index of the next pass (QUEUE_GEN_SAMPLE)
  RenderCounters counters_;
};

}  // namespace stokes

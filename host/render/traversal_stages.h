#pragma once
// The traversal stages alone, without the path tracer: camera rays, closest hit and any
// hit over a path pool, for the traversal tests and benchmarks. The same kernels and the
// same argument binding as the path tracer (integrator.h); the caller fills the queues.
#include <CL/opencl.hpp>
#include <string>

#include "device/device.h"
#include "device/kernel_config.h"
#include "render/device_film.h"
#include "render/path_pool.h"
#include "render/scene_buffers.h"
#include "render/stage.h"
#include "scene/scene.h"

namespace stokes {

struct StageOptions {
  int wavelengths = 8;    // STOKES_NWL
  size_t local_size = 0;  // work-group size; 0 = 64
};

class TraversalStages {
 public:
  TraversalStages(ComputeDevice& device, const SceneBuffers& scene, PathPool& pool, const StageOptions& options = {});

  // Camera rays for `count` pixels from `first_pixel` on, sample `sample`, into pool slots
  // 0 .. count-1 (ray queue half 0, in slot order).
  void generate(const Camera& camera, int width, int height, uint32_t first_pixel, uint32_t count, uint32_t sample,
                uint32_t seed);
  // Closest hit for the first `items` entries of ray queue half 0.
  void extend(size_t items);
  // Any hit (shadow_visible) for the first `items` shadow rays.
  void connect(size_t items);
  // Waits for everything enqueued and adds the finished launches to times().
  void sync() { launcher_.sync(); }

  double build_ms() const { return programs_.build_ms(); }
  KernelTimes& times() { return launcher_.times(); }
  const ProgramOptions& program_options() const { return programs_.options(); }
  Launcher& launcher() { return launcher_; }

 private:
  void rebind(const Camera& camera, int width, int height, uint32_t seed);
  void set_counts(int ray, int shadow, int gen, int gen_pixel, int gen_sample, int free_slots);

  ComputeDevice& device_;
  const SceneBuffers& scene_;
  PathPool& pool_;
  KernelConfig config_;
  DeviceFilm film_;  // 1 × 1: the kernels' film arguments (unused by these stages)
  ProgramSet programs_;
  Launcher launcher_;
  Stage generate_, extend_, connect_;
};

}  // namespace stokes

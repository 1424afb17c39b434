#pragma once
// One measured render for the benchmarks: a warm-up pass, then timed passes of a scene at
// fixed settings. Returns, as JSON: Msamples/s, Mrays/s by kind, device time per kernel
// (OpenCL profiling), queue occupancy, shade work per sample, the share of each path state
// (when counted), the band variance and the Monte Carlo efficiency 1 / (variance × time),
// and the kernel build time.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "device/device.h"
#include "render/integrator.h"
#include "scene/scene.h"

namespace stokes::bench {

struct RunSettings {
  int width = 256, height = 256, passes = 8;
  uint32_t max_depth = 8;
  size_t local_size = 0;
  size_t max_pool = 0;
  StageFusion fusion = StageFusion::kAuto;  // path slots at most (0: the renderer's default)
};

struct RunOptions {
  bool polarisation = true, depolarised_return = true, fluorescence = true;
  bool state_stats = false;  // count path states (costs atomics: do not time such runs)
};

// The device a benchmark ran on, as its JSON records it.
nlohmann::json device_json(const DeviceInfo& info);

// A committed or given scene, loaded (the camera's aspect from `settings`).
struct BenchScene {
  Scene scene;
};
BenchScene load_bench_scene(const std::string& file, const RunSettings& settings,
                            const std::vector<CameraFilter>& camera_filters = {});

// Renders `scene` with a fresh Renderer (its kernel build and first-launch compilation
// reported apart, as kernel_build_ms), one warm-up pass, then the timed passes.
nlohmann::json run_one(ComputeDevice& device, const Scene& scene, const RunSettings& settings, int wavelengths,
                       const RunOptions& options = {});

}  // namespace stokes::bench

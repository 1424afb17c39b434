#pragma once
// One image on several OpenCL devices in one process (stokes render --device all|0,2;
// docs/scaling.md). Every device renders whole passes — sample indices for every pixel —
// on its own film; a device that finishes its passes takes the next sample indices not yet
// taken (a few consecutive ones at a time where its Renderer draws several samples per
// pixel in a run: CPU devices), so faster devices take more (dynamic, no speed to measure
// or guess). The films' sums are added on the host and the bands resolved once from the
// total (their estimate is a ratio of sums: film/band_estimator.h). Sample s of pixel p is the same random
// path whichever device draws it (kernels/rng.h), so the image equals the one-device image
// for the seed within float rounding.
//
// A device that fails (out of memory, a driver error) is left out with a warning naming
// it: its film is dropped and its samples are drawn again by the others; only when every
// device failed is the error thrown. With one device nothing runs on another thread.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "device/device.h"
#include "film/exr_metadata.h"
#include "film/film.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace stokes {

class MultiDeviceRenderer {
 public:
  // Opens every device and builds a Renderer on each (in parallel, one BVH for all). A
  // device that cannot be opened or built is left out (warnings()); when none is left, the
  // first device's error is thrown.
  MultiDeviceRenderer(const std::vector<DeviceInfo>& devices, const Scene& scene, const RenderSettings& settings);
  ~MultiDeviceRenderer();

  struct Hooks {
    // Checked before a device takes another sample index, once one sample is done: true
    // ends the render after the passes under way (Ctrl-C).
    std::function<bool()> stop;
    // Samples per pixel done so far, after every pass (called under a lock).
    std::function<void(uint32_t done)> progress;
    // Before device `device` (index into devices()) draws `sample`, on its thread; what it
    // throws counts as that device failing (tests inject failures here).
    std::function<void(size_t device, uint32_t sample)> before_pass;
  };
  // Renders the pixel samples of index first .. first + count - 1.
  void render(uint32_t first, uint32_t count, const Hooks& hooks);

  uint32_t samples_per_pixel() const;  // over the devices in use
  SampleRanges sample_ranges() const;  // the sample indices the film holds
  // The films' sums added, then resolved (see Renderer::film); counters summed.
  FilmImage film(ExrLayers* layers = nullptr) const;
  std::vector<float> stokes_xyz() const;
  // The samples each pixel kept over the devices (film/film.h: some may be dropped).
  std::vector<uint32_t> pixel_samples() const;
  RenderCounters counters() const;  // summed over the devices in use
  double build_ms() const;          // the slowest device's kernel build (they build in parallel)

  struct DeviceShare {
    std::string name;
    int index = 0;         // in stokes devices
    uint32_t samples = 0;  // samples per pixel in the film
    bool failed = false;
  };
  std::vector<DeviceShare> shares() const;
  // Devices left out, one sentence each naming the device and its error.
  const std::vector<std::string>& warnings() const { return warnings_; }
  // The first device in use: its scene tables, BVH statistics and kernel configuration are
  // every device's.
  const Renderer& first() const;
  size_t devices_in_use() const;

 private:
  struct Slot;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<std::string> warnings_;
};

}  // namespace stokes

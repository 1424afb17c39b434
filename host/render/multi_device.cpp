#include "render/multi_device.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "common/error.h"
#include "film/band_estimator.h"

namespace stokes {

struct MultiDeviceRenderer::Slot {
  DeviceInfo info;
  std::unique_ptr<ComputeDevice> device;
  std::unique_ptr<Renderer> renderer;
  std::vector<uint32_t> samples;  // the sample indices its film holds
  bool failed = false;
  bool usable() const { return renderer && !failed; }
};

namespace {

std::string what_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const cl::Error& c) {
    return std::string("OpenCL call ") + c.what() + " failed: " + cl_error_name(c.err());
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "unknown error";
  }
}

void add_counters(RenderCounters& a, const RenderCounters& b) {
  a.samples += b.samples;
  a.camera_rays += b.camera_rays;
  a.bounce_rays += b.bounce_rays;
  a.shadow_rays += b.shadow_rays;
  a.bounces += b.bounces;
  a.occupancy_sum += b.occupancy_sum;
  a.launched_items += b.launched_items;
  a.working_items += b.working_items;
  for (int i = 0; i < 4; ++i) a.state_paths[i] += b.state_paths[i];
  for (int i = 0; i < QUEUE_SHADE_COUNT; ++i) a.shade_paths[i] += b.shade_paths[i];
}

// Runs f(i) for every i in [0, n), on threads when n > 1.
template <class F>
void for_each_parallel(size_t n, F&& f) {
  if (n == 1) {
    f(0);
    return;
  }
  std::vector<std::thread> threads;
  threads.reserve(n);
  for (size_t i = 0; i < n; ++i) threads.emplace_back([&f, i] { f(i); });
  for (auto& t : threads) t.join();
}

}  // namespace

MultiDeviceRenderer::MultiDeviceRenderer(const std::vector<DeviceInfo>& devices, const Scene& scene,
                                         const RenderSettings& settings) {
  if (devices.empty()) throw std::invalid_argument("MultiDeviceRenderer: no device");
  if (settings.width <= 0 || settings.height <= 0) throw UsageError("the image size must be positive");
  const Bvh bvh = build_bvh(scene.positions, scene.triangles);
  for (const DeviceInfo& d : devices) {
    slots_.push_back(std::make_unique<Slot>());
    slots_.back()->info = d;
  }
  std::vector<std::exception_ptr> errors(slots_.size());
  for_each_parallel(slots_.size(), [&](size_t i) {
    Slot& s = *slots_[i];
    try {
      s.device = std::make_unique<ComputeDevice>(s.info);
      s.renderer = std::make_unique<Renderer>(*s.device, scene, bvh, settings);
    } catch (...) {
      errors[i] = std::current_exception();
      s.renderer.reset();
    }
  });
  bool any = false;
  for (size_t i = 0; i < slots_.size(); ++i) any = any || slots_[i]->renderer != nullptr;
  if (!any) std::rethrow_exception(errors[0]);
  for (size_t i = 0; i < slots_.size(); ++i)
    if (errors[i])
      warnings_.push_back("device " + std::to_string(slots_[i]->info.index) + " '" + slots_[i]->info.name +
                          "' left out: " + what_of(errors[i]));
}

MultiDeviceRenderer::~MultiDeviceRenderer() = default;

namespace {
struct Batch {  // sample indices first .. first + count − 1
  uint32_t first = 0, count = 0;
};
}  // namespace

void MultiDeviceRenderer::render(uint32_t first, uint32_t count, const Hooks& hooks) {
  std::mutex m;
  std::vector<uint32_t> todo;  // sample indices to draw, the last first
  for (uint32_t k = count; k > 0; --k) todo.push_back(first + k - 1);
  std::atomic<uint32_t> done{samples_per_pixel()};
  bool stopped = false;
  // A device takes the lowest sample indices not taken yet: consecutive ones, at most its
  // samples_per_run and at most its share of what is left (so that every device gets work
  // while there is some).
  size_t sharing = 1;  // devices in use
  auto take = [&](size_t device, Batch* b) {
    std::lock_guard<std::mutex> lock(m);
    if (!stopped && hooks.stop && done.load() > 0 && hooks.stop()) stopped = true;
    if (stopped || todo.empty()) return false;
    const uint32_t most = std::max<uint32_t>(
        1, std::min<uint32_t>(slots_[device]->renderer->samples_per_run(), (uint32_t)(todo.size() / sharing)));
    b->first = todo.back();
    b->count = 0;
    while (b->count < most && !todo.empty() && todo.back() == b->first + b->count) {
      todo.pop_back();
      ++b->count;
    }
    return true;
  };
  std::exception_ptr last_error;
  for (;;) {
    std::vector<size_t> active;
    for (size_t i = 0; i < slots_.size(); ++i)
      if (slots_[i]->usable()) active.push_back(i);
    if (active.empty()) {
      if (last_error) std::rethrow_exception(last_error);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(m);
      if (stopped || todo.empty()) return;
    }
    // every device starts with its first indices, in the order given
    sharing = active.size();
    std::vector<Batch> start(active.size());
    std::vector<bool> has_start(active.size());
    for (size_t a = 0; a < active.size(); ++a) has_start[a] = take(active[a], &start[a]);
    for_each_parallel(active.size(), [&](size_t a) {
      Slot& s = *slots_[active[a]];
      Batch batch = start[a];
      bool have = has_start[a];
      try {
        while (have) {
          if (hooks.before_pass)
            for (uint32_t j = 0; j < batch.count; ++j) hooks.before_pass(active[a], batch.first + j);
          s.renderer->render_samples(batch.first, batch.count);
          {
            std::lock_guard<std::mutex> lock(m);
            for (uint32_t j = 0; j < batch.count; ++j) s.samples.push_back(batch.first + j);
            done += batch.count;
            if (hooks.progress) hooks.progress(done.load());
          }
          have = take(active[a], &batch);
        }
      } catch (...) {
        // the device's film may hold part of a pass: dropped, and every sample it held
        // (and the ones it was drawing) drawn again by the others
        std::lock_guard<std::mutex> lock(m);
        s.failed = true;
        last_error = std::current_exception();
        warnings_.push_back("device " + std::to_string(s.info.index) + " '" + s.info.name +
                            "' failed: " + what_of(last_error) + "; its samples were drawn on the other devices");
        if (have)
          for (uint32_t j = 0; j < batch.count; ++j) todo.push_back(batch.first + j);
        for (uint32_t x : s.samples) todo.push_back(x);
        done -= (uint32_t)s.samples.size();
        s.samples.clear();
        std::sort(todo.rbegin(), todo.rend());  // the lowest index last: taken first
      }
    });
  }
}

uint32_t MultiDeviceRenderer::samples_per_pixel() const {
  uint32_t n = 0;
  for (const auto& s : slots_)
    if (s->usable()) n += (uint32_t)s->samples.size();
  return n;
}

SampleRanges MultiDeviceRenderer::sample_ranges() const {
  SampleRanges r;
  for (const auto& s : slots_)
    if (s->usable())
      for (uint32_t x : s->samples) r.add(SampleRanges(x, uint64_t(x) + 1));
  return r;
}

FilmImage MultiDeviceRenderer::film(ExrLayers* layers) const {
  // the devices' raw sums added, then the bands resolved once (their estimate is a ratio of
  // sums: film/band_estimator.h)
  std::unique_ptr<FilmSums> sum;
  for (const auto& s : slots_) {
    if (!s->usable() || s->samples.empty()) continue;
    if (!sum)
      sum = std::make_unique<FilmSums>(s->renderer->film_sums());
    else
      sum->add(s->renderer->film_sums());
  }
  if (!sum) return first().film(layers);
  return resolve_film(*sum, layers);
}

std::vector<float> MultiDeviceRenderer::stokes_xyz() const {
  std::vector<std::vector<float>> xyz;
  std::vector<std::vector<uint32_t>> counts;
  for (const auto& s : slots_) {
    if (!s->usable() || s->samples.empty()) continue;
    xyz.push_back(s->renderer->stokes_xyz());
    counts.push_back(s->renderer->sample_counts());
  }
  if (xyz.empty()) return first().stokes_xyz();
  if (xyz.size() == 1) return xyz[0];
  const size_t npix = counts[0].size(), k = npix ? xyz[0].size() / npix : 0;
  std::vector<float> out(xyz[0].size(), 0.0f);
  for (size_t p = 0; p < npix; ++p) {
    double wsum = 0.0;
    for (size_t d = 0; d < xyz.size(); ++d) wsum += counts[d][p];
    if (wsum == 0.0) continue;
    for (size_t j = 0; j < k; ++j) {
      double sum = 0.0;
      for (size_t d = 0; d < xyz.size(); ++d) sum += double(counts[d][p]) * xyz[d][p * k + j];
      out[p * k + j] = float(sum / wsum);
    }
  }
  return out;
}

std::vector<uint32_t> MultiDeviceRenderer::pixel_samples() const {
  std::vector<uint32_t> n;
  for (const auto& s : slots_) {
    if (!s->usable() || s->samples.empty()) continue;
    const std::vector<uint32_t> c = s->renderer->sample_counts();
    if (n.empty()) n.assign(c.size(), 0);
    for (size_t p = 0; p < c.size() && p < n.size(); ++p) n[p] += c[p];
  }
  return n;
}

RenderCounters MultiDeviceRenderer::counters() const {
  RenderCounters c;
  for (const auto& s : slots_)
    if (s->usable()) add_counters(c, s->renderer->counters());
  return c;
}

double MultiDeviceRenderer::build_ms() const {
  double ms = 0.0;
  for (const auto& s : slots_)
    if (s->renderer) ms = std::max(ms, s->renderer->build_ms());
  return ms;
}

std::vector<MultiDeviceRenderer::DeviceShare> MultiDeviceRenderer::shares() const {
  std::vector<DeviceShare> out;
  for (const auto& s : slots_) out.push_back({s->info.name, s->info.index, (uint32_t)s->samples.size(), !s->usable()});
  return out;
}

const Renderer& MultiDeviceRenderer::first() const {
  for (const auto& s : slots_)
    if (s->usable()) return *s->renderer;
  for (const auto& s : slots_)
    if (s->renderer) return *s->renderer;
  throw std::logic_error("MultiDeviceRenderer: no renderer");
}

size_t MultiDeviceRenderer::devices_in_use() const {
  size_t n = 0;
  for (const auto& s : slots_) n += s->usable() ? 1 : 0;
  return n;
}

}  // namespace stokes

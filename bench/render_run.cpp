#include "render_run.h"

#include <chrono>
#include <cmath>

#include "bvh/bvh.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"

namespace stokes::bench {

using json = nlohmann::json;

json device_json(const DeviceInfo& info) {
  return {{"name", info.name}, {"platform", info.platform_name}, {"type", info.type},
          {"compute_units", info.compute_units}, {"driver", info.driver_version}};
}

BenchScene load_bench_scene(const std::string& file, const RunSettings& settings,
                            const std::vector<CameraFilter>& camera_filters) {
  LoadOptions lo;
  lo.default_aspect = (float)settings.width / settings.height;
  BenchScene b;
  b.scene = load_gltf(file, lo);
  if (!camera_filters.empty()) b.scene.camera.filters = camera_filters;
  return b;
}

json run_one(ComputeDevice& device, const Scene& scene, const RunSettings& args, int nwl, const RunOptions& o) {
  RenderSettings rs;
  rs.polarisation = o.polarisation;
  rs.depolarised_return = o.depolarised_return;
  rs.fluorescence = o.fluorescence;
  rs.state_stats = o.state_stats;
  rs.width = args.width;
  rs.height = args.height;
  rs.max_depth = args.max_depth;
  rs.wavelengths = nwl;
  rs.local_size = args.local_size;
  rs.max_pool = args.max_pool;
  rs.fusion = args.fusion;
  Renderer pt(device, scene, rs);
  pt.render_pass();  // warm-up: first-launch costs stay out of the timing
  const RenderCounters c0 = pt.counters();
  const KernelTimes t0 = pt.kernel_times();
  const size_t nb = (size_t)rs.width * rs.height * rs.bands.count();
  std::vector<double> s1(nb, 0.0), s2(nb, 0.0);
  // the unbiased band estimate s0 × coverage (film/film.h): the running mean over the passes,
  // linear in the samples, so a pass's own value is a difference of two (the resolved s0, a
  // ratio of sums, is not)
  auto unbiased = [](const FilmImage& f) {
    std::vector<float> u = f.s0;
    if (!f.band_coverage.empty())
      for (size_t i = 0; i < u.size(); ++i) u[i] *= f.band_coverage[i];
    return u;
  };
  std::vector<float> prev = unbiased(pt.film());
  double wall = 0.0;
  // a timed pass draws the samples per pixel that one run of the tracer holds (several on
  // CPU devices), as stokes render does
  const uint32_t k = pt.samples_per_run();
  for (int p = 0; p < args.passes; ++p) {
    const auto t = std::chrono::steady_clock::now();
    pt.tracer().render_samples(k);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    const std::vector<float> cur = unbiased(pt.film());  // running mean over passes_done passes
    const double n = pt.samples_per_pixel();
    for (size_t i = 0; i < nb; ++i) {
      const double v = cur[i] * n - prev[i] * (n - k);  // this pass alone: k samples' sum
      s1[i] += v;
      s2[i] += v * v;
    }
    prev = cur;
  }
  double var_sum = 0.0, mean_sum = 0.0;
  for (size_t i = 0; i < nb; ++i) {
    const double m = s1[i] / args.passes;
    // the variance of one sample: that of a pass's sum of k, over k; the mean of one sample
    var_sum += std::max(0.0, (s2[i] / args.passes - m * m) * args.passes / (args.passes - 1.0)) / k;
    mean_sum += m / k;
  }
  const double mean_var = var_sum / nb, mean_value = mean_sum / nb;
  const RenderCounters& c = pt.counters();
  const double samples = (double)(c.samples - c0.samples);
  json kernels = json::object();
  for (const auto& [name, ms] : pt.kernel_times().ms) {
    auto it = t0.ms.find(name);
    kernels[name] = ms - (it == t0.ms.end() ? 0.0 : it->second);
  }
  const double bounces = (double)(c.bounces - c0.bounces);
  const double span_ms = pt.kernel_times().span_ms - t0.span_ms;
  json states = json::object(), shade = json::object();
  if (o.state_stats) {
    static const char* names[4] = {"plain", "polarised", "fluorescent", "both"};
    double total = 0.0;
    for (int i = 0; i < 4; ++i) total += (double)(c.state_paths[i] - c0.state_paths[i]);
    for (int i = 0; i < 4; ++i) states[names[i]] = total > 0 ? (c.state_paths[i] - c0.state_paths[i]) / total : 0.0;
  }
  // each shade family by its kernel's name without "shade_" (STOKES_SHADE_QUEUES)
  static const char* shade_names[QUEUE_SHADE_COUNT] = {
#define STOKES_SHADE_NAME_(id, kernel, file, when, vertex, family) #kernel + 6,
      STOKES_SHADE_QUEUES(STOKES_SHADE_NAME_)
#undef STOKES_SHADE_NAME_
  };
  for (int f = 0; f < QUEUE_SHADE_COUNT; ++f)
    if (c.shade_paths[f] > c0.shade_paths[f])
      shade[shade_names[f]] = (double)(c.shade_paths[f] - c0.shade_paths[f]) / samples;
  return {{"wavelengths", nwl},
          {"polarised_state", pt.polarised()},
          {"fluorescent_state", pt.fluorescent()},
          {"state_shares", states},
          {"shade_items_per_sample", shade},
          {"passes", args.passes},
          {"wall_s", wall},
          {"msamples_s", samples / wall * 1e-6},
          {"mrays_s",
           {{"camera", (c.camera_rays - c0.camera_rays) / wall * 1e-6},
            {"bounce", (c.bounce_rays - c0.bounce_rays) / wall * 1e-6},
            {"shadow", (c.shadow_rays - c0.shadow_rays) / wall * 1e-6},
            {"total", (c.rays() - c0.rays()) / wall * 1e-6}}},
          {"kernel_ms", kernels},
          {"device_span_ms", span_ms},
          {"mean_queue_occupancy", bounces > 0 ? (c.occupancy_sum - c0.occupancy_sum) / bounces : 0.0},
          {"working_item_share", c.launched_items > c0.launched_items
                                     ? (double)(c.working_items - c0.working_items) / (c.launched_items - c0.launched_items)
                                     : 0.0},
          {"pool_size", pt.tracer().pool_size()},
          {"fused_extend_sort", pt.tracer().fused()},
          {"bounces_per_pass", bounces / args.passes},  // (a pass of samples_per_pass samples)
          {"band_variance_per_sample", mean_var},
          {"relative_noise", mean_value > 0 ? std::sqrt(mean_var) / mean_value : 0.0},
          {"samples_per_pass", k},
          {"efficiency", mean_var > 0 ? 1.0 / (mean_var * wall / (args.passes * (double)k)) : 0.0},
          {"kernel_build_ms", pt.build_ms()}};
}


}  // namespace stokes::bench

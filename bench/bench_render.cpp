// Render benchmark: every committed scene at fixed settings for N = 4, 8 and 16
// wavelengths per path. Reports, as one JSON object on stdout: Msamples/s, Mrays/s by
// kind (camera, bounce, shadow), device time per kernel (OpenCL profiling), mean queue
// occupancy, and the Monte Carlo efficiency of each N (1 / (variance × time), variance of
// the spectral bands estimated from independent passes), which is what the default N is
// chosen by.
//
// Then polarisation on vs off, fluorescence on vs off, and the share of each path state.
//
//   bench_render [--scenes a.gltf,b.gltf] [--res WxH] [--passes K] [--device D] [--max-depth D]
//                [--wavelengths 4,8,16] [--no-polarisation-comparison] [--pool MAX_PATHS]
//                [--fusion auto|on|off]
//                [--fluorescence-scene f.gltf] [--states-scene s.gltf]
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "common/version.h"
#include "bvh/bvh.h"
#include "common/error.h"
#include "device/device.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"
#include "render_run.h"

using namespace stokes;
using namespace stokes::bench;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Args {
  std::vector<std::string> scenes;
  int width = 256, height = 256, passes = 8;
  size_t local_size = 0, max_pool = 0;
  StageFusion fusion = StageFusion::kAuto;
  uint32_t max_depth = 8;
  std::string device;
  std::vector<int> wavelengths{4, 8, 16};
  bool polarisation_comparison = true;
  std::string fluorescence_scene = std::string(STOKES_SOURCE_DIR) + "/scenes/cornell_fluorescent.gltf";
  std::string states_scene = std::string(STOKES_SOURCE_DIR) + "/scenes/states.gltf";
};

Args parse(int argc, char** argv) {
  Args a;
  for (const char* s : {"cornell", "metals", "glass"})
    a.scenes.push_back(std::string(STOKES_SOURCE_DIR) + "/scenes/" + s + ".gltf");
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(s + " needs a value");
      return argv[++i];
    };
    if (s == "--scenes") {
      a.scenes.clear();
      std::stringstream ss(next());
      for (std::string f; std::getline(ss, f, ',');)
        if (!f.empty()) a.scenes.push_back(f);  // --scenes "" runs only the fluorescence/state parts
    } else if (s == "--res") {
      std::string v = next();
      if (std::sscanf(v.c_str(), "%dx%d", &a.width, &a.height) != 2 || a.width <= 0 || a.height <= 0)
        throw UsageError("--res wants WxH");
    } else if (s == "--passes") {
      a.passes = std::max(2, std::atoi(next().c_str()));
    } else if (s == "--max-depth") {
      a.max_depth = (uint32_t)std::atoi(next().c_str());
    } else if (s == "--local-size") {
      a.local_size = std::strtoul(next().c_str(), nullptr, 10);
    } else if (s == "--fusion") {
      const std::string v = next();
      if (v != "auto" && v != "on" && v != "off") throw UsageError("--fusion wants auto, on or off");
      a.fusion = v == "on" ? StageFusion::kFused : v == "off" ? StageFusion::kSeparate : StageFusion::kAuto;
    } else if (s == "--pool") {
      a.max_pool = std::strtoul(next().c_str(), nullptr, 10);
    } else if (s == "--wavelengths") {
      a.wavelengths.clear();
      std::stringstream ss(next());
      for (std::string f; std::getline(ss, f, ',');) a.wavelengths.push_back(std::atoi(f.c_str()));
    } else if (s == "--no-polarisation-comparison") {
      a.polarisation_comparison = false;
    } else if (s == "--device") {
      a.device = next();
    } else if (s == "--fluorescence-scene") {
      a.fluorescence_scene = next();  // "" skips the comparison
    } else if (s == "--states-scene") {
      a.states_scene = next();
    } else {
      throw UsageError("unknown option '" + s + "'");
    }
  }
  return a;
}

RunSettings settings_of(const Args& a) {
  RunSettings r;
  r.width = a.width;
  r.height = a.height;
  r.passes = a.passes;
  r.max_depth = a.max_depth;
  r.local_size = a.local_size;
  r.max_pool = a.max_pool;
  r.fusion = a.fusion;
  return r;
}

int run(const Args& args) {
  const RunSettings rs = settings_of(args);
  json out;
  out["benchmark"] = "render";
  out["commit"] = git_commit();
  out["settings"] = {{"res", std::to_string(args.width) + "x" + std::to_string(args.height)},
                     {"passes", args.passes},
                     {"max_depth", args.max_depth},
                     {"local_size", args.local_size},
                     {"max_pool", args.max_pool},
                     {"bands", "380:780:10"},
                     {"timing", "wall time of the timed passes, after one warm-up pass"}};
  DeviceInfo info = select_device(args.device);
  ComputeDevice device(info);
  out["device"] = device_json(info);
  json scenes = json::array();
  for (const std::string& file : args.scenes) {
    std::cerr << "bench_render: " << file << "\n";
    const BenchScene b = load_bench_scene(file, rs);
    const Scene& scene = b.scene;
    json runs = json::array();
    double e8 = 0.0;
    for (int nwl : args.wavelengths) {
      runs.push_back(run_one(device, scene, rs, nwl));
      if (nwl == 8) e8 = runs.back()["efficiency"].get<double>();
    }
    // efficiency relative to N = 8
    for (auto& r : runs) r["efficiency_vs_n8"] = e8 > 0 ? r["efficiency"].get<double>() / e8 : 0.0;
    scenes.push_back({{"scene", fs::path(file).filename().string()}, {"triangles", scene.triangles.size()},
                      {"runs", runs}});
  }
  out["scenes"] = scenes;

  // The seed's comparison: polarisation on vs off, N = 8, in the same run. A scene without
  // polarising parts (cornell) must cost the same; metals and glass are seen through a
  // horizontal camera polariser.
  json pol = json::array();
  for (const std::string& file : args.polarisation_comparison ? args.scenes : std::vector<std::string>{}) {
    const bool through_polariser = fs::path(file).stem() != "cornell";
    CameraFilter polariser;
    polariser.type = MaterialType::kPolarizer;
    const BenchScene b =
        load_bench_scene(file, rs, through_polariser ? std::vector<CameraFilter>{polariser} : std::vector<CameraFilter>{});
    const Scene& scene = b.scene;
    std::cerr << "bench_render: polarisation on/off, " << file << "\n";
    RunOptions o_off, o_on, o_stay;
    o_off.polarisation = false;
    o_stay.depolarised_return = false;
    json off = run_one(device, scene, rs, 8, o_off);
    json on = run_one(device, scene, rs, 8, o_on);
    // what returning depolarised paths to the plain state saves
    json stay = run_one(device, scene, rs, 8, o_stay);
    pol.push_back({{"scene", fs::path(file).filename().string()},
                   {"camera_polariser", through_polariser},
                   {"polarised_state_built", on["polarised_state"]},
                   {"msamples_s_off", off["msamples_s"]},
                   {"msamples_s_on", on["msamples_s"]},
                   {"time_ratio_on_over_off", off["msamples_s"].get<double>() / on["msamples_s"].get<double>()},
                   {"msamples_s_on_without_depolarised_return", stay["msamples_s"]},
                   {"time_ratio_without_over_with_depolarised_return",
                    on["msamples_s"].get<double>() / stay["msamples_s"].get<double>()},
                   {"kernel_ms_on", on["kernel_ms"]},
                   {"kernel_ms_off", off["kernel_ms"]}});
  }
  out["polarisation_on_vs_off"] = pol;

  // Fluorescence on vs off, N = 8, same run: the Cornell box with a measured fluorescent
  // floor (off: the floor reflects its matrix diagonal only). Then every path state at once
  // (states.gltf: metals and glass on a fluorescent floor through a camera polariser): the
  // share of path vertices in each state, counted by the sort stage in a separate run (the
  // counting costs atomics; the timed runs do not count).
  if (!args.fluorescence_scene.empty()) {
    const BenchScene b = load_bench_scene(args.fluorescence_scene, rs);
    const Scene& scene = b.scene;
    std::cerr << "bench_render: fluorescence on/off, " << args.fluorescence_scene << "\n";
    RunOptions o_off, o_on;
    o_off.fluorescence = false;
    json off = run_one(device, scene, rs, 8, o_off);
    json on = run_one(device, scene, rs, 8, o_on);
    out["fluorescence_on_vs_off"] = {
        {"scene", fs::path(args.fluorescence_scene).filename().string()},
        {"fluorescent_state_built", on["fluorescent_state"]},
        {"msamples_s_off", off["msamples_s"]},
        {"msamples_s_on", on["msamples_s"]},
        {"time_ratio_on_over_off", off["msamples_s"].get<double>() / on["msamples_s"].get<double>()},
        {"kernel_ms_on", on["kernel_ms"]},
        {"kernel_ms_off", off["kernel_ms"]},
        {"shade_items_per_sample_on", on["shade_items_per_sample"]},
        {"kernel_build_ms_on", on["kernel_build_ms"]},
        {"kernel_build_ms_off", off["kernel_build_ms"]}};
  }
  if (!args.states_scene.empty()) {
    const BenchScene b = load_bench_scene(args.states_scene, rs);
    const Scene& scene = b.scene;
    std::cerr << "bench_render: path states, " << args.states_scene << "\n";
    RunOptions counting;
    counting.state_stats = true;
    json st = run_one(device, scene, rs, 8, counting);
    RunOptions all_off;
    all_off.polarisation = all_off.fluorescence = false;
    json off = run_one(device, scene, rs, 8, all_off);
    json on = run_one(device, scene, rs, 8);
    out["path_states"] = {{"scene", fs::path(args.states_scene).filename().string()},
                          {"state_shares", st["state_shares"]},
                          {"shade_items_per_sample", st["shade_items_per_sample"]},
                          {"msamples_s_all_off", off["msamples_s"]},
                          {"msamples_s_all_on", on["msamples_s"]},
                          {"time_ratio_on_over_off", off["msamples_s"].get<double>() / on["msamples_s"].get<double>()},
                          {"kernel_ms_on", on["kernel_ms"]}};
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const Error& e) {
    std::cerr << "bench_render: error: " << e.what() << "\n";
    return e.exit_status();
  }
}

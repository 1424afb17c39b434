// Traversal benchmark: camera rays, cosine-distributed diffuse bounce rays and shadow
// rays on a committed scene; Mrays/s for closest hit and any hit, BVH build time, kernel
// build time cold and warm, and (when built with Embree) the same rays traced by Embree.
// Prints one JSON object on stdout; progress notes go to stderr.
//
//   bench_traversal [--scene FILE] [--res WxH] [--device D] [--repeat N]
//                   [--local-size N] [--no-embree] [--keep-cache]
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <thread>

#include "common/version.h"
#include "bvh/bvh.h"
#include "common/error.h"
#include "device/device.h"
#include "device/program.h"
#include "kernels/shared/path_state.h"
#include "render/path_pool.h"
#include "render/scene_buffers.h"
#include "render/traversal_stages.h"
#include "scene/gltf_loader.h"

#ifdef STOKES_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

using namespace stokes;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Args {
  std::string scene = std::string(STOKES_SOURCE_DIR) + "/scenes/bench_100k.gltf";
  int width = 1024, height = 768;
  std::string device;
  int repeat = 3;
  size_t local_size = 0;
  bool embree = true;
  bool keep_cache = false;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(s + " needs a value");
      return argv[++i];
    };
    if (s == "--scene") a.scene = next();
    else if (s == "--res") {
      std::string v = next();
      if (std::sscanf(v.c_str(), "%dx%d", &a.width, &a.height) != 2 || a.width <= 0 || a.height <= 0)
        throw UsageError("--res wants WxH, got '" + v + "'");
    } else if (s == "--device") a.device = next();
    else if (s == "--repeat") a.repeat = std::max(1, std::atoi(next().c_str()));
    else if (s == "--local-size") a.local_size = std::strtoul(next().c_str(), nullptr, 10);
    else if (s == "--no-embree") a.embree = false;
    else if (s == "--keep-cache") a.keep_cache = true;
    else if (s == "--help" || s == "-h") {
      std::cout << "bench_traversal [--scene FILE] [--res WxH] [--device D] [--repeat N] [--local-size N]"
                   " [--no-embree] [--keep-cache]\n";
      std::exit(0);
    } else throw UsageError("unknown option '" + s + "'");
  }
  return a;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Device time of `kernel` in the launches after `before`.
double kernel_ms(TraversalStages& st, const std::string& kernel, double before) {
  return st.times().ms[kernel] - before;
}

#ifdef STOKES_HAVE_EMBREE
struct EmbreeResult {
  double build_ms = 0, closest_camera_ms = 0, closest_bounce_ms = 0, any_ms = 0;
  size_t agree_closest = 0, agree_any = 0;
};

template <class F>
double parallel_ms(size_t n, F f) {
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (size_t i = t; i < n; i += threads) f(i);
    });
  for (auto& th : pool) th.join();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

int prim_of(const cl_float4& h) {
  int p;
  std::memcpy(&p, &h.s[3], sizeof p);
  return p;
}

EmbreeResult run_embree(const Scene& scene, const std::vector<cl_float4>& cam_o, const std::vector<cl_float4>& cam_d,
                        const std::vector<cl_float4>& cam_hits, const std::vector<cl_float4>& b_o,
                        const std::vector<cl_float4>& b_d, const std::vector<cl_float4>& b_hits,
                        const std::vector<cl_float4>& s_o, const std::vector<cl_float4>& s_d,
                        const std::vector<cl_uint>& s_vis, int repeat) {
  EmbreeResult r;
  RTCDevice dev = rtcNewDevice(nullptr);
  auto t0 = std::chrono::steady_clock::now();
  RTCScene sc = rtcNewScene(dev);
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  float* v = (float*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                             scene.positions.size());
  for (size_t i = 0; i < scene.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = scene.positions[i][k];
  unsigned* idx = (unsigned*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                     3 * sizeof(unsigned), scene.triangles.size());
  for (size_t i = 0; i < scene.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) idx[3 * i + k] = scene.triangles[i].v[k];
  rtcCommitGeometry(g);
  rtcAttachGeometry(sc, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(sc);
  r.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  auto closest = [&](const std::vector<cl_float4>& o, const std::vector<cl_float4>& d,
                     const std::vector<cl_float4>& ours, size_t* agree) {
    std::vector<double> ms;
    std::vector<int> prim(o.size());
    for (int rep = 0; rep < repeat; ++rep)
      ms.push_back(parallel_ms(o.size(), [&](size_t i) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh;
        rh.ray.org_x = o[i].s[0], rh.ray.org_y = o[i].s[1], rh.ray.org_z = o[i].s[2], rh.ray.tnear = o[i].s[3];
        rh.ray.dir_x = d[i].s[0], rh.ray.dir_y = d[i].s[1], rh.ray.dir_z = d[i].s[2], rh.ray.tfar = d[i].s[3];
        rh.ray.mask = ~0u, rh.ray.flags = 0, rh.ray.time = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(sc, &ctx, &rh);
        prim[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1 : (int)rh.hit.primID;
      }));
    for (size_t i = 0; i < o.size(); ++i) *agree += prim[i] == prim_of(ours[i]);
    return median(ms);
  };
  r.closest_camera_ms = closest(cam_o, cam_d, cam_hits, &r.agree_closest);
  r.closest_bounce_ms = closest(b_o, b_d, b_hits, &r.agree_closest);
  std::vector<double> ms;
  std::vector<int> vis(s_o.size());
  for (int rep = 0; rep < repeat; ++rep)
    ms.push_back(parallel_ms(s_o.size(), [&](size_t i) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      RTCRay ray;
      ray.org_x = s_o[i].s[0], ray.org_y = s_o[i].s[1], ray.org_z = s_o[i].s[2], ray.tnear = s_o[i].s[3];
      ray.dir_x = s_d[i].s[0], ray.dir_y = s_d[i].s[1], ray.dir_z = s_d[i].s[2], ray.tfar = s_d[i].s[3];
      ray.mask = ~0u, ray.flags = 0, ray.time = 0;
      rtcOccluded1(sc, &ctx, &ray);
      vis[i] = ray.tfar >= 0.0f ? 1 : 0;
    }));
  r.any_ms = median(ms);
  for (size_t i = 0; i < s_o.size(); ++i) r.agree_any += (cl_uint)vis[i] == s_vis[i];
  rtcReleaseScene(sc);
  rtcReleaseDevice(dev);
  return r;
}
#endif

int run(const Args& args) {
  // A fresh kernel cache, so the first program build is cold and the second warm.
  fs::path fresh_cache;
  if (!args.keep_cache) {
    char tmpl[] = "/tmp/stokes-bench-cache-XXXXXX";
    if (mkdtemp(tmpl)) {
      fresh_cache = tmpl;
      setenv("POCL_CACHE_DIR", tmpl, 1);
    }
  }
  json out;
  out["benchmark"] = "traversal";
  out["commit"] = stokes::git_commit();
  out["version"] = STOKES_VERSION;

  std::cerr << "loading " << args.scene << "\n";
  auto t0 = std::chrono::steady_clock::now();
  Scene scene = load_gltf(args.scene);
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  Bvh bvh = build_bvh(scene.positions, scene.triangles);
  out["scene"] = {{"file", fs::path(args.scene).filename().string()},
                  {"triangles", scene.triangles.size()},
                  {"load_ms", load_ms}};
  out["bvh"] = {{"build_ms", bvh.stats.build_ms},     {"threads", bvh.stats.threads},
                {"sah_cost", bvh.stats.sah_cost},     {"wide_nodes", bvh.stats.wide_nodes},
                {"leaves", bvh.stats.leaves},         {"packs", bvh.stats.packs},
                {"pack_fill", bvh.stats.pack_fill},   {"wide_depth", bvh.stats.wide_depth},
                {"degenerate_dropped", bvh.stats.degenerate_dropped}};

  DeviceInfo info = select_device(args.device);
  ComputeDevice device(info);
  out["device"] = {{"name", info.name},
                   {"platform", info.platform_name},
                   {"type", info.type},
                   {"compute_units", info.compute_units},
                   {"driver", info.driver_version}};
  SceneBuffers sb = upload_scene(device, scene, bvh);
  StageOptions so;
  so.local_size = args.local_size;
  const size_t n = (size_t)args.width * args.height;
  PathPool pool(device, n, so.wavelengths);
  std::cerr << "building kernels (cold)\n";
  double cold_ms, warm_ms;
  {
    TraversalStages cold(device, sb, pool, so);
    cold_ms = cold.build_ms();
  }
  TraversalStages stages(device, sb, pool, so);
  warm_ms = stages.build_ms();
  out["kernel_build_ms"] = {{"cold", cold_ms}, {"warm", warm_ms}, {"fresh_cache", !fresh_cache.empty()},
                            {"programs", "generate.cl + extend.cl + connect.cl"}};
  out["settings"] = {{"res", std::to_string(args.width) + "x" + std::to_string(args.height)},
                     {"repeat", args.repeat},
                     {"local_size", args.local_size},
                     {"wavelengths", so.wavelengths}};

  ProgramOptions po = stages.program_options();
  po.include_dirs.push_back(fs::path(STOKES_SOURCE_DIR) / "bench" / "kernels");
  BuiltProgram bounce_prog = build_program(device, fs::path(STOKES_SOURCE_DIR) / "bench/kernels/diffuse_bounce.cl", po);
  cl::Kernel bounce = make_kernel(bounce_prog, "bench_diffuse_bounce");
  std::vector<cl_uint> emitters;
  for (size_t i = 0; i < scene.triangles.size(); ++i)
    if (scene.materials[scene.triangles[i].material].emissive) emitters.push_back((cl_uint)i);
  cl::Buffer emit_buf = device.upload(emitters, "emitter list");
  cl::Buffer next_queue = device.buffer(n * sizeof(cl_int), "next ray queue");
  cl::Buffer next_count = device.buffer(sizeof(cl_int), "next ray count");

  // camera rays: closest hit, repeated
  std::vector<double> cam_ms;
  for (int rep = 0; rep < args.repeat; ++rep) {
    stages.generate(scene.camera, args.width, args.height, 0, (uint32_t)n, 0, 1);
    stages.sync();
    const double before = stages.times().ms["extend_closest_hit"];
    stages.extend(n);
    stages.sync();
    cam_ms.push_back(kernel_ms(stages, "extend_closest_hit", before));
  }
  auto cam_o = device.download<cl_float4>(pool.ray_o, n, "rays");
  auto cam_d = device.download<cl_float4>(pool.ray_d, n, "rays");
  auto cam_hits = device.download<cl_float4>(pool.hit, n, "hits");

  // diffuse bounce + shadow rays from the camera hits
  const cl_int zero = 0;
  cl_int counts[QUEUE_COUNT] = {(cl_int)n, 0};
  device.write(pool.queue_counts, counts, sizeof counts, "queue counters");
  device.write(next_count, &zero, sizeof zero, "counter");
  int a = 0;
  const cl_float4 fallback{{scene.camera.position.x, scene.camera.position.y, scene.camera.position.z, 0.0f}};
  bounce.setArg(a++, pool.ray_queues);
  bounce.setArg(a++, pool.queue_counts);
  bounce.setArg(a++, pool.ray_o);
  bounce.setArg(a++, pool.ray_d);
  bounce.setArg(a++, pool.hit);
  bounce.setArg(a++, sb.positions);
  bounce.setArg(a++, sb.triangles);
  bounce.setArg(a++, emit_buf);
  bounce.setArg(a++, (cl_uint)emitters.size());
  bounce.setArg(a++, (cl_uint)7);
  bounce.setArg(a++, fallback);
  bounce.setArg(a++, next_queue);
  bounce.setArg(a++, next_count);
  bounce.setArg(a++, pool.shadow_o);
  bounce.setArg(a++, pool.shadow_d);
  bounce.setArg(a++, pool.shadow_path);
  stages.launcher().launch(bounce, "bench_diffuse_bounce", n, stages.launcher().local_size());
  stages.sync();
  cl_int bounce_count = 0;
  device.read(next_count, &bounce_count, sizeof bounce_count, "counter");
  device.read(pool.queue_counts, counts, sizeof counts, "queue counters");
  const size_t shadow_count = (size_t)counts[QUEUE_SHADOW];
  device.queue().enqueueCopyBuffer(next_queue, pool.ray_queues, 0, 0, (size_t)bounce_count * sizeof(cl_int));

  std::vector<double> bounce_ms, shadow_ms;
  for (int rep = 0; rep < args.repeat; ++rep) {
    double before = stages.times().ms["extend_closest_hit"];
    stages.extend((size_t)bounce_count);
    stages.sync();
    bounce_ms.push_back(kernel_ms(stages, "extend_closest_hit", before));
    before = stages.times().ms["connect_any_hit"];
    stages.connect(shadow_count);
    stages.sync();
    shadow_ms.push_back(kernel_ms(stages, "connect_any_hit", before));
  }
  // gather the bounce rays in queue order for the comparison
  auto queue = device.download<cl_int>(pool.ray_queues, (size_t)bounce_count, "queue");
  auto all_o = device.download<cl_float4>(pool.ray_o, n, "rays");
  auto all_d = device.download<cl_float4>(pool.ray_d, n, "rays");
  auto all_h = device.download<cl_float4>(pool.hit, n, "hits");
  std::vector<cl_float4> b_o, b_d, b_h;
  for (cl_int p : queue) {
    b_o.push_back(all_o[p]);
    b_d.push_back(all_d[p]);
    b_h.push_back(all_h[p]);
  }
  auto s_o = device.download<cl_float4>(pool.shadow_o, shadow_count, "shadow rays");
  auto s_d = device.download<cl_float4>(pool.shadow_d, shadow_count, "shadow rays");
  auto s_vis = device.download<cl_uint>(pool.shadow_visible, shadow_count, "visibility");
  size_t visible = 0;
  for (auto v : s_vis) visible += v;

  auto rate = [](size_t rays, double ms) { return ms > 0 ? rays / (ms * 1e3) : 0.0; };
  const double cam = median(cam_ms), bnc = median(bounce_ms), shd = median(shadow_ms);
  out["rays"] = {
      {"camera_closest", {{"count", n}, {"ms", cam}, {"mrays_s", rate(n, cam)}}},
      {"diffuse_closest", {{"count", bounce_count}, {"ms", bnc}, {"mrays_s", rate(bounce_count, bnc)}}},
      {"shadow_any", {{"count", shadow_count}, {"ms", shd}, {"mrays_s", rate(shadow_count, shd)},
                      {"unoccluded_fraction", shadow_count ? (double)visible / shadow_count : 0.0}}}};
  out["timing"] = "median of --repeat runs of OpenCL profiling time (kernel execution only)";

#ifdef STOKES_HAVE_EMBREE
  if (args.embree) {
    std::cerr << "tracing the same rays with Embree\n";
    EmbreeResult e = run_embree(scene, cam_o, cam_d, cam_hits, b_o, b_d, b_h, s_o, s_d, s_vis, args.repeat);
    out["embree"] = {
        {"version", RTC_VERSION_STRING},
        {"threads", std::thread::hardware_concurrency()},
        {"api", "rtcIntersect1 / rtcOccluded1, wall time"},
        {"build_ms", e.build_ms},
        {"camera_closest_mrays_s", rate(n, e.closest_camera_ms)},
        {"diffuse_closest_mrays_s", rate(bounce_count, e.closest_bounce_ms)},
        {"shadow_any_mrays_s", rate(shadow_count, e.any_ms)},
        {"ratio_camera", e.closest_camera_ms / cam},
        {"ratio_diffuse", e.closest_bounce_ms / bnc},
        {"ratio_shadow", e.any_ms / shd},
        {"same_closest_triangle_fraction", (double)e.agree_closest / (n + bounce_count)},
        {"same_visibility_fraction", shadow_count ? (double)e.agree_any / shadow_count : 1.0},
        {"ratio_meaning", "stokes rate / Embree rate, same rays, same machine, same run"}};
  }
#endif
  std::cout << out.dump(2) << "\n";
  if (!fresh_cache.empty()) {
    std::error_code ec;
    fs::remove_all(fresh_cache, ec);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const Error& e) {
    std::cerr << "bench_traversal: error: " << e.what() << "\n";
    return e.exit_status();
  } catch (const cl::Error& e) {
    std::cerr << "bench_traversal: OpenCL error in " << e.what() << ": " << cl_error_name(e.err()) << "\n";
    return kExitDeviceError;
  }
}

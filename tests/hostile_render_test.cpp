// Degenerate input against the BVH build, the kernels and the device layer: nothing a
// scene's numbers hold (centroids closer than the binning can divide, coordinates near
// ±FLT_MAX, NaN and ±inf, a camera with no basis, radiance that overflows) may crash,
// hang, or put a NaN or Inf into the film; what the kernels drop is counted.
#include <gtest/gtest.h>

#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "bvh/bvh.h"
#include "common/error.h"
#include "film/film.h"
#include "kernels/shared/bvh_layout.h"
#include "kernels/shared/path_state.h"
#include "render/path_pool.h"
#include "render/scene_buffers.h"
#include "render/traversal_stages.h"
#include "render/wavefront_args.h"
#include "scene/gltf_loader.h"
#include "support/run_command.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
using namespace test;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void add_triangle(Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  const uint32_t base = (uint32_t)s.positions.size();
  s.positions.insert(s.positions.end(), {a, b, c});
  s.triangles.push_back({{base, base + 1, base + 2}, 0});
}

// Every triangle that is not dropped lies in exactly one pack lane, and every used child
// box of every node is finite and contains what it refers to.
void expect_consistent_tree(const Scene& s, const Bvh& bvh) {
  std::vector<int> seen(s.triangles.size(), 0);
  for (size_t p = 0; p < bvh.stats.packs; ++p)
    for (int lane = 0; lane < BVH_PACK_WIDTH; ++lane) {
      int prim;
      std::memcpy(&prim, &bvh.packs[p * BVH_PACK_FLOATS + BVH_PACK_OFF_PRIM + lane], sizeof prim);
      if (prim < 0) continue;
      ASSERT_LT((size_t)prim, s.triangles.size());
      seen[prim]++;
    }
  size_t kept = 0;
  for (int n : seen) {
    ASSERT_LE(n, 1);
    kept += (size_t)n;
  }
  EXPECT_EQ(kept + bvh.stats.degenerate_dropped, s.triangles.size());
  const size_t nodes = bvh.nodes.size() / BVH_NODE_FLOATS;
  for (size_t n = 0; n < nodes; ++n) {
    const float* node = &bvh.nodes[n * BVH_NODE_FLOATS];
    for (int k = 0; k < BVH_WIDTH; ++k) {
      const float lo[3] = {node[BVH_OFF_LO_X + k], node[BVH_OFF_LO_Y + k], node[BVH_OFF_LO_Z + k]};
      const float hi[3] = {node[BVH_OFF_HI_X + k], node[BVH_OFF_HI_Y + k], node[BVH_OFF_HI_Z + k]};
      if (lo[0] > hi[0]) continue;  // an unused slot
      for (int a = 0; a < 3; ++a) {
        ASSERT_TRUE(std::isfinite(lo[a]) && std::isfinite(hi[a])) << "node " << n << " child " << k;
        ASSERT_LE(lo[a], hi[a]);
      }
      int child;
      std::memcpy(&child, &node[BVH_OFF_CHILD + k], sizeof child);
      if (child >= 0) ASSERT_LT((size_t)child, nodes);
    }
  }
  EXPECT_LE(bvh.stats.wide_depth * (BVH_WIDTH - 1) + 2, bvh.stats.stack_size);
}

// ---- the BVH build ------------------------------------------------------------------------

TEST(HostileBvh, CentroidsCloserThanTheBinningCanDivide) {
  // Two proper triangles whose centroids differ by 1e-38 along z and by nothing along x
  // and y: 16 bins / 1e-38 overflows to inf, and (c − lo)·inf is NaN for the lower one.
  Scene s;
  s.materials.push_back(Material{});
  add_triangle(s, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  add_triangle(s, {0, 0, 1e-38f}, {1, 0, 1e-38f}, {0, 1, 1e-38f});
  Bvh bvh = build_bvh(s.positions, s.triangles);
  EXPECT_EQ(bvh.stats.degenerate_dropped, 0u);
  expect_consistent_tree(s, bvh);
  // and many of them, in a range of tiny extents on every axis
  Scene many;
  many.materials.push_back(Material{});
  for (int i = 0; i < 4000; ++i) {
    const float e = 1e-45f * (float)(i % 97) + 1e-39f * (float)(i % 13);
    add_triangle(many, {e, 0, e}, {1 + e, 0, e}, {e, 1, e});
  }
  Bvh b = build_bvh(many.positions, many.triangles);
  expect_consistent_tree(many, b);
}

TEST(HostileBvh, CoordinatesNearTheFloatLimit) {
  // A triangle near x = 3e38 has the centroid (lo + hi) / 2 = inf when computed that way;
  // the node's centroid extent 3e38 − (−3e38) overflows too.
  Scene s;
  s.materials.push_back(Material{});
  for (int i = 0; i < 40; ++i) {
    const float x = (i % 2 ? 3e38f : -3e38f) + (float)(i % 5) * 1e33f, y = (float)i;
    add_triangle(s, {x, y, 0}, {x, y + 1, 0}, {x, y, 1});
    add_triangle(s, {(float)i, y, 0}, {(float)i + 1, y, 0}, {(float)i, y + 1, 0});
  }
  Bvh bvh = build_bvh(s.positions, s.triangles);
  expect_consistent_tree(s, bvh);
  EXPECT_EQ(bvh.stats.degenerate_dropped, 0u);
}

TEST(HostileBvh, NonFiniteVerticesAreDroppedWithoutPoisoningTheBounds) {
  Scene s;
  s.materials.push_back(Material{});
  const float bad[] = {kNaN, kInf, -kInf};
  for (int i = 0; i < 300; ++i) {
    const float v = bad[i % 3];
    const glm::vec3 p((float)i, 0, 0);
    add_triangle(s, p, p + glm::vec3(1, 0, 0), p + glm::vec3(0, 1, 0));
    glm::vec3 q = p + glm::vec3(0, 0, 1);
    q[i % 3] = v;
    add_triangle(s, p, q, p + glm::vec3(0, 1, 1));
  }
  Bvh bvh = build_bvh(s.positions, s.triangles);
  EXPECT_EQ(bvh.stats.degenerate_dropped, 300u);
  expect_consistent_tree(s, bvh);
}

TEST(HostileBvh, AVertexIndexBeyondThePositionsIsAnError) {
  Scene s;
  s.materials.push_back(Material{});
  add_triangle(s, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  s.triangles.push_back({{0, 1, 7}, 0});
  try {
    build_bvh(s.positions, s.triangles);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), kExitInputError);
    EXPECT_NE(std::string(e.what()).find("triangle 1 refers to vertex 7"), std::string::npos) << e.what();
  }
}

// Tiny triangles whose positions shrink geometrically: a binned SAH split peels a few off
// the sparse end at each level, so without a bound the tree (and the traversal stack the
// kernels are compiled with) grows with the triangle count.
Scene geometric_chain(int n) {
  Scene s;
  s.materials.push_back(Material{});
  float x = 1.0f;
  for (int i = 0; i < n; ++i) {
    const float h = 1e-3f * x;
    add_triangle(s, {x, 0, 0}, {x + h, 0, 0}, {x, h, 0});
    x *= 0.97f;
  }
  return s;
}

TEST(HostileBvh, TreeDepthIsBoundedWhateverTheSpacing) {
  Scene s = geometric_chain(3000);
  Bvh bvh = build_bvh(s.positions, s.triangles);
  expect_consistent_tree(s, bvh);
  // 48 SAH levels at most, then median splits: log2(3000) < 12 more
  EXPECT_LE(bvh.stats.binary_depth, 48 + 12);
  EXPECT_LE(bvh.stats.wide_depth, bvh.stats.binary_depth + 1);
  // copies of one triangle: median splits only
  Scene same;
  same.materials.push_back(Material{});
  same.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  same.triangles.assign(200000, Triangle{{0, 1, 2}, 0});
  Bvh b = build_bvh(same.positions, same.triangles);
  EXPECT_EQ(b.stats.degenerate_dropped, 0u);
  EXPECT_LE(b.stats.binary_depth, 18);
  expect_consistent_tree(same, b);
}

// ---- traversal of rays that are not rays --------------------------------------------------

TEST(HostileTraversal, NonFiniteAndZeroRaysEndWithoutAHit) {
  Scene s;
  s.materials.push_back(Material{});
  add_box(s, {-1, -1, -1}, {1, 1, 1}, 0);
  add_box(s, {-0.2f, -0.2f, -0.2f}, {0.2f, 0.2f, 0.2f}, 0);
  Bvh bvh = build_bvh(s.positions, s.triangles);
  ComputeDevice& dev = test_device();
  SceneBuffers sb = upload_scene(dev, s, bvh);
  std::vector<cl_float4> o, d;
  auto ray = [&](glm::vec3 org, glm::vec3 dir, float tmax = kInf) {
    o.push_back({{org.x, org.y, org.z, 0.0f}});
    d.push_back({{dir.x, dir.y, dir.z, tmax}});
  };
  ray({0, 0, 0.5f}, {0, 0, 1});  // a proper ray: hits the outer box
  ray({kNaN, 0, 0.5f}, {0, 0, 1});
  ray({0, 0, 0.5f}, {kNaN, kNaN, kNaN});
  ray({kNaN, kNaN, kNaN}, {kNaN, kNaN, kNaN});
  ray({0, 0, 0.5f}, {0, 0, 0});
  ray({0, 0, 0.5f}, {kInf, 0, 0});
  ray({kInf, 0, 0}, {1, 0, 0});
  ray({0, 0, 0.5f}, {0, 0, 1}, kNaN);
  ray({0, 0, 0.5f}, {-kInf, kInf, kNaN});
  const size_t n = o.size();
  PathPool pool(dev, n, 8);
  TraversalStages stages(dev, sb, pool);
  dev.write(pool.ray_o, o.data(), n * sizeof(cl_float4), "rays");
  dev.write(pool.ray_d, d.data(), n * sizeof(cl_float4), "rays");
  dev.write(pool.shadow_o, o.data(), n * sizeof(cl_float4), "rays");
  dev.write(pool.shadow_d, d.data(), n * sizeof(cl_float4), "rays");
  std::vector<cl_int> queue(n);
  for (size_t i = 0; i < n; ++i) queue[i] = (cl_int)i;
  dev.write(pool.ray_queues, queue.data(), n * sizeof(cl_int), "queue");
  stages.extend(n);
  stages.connect(n);
  stages.sync();
  const auto hits = dev.download<cl_float4>(pool.hit, n, "hits");
  const auto visible = dev.download<cl_uint>(pool.shadow_visible, n, "visibility");
  int prim;
  std::memcpy(&prim, &hits[0].s[3], sizeof prim);
  EXPECT_GE(prim, 0);
  EXPECT_NEAR(hits[0].s[0], 0.5f, 1e-5f);
  EXPECT_EQ(visible[0], 0u);
  for (size_t i = 1; i < n; ++i) {
    std::memcpy(&prim, &hits[i].s[3], sizeof prim);
    // a NaN tmax is a proper ray that nothing can lie before: traced, no hit
    EXPECT_EQ(prim, i == 7 ? HIT_NONE : HIT_INVALID) << "ray " << i;
    if (i != 7) EXPECT_EQ(visible[i], 0u) << "an untraceable shadow ray adds no light: ray " << i;
  }
}

// ---- the path tracer ---------------------------------------------------------------------

// A closed diffuse box with a ceiling light, seen from inside.
Scene lit_box(double radiance) {
  Scene s;
  const uint32_t wall = add_material(s, diffuse(0.5));
  const uint32_t light = add_material(s, emitter(Spectrum::constant(radiance), true));
  // the walls face inward: a box seen from inside is the outward box reversed
  Scene box;
  add_box(box, {-1, -1, -1}, {1, 1, 1}, wall);
  for (Triangle t : box.triangles) {
    std::swap(t.v[1], t.v[2]);
    t.v[0] += (uint32_t)s.positions.size();
    t.v[1] += (uint32_t)s.positions.size();
    t.v[2] += (uint32_t)s.positions.size();
    s.triangles.push_back(t);
  }
  for (size_t i = 0; i < box.positions.size(); ++i) {
    s.positions.push_back(box.positions[i]);
    s.normals.push_back(-box.normals[i]);
    s.texcoords.push_back(glm::vec2(0.0f));
  }
  add_quad(s, {-0.3f, 0.99f, -0.3f}, {-0.3f, 0.99f, 0.3f}, {0.3f, 0.99f, 0.3f}, {0.3f, 0.99f, -0.3f}, light);
  s.camera = look_at({0, 0, 0.9f}, {0, 0.2f, -1}, 1.2f);
  return s;
}

RenderSettings tiny(int w = 16, int h = 16) {
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.seed = 3;
  rs.max_depth = 4;
  return rs;
}

size_t non_finite_values(const FilmImage& f) {
  size_t n = 0;
  for (float v : f.s0) n += !std::isfinite(v);
  for (float v : f.xyz) n += !std::isfinite(v);
  return n;
}

TEST(HostileRender, ACameraWithNoBasisTracesNoRay) {
  for (int variant = 0; variant < 3; ++variant) {
    Scene s = lit_box(1.0);
    if (variant == 0) {  // the camera of an all-zero matrix
      s.camera.position = s.camera.forward = s.camera.right = s.camera.up = glm::vec3(0.0f);
    } else if (variant == 1) {
      s.camera.position = glm::vec3(kNaN);
    } else {
      s.camera.forward = glm::vec3(kInf, 0, 0);
      s.camera.yfov = kNaN;
    }
    Renderer r(test_device(), s, tiny(8, 8));
    r.render_pass();
    r.render_pass();
    const FilmImage f = r.film();
    EXPECT_EQ(non_finite_values(f), 0u) << "variant " << variant;
    for (float v : f.xyz) ASSERT_EQ(v, 0.0f) << "variant " << variant;
    // every camera ray refused, counted once; the paths ended as samples of nothing
    EXPECT_EQ(f.counters.invalid_rays, 2u * 64u) << "variant " << variant;
    EXPECT_EQ(f.counters.nonfinite_samples, 0u) << "variant " << variant;
    for (uint32_t n : r.sample_counts()) ASSERT_EQ(n, 2u);
  }
}

int exr_int_attribute(const fs::path& path, const char* name) {
  Imf::InputFile file(path.c_str());
  const Imf::IntAttribute* a = file.header().findTypedAttribute<Imf::IntAttribute>(name);
  return a ? a->value() : -1;
}

TEST(HostileRender, ANonFiniteContributionNeverReachesTheFilm) {
  // radiance near FLT_MAX, seen directly and through the walls: finite in the scene's
  // tables, inf once divided by the wavelength pdf (and NaN where an inf meets a 0) at every
  // wavelength: 1 / (N p(λ)) ≥ 31.7 over the sensor's range, 3e37 × 31.7 > FLT_MAX (1e36
  // overflowed only where a lane fell in the density's tails, which depends on the draw)
  for (const double radiance : {3e38, 3e37}) {
    Scene s = lit_box(radiance);
    s.camera = look_at({0, 0, 0.9f}, {0, 0.99f, 0}, 1.2f);  // the light in the middle of the view
    Renderer r(test_device(), s, tiny());
    for (int p = 0; p < 2; ++p) r.render_pass();
    const FilmImage f = r.film();
    EXPECT_EQ(non_finite_values(f), 0u) << radiance;
    const FilmCounters c = r.film_counters();
    EXPECT_GT(c.nonfinite_samples, 0u) << radiance;
    EXPECT_EQ(c.nonfinite_samples, f.counters.nonfinite_samples);
    EXPECT_EQ(f.counters.summary(), std::to_string(c.nonfinite_samples) + " samples with a NaN or infinite value dropped")
        << radiance;
    // every sample either reached the film or was counted
    uint64_t kept = 0;
    for (uint32_t n : r.sample_counts()) kept += n;
    EXPECT_EQ(kept + c.nonfinite_samples, 2u * 16u * 16u) << radiance;
    const fs::path out = fs::temp_directory_path() / ("stokes_hostile_" + std::to_string(::getpid()) + ".exr");
    write_exr(out, f);
    EXPECT_EQ(exr_int_attribute(out, "stokes:nonFiniteSamples"), (int)c.nonfinite_samples);
    EXPECT_EQ(exr_int_attribute(out, "stokes:invalidRays"), (int)c.invalid_rays);
    fs::remove(out);
  }
}

// From the command line a radiance that would overflow the film's sums is refused by
// the loader, naming the field; an ordinary render records its count of dropped samples
// (zero) in the EXR header and warns of nothing. (The non-zero count, its warning text and
// the header value are checked above on a scene built in memory, past the loader.)
TEST(HostileRender, TheCommandLineRefusesOverflowAndRecordsTheCount) {
  const fs::path out = fs::temp_directory_path() / ("stokes_hostile_cli_" + std::to_string(::getpid()) + ".exr");
  fs::path png = out;
  png.replace_extension(".png");
  const CommandResult bad = run_command(stokes_cli() + " render " + STOKES_TEST_DATA_DIR +
                                        "/hostile_render/overflowing_emitter.gltf --res 16x16 --spp 2 --quiet -o " +
                                        out.string());
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_NE(bad.output.find("STOKES_material.radiance"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(out));

  const CommandResult r = run_command(stokes_cli() + " render " + STOKES_TEST_DATA_DIR +
                                      "/cli/lit.gltf --res 16x16 --spp 2 --quiet -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(exr_int_attribute(out, "stokes:nonFiniteSamples"), 0);
  EXPECT_EQ(exr_int_attribute(out, "stokes:invalidRays"), 0);
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  fs::remove(out);
  fs::remove(png);
}

// Every committed scene, tiny: nothing is dropped and every pixel is finite. Scenes that
// share a kernel configuration share its cached binaries.
TEST(HostileRender, CommittedScenesHaveNoNonFiniteSample) {
  std::vector<fs::path> scenes;
  for (const char* dir : {"scenes", "docs/examples"})
    for (const auto& e : fs::directory_iterator(fs::path(STOKES_TEST_DATA_DIR) / ".." / ".." / dir))
      if (e.path().extension() == ".gltf" && e.path().stem() != "bench_100k") scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  ASSERT_GE(scenes.size(), 10u);
  for (const fs::path& path : scenes) {
    const Scene s = load_gltf(path);
    RenderSettings rs;
    rs.width = rs.height = 16;
    Renderer r(test_device(), s, rs);
    for (int p = 0; p < 2; ++p) r.render_pass();
    const FilmImage f = r.film();
    EXPECT_EQ(non_finite_values(f), 0u) << path;
    EXPECT_FALSE(f.counters.any()) << path << ": " << f.counters.summary();
  }
}

// ---- the device ---------------------------------------------------------------------------

TEST(HostileDevice, AnUnwritableKernelCacheIsNamed) {
  // PoCL caches compiled kernels in $POCL_CACHE_DIR, else in the stokes cache under $HOME
  // (or $XDG_CACHE_HOME); nothing can be created under /proc, not even by root
  // (the last: PoCL finds /proc, but cannot cache the first program it builds there)
  const fs::path out = fs::temp_directory_path() / ("stokes_hostile_cache_" + std::to_string(::getpid()) + ".exr");
  const std::pair<std::string, std::string> cases[] = {
      {"env POCL_CACHE_DIR=/proc/stokes-no-cache " + stokes_cli() + " devices", "/proc/stokes-no-cache"},
      {"env -u POCL_CACHE_DIR XDG_CACHE_HOME= HOME=/proc/stokes-no-home " + stokes_cli() + " devices",
       "/proc/stokes-no-home/.cache/pocl"},
      {"env POCL_CACHE_DIR=/proc " + stokes_cli() + " render " + STOKES_TEST_DATA_DIR +
           "/../../docs/examples/emitter.gltf --res 4x4 --spp 1 --quiet -o " + out.string(),
       "directory /proc is"}};
  for (const auto& [command, dir] : cases) {
    const CommandResult r = run_command(command);
    if (r.status == 0 && r.output.find("Portable Computing Language") == std::string::npos)
      continue;  // a platform without a kernel cache of its own: nothing to name
    EXPECT_EQ(r.status, 2) << command << "\n" << r.output;
    EXPECT_NE(r.output.find(dir), std::string::npos) << command << "\n" << r.output;
    EXPECT_NE(r.output.find("not writable"), std::string::npos) << command << "\n" << r.output;
    EXPECT_EQ(r.output.find("no OpenCL device found"), std::string::npos) << command << "\n" << r.output;
  }
  fs::remove(out);
}

TEST(HostileDevice, APoolBeyondTheDevicesMemoryIsRefusedBeforeAllocating) {
  ComputeDevice& dev = test_device();
  const uint64_t global = dev.info().global_memory;
  ASSERT_GT(global, 0u);
  const size_t per_path = PathPool::bytes_per_path(16, true, 4, true);
  const size_t paths = (size_t)(global / per_path) + (size_t)(global / per_path) / 4;
  const uint64_t before = dev.allocated_bytes();
  try {
    PathPool pool(dev, paths, 16, true, 4, true);
    FAIL() << "a pool of " << paths << " paths × " << per_path << " bytes on a device of " << global;
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("the path pool"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(paths) + " paths"), std::string::npos) << e.what();
  }
  EXPECT_EQ(dev.allocated_bytes(), before);  // nothing was allocated, nothing is held
}

TEST(HostileDevice, BuffersBeyondTheDevicesMemoryAreRefusedByName) {
  ComputeDevice& dev = test_device();
  const uint64_t global = dev.info().global_memory, max_alloc = dev.info().max_allocation;
  ASSERT_GT(max_alloc, 0u);
  // buffers of the largest size the device allows, never written (nothing is touched),
  // until they hold more than the device's global memory
  const uint64_t before = dev.allocated_bytes();
  std::vector<cl::Buffer> held;
  try {
    for (uint64_t total = 0; total <= global + max_alloc; total += max_alloc)
      held.push_back(dev.buffer(max_alloc, "test buffer " + std::to_string(held.size())));
    FAIL() << held.size() << " buffers of " << max_alloc << " bytes allocated on a device of " << global;
  } catch (const DeviceError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("test buffer " + std::to_string(held.size())), std::string::npos) << msg;
    EXPECT_NE(msg.find("MiB"), std::string::npos) << msg;
    EXPECT_LE(held.size() * max_alloc, global);
  }
  EXPECT_EQ(dev.allocated_bytes(), before + held.size() * max_alloc);
  held.clear();  // released buffers are given back to the count
  EXPECT_EQ(dev.allocated_bytes(), before);
}

}  // namespace
// A kernel whose parameter list is not the one this binary binds (kernels of another
// version, through STOKES_ROOT or an old install): a clear error naming the kernel and the
// two counts, before any argument is set.
TEST(HostileRender, KernelsOfAnotherVersionAreNamedAsSuch) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "stokes_mismatched_kernels";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "trace.cl";
  { std::ofstream(file) << "kernel void trace_paths(global int* only) { only[0] = 0; }\n"; }
  const BuiltProgram program = build_program(test_device(), file);
  cl::Kernel k = make_kernel(program, "trace_paths");
  try {
    bind_wavefront_args(k, "trace_paths", WavefrontBindings{});
    FAIL() << "a kernel with one parameter was bound";
  } catch (const DeviceError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("trace_paths"), std::string::npos) << m;
    EXPECT_NE(m.find("takes 1 argument"), std::string::npos) << m;
    EXPECT_NE(m.find("do not match this binary"), std::string::npos) << m;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace stokes

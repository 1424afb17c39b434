// BVH build + traversal kernels against brute force, on the test device (PoCL in CI).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "bvh/bvh.h"
#include "device/program.h"
#include "kernels/shared/bvh_layout.h"
#include "kernels/shared/path_state.h"
#include "render/path_pool.h"
#include "render/scene_buffers.h"
#include "render/traversal_stages.h"
#include "support/device_fixture.h"

namespace stokes {
namespace {

using test::test_device;

struct Rays {
  std::vector<cl_float4> o, d;
};

// Random triangles of varied size in [-1,1]^3.
Scene random_soup(int n, uint32_t seed) {
  Scene s;
  s.materials.push_back(Material{});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(-1.0f, 1.0f), size(0.01f, 0.4f);
  for (int i = 0; i < n; ++i) {
    glm::vec3 c(U(rng), U(rng), U(rng));
    float r = size(rng) * size(rng) * 2.5f;
    uint32_t b = (uint32_t)s.positions.size();
    for (int k = 0; k < 3; ++k) s.positions.push_back(c + r * glm::vec3(U(rng), U(rng), U(rng)));
    s.triangles.push_back({{b, b + 1, b + 2}, 0});
  }
  return s;
}

// A closed, shared-vertex tessellated sphere (rays hit shared edges and vertices) plus
// a large share of degenerate triangles: repeated vertices, collinear points, NaNs.
Scene degenerate_heavy(uint32_t seed) {
  Scene s;
  s.materials.push_back(Material{});
  const int nu = 48, nv = 24;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      float th = 3.14159265f * j / nv, ph = 2.0f * 3.14159265f * i / nu;
      glm::vec3 p = 0.8f * glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      if (j == 0 || j == nv) p = glm::vec3(0.0f, j == 0 ? 0.8f : -0.8f, 0.0f);  // exact poles
      s.positions.push_back(p);
    }
  auto idx = [&](int i, int j) { return (uint32_t)(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      // the pole rows produce zero-area triangles here: degenerate by construction
      s.triangles.push_back({{idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)}, 0});
      s.triangles.push_back({{idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)}, 0});
    }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(-1.0f, 1.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int k = 0; k < 2000; ++k) {
    uint32_t b = (uint32_t)s.positions.size();
    glm::vec3 a(U(rng), U(rng), U(rng)), e(U(rng), U(rng), U(rng));
    switch (k % 4) {
      case 0: s.positions.insert(s.positions.end(), {a, a, e}); break;                        // repeated vertex
      case 1:  // collinear along x: the cross product of the edges is exactly zero
        s.positions.insert(s.positions.end(), {a, a + glm::vec3(0.5f * e.x, 0, 0), a + glm::vec3(0.25f * e.x, 0, 0)});
        break;
      case 2: s.positions.insert(s.positions.end(), {a, a, a}); break;                         // a point
      case 3: s.positions.insert(s.positions.end(), {a, glm::vec3(nan, 0, 0), e}); break;      // not finite
    }
    s.triangles.push_back({{b, b + 1, b + 2}, 0});
  }
  // and some proper small triangles inside the sphere
  for (int k = 0; k < 500; ++k) {
    uint32_t b = (uint32_t)s.positions.size();
    glm::vec3 c = 0.5f * glm::vec3(U(rng), U(rng), U(rng));
    for (int q = 0; q < 3; ++q) s.positions.push_back(c + 0.05f * glm::vec3(U(rng), U(rng), U(rng)));
    s.triangles.push_back({{b, b + 1, b + 2}, 0});
  }
  return s;
}

// Rays from random points in [-1.5,1.5]^3 in random directions; tmax infinite, or
// random finite when `finite`.
Rays random_rays(int n, uint32_t seed, bool finite) {
  Rays r;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(-1.5f, 1.5f), T(0.05f, 2.0f);
  std::normal_distribution<float> N;
  for (int i = 0; i < n; ++i) {
    glm::vec3 d(N(rng), N(rng), N(rng));
    d = glm::normalize(d);
    if (i % 17 == 0) d = glm::vec3(0.0f, i % 2 ? 1.0f : -1.0f, 0.0f);  // axis-aligned: zero direction components
    r.o.push_back({{U(rng), U(rng), U(rng), 0.0f}});
    r.d.push_back({{d.x, d.y, d.z, finite ? T(rng) : std::numeric_limits<float>::infinity()}});
  }
  return r;
}

int prim_of(const cl_float4& h) {
  int p;
  std::memcpy(&p, &h.s[3], sizeof p);
  return p;
}

// Double-precision Möller–Trumbore over the raw triangle list (degenerates included).
struct RefHit {
  double t = std::numeric_limits<double>::infinity();
  int prim = -1;
  double edge = 1.0;  // distance of the hit from the nearest triangle edge, barycentric
};
RefHit reference_closest(const Scene& s, const cl_float4& o4, const cl_float4& d4) {
  RefHit best;
  const glm::dvec3 o(o4.s[0], o4.s[1], o4.s[2]), d(d4.s[0], d4.s[1], d4.s[2]);
  for (size_t i = 0; i < s.triangles.size(); ++i) {
    const auto& t = s.triangles[i];
    const glm::dvec3 a(s.positions[t.v[0]]), b(s.positions[t.v[1]]), c(s.positions[t.v[2]]);
    const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (!(std::abs(det) > 1e-300)) continue;
    const glm::dvec3 sv = o - a;
    const double u = glm::dot(sv, p) / det;
    const glm::dvec3 q = glm::cross(sv, e1);
    const double v = glm::dot(d, q) / det, tt = glm::dot(e2, q) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && tt > o4.s[3] && tt < d4.s[3] && tt < best.t) {
      best.t = tt;
      best.prim = (int)i;
      best.edge = std::min({u, v, 1.0 - u - v});
    }
  }
  return best;
}

class Traversal : public ::testing::Test {
 protected:
  struct Result {
    std::vector<cl_float4> traversal, brute;
    std::vector<cl_uint> vis_traversal, vis_brute;
  };

  // Runs extend/connect stages and the brute-force kernels over the same rays.
  Result run(const Scene& scene, const Bvh& bvh, const Rays& rays, size_t local_size = 0) {
    ComputeDevice& dev = test_device();
    SceneBuffers sb = upload_scene(dev, scene, bvh);
    StageOptions so;
    so.local_size = local_size;
    const size_t n = rays.o.size();
    PathPool pool(dev, n, 8);
    TraversalStages stages(dev, sb, pool, so);
    dev.write(pool.ray_o, rays.o.data(), n * sizeof(cl_float4), "rays");
    dev.write(pool.ray_d, rays.d.data(), n * sizeof(cl_float4), "rays");
    dev.write(pool.shadow_o, rays.o.data(), n * sizeof(cl_float4), "rays");
    dev.write(pool.shadow_d, rays.d.data(), n * sizeof(cl_float4), "rays");
    std::vector<cl_int> queue(n);
    for (size_t i = 0; i < n; ++i) queue[i] = (cl_int)(n - 1 - i);  // a permuted queue
    dev.write(pool.ray_queues, queue.data(), n * sizeof(cl_int), "queue");
    stages.extend(n);
    stages.connect(n);
    stages.sync();
    Result r;
    r.traversal = dev.download<cl_float4>(pool.hit, n, "hits");
    r.vis_traversal = dev.download<cl_uint>(pool.shadow_visible, n, "visibility");

    ProgramOptions po = stages.program_options();
    BuiltProgram prog = build_program(dev, test::test_kernel_path("brute_force.cl"), po);
    cl::Kernel closest = make_kernel(prog, "brute_closest_hit"), any = make_kernel(prog, "brute_any_hit");
    cl::Buffer hits = dev.buffer(n * sizeof(cl_float4), "brute hits");
    cl::Buffer vis = dev.buffer(n * sizeof(cl_uint), "brute visibility");
    const cl_int packs = (cl_int)bvh.stats.packs;
    for (cl::Kernel* k : {&closest, &any}) {
      k->setArg(0, (cl_int)n);
      k->setArg(1, pool.shadow_o);
      k->setArg(2, pool.shadow_d);
      k->setArg(3, sb.bvh_packs);
      k->setArg(4, packs);
      k->setArg(5, k == &closest ? hits : vis);
      stages.launcher().launch(*k, "brute force", n, stages.launcher().local_size());
    }
    dev.finish();
    r.brute = dev.download<cl_float4>(hits, n, "brute hits");
    r.vis_brute = dev.download<cl_uint>(vis, n, "brute visibility");
    return r;
  }

  // Closest hits: same hit/miss and triangle as brute force, t within 1e-5 relative (a
  // different triangle is accepted only for an exact tie, e.g. a shared edge).
  void expect_same_closest(const Result& r, const Rays& rays) {
    int hits = 0, mismatches = 0;
    for (size_t i = 0; i < r.traversal.size(); ++i) {
      const int pa = prim_of(r.traversal[i]), pb = prim_of(r.brute[i]);
      if (pb >= 0) ++hits;
      const float ta = r.traversal[i].s[0], tb = r.brute[i].s[0];
      const bool same_t = std::abs(ta - tb) <= 1e-5f * std::abs(tb);
      if (!((pa == pb && (pa < 0 || same_t)) || (pa >= 0 && pb >= 0 && same_t))) {
        if (++mismatches <= 5)
          ADD_FAILURE() << "ray " << i << " (o " << rays.o[i].s[0] << "," << rays.o[i].s[1] << "," << rays.o[i].s[2]
                        << "): traversal prim " << pa << " t " << ta << ", brute force prim " << pb << " t " << tb;
      }
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(hits, (int)r.traversal.size() / 10) << "too few hits for a meaningful test";
  }
};

TEST_F(Traversal, ClosestAndAnyHitMatchBruteForceOnRandomSoup) {
  Scene s = random_soup(4000, 1);
  Bvh bvh = build_bvh(s.positions, s.triangles);
  EXPECT_EQ(bvh.stats.degenerate_dropped, 0u);
  const int n = test::scaled_count(20000);
  Rays rays = random_rays(n, 2, false);
  Result r = run(s, bvh, rays);
  expect_same_closest(r, rays);
  // finite rays for any hit
  Rays finite = random_rays(n, 3, true);
  Result rf = run(s, bvh, finite);
  expect_same_closest(rf, finite);
  int occluded = 0;
  for (size_t i = 0; i < rf.vis_traversal.size(); ++i) {
    ASSERT_EQ(rf.vis_traversal[i], rf.vis_brute[i]) << "any-hit differs for ray " << i;
    occluded += rf.vis_traversal[i] == 0;
    // consistency: occluded exactly when the closest hit lies before tmax
    EXPECT_EQ(rf.vis_traversal[i] == 0, prim_of(rf.traversal[i]) >= 0) << "ray " << i;
  }
  EXPECT_GT(occluded, n / 20);
  EXPECT_LT(occluded, n - n / 20);
}

TEST_F(Traversal, DegenerateHeavyMeshMatchesBruteForceAndDropsDegenerates) {
  Scene s = degenerate_heavy(7);
  Bvh bvh = build_bvh(s.positions, s.triangles);
  // 2000 constructed degenerates + the sphere's 2·48 pole triangles of zero area
  EXPECT_EQ(bvh.stats.degenerate_dropped, 2000u + 2u * 48u);
  Rays rays = random_rays(test::scaled_count(20000), 11, false);
  Result r = run(s, bvh, rays);
  expect_same_closest(r, rays);
  for (size_t i = 0; i < r.vis_traversal.size(); ++i)
    ASSERT_EQ(r.vis_traversal[i], r.vis_brute[i]) << "any-hit differs for ray " << i;
}

TEST_F(Traversal, ClosestHitDistanceMatchesDoublePrecisionReference) {
  Scene s = random_soup(1500, 5);
  Bvh bvh = build_bvh(s.positions, s.triangles);
  const int n = test::scaled_count(3000);
  Rays rays = random_rays(n, 6, false);
  Result r = run(s, bvh, rays);
  int compared = 0;
  for (size_t i = 0; i < rays.o.size(); ++i) {
    RefHit ref = reference_closest(s, rays.o[i], rays.d[i]);
    if (ref.prim >= 0 && ref.edge < 1e-4) continue;  // grazes an edge: float and double may disagree
    const int p = prim_of(r.traversal[i]);
    ASSERT_EQ(p, ref.prim) << "ray " << i;
    if (p >= 0) {
      // Single-precision Möller–Trumbore on coordinates of magnitude <= 1.5 carries an
      // absolute error of a few ulp(1.5) ~ 1e-6 besides the relative one: near hits need it.
      EXPECT_NEAR(r.traversal[i].s[0], ref.t, 1e-5 * ref.t + 1e-6) << "ray " << i;
      ++compared;
    }
  }
  EXPECT_GT(compared, n / 10);
}

TEST_F(Traversal, ResultsDoNotDependOnWorkGroupSize) {
  Scene s = random_soup(3000, 9);
  Bvh bvh = build_bvh(s.positions, s.triangles);
  Rays rays = random_rays(test::scaled_count(5000), 10, true);
  Result base = run(s, bvh, rays, 0);
  for (size_t local : {1u, 16u, 64u, 128u}) {
    Result r = run(s, bvh, rays, local);
    ASSERT_EQ(0, std::memcmp(base.traversal.data(), r.traversal.data(), base.traversal.size() * sizeof(cl_float4)))
        << "closest hits differ with work-group size " << local;
    ASSERT_EQ(base.vis_traversal, r.vis_traversal) << "any hits differ with work-group size " << local;
  }
}

TEST(BvhBuild, EmptyAndTinyScenes) {
  Scene empty;
  Bvh b0 = build_bvh(empty.positions, empty.triangles);
  EXPECT_EQ(b0.stats.wide_nodes, 1u);
  EXPECT_EQ(b0.stats.packs, 0u);
  Scene one = random_soup(1, 3);
  Bvh b1 = build_bvh(one.positions, one.triangles);
  EXPECT_EQ(b1.stats.packs, 1u);
  EXPECT_EQ(b1.stats.leaves, 1u);
}

TEST(BvhBuild, EveryTriangleIsInExactlyOnePackAndBoxesContainTheirChildren) {
  Scene s = random_soup(20000, 4);
  Bvh bvh = build_bvh(s.positions, s.triangles);
  std::vector<int> seen(s.triangles.size(), 0);
  for (size_t p = 0; p < bvh.stats.packs; ++p)
    for (int lane = 0; lane < BVH_PACK_WIDTH; ++lane) {
      int prim;
      std::memcpy(&prim, &bvh.packs[p * BVH_PACK_FLOATS + BVH_PACK_OFF_PRIM + lane], sizeof prim);
      if (prim >= 0) seen[prim]++;
    }
  for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i], 1) << "triangle " << i;
  EXPECT_GT(bvh.stats.pack_fill, 0.5);
  EXPECT_GT(bvh.stats.sah_cost, 1.0);
  EXPECT_LE(bvh.stats.wide_depth * (BVH_WIDTH - 1) + 2, bvh.stats.stack_size);
}

TEST(BvhBuild, ParallelAndSerialBuildsGiveTheSameTree) {
  Scene s = random_soup(100000, 8);
  BvhBuildOptions serial;
  serial.threads = 1;
  BvhBuildOptions parallel;
  parallel.threads = 2;
  Bvh a = build_bvh(s.positions, s.triangles, serial), b = build_bvh(s.positions, s.triangles, parallel);
  EXPECT_EQ(a.stats.wide_nodes, b.stats.wide_nodes);
  EXPECT_DOUBLE_EQ(a.stats.sah_cost, b.stats.sah_cost);
  EXPECT_EQ(0, std::memcmp(a.packs.data(), b.packs.data(), a.packs.size() * sizeof(float)));
}

}  // namespace
}  // namespace stokes

namespace stokes {
namespace {

TEST(BvhBuild, OneMillionTrianglesBuildAndTraverse) {
  Scene s = random_soup(1000000, 12);
  Bvh bvh = build_bvh(s.positions, s.triangles);
  EXPECT_EQ(bvh.stats.input_triangles, 1000000u);
  // the flattened tree: nodes + packs, well under what a device allows per buffer
  const size_t bytes = (bvh.nodes.size() + bvh.packs.size()) * sizeof(float);
  EXPECT_LT(bytes, size_t(512) << 20);
  ComputeDevice& dev = test::test_device();
  SceneBuffers sb = upload_scene(dev, s, bvh);
  Rays rays = random_rays(4096, 13, false);
  for (auto& o : rays.o)
    for (int k = 0; k < 3; ++k) o.s[k] *= 0.6f;  // start inside the soup's cube
  PathPool pool(dev, rays.o.size(), 4);
  StageOptions so;
  so.wavelengths = 4;
  TraversalStages stages(dev, sb, pool, so);
  dev.write(pool.ray_o, rays.o.data(), rays.o.size() * sizeof(cl_float4), "rays");
  dev.write(pool.ray_d, rays.d.data(), rays.d.size() * sizeof(cl_float4), "rays");
  std::vector<cl_int> queue(rays.o.size());
  for (size_t i = 0; i < queue.size(); ++i) queue[i] = (cl_int)i;
  dev.write(pool.ray_queues, queue.data(), queue.size() * sizeof(cl_int), "queue");
  stages.extend(queue.size());
  stages.sync();
  auto hits = dev.download<cl_float4>(pool.hit, queue.size(), "hits");
  int hit = 0;
  for (const auto& h : hits) hit += prim_of(h) >= 0;
  // a million triangles of mean size ~0.1 in a 2-unit cube: from inside, every ray hits
  EXPECT_EQ(hit, (int)hits.size());
  std::printf("1M triangles: BVH build %.0f ms on %u threads, %.0f MiB, SAH cost %.1f\n", bvh.stats.build_ms,
              bvh.stats.threads, bytes / 1048576.0, bvh.stats.sah_cost);
}

}  // namespace
}  // namespace stokes

// Regeneration (host/render/integrator.h): when the path pool is smaller than the image,
// the slots of finished paths take the pass's next pixels every bounce. What must hold:
//   a. a render pass adds exactly one sample to every pixel (sample_counts(), recorded by
//      the accumulate kernel), whatever the pool size;
//   b. the film is bit-identical whatever the pool size and the work-group size: a path's
//      random numbers depend only on (seed, pixel, sample) (generate.cl: rng_key), every
//      pixel receives its samples in pass order (accumulate.cl: one sample per pixel per
//      pass), so neither which slot a path runs in nor the order of the queues can change
//      a single bit. The same holds with Stokes output (S0..S3), and where nothing
//      polarises S0 does not depend on the number of Stokes rows at all;
//   c. regeneration keeps the pool busy: it stays nearly full, most launched work-items
//      have work, and the image's level is that of a render without regeneration.
// Scenes: a closed diffuse box (48 × 40 pixels, seen from inside) with a ceiling light, a
// smooth gold sphere and a glass sphere (the plain and polarised states; paths of very
// different lengths, so that the pool drains unevenly), the same box with the spheres
// diffuse (plain paths only), and scenes/states.gltf (every path state, fluorescent floor,
// camera polariser).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "scene/gltf_loader.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;

constexpr int kWidth = 48, kHeight = 40, kPixels = kWidth * kHeight;

Scene box_scene() {
  Scene s;
  const uint32_t white = add_material(s, diffuse(0.75)), red = add_material(s, diffuse(0.5));
  const uint32_t light = add_material(s, emitter(Spectrum::constant(6.0), /*two_sided=*/true));
  Material gold;
  gold.type = MaterialType::kConductor;
  gold.eta = Spectrum::constant(0.2);
  gold.k = Spectrum::constant(3.0);
  Material glass;
  glass.type = MaterialType::kDielectric;
  glass.ior = 1.5;
  const uint32_t metal = add_material(s, gold), dielectric = add_material(s, glass);
  // the room (-1, 0, -1) .. (1, 2, 3), walls facing inwards
  add_quad(s, {-1, 0, -1}, {-1, 0, 3}, {1, 0, 3}, {1, 0, -1}, white);  // floor (+y)
  add_quad(s, {-1, 2, -1}, {1, 2, -1}, {1, 2, 3}, {-1, 2, 3}, white);  // ceiling (-y)
  add_quad(s, {-1, 0, -1}, {1, 0, -1}, {1, 2, -1}, {-1, 2, -1}, white);  // back (+z)
  add_quad(s, {1, 0, 3}, {-1, 0, 3}, {-1, 2, 3}, {1, 2, 3}, white);      // front (-z)
  add_quad(s, {-1, 0, 3}, {-1, 0, -1}, {-1, 2, -1}, {-1, 2, 3}, red);    // left (+x)
  add_quad(s, {1, 0, -1}, {1, 0, 3}, {1, 2, 3}, {1, 2, -1}, white);      // right (-x)
  add_quad(s, {-0.3f, 1.99f, -0.3f}, {0.3f, 1.99f, -0.3f}, {0.3f, 1.99f, 0.3f}, {-0.3f, 1.99f, 0.3f}, light);
  add_sphere(s, {-0.45f, 0.4f, -0.2f}, 0.4f, 16, 8, metal);
  add_sphere(s, {0.45f, 0.35f, 0.2f}, 0.35f, 16, 8, dielectric);
  s.camera = look_at({0, 1, 2.8f}, {0, 0.8f, 0}, 0.9f);
  return s;
}

const Scene& box() {
  static const Scene s = box_scene();
  return s;
}

const Scene& states() {
  static const Scene s = [] {
    LoadOptions lo;
    lo.default_aspect = (float)kWidth / kHeight;
    return load_gltf(std::string(STOKES_SOURCE_DIR) + "/scenes/states.gltf", lo);
  }();
  return s;
}

RenderSettings settings(size_t max_pool, size_t local_size, bool stokes = false) {
  RenderSettings rs;
  rs.width = kWidth;
  rs.height = kHeight;
  rs.max_depth = 8;
  rs.seed = 12345;
  rs.max_pool = max_pool;
  rs.schedule = PassSchedule::kRegeneration;  // (the CPU default is pool-sized chunks)
  rs.local_size = local_size;
  rs.stokes = stokes;
  return rs;
}

std::string describe(const RenderSettings& rs) {
  std::ostringstream s;
  s << "max_pool " << (rs.max_pool ? std::to_string(rs.max_pool) : std::string("default")) << ", local_size "
    << (rs.local_size ? rs.local_size : 64) << (rs.stokes ? ", Stokes" : "");
  return s.str();
}

struct RenderRun {
  FilmImage film;
  ExrLayers layers;       // S1..S3 with Stokes output
  std::vector<float> stokes_xyz;
  RenderCounters counters;
  size_t pool = 0;
  bool polarised = false, fluorescent = false;
};

RenderRun render(const Scene& scene, const RenderSettings& rs, int passes) {
  Renderer r(test_device(), scene, rs);
  for (int p = 0; p < passes; ++p) r.render_pass();
  RenderRun out;
  out.film = r.film(&out.layers);
  out.stokes_xyz = r.stokes_xyz();
  out.counters = r.counters();
  out.pool = r.tracer().pool_size();
  out.polarised = r.polarised();
  out.fluorescent = r.fluorescent();
  return out;
}

// "" when a and b hold the same bits; otherwise how many values differ, the largest
// difference and where (pixel x, y and the index within the pixel).
std::string bit_difference(const std::string& what, const std::vector<float>& a, const std::vector<float>& b,
                           int per_pixel) {
  if (a.size() != b.size()) return what + ": sizes differ (" + std::to_string(a.size()) + " vs " + std::to_string(b.size()) + ")";
  if (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0) return "";
  size_t differing = 0, worst = 0;
  double worst_abs = -1, sum_a = 0, sum_b = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sum_a += a[i];
    sum_b += b[i];
    if (std::memcmp(&a[i], &b[i], sizeof(float)) == 0) continue;
    ++differing;
    const double d = std::abs((double)a[i] - (double)b[i]);
    if (d > worst_abs || std::isnan(d)) {
      worst_abs = d;
      worst = i;
    }
  }
  const size_t pixel = worst / per_pixel;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: %zu of %zu values differ; largest |difference| %.9g at pixel (%zu, %zu) entry %zu: %.9g vs %.9g "
                "(relative %.3g); sums %.9g vs %.9g",
                what.c_str(), differing, a.size(), worst_abs, pixel % kWidth, pixel / kWidth, worst % per_pixel,
                a[worst], b[worst], worst_abs / std::max(1e-30, std::abs((double)a[worst])), sum_a, sum_b);
  return buf;
}

// Every value of two runs' films (S0 bands, XYZ, S1..S3 and their RGB with Stokes output).
std::vector<std::string> film_differences(const RenderRun& a, const RenderRun& b) {
  std::vector<std::string> out;
  const int nb = a.film.bands.count();
  auto add = [&](const std::string& d) {
    if (!d.empty()) out.push_back(d);
  };
  add(bit_difference("S0 bands", a.film.s0, b.film.s0, nb));
  add(bit_difference("XYZ", a.film.xyz, b.film.xyz, 3));
  add(bit_difference("Stokes XYZ", a.stokes_xyz, b.stokes_xyz, (int)(a.stokes_xyz.size() / kPixels)));
  for (int s = 0; s < 3; ++s)
    add(bit_difference("S" + std::to_string(s + 1) + " bands", a.layers.stokes[s], b.layers.stokes[s], nb));
  return out;
}

// ---- a. every pixel receives exactly its samples ---------------------------------------------

void expect_counts(const Renderer& r, uint32_t expected, const std::string& what) {
  const std::vector<uint32_t> counts = r.sample_counts();
  ASSERT_EQ(counts.size(), (size_t)kPixels);
  size_t wrong = 0, first = 0;
  for (size_t p = 0; p < counts.size(); ++p)
    if (counts[p] != expected && wrong++ == 0) first = p;
  EXPECT_EQ(wrong, 0u) << what << ": " << wrong << " pixels do not hold " << expected << " samples; the first, ("
                       << first % kWidth << ", " << first / kWidth << "), holds " << counts[first];
}

TEST(Regeneration, EveryPixelReceivesExactlyItsSamples) {
  constexpr int kPasses = 4;
  for (const RenderSettings& rs : {settings(256, 0), settings(1000, 0), settings(0, 0)}) {
    Renderer r(test_device(), box(), rs);
    if (rs.max_pool) {
      EXPECT_EQ(r.tracer().pool_size(), rs.max_pool);  // smaller than the image: regeneration
    } else {
      EXPECT_EQ(r.tracer().pool_size(), (size_t)kPixels);  // the default pool: a path per pixel
    }
    for (int p = 1; p <= kPasses; ++p) {
      r.render_pass();
      expect_counts(r, (uint32_t)p, describe(rs) + ", after pass " + std::to_string(p));
    }
    EXPECT_EQ(r.samples_per_pixel(), (uint32_t)kPasses);
    EXPECT_EQ(r.counters().samples, (uint64_t)kPasses * kPixels) << describe(rs);
    EXPECT_EQ(r.counters().camera_rays, (uint64_t)kPasses * kPixels) << describe(rs);
  }
}

// ---- b. the film does not depend on the pool or the work-group size -------------------------

constexpr int kDeterminismPasses = 3;

void expect_same_film(const Scene& scene, const RenderSettings& reference, const std::vector<RenderSettings>& others) {
  const RenderRun ref = render(scene, reference, kDeterminismPasses);
  double level = 0;
  size_t nonfinite = 0;
  for (float v : ref.film.xyz) std::isfinite(v) ? (void)(level += v) : (void)++nonfinite;
  ASSERT_GT(level, 0.0) << "the reference film is black";
  EXPECT_EQ(nonfinite, 0u) << describe(reference) << ": non-finite XYZ values in the reference film";
  for (const RenderSettings& rs : others) {
    const RenderRun run = render(scene, rs, kDeterminismPasses);
    const std::vector<std::string> diffs = film_differences(ref, run);
    EXPECT_TRUE(diffs.empty()) << describe(rs) << " (pool " << run.pool << ") against " << describe(reference)
                               << " (pool " << ref.pool << "), " << kDeterminismPasses << " passes, seed "
                               << reference.seed << ":\n  "
                               << [&] {
                                    std::string s;
                                    for (const std::string& d : diffs) s += d + "\n  ";
                                    return s;
                                  }();
  }
}

TEST(Regeneration, FilmIsBitIdenticalWhateverThePoolSize) {
  // 256 and 1000 slots (7.5 and 1.9 pool-fulls per pass, 1000 not a multiple of the work
  // group) against the default pool (one path per pixel: no regeneration at all)
  expect_same_film(box(), settings(0, 0), {settings(256, 0), settings(1000, 0)});
}

TEST(Regeneration, FilmIsBitIdenticalWhateverTheWorkGroupSize) {
  expect_same_film(box(), settings(256, 64), {settings(256, 16), settings(1000, 128), settings(0, 128)});
}

// states.gltf: fluorescent floor, metals, glass and a horizontal camera polariser, so every
// path state runs (plain, polarised, fluorescent, both).
TEST(Regeneration, FilmIsBitIdenticalWhateverThePoolWithEveryPathState) {
  const RenderRun probe = render(states(), settings(256, 0), 1);
  ASSERT_TRUE(probe.polarised);
  ASSERT_TRUE(probe.fluorescent);
  expect_same_film(states(), settings(0, 0), {settings(256, 0), settings(256, 16)});
}

// ... with S0..S3 recorded (--stokes: four Mueller rows per polarised path, four Stokes
// components per film pixel and per path radiance).
TEST(Regeneration, FilmIsBitIdenticalWhateverThePoolWithEveryPathStateAndStokes) {
  const RenderRun probe = render(states(), settings(256, 0, true), 1);
  ASSERT_TRUE(probe.polarised);
  ASSERT_TRUE(probe.fluorescent);
  ASSERT_FALSE(probe.layers.stokes[0].empty());
  expect_same_film(states(), settings(0, 0, true), {settings(256, 0, true), settings(256, 16, true)});
}

// ... and with plain paths only (nothing in the box polarises or fluoresces), S0..S3
// recorded: the plain path state with four Stokes rows.
TEST(Regeneration, FilmIsBitIdenticalWhateverThePoolWithStokesOutputOfPlainPaths) {
  Scene plain = box_scene();
  for (Material& m : plain.materials)
    if (m.type == MaterialType::kConductor || m.type == MaterialType::kDielectric) m = diffuse(0.3);
  const RenderRun probe = render(plain, settings(256, 0, true), 1);
  ASSERT_FALSE(probe.polarised);
  ASSERT_FALSE(probe.layers.stokes[0].empty());
  expect_same_film(plain, settings(0, 0, true), {settings(256, 0, true)});
}

// Several samples per pixel in one run (PathTracer::render_samples; CPU chunks draw
// kSamplesPerRun at a time): a pixel's samples in consecutive slots, accumulated one after
// another in sample order. The film must be the same bit for bit as from one sample per
// pass. `samples` samples per pixel in one render_samples call against as many passes.
// `fluorescent`: the scene runs the fluorescent path state.
void expect_same_film_whatever_the_samples_per_run(const Scene& scene, const RenderSettings& rs, uint32_t samples,
                                                   bool fluorescent) {
  RenderRun one, several;
  {
    Renderer r(test_device(), scene, rs);
    ASSERT_EQ(r.fluorescent(), fluorescent) << describe(rs);
    for (uint32_t p = 0; p < samples; ++p) r.render_pass();
    one.film = r.film(&one.layers);
    one.stokes_xyz = r.stokes_xyz();
    one.pool = r.tracer().pool_size();
  }
  {
    Renderer r(test_device(), scene, rs);
    ASSERT_EQ(r.samples_per_run(), kSamplesPerRun) << describe(rs) << ": chunks draw several samples per run";
    r.render_samples(0, samples);
    EXPECT_EQ(r.samples_per_pixel(), samples);
    expect_counts(r, samples, describe(rs) + ", " + std::to_string(samples) + " samples in runs of up to " +
                                  std::to_string(kSamplesPerRun));
    EXPECT_EQ(r.counters().camera_rays, (uint64_t)samples * kPixels) << describe(rs);
    several.film = r.film(&several.layers);
    several.stokes_xyz = r.stokes_xyz();
    several.pool = r.tracer().pool_size();
  }
  double level = 0;
  for (float v : one.film.xyz) level += v;
  ASSERT_GT(level, 0.0) << "the reference film is black";
  const std::vector<std::string> diffs = film_differences(one, several);
  EXPECT_TRUE(diffs.empty()) << describe(rs) << " (pool " << several.pool << "): " << samples
                             << " samples in runs of up to " << kSamplesPerRun << " against one per pass:\n  " << [&] {
                                  std::string s;
                                  for (const std::string& d : diffs) s += d + "\n  ";
                                  return s;
                                }();
}

// ... including a chunk size that is not a multiple of the samples (pool 1000, 5 samples:
// runs of 200 pixels) and S0..S3 of polarised paths.
TEST(Regeneration, FilmIsBitIdenticalWhateverTheSamplesPerRun) {
  for (const bool stokes : {false, true}) {
    for (const size_t pool : {size_t(1000), size_t(0)}) {
      RenderSettings rs = settings(pool, 0, stokes);
      rs.schedule = PassSchedule::kChunks;
      expect_same_film_whatever_the_samples_per_run(box(), rs, 5, false);
    }
  }
}

// ... and with fluorescent paths (states.gltf: every path state), whose crosstalk
// accumulate_film folds itself in their pixel's sample order: chunks draw kSamplesPerRun
// samples per run with the fluorescent state too. 10 samples: a run of 8, then one of 2;
// pool 1001: runs of 125 pixels (a slot left over, 1920 pixels not a multiple of 125);
// with S0..S3 in the default pool (one run of every pixel).
TEST(Regeneration, FilmIsBitIdenticalWhateverTheSamplesPerRunWithFluorescentPaths) {
  for (const auto& [stokes, pool] : {std::pair<bool, size_t>{false, 1001}, {true, 0}}) {
    RenderSettings rs = settings(pool, 0, stokes);
    rs.schedule = PassSchedule::kChunks;
    expect_same_film_whatever_the_samples_per_run(states(), rs, 10, true);
  }
}

// The same determinism argument across the number of Stokes rows: where nothing polarises,
// a path's S0 is computed from the same random numbers by the same arithmetic whether the
// film records one component or four, so S0 (bands and XYZ) is bit-identical and S1..S3
// are exactly zero.
TEST(Regeneration, StokesOutputOfPlainPathsKeepsTheirS0AndHasNoPolarisation) {
  Scene plain = box_scene();
  for (Material& m : plain.materials)
    if (m.type == MaterialType::kConductor || m.type == MaterialType::kDielectric) m = diffuse(0.3);
  for (size_t pool : {(size_t)0, (size_t)256}) {
    const RenderRun one = render(plain, settings(pool, 0, false), kDeterminismPasses);
    const RenderRun four = render(plain, settings(pool, 0, true), kDeterminismPasses);
    EXPECT_EQ(bit_difference("S0 bands", one.film.s0, four.film.s0, one.film.bands.count()), "")
        << "pool " << four.pool;
    EXPECT_EQ(bit_difference("XYZ", one.film.xyz, four.film.xyz, 3), "") << "pool " << four.pool;
    for (int s = 0; s < 3; ++s) {
      const std::vector<float>& comp = four.layers.stokes[s];
      ASSERT_FALSE(comp.empty());
      size_t nonzero = 0, first = 0;
      double worst = 0;
      for (size_t i = 0; i < comp.size(); ++i)
        if (comp[i] != 0.0f) {
          if (nonzero++ == 0) first = i;
          worst = std::max(worst, (double)std::abs(comp[i]));
        }
      EXPECT_EQ(nonzero, 0u) << "pool " << four.pool << ": S" << s + 1 << " is non-zero in " << nonzero << " of "
                             << comp.size() << " values (largest |S" << s + 1 << "| " << worst << "; the first at pixel "
                             << first / one.film.bands.count() % kWidth << ", "
                             << first / one.film.bands.count() / kWidth << ")";
    }
  }
}

// ---- c. regeneration keeps the pool busy ---------------------------------------------------

// Launches are sized to their queues (integrator.h), so the work-items launched without
// work are each launch's rounding up to whole work-groups (less than one group per launch)
// and connect's: it is launched over every shaded path, at most one shadow ray each.
void expect_waste_is_rounding(Renderer& r, size_t local) {
  const RenderCounters& c = r.counters();
  uint64_t launches = 0, shaded = 0;
  for (const auto& [kernel, n] : r.kernel_times().launches) launches += (uint64_t)n;
  for (uint64_t n : c.shade_paths) shaded += n;
  ASSERT_GE(shaded, c.shadow_rays);
  const uint64_t waste = c.launched_items - c.working_items;
  EXPECT_LE(waste, launches * (local - 1) + (shaded - c.shadow_rays))
      << launches << " launches of groups of " << local << ", " << shaded << " shaded paths, " << c.shadow_rays
      << " shadow rays";
}

// The wavefront's stages (the GPU schedule): on a CPU the path kernel runs every path to
// its end in one launch, so its pool is full by construction (checked at the end).
RenderSettings wavefront(RenderSettings rs) {
  rs.fusion = StageFusion::kSeparate;
  return rs;
}

TEST(Regeneration, KeepsTheWorkItemsBusyAndTheLevelUnchanged) {
  constexpr int kPasses = 8;
  struct Measured {
    size_t local;
    RenderRun run;
  };
  std::vector<Measured> small;
  for (size_t local : {(size_t)64, (size_t)16}) {
    Renderer r(test_device(), box(), wavefront(settings(256, local)));
    for (int p = 0; p < kPasses; ++p) r.render_pass();
    expect_waste_is_rounding(r, local);
    RenderRun run;
    run.film = r.film();
    run.counters = r.counters();
    run.pool = r.tracer().pool_size();
    small.push_back({local, run});
  }
  const RenderRun whole = render(box(), wavefront(settings(0, 0)), kPasses);  // a path per pixel: no regeneration
  ASSERT_EQ(small[0].run.pool, 256u);
  ASSERT_EQ(whole.pool, (size_t)kPixels);

  auto share = [](const RenderCounters& c) { return (double)c.working_items / (double)c.launched_items; };
  auto occupancy = [](const RenderCounters& c) { return c.occupancy_sum / (double)c.bounces; };
  auto print = [&](const char* what, size_t pool, size_t local, const RenderCounters& c) {
    std::printf("[ counters ] %s, pool %zu, groups of %zu: %llu bounces, mean occupancy %.3f, working/launched %.4f "
                "(%llu / %llu)\n",
                what, pool, local, (unsigned long long)c.bounces, occupancy(c), share(c),
                (unsigned long long)c.working_items, (unsigned long long)c.launched_items);
  };
  for (const Measured& m : small) print("regeneration", m.run.pool, m.local, m.run.counters);
  print("no regeneration", whole.pool, 64, whole.counters);

  const RenderCounters& c64 = small[0].run.counters;
  const RenderCounters& c16 = small[1].run.counters;
  ASSERT_GT(c64.launched_items, 0u);
  EXPECT_LE(c64.working_items, c64.launched_items);
  // Regeneration refills the pool every bounce: it stays nearly full (only each pass's
  // tail drains it), where a pool of one path per pixel drains from the first bounce on.
  EXPECT_GT(occupancy(c64), 0.8);
  EXPECT_GT(occupancy(c64), occupancy(whole.counters) + 0.2);
  // More than 80 % of the launched work-items have work. With groups of 64 a pool of 256
  // pays about 32 idle work-items per launch for the rounding to whole groups (8 launches a
  // bounce of ~256 items each: 0.7996 in this scene, measured); groups of 16 leave the
  // share to what regeneration controls.
  EXPECT_GT(share(c16), 0.8);
  // a pass with a pool of 256 needs more bounces than one with a path per pixel
  EXPECT_GT(c64.bounces, whole.counters.bounces);
  // the same paths were traced
  EXPECT_EQ(c64.camera_rays, whole.counters.camera_rays);
  EXPECT_EQ(c64.bounce_rays, whole.counters.bounce_rays);
  EXPECT_EQ(c64.shadow_rays, whole.counters.shadow_rays);
  EXPECT_EQ(c16.bounce_rays, whole.counters.bounce_rays);

  // The image's level: mean Y over the pixels, its standard error from the pixel-to-pixel
  // scatter of the difference (pixels independent). Bit-identical by (b), so the difference
  // is 0; a regression that let regeneration drop or repeat paths would show here.
  const RenderRun& reg = small[0].run;
  std::vector<double> ys, yw, diff;
  for (int p = 0; p < kPixels; ++p) {
    ys.push_back(reg.film.xyz[p * 3 + 1]);
    yw.push_back(whole.film.xyz[p * 3 + 1]);
    diff.push_back(ys.back() - yw.back());
  }
  const RegionEstimate rs = region_estimate(ys), rw = region_estimate(yw), rd = region_estimate(diff);
  std::printf("[ level    ] mean Y: pool 256 %.6f, pool %zu %.6f, difference %.3g (SE of the mean Y %.3g)\n", rs.mean,
              whole.pool, rw.mean, rd.mean, rw.se);
  ASSERT_GT(rw.mean, 0.0);
  EXPECT_LE(std::abs(rd.mean), 3.0 * rd.se + 1e-12 * rw.mean) << "SE " << rd.se;
  EXPECT_NEAR(rs.mean, rw.mean, 3.0 * std::hypot(rs.se, rw.se)) << "the level moved beyond the scatter of the images";

  // The path kernel (trace.cl, the CPU default) traces the same paths to their ends in one
  // launch per bounce of the host's loop: the same extension rays and vertices of each
  // shade family, the same image bit for bit, and every launched work-item has a path.
  RenderSettings path_kernel = settings(256, 16);
  path_kernel.fusion = StageFusion::kFused;
  const RenderRun fused = render(box(), path_kernel, kPasses);
  print("path kernel", fused.pool, 16, fused.counters);
  EXPECT_EQ(fused.counters.camera_rays, whole.counters.camera_rays);
  EXPECT_EQ(fused.counters.bounce_rays, whole.counters.bounce_rays);
  for (int f = 0; f < QUEUE_SHADE_COUNT; ++f)
    EXPECT_EQ(fused.counters.shade_paths[f], whole.counters.shade_paths[f]) << "shade queue " << f;
  EXPECT_EQ(fused.counters.working_items, fused.counters.launched_items);
  EXPECT_EQ(bit_difference("XYZ", fused.film.xyz, whole.film.xyz, 3), "");
  EXPECT_EQ(bit_difference("S0 bands", fused.film.s0, whole.film.s0, whole.film.bands.count()), "");
}

}  // namespace
}  // namespace stokes

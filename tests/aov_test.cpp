// --aov normal,depth (kernels/aov.h, host/film/band_estimator.h): the first hit's shading
// normal (N.X N.Y N.Z) and camera-space depth (Z), means over the samples that hit a
// surface, against a sphere's geometry; the radiance is the same with or without them; a
// render's shards merge into the unsharded AOVs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>

#include "film/band_estimator.h"
#include "film/exr_reader.h"
#include "film/film_merge.h"
#include "support/run_command.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;
namespace fs = std::filesystem;

constexpr float kDistance = 4.0f, kRadius = 1.0f;

// A sphere of radius r at the origin with smooth shading normals (the vertices' radial
// directions), nu × nv quads.
void add_smooth_sphere(Scene& s, float r, int nu, int nv, uint32_t material) {
  const uint32_t base = (uint32_t)s.positions.size();
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const float th = 3.14159265f * j / nv, ph = 2.0f * 3.14159265f * i / nu;
      const glm::vec3 n(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph));
      s.positions.push_back(r * n);
      s.normals.push_back(n);
      s.texcoords.push_back(glm::vec2(0.0f));
    }
  auto v = [&](int i, int j) { return base + uint32_t(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      if (j != 0) s.triangles.push_back({{v(i, j), v(i, j + 1), v(i + 1, j)}, material});
      if (j != nv - 1) s.triangles.push_back({{v(i, j + 1), v(i + 1, j + 1), v(i + 1, j)}, material});
    }
}

// A unit sphere at the origin under a uniform environment, seen from (0, 0, 4) along -z.
Scene sphere_scene() {
  Scene s;
  add_smooth_sphere(s, kRadius, 128, 64, add_material(s, diffuse(0.5)));
  s.environment = Spectrum::constant(1.0);
  s.camera = look_at({0, 0, kDistance}, {0, 0, 0}, 0.6f);
  return s;
}

RenderSettings settings(bool aov) {
  RenderSettings rs;
  rs.width = rs.height = 32;
  rs.max_depth = 1;
  rs.aov_normal = rs.aov_depth = aov;
  return rs;
}

std::map<std::string, std::vector<float>> channels(const ExrLayers& l) {
  std::map<std::string, std::vector<float>> m;
  for (const auto& [name, v] : l.channels) m[name] = v;
  return m;
}

TEST(Aov, SphereNormalsAndDepthsAgreeWithItsGeometry) {
  Renderer r(test_device(), sphere_scene(), settings(true));
  for (int i = 0; i < 4; ++i) r.render_pass();
  ExrLayers layers;
  const FilmImage f = r.film(&layers);
  auto c = channels(layers);
  for (const char* name : {"N.X", "N.Y", "N.Z", "Z", kAovHitsChannel}) ASSERT_EQ(c.count(name), 1u) << name;
  const auto &nx = c["N.X"], &ny = c["N.Y"], &nz = c["N.Z"], &z = c["Z"], &hits = c[kAovHitsChannel];
  size_t inside = 0, outside = 0, facing = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const size_t p = size_t(y) * 32 + size_t(x);
      if (hits[p] == 0.0f) {  // no sample hit the sphere: N 0, Z infinite
        ++outside;
        EXPECT_EQ(nx[p], 0.0f);
        EXPECT_EQ(nz[p], 0.0f);
        EXPECT_TRUE(std::isinf(z[p]) && z[p] > 0) << z[p];
        continue;
      }
      if (hits[p] < 1.0f) continue;  // the silhouette
      ++inside;
      // a point P of the sphere seen from (0, 0, D): depth D - P.z, normal P / R, so
      // N.Z = (D - Z) / R, linear in P: it holds for the means over the pixel's samples
      // too (up to the tessellation; away from grazing views, where the mean of normals
      // varying fast over the pixel is shorter than 1)
      const double len = std::sqrt(double(nx[p]) * nx[p] + double(ny[p]) * ny[p] + double(nz[p]) * nz[p]);
      if (nz[p] > 0.6f) {
        ++facing;
        EXPECT_NEAR(nz[p], (kDistance - z[p]) / kRadius, 0.01) << "pixel (" << x << ", " << y << ")";
        EXPECT_NEAR(len, 1.0, 2e-3) << "pixel (" << x << ", " << y << ")";
      }
      EXPECT_GT(len, 0.95) << "pixel (" << x << ", " << y << ")";
      EXPECT_GE(z[p], kDistance - kRadius - 1e-3f);
      EXPECT_LE(z[p], kDistance);
      // the normal leans toward the pixel's side of the image (x right, y = 0 the top row)
      if (x >= 18) EXPECT_GT(nx[p], 0.05f);
      if (x <= 13) EXPECT_LT(nx[p], -0.05f);
      if (y <= 13) EXPECT_GT(ny[p], 0.05f);
      if (y >= 18) EXPECT_LT(ny[p], -0.05f);
    }
  EXPECT_GT(inside, 300u);
  EXPECT_GT(facing, 150u);
  EXPECT_GT(outside, 50u);
  // the centre: the sphere's pole toward the camera
  const size_t centre = 16 * 32 + 16;
  EXPECT_NEAR(nz[centre], 1.0, 0.01);
  EXPECT_NEAR(z[centre], kDistance - kRadius, 0.01);
  // the radiance does not depend on --aov
  Renderer plain(test_device(), sphere_scene(), settings(false));
  for (int i = 0; i < 4; ++i) plain.render_pass();
  ExrLayers none;
  const FilmImage g = plain.film(&none);
  EXPECT_TRUE(none.channels.empty()) << "no AOV channel without --aov";
  ASSERT_EQ(f.s0.size(), g.s0.size());
  EXPECT_EQ(0, std::memcmp(f.s0.data(), g.s0.data(), f.s0.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(f.xyz.data(), g.xyz.data(), f.xyz.size() * sizeof(float)));
}

// stokes.firstHits is the fraction of the samples drawn (the passes: FilmSums::
// samples_per_pixel) whose camera ray hit a surface, counted where the ray first hits
// (kernels/aov.h), before the sample's radiance is known: a sample dropped later for a
// non-finite value still counts, in the hits as in the samples drawn, so the fraction is
// not that of the samples kept. The sphere made an emitter of 3e38 (infinite once divided
// by the wavelength pdf: every sample that sees it is dropped, so the pixels on it keep
// none): the first hits and N, Z are those of the diffuse sphere (the same camera rays),
// bit for bit, 1 on the sphere and 0 around it, whatever the pixel kept.
TEST(Aov, FirstHitsCountTheSamplesDrawnWhateverTheFilmDropped) {
  Scene hot = sphere_scene();
  hot.materials[0] = emitter(Spectrum::constant(3e38), true);
  Renderer a(test_device(), sphere_scene(), settings(true)), b(test_device(), hot, settings(true));
  for (int i = 0; i < 4; ++i) {
    a.render_pass();
    b.render_pass();
  }
  ExrLayers la, lb;
  a.film(&la);
  b.film(&lb);
  EXPECT_EQ(a.film_counters().nonfinite_samples, 0u);
  const uint64_t dropped = b.film_counters().nonfinite_samples;
  EXPECT_GT(dropped, 32u * 32u) << "the hot environment drops samples";
  auto ca = channels(la), cb = channels(lb);
  // pixels on the sphere (every sample hit) that kept fewer than the 4 samples drawn
  const std::vector<uint32_t> kept = b.sample_counts();
  size_t lost = 0, lost_all = 0;
  for (size_t p = 0; p < kept.size(); ++p)
    if (cb[kAovHitsChannel].size() == kept.size() && cb[kAovHitsChannel][p] == 1.0f) {
      lost += kept[p] < 4u;
      lost_all += kept[p] == 0u;
    }
  EXPECT_GT(lost, 300u);
  EXPECT_EQ(lost_all, lost) << "the pixels on the sphere keep no sample";
  for (const char* name : {"N.X", "N.Y", "N.Z", "Z", kAovHitsChannel}) {
    ASSERT_EQ(ca[name].size(), 32u * 32u) << name;
    ASSERT_EQ(cb[name].size(), 32u * 32u) << name;
    EXPECT_EQ(0, std::memcmp(ca[name].data(), cb[name].data(), ca[name].size() * sizeof(float))) << name;
  }
  const std::vector<float>& hits = cb[kAovHitsChannel];
  size_t all = 0, none = 0;
  for (float h : hits) {
    EXPECT_TRUE(h == 0.0f || h == 0.25f || h == 0.5f || h == 0.75f || h == 1.0f) << h << ": not k of 4 samples";
    all += h == 1.0f;
    none += h == 0.0f;
  }
  EXPECT_GT(all, 300u);
  EXPECT_GT(none, 50u);
  EXPECT_EQ(hits[16 * 32 + 16], 1.0f);
  EXPECT_EQ(hits[0], 0.0f);
}

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }
CommandResult stokes(const std::string& args) { return run_command(quote(stokes_cli()) + " " + args); }

TEST(Aov, ShardsMergeIntoTheUnshardedChannels) {
  const fs::path dir = fs::temp_directory_path() / ("stokes-aov-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scene = quote(fs::path(STOKES_TEST_DATA_DIR) / "cli" / "lit.gltf");
  const std::string common = " --res 8x8 --spp 5 --quiet --aov normal,depth";
  auto r = stokes("render " + scene + " -o " + quote(dir / "full.exr") + common);
  ASSERT_EQ(r.status, 0) << r.output;
  for (int i = 0; i < 2; ++i) {
    r = stokes("render " + scene + " -o " + quote(dir / ("s" + std::to_string(i) + ".exr")) + common + " --shard " +
               std::to_string(i) + "/2");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  r = stokes("merge " + quote(dir / "s0.exr") + " " + quote(dir / "s1.exr") + " -o " + quote(dir / "m.exr"));
  ASSERT_EQ(r.status, 0) << r.output;
  const ExrImage full = read_exr(dir / "full.exr"), merged = read_exr(dir / "m.exr");
  std::map<std::string, std::vector<float>> a, b;
  for (const auto& [n, v] : full.layers.channels) a[n] = v;
  for (const auto& [n, v] : merged.layers.channels) b[n] = v;
  for (const char* name : {"N.X", "N.Y", "N.Z", "Z", kAovHitsChannel}) {
    ASSERT_EQ(a.count(name) + b.count(name), 2u) << name;
    for (size_t p = 0; p < a[name].size(); ++p)
      if (a[name][p] != b[name][p])
        EXPECT_NEAR(b[name][p], a[name][p], 1e-5 * std::max(1.0f, std::fabs(a[name][p]))) << name << " pixel " << p;
  }
  const ImageDifference d = compare_images(merged, full);
  EXPECT_TRUE(d.same_layout) << d.layout;
  EXPECT_LE(d.worst, kFloatRounding) << d.where;
  r = stokes("render " + scene + " -o " + quote(dir / "bad.exr") + " --res 8x8 --spp 1 --quiet --aov colour");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--aov"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stokes

// --clamp X (RenderSettings::clamp, kernels/accumulate.cl; docs/rendering.md, "Film"): each
// wavelength lane's spectral radiance is limited to X where a sample reaches the film, so
// the bands (ratios of lanes' values) never exceed X; off it changes nothing, bit for bit;
// the setting is in the EXR header and stokes merge refuses images that differ in it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>

#include "film/exr_reader.h"
#include "support/run_command.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;
namespace fs = std::filesystem;

// Caustics: a diffuse floor under a glass sphere and a small, very bright light. A floor
// point's BSDF-sampled ray that refracts through the sphere into the light (which next-event
// estimation cannot reach through the glass) carries its full radiance: fireflies.
Scene caustic_scene() {
  Scene s;
  add_quad(s, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, add_material(s, diffuse(0.8)));
  Material glass;
  glass.type = MaterialType::kDielectric;
  glass.ior = 1.5;
  add_sphere(s, {0.0f, 0.7f, 0.0f}, 0.6f, 24, 12, add_material(s, glass));
  add_quad(s, {-0.05f, 3, -0.05f}, {0.05f, 3, -0.05f}, {0.05f, 3, 0.05f}, {-0.05f, 3, 0.05f},
           add_material(s, emitter(Spectrum::constant(4000.0), true)));
  s.camera = look_at({0, 2.2f, 3.2f}, {0, 0.3f, 0}, 0.8f);
  return s;
}

RenderSettings settings(float clamp) {
  RenderSettings rs;
  rs.width = rs.height = 24;
  rs.max_depth = 6;
  rs.polarisation = false;  // the plain kernels (no new configuration)
  rs.clamp = clamp;
  return rs;
}

FilmImage render(const Scene& s, const RenderSettings& rs, int spp) {
  Renderer r(test_device(), s, rs);
  for (int i = 0; i < spp; ++i) r.render_pass();
  return r.film();
}

float largest(const std::vector<float>& v) { return *std::max_element(v.begin(), v.end()); }

TEST(Clamp, BoundsEveryBandOfAFireflyProneScene) {
  const Scene s = caustic_scene();
  const float x = 20.0f;
  const FilmImage off = render(s, settings(0.0f), 8), on = render(s, settings(x), 8);
  // fireflies: the unclamped image reaches far beyond the clamp (the light is not in view)
  EXPECT_GT(largest(off.s0), 4 * x) << "the scene should have fireflies";
  // each band is a ratio of lanes' values, each at most x
  EXPECT_LE(largest(on.s0), x * (1 + 1e-6f));
  // the rest of the image is left alone: the floor away from the caustics keeps its mean
  double mean_off = 0, mean_on = 0;
  size_t n = 0;
  for (size_t p = 0; p < off.pixel_count(); ++p)
    if (off.xyz[p * 3 + 1] < 2.0f && on.xyz[p * 3 + 1] < 2.0f) {
      mean_off += off.xyz[p * 3 + 1];
      mean_on += on.xyz[p * 3 + 1];
      ++n;
    }
  ASSERT_GT(n, off.pixel_count() / 2);
  EXPECT_NEAR(mean_on / n, mean_off / n, 0.05 * mean_off / n);
}

TEST(Clamp, OffAndOneNeverReachedAreTheSameImageBitForBit) {
  const Scene s = caustic_scene();
  const FilmImage off = render(s, settings(0.0f), 2), never = render(s, settings(3e38f), 2);
  ASSERT_EQ(off.s0.size(), never.s0.size());
  EXPECT_EQ(0, std::memcmp(off.s0.data(), never.s0.data(), off.s0.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(off.xyz.data(), never.xyz.data(), off.xyz.size() * sizeof(float)));
}

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }
CommandResult stokes(const std::string& args) { return run_command(quote(stokes_cli()) + " " + args); }

TEST(Clamp, RecordedInTheHeaderAndComparedByTheMerge) {
  const fs::path dir = fs::temp_directory_path() / ("stokes-clamp-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scene = quote(fs::path(STOKES_TEST_DATA_DIR) / "cli" / "lit.gltf");
  const std::string common = " --res 8x8 --spp 4 --quiet";
  auto r = stokes("render " + scene + " -o " + quote(dir / "a.exr") + common + " --shard 0/2 --clamp 2.5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(read_exr(dir / "a.exr").image.metadata.at("stokes:clamp"), "2.5");
  r = stokes("render " + scene + " -o " + quote(dir / "b.exr") + common + " --shard 1/2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(read_exr(dir / "b.exr").image.metadata.at("stokes:clamp"), "off");
  r = stokes("merge " + quote(dir / "a.exr") + " " + quote(dir / "b.exr") + " -o " + quote(dir / "m.exr"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("stokes:clamp differs"), std::string::npos) << r.output;
  for (const char* bad : {"0", "-1", "abc", "inf"}) {
    r = stokes("render " + scene + " -o " + quote(dir / "c.exr") + common + " --clamp " + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--clamp"), std::string::npos) << r.output;
  }
  r = stokes("render --help");
  EXPECT_NE(r.output.find("--clamp"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stokes

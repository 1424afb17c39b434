// Camera raw colour (STOKES_camera "response"): a flat spectrum seen through a box-shaped
// response reads the box's integral in its channel; the EXR's R, G, B are then the raw
// channels (no chromaticities), computed from the S0 bands. docs/polarisation-imaging.md.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStringAttribute.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "film/band_estimator.h"
#include "film/camera_response.h"
#include "support/run_command.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;

// A box of height v over [lo, hi] with ramps of 1e-3 nm outside it: ∫ = v (hi − lo + 1e-3).
Spectrum box(double lo, double hi, double v = 1.0) {
  return Spectrum::tabulated({lo - 1e-3, lo, hi, hi + 1e-3}, {0, v, v, 0});
}

TEST(CameraResponse, FlatSpectrumThroughBoxResponsesGivesEachBoxsIntegral) {
  FilmImage img;
  img.width = 3;
  img.height = 2;
  img.s0.assign(6 * size_t(img.bands.count()), 1.0f);  // 1 W·m⁻²·sr⁻¹·nm⁻¹ in every band of 380–780
  img.xyz.assign(18, 0.0f);
  CameraResponse r;
  r.channels = {"R", "G", "B"};
  // one box on band edges, one inside bands, one reaching past the film's last band
  r.curves = {box(500, 600), box(423.5, 487.25, 0.5), box(700, 900, 2)};
  const std::vector<float> raw = camera_raw_rgb(response_sensor_channels(r, img.bands), img);
  ASSERT_EQ(raw.size(), 18u);
  for (size_t p = 0; p < 6; ++p) {
    EXPECT_NEAR(raw[p * 3 + 0], 100.001, 1e-4);
    EXPECT_NEAR(raw[p * 3 + 1], 0.5 * (487.25 - 423.5 + 1e-3), 1e-4);
    EXPECT_NEAR(raw[p * 3 + 2], 2 * (80 + 0.5e-3), 1e-4);  // only 700–780 nm (and the lower ramp) is on the film
  }
  CameraResponse mono;
  mono.channels = {"Y"};
  mono.curves = {box(450, 550, 2)};
  const std::vector<float> grey = camera_raw_rgb(response_sensor_channels(mono, img.bands), img);
  for (float v : grey) EXPECT_NEAR(v, 2 * 100.001, 2e-4);  // R = G = B
}

struct Exr {
  bool ok = false;
  std::string error;
  std::map<std::string, std::vector<float>> channels;
  std::map<std::string, std::string> strings;
  bool chromaticities = false;
};

Exr read_exr(const fs::path& path) {
  Exr e;
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& h = file.header();
    const Imath::Box2i dw = h.dataWindow();
    const int w = dw.max.x - dw.min.x + 1, hh = dw.max.y - dw.min.y + 1;
    Imf::FrameBuffer fb;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
      std::vector<float>& v = e.channels[it.name()];
      v.assign(size_t(w) * size_t(hh), -12345.0f);
      fb.insert(it.name(), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float), sizeof(float) * size_t(w)));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    for (auto it = h.begin(); it != h.end(); ++it)
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) e.strings[it.name()] = s->value();
    e.chromaticities = h.find("chromaticities") != h.end();
    e.ok = true;
  } catch (const std::exception& ex) {
    e.error = ex.what();
  }
  return e;
}

// box_response.gltf: a unit emitter filling the view, R 500–600, G 400–500, B 600–700 nm.
TEST(CameraResponse, RenderWritesRawChannelsFromTheBandsInsteadOfSrgb) {
  const fs::path dir = fs::temp_directory_path() / ("stokes_camera_response_test." + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto r = test::run_command(test::stokes_cli() + " render '" + STOKES_TEST_DATA_DIR +
                                   "/polcam/box_response.gltf' -o '" + (dir / "raw.exr").string() +
                                   "' --quiet --res 8x8 --spp 4");
  ASSERT_EQ(r.status, 0) << r.output;
  const Exr e = read_exr(dir / "raw.exr");
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_TRUE(fs::is_regular_file(dir / "raw.png"));
  fs::remove_all(dir);
  EXPECT_FALSE(e.chromaticities) << "camera raw is not sRGB";
  ASSERT_TRUE(e.strings.count("stokes:rgb"));
  EXPECT_EQ(e.strings.at("stokes:rgb").substr(0, 11), "camera raw:");
  const double lo[3] = {500, 400, 600};
  double mean[3] = {0, 0, 0};
  for (size_t p = 0; p < 64; ++p)
    for (int c = 0; c < 3; ++c) {
      const Spectrum resp = box(lo[c], lo[c] + 100);
      // the pixel's own unbiased S0 bands (the band estimate times its coverage, linear in
      // the film as XYZ is: film/band_estimator.h) through the response
      double expect = 0;
      for (int b = 0; b < 40; ++b)
        expect += resp.integral(380 + 10 * b, 390 + 10 * b) * e.channels.at(spectral_channel_name(0, 385 + 10 * b))[p] *
                  e.channels.at(coverage_channel_name(385 + 10 * b))[p];
      const float got = e.channels.at(c == 0 ? "R" : c == 1 ? "G" : "B")[p];
      EXPECT_NEAR(got, expect, 1e-5 * expect);
      mean[c] += got / 64;
    }
  // the box's integral, up to the spectral estimate's noise (a quarter of the range, 64 pixels)
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], 100.001, 3.0) << "channel " << c;
}

}  // namespace
}  // namespace stokes

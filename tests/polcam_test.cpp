// The polarisation-camera sensor (--sensor polcam-mono / polcam-rgb, STOKES_camera
// "sensor"): the mosaic is the Stokes image of a --stokes render of the same seed through
// each sub-pixel's analyser, the Sony layout and angle convention against polariser sheets
// at 0/45/90/135°, the extinction ratio's leakage, the 16-bit PNG, demosaicing, and the
// refusals. docs/polarisation-imaging.md.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStringAttribute.h>
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "film/band_estimator.h"
#include "film/sensor.h"
#include "spectra/colour.h"
#include "support/run_command.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
using test::run_command;
using test::stokes_cli;
constexpr double kPi = 3.14159265358979323846;

const fs::path kData = fs::path(STOKES_TEST_DATA_DIR) / "polcam";

struct Exr {
  bool ok = false;
  std::string error;
  int width = 0, height = 0;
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
    e.width = dw.max.x - dw.min.x + 1;
    e.height = dw.max.y - dw.min.y + 1;
    Imf::FrameBuffer fb;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
      std::vector<float>& v = e.channels[it.name()];
      v.assign(size_t(e.width) * size_t(e.height), -12345.0f);
      fb.insert(it.name(), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float),
                                      sizeof(float) * size_t(e.width)));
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

// A scratch directory for one test, removed at the end.
struct Scratch {
  fs::path dir;
  Scratch() {
    dir = fs::temp_directory_path() / ("stokes_polcam_test." + std::to_string(getpid()) + "." +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fs::path operator/(const std::string& name) const { return dir / name; }
};

std::string render(const fs::path& scene, const fs::path& out, const std::string& options, int* status) {
  const auto r = run_command(stokes_cli() + " render '" + scene.string() + "' -o '" + out.string() +
                             "' --quiet " + options);
  *status = r.status;
  return r.output;
}

// The bands of the default layout (380:780:10) and a spectrum's integral over each.
std::vector<double> band_weights(const Spectrum& s, double norm) {
  std::vector<double> w;
  for (double lo = 380; lo < 780 - 1e-9; lo += 10) w.push_back(s.integral(lo, lo + 10) / norm);
  return w;
}

// (the bands' unbiased estimate, the band times its coverage: the sensor integrates those,
// linear in the film as XYZ is; film/band_estimator.h)
double spectral_channel(const Exr& e, int component, const std::vector<double>& w, size_t p) {
  double v = 0;
  for (size_t b = 0; b < w.size(); ++b) {
    const auto it = e.channels.find(spectral_channel_name(component, 385 + 10.0 * double(b)));
    const auto cov = e.channels.find(coverage_channel_name(385 + 10.0 * double(b)));
    if (it == e.channels.end() || cov == e.channels.end())
      ADD_FAILURE() << "no channel " << spectral_channel_name(component, 385 + 10.0 * double(b)) << " or its coverage";
    else v += w[b] * it->second[p] * cov->second[p];
  }
  return v;
}

const int kSonyAngles[2][2] = {{90, 45}, {135, 0}};

// The mosaic read back: every sub-pixel of the sensor render equals the Stokes image of a
// --stokes render with the same seed through that sub-pixel's analyser, ½(S0 + S1 cos 2θ +
// S2 sin 2θ), each component weighted by the channel's response over the bands.
void expect_mosaic_is_stokes_through_analysers(const std::string& sensor) {
  Scratch tmp;
  int st = 0;
  std::string out = render(kData / "polarisers.gltf", tmp / "stokes.exr", "--res 16x16 --spp 2 --seed 11 --stokes", &st);
  ASSERT_EQ(st, 0) << out;
  out = render(kData / "polarisers.gltf", tmp / "sensor.exr", "--res 16x16 --spp 2 --seed 11 --sensor " + sensor, &st);
  ASSERT_EQ(st, 0) << out;
  const Exr s = read_exr(tmp / "stokes.exr"), m = read_exr(tmp / "sensor.exr");
  ASSERT_TRUE(s.ok && m.ok) << s.error << m.error;
  ASSERT_TRUE(m.channels.count("mosaic"));
  EXPECT_FALSE(m.channels.count(spectral_channel_name(1, 385))) << "S1 only with --stokes";
  EXPECT_EQ(m.strings.at("stokes:sensor"), sensor);
  const CieObserver& cie = cie1931();
  std::vector<std::vector<double>> w;
  if (sensor == "polcam-mono") {
    w = {band_weights(cie.y, cie.y_integral)};
  } else {
    const auto x = band_weights(cie.x, cie.y_integral), y = band_weights(cie.y, cie.y_integral),
               z = band_weights(cie.z, cie.y_integral);
    w.assign(3, std::vector<double>(x.size()));
    for (size_t b = 0; b < x.size(); ++b) {
      const Vec3d rgb = xyz_to_linear_srgb({x[b], y[b], z[b]});
      for (size_t c = 0; c < 3; ++c) w[c][b] = rgb[c];
    }
  }
  const int rggb[2][2] = {{0, 1}, {1, 2}};
  double max_seen = 0;
  for (int yy = 0; yy < 16; ++yy)
    for (int xx = 0; xx < 16; ++xx) {
      const size_t p = size_t(yy) * 16 + size_t(xx);
      const double th = kSonyAngles[yy % 2][xx % 2] * kPi / 180;
      const auto& wc = w[w.size() == 1 ? 0 : size_t(rggb[(yy / 2) % 2][(xx / 2) % 2])];
      const double expect = 0.5 * (spectral_channel(s, 0, wc, p) + std::cos(2 * th) * spectral_channel(s, 1, wc, p) +
                                   std::sin(2 * th) * spectral_channel(s, 2, wc, p));
      const double got = m.channels.at("mosaic")[p];
      EXPECT_NEAR(got, expect, 1e-6 * std::abs(expect) + 1e-9) << sensor << " at (" << xx << ", " << yy << ")";
      max_seen = std::max(max_seen, std::abs(expect));
    }
  EXPECT_GT(max_seen, 0.1);  // light reached the sensor
}

TEST(PolcamMosaic, MonoIsTheStokesImageOfTheSameSeedThroughEachSubpixelsAnalyser) {
  expect_mosaic_is_stokes_through_analysers("polcam-mono");
}

TEST(PolcamMosaic, RgbIsTheStokesImageThroughTheAnalyserAndTheRggbCellColour) {
  expect_mosaic_is_stokes_through_analysers("polcam-rgb");
}

// polarisers.gltf: quadrants behind ideal sheets at 0° (top left), 45° (top right), 90°
// (bottom left), 135° (bottom right) in front of a unit emitter, so every sample behind the
// sheet at φ is S0 (1, cos 2φ, sin 2φ, 0). A sub-pixel at θ reads S0 cos²(θ − φ) (S0 the
// pixel's own, the ȳ-weighted S0 bands of the same EXR): with the Sony layout (row 0: 90°,
// 45°; row 1: 135°, 0°) the sub-pixel whose angle is the sheet's reads S0, the crossed one 0,
// the two at ±45° S0/2.
TEST(PolcamLayout, SheetsAt0_45_90_135DegreesLightTheSubpixelsOfTheirAngle) {
  Scratch tmp;
  int st = 0;
  const std::string out = render(kData / "polarisers.gltf", tmp / "m.exr", "--res 16x16 --spp 4 --sensor polcam-mono", &st);
  ASSERT_EQ(st, 0) << out;
  const Exr m = read_exr(tmp / "m.exr");
  ASSERT_TRUE(m.ok) << m.error;
  const CieObserver& cie = cie1931();
  const std::vector<double> wy = band_weights(cie.y, cie.y_integral);
  const int sheet[2][2] = {{0, 45}, {90, 135}};  // [top/bottom][left/right]
  int bright = 0;
  for (int yy = 0; yy < 16; ++yy)
    for (int xx = 0; xx < 16; ++xx) {
      if (xx == 7 || xx == 8 || yy == 7 || yy == 8) continue;  // pixels that straddle two sheets
      const size_t p = size_t(yy) * 16 + size_t(xx);
      const double phi = sheet[yy / 8][xx / 8], theta = kSonyAngles[yy % 2][xx % 2];
      const double c = std::cos((theta - phi) * kPi / 180), s0 = spectral_channel(m, 0, wy, p);
      EXPECT_NEAR(s0, 0.5, 0.05);  // half the unit emitter, up to the spectral estimate's noise
      // the sheets' axes, projected onto the plane ⊥ each ray of the narrow view, turn by < 1e-4 rad
      EXPECT_NEAR(m.channels.at("mosaic")[p], c * c * s0, 2e-4 * s0)
          << "sub-pixel at " << theta << "° behind the sheet at " << phi << "°, (" << xx << ", " << yy << ")";
      bright += c * c > 0.99;
    }
  EXPECT_EQ(bright, 14 * 14 / 4);  // one sub-pixel of each cell
}

// The extinction ratio e: light polarised across a sub-pixel's axis keeps t/e, along it t;
// unpolarised light ½ t (1 + 1/e). Exact on a synthetic film.
TEST(PolcamLeakage, ExtinctionRatioLeaksOneOverEOfTheCrossedLight) {
  FilmImage img;
  img.width = 2;
  img.height = 2;
  img.bands = BandLayout{500, 600, 100};
  img.s0 = {1, 1, 1, 1};
  img.xyz.assign(12, 0.0f);
  ExrLayers layers;
  layers.stokes[0] = {1, 1, 1, 1};  // horizontal, fully polarised
  layers.stokes[1] = {0, 0, 0, 0};
  layers.stokes[2] = {0, 0, 0, 0};
  CameraSensor s;
  s.type = SensorType::kPolcamMono;
  s.transmittance = 0.8;
  s.extinction_ratio = 100;
  SensorChannels ch;
  ch.names = {"Y"};
  ch.band_weights = {{1.0}};
  const std::vector<float> m = sensor_mosaic(s, ch, img, layers);
  // row 0: 90°, 45°; row 1: 135°, 0°
  EXPECT_NEAR(m[3], 0.8, 1e-7);                            // along the axis: t
  EXPECT_NEAR(m[0], 0.8 / 100, 1e-8);                      // across: t / e
  EXPECT_NEAR(m[1], 0.5 * 0.8 * (1 + 1.0 / 100), 1e-7);    // at 45°: ½ t (1 + 1/e)
  EXPECT_NEAR(m[2], 0.5 * 0.8 * (1 + 1.0 / 100), 1e-7);
  EXPECT_NEAR(m[0] / m[3], 1.0 / 100, 1e-7);               // the documented leakage 1/e
  s.extinction_ratio = 0;                                  // ideal
  EXPECT_EQ(sensor_mosaic(s, ch, img, layers)[0], 0.0f);
}

// The same through a scene: box_response_mono.gltf's camera is a polcam-mono sensor with
// t = 0.8, e = 100 and a response of 2 over 450–550 nm; behind the 0° sheet the light is
// ½ (1, 1, 0, 0) of raw ∫ 2 dλ = 200 (plus the table's 1e-3 nm ramps).
TEST(PolcamLeakage, SceneSensorParametersReachTheMosaic) {
  Scratch tmp;
  int st = 0;
  const std::string out = render(kData / "box_response_mono.gltf", tmp / "m.exr", "--res 16x16 --spp 4", &st);
  ASSERT_EQ(st, 0) << out;
  const Exr m = read_exr(tmp / "m.exr");
  ASSERT_TRUE(m.ok) << m.error;
  EXPECT_EQ(m.strings.at("stokes:sensorExtinctionRatio"), "100");
  EXPECT_EQ(m.strings.at("stokes:sensor"), "polcam-mono");
  // the raw S0 of each pixel: its S0 bands through the response (2 over 450–550 nm)
  const Spectrum r = Spectrum::tabulated({450 - 1e-3, 450, 550, 550 + 1e-3}, {0, 2, 2, 0});
  const std::vector<double> wr = band_weights(r, 1.0);
  const auto& mo = m.channels.at("mosaic");
  // top-left quadrant (sheet at 0°, S = S0 (1, 1, 0, 0)): in each cell row 1 column 1 is the
  // 0° sub-pixel (along: t S0), row 0 column 0 the 90° one (across: t S0 / e), the others
  // at ±45° read ½ t (1 + 1/e) S0
  double mean_s0 = 0;
  for (int yy = 0; yy < 6; ++yy)
    for (int xx = 0; xx < 6; ++xx) {
      const size_t p = size_t(yy) * 16 + size_t(xx);
      const double s0 = spectral_channel(m, 0, wr, p);
      mean_s0 += s0 / 36;
      const double expect = yy % 2 == 1 && xx % 2 == 1   ? 0.8 * s0
                            : yy % 2 == 0 && xx % 2 == 0 ? 0.8 * s0 / 100
                                                         : 0.5 * 0.8 * (1 + 1.0 / 100) * s0;
      EXPECT_NEAR(mo[p], expect, 2e-5 * s0) << "(" << xx << ", " << yy << ")";
    }
  // half of ∫ 2 dλ; per pixel the spectral estimate of a quarter of the range scatters by ~10 %
  EXPECT_NEAR(mean_s0, 0.5 * 2 * (100 + 1e-3), 0.05 * 100);
}

// The 16-bit PNG: round(mosaic × scale), the scale and the layout in its text chunks.
std::map<std::string, std::string> png_text(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::map<std::string, std::string> text;
  for (size_t o = 8; o + 12 <= s.size();) {
    const uint32_t n = uint32_t((unsigned char)s[o]) << 24 | uint32_t((unsigned char)s[o + 1]) << 16 |
                       uint32_t((unsigned char)s[o + 2]) << 8 | uint32_t((unsigned char)s[o + 3]);
    const std::string type = s.substr(o + 4, 4), data = s.substr(o + 8, n);
    if (type == "tEXt") {
      const size_t z = data.find('\0');
      text[data.substr(0, z)] = data.substr(z + 1);
    }
    o += 12 + n;
  }
  return text;
}

TEST(PolcamPng, SixteenBitMosaicWithItsScaleAndTheAngleImages) {
  Scratch tmp;
  int st = 0;
  const std::string out =
      render(kData / "polarisers.gltf", tmp / "m.exr", "--res 16x16 --spp 2 --sensor polcam-mono --polvis --exposure 1", &st);
  ASSERT_EQ(st, 0) << out;
  const Exr m = read_exr(tmp / "m.exr");
  ASSERT_TRUE(m.ok) << m.error;
  int w = 0, h = 0, n = 0;
  ASSERT_TRUE(stbi_is_16_bit((tmp / "m.mosaic.png").c_str()));
  stbi_us* px = stbi_load_16((tmp / "m.mosaic.png").c_str(), &w, &h, &n, 1);
  ASSERT_NE(px, nullptr);
  ASSERT_EQ(w, 16);
  ASSERT_EQ(h, 16);
  const auto text = png_text(tmp / "m.mosaic.png");
  ASSERT_TRUE(text.count("stokes:mosaicPngScale"));
  const double scale = std::stod(text.at("stokes:mosaicPngScale"));
  EXPECT_DOUBLE_EQ(scale, 65535.0 * 2);
  EXPECT_EQ(m.strings.at("stokes:mosaicPngScale"), text.at("stokes:mosaicPngScale"));
  EXPECT_EQ(text.at("stokes:sensorAngles").substr(0, 13), "90 45; 135 0 ");
  for (int i = 0; i < 256; ++i) {
    const double v = std::min(65535.0, std::max(0.0, std::round(m.channels.at("mosaic")[size_t(i)] * scale)));
    EXPECT_EQ(double(px[i]), v) << "pixel " << i;
  }
  stbi_image_free(px);
  for (const char* a : {"pol000", "pol045", "pol090", "pol135"})
    EXPECT_TRUE(fs::is_regular_file(tmp / (std::string("m.") + a + ".png"))) << a;
}

// With --stokes the EXR also holds the Stokes image in the sensor's channels (sensor.S0,
// sensor.S1, sensor.S2, per colour for polcam-rgb), and the mosaic is it through each analyser.
TEST(PolcamMosaic, WithStokesTheSensorChannelsStokesImageIsWrittenToo) {
  Scratch tmp;
  int st = 0;
  const std::string out =
      render(kData / "polarisers.gltf", tmp / "m.exr", "--res 16x16 --spp 1 --sensor polcam-rgb --stokes", &st);
  ASSERT_EQ(st, 0) << out;
  const Exr m = read_exr(tmp / "m.exr");
  ASSERT_TRUE(m.ok) << m.error;
  EXPECT_TRUE(m.channels.count(spectral_channel_name(1, 385)));
  const char* rgb[3] = {"R", "G", "B"};
  const int rggb[2][2] = {{0, 1}, {1, 2}};
  for (int yy = 0; yy < 16; ++yy)
    for (int xx = 0; xx < 16; ++xx) {
      const size_t p = size_t(yy) * 16 + size_t(xx);
      const std::string c = rgb[rggb[(yy / 2) % 2][(xx / 2) % 2]];
      const double th = kSonyAngles[yy % 2][xx % 2] * kPi / 180;
      const double expect = 0.5 * (m.channels.at("sensor.S0." + c)[p] + std::cos(2 * th) * m.channels.at("sensor.S1." + c)[p] +
                                   std::sin(2 * th) * m.channels.at("sensor.S2." + c)[p]);
      // float rounding of the three summands (a crossed sub-pixel cancels them to ~0)
      const double scale = std::abs(m.channels.at("sensor.S0." + c)[p]) + std::abs(m.channels.at("sensor.S1." + c)[p]) +
                           std::abs(m.channels.at("sensor.S2." + c)[p]);
      EXPECT_NEAR(m.channels.at("mosaic")[p], expect, 1e-6 * scale + 1e-9) << "(" << xx << ", " << yy << ")";
    }
}

// A colour sensor under the camera's RGB response reads camera raw: behind no sheet the light
// is unpolarised, so each sub-pixel reads half its cell colour's raw channel of the pixel (the
// EXR's R, G, B); --sensor none turns a scene's sensor off.
TEST(PolcamMosaic, RgbSensorUnderACameraResponseReadsItsRawChannels) {
  Scratch tmp;
  int st = 0;
  std::string out = render(kData / "box_response.gltf", tmp / "m.exr", "--res 8x8 --spp 2 --sensor polcam-rgb", &st);
  ASSERT_EQ(st, 0) << out;
  const Exr m = read_exr(tmp / "m.exr");
  ASSERT_TRUE(m.ok) << m.error;
  EXPECT_EQ(m.strings.at("stokes:sensorResponse").substr(0, 11), "camera raw:");
  const char* rgb[3] = {"R", "G", "B"};
  const int rggb[2][2] = {{0, 1}, {1, 2}};
  for (int yy = 0; yy < 8; ++yy)
    for (int xx = 0; xx < 8; ++xx) {
      const size_t p = size_t(yy) * 8 + size_t(xx);
      const double raw = m.channels.at(rgb[rggb[(yy / 2) % 2][(xx / 2) % 2]])[p];
      EXPECT_GT(raw, 50.0);
      EXPECT_NEAR(m.channels.at("mosaic")[p], 0.5 * raw, 1e-6 * raw) << "(" << xx << ", " << yy << ")";
    }
  out = render(kData / "box_response_mono.gltf", tmp / "n.exr", "--res 8x8 --spp 1 --sensor none", &st);
  ASSERT_EQ(st, 0) << out;
  const Exr n = read_exr(tmp / "n.exr");
  ASSERT_TRUE(n.ok) << n.error;
  EXPECT_FALSE(n.channels.count("mosaic"));
  EXPECT_FALSE(fs::exists(tmp / "n.mosaic.png"));
}

// Demosaicing interpolates each angle from its own sub-pixels: a mosaic of a uniform Stokes
// image gives every angle's value at every pixel.
TEST(PolcamDemosaic, UniformSceneGivesEachAnglesValueEverywhere) {
  for (SensorType type : {SensorType::kPolcamMono, SensorType::kPolcamRgb}) {
    CameraSensor s;
    s.type = type;
    const int W = 12, H = 8, nc = sensor_channel_count(type);
    const double S[3] = {1.0, 0.3, -0.2}, colour[3] = {1.0, 2.0, 3.0};
    std::vector<float> mosaic(size_t(W * H));
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const auto a = analyser_row(s, subpixel_angle_deg(s, x, y));
        mosaic[size_t(y * W + x)] = float(colour[subpixel_channel(s, x, y)] * (a[0] * S[0] + a[1] * S[1] + a[2] * S[2]));
      }
    const auto img = demosaic_angles(s, nc, W, H, mosaic);
    ASSERT_EQ(img.size(), 4u);
    for (int k = 0; k < 4; ++k) {
      const auto a = analyser_row(s, s.angles_deg[size_t(k / 2)][size_t(k % 2)]);
      for (int p = 0; p < W * H; ++p)
        for (int c = 0; c < nc; ++c)
          EXPECT_NEAR(img[size_t(k)][size_t(p * nc + c)], colour[c] * (a[0] * S[0] + a[1] * S[1] + a[2] * S[2]), 1e-6)
              << sensor_type_name(type) << " angle " << k << " pixel " << p << " channel " << c;
    }
  }
}

TEST(PolcamErrors, BadSensorNameOddResolutionAndBadSceneSensorAreRefused) {
  Scratch tmp;
  int st = 0;
  std::string out = render(kData / "polarisers.gltf", tmp / "m.exr", "--res 16x16 --sensor polcam", &st);
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("--sensor must be polcam-mono, polcam-rgb or none"), std::string::npos) << out;
  out = render(kData / "polarisers.gltf", tmp / "m.exr", "--res 15x16 --sensor polcam-mono", &st);
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("even width and height"), std::string::npos) << out;
  out = render(kData / "polarisers.gltf", tmp / "m.exr", "--res 18x16 --sensor polcam-rgb", &st);
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("multiples of 4"), std::string::npos) << out;
  // a colour sensor over the mono response of the scene
  out = render(kData / "box_response_mono.gltf", tmp / "m.exr", "--res 16x16 --sensor polcam-rgb", &st);
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("response must be {\"R\""), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(tmp / "m.exr"));

  // the scene's sensor object, field by field
  std::ifstream f(kData / "polarisers.gltf");
  const std::string base((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string cam = "\"type\": \"perspective\",";
  ASSERT_NE(base.find(cam), std::string::npos);
  const struct {
    const char* ext;
    const char* message;
  } cases[] = {
      {R"({"sensors": {"type": "polcam-mono"}})", "STOKES_camera.sensors: unknown parameter (known: filters, sensor, response, aperture_radius, focus_distance)"},
      {R"({"sensor": {"type": "polcam"}})", "STOKES_camera.sensor.type: expected one of"},
      {R"({"sensor": {"type": "polcam-mono", "extinction_ratio": 0.5}})", "STOKES_camera.sensor.extinction_ratio: must be >= 1"},
      {R"({"sensor": {"type": "polcam-mono", "angles_deg": [90, 45, 135, 0]}})", "STOKES_camera.sensor.angles_deg: expected"},
      {R"({"sensor": {"type": "polcam-mono", "gain": 2}})", "STOKES_camera.sensor.gain: unknown parameter"},
      {R"({"response": {"R": 1}})", "STOKES_camera.response.G: missing"},
      {R"({"response": {"Y": -1}})", "STOKES_camera.response.Y: must not be negative"},
      {R"({"response": {"Y": 1, "white_balance": [1, 2]}})", "STOKES_camera.response.white_balance: expected an array of 1"},
  };
  for (const auto& c : cases) {
    std::string doc = base;
    doc.replace(doc.find(cam), cam.size(), cam + " \"extensions\": {\"STOKES_camera\": " + c.ext + "},");
    const fs::path scene = tmp / "bad.gltf";
    std::ofstream(scene) << doc;
    out = render(scene, tmp / "m.exr", "--res 16x16", &st);
    EXPECT_EQ(st, 1) << c.ext << "\n" << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << c.ext << "\n" << out;
    EXPECT_NE(out.find("camera 'main'"), std::string::npos) << out;
  }
}

}  // namespace
}  // namespace stokes

// Tests of the film output module: band layouts, the JCGT spectral EXR layout (read back
// with the OpenEXR C++ API and Debian's exrheader), the sRGB PNG preview (read back with
// stb_image) and atomic writing (temporary + rename, nothing left behind on failure).
#include <gtest/gtest.h>

#include <ImfChannelList.h>
#include <ImfChromaticitiesAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <stb/stb_image.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"
#include "support/expect_error.h"
#include "film/band_estimator.h"
#include "film/film.h"
#include "spectra/colour.h"
#include "support/run_command.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;


// A fresh, empty directory for one test, removed afterwards unless the test failed.
struct ScratchDir {
  fs::path path;
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::path(::testing::TempDir()) /
           ("stokes_film_test_" + std::string(info->test_suite_name()) + "_" + info->name() +
            "_" + std::to_string(getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    if (!::testing::Test::HasFailure()) fs::remove_all(path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
};

// Names of the entries of a directory.
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

float from_bits(uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// A w×h image over `bands` whose every float differs and includes awkward values
// (negative zero, a denormal, infinities, a NaN with a payload, huge and tiny numbers).
FilmImage test_image(int w, int h, const BandLayout& bands) {
  FilmImage im;
  im.width = w;
  im.height = h;
  im.bands = bands;
  const int nb = bands.count();
  im.s0.resize(size_t(w) * size_t(h) * size_t(nb));
  for (size_t i = 0; i < im.s0.size(); ++i) im.s0[i] = 0.001f * float(i) + 1.0f / 3.0f;
  const float awkward[] = {-0.0f, from_bits(1), std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity(), from_bits(0x7fc01234u),
                           3.0e38f, 1.0e-30f, -2.5f};
  for (size_t k = 0; k < std::size(awkward) && k < im.s0.size(); ++k)
    im.s0[k * 7 % im.s0.size()] = awkward[k];
  im.xyz.resize(size_t(w) * size_t(h) * 3);
  for (size_t i = 0; i < im.xyz.size(); ++i) im.xyz[i] = 0.01f * float(i % 97) + 0.125f;
  im.samples_per_pixel = 64;
  im.samples_requested = 128;
  im.metadata = {{"stokes:scene", "scenes/cornell.gltf"},
                 {"stokes:device", "pthread-cpu (PoCL)"},
                 {"stokes:commit", "0123456789ab"},
                 {"comments", "unicode ok: λ µm"}};
  return im;
}

// Every channel of an EXR file as floats, one per pixel (index y*width + x).
struct ReadBack {
  Imf::Header header;
  int width = 0, height = 0;
  std::vector<std::string> channel_names;
  std::map<std::string, std::vector<float>> channels;
};

ReadBack read_exr(const fs::path& path) {
  Imf::InputFile in(path.c_str());
  ReadBack r;
  r.header = in.header();
  const Imath::Box2i dw = in.header().dataWindow();
  r.width = dw.max.x - dw.min.x + 1;
  r.height = dw.max.y - dw.min.y + 1;
  Imf::FrameBuffer fb;
  for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it) {
    r.channel_names.push_back(it.name());
    r.channels[it.name()].assign(size_t(r.width) * size_t(r.height), -1.0f);
  }
  for (auto& [name, data] : r.channels)
    fb.insert(name, Imf::Slice(Imf::FLOAT, (char*)(data.data() - dw.min.x - dw.min.y * r.width),
                               sizeof(float), sizeof(float) * size_t(r.width)));
  in.setFrameBuffer(fb);
  in.readPixels(dw.min.y, dw.max.y);
  return r;
}

std::string string_attr(const Imf::Header& h, const char* name) {
  const auto* a = h.findTypedAttribute<Imf::StringAttribute>(name);
  return a ? a->value() : std::string("<missing string attribute ") + name + ">";
}

template <class E, class F>
std::string error_message(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected another exception type, got: " << e.what();
    return "";
  }
  ADD_FAILURE() << "nothing was thrown";
  return "";
}

// Runs `f` with writes past `limit` bytes of any file failing (EFBIG instead of SIGXFSZ).
template <class F>
void with_file_size_limit(rlim_t limit, F f) {
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit lowered = old;
  lowered.rlim_cur = limit;
  void (*old_handler)(int) = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &lowered), 0);
  try {
    f();
  } catch (...) {
    setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, old_handler);
    throw;
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
}

// ---- BandLayout ------------------------------------------------------------------------

TEST(BandLayout, DefaultIsFortyBandsOfTenNanometres) {
  const BandLayout b;
  ASSERT_EQ(b.count(), 40);
  for (int i = 0; i < 40; ++i) {
    EXPECT_EQ(b.centre(i), 385.0 + 10.0 * i);
    EXPECT_EQ(b.lo(i), 380.0 + 10.0 * i);
    EXPECT_EQ(b.hi(i), 390.0 + 10.0 * i);
  }
  EXPECT_EQ(b.spec(), "380:780:10");
  const BandLayout p = BandLayout::parse("380:780:10");
  EXPECT_EQ(p.start, 380);
  EXPECT_EQ(p.end, 780);
  EXPECT_EQ(p.step, 10);
}

TEST(BandLayout, ParsesSpecs) {
  const BandLayout one = BandLayout::parse("395:400:5");
  ASSERT_EQ(one.count(), 1);
  EXPECT_EQ(one.centre(0), 397.5);
  EXPECT_EQ(one.lo(0), 395);
  EXPECT_EQ(one.hi(0), 400);

  const BandLayout fine = BandLayout::parse("400:700:0.3");  // 1000 bands, inexact step
  ASSERT_EQ(fine.count(), 1000);
  EXPECT_EQ(fine.lo(0), 400);
  EXPECT_EQ(fine.hi(999), 700);
  EXPECT_NEAR(fine.centre(500), 400 + 0.3 * 500.5, 1e-9);

  const BandLayout wide = BandLayout::parse("300:830:530");
  EXPECT_EQ(wide.count(), 1);
  EXPECT_EQ(wide.centre(0), 565);

  const BandLayout frac = BandLayout::parse("400.5:410.5:2.5");
  EXPECT_EQ(frac.count(), 4);
  EXPECT_EQ(frac.centre(3), 409.25);
  EXPECT_EQ(frac.spec(), "400.5:410.5:2.5");
  EXPECT_EQ(BandLayout::parse(frac.spec()).count(), 4);
}

TEST(BandLayout, RejectsBadSpecsWithUsageError) {
  for (const char* spec :
       {"", "380", "380:780", "380:780:10:5", "380::10", ":780:10", "a:780:10", "380:780:x",
        "380:780:10x", " 380:780:10", "380:780:nan", "380:780:inf", "380:780:0",
        "380:780:-10", "780:380:10", "380:380:10", "299:780:10", "380:831:10",
        "380:780:0.3" /* 1333 bands */, "380:780:15" /* not a whole number of bands */,
        "400:700:0.299", "380,5:780:10"}) {
    SCOPED_TRACE(spec);
    try {
      BandLayout::parse(spec);
      ADD_FAILURE() << "accepted";
    } catch (const UsageError& e) {
      EXPECT_EQ(e.exit_status(), 2);
      EXPECT_CONTAINS(e.what(), "--bands");
      EXPECT_CONTAINS(e.what(), std::string("'") + spec + "'");
    }
  }
  EXPECT_CONTAINS(error_message<UsageError>([] { BandLayout::parse("380:780:0"); }),
                  "STEP must be positive");
  EXPECT_CONTAINS(error_message<UsageError>([] { BandLayout::parse("380:780:0.1"); }),
                  "4000 bands");
  EXPECT_CONTAINS(error_message<UsageError>([] { BandLayout::parse("200:780:10"); }), "830");
}

// ---- channel names ---------------------------------------------------------------------

TEST(ChannelName, CommaDecimalSixDigits) {
  EXPECT_EQ(spectral_channel_name(0, 550), "S0.550,000000nm");
  EXPECT_EQ(spectral_channel_name(0, 397.5), "S0.397,500000nm");
  EXPECT_EQ(spectral_channel_name(0, 385), "S0.385,000000nm");
  EXPECT_EQ(spectral_channel_name(1, 400.1234567), "S1.400,123457nm");
  EXPECT_EQ(spectral_channel_name(3, 409.25), "S3.409,250000nm");
  EXPECT_EQ(spectral_channel_name(2, 0.000001), "S2.0,000001nm");
  EXPECT_THROW(spectral_channel_name(4, 550), Error);
  EXPECT_THROW(spectral_channel_name(0, std::nan("")), Error);
}

// ---- EXR -------------------------------------------------------------------------------

TEST(Exr, RoundTripIsBitExactWithAllAttributes) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  const fs::path out = dir / "out.exr";
  const FilmImage im = test_image(7, 5, BandLayout::parse("400:430:10"));
  write_exr(out, im);
  EXPECT_EQ(entries(dir), std::set<std::string>{"out.exr"});

  const ReadBack r = read_exr(out);
  EXPECT_EQ(r.width, 7);
  EXPECT_EQ(r.height, 5);
  EXPECT_EQ(r.header.dataWindow().min, Imath::V2i(0, 0));
  EXPECT_EQ(r.header.displayWindow(), r.header.dataWindow());
  EXPECT_EQ(r.header.compression(), Imf::ZIP_COMPRESSION);
  EXPECT_EQ(r.header.lineOrder(), Imf::INCREASING_Y);
  EXPECT_EQ(r.channel_names,
            (std::vector<std::string>{"B", "G", "R", "S0.405,000000nm", "S0.415,000000nm",
                                      "S0.425,000000nm"}));
  for (auto it = r.header.channels().begin(); it != r.header.channels().end(); ++it) {
    EXPECT_EQ(it.channel().type, Imf::FLOAT) << it.name();
    EXPECT_EQ(it.channel().xSampling, 1);
    EXPECT_EQ(it.channel().ySampling, 1);
  }

  const std::vector<float> rgb = im.linear_srgb();
  const char* rgb_names[] = {"R", "G", "B"};
  int mismatches = 0;
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) {
      const size_t p = size_t(y) * 7 + size_t(x);
      for (int b = 0; b < 3; ++b) {
        const std::string name = spectral_channel_name(0, im.bands.centre(b));
        mismatches += bits(r.channels.at(name)[p]) != bits(im.s0[p * 3 + size_t(b)]);
      }
      for (int c = 0; c < 3; ++c)
        mismatches += bits(r.channels.at(rgb_names[c])[p]) != bits(rgb[p * 3 + size_t(c)]);
    }
  EXPECT_EQ(mismatches, 0);
  // The first pixel holds -0.0 and pixel (1, 2)'s band... exact bit patterns survive.
  EXPECT_EQ(bits(r.channels.at("S0.405,000000nm")[0]), 0x80000000u);

  const Imf::Header& h = r.header;
  EXPECT_EQ(string_attr(h, "spectralLayoutVersion"), "1.0");
  EXPECT_EQ(string_attr(h, "emissiveUnits"), "W.m^-2.sr^-1");
  EXPECT_EQ(h.findTypedAttribute<Imf::StringAttribute>("polarisationHandedness"), nullptr);
  ASSERT_TRUE(Imf::hasChromaticities(h));
  const Imf::Chromaticities c = Imf::chromaticities(h);
  EXPECT_FLOAT_EQ(c.red.x, 0.64f);
  EXPECT_FLOAT_EQ(c.red.y, 0.33f);
  EXPECT_FLOAT_EQ(c.green.x, 0.30f);
  EXPECT_FLOAT_EQ(c.green.y, 0.60f);
  EXPECT_FLOAT_EQ(c.blue.x, 0.15f);
  EXPECT_FLOAT_EQ(c.blue.y, 0.06f);
  EXPECT_FLOAT_EQ(c.white.x, 0.3127f);
  EXPECT_FLOAT_EQ(c.white.y, 0.3290f);
  const auto* spp = h.findTypedAttribute<Imf::IntAttribute>("stokes:samplesPerPixel");
  const auto* req = h.findTypedAttribute<Imf::IntAttribute>("stokes:samplesRequested");
  ASSERT_NE(spp, nullptr);
  ASSERT_NE(req, nullptr);
  EXPECT_EQ(spp->value(), 64);
  EXPECT_EQ(req->value(), 128);
  EXPECT_EQ(string_attr(h, "stokes:complete"), "false");
  EXPECT_EQ(string_attr(h, "stokes:bands"), "400:430:10");
  for (const auto& [key, value] : im.metadata) EXPECT_EQ(string_attr(h, key.c_str()), value);
}

TEST(Exr, CompleteRenderAndHugeCounts) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  FilmImage im = test_image(2, 3, BandLayout());
  im.samples_per_pixel = im.samples_requested = 1ull << 40;  // does not fit an int
  write_exr(dir / "a.exr", im);
  const ReadBack r = read_exr(dir / "a.exr");
  EXPECT_EQ(r.channel_names.size(), 43u);
  EXPECT_EQ(r.channels.count("S0.385,000000nm"), 1u);
  EXPECT_EQ(r.channels.count("S0.775,000000nm"), 1u);
  EXPECT_EQ(string_attr(r.header, "stokes:complete"), "true");
  EXPECT_EQ(string_attr(r.header, "stokes:samplesPerPixel"), "1099511627776");
  EXPECT_EQ(string_attr(r.header, "stokes:samplesRequested"), "1099511627776");
}

TEST(Exr, PolarisationLayers) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  const FilmImage im = test_image(4, 3, BandLayout::parse("500:520:10"));
  const size_t px = im.pixel_count();
  ExrLayers layers;
  for (int s = 0; s < 3; ++s) {
    layers.stokes[size_t(s)].resize(im.s0.size());
    for (size_t i = 0; i < im.s0.size(); ++i)
      layers.stokes[size_t(s)][i] = float(s + 1) * 1000.0f + float(i);
  }
  for (const char* n : {"S1.R", "S1.G", "S1.B"})
    layers.channels.emplace_back(n, std::vector<float>(px, float(n[3])));
  layers.polarisation_handedness = "right";
  write_exr(dir / "p.exr", im, layers);

  const ReadBack r = read_exr(dir / "p.exr");
  EXPECT_EQ(r.channel_names.size(), 2u * 4u + 3u + 3u);
  EXPECT_EQ(string_attr(r.header, "polarisationHandedness"), "right");
  for (int s = 1; s <= 3; ++s)
    for (int b = 0; b < 2; ++b) {
      const std::string name = spectral_channel_name(s, im.bands.centre(b));
      ASSERT_EQ(r.channels.count(name), 1u) << name;
      for (size_t p = 0; p < px; ++p)
        EXPECT_EQ(r.channels.at(name)[p], layers.stokes[size_t(s - 1)][p * 2 + size_t(b)]);
    }
  EXPECT_EQ(r.channels.at("S1.G")[5], float('G'));

  // An extra channel that is no Stokes component brings no handedness.
  ExrLayers plain;
  plain.channels.emplace_back("depth", std::vector<float>(px, 2.0f));
  plain.polarisation_handedness = "left";
  write_exr(dir / "d.exr", im, plain);
  const ReadBack d = read_exr(dir / "d.exr");
  EXPECT_EQ(d.channels.at("depth")[0], 2.0f);
  EXPECT_EQ(d.header.findTypedAttribute<Imf::StringAttribute>("polarisationHandedness"),
            nullptr);
}

TEST(Exr, InconsistentArgumentsAreErrorsAndWriteNothing) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  const fs::path out = dir / "x.exr";
  const FilmImage good = test_image(4, 3, BandLayout::parse("500:520:10"));
  auto expect_error = [&](const FilmImage& im, const ExrLayers& layers, const char* what) {
    SCOPED_TRACE(what);
    const std::string msg = error_message<Error>([&] { write_exr(out, im, layers); });
    EXPECT_CONTAINS(msg, "cannot write " + out.string());
    EXPECT_CONTAINS(msg, what);
    EXPECT_TRUE(entries(dir).empty());
  };
  {
    FilmImage im = good;
    im.s0.pop_back();
    expect_error(im, {}, "S0 holds");
  }
  {
    FilmImage im = good;
    im.xyz.clear();
    expect_error(im, {}, "XYZ holds");
  }
  {
    FilmImage im = good;
    im.width = 0;
    expect_error(im, {}, "empty");
  }
  {
    FilmImage im = good;
    im.metadata["stokes:complete"] = "maybe";
    expect_error(im, {}, "clashes");
    im.metadata.erase("stokes:complete");
    im.metadata["channels"] = "RGB";
    expect_error(im, {}, "clashes");
  }
  {
    ExrLayers l;
    l.stokes[0] = good.s0;
    expect_error(good, l, "no polarisation handedness");
    l.polarisation_handedness = "clockwise";
    expect_error(good, l, "clockwise");
    l.polarisation_handedness = "left";
    l.stokes[1].resize(3);
    expect_error(good, l, "S2 holds");
  }
  {
    ExrLayers l;
    l.channels.emplace_back("R", std::vector<float>(good.pixel_count()));
    expect_error(good, l, "two channels are named 'R'");
    l.channels.clear();
    l.channels.emplace_back("S2.R", std::vector<float>(good.pixel_count()));
    expect_error(good, l, "no polarisation handedness");
    l.channels.emplace_back("z", std::vector<float>(1));
    l.polarisation_handedness = "left";
    expect_error(good, l, "channel 'z' holds");
  }
}

TEST(Exr, ExrheaderListsTheSpectralLayout) {
  if (stokes::test::run_command("command -v exrheader").status != 0)
    GTEST_SKIP() << "exrheader (Debian package openexr) is not on PATH";
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  const fs::path out = dir / "h.exr";
  write_exr(out, test_image(7, 5, BandLayout::parse("400:430:10")));
  const auto r = stokes::test::run_command("exrheader '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* s : {"S0.405,000000nm", "S0.415,000000nm", "S0.425,000000nm",
                        "32-bit floating-point", "spectralLayoutVersion", "\"1.0\"",
                        "emissiveUnits", "W.m^-2.sr^-1", "chromaticities", "zip",
                        "stokes:samplesPerPixel", "stokes:complete"})
    EXPECT_CONTAINS(r.output, s);
}

TEST(Exr, ConcurrentWritersOfOnePathLeaveOneCompleteFile) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  const fs::path out = dir / "c.exr";
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      FilmImage im = test_image(16, 8, BandLayout::parse("400:440:10"));
      im.metadata["stokes:scene"] = "writer " + std::to_string(t);
      write_exr(out, im);
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(entries(dir), std::set<std::string>{"c.exr"});
  const ReadBack r = read_exr(out);
  EXPECT_CONTAINS(string_attr(r.header, "stokes:scene"), "writer ");
  EXPECT_EQ(r.channels.at("S0.435,000000nm").size(), 128u);
}

// ---- PNG preview -----------------------------------------------------------------------

TEST(Png, Srgb8Encoding) {
  EXPECT_EQ(encode_srgb8(0.0), 0);
  EXPECT_EQ(encode_srgb8(1.0), 255);
  EXPECT_EQ(encode_srgb8(0.5), 188);
  EXPECT_EQ(encode_srgb8(0.18), 118);
  EXPECT_EQ(encode_srgb8(0.0031308), 10);  // 12.92 · 0.0031308 · 255 = 10.3
  EXPECT_EQ(encode_srgb8(0.001), 3);       // 3.29, linear segment
  EXPECT_EQ(encode_srgb8(-1.0), 0);
  EXPECT_EQ(encode_srgb8(7.0), 255);
  EXPECT_EQ(encode_srgb8(std::nan("")), 0);
  EXPECT_EQ(encode_srgb8(std::numeric_limits<double>::infinity()), 255);
}

// A 3×2 image whose linear sRGB is (row 0) black, white, 0.5 grey; (row 1) 0.25 grey,
// pure red at 0.5, 0.18 grey.
FilmImage rgb_test_image() {
  const Vec3d colours[] = {{0, 0, 0}, {1, 1, 1}, {0.5, 0.5, 0.5},
                           {0.25, 0.25, 0.25}, {0.5, 0, 0}, {0.18, 0.18, 0.18}};
  FilmImage im;
  im.width = 3;
  im.height = 2;
  im.bands = BandLayout::parse("500:510:10");
  im.s0.assign(6, 0.0f);
  for (const Vec3d& c : colours) {
    const Vec3d xyz = linear_srgb_to_xyz(c);
    for (double v : xyz) im.xyz.push_back(float(v));
  }
  return im;
}

std::vector<unsigned char> load_png(const fs::path& p, int& w, int& h) {
  int n = 0;
  unsigned char* data = stbi_load(p.c_str(), &w, &h, &n, 0);
  EXPECT_NE(data, nullptr) << stbi_failure_reason();
  EXPECT_EQ(n, 3);
  std::vector<unsigned char> v;
  if (data) v.assign(data, data + size_t(w) * size_t(h) * size_t(n));
  stbi_image_free(data);
  return v;
}

TEST(Png, PreviewIsSrgbEncodedTopRowFirst) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  const FilmImage im = rgb_test_image();
  write_png_preview(dir / "p.png", im, 0.0);
  EXPECT_EQ(entries(dir), std::set<std::string>{"p.png"});
  int w = 0, h = 0;
  const auto px = load_png(dir / "p.png", w, h);
  ASSERT_EQ(w, 3);
  ASSERT_EQ(h, 2);
  ASSERT_EQ(px.size(), 18u);
  const std::vector<unsigned char> expected = {0,   0,   0,   255, 255, 255, 188, 188, 188,
                                               137, 137, 137, 188, 0,   0,   118, 118, 118};
  EXPECT_EQ(px, expected);

  // +1 EV doubles: 0.25 → 0.5 (188), 0.5 → 1 (255), 1 stays clamped.
  write_png_preview(dir / "p1.png", im, 1.0);
  const auto brighter = load_png(dir / "p1.png", w, h);
  ASSERT_EQ(brighter.size(), 18u);
  EXPECT_EQ(brighter[9], 188);
  EXPECT_EQ(brighter[6], 255);
  EXPECT_EQ(brighter[3], 255);
  EXPECT_EQ(brighter[12], 255);
  EXPECT_EQ(brighter[0], 0);
  // −1 EV halves: 1 → 0.5.
  write_png_preview(dir / "m1.png", im, -1.0);
  const auto darker = load_png(dir / "m1.png", w, h);
  ASSERT_EQ(darker.size(), 18u);
  EXPECT_EQ(darker[3], 188);
}

TEST(Png, PreviewPathBesideTheExr) {
  EXPECT_EQ(preview_path_for("out.exr"), fs::path("out.png"));
  EXPECT_EQ(preview_path_for("renders/a.b.exr"), fs::path("renders/a.b.png"));
  EXPECT_EQ(preview_path_for("/tmp/x/out"), fs::path("/tmp/x/out.png"));
}

// ---- atomic writing --------------------------------------------------------------------

// Both writers, for the atomicity tests.
void write_exr_default(const fs::path& p) {
  write_exr(p, test_image(7, 5, BandLayout::parse("400:430:10")));
}
void write_png_default(const fs::path& p) { write_png_preview(p, rgb_test_image(), 0.0); }

struct Writer {
  const char* name;
  void (*write)(const fs::path&);
};
const Writer kWriters[] = {{"exr", write_exr_default}, {"png", write_png_default}};

TEST(Atomic, MissingDirectoryThrowsAndCreatesNothing) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  for (const Writer& w : kWriters) {
    SCOPED_TRACE(w.name);
    const fs::path out = dir / "no" / "such" / (std::string("out.") + w.name);
    const std::string msg = error_message<InputError>([&] { w.write(out); });
    EXPECT_CONTAINS(msg, "cannot write " + out.string() + ": ");
    EXPECT_CONTAINS(msg, "does not exist");
    EXPECT_TRUE(entries(dir).empty());
  }
}

TEST(Atomic, UnwritablePathThrowsAndLeavesNoTemporary) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  write_text(dir / "file", "not a directory");
  for (const Writer& w : kWriters) {
    SCOPED_TRACE(w.name);
    // A regular file as the parent: unwritable even for root.
    const fs::path out = dir / "file" / (std::string("out.") + w.name);
    const std::string msg = error_message<InputError>([&] { w.write(out); });
    EXPECT_CONTAINS(msg, "cannot write " + out.string() + ": Not a directory");
    EXPECT_EQ(entries(dir), std::set<std::string>{"file"});
    // A read-only directory (meaningless for root, who may write anyway).
    if (geteuid() != 0) {
      const fs::path ro = dir / "ro";
      fs::create_directory(ro);
      fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
      EXPECT_THROW(w.write(ro / "out"), InputError);
      fs::permissions(ro, fs::perms::owner_all);
      EXPECT_TRUE(entries(ro).empty());
      fs::remove(ro);
    }
  }
}

TEST(Atomic, DirectoryAtTheTargetIsNotReplaced) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  for (const Writer& w : kWriters) {
    SCOPED_TRACE(w.name);
    const std::string name = std::string("out.") + w.name;
    fs::create_directory(dir / name);
    write_text(dir / name / "inside", "keep");
    const std::string msg = error_message<InputError>([&] { w.write(dir / name); });
    EXPECT_CONTAINS(msg, "cannot write " + (dir / name).string() + ": ");
    EXPECT_TRUE(fs::is_directory(dir / name));
    EXPECT_EQ(read_file(dir / name / "inside"), "keep");
    EXPECT_EQ(entries(dir), std::set<std::string>{name}) << "temporary left behind";
    fs::remove_all(dir / name);
  }
}

TEST(Atomic, ExistingFileReplacedOnlyOnSuccess) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  for (const Writer& w : kWriters) {
    SCOPED_TRACE(w.name);
    const std::string name = std::string("out.") + w.name;
    const fs::path out = dir / name;
    w.write(out);
    const auto full_size = fs::file_size(out);
    write_text(out, "previous render");

    // Failure while writing: writes past `limit` bytes of any file fail (EFBIG). 64 bytes
    // stops the header; one byte short of the whole file stops the last pixel data.
    for (const rlim_t limit : {rlim_t(64), rlim_t(full_size - 1)}) {
      SCOPED_TRACE(limit);
      std::string msg;
      with_file_size_limit(limit,
                           [&] { msg = error_message<InputError>([&] { w.write(out); }); });
      EXPECT_CONTAINS(msg, "cannot write " + out.string() + ": ");
      EXPECT_CONTAINS(msg, std::strerror(EFBIG));
      EXPECT_EQ(read_file(out), "previous render");
      EXPECT_EQ(entries(dir), std::set<std::string>{name}) << "temporary left behind";
    }

    // Success replaces it.
    w.write(out);
    EXPECT_EQ(entries(dir), std::set<std::string>{name});
    EXPECT_NE(read_file(out), "previous render");
    fs::remove(out);
  }
  // The replaced EXR is a complete one.
  write_text(dir / "r.exr", "previous render");
  write_exr_default(dir / "r.exr");
  EXPECT_EQ(read_exr(dir / "r.exr").channels.size(), 6u);
}

TEST(Atomic, InvalidImageLeavesExistingFileAlone) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  write_text(dir / "out.exr", "previous render");
  FilmImage im = test_image(7, 5, BandLayout::parse("400:430:10"));
  im.metadata["dataWindow"] = "oops";
  EXPECT_THROW(write_exr(dir / "out.exr", im), Error);
  EXPECT_EQ(read_file(dir / "out.exr"), "previous render");
  EXPECT_EQ(entries(dir), std::set<std::string>{"out.exr"});
}

TEST(Atomic, NewFilesHaveOrdinaryPermissions) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  const mode_t old = umask(022);
  write_exr_default(dir / "m.exr");
  write_png_default(dir / "m.png");
  umask(old);
  for (const char* n : {"m.exr", "m.png"}) {
    const auto perms = fs::status(dir / n).permissions();
    EXPECT_EQ(perms & fs::perms::all,
              fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                  fs::perms::others_read)
        << n;
  }
}

// resolve_bands: the band estimates from the film's sums (kernels/accumulate.cl,
// film/band_estimator.h).

TEST(ResolveBands, DividesEachSampledBandByItsWeight) {
  const float sums[3] = {2.0f, 3.0f, 0.5f}, weights[3] = {4.0f, 1.5f, 0.25f};
  float out[3];
  resolve_bands(sums, weights, 3, out);
  EXPECT_FLOAT_EQ(out[0], 0.5f);
  EXPECT_FLOAT_EQ(out[1], 2.0f);
  EXPECT_FLOAT_EQ(out[2], 2.0f);
}

TEST(ResolveBands, FillsUnsampledBandsFromTheirSampledNeighbours) {
  // sampled: band 2 (value 1) and band 5 (value 4); 0, 1 before, 3, 4 between, 6 after
  const float sums[7] = {0, 0, 2.0f, 0, 0, 8.0f, 0}, weights[7] = {0, 0, 2.0f, 0, 0, 2.0f, 0};
  float out[7];
  resolve_bands(sums, weights, 7, out);
  EXPECT_FLOAT_EQ(out[0], 1.0f);
  EXPECT_FLOAT_EQ(out[1], 1.0f);
  EXPECT_FLOAT_EQ(out[2], 1.0f);
  EXPECT_FLOAT_EQ(out[3], 2.0f);
  EXPECT_FLOAT_EQ(out[4], 3.0f);
  EXPECT_FLOAT_EQ(out[5], 4.0f);
  EXPECT_FLOAT_EQ(out[6], 4.0f);
}

TEST(ResolveBands, APixelWithNoSampleIsZero) {
  const float sums[4] = {0, 0, 0, 0}, weights[4] = {0, 0, 0, 0};
  float out[4] = {9, 9, 9, 9};
  resolve_bands(sums, weights, 4, out);
  for (float v : out) EXPECT_EQ(v, 0.0f);
}

TEST(ResolveBands, AnUnsampledBandBorrowsTheSumsOfTheNearestSquare) {
  // 5 × 1 pixels, one band: sampled at pixels 0 (sum 1, weight 1) and 4 (sum 6, weight 2);
  // pixel 1 borrows from its 3 × 3 square (pixel 0 only), pixel 2 from its 5 × 5 (0 and 4:
  // (1 + 6) / (1 + 2)), pixel 3 from its 3 × 3 (pixel 4); a pixel with no sample stays 0
  const std::vector<float> sums = {1, 0, 0, 0, 6}, weights = {1, 0, 0, 0, 2};
  const std::vector<float> out = resolve_band_image(5, 1, 1, 1, sums, weights, {});
  EXPECT_FLOAT_EQ(out[0], 1.0f);
  EXPECT_FLOAT_EQ(out[1], 1.0f);
  EXPECT_FLOAT_EQ(out[2], 7.0f / 3.0f);
  EXPECT_FLOAT_EQ(out[3], 3.0f);
  EXPECT_FLOAT_EQ(out[4], 3.0f);
  const std::vector<float> none = resolve_band_image(5, 1, 1, 1, sums, weights, {false, true, false, false, false});
  EXPECT_EQ(none[1], 0.0f);
  EXPECT_FLOAT_EQ(none[2], 7.0f / 3.0f);
}

TEST(ResolveBands, TheCoverageIsWrittenAsChannelsOfItsOwn) {
  ScratchDir dir;
  FilmImage im = test_image(3, 2, BandLayout{400, 700, 100});
  im.band_coverage.resize(im.s0.size());
  for (size_t i = 0; i < im.band_coverage.size(); ++i) im.band_coverage[i] = 0.25f * float(i % 5);
  write_exr(dir.path / "c.exr", im);
  const ReadBack r = read_exr(dir.path / "c.exr");
  EXPECT_EQ(coverage_channel_name(550), "stokes.coverage.550,000000nm");
  for (int b = 0; b < 3; ++b) {
    const std::string name = coverage_channel_name(im.bands.centre(b));
    ASSERT_EQ(r.channels.count(name), 1u) << name;
    for (size_t p = 0; p < 6; ++p) EXPECT_EQ(r.channels.at(name)[p], im.band_coverage[p * 3 + size_t(b)]) << name;
  }
  // a --half image has the same channels, as halves
  write_exr(dir.path / "h.exr", im, {}, ExrPixels::kHalf);
  EXPECT_EQ(read_exr(dir.path / "h.exr").channels.count(coverage_channel_name(450)), 1u);
}

}  // namespace
}  // namespace stokes

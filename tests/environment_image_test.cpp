// Image environments (STOKES_environment "image"): loading and its checks, the orientation
// convention and rotation, a hemisphere sky lighting a convex diffuse polyhedron, a spectral
// EXR's spectra, and the light sampling's distribution (chi-square) — all rendered or drawn
// on the device by the real kernels. The images are written by the test into a temporary
// directory (OpenEXR RGB and spectral, Radiance .hdr).
#include <gtest/gtest.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>

#include "device/program.h"
#include "render/environment_tables.h"
#include "render/renderer.h"
#include "render/scene_tables.h"
#include "scene/environment_image.h"
#include "scene/gltf_loader.h"
#include "spectra/colour.h"
#include "support/chi_square.h"
#include "support/device_fixture.h"
#include "support/expect_error.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path p = fs::temp_directory_path() / ("stokes_environment_test_" + std::to_string(getpid()));
    fs::create_directories(p);
    return p;
  }();
  return dir;
}

using PixelFn = std::function<void(int x, int y, float* out)>;

// An OpenEXR image of 32-bit float channels `names`, out(x, y) giving one value per channel.
fs::path write_exr(const std::string& name, int w, int h, const std::vector<std::string>& names, const PixelFn& f) {
  const fs::path p = temp_dir() / name;
  Imf::Header header(w, h);
  for (const std::string& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
  const size_t nc = names.size();
  std::vector<float> data((size_t)w * h * nc);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) f(x, y, &data[((size_t)y * w + x) * nc]);
  Imf::FrameBuffer fb;
  for (size_t c = 0; c < nc; ++c)
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(data.data() + c), sizeof(float) * nc, sizeof(float) * nc * w));
  Imf::OutputFile out(p.c_str(), header);
  out.setFrameBuffer(fb);
  out.writePixels(h);
  return p;
}

fs::path write_rgb_exr(const std::string& name, int w, int h, const PixelFn& f) {
  return write_exr(name, w, h, {"R", "G", "B"}, f);
}

// A Radiance .hdr (flat RGBE scanlines); `header_size` overrides the size line.
fs::path write_hdr(const std::string& name, int w, int h, const PixelFn& f, const std::string& header_size = "") {
  const fs::path p = temp_dir() / name;
  std::ofstream o(p, std::ios::binary);
  o << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n"
    << (header_size.empty() ? "-Y " + std::to_string(h) + " +X " + std::to_string(w) : header_size) << "\n";
  for (int y = 0; y < h && header_size.empty(); ++y)
    for (int x = 0; x < w; ++x) {
      float c[3];
      f(x, y, c);
      const float m = std::max({c[0], c[1], c[2]});
      unsigned char rgbe[4] = {0, 0, 0, 0};
      if (m > 1e-32f) {
        int e;
        const float s = std::frexp(m, &e) * 256.0f / m;
        for (int k = 0; k < 3; ++k) rgbe[k] = (unsigned char)(c[k] * s);
        rgbe[3] = (unsigned char)(e + 128);
      }
      o.write((const char*)rgbe, 4);
    }
  return p;
}

// A .gltf whose only content is STOKES_environment `env` (JSON text).
fs::path write_scene(const std::string& name, const std::string& env) {
  const fs::path p = temp_dir() / name;
  std::ofstream o(p);
  o << R"({"asset": {"version": "2.0"}, "extensionsUsed": ["STOKES_environment"], "extensions": {"STOKES_environment": )"
    << env << "}}";
  return p;
}

std::string load_error(const std::string& scene_name, const std::string& env) {
  const fs::path p = write_scene(scene_name, env);
  return test::input_error_message([&] { load_gltf(p); });
}

// The documented convention (host/scene/environment_image.h), written out independently.
glm::dvec3 documented_direction(double u, double v, double rotation_deg) {
  const double th = kPi * v, ph = 2 * kPi * u, r = rotation_deg * kPi / 180;
  const glm::dvec3 d(-std::sin(th) * std::sin(ph), std::cos(th), std::sin(th) * std::cos(ph));
  return {std::cos(r) * d.x + std::sin(r) * d.z, d.y, -std::sin(r) * d.x + std::cos(r) * d.z};
}

Scene environment_scene(const fs::path& image, double radiance = 1.0, double rotation_deg = 0.0) {
  Scene s;
  s.source = "test";
  s.environment_image = load_environment_image(image, radiance, rotation_deg);
  s.environment = s.environment_image->mean;
  return s;
}

RenderSettings settings(int w, int h, uint32_t seed = 1) {
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.seed = seed;
  return rs;
}

double d65_luminance() {
  const Vec3d xyz = spectrum_to_xyz(named_spectrum("D65"));
  return xyz[1] / cie1931().y_integral;
}

// ------------------------------------------------------------------ loading and checks

TEST(EnvironmentImage, LoadsExrAndHdrAlike) {
  auto f = [](int x, int y, float* c) {
    c[0] = 0.25f * (x + 1);
    c[1] = 0.5f;
    c[2] = y == 0 ? 2.0f : 0.0f;
  };
  const auto exr = load_environment_image(write_rgb_exr("small.exr", 4, 2, f), 3.0, 0.0);
  const auto hdr = load_environment_image(write_hdr("small.hdr", 4, 2, f), 3.0, 0.0);
  ASSERT_EQ(exr->width, 4);
  ASSERT_EQ(exr->height, 2);
  ASSERT_EQ(hdr->width, 4);
  ASSERT_FALSE(exr->spectral);
  // the uplift of rgb_illuminant_spectrum times the radiance, per pixel
  for (int i = 0; i < 8; ++i) {
    float c[3];
    f(i % 4, i / 4, c);
    const Spectrum want = rgb_illuminant_spectrum({c[0], c[1], c[2]}).scaled(3.0);
    const float* k = &exr->coefficients[4 * i];
    const Spectrum d65 = named_spectrum("D65");
    for (double l : {400.0, 500.0, 600.0, 700.0}) {
      const double x = (k[0] * l + k[1]) * l + k[2];
      const double got = k[3] * (0.5 + 0.5 * x / std::sqrt(1 + x * x)) * d65(l);
      EXPECT_NEAR(got, want(l), 1e-4 * (1 + want(l))) << "pixel " << i << " at " << l << " nm";
    }
    // RGBE keeps 8 bits of mantissa
    EXPECT_NEAR(hdr->coefficients[4 * i + 3], k[3], 0.02 * k[3] + 1e-6) << "pixel " << i;
  }
}

TEST(EnvironmentImage, RefusesBadImagesNamingFileAndField) {
  auto ok = [](int, int, float* c) { c[0] = c[1] = c[2] = 1.0f; };
  write_rgb_exr("good.exr", 4, 2, ok);
  std::string m = load_error("missing.gltf", R"({"image": "nothere.exr"})");
  EXPECT_NE(m.find("missing.gltf"), std::string::npos) << m;
  EXPECT_NE(m.find("STOKES_environment.image"), std::string::npos) << m;
  EXPECT_NE(m.find("nothere.exr"), std::string::npos) << m;

  { std::ofstream(temp_dir() / "text.exr") << "this is not an image"; }
  m = load_error("text.gltf", R"({"image": "text.exr"})");
  EXPECT_NE(m.find("not an OpenEXR or Radiance .hdr image"), std::string::npos) << m;
  EXPECT_EQ(m.find("this is not"), std::string::npos) << "quotes the file: " << m;

  write_exr("channels.exr", 4, 2, {"Y", "Z"}, [](int, int, float* c) { c[0] = c[1] = 1.0f; });
  m = load_error("channels.gltf", R"({"image": "channels.exr"})");
  EXPECT_NE(m.find("channels.exr"), std::string::npos) << m;
  EXPECT_NE(m.find("neither R, G and B channels nor spectral"), std::string::npos) << m;

  write_rgb_exr("negative.exr", 4, 2, [](int x, int y, float* c) {
    c[0] = c[1] = c[2] = 1.0f;
    if (x == 3 && y == 1) c[1] = -0.5f;
  });
  m = load_error("negative.gltf", R"({"image": "negative.exr"})");
  EXPECT_NE(m.find("pixel (3, 1) channel G is negative"), std::string::npos) << m;

  write_rgb_exr("nan.exr", 4, 2, [](int x, int, float* c) { c[0] = c[1] = c[2] = x == 2 ? NAN : 1.0f; });
  m = load_error("nan.gltf", R"({"image": "nan.exr"})");
  EXPECT_NE(m.find("pixel (2, 0) channel R is not finite"), std::string::npos) << m;

  write_hdr("huge.hdr", 0, 0, ok, "-Y 9000 +X 9000");
  m = load_error("huge.gltf", R"({"image": "huge.hdr"})");
  EXPECT_NE(m.find("9000 x 9000 pixels, more than the limit"), std::string::npos) << m;

  { std::ofstream(temp_dir() / "truncated.exr") << std::string("\x76\x2f\x31\x01\x02\x00\x00\x00", 8); }
  m = load_error("truncated.gltf", R"({"image": "truncated.exr"})");
  EXPECT_NE(m.find("not a readable OpenEXR image"), std::string::npos) << m;

  m = load_error("key.gltf", R"({"image": "good.exr", "spectrum": "E"})");
  EXPECT_NE(m.find("STOKES_environment.spectrum"), std::string::npos) << m;
  m = load_error("radiance.gltf", R"({"image": "good.exr", "radiance": -1})");
  EXPECT_NE(m.find("STOKES_environment.radiance"), std::string::npos) << m;
  m = load_error("rotation.gltf", R"({"image": "good.exr", "rotation": "north"})");
  EXPECT_NE(m.find("STOKES_environment.rotation"), std::string::npos) << m;
  m = load_error("type.gltf", R"({"image": 3})");
  EXPECT_NE(m.find("STOKES_environment.image"), std::string::npos) << m;

  // and a good one loads, recorded as an input file of the scene
  const Scene s = load_gltf(write_scene("good.gltf", R"({"image": "good.exr", "rotation": 90, "radiance": 2})"));
  ASSERT_TRUE(s.environment_image);
  EXPECT_NEAR(s.environment_image->rotation_rad, kPi / 2, 1e-12);
  EXPECT_NE(std::find(s.input_files.begin(), s.input_files.end(), temp_dir() / "good.exr"), s.input_files.end());
}

// ------------------------------------------------------------------ orientation, rotation

// A black image with one bright pixel: a narrow camera aimed along the documented
// direction of that pixel's centre sees it; aimed at the pixel's mirror image (−x) or with
// the rotation left out, it sees black.
TEST(EnvironmentImage, BrightSpotLandsWhereDocumented) {
  const int W = 16, H = 8, col = 12, row = 2;  // u ≈ 0.78 (near +X), above the horizon
  const fs::path img = write_rgb_exr("spot.exr", W, H, [&](int x, int y, float* c) {
    c[0] = c[1] = c[2] = (x == col && y == row) ? 1.0f : 0.0f;
  });
  const double u = (col + 0.5) / W, v = (row + 0.5) / H;
  for (double rotation : {0.0, 90.0, -30.0}) {
    auto mean_y = [&](glm::dvec3 d) {
      Scene s = environment_scene(img, 1.0, rotation);
      s.camera = test::look_at({0, 0, 0}, glm::vec3(d), 0.02f);
      Renderer r(test::test_device(), s, settings(4, 4));
      r.render_pass();
      const FilmImage f = r.film();
      double y = 0;
      for (int i = 0; i < 16; ++i) y += f.xyz[3 * i + 1] / 16;
      return y;
    };
    const glm::dvec3 d = documented_direction(u, v, rotation);
    EXPECT_NEAR(mean_y(d), d65_luminance(), 0.05 * d65_luminance()) << "rotation " << rotation;
    EXPECT_EQ(mean_y({-d.x, d.y, d.z}), 0.0) << "mirrored, rotation " << rotation;
    if (rotation != 0.0) EXPECT_EQ(mean_y(documented_direction(u, v, 0.0)), 0.0) << "rotation " << rotation;
  }
  // the cardinal directions of the convention
  const glm::dvec3 centre = documented_direction(0.5, 0.5, 0), right = documented_direction(0.75, 0.5, 0),
                   top = documented_direction(0.3, 0.0, 0);
  EXPECT_NEAR(centre.z, -1.0, 1e-12);
  EXPECT_NEAR(right.x, 1.0, 1e-12);
  EXPECT_NEAR(top.y, 1.0, 1e-12);
  double back[3], uu, vv;
  environment_direction(u, v, 0.7, back);
  environment_coordinates(back, 0.7, &uu, &vv);
  EXPECT_NEAR(uu, u, 1e-12);
  EXPECT_NEAR(vv, v, 1e-12);
}

// ------------------------------------------------------------------ a hemisphere sky

double ray_triangle(glm::dvec3 o, glm::dvec3 d, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::abs(det) < 1e-14) return -1;
  const glm::dvec3 t = o - a;
  const double bu = glm::dot(t, p) / det;
  const glm::dvec3 q = glm::cross(t, e1);
  const double bv = glm::dot(d, q) / det;
  if (bu < 0 || bv < 0 || bu + bv > 1) return -1;
  return glm::dot(e2, q) / det;
}

// An image whose upper half is 1 and lower half 0 lights a convex diffuse polyhedron (a
// flat-faceted sphere: no facet sees another) as ρ (1 + cos θ)/2, θ the facet normal's
// angle from +Y, for every latitude ring of facets the camera sees.
TEST(EnvironmentImage, HemisphereSkyLightsADiffuseSphereAsCosineLaw) {
  const fs::path img = write_rgb_exr("hemisphere.exr", 16, 8, [](int, int y, float* c) {
    c[0] = c[1] = c[2] = y < 4 ? 1.0f : 0.0f;
  });
  Scene s = environment_scene(img);
  const double rho = 0.6;
  const int nu = 16, nv = 8;
  test::add_sphere(s, {0, 0, 0}, 1.0f, nu, nv, test::add_material(s, test::diffuse(rho)));
  const glm::vec3 eye(0.0f, 0.3f, 8.0f);
  s.camera = test::look_at(eye, {0, 0, 0}, 0.3f);
  const int W = 40, H = 40, passes = 24;
  const test::PassStats st = test::render_passes(s, settings(W, H, 3), passes);
  // which facet each pixel's whole footprint sees (the centre and four corners agree)
  const double t = std::tan(0.15);
  auto facet_of = [&](double sx, double sy) {
    const glm::dvec3 d = glm::normalize(glm::dvec3(s.camera.forward) + (2 * sx - 1) * t * glm::dvec3(s.camera.right) +
                                        (1 - 2 * sy) * t * glm::dvec3(s.camera.up));
    int best = -1;
    double tb = 1e30;
    for (size_t i = 0; i < s.triangles.size(); ++i) {
      const Triangle& tr = s.triangles[i];
      const double h = ray_triangle(glm::dvec3(eye), d, s.positions[tr.v[0]], s.positions[tr.v[1]], s.positions[tr.v[2]]);
      if (h > 0 && h < tb) {
        tb = h;
        best = (int)(tr.v[0] / 4);  // the quad (4 vertices each): ring j = quad / nu
      }
    }
    return best;
  };
  std::vector<std::vector<double>> ring_pixels(nv);
  std::vector<double> ring_se2(nv, 0.0);
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px) {
      const int q = facet_of((px + 0.5) / W, (py + 0.5) / H);
      if (q < 0) continue;
      bool same = true;
      for (double cx : {0.0, 1.0})
        for (double cy : {0.0, 1.0}) same &= facet_of((px + cx) / W, (py + cy) / H) == q;
      if (!same) continue;
      const size_t i = (size_t)py * W + px;
      ring_pixels[q / nu].push_back(st.xyz_mean[3 * i + 1]);
      ring_se2[q / nu] += st.xyz_se[3 * i + 1] * st.xyz_se[3 * i + 1];
    }
  int rings = 0;
  for (int j = 0; j < nv; ++j) {
    if (ring_pixels[j].size() < 4) continue;
    ++rings;
    const double n = (double)ring_pixels[j].size();
    double mean = 0;
    for (double v : ring_pixels[j]) mean += v / n;
    const double se = std::sqrt(ring_se2[j]) / n;
    // the facet normal of ring j (add_sphere: the mean of its corners)
    const double th0 = kPi * j / nv, th1 = kPi * (j + 1) / nv;
    const double ny = 0.5 * (std::cos(th0) + std::cos(th1)), nr = 0.5 * (std::sin(th0) + std::sin(th1)) *
                                                                     std::cos(kPi / nu);
    const double cos_theta = ny / std::hypot(ny, nr);
    const double want = rho * (1 + cos_theta) / 2 * d65_luminance();
    EXPECT_NEAR(mean, want, 3 * se) << "ring " << j << " (cos θ = " << cos_theta << ", " << n << " pixels)";
    std::cout << "  ring " << j << ": cos θ = " << cos_theta << "  Y = " << mean << " ± " << se << "  expected " << want
              << "\n";
  }
  EXPECT_GE(rings, 6);
}

// ------------------------------------------------------------------ a spectral EXR

// Channels S0.<λ>nm as stokes writes them: a camera seeing the environment directly
// reproduces the spectrum (the band averages of its piecewise-linear interpolant).
TEST(EnvironmentImage, SpectralExrReproducesItsSpectra) {
  std::vector<std::string> names;
  std::vector<double> wl;
  for (double l = 400; l <= 700; l += 25) {
    wl.push_back(l);
    char buf[64];
    std::snprintf(buf, sizeof buf, "S0.%d,000000nm", (int)l);
    names.push_back(buf);
  }
  auto spectrum = [](double l, int y) { return (y < 2 ? 1.0 : 0.5) * (1.0 + 0.6 * std::sin((l - 400) / 45.0)); };
  const fs::path img = write_exr("spectral.exr", 8, 4, names, [&](int, int y, float* c) {
    for (size_t i = 0; i < 13; ++i) c[i] = (float)spectrum(400 + 25.0 * i, y);
  });
  const auto loaded = load_environment_image(img, 2.0, 0.0);
  ASSERT_TRUE(loaded->spectral);
  EXPECT_EQ(loaded->bands, 13);
  Scene s = environment_scene(img, 2.0);
  s.camera = test::look_at({0, 0, 0}, glm::vec3(documented_direction(0.4, 0.2, 0)), 0.05f);  // upper rows
  RenderSettings rs = settings(8, 8, 5);
  rs.bands = BandLayout::parse("420:680:20");
  const test::PassStats st = test::render_passes(s, rs, 24);
  const Spectrum interp = Spectrum::tabulated(wl, [&] {
    std::vector<double> v;
    for (double l : wl) v.push_back(2.0 * spectrum(l, 0));
    return v;
  }());
  const int nb = rs.bands.count();
  for (int b = 0; b < nb; ++b) {
    double mean = 0, se2 = 0;
    for (int i = 0; i < 64; ++i) {
      mean += st.band_mean[(size_t)i * nb + b] / 64;
      se2 += st.band_se[(size_t)i * nb + b] * st.band_se[(size_t)i * nb + b];
    }
    const double se = std::sqrt(se2) / 64;
    const double want = interp.integral(rs.bands.lo(b), rs.bands.hi(b)) / (rs.bands.hi(b) - rs.bands.lo(b));
    EXPECT_NEAR(mean, want, std::max(3 * se, 1e-5 * want)) << "band " << rs.bands.centre(b) << " nm";
  }
}

// ------------------------------------------------------------------ importance sampling

const BuiltProgram& program() {
  static const BuiltProgram& p = test::kept_to_exit(build_program(
      test::test_device(), test::test_kernel_path("environment_tests.cl"), test::kernel_test_options(8)));
  return p;
}

// Directions drawn by light_sample from the tables the renderer builds fall into the image's
// pixels with probability ∝ luminance × solid angle (chi-square over the pixels, binned by
// the returned direction through the documented convention); the pdf light_sample returns
// is that of the pixel, and the miss branch's lookup gives the same pdf and radiance.
TEST(EnvironmentImage, ImportanceSamplingFollowsTheImage) {
  const int W = 12, H = 6;
  const double rotation = 40.0;
  auto f = [](int x, int y, float* c) {
    const double g = (x * 7 + y * 13) % 11;  // uneven, a few black pixels
    c[0] = (float)(g * 0.3);
    c[1] = (float)(g * 0.1 + (x == 3 ? 4.0 : 0.0));
    c[2] = (float)(y == 0 ? 0.0 : 0.2 * g);
  };
  const fs::path img = write_rgb_exr("sampling.exr", W, H, f);
  Scene s = environment_scene(img, 1.0, rotation);
  const PunctualLight point{};  // a second light, so that the choice of light is part of the pdf
  s.lights.push_back(point);
  s.lights.back().type = LightType::kPoint;
  s.lights.back().emission = Spectrum::constant(1.0);
  const SceneTables t = build_scene_tables(s);
  ASSERT_GE(t.environment_light, 0);
  const float env_pmf = t.lights[t.environment_light].pmf;
  ASSERT_GT(env_pmf, 0.0f);
  ASSERT_LT(env_pmf, 1.0f);

  // the expected pixel probabilities, from the pixels' luminance and solid angle
  std::vector<double> expect(W * H);
  double total = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      float c[3];
      f(x, y, c);
      const double omega = 2 * kPi / W * (std::cos(kPi * y / H) - std::cos(kPi * (y + 1) / H));
      total += expect[y * W + x] = (0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]) * omega;
    }

  ComputeDevice& dev = test::test_device();
  const int n = 400000;
  cl::Buffer lights = dev.upload(t.lights, "lights"), spectra = dev.upload(t.spectra, "spectra");
  cl::Buffer out = dev.buffer(sizeof(float) * 8 * n, "samples");
  cl::Kernel k = make_kernel(program(), "environment_light_samples");
  k.setArg(0, lights);
  k.setArg(1, (cl_uint)t.lights.size());
  k.setArg(2, spectra);
  k.setArg(3, (cl_int)t.environment_light);
  k.setArg(4, (cl_uint)11);
  k.setArg(5, (cl_int)n);
  k.setArg(6, out);
  test::launch(k, n);
  const std::vector<float> r = dev.download<float>(out, 8 * (size_t)n, "samples");

  std::vector<double> observed(W * H, 0.0), expected(W * H, 0.0);
  int env_samples = 0, bad_pdf = 0, bad_texel = 0, bad_le = 0;
  for (int i = 0; i < n; ++i) {
    const float* o = &r[8 * (size_t)i];
    if (o[0] == 0.0f || o[5] < 0.0f) continue;  // the point light, or nothing
    ++env_samples;
    double d[3] = {o[2], o[3], o[4]}, u, v;
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (double& c : d) c /= len;
    // the documented convention, inverted by search-free algebra: undo the rotation
    const double a = rotation * kPi / 180, x = std::cos(a) * d[0] - std::sin(a) * d[2],
                 z = std::sin(a) * d[0] + std::cos(a) * d[2];
    v = std::acos(std::clamp(d[1], -1.0, 1.0)) / kPi;
    u = std::atan2(-x, z) / (2 * kPi);
    if (u < 0) u += 1;
    const int px = std::min(W - 1, (int)(u * W)), py = std::min(H - 1, (int)(v * H));
    observed[py * W + px] += 1;
    bad_texel += (int)o[5] != py * W + px;
    const double p = expect[py * W + px] / total;
    const double omega = 2 * kPi / W * (std::cos(kPi * py / H) - std::cos(kPi * (py + 1) / H));
    const double want_pdf = env_pmf * p / omega;
    bad_pdf += std::abs(o[1] - want_pdf) > 2e-3 * want_pdf || std::abs(o[6] - o[1]) > 2e-3 * o[1];
    bad_le += o[7] != 0.0f;
  }
  for (int i = 0; i < W * H; ++i) expected[i] = env_samples * expect[i] / total;
  EXPECT_GT(env_samples, n / 4);
  // (a direction exactly on a pixel edge may land in its neighbour by float rounding)
  EXPECT_LE(bad_texel, env_samples / 10000) << "samples whose direction is not in the sampled pixel";
  EXPECT_LE(bad_pdf, env_samples / 10000) << "samples whose pdf is not the pixel's";
  EXPECT_EQ(bad_le, 0);
  const test::ChiSquare c = test::chi_square(observed, expected);
  ASSERT_TRUE(c.problem.empty()) << c.problem;
  EXPECT_GE(c.p_value, 0.01) << "chi-square " << c.statistic << " with " << c.dof << " degrees of freedom";
  std::cout << "  [chi2] environment pixels: chi2 = " << c.statistic << ", dof = " << c.dof << ", p = " << c.p_value
            << "\n";
}

// An image of more colours than are fitted one by one: the coefficients interpolated from
// the grid of fits give the spectrum of the exact fit within 5e-2 (of s ∈ [0, 1]) and keep
// the pixel's colour (its linear sRGB under the uplift) within 1e-2 of the maximum; the load
// time is reported (the fits dominate it, at most 3 × 33² of them whatever the size).
TEST(EnvironmentImage, ManyColoursUpliftFromTheGridOfFits) {
  const int W = 256, H = 128;
  auto f = [](int x, int y, float* c) {
    c[0] = 0.5f + 0.5f * std::sin(x * 0.09f);
    c[1] = 0.5f + 0.5f * std::cos(y * 0.11f);
    c[2] = 0.3f + 0.3f * std::sin((x + 2 * y) * 0.05f);
  };
  const fs::path img = write_rgb_exr("many.exr", W, H, f);
  const auto e = load_environment_image(img, 1.0, 0.0);
  ASSERT_TRUE(e->interpolated);
  std::cout << "  " << W << " x " << H << " RGB EXR: " << e->load_ms << " ms, " << e->distinct_colours
            << " grid fits\n";
  double worst_s = 0, worst_rgb = 0;
  const Spectrum d65 = named_spectrum("D65");
  for (int i = 0; i < W * H; i += 331) {
    float c[3];
    f(i % W, i / W, c);
    const double scale = 2.0 * std::max({c[0], c[1], c[2]});
    const SigmoidPolynomial exact = fit_sigmoid_polynomial({c[0] / scale, c[1] / scale, c[2] / scale});
    const float* k = &e->coefficients[4 * (size_t)i];
    const SigmoidPolynomial got{k[0], k[1], k[2]};
    for (double l = 360; l <= 830; l += 10) worst_s = std::max(worst_s, std::abs(got(l) - exact(l)));
    const Spectrum L = Spectrum::sampled(300, 830, 1, [&](double l) { return scale * got(l) * d65(l); });
    const Vec3d rgb = xyz_to_linear_srgb(spectrum_to_xyz(L)), white = xyz_to_linear_srgb(spectrum_to_xyz(d65));
    for (int q = 0; q < 3; ++q)
      worst_rgb = std::max(worst_rgb, std::abs(rgb[q] / white[q] - c[q]) / std::max({c[0], c[1], c[2]}));
  }
  std::cout << "  worst |s - s_exact| = " << worst_s << ", worst RGB error / max = " << worst_rgb << "\n";
  EXPECT_LE(worst_s, 5e-2);  // (metamers: the colour is what the fit keeps; measured 0.023)
  EXPECT_LE(worst_rgb, 1e-2);
}

}  // namespace
}  // namespace stokes

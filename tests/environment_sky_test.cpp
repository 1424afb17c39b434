// The polarised sky (STOKES_environment "sky"): its DoLP and AoLP at several sky points
// against single-scattering Rayleigh (δ_max sin²γ / (1 + cos²γ), E-vector ⊥ the plane of
// sun, observer and sky point), no neutral points away from the sun, the λ⁻⁴ spectral
// slope, and the sun disc lighting a diffuse floor — rendered with the real kernels.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "render/renderer.h"
#include "render/scene_tables.h"
#include "scene/environment_image.h"
#include "scene/gltf_loader.h"
#include "support/device_fixture.h"
#include "support/expect_error.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

Scene sky_scene(const SkyModel& sky) {
  Scene s;
  s.source = "test";
  s.environment_image = make_environment_sky(sky);
  s.environment = s.environment_image->mean;
  return s;
}

SkyModel test_sky(double sun_radiance = 0.0) {
  SkyModel k;
  const double n = std::sqrt(2.0);
  k.sun_direction[0] = 1 / n;  // 45° up, toward +X
  k.sun_direction[1] = 1 / n;
  k.sun_direction[2] = 0;
  k.dolp_max = 0.8;
  k.radiance = 1.0;
  k.sun_radiance = sun_radiance;
  return k;
}

glm::dvec3 dir(double azimuth_deg, double elevation_deg) {  // azimuth from +X toward −Z
  const double a = azimuth_deg * kPi / 180, e = elevation_deg * kPi / 180;
  return {std::cos(e) * std::cos(a), std::sin(e), -std::cos(e) * std::sin(a)};
}

// A narrow camera (4 × 4 pixels) aimed along each view: per pixel, the measured
// DoLP = √(S1² + S2²)/S0 and AoLP = ½ atan2(S2, S1) (of Y) against the formula at the
// pixel's centre, in the pixel's Stokes frame (x = the camera's right made ⊥ to the ray,
// y = up: docs/conventions.md).
TEST(PolarisedSky, DolpAndAolpFollowRayleighSingleScattering) {
  const SkyModel sky = test_sky();
  const glm::dvec3 sun(sky.sun_direction[0], sky.sun_direction[1], sky.sun_direction[2]);
  struct View {
    glm::dvec3 d;
    const char* what;
  };
  const View views[] = {
      {dir(180, 45), "gamma 90 (opposite azimuth, 45 up)"},
      {dir(90, 10), "gamma ~ 85, low in the side"},
      {dir(0, 80), "gamma 35, near the zenith"},
      {dir(0, 65), "gamma 20 (where a Babinet point would be)"},
      {dir(20, 40), "gamma ~ 15"},
      {dir(135, 20), "gamma ~ 110"},
  };
  const int W = 4, H = 4;
  const float fov = 0.02f;
  for (const View& v : views) {
    Scene s = sky_scene(sky);
    s.camera = test::look_at({0, 0, 0}, glm::vec3(v.d), fov);
    RenderSettings rs;
    rs.width = W;
    rs.height = H;
    rs.stokes = true;
    rs.seed = 9;
    Renderer r(test::test_device(), s, rs);
    for (int p = 0; p < 4; ++p) r.render_pass();
    ASSERT_EQ(r.rows(), 4);
    const std::vector<float> xyz = r.stokes_xyz();
    const double t = std::tan(fov / 2);
    for (int py = 0; py < H; ++py)
      for (int px = 0; px < W; ++px) {
        const size_t i = (size_t)py * W + px;
        const double S0 = xyz[i * 12 + 1], S1 = xyz[i * 12 + 4], S2 = xyz[i * 12 + 7];
        const glm::dvec3 f(s.camera.forward), rt(s.camera.right), up(s.camera.up);
        const glm::dvec3 w = glm::normalize(f + (2 * (px + 0.5) / W - 1) * t * rt + (1 - 2 * (py + 0.5) / H) * t * up);
        const glm::dvec3 x = glm::normalize(rt - glm::dot(rt, w) * w), y = glm::cross(-w, x);
        const double c = glm::dot(w, sun);
        const double dolp = sky.dolp_max * (1 - c * c) / (1 + c * c);
        const glm::dvec3 e = glm::normalize(glm::cross(sun, w));
        const double aolp = std::atan2(glm::dot(e, y), glm::dot(e, x));
        ASSERT_GT(S0, 0.0) << v.what;
        EXPECT_NEAR(std::hypot(S1, S2) / S0, dolp, 4e-3) << v.what << " pixel " << i;
        double diff = 0.5 * std::atan2(S2, S1) - aolp;  // mod π
        diff -= kPi * std::round(diff / kPi);
        EXPECT_NEAR(diff, 0.0, 0.01) << v.what << " pixel " << i << " (DoLP " << dolp << ")";
        if (i == 5)
          std::cout << "  " << v.what << ": DoLP " << std::hypot(S1, S2) / S0 << " (formula " << dolp << "), AoLP "
                    << 0.5 * std::atan2(S2, S1) * 180 / kPi << " deg\n";
      }
  }
}

// The radiance's spectrum: band by band the sun's blackbody × (550/λ)⁴ × (1 + cos²γ)/2, and
// its log-log slope against Ŝ is −4.
TEST(PolarisedSky, SpectralSlopeIsLambdaToTheMinusFour) {
  const SkyModel sky = test_sky();
  Scene s = sky_scene(sky);
  const glm::dvec3 view = dir(180, 45);  // γ = 90°
  s.camera = test::look_at({0, 0, 0}, glm::vec3(view), 0.01f);
  RenderSettings rs;
  rs.width = rs.height = 6;
  rs.seed = 4;
  rs.bands = BandLayout::parse("400:700:20");
  const test::PassStats st = test::render_passes(s, rs, 24);
  const int nb = rs.bands.count();
  const Spectrum L = sky.sky_spectrum();
  const double c = glm::dot(view, glm::dvec3(sky.sun_direction[0], sky.sun_direction[1], sky.sun_direction[2]));
  const double phase = 0.5 * (1 + c * c);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int b = 0; b < nb; ++b) {
    double mean = 0, se2 = 0;
    const int n = rs.width * rs.height;
    for (int i = 0; i < n; ++i) {
      mean += st.band_mean[(size_t)i * nb + b] / n;
      se2 += st.band_se[(size_t)i * nb + b] * st.band_se[(size_t)i * nb + b];
    }
    const double lo = rs.bands.lo(b), hi = rs.bands.hi(b);
    const double want = phase * L.integral(lo, hi) / (hi - lo);
    EXPECT_NEAR(mean, want, 3 * std::sqrt(se2) / n) << "band " << rs.bands.centre(b);
    // against the sun's spectrum: what is left is (550/λ)⁴
    const double l = rs.bands.centre(b);
    const double sun = planck_radiance(l, sky.sun_temperature) / planck_radiance(550, sky.sun_temperature);
    const double X = std::log(l), Y = std::log(mean / sun);
    sx += X, sy += Y, sxx += X * X, sxy += X * Y;
  }
  const double slope = (nb * sxy - sx * sy) / (nb * sxx - sx * sx);
  std::cout << "  log-log slope of L / S_sun: " << slope << "\n";
  EXPECT_NEAR(slope, -4.0, 0.05);
}

// The sun alone (sky radiance 0) over a diffuse floor: ρ/π × L_sun × its solid angle ×
// cos(zenith of the sun), through next-event estimation of the disc and MIS with BSDF
// samples that hit it; a camera aimed at the sun sees its radiance.
TEST(PolarisedSky, SunDiscLightsADiffuseFloor) {
  SkyModel sky = test_sky(1e4);
  sky.radiance = 0.0;
  sky.sun_angular_radius_rad = 2.0 * kPi / 180;  // a large sun, so BSDF samples find it too
  Scene s = sky_scene(sky);
  const double rho = 0.5;
  test::add_quad(s, {-50, 0, 50}, {50, 0, 50}, {50, 0, -50}, {-50, 0, -50}, test::add_material(s, test::diffuse(rho)));
  s.camera = test::look_at({0, 5, 0.01f}, {0, 0, 0}, 0.3f);
  RenderSettings rs;
  rs.width = rs.height = 8;
  rs.seed = 2;
  const test::PassStats st = test::render_passes(s, rs, 16);
  const Spectrum Lsun = sky.sun_spectrum();
  const double omega = 2 * kPi * 2 * std::sin(sky.sun_angular_radius_rad / 2) * std::sin(sky.sun_angular_radius_rad / 2);
  const double cos_zenith = sky.sun_direction[1];
  const int nb = rs.bands.count();
  for (int b : {5, 15, 25}) {
    double mean = 0, se2 = 0;
    const int n = rs.width * rs.height;
    for (int i = 0; i < n; ++i) {
      mean += st.band_mean[(size_t)i * nb + b] / n;
      se2 += st.band_se[(size_t)i * nb + b] * st.band_se[(size_t)i * nb + b];
    }
    const double lo = rs.bands.lo(b), hi = rs.bands.hi(b);
    const double want = rho / kPi * omega * cos_zenith * Lsun.integral(lo, hi) / (hi - lo);
    EXPECT_NEAR(mean, want, 3 * std::sqrt(se2) / n) << "band " << rs.bands.centre(b);
    std::cout << "  floor band " << rs.bands.centre(b) << ": " << mean << " ± " << std::sqrt(se2) / n << ", expected "
              << want << "\n";
  }
}

// The sky's polarisation through a rough conductor: next-event estimation and BSDF
// sampling must agree on polarised light, so moving the MIS split between them (a second,
// strong light below the floor, which takes most of the light choice and lights nothing the
// camera sees) leaves S0, S1 and S2 where they were, within 3 standard errors.
TEST(PolarisedSky, RoughConductorReflectsTheSkysPolarisationWhateverTheMisSplit) {
  const SkyModel sky = test_sky();
  auto render = [&](bool extra_light) {
    Scene s = sky_scene(sky);
    Material gold;
    gold.type = MaterialType::kConductor;
    gold.eta = Spectrum::constant(0.2);
    gold.k = Spectrum::constant(3.0);
    gold.roughness = 0.35;
    test::add_quad(s, {-20, 0, 20}, {20, 0, 20}, {20, 0, -20}, {-20, 0, -20}, test::add_material(s, gold));
    if (extra_light) {
      PunctualLight p{};
      p.type = LightType::kPoint;
      p.position = {0.0f, -1.0f, 0.0f};
      p.emission = Spectrum::constant(1e4);
      s.lights.push_back(p);
    }
    s.camera = test::look_at({0, 2, 3}, {0, 0, -1}, 0.4f);
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.stokes = true;
    rs.max_depth = 1;
    rs.seed = extra_light ? 21 : 22;
    Renderer r(test::test_device(), s, rs);
    const int passes = 32;
    std::vector<double> s1(3 * 64, 0.0), s2(3 * 64, 0.0);
    std::vector<float> prev(12 * 64, 0.0f);
    for (int p = 1; p <= passes; ++p) {
      r.render_pass();
      const std::vector<float> xyz = r.stokes_xyz();
      for (int i = 0; i < 64; ++i)
        for (int c = 0; c < 3; ++c) {
          const size_t o = (size_t)i * 12 + c * 3 + 1;
          const double v = (double)xyz[o] * p - (double)prev[o] * (p - 1);
          s1[i * 3 + c] += v;
          s2[i * 3 + c] += v * v;
        }
      prev = xyz;
    }
    std::array<double, 6> out{};  // mean and se over the image of S0, S1, S2 (Y)
    for (int c = 0; c < 3; ++c) {
      double m = 0, var = 0;
      for (int i = 0; i < 64; ++i) {
        const double mi = s1[i * 3 + c] / passes;
        m += mi / 64;
        var += std::max(0.0, s2[i * 3 + c] / passes - mi * mi) / (passes - 1) / (64.0 * 64.0);
      }
      out[c] = m;
      out[3 + c] = std::sqrt(var);
    }
    return out;
  };
  const auto a = render(false), b = render(true);
  for (int c = 0; c < 3; ++c) {
    std::cout << "  S" << c << ": sky alone " << a[c] << " ± " << a[3 + c] << ", with the second light " << b[c]
              << " ± " << b[3 + c] << "\n";
    EXPECT_NEAR(a[c], b[c], 3 * std::hypot(a[3 + c], b[3 + c])) << "S" << c;
  }
  EXPECT_GT(std::abs(a[1]) + std::abs(a[2]), 0.05 * a[0]);  // the reflection is polarised
}

TEST(PolarisedSky, LoadsFromTheSceneAndRefusesBadParameters) {
  const fs::path dir = fs::temp_directory_path() / ("stokes_sky_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  auto scene = [&](const std::string& name, const std::string& env) {
    const fs::path p = dir / name;
    std::ofstream(p) << R"({"asset": {"version": "2.0"}, "extensions": {"STOKES_environment": )" << env << "}}";
    return p;
  };
  const Scene s = load_gltf(scene("ok.gltf", R"({"sky": {"sun_direction": [0, 2, 0], "dolp_max": 0.7}})"));
  ASSERT_TRUE(s.environment_image && s.environment_image->sky);
  EXPECT_NEAR(s.environment_image->sky->sun_direction[1], 1.0, 1e-12);
  EXPECT_EQ(s.environment_image->sky->dolp_max, 0.7);
  const SceneTables t = build_scene_tables(s);
  ASSERT_EQ(t.lights.size(), 2u);  // the sky and its sun
  EXPECT_EQ(t.lights[0].type, (unsigned)LIGHT_ENVIRONMENT_SKY);
  EXPECT_EQ(t.lights[1].type, (unsigned)LIGHT_SUN);
  EXPECT_TRUE(t.has_polarising);  // the polarised family runs
  std::string m = test::input_error_message([&] { load_gltf(scene("a.gltf", R"({"sky": {}})")); });
  EXPECT_NE(m.find("STOKES_environment.sky.sun_direction: missing"), std::string::npos) << m;
  m = test::input_error_message([&] { load_gltf(scene("b.gltf", R"({"sky": {"sun_direction": [0, 0, 0]}})")); });
  EXPECT_NE(m.find("zero vector"), std::string::npos) << m;
  m = test::input_error_message(
      [&] { load_gltf(scene("c.gltf", R"({"sky": {"sun_direction": [0, 1, 0], "dolp_max": 1.5}})")); });
  EXPECT_NE(m.find("STOKES_environment.sky.dolp_max: must lie in [0, 1]"), std::string::npos) << m;
  m = test::input_error_message([&] { load_gltf(scene("d.gltf", R"({"sky": {"sun_direction": [0, 1, 0], "fog": 1}})")); });
  EXPECT_NE(m.find("STOKES_environment.sky.fog"), std::string::npos) << m;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stokes

// Plain and polarised renders against their closed forms at every wavelength count the
// engine supports (RenderSettings::wavelengths = N = 4, 8, 16: the lanes of each path's
// batch): the white furnace, a closed room of emitting walls (the truncated Neumann
// series), the form factor of a square light, Malus' law through two polarisers and a
// glass plane at Brewster's angle through a camera polariser. Monte Carlo results are
// compared within 4 standard errors (from the pixels' scatter where all pixels share one
// expected value, else from each pixel's passes).
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "support/optics_reference.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;

class WavelengthCount : public ::testing::TestWithParam<int> {
 protected:
  RenderSettings settings(int size, uint32_t max_depth) const {
    RenderSettings rs;
    rs.width = rs.height = size;
    rs.max_depth = max_depth;
    rs.seed = 6;
    rs.wavelengths = GetParam();
    return rs;
  }
};

RegionEstimate image_y(const PassStats& st) {
  std::vector<double> y;
  for (int p = 0; p < st.width * st.height; ++p) y.push_back(st.xyz_mean[p * 3 + 1]);
  return region_estimate(y);
}

// A unit-reflectance sphere in a unit environment is invisible: every pixel is 1 in Y
// and in every band (light reaches the camera after any number of bounces, up to 64).
TEST_P(WavelengthCount, WhiteFurnaceSphereIsInvisible) {
  Scene s;
  add_sphere(s, glm::vec3(0.0f), 1.0f, 24, 12, add_material(s, diffuse(1.0)));
  s.environment = Spectrum::constant(1.0);
  s.camera = look_at({0, 0, 4}, {0, 0, 0}, 0.6f);
  const PassStats st = render_passes(s, settings(16, 64), 16);
  std::vector<double> bands;
  for (int p = 0; p < 16 * 16; ++p)
    for (int b = 0; b < st.bands; ++b) bands.push_back(st.band_mean[p * st.bands + b]);
  const RegionEstimate ry = image_y(st), rb = region_estimate(bands);
  EXPECT_NEAR(ry.mean, 1.0, 4 * ry.se + 1e-6) << "se " << ry.se;
  EXPECT_NEAR(rb.mean, 1.0, 4 * rb.se + 1e-6) << "se " << rb.se;
  EXPECT_LT(ry.se, 0.02);
}

// Inside a closed box whose walls all reflect ρ = 0.8 and emit Le = 1:
// L = Le Σ_{k=0..6} ρ^k = 3.951 at max_depth 6 (tests/closed_box_test.cpp).
TEST_P(WavelengthCount, EmittingRoomSeesTheTruncatedNeumannSeries) {
  Scene s;
  Material wall = diffuse(0.8);
  wall.emission = Spectrum::constant(1.0);
  wall.emissive = true;
  add_box(s, {-1.0f, -0.7f, -0.5f}, {1.0f, 0.8f, 1.1f}, add_material(s, wall));
  for (Triangle& t : s.triangles) std::swap(t.v[1], t.v[2]);  // facing inwards
  for (glm::vec3& n : s.normals) n = -n;
  s.camera = look_at({0.1f, 0.05f, 0.2f}, {0.6f, -0.3f, -0.5f}, 1.2f);
  const PassStats st = render_passes(s, settings(32, 6), 16);
  const RegionEstimate r = image_y(st);
  const double expected = (1.0 - std::pow(0.8, 7.0)) / 0.2;
  EXPECT_NEAR(r.mean, expected, 4 * r.se) << "se " << r.se;
  EXPECT_GT(std::pow(0.8, 6.0), 8 * r.se);  // resolves the sixth bounce
}

// A diffuse plane (ρ = 0.7) under a square light (side 0.4, height 1, L = 3), lit directly
// (max_depth 1): L = ρ/π · π L F, F the form factor, averaged over each pixel (4 × 4 rays).
TEST_P(WavelengthCount, DiffusePlaneUnderASquareLightMatchesTheFormFactor) {
  const double side = 0.4, height = 1.0, L = 3.0, rho = 0.7;
  Scene s;
  add_quad(s, {-100, 0, 100}, {100, 0, 100}, {100, 0, -100}, {-100, 0, -100}, add_material(s, diffuse(rho)));
  const float hs = (float)side / 2, y = (float)height;
  add_quad(s, {-hs, y, -hs}, {hs, y, -hs}, {hs, y, hs}, {-hs, y, hs}, add_material(s, emitter(Spectrum::constant(L))));
  s.camera = look_at({0.0f, 0.5f, 2.0f}, {0.0f, 0.0f, 0.0f}, 0.25f);
  const int w = 32;
  const PassStats st = render_passes(s, settings(w, 1), 24);
  for (int py : {4, 10, 16, 22, 28})
    for (int px : {4, 16, 28}) {
      double expected = 0;
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
          const glm::dvec3 d = pixel_ray(s.camera, w, w, px + (i + 0.5) / 4, py + (j + 0.5) / 4);
          const double t = -s.camera.position.y / d.y;
          const double qx = s.camera.position.x + t * d.x, qz = s.camera.position.z + t * d.z;
          expected += rho * L * rect_form_factor(-hs - qx, hs - qx, -hs - qz, hs - qz, height) / 16;
        }
      const int p = py * w + px;
      EXPECT_NEAR(st.xyz_mean[p * 3 + 1], expected, 4 * st.xyz_se[p * 3 + 1] + 1e-4 * expected)
          << "pixel " << px << "," << py << ", se " << st.xyz_se[p * 3 + 1];
    }
}

Material polariser(double deg) {
  Material m;
  m.type = MaterialType::kPolarizer;
  const double a = deg * kRefPi / 180.0;
  m.axis = glm::vec3((float)std::cos(a), (float)std::sin(a), 0.0f);
  return m;
}

// Unpolarised light through polarisers at θ and 0: ½ cos²θ.
TEST_P(WavelengthCount, MalusLawThroughTwoPolarisers) {
  for (double deg : {0.0, 30.0, 60.0, 90.0}) {
    const Scene s = sheets_scene({polariser(deg), polariser(0)});
    const RegionEstimate r = image_y(render_passes(s, settings(12, 8), 4));
    const double c = std::cos(deg * kRefPi / 180.0);
    EXPECT_NEAR(r.mean, 0.5 * c * c, 4 * r.se + 1e-5) << deg << " degrees, se " << r.se;
  }
}

// A glass plane (n = 1.5) seen at Brewster's angle in a uniform emitter, through a camera
// polariser at α from the image's horizontal: ½ (S0 + S1 cos 2α) of the reflected Stokes
// vector (½(Rs + Rp), ½(Rs − Rp) cos 2ψ, ...), that is ½ Rs at α = 0 and ½ Rp = 0 at 90°
// at the image centre; the expected image averages Rs, Rp and ψ (the plane of incidence
// against the image's horizontal) over 4 × 4 rays per pixel.
TEST_P(WavelengthCount, GlassPlaneAtBrewstersAngleThroughACameraPolariser) {
  const double n = 1.5, theta_b = std::atan(n);
  Scene s;
  Material glass;
  glass.type = MaterialType::kDielectric;
  glass.ior = n;
  add_box(s, {-50, -1, -50}, {50, 0, 50}, add_material(s, glass));
  const glm::vec3 eye(0.0f, (float)(3.0 * std::cos(theta_b)), (float)(3.0 * std::sin(theta_b)));
  const glm::vec3 mirror(0.0f, (float)std::cos(theta_b), (float)(-std::sin(theta_b)));
  const glm::vec3 c = mirror * 10.0f, u = glm::normalize(glm::cross(mirror, glm::vec3(1, 0, 0))), r(1, 0, 0);
  add_quad(s, c - 20.0f * r - 20.0f * u, c - 20.0f * r + 20.0f * u, c + 20.0f * r + 20.0f * u, c + 20.0f * r - 20.0f * u,
           add_material(s, emitter(Spectrum::constant(1.0), true)));
  s.camera = look_at(eye, {0, 0, 0}, 0.01f);
  const int size = 24;
  for (double alpha : {0.0, 90.0}) {
    CameraFilter f;
    f.type = MaterialType::kPolarizer;
    f.angle_rad = alpha * kRefPi / 180;
    s.camera.filters = {f};
    double expected = 0;
    const glm::dvec3 right(s.camera.right);
    for (int py = 0; py < size; ++py)
      for (int px = 0; px < size; ++px)
        for (int j = 0; j < 4; ++j)
          for (int i = 0; i < 4; ++i) {
            const glm::dvec3 d = pixel_ray(s.camera, size, size, px + (i + 0.5) / 4, py + (j + 0.5) / 4);
            const FresnelRsRp fr = fresnel_reference(-d.y, n);
            const glm::dvec3 sv = glm::normalize(glm::cross(d, glm::dvec3(0, 1, 0)));
            const glm::dvec3 x = glm::normalize(right - glm::dot(right, d) * d), y = glm::cross(x, d);
            const double psi = std::atan2(glm::dot(sv, y), glm::dot(sv, x));
            const double s0 = 0.5 * (fr.Rs + fr.Rp), s1 = 0.5 * (fr.Rs - fr.Rp) * std::cos(2 * psi),
                         s2 = 0.5 * (fr.Rs - fr.Rp) * std::sin(2 * psi);
            const double a2 = 2 * f.angle_rad;
            expected += 0.5 * (s0 + s1 * std::cos(a2) + s2 * std::sin(a2)) / (16.0 * size * size);
          }
    const RegionEstimate r = image_y(render_passes(s, settings(size, 1), 48));
    // (float rounding of the Fresnel amplitudes and Mueller products: 1e-5 of ½ Rs; the
    // glass reflects a sample with probability ½ Rs = 0.074 only, so the α = 0 image
    // is a noisy Bernoulli mean, resolved to ~2 %)
    EXPECT_NEAR(r.mean, expected, 4 * r.se + 1e-5 * 0.5 * fresnel_reference(std::cos(theta_b), n).Rs)
        << "camera polariser at " << alpha << " degrees, se " << r.se;
  }
}

INSTANTIATE_TEST_SUITE_P(N, WavelengthCount, ::testing::Values(4, 8, 16), ::testing::PrintToStringParamName());

}  // namespace
}  // namespace stokes

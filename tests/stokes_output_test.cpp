// Stokes images (--stokes): every pixel a physical Stokes vector, a quarter-wave plate
// making circular light of the documented handedness, the angle of polarisation turning
// with the scene and its degree staying put, and the polarisation views.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "film/polarisation_views.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;
constexpr double kPi = 3.14159265358979323846;

Material sheet(MaterialType type, double deg) {
  Material m;
  m.type = type;
  const double a = deg * kPi / 180.0;
  m.axis = glm::vec3((float)std::cos(a), (float)std::sin(a), 0.0f);
  return m;
}


// Mean Y of S0..S3 over the image.
std::array<double, 4> mean_stokes(const Scene& s, RenderSettings rs, int passes, std::vector<float>* per_pixel = nullptr) {
  rs.stokes = true;
  Renderer pt(test_device(), s, rs);
  for (int p = 0; p < passes; ++p) pt.render_pass();
  const std::vector<float> xyz = pt.stokes_xyz();
  if (per_pixel) *per_pixel = xyz;
  std::array<double, 4> m{0, 0, 0, 0};
  const size_t npix = (size_t)rs.width * rs.height;
  for (size_t p = 0; p < npix; ++p)
    for (int c = 0; c < 4; ++c) m[c] += xyz[p * 12 + c * 3 + 1] / npix;
  return m;
}

RenderSettings tiny() {
  RenderSettings rs;
  rs.width = rs.height = 10;
  rs.max_depth = 8;
  return rs;
}

TEST(StokesOutput, HorizontalPolariserGivesS1EqualS0) {
  auto m = mean_stokes(sheets_scene({sheet(MaterialType::kPolarizer, 0)}), tiny(), 2);
  EXPECT_NEAR(m[0], 0.5, 2e-3);  // the wavelength estimator of Y: a few 1e-4
  EXPECT_NEAR(m[1] / m[0], 1.0, 1e-5);
  EXPECT_NEAR(m[2] / m[0], 0.0, 1e-5);
  EXPECT_NEAR(m[3] / m[0], 0.0, 1e-5);
  auto d = mean_stokes(sheets_scene({sheet(MaterialType::kPolarizer, 45)}), tiny(), 2);
  EXPECT_NEAR(d[2] / d[0], 1.0, 1e-5);  // +45°: S2 > 0 (convention 2)
}

TEST(StokesOutput, QuarterWavePlateAt45TurnsHorizontalIntoCircularOfTheDocumentedHandedness) {
  // kernels/mueller.h: the retarder's y amplitude lags by δ; a quarter-wave plate with its
  // fast axis at +45° turns horizontal light into S3 = −S0 (clockwise as seen toward the
  // source, right-handed in the Born & Wolf naming; S3 > 0 is "left")
  Material qwp = sheet(MaterialType::kRetarder, 45);
  qwp.retardance_rad = kPi / 2;
  auto m = mean_stokes(sheets_scene({qwp, sheet(MaterialType::kPolarizer, 0)}), tiny(), 2);
  EXPECT_NEAR(m[3] / m[0], -1.0, 1e-4);
  EXPECT_NEAR(m[1] / m[0], 0.0, 1e-4);
  Material qwp_minus = sheet(MaterialType::kRetarder, -45);
  qwp_minus.retardance_rad = kPi / 2;
  auto p = mean_stokes(sheets_scene({qwp_minus, sheet(MaterialType::kPolarizer, 0)}), tiny(), 2);
  EXPECT_NEAR(p[3] / p[0], 1.0, 1e-4);
}

// A tilted glass plate reflecting an emitter (partial polarisation by Fresnel reflection),
// optionally rotated as a whole about the camera's axis by `roll`.
Scene glass_scene(double roll_deg) {
  Scene s;
  Material glass;
  glass.type = MaterialType::kDielectric;
  glass.ior = 1.5;
  add_box(s, {-50, -1, -50}, {50, 0, 50}, add_material(s, glass));
  add_quad(s, {-60, 30, -60}, {60, 30, -60}, {60, 30, 60}, {-60, 30, 60}, add_material(s, emitter(Spectrum::constant(1.0), true)));
  const glm::vec3 eye(0.0f, 2.0f, 3.0f);
  s.camera = look_at(eye, {0, 0, 0}, 0.05f);
  // rotate every vertex and the camera about the view axis through the eye
  const glm::vec3 axis = s.camera.forward;
  const float a = (float)(roll_deg * kPi / 180.0);
  auto rot = [&](glm::vec3 v) {
    return v * std::cos(a) + glm::cross(axis, v) * std::sin(a) + axis * glm::dot(axis, v) * (1 - std::cos(a));
  };
  for (auto& p : s.positions) p = eye + rot(p - eye);
  for (auto& n : s.normals) n = rot(n);
  s.camera.up = rot(s.camera.up);
  s.camera.right = rot(s.camera.right);
  return s;
}

TEST(StokesOutput, RotatingTheSceneAboutTheViewAxisTurnsTheAngleAndKeepsTheDegree) {
  RenderSettings rs = tiny();
  rs.max_depth = 1;
  auto ref = mean_stokes(glass_scene(0.0), rs, 2);
  const PolarisationView v0 = polarisation_view((float)ref[0], (float)ref[1], (float)ref[2], (float)ref[3]);
  ASSERT_GT(v0.dop, 0.1) << "the reflection must be clearly polarised for the test to mean anything";
  for (double roll : {30.0, 75.0, 160.0}) {  // (never 0: that would be the reference itself)
    // the image rotates with the scene: camera right/up rotate too, so the Stokes frame
    // of the image turns with it and nothing changes in the image's own frame...
    auto same = mean_stokes(glass_scene(roll), rs, 2);
    const PolarisationView v = polarisation_view((float)same[0], (float)same[1], (float)same[2], (float)same[3]);
    EXPECT_NEAR(v.dop, v0.dop, 2e-3) << roll;
    EXPECT_NEAR(v.aolp, v0.aolp, 2e-3) << roll;
  }
  // ...while rotating the scene under a fixed camera turns the angle by the roll: a
  // rotation by +roll about the camera's forward axis is clockwise as the viewer sees the
  // image, so the angle (counter-clockwise from the image's horizontal) changes by −roll
  for (double roll : {30.0, 75.0}) {
    Scene s = glass_scene(roll);
    Scene fixed = glass_scene(0.0);
    s.camera = fixed.camera;
    // the camera's eye and forward are on the roll axis: unchanged; only up/right differ
    auto m = mean_stokes(s, rs, 2);
    const PolarisationView v = polarisation_view((float)m[0], (float)m[1], (float)m[2], (float)m[3]);
    EXPECT_NEAR(v.dop, v0.dop, 2e-3) << roll;
    double turned = v0.aolp - v.aolp;
    while (turned < 0) turned += kPi;
    EXPECT_NEAR(turned, roll * kPi / 180.0, 3e-3) << roll;
  }
}

TEST(StokesOutput, EveryPixelIsAPhysicalStokesVector) {
  // metals-like: rough gold and a glass block under an area light, seen through a
  // rotated retarder camera filter
  Scene s;
  Material gold;
  gold.type = MaterialType::kConductor;
  gold.eta = Spectrum::constant(0.18);
  gold.k = Spectrum::constant(3.43);
  gold.roughness = 0.2;
  add_sphere(s, {-0.6f, 0, 0}, 0.5f, 16, 8, add_material(s, gold));
  Material glass;
  glass.type = MaterialType::kDielectric;
  glass.ior = 1.5;
  glass.roughness = 0.1;
  add_box(s, {0.2f, -0.5f, -0.5f}, {1.0f, 0.5f, 0.5f}, add_material(s, glass));
  add_quad(s, {-5, -0.5f, 5}, {5, -0.5f, 5}, {5, -0.5f, -5}, {-5, -0.5f, -5}, add_material(s, diffuse(0.5)));
  add_quad(s, {-1, 3, -1}, {1, 3, -1}, {1, 3, 1}, {-1, 3, 1}, add_material(s, emitter(Spectrum::constant(5.0))));
  s.environment = Spectrum::constant(0.1);
  s.camera = look_at({0, 0.8f, 3}, {0, 0, 0}, 0.7f);
  CameraFilter f;
  f.type = MaterialType::kRetarder;
  f.retardance_rad = 1.0;
  f.angle_rad = 0.3;
  s.camera.filters = {f};
  RenderSettings rs;
  rs.width = 24;
  rs.height = 16;
  rs.max_depth = 6;
  std::vector<float> xyz;
  mean_stokes(s, rs, 4, &xyz);
  int polarised = 0;
  for (size_t p = 0; p < (size_t)rs.width * rs.height; ++p)
    for (int c = 0; c < 3; ++c) {  // X, Y and Z of each component
      const double s0 = xyz[p * 12 + c], s1 = xyz[p * 12 + 3 + c], s2 = xyz[p * 12 + 6 + c], s3 = xyz[p * 12 + 9 + c];
      // each sample's contribution is a physical Stokes vector, so sums are too (float rounding aside)
      ASSERT_GE(s0 * (1 + 1e-5) + 1e-7, std::sqrt(s1 * s1 + s2 * s2 + s3 * s3)) << "pixel " << p << " XYZ " << c;
      polarised += c == 1 && std::sqrt(s1 * s1 + s2 * s2 + s3 * s3) > 0.05 * s0;
    }
  EXPECT_GT(polarised, 10);
}

// Recording S0..S3 must not change S0. With the polarised state off every path stays
// plain (Fresnel unpolarised), and with the same seed each path draws the same numbers, so the S0 image with
// Stokes output is the intensity image without it up to float rounding, pixel by pixel:
// this sees every way the four-component layout could misplace a plain path's light
// (emission at hits, next-event estimation at diffuse, rough conductor and rough
// dielectric vertices, multiple bounces in a closed box).
TEST(StokesOutput, S0WithStokesOutputIsTheIntensityImageWithoutIt) {
  Scene s;
  add_box(s, {-1, -1, -1}, {1, 1, 1}, add_material(s, diffuse(0.6)));  // seen from inside
  std::reverse(s.triangles.begin(), s.triangles.end());
  add_quad(s, {-0.3f, 0.99f, -0.3f}, {0.3f, 0.99f, -0.3f}, {0.3f, 0.99f, 0.3f}, {-0.3f, 0.99f, 0.3f},
           add_material(s, emitter(Spectrum::constant(5.0), true)));
  Material metal;
  metal.type = MaterialType::kConductor;
  metal.eta = Spectrum::constant(0.2);
  metal.k = Spectrum::constant(3.0);
  metal.roughness = 0.3;
  add_sphere(s, {-0.4f, -0.6f, 0.0f}, 0.3f, 16, 8, add_material(s, metal));
  Material glass;
  glass.type = MaterialType::kDielectric;
  glass.ior = 1.5;
  glass.roughness = 0.2;
  add_sphere(s, {0.4f, -0.6f, 0.0f}, 0.3f, 16, 8, add_material(s, glass));
  s.camera = look_at({0, 0, 0.95f}, {0, -0.3f, 0}, 1.2f);
  RenderSettings rs;
  rs.width = 24;
  rs.height = 20;
  rs.max_depth = 6;
  rs.seed = 3;
  rs.polarisation = false;
  RenderSettings rs4 = rs;
  rs4.stokes = true;
  Renderer plain(test_device(), s, rs), stokes(test_device(), s, rs4);
  for (int p = 0; p < 3; ++p) {
    plain.render_pass();
    stokes.render_pass();
  }
  ASSERT_FALSE(stokes.polarised());  // every path stays plain
  ASSERT_EQ(stokes.rows(), 4);
  const FilmImage a = plain.film(), b = stokes.film();
  double total = 0.0;
  for (size_t i = 0; i < a.xyz.size(); ++i) {
    total += a.xyz[i];
    ASSERT_NEAR(b.xyz[i], a.xyz[i], 1e-5 * std::max(1.0f, std::fabs(a.xyz[i]))) << "XYZ value " << i;
  }
  for (size_t i = 0; i < a.s0.size(); ++i)
    ASSERT_NEAR(b.s0[i], a.s0[i], 1e-5 * std::max(1.0f, std::fabs(a.s0[i]))) << "band value " << i;
  EXPECT_GT(total, 0.0);
  // and S1..S3 of unpolarised light are zero
  const std::vector<float> xyz = stokes.stokes_xyz();
  for (size_t p = 0; p < (size_t)rs.width * rs.height; ++p)
    for (int c = 1; c < 4; ++c) ASSERT_EQ(xyz[p * 12 + c * 3 + 1], 0.0f) << "pixel " << p << " S" << c;
}

TEST(PolarisationViews, DegreeAngleAndCircularPart) {
  const PolarisationView h = polarisation_view(1, 1, 0, 0);
  EXPECT_FLOAT_EQ(h.dop, 1);
  EXPECT_FLOAT_EQ(h.aolp, 0);
  const PolarisationView d = polarisation_view(2, 0, 1, 0);
  EXPECT_FLOAT_EQ(d.dop, 0.5f);
  EXPECT_NEAR(d.aolp, kPi / 4, 1e-6);
  const PolarisationView c = polarisation_view(1, 0, 0, -0.5f);
  EXPECT_FLOAT_EQ(c.circular, -0.5f);
  EXPECT_FLOAT_EQ(c.dolp, 0);
  const PolarisationView none = polarisation_view(0, 0, 0, 0);
  EXPECT_EQ(none.dop, 0);
}

}  // namespace
}  // namespace stokes

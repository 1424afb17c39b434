// Light selection in proportion to power (render/scene_tables.h) and next-event estimation
// with lights of very different power. The power of each light, per nm, integrated over
// the spectrum table's range [300, 830] nm:
//   Lambertian emitter of radiance L and area A   π A L        (both faces: 2 π A L)
//   isotropic point light of intensity I          4 π I
//   directional light of irradiance E             π R² E       through the scene's bounding disc
//   environment of radiance L                     4 π R² · π L flowing into the bounding sphere
// (R = half the diagonal of the scene's bounding box, the engine's bounding sphere). Every
// emissive triangle is a light of its own, so a quad's power splits between its two
// triangles by area.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "render/scene_tables.h"
#include "support/optics_reference.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;
constexpr double kRange = SPECTRUM_LAMBDA_MAX - SPECTRUM_LAMBDA_MIN;  // nm

// A square emitter of side a centred at (x, y, z), facing −y (down).
void add_ceiling_light(Scene& s, double x, double y, double z, double a, const Material& m) {
  const float h = (float)a / 2, X = (float)x, Y = (float)y, Z = (float)z;
  add_quad(s, {X - h, Y, Z - h}, {X + h, Y, Z - h}, {X + h, Y, Z + h}, {X - h, Y, Z + h}, add_material(s, m));
}

TEST(LightPower, SelectionProbabilitiesAreProportionalToPower) {
  Scene s;
  // a small bright panel, a large dim two-sided panel with a ramp spectrum (0 → 0.1 over
  // the range: ∫ = 530 nm · 0.05, exact in the table's piecewise-linear form), a point
  // light, a directional light and a dim environment
  add_ceiling_light(s, -0.5, 1.0, 0.0, 0.1, emitter(Spectrum::constant(80.0)));
  const Spectrum ramp = Spectrum::tabulated({SPECTRUM_LAMBDA_MIN, SPECTRUM_LAMBDA_MAX}, {0.0, 0.1});
  add_ceiling_light(s, 0.5, 2.0, 0.5, 1.2, emitter(ramp, true));
  add_quad(s, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}, {-2, 0, -2}, add_material(s, diffuse(0.5)));  // not a light
  PunctualLight point;
  point.type = LightType::kPoint;
  point.position = {0.0f, 1.5f, 0.0f};
  point.emission = Spectrum::constant(0.3);
  PunctualLight sun;
  sun.type = LightType::kDirectional;
  sun.direction = glm::normalize(glm::vec3(0.3f, -1.0f, 0.1f));
  sun.emission = Spectrum::constant(0.02);
  s.lights = {point, sun};
  s.environment = Spectrum::constant(1e-5);

  const Bounds3 b = s.bounds();
  const double R = 0.5 * glm::length(glm::dvec3(b.hi - b.lo));
  const double power_small = kRefPi * 0.01 * 80.0 * kRange;
  const double power_large = 2 * kRefPi * 1.44 * 0.05 * kRange;
  const double power_point = 4 * kRefPi * 0.3 * kRange;
  const double power_sun = kRefPi * R * R * 0.02 * kRange;
  const double power_env = 4 * kRefPi * R * R * kRefPi * 1e-5 * kRange;
  const double total = power_small + power_large + power_point + power_sun + power_env;

  const SceneTables t = build_scene_tables(s);
  ASSERT_EQ(t.lights.size(), 2u + 2u + 2u + 1u);  // two triangles per panel, point, sun, environment
  EXPECT_NEAR(t.total_power, total, 1e-5 * total);
  // each light's expected power, whatever order the table keeps them in: the triangles by
  // their primitive (0, 1: the small panel; 2, 3: the large one; the halves have equal
  // areas), the others by type
  double cdf = 0, sum = 0;
  int seen[5] = {0, 0, 0, 0, 0};
  for (size_t i = 0; i < t.lights.size(); ++i) {
    const DeviceLight& L = t.lights[i];
    double power = -1;
    if (L.type == LIGHT_TRIANGLE && (L.prim == 0 || L.prim == 1)) power = power_small / 2, ++seen[0];
    if (L.type == LIGHT_TRIANGLE && (L.prim == 2 || L.prim == 3)) power = power_large / 2, ++seen[1];
    if (L.type == LIGHT_POINT) power = power_point, ++seen[2];
    if (L.type == LIGHT_DIRECTIONAL) power = power_sun, ++seen[3];
    if (L.type == LIGHT_ENVIRONMENT) power = power_env, ++seen[4];
    ASSERT_GE(power, 0.0) << "light " << i << " of type " << L.type << ", primitive " << L.prim;
    EXPECT_NEAR(L.pmf, power / total, 1e-5 * power / total) << "light " << i << " of type " << L.type;
    EXPECT_NEAR(L.cdf, cdf, 1e-6) << "light " << i;  // Σ pmf of the lights before it
    cdf += power / total;
    sum += L.pmf;
  }
  EXPECT_EQ(seen[0], 2);
  EXPECT_EQ(seen[1], 2);
  for (int k = 2; k < 5; ++k) EXPECT_EQ(seen[k], 1);
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // the powers span three orders of magnitude: a uniform choice would fail by far
  EXPECT_GT(power_point / power_env, 500.0);
}

// A diffuse plane (y = 0, ρ = 0.7) under a small bright panel, a large dim panel and a
// point light, far enough apart that each dominates the plane somewhere, with powers
// 4.7 : 0.63 : 0.38 W per nm (pmf 0.82 : 0.11 : 0.066). At max_depth 1 the plane's
// radiance is ρ/π times the sum of the three irradiances,
//   panel: E = π L F (F the form factor, rect_form_factor),  point: E = I cos θ / d²
// (the point light is below both panels, and no shadow of one panel by the other falls
// in view).
// Each light is reached by next-event estimation (chosen ∝ power) and, for the panels, by
// the BSDF-sampled ray at depth 1, MIS-weighted with the same pmf: a pmf that differed
// between the two would bias the sum. Checked over the pixels where each light dominates:
// the sum of the pixel means against the sum of the expected pixels (each the analytic
// radiance averaged over the pixel on an 8 × 8 grid), within 4 standard errors (from each
// pixel's passes) plus 1e-4 for the quadrature. The camera looks down on the panels' black
// backs; pixels that see a panel are left out.
TEST(LightPower, PlaneUnderLightsOfVeryDifferentPowerMatchesTheirIrradiances) {
  const double rho = 0.7;
  struct Panel {
    double x, y, z, a, L;
  };
  const Panel panels[] = {{-1.5, 0.5, 0.0, 0.1, 150.0}, {1.2, 1.0, 0.0, 1.0, 0.2}};
  const glm::dvec3 point_pos(0.3, 0.4, 1.5);
  const double I = 0.03;
  Scene s;
  add_quad(s, {-100, 0, 100}, {100, 0, 100}, {100, 0, -100}, {-100, 0, -100}, add_material(s, diffuse(rho)));
  for (const Panel& p : panels) add_ceiling_light(s, p.x, p.y, p.z, p.a, emitter(Spectrum::constant(p.L)));
  PunctualLight point;
  point.type = LightType::kPoint;
  point.position = glm::vec3(point_pos);
  point.emission = Spectrum::constant(I);
  s.lights.push_back(point);
  s.camera = look_at({0.0f, 4.0f, 4.0f}, {0.0f, 0.0f, 0.3f}, 1.0f);

  const int w = 32, h = 32;
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.max_depth = 1;
  rs.seed = 4;
  const PassStats st = render_passes(s, rs, 64);

  // expected radiance per pixel and light; pixels that see a panel are marked (−1)
  std::vector<std::array<double, 3>> part(w * h);
  for (int py = 0; py < h; ++py)
    for (int px = 0; px < w; ++px) {
      std::array<double, 3> e{0, 0, 0};
      for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
          const glm::dvec3 o(s.camera.position), d = pixel_ray(s.camera, w, h, px + (i + 0.5) / 8, py + (j + 0.5) / 8);
          for (const Panel& p : panels) {
            const glm::dvec3 q = o + (p.y - o.y) / d.y * d;
            if (std::abs(q.x - p.x) <= p.a / 2 + 1e-3 && std::abs(q.z - p.z) <= p.a / 2 + 1e-3) e[0] = -1e30;
          }
          ASSERT_LT(d.y, 0.0);
          const glm::dvec3 q = o + (-o.y / d.y) * d;
          for (int k = 0; k < 2; ++k) {
            const Panel& p = panels[k];
            const double F = rect_form_factor(p.x - p.a / 2 - q.x, p.x + p.a / 2 - q.x, p.z - p.a / 2 - q.z,
                                              p.z + p.a / 2 - q.z, p.y);
            e[k] += rho / kRefPi * kRefPi * p.L * F / 64;
          }
          const glm::dvec3 to = point_pos - q;
          const double d2 = glm::dot(to, to);
          e[2] += rho / kRefPi * I * (to.y / std::sqrt(d2)) / d2 / 64;
        }
      part[py * w + px] = e;
    }
  const char* names[3] = {"small bright panel", "large dim panel", "point light"};
  for (int k = 0; k < 3; ++k) {
    double got = 0, expected = 0, own = 0, var = 0;
    int n = 0;
    for (int p = 0; p < w * h; ++p) {
      const std::array<double, 3>& e = part[p];
      if (e[0] < 0 || !(e[k] > e[(k + 1) % 3] && e[k] > e[(k + 2) % 3])) continue;
      ++n;
      got += st.xyz_mean[p * 3 + 1];
      var += st.xyz_se[p * 3 + 1] * st.xyz_se[p * 3 + 1];
      expected += e[0] + e[1] + e[2];
      own += e[k];
    }
    const double se = std::sqrt(var);
    ASSERT_GT(n, 100) << names[k] << " should dominate a part of the image";
    EXPECT_NEAR(got, expected, 4 * se + 1e-4 * expected) << names[k] << ": " << n << " pixels, se " << se;
    // the light's own share is resolved many times over (the point light, chosen 1 time
    // in 15, to ~7 %)
    EXPECT_GT(own, 10 * se) << names[k];
  }
}

}  // namespace
}  // namespace stokes

// A closed room whose six walls are all Lambertian with reflectance ρ and all emit the
// same radiance Le (a diffuse material may carry emission: scene.h), seen from inside.
// Every wall point sees walls in its whole hemisphere, so the rendering equation
// L = Le + ρ L is solved by the Neumann series, and a path of at most D scattering events
// (RenderSettings::max_depth = D) sees exactly its first D + 1 terms, whatever the room's
// shape:
//   L_D = Le Σ_{k=0..D} ρ^k = Le (1 − ρ^{D+1}) / (1 − ρ).
// Depths past 3 run through Russian roulette (shade.cl starts it at depth 3), and every
// vertex does next-event estimation of the 12 emitting triangles weighted by MIS against
// the BSDF-sampled hit of the same walls, so this checks that both stay unbiased at every
// bounce. Monte Carlo results are compared within 4 standard errors from the scatter of
// the pixels (all pixels share one expected value).
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;

// A box whose quads face inwards (front faces towards the inside: the walls emit into it).
Scene emitting_room(double rho, double Le) {
  Scene s;
  Material wall = diffuse(rho);
  wall.emission = Spectrum::constant(Le);
  wall.emissive = true;
  add_box(s, {-1.0f, -0.7f, -0.5f}, {1.0f, 0.8f, 1.1f}, add_material(s, wall));
  for (Triangle& t : s.triangles) std::swap(t.v[1], t.v[2]);
  for (glm::vec3& n : s.normals) n = -n;
  s.camera = look_at({0.1f, 0.05f, 0.2f}, {0.6f, -0.3f, -0.5f}, 1.2f);  // off-centre, corners in view
  return s;
}

double neumann_sum(double rho, double Le, uint32_t D) {
  return Le * (1.0 - std::pow(rho, D + 1.0)) / (1.0 - rho);
}

void expect_truncated_series(double rho, const std::vector<uint32_t>& depths, int passes) {
  const double Le = 1.0;
  for (uint32_t D : depths) {
    RenderSettings rs;
    rs.width = rs.height = 32;
    rs.max_depth = D;
    rs.seed = 3;
    PassStats st = render_passes(emitting_room(rho, Le), rs, passes);
    std::vector<double> y;
    for (int p = 0; p < rs.width * rs.height; ++p) y.push_back(st.xyz_mean[p * 3 + 1]);
    const RegionEstimate r = region_estimate(y);
    const double expected = neumann_sum(rho, Le, D);
    EXPECT_NEAR(r.mean, expected, 4 * r.se + 1e-6) << "rho " << rho << ", max_depth " << D << ", se " << r.se;
    // (D = 0: the walls' own emission; the only noise is the wavelength estimator of Y)
    if (D == 0) continue;
    // the estimate resolves the last bounce it may add (Le ρ^D): a depth off by one
    // (one scattering event too few, or an extra one) would fail
    if (D <= 6) EXPECT_GT(Le * std::pow(rho, D), 4 * r.se) << "rho " << rho << ", max_depth " << D;
    // ... and at ρ = 0.8, D = 10 the depth limit visibly cuts the series where roulette
    // alone would carry paths on: the untruncated Le / (1 − ρ) = 5 is 0.43 above L_10
    if (rho == 0.8 && D == 10)
      EXPECT_GT(Le / (1.0 - rho) - r.mean, 8 * r.se) << "the render does not tell L_10 from the infinite series";
  }
}

TEST(EmittingRoom, HalfReflectanceWallsSeeTheTruncatedNeumannSeries) {
  expect_truncated_series(0.5, {0, 1, 2, 3, 6, 10}, 48);
}

TEST(EmittingRoom, EightyPercentReflectanceWallsSeeTheTruncatedNeumannSeries) {
  expect_truncated_series(0.8, {1, 2, 3, 6, 10}, 32);
}

}  // namespace
}  // namespace stokes

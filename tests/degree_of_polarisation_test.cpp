// The degree of linear polarisation of unpolarised light reflected by a smooth surface,
// rendered as Stokes images (RenderSettings::stokes), against Fresnel's equations in double
// precision: a uniform unpolarised emitter seen in a smooth dielectric or conductor plane
// at angle of incidence θ gives, in the s/p frame of the plane of incidence,
//   S = Le (½(Rs + Rp), ½(Rs − Rp), 0, 0),   DoLP = (Rs − Rp) / (Rs + Rp),
// with Rs = |r_s|², Rp = |r_p|² (support/optics_reference.h). s is ⊥ the plane of
// incidence, horizontal in the image of a camera looking down at the plane, so S1 > 0
// there (S1 > 0: horizontal, the convention of tests/stokes_output_test.cpp). n and k are
// the same at every wavelength, so the ratio is the same in every lane and the Y of each
// Stokes component carries it exactly.
//
// The estimate: r_c = Σ_p S_c,p / Σ_p S0,p over the pixels p (S_c,p the pixel's Y of S_c),
// DoLP = hypot(r_1, r_2), against the same ratio of the expected pixels (stokes_ratio).
// The dielectric reflects a sample only with probability ½(Rs + Rp) (it refracts the
// others, which end dark at max_depth 1), so its pixels are noisy; the conductor reflects
// all of them, and only the jitter inside each pixel is left.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <vector>

#include "support/optics_reference.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;
using glm::dvec3;

// The top face (y = 0) of a slab of the material, seen from 3 units away at θ from its
// normal, and a two-sided unit emitter 10 units away across the mirror direction.
Scene mirror_scene(const Material& m, double theta) {
  Scene s;
  add_box(s, {-5, -1, -5}, {5, 0, 5}, add_material(s, m));
  const glm::vec3 eye(0.0f, (float)(3.0 * std::cos(theta)), (float)(3.0 * std::sin(theta)));
  const glm::vec3 mirror(0.0f, (float)std::cos(theta), (float)(-std::sin(theta)));
  const glm::vec3 c = mirror * 10.0f, r(1, 0, 0), u = glm::normalize(glm::cross(mirror, r));
  add_quad(s, c - 5.0f * r - 5.0f * u, c - 5.0f * r + 5.0f * u, c + 5.0f * r + 5.0f * u, c + 5.0f * r - 5.0f * u,
           add_material(s, emitter(Spectrum::constant(1.0), true)));
  s.camera = look_at(eye, {0, 0, 0}, 0.01f);
  return s;
}

// Y of S0, S1, S2 of every pixel (rendered: the average over the passes; expected: over
// 4 × 4 sub-pixel rays, each with its own θ and its own angle ψ between the s direction
// (⊥ the plane of incidence) and the image's horizontal made ⊥ the ray, the sensor's
// frame: S1 = ½(Rs − Rp) cos 2ψ, S2 = ½(Rs − Rp) sin 2ψ).
using PixelStokes = std::vector<std::array<double, 3>>;

PixelStokes rendered_stokes(const Scene& s, int size, int passes) {
  RenderSettings rs;
  rs.width = rs.height = size;
  rs.max_depth = 1;
  rs.seed = 2;
  rs.stokes = true;
  Renderer pt(test_device(), s, rs);
  for (int p = 0; p < passes; ++p) pt.render_pass();
  const std::vector<float> xyz = pt.stokes_xyz();  // per pixel S0..S3, X Y Z of each
  PixelStokes out(size * size);
  for (int p = 0; p < size * size; ++p)
    for (int c = 0; c < 3; ++c) out[p][c] = xyz[p * 12 + c * 3 + 1];
  return out;
}

PixelStokes expected_stokes(const Scene& s, int size, std::complex<double> eta) {
  PixelStokes out(size * size);
  const dvec3 normal(0, 1, 0), right(s.camera.right);
  for (int py = 0; py < size; ++py)
    for (int px = 0; px < size; ++px)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
          const dvec3 d = pixel_ray(s.camera, size, size, px + (i + 0.5) / 4, py + (j + 0.5) / 4);
          const FresnelRsRp f = fresnel_reference(-d.y, eta);
          const dvec3 sv = glm::normalize(glm::cross(d, normal));
          // counter-clockwise as the viewer sees the image: from x towards y ≈ the camera's up
          const dvec3 x = glm::normalize(right - glm::dot(right, d) * d), y = glm::cross(x, d);
          const double psi = std::atan2(glm::dot(sv, y), glm::dot(sv, x));
          std::array<double, 3>& o = out[py * size + px];
          o[0] += 0.5 * (f.Rs + f.Rp) / 16;
          o[1] += 0.5 * (f.Rs - f.Rp) * std::cos(2 * psi) / 16;
          o[2] += 0.5 * (f.Rs - f.Rp) * std::sin(2 * psi) / 16;
        }
  return out;
}

// r_c = Σ_p S_c,p / Σ_p S0,p over the rendered pixels, and what it should be with the
// same weights: Σ_p S0,p ρ_c,p / Σ_p S0,p, ρ_c,p = the pixel's expected S_c / S0 (exact:
// each pixel's expected S_c is ρ_c,p times its expected S0). Standard error from the
// residuals S_c,p − ρ_c,p S0,p, which have expectation 0 in every pixel.
struct Ratio {
  double got = 0, want = 0, se = 0;
};
Ratio stokes_ratio(const PixelStokes& got, const PixelStokes& want, int c) {
  double s0 = 0, sc = 0, sw = 0, e2 = 0;
  for (size_t p = 0; p < got.size(); ++p) {
    const double rho = want[p][c] / want[p][0];
    s0 += got[p][0];
    sc += got[p][c];
    sw += got[p][0] * rho;
    const double e = got[p][c] - rho * got[p][0];
    e2 += e * e;
  }
  return {sc / s0, sw / s0, std::sqrt(e2) / s0};
}

void expect_dolp(const Material& m, std::complex<double> eta, double theta_deg, int passes) {
  const double theta = theta_deg * kRefPi / 180;
  const Scene s = mirror_scene(m, theta);
  const int size = 16;
  const PixelStokes got = rendered_stokes(s, size, passes), want = expected_stokes(s, size, eta);
  const Ratio r1 = stokes_ratio(got, want, 1), r2 = stokes_ratio(got, want, 2);
  const double dolp = std::hypot(r1.got, r2.got), dolp_want = std::hypot(r1.want, r2.want);
  const double se = std::hypot(r1.se, r2.se);
  const double centre = fresnel_reference(std::cos(theta), eta).dolp();  // at the image centre
  double e0 = 0, e1 = 0, e2 = 0;
  for (const auto& w : want) e0 += w[0], e1 += w[1], e2 += w[2];
  // float rounding of the Fresnel amplitudes and Mueller products: 1e-5
  EXPECT_NEAR(dolp, dolp_want, 4 * se + 1e-5) << "theta " << theta_deg << ", se " << se;
  EXPECT_NEAR(r1.got, r1.want, 4 * r1.se + 1e-5) << "theta " << theta_deg << ": S1 / S0, se " << r1.se;
  EXPECT_GT(r1.got, 0.0) << "theta " << theta_deg << ": s (horizontal) should dominate";
  // the field is narrow (0.01 rad): the expected image's DoLP is that of its centre to 1e-4
  EXPECT_NEAR(std::hypot(e1, e2) / e0, centre, 1e-4) << "theta " << theta_deg;
}

TEST(DegreeOfPolarisation, SmoothGlassReflectionFollowsFresnel) {
  Material glass;
  glass.type = MaterialType::kDielectric;
  glass.ior = 1.5;
  for (double theta : {20.0, 45.0, std::atan(1.5) * 180 / kRefPi, 70.0, 82.0}) expect_dolp(glass, 1.5, theta, 32);
}

TEST(DegreeOfPolarisation, SmoothConductorReflectionFollowsFresnel) {
  Material gold;
  gold.type = MaterialType::kConductor;
  gold.eta = Spectrum::constant(0.43);
  gold.k = Spectrum::constant(2.45);
  for (double theta : {30.0, 60.0, 75.0, 85.0}) expect_dolp(gold, {0.43, 2.45}, theta, 4);
}

}  // namespace
}  // namespace stokes

// The plastic material (kernels/plastic.h) through the real kernels:
//  - its diffuse light leaves polarised in the plane of exitance, with Atkinson & Hancock's
//    degree of polarisation: a smooth plastic sphere with `specular` 0 under a uniform
//    unpolarised environment, rendered as Stokes images, at rings of zenith angle θ;
//  - the smooth coating alone (reflectance 0) reflects the dielectric's (Rs + Rp) / 2 with
//    DoLP (Rs − Rp) / (Rs + Rp), polarised ⊥ the plane of reflection: perpendicular to the
//    diffuse polarisation;
//  - the white furnace: a lossless base reflects all the light at every angle, wavelength
//    and roughness (in the plain and the polarised family), a lossy one less;
//  - its sampler against its pdf (chi-square) and its eval (pdf, weights), and the parser.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>
#include <vector>

#include "common/error.h"
#include "device/program.h"
#include "render/plastic_tables.h"
#include "render/scene_tables.h"
#include "scene/gltf_loader.h"
#include "support/chi_square.h"
#include "support/device_fixture.h"
#include "support/optics_reference.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;
using glm::dvec3;

constexpr double kIor = 1.5;

Material plastic(double reflectance, double roughness, double specular) {
  Material m;
  m.type = MaterialType::kPlastic;
  m.reflectance = Spectrum::constant(reflectance);
  m.ior = kIor;
  m.roughness = roughness;
  m.specular = specular;
  return m;
}

// A UV sphere (add_sphere's vertices) with smooth normals: the vertex normals are the unit
// vertex positions of the sphere around c of radius 1, so the interpolated normal at a hit
// point p on a facet is exactly (p − c) / |p − c|.
constexpr int kNu = 128, kNv = 64;
void add_smooth_sphere(Scene& s, glm::vec3 c, uint32_t material) {
  auto dir = [&](int i, int j) {
    const double th = kRefPi * j / kNv, ph = 2.0 * kRefPi * i / kNu;
    return glm::vec3((float)(std::sin(th) * std::cos(ph)), (float)std::cos(th), (float)(-std::sin(th) * std::sin(ph)));
  };
  for (int j = 0; j < kNv; ++j)
    for (int i = 0; i < kNu; ++i) {
      const uint32_t base = (uint32_t)s.positions.size();
      for (const glm::vec3& d : {dir(i, j), dir(i, j + 1), dir(i + 1, j + 1), dir(i + 1, j)}) {
        s.positions.push_back(c + d);
        s.normals.push_back(d);
        s.texcoords.push_back(glm::vec2(0.0f));
      }
      if (j != 0) s.triangles.push_back({{base, base + 1, base + 3}, material});
      if (j != kNv - 1) s.triangles.push_back({{base + 1, base + 2, base + 3}, material});
    }
}

// The ray o + t d against the unit sphere at c: the nearest t, or -1.
double sphere_hit(dvec3 o, dvec3 d, dvec3 c) {
  const dvec3 oc = o - c;
  const double b = glm::dot(oc, d), q = glm::dot(oc, oc) - 1.0, disc = b * b - q;
  if (disc <= 0.0) return -1.0;
  const double t = -b - std::sqrt(disc);
  return t > 0.0 ? t : -1.0;
}

// The shading normal the renderer sees along the ray (o, d) on add_smooth_sphere's mesh at
// the origin: the facet is the planar quad containing the sphere's own hit direction, the
// normal the radial direction of the ray's hit on that quad's plane. false: a miss.
bool mesh_normal(dvec3 o, dvec3 d, dvec3* n) {
  const double t = sphere_hit(o, d, dvec3(0.0));
  if (t < 0.0) return false;
  const dvec3 q = o + t * d;
  const double th = std::acos(std::clamp(q.y, -1.0, 1.0));
  double ph = std::atan2(-q.z, q.x);
  if (ph < 0.0) ph += 2.0 * kRefPi;
  const int j = std::min(kNv - 1, (int)(th / kRefPi * kNv)), i = std::min(kNu - 1, (int)(ph / (2.0 * kRefPi) * kNu));
  auto dir = [&](int ii, int jj) {
    const double a = kRefPi * jj / kNv, b = 2.0 * kRefPi * ii / kNu;
    return dvec3(std::sin(a) * std::cos(b), std::cos(a), -std::sin(a) * std::sin(b));
  };
  // three distinct corners of the (planar) quad: at the poles two of its four coincide
  const dvec3 a = dir(i, j), b = j == 0 ? dir(i + 1, j + 1) : dir(i + 1, j), c = dir(i, j + 1);
  const dvec3 pn = glm::cross(b - a, c - a);
  const double tp = glm::dot(a - o, pn) / glm::dot(d, pn);
  *n = glm::normalize(o + tp * d);
  return true;
}

// Atkinson & Hancock (2006), the degree of polarisation of diffuse reflection at zenith
// angle θ for index n (their eq. 14).
double atkinson_hancock(double theta, double n) {
  const double s2 = std::sin(theta) * std::sin(theta);
  return (n - 1 / n) * (n - 1 / n) * s2 /
         (2 + 2 * n * n - (n + 1 / n) * (n + 1 / n) * s2 + 4 * std::cos(theta) * std::sqrt(n * n - s2));
}

// ---- the sphere seen as Stokes images ---------------------------------------------------------
constexpr int kSize = 64;
const glm::vec3 kEye(0.0f, 0.0f, 4.0f);

Scene sphere_scene(const Material& m) {
  Scene s;
  add_smooth_sphere(s, glm::vec3(0.0f), add_material(s, m));
  s.environment = Spectrum::constant(1.0);
  s.camera = look_at(kEye, {0, 0, 0}, 0.55f);
  return s;
}

// Per pixel: Y of S0, S1, S2 (rendered, averaged over the passes).
using PixelStokes = std::vector<std::array<double, 3>>;
PixelStokes render_stokes(const Scene& s, int passes, uint32_t seed) {
  RenderSettings rs;
  rs.width = rs.height = kSize;
  rs.max_depth = 2;
  rs.seed = seed;
  rs.stokes = true;
  Renderer pt(test_device(), s, rs);
  for (int p = 0; p < passes; ++p) pt.render_pass();
  const std::vector<float> xyz = pt.stokes_xyz();
  PixelStokes out(kSize * kSize);
  for (int p = 0; p < kSize * kSize; ++p)
    for (int c = 0; c < 3; ++c) out[p][c] = xyz[p * 12 + c * 3 + 1];
  return out;
}

// The angle ψ from the sensor's frame x (the camera's right made ⊥ the ray) to a vector v
// ⊥ the ray, counter-clockwise as the viewer sees the image.
double frame_angle_of(const Camera& cam, dvec3 d, dvec3 v) {
  const dvec3 right(cam.right);
  const dvec3 x = glm::normalize(right - glm::dot(right, d) * d), y = glm::cross(x, d);
  return std::atan2(glm::dot(v, y), glm::dot(v, x));
}

// The expected Stokes of a pixel over 8 × 8 sub-pixel rays, each ray's (S0, S1, S2) =
// w(μ) (1, p(μ) cos 2ψ, p(μ) sin 2ψ) with ψ the angle of the s vector of its plane of
// exitance (⊥ the normal and the ray) in the sensor's frame; then every pixel's S1, S2 (the
// rendered ones too) turned into the s frame of its centre ray: S1' > 0 means polarised ⊥
// the plane of exitance (tangential on the sphere), S1' < 0 in it (radial). Pixels whose
// sub-pixel rays do not all hit the sphere are left out (`inside` false).
struct Expected {
  PixelStokes stokes;
  std::vector<double> theta;  // the centre ray's zenith angle
  std::vector<bool> inside;
};
template <class W, class P>
Expected expected_stokes(const Camera& cam, W weight, P polarisation) {
  Expected e;
  e.stokes.assign(kSize * kSize, {0, 0, 0});
  e.theta.assign(kSize * kSize, 0.0);
  e.inside.assign(kSize * kSize, true);
  const dvec3 o(kEye);
  constexpr int kSub = 8;
  for (int py = 0; py < kSize; ++py)
    for (int px = 0; px < kSize; ++px) {
      const int p = py * kSize + px;
      dvec3 n;
      const dvec3 dc = pixel_ray(cam, kSize, kSize, px + 0.5, py + 0.5);
      if (!mesh_normal(o, dc, &n)) {
        e.inside[p] = false;
        continue;
      }
      e.theta[p] = std::acos(std::clamp(-glm::dot(dc, n), -1.0, 1.0));
      const double psi_c = frame_angle_of(cam, dc, glm::normalize(glm::cross(-dc, n)));
      for (int j = 0; j < kSub && e.inside[p]; ++j)
        for (int i = 0; i < kSub; ++i) {
          const dvec3 d = pixel_ray(cam, kSize, kSize, px + (i + 0.5) / kSub, py + (j + 0.5) / kSub);
          if (!mesh_normal(o, d, &n)) {
            e.inside[p] = false;
            break;
          }
          const double mu = -glm::dot(d, n);
          const double psi = frame_angle_of(cam, d, glm::normalize(glm::cross(-d, n))) - psi_c;
          const double w = weight(mu) / (kSub * kSub), pol = polarisation(mu);
          e.stokes[p][0] += w;
          e.stokes[p][1] += w * pol * std::cos(2 * psi);
          e.stokes[p][2] += w * pol * std::sin(2 * psi);
        }
    }
  return e;
}

// S1, S2 of every pixel into the s frame of its centre ray (the angle the expected image
// computed from its geometry).
void to_centre_frame(const Camera& cam, PixelStokes& s, const Expected& e) {
  const dvec3 o(kEye);
  for (int py = 0; py < kSize; ++py)
    for (int px = 0; px < kSize; ++px) {
      const int p = py * kSize + px;
      if (!e.inside[p]) continue;
      dvec3 n;
      const dvec3 dc = pixel_ray(cam, kSize, kSize, px + 0.5, py + 0.5);
      mesh_normal(o, dc, &n);
      const double psi = frame_angle_of(cam, dc, glm::normalize(glm::cross(-dc, n)));
      const double c = std::cos(2 * psi), sn = std::sin(2 * psi);
      const double s1 = s[p][1], s2 = s[p][2];
      s[p][1] = c * s1 + sn * s2;  // convention 4 of kernels/mueller.h: the frame turned by ψ
      s[p][2] = -sn * s1 + c * s2;
    }
}

// r_c = Σ S_c / Σ S0 over the pixels of a ring, rendered and expected with the same
// weights, and the standard error from the residuals S_c,p − ρ_c,p S0,p (expectation 0 in
// every pixel), as in tests/degree_of_polarisation_test.cpp.
struct Ratio {
  double got = 0, want = 0, se = 0;
  int pixels = 0;
};
Ratio ring_ratio(const PixelStokes& got, const Expected& e, int c, double lo, double hi) {
  double s0 = 0, sc = 0, sw = 0, e2 = 0;
  int n = 0;
  for (size_t p = 0; p < got.size(); ++p) {
    if (!e.inside[p] || e.theta[p] < lo || e.theta[p] >= hi) continue;
    const double rho = e.stokes[p][c] / e.stokes[p][0];
    s0 += got[p][0];
    sc += got[p][c];
    sw += got[p][0] * rho;
    const double r = got[p][c] - rho * got[p][0];
    e2 += r * r;
    ++n;
  }
  return {sc / s0, sw / s0, std::sqrt(e2) / s0, n};
}

const double kRings[][2] = {{5, 20}, {20, 35}, {35, 50}, {50, 65}, {65, 80}};

TEST(Plastic, DiffuseDegreeOfPolarisationFollowsAtkinsonHancock) {
  const Scene s = sphere_scene(plastic(0.8, 0.0, 0.0));
  PixelStokes got = render_stokes(s, 16, 3);
  // the diffuse radiance leaving at μ is ∝ the coating's transmittance 1 − F(μ); its DoLP is
  // Atkinson & Hancock's, polarised in the plane of exitance (S1' < 0)
  const Expected e = expected_stokes(
      s.camera, [](double mu) { return 1.0 - fresnel_reference(mu, kIor).unpolarised(); },
      [](double mu) { return -atkinson_hancock(std::acos(mu), kIor); });
  to_centre_frame(s.camera, got, e);
  for (const auto& ring : kRings) {
    const double lo = ring[0] * kRefPi / 180, hi = ring[1] * kRefPi / 180;
    const Ratio r1 = ring_ratio(got, e, 1, lo, hi), r2 = ring_ratio(got, e, 2, lo, hi);
    ASSERT_GT(r1.pixels, 20) << "ring " << ring[0] << "-" << ring[1];
    const double dolp = std::hypot(r1.got, r2.got), want = std::hypot(r1.want, r2.want);
    const double se = std::hypot(r1.se, r2.se);
    std::cout << "  ring " << ring[0] << "-" << ring[1] << " deg: DoLP " << dolp << ", Atkinson-Hancock " << want
              << " (at the ring's middle " << atkinson_hancock(0.5 * (lo + hi), kIor) << "), se " << se << ", "
              << r1.pixels << " pixels\n";
    // float rounding of the Mueller products: 1e-5 (as tests/degree_of_polarisation_test.cpp)
    EXPECT_NEAR(dolp, want, 3 * se + 1e-5) << "ring " << ring[0] << "-" << ring[1];
    EXPECT_NEAR(r1.got, r1.want, 3 * r1.se + 1e-5) << "ring " << ring[0] << "-" << ring[1];
    EXPECT_NEAR(r2.got, r2.want, 3 * r2.se + 1e-5) << "ring " << ring[0] << "-" << ring[1];
    EXPECT_LT(r1.got, 0.0) << "ring " << ring[0] << "-" << ring[1] << ": the diffuse light should be polarised radially";
  }
}

TEST(Plastic, SmoothCoatingAloneReflectsTheDielectricsFresnelPolarisedPerpendicularly) {
  const Scene s = sphere_scene(plastic(0.0, 0.0, 1.0));
  PixelStokes got = render_stokes(s, 4, 5);
  const Expected e = expected_stokes(
      s.camera, [](double mu) { return fresnel_reference(mu, kIor).unpolarised(); },
      [](double mu) { return fresnel_reference(mu, kIor).dolp(); });
  to_centre_frame(s.camera, got, e);
  for (const auto& ring : kRings) {
    const double lo = ring[0] * kRefPi / 180, hi = ring[1] * kRefPi / 180;
    const Ratio r1 = ring_ratio(got, e, 1, lo, hi), r2 = ring_ratio(got, e, 2, lo, hi);
    const double dolp = std::hypot(r1.got, r2.got), want = std::hypot(r1.want, r2.want);
    const double se = std::hypot(r1.se, r2.se);
    EXPECT_NEAR(dolp, want, 3 * se + 1e-5) << "ring " << ring[0] << "-" << ring[1];
    EXPECT_NEAR(r1.got, r1.want, 3 * r1.se + 1e-5) << "ring " << ring[0] << "-" << ring[1];
    EXPECT_GT(r1.got, 0.0) << "ring " << ring[0] << "-" << ring[1] << ": the reflection should be polarised tangentially";
    // the reflectance itself: each pixel's Y over its expected (Rs + Rp) / 2 (Le = 1)
    std::vector<double> ratio;
    for (size_t p = 0; p < got.size(); ++p)
      if (e.inside[p] && e.theta[p] >= lo && e.theta[p] < hi) ratio.push_back(got[p][0] / e.stokes[p][0]);
    const RegionEstimate y = region_estimate(ratio);
    std::cout << "  ring " << ring[0] << "-" << ring[1] << " deg: DoLP " << dolp << " (Fresnel " << want
              << "), S0 / ((Rs + Rp) / 2) = " << y.mean << " +- " << y.se << "\n";
    EXPECT_NEAR(y.mean, 1.0, 3 * y.se) << "ring " << ring[0] << "-" << ring[1];
  }
}

// ---- the white furnace --------------------------------------------------------------------------
// Spheres of four roughnesses in a row under a uniform environment of radiance 1: a sphere
// is convex, so every direction above a point sees the environment and a pixel's expected
// radiance is the material's albedo at the pixel's angle.
constexpr double kFurnaceRoughness[] = {0.0, 0.05, 0.3, 1.0};
constexpr int kFurnaceW = 160, kFurnaceH = 40;

Scene furnace_scene(const Spectrum& reflectance, double specular) {
  Scene s;
  for (int i = 0; i < 4; ++i) {
    Material m = plastic(1.0, kFurnaceRoughness[i], specular);
    m.reflectance = reflectance;
    add_smooth_sphere(s, glm::vec3(-3.3f + 2.2f * i, 0.0f, 0.0f), add_material(s, m));
  }
  s.environment = Spectrum::constant(1.0);
  s.camera = look_at({0.0f, 0.0f, 12.0f}, {0, 0, 0}, 0.2f);
  return s;
}

// For each sphere and ring of θ: the pixels (their index), from the centre rays.
std::vector<std::vector<int>> furnace_rings(const Camera& cam, int sphere) {
  std::vector<std::vector<int>> rings(std::size(kRings));
  const dvec3 o(cam.position), c(-3.3 + 2.2 * sphere, 0, 0);
  for (int py = 0; py < kFurnaceH; ++py)
    for (int px = 0; px < kFurnaceW; ++px) {
      const dvec3 d = pixel_ray(cam, kFurnaceW, kFurnaceH, px + 0.5, py + 0.5);
      const double t = sphere_hit(o, d, c);
      if (t < 0) continue;
      const double theta = std::acos(-glm::dot(d, glm::normalize(o + t * d - c))) * 180 / kRefPi;
      for (size_t r = 0; r < std::size(kRings); ++r)
        if (theta >= kRings[r][0] && theta < kRings[r][1]) rings[r].push_back(py * kFurnaceW + px);
    }
  return rings;
}

// Band-averaged radiance of each ring's pixels (mean over the bands, or one band).
PassStats furnace_render(const Scene& s, bool polarisation, int passes) {
  RenderSettings rs;
  rs.width = kFurnaceW;
  rs.height = kFurnaceH;
  rs.max_depth = 64;  // the spheres see each other: light between them must not be cut off
  rs.seed = 7;
  rs.polarisation = polarisation;
  return render_passes(s, rs, passes);
}

TEST(Plastic, WhiteFurnaceIsOneForALosslessBaseAtEveryAngleAndRoughness) {
  const Scene s = furnace_scene(Spectrum::constant(1.0), 1.0);
  for (bool polarisation : {false, true}) {
    const PassStats st = furnace_render(s, polarisation, 16);
    for (int sphere = 0; sphere < 4; ++sphere) {
      const auto rings = furnace_rings(s.camera, sphere);
      for (size_t r = 0; r < rings.size(); ++r) {
        std::vector<double> v;  // each pixel's mean over the bands
        for (int p : rings[r]) {
          double sum = 0;
          for (int b = 0; b < st.bands; ++b) sum += st.band_mean[(size_t)p * st.bands + b];
          v.push_back(sum / st.bands);
        }
        const RegionEstimate e = region_estimate(v);
        std::cout << "  " << (polarisation ? "polarised" : "plain") << ", roughness " << kFurnaceRoughness[sphere]
                  << ", ring " << kRings[r][0] << "-" << kRings[r][1] << " deg: " << e.mean << " +- " << e.se << " ("
                  << e.n << " pixels)\n";
        EXPECT_NEAR(e.mean, 1.0, 3 * e.se) << (polarisation ? "polarised" : "plain") << ", roughness "
                                            << kFurnaceRoughness[sphere] << ", ring " << kRings[r][0];
      }
    }
  }
}

TEST(Plastic, WhiteFurnaceStaysBelowOneAtEveryWavelengthForALossyBase) {
  // reflectance rising from 0.2 (380 nm) to 1 (780 nm), and the coating's lobe at half
  const Scene s = furnace_scene(Spectrum::tabulated({380.0, 780.0}, {0.2, 1.0}), 0.5);
  const PassStats st = furnace_render(s, true, 16);
  for (int sphere = 0; sphere < 4; ++sphere) {
    const auto rings = furnace_rings(s.camera, sphere);
    std::vector<int> all;  // every ring's pixels, for each band
    for (size_t r = 0; r < rings.size(); ++r) {
      all.insert(all.end(), rings[r].begin(), rings[r].end());
      std::vector<double> v;  // at each angle: the pixels' mean over the bands
      for (int p : rings[r]) {
        double sum = 0;
        for (int b = 0; b < st.bands; ++b) sum += st.band_mean[(size_t)p * st.bands + b];
        v.push_back(sum / st.bands);
      }
      const RegionEstimate e = region_estimate(v);
      EXPECT_LE(e.mean, 1.0 + 3 * e.se) << "roughness " << kFurnaceRoughness[sphere] << ", ring " << kRings[r][0];
    }
    for (int b = 0; b < st.bands; ++b) {  // at each wavelength: over the sphere's pixels
      std::vector<double> v;
      for (int p : all) v.push_back(st.band_mean[(size_t)p * st.bands + b]);
      const RegionEstimate e = region_estimate(v);
      EXPECT_LE(e.mean, 1.0 + 3 * e.se) << "roughness " << kFurnaceRoughness[sphere] << ", band " << b;
      if (b == st.bands - 1)
        std::cout << "  roughness " << kFurnaceRoughness[sphere] << ", reddest band (reflectance ~1, specular 0.5): "
                  << e.mean << " +- " << e.se << "\n";
    }
  }
}

// ---- the shade kernels and the path kernel -----------------------------------------------------
// The separate stages (SHADE_PLASTIC / SHADE_POL_PLASTIC's kernels, the shadow queue: the GPU
// default) and the path kernel (the CPU default) give the same image bit for bit, in the
// plain family (polarisation off) and the polarised one with four Stokes rows.
TEST(Plastic, ShadeKernelsAndPathKernelGiveTheSameImage) {
  Scene s = sphere_scene(plastic(0.5, 0.2, 1.0));
  add_box(s, {-3, -1.5f, -3}, {3, -1.0f, 3}, add_material(s, plastic(0.7, 0.0, 0.8)));
  for (bool polarised : {false, true}) {
    RenderSettings rs;
    rs.width = rs.height = 24;
    rs.seed = 4;
    rs.polarisation = polarised;
    rs.stokes = polarised;
    std::vector<float> image[2];
    for (StageFusion f : {StageFusion::kFused, StageFusion::kSeparate}) {
      rs.fusion = f;
      Renderer pt(test_device(), s, rs);
      for (int p = 0; p < 2; ++p) pt.render_pass();
      image[f == StageFusion::kFused] = pt.stokes_xyz();
    }
    ASSERT_EQ(image[0].size(), image[1].size());
    double sum = 0;
    for (float v : image[1]) sum += v;
    EXPECT_GT(sum, 0.0);
    EXPECT_EQ(0, std::memcmp(image[0].data(), image[1].data(), image[0].size() * sizeof(float)))
        << (polarised ? "polarised" : "plain");
  }
}

// ---- the sampler against its pdf --------------------------------------------------------------
const BuiltProgram& program() {
  static const BuiltProgram& p = kept_to_exit(
      build_program(test_device(), test_kernel_path("plastic_tests.cl"), kernel_test_options(8)));
  return p;
}

struct SamplerCase {
  double roughness, mu_o;
  double rho_scale;  // of the lanes' base reflectances 0.3 ... 0.86: small gives the specular lobe most samples
};

void check_sampler(const SamplerCase& c, double significance) {
  ComputeDevice& dev = test_device();
  Scene scene;
  Material m = plastic(0.6, c.roughness, 1.0);
  add_material(scene, m);
  const SceneTables t = build_scene_tables(scene);
  cl::Buffer mats = dev.upload(t.materials, "materials");
  cl::Buffer spectra = dev.upload(t.spectra, "spectra");
  std::vector<float> rho(8);
  for (int k = 0; k < 8; ++k) rho[k] = (float)(c.rho_scale * (0.3 + 0.08 * k));
  cl::Buffer rho_buf = dev.upload(rho, "rho");
  const cl_float4 wo = {{(float)std::sqrt(1 - c.mu_o * c.mu_o), 0.0f, (float)c.mu_o, 0.0f}};
  const int n = scaled_count(1 << 19);
  constexpr int kRecord = 12;
  cl::Kernel ks = make_kernel(program(), "plastic_samples");
  cl::Buffer out = out_buffer<float>((size_t)n * kRecord, "samples");
  set_args(ks, mats, spectra, wo, rho_buf, (cl_uint)11, (cl_int)n, out);
  launch(ks, n);
  const std::vector<float> rec = dev.download<float>(out, (size_t)n * kRecord, "samples");

  // histogram over (μ, φ) of the non-delta samples; the delta ones and the failures (a
  // rough coating's microfacet reflected below the horizon) counted apart
  constexpr int kMu = 16, kPhi = 24, kSub = 6;
  const int kDeltaCell = kMu * kPhi, kFailCell = kMu * kPhi + 1;
  std::vector<double> observed(kMu * kPhi + 2, 0.0);
  const double ps = rec[10];
  int checked = 0;
  for (int i = 0; i < n; ++i) {
    const float* r = &rec[(size_t)i * kRecord];
    if (r[0] == 0.0f) {
      observed[kFailCell] += 1;
      continue;
    }
    if (r[1] != 0.0f) {
      observed[kDeltaCell] += 1;
      continue;
    }
    const double mu = r[4];
    double phi = std::atan2(r[3], r[2]);
    if (phi < 0) phi += 2 * kRefPi;
    const int a = std::min(kMu - 1, (int)(mu * kMu)), b = std::min(kPhi - 1, (int)(phi / (2 * kRefPi) * kPhi));
    observed[a * kPhi + b] += 1;
    if (checked < 4096) {  // the sampler's pdf and weight agree with the eval
      ++checked;
      EXPECT_NEAR(r[5], r[6], 1e-4 * r[6]) << "sample " << i << ": sampled pdf vs eval pdf";
      EXPECT_NEAR(r[7], r[8], 1e-4 * std::abs(r[8]) + 1e-7) << "sample " << i << ": weight vs f cos / pdf";
    }
  }
  // expected: n ∫ pdf over each cell (the eval's pdf, midpoint rule on kSub × kSub sub-cells)
  std::vector<cl_float4> dirs;
  for (int a = 0; a < kMu; ++a)
    for (int b = 0; b < kPhi; ++b)
      for (int sa = 0; sa < kSub; ++sa)
        for (int sb = 0; sb < kSub; ++sb) {
          const double mu = (a + (sa + 0.5) / kSub) / kMu, phi = 2 * kRefPi * (b + (sb + 0.5) / kSub) / kPhi;
          const double st = std::sqrt(1 - mu * mu);
          dirs.push_back({{(float)(st * std::cos(phi)), (float)(st * std::sin(phi)), (float)mu, 0.0f}});
        }
  cl::Kernel kp = make_kernel(program(), "plastic_pdfs");
  cl::Buffer dir_buf = dev.upload(dirs, "directions");
  cl::Buffer pdf_buf = out_buffer<float>(dirs.size(), "pdfs");
  set_args(kp, mats, spectra, wo, rho_buf, (cl_int)dirs.size(), dir_buf, pdf_buf);
  launch(kp, dirs.size());
  const std::vector<float> pdf = dev.download<float>(pdf_buf, dirs.size(), "pdfs");
  std::vector<double> expected(kMu * kPhi + 2, 0.0);
  const double cell = (1.0 / kMu) * (2 * kRefPi / kPhi) / (kSub * kSub);
  double total = 0;
  for (int a = 0; a < kMu * kPhi; ++a) {
    for (int q = 0; q < kSub * kSub; ++q) expected[a] += pdf[(size_t)a * kSub * kSub + q] * cell * n;
    total += expected[a] / n;
  }
  const bool smooth = c.roughness < kPlasticSmoothAlpha;
  // smooth: the mirror with probability P_s, never a failure (the pdf integrates to 1 − P_s);
  // rough: what the pdf leaves of 1 is the probability of a sample below the horizon
  expected[kDeltaCell] = smooth ? ps * n : 0.0;
  expected[kFailCell] = smooth ? 0.0 : std::max(0.0, 1.0 - total) * n;
  if (smooth) EXPECT_NEAR(total, 1.0 - ps, 2e-3) << "roughness " << c.roughness;
  EXPECT_LE(total, 1.0 + 2e-3) << "roughness " << c.roughness;
  const ChiSquare chi = chi_square(observed, expected);
  ASSERT_TRUE(chi.problem.empty()) << chi.problem;
  std::cout << "  [chi2] plastic roughness " << c.roughness << ", mu_o " << c.mu_o << ": chi2 = " << chi.statistic
            << ", dof = " << chi.dof << ", p = " << chi.p_value << ", P_s = " << ps << ", failures " << observed[kFailCell]
            << " (expected " << expected[kFailCell] << ")\n";
  EXPECT_GE(chi.p_value, significance) << "roughness " << c.roughness << ", mu_o " << c.mu_o;
}

TEST(Plastic, SamplingFollowsItsPdf) {
  const SamplerCase cases[] = {{0.0, 0.7, 1.0}, {0.0, 0.15, 1.0}, {0.2, 0.8, 1.0}, {0.2, 0.8, 0.05},
                               {0.5, 0.3, 1.0}, {0.5, 0.3, 0.05}};
  const double level = sidak_level(0.01, (int)std::size(cases));
  for (const SamplerCase& c : cases) check_sampler(c, level);
}

// ---- the parser -------------------------------------------------------------------------------
TEST(Plastic, SceneFileGivesItsFieldsAndRefusesBadOnes) {
  const Scene s = load_gltf(std::string(STOKES_TEST_DATA_DIR) + "/../../scenes/plastic.gltf");
  ASSERT_GE(s.materials.size(), 5u);
  EXPECT_EQ(s.materials[2].type, MaterialType::kPlastic);
  EXPECT_EQ(s.materials[2].roughness, 0.0);
  EXPECT_EQ(s.materials[3].roughness, 0.1);
  EXPECT_EQ(s.materials[2].ior, 1.5);
  EXPECT_EQ(s.materials[2].specular, 1.0);

  nlohmann::json doc = nlohmann::json::parse(std::ifstream(std::string(STOKES_TEST_DATA_DIR) + "/../../scenes/plastic.gltf"));
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("stokes_plastic_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(std::string(STOKES_TEST_DATA_DIR) + "/../../scenes/metals.bin", dir / "metals.bin",
                             std::filesystem::copy_options::overwrite_existing);
  auto message = [&](const char* key, nlohmann::json value) {
    nlohmann::json d = doc;
    d["materials"][2]["extensions"]["STOKES_material"][key] = value;
    const auto path = dir / "bad.gltf";
    std::ofstream(path) << d.dump();
    try {
      load_gltf(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string ior = message("ior", 0.8), spec = message("specular", 1.5), key = message("gloss", 1);
  EXPECT_NE(ior.find("material 'red_plastic_smooth' (index 2): STOKES_material.ior: the coating's index must be >= 1"),
            std::string::npos)
      << ior;
  EXPECT_NE(spec.find("STOKES_material.specular: must lie in [0, 1]"), std::string::npos) << spec;
  EXPECT_NE(key.find("STOKES_material.gloss: unknown parameter for type 'plastic'"), std::string::npos) << key;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stokes

// The rough conductor and rough dielectric of kernels/bsdf.h against an independent
// double-precision evaluation of the same models, written here from the papers:
//   D    GGX / Trowbridge–Reitz, α the material's roughness as it is (shade.cl passes
//        Material::roughness straight to the eval functions: no squaring)
//   G    height-correlated Smith, G2 = 1 / (1 + Λ(wo) + Λ(wi)), Λ in its textbook form
//   F    exact Fresnel with a complex index (|r_s|², |r_p|² averaged), conductors n + ik,
//        dielectrics η = n_t / n_i on the side wo is on (η < 1: total internal reflection)
// and
//   reflection     f = D(h) G2 F(wo·h) / (4 |wo.z| |wi.z|),  h = (wo + wi) / |wo + wi|
//   transmission   Walter et al. 2007, eq. 21 with η_o = 1 on the side of wo and η_i = η:
//                  f = |wi·h| |wo·h| / (|wi.z| |wo.z|) · (1 − F(wo·h)) G2 D(h) / (η (wi·h) + (wo·h))²,
//                  h = −(η wi + wo) normalised, on the +z side; the radiance form (it
//                  carries the (n_o / n_i)² = 1/η² of radiance crossing from wi's medium
//                  into wo's)
//   pdfs           visible normals: D_wo(h) = G1(wo) (wo·h) D(h) / wo.z, times the
//                  Jacobian 1 / (4 wo·h) (reflection) or η² |wi·h| / (η (wi·h) + wo·h)²
//                  (transmission, Walter eq. 17), times the probability of the lobe: the
//                  mean Fresnel over the lanes (reflection) or one minus it.
// The kernel's values come from tests/kernels/microfacet_eval_tests.cl for thousands of
// pairs (wo, wi), roughness 0.02 .. 1 and eight (n, k) or η per pair (one per lane).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <iostream>
#include <random>
#include <vector>

#include "device/program.h"
#include "support/device_fixture.h"
#include "support/optics_reference.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;
using glm::dvec3;

constexpr int kNwl = 8;
constexpr int kRec = 3 * kNwl + 1;

const BuiltProgram& program() {
  static const BuiltProgram& p =
      kept_to_exit(build_program(test_device(), test_kernel_path("microfacet_eval_tests.cl"), kernel_test_options(kNwl)));
  return p;
}

// Conductors (n, k) near 550 nm: gold, silver, aluminium, copper, chromium, a weak absorber,
// a non-absorbing "conductor" (k = 0: a dielectric through the conductor formula), a low n.
const std::array<double, kNwl> kMetalN = {0.43, 0.13, 0.96, 0.98, 3.1, 2.0, 1.5, 0.5};
const std::array<double, kNwl> kMetalK = {2.45, 3.6, 6.69, 2.56, 3.3, 0.5, 0.0, 1.0};
// Dielectric indices (entering); exiting cases use 1/η.
const std::array<double, kNwl> kEta = {1.33, 1.5, 1.7, 2.4, 1.45, 1.9, 1.2, 3.0};

struct Case {
  cl_float4 wo_alpha, wi;
  std::array<float, 3 * kNwl> params;
};

dvec3 d3(const cl_float4& v) { return {v.s[0], v.s[1], v.s[2]}; }

struct Reference {
  std::array<double, kNwl> fc{}, fd{}, pd{};
  double pc = 0;
};

// w turned by 2^-22 rad (about four float ulps of a unit vector) in one of four directions
// ⊥ w (d = 0..3); w itself for d < 0.
dvec3 nudged(dvec3 w, int d) {
  if (d < 0) return w;
  const dvec3 t = glm::normalize(glm::cross(w, std::abs(w.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0)));
  const dvec3 b = glm::cross(w, t);
  return glm::normalize(w + std::ldexp(1.0, -22) * (d == 0 ? t : d == 1 ? -t : d == 2 ? b : -b));
}

// The reference for the case's material and roughness at directions wo, wi (unit); the
// half vector nudged by nudge_h (see nudged) when >= 0.
Reference reference_at(const Case& c, dvec3 wo, dvec3 wi, int nudge_h = -1) {
  Reference r;
  const double a = c.wo_alpha.s[3];
  std::array<double, kNwl> n{}, k{}, eta{};
  for (int l = 0; l < kNwl; ++l) {
    n[l] = c.params[l];
    k[l] = c.params[kNwl + l];
    eta[l] = c.params[2 * kNwl + l];
  }
  auto F_diel = [&](double cos_i, double e) { return fresnel_reference(cos_i, e).unpolarised(); };
  auto mean_F = [&](double cos_i) {
    double s = 0;
    for (int l = 0; l < kNwl; ++l) s += F_diel(cos_i, eta[l]);
    return s / kNwl;
  };
  if (wi.z > 0) {
    const dvec3 h = nudged(glm::normalize(wo + wi), nudge_h);
    const double D = ggx_D_reference(h, a), G = ggx_G2_reference(wo, wi, a), dh = glm::dot(wo, h);
    const double pdf_h = ggx_G1_reference(wo, a) * dh * D / wo.z / (4 * dh);
    r.pc = pdf_h;
    for (int l = 0; l < kNwl; ++l) {
      r.fc[l] = D * G * fresnel_reference(dh, {n[l], k[l]}).unpolarised() / (4 * wo.z * wi.z);
      r.fd[l] = D * G * F_diel(dh, eta[l]) / (4 * wo.z * wi.z);
      r.pd[l] = pdf_h * mean_F(dh);
    }
    return r;
  }
  for (int l = 0; l < kNwl; ++l) {
    dvec3 h = -glm::normalize(eta[l] * wi + wo);
    if (h.z < 0) h = -h;
    h = nudged(h, nudge_h);
    const double dwo = glm::dot(wo, h), dwi = glm::dot(wi, h);
    if (!(dwo > 0 && dwi < 0)) continue;  // no microfacet refracts wo into wi
    const double D = ggx_D_reference(h, a), G = ggx_G2_reference(wo, wi, a);
    const double denom = eta[l] * dwi + dwo;
    r.fd[l] = std::abs(dwi) * dwo / (std::abs(wi.z) * wo.z) * (1 - F_diel(dwo, eta[l])) * G * D / (denom * denom);
    r.pd[l] = ggx_G1_reference(wo, a) * dwo * D / wo.z * eta[l] * eta[l] * std::abs(dwi) / (denom * denom) *
              (1 - mean_F(dwo));
  }
  return r;
}

Reference reference(const Case& c) { return reference_at(c, d3(c.wo_alpha), d3(c.wi)); }

cl_float4 f4(dvec3 v, double w = 0) { return {{(float)v.x, (float)v.y, (float)v.z, (float)w}}; }

dvec3 spherical(double cos_t, double phi) {
  const double s = std::sqrt(std::max(0.0, 1 - cos_t * cos_t));
  return {s * std::cos(phi), s * std::sin(phi), cos_t};
}

// How much the reference moves when wo, wi or the half vector turns by 2^-22 rad (about
// four float ulps of a unit vector) in any of four directions: relative, per value (0
// where both are 0; 1 where the pair changes between connectable and not). The kernel
// computes the half vector and its cosines in float, so its rounding errors are of this
// size where the model is ill-conditioned: near the refraction cut-off (wo·h or wi·h → 0),
// near the critical angle of total internal reflection (1 − F), in the far tails of a
// narrow D.
struct Conditioning {
  std::array<double, kNwl> fc{}, fd{}, pd{};
  double pc = 0;
};
Conditioning conditioning(const Case& c, const Reference& r0) {
  Conditioning k;
  auto rel = [](double a, double b) {
    const double m = std::max(std::abs(a), std::abs(b));
    return m > 0 ? std::abs(a - b) / m : 0.0;
  };
  const dvec3 wo = d3(c.wo_alpha), wi = d3(c.wi);
  for (int which = 0; which < 3; ++which)
    for (int d = 0; d < 4; ++d) {
      const Reference r = reference_at(c, nudged(wo, which == 0 ? d : -1), nudged(wi, which == 1 ? d : -1),
                                       which == 2 ? d : -1);
      for (int l = 0; l < kNwl; ++l) {
        k.fc[l] = std::max(k.fc[l], rel(r.fc[l], r0.fc[l]));
        k.fd[l] = std::max(k.fd[l], rel(r.fd[l], r0.fd[l]));
        k.pd[l] = std::max(k.pd[l], rel(r.pd[l], r0.pd[l]));
      }
      k.pc = std::max(k.pc, rel(r.pc, r0.pc));
    }
  return k;
}

// Pairs over both hemispheres: wi uniform, or near the reflection / refraction of wo about
// a microfacet normal drawn with tan θm ~ α (where the lobes are); wo.z, |wi.z| >= 0.05.
std::vector<Case> make_cases(int count) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const double alphas[] = {0.02, 0.1, 0.25, 0.5, 0.8, 1.0};
  std::vector<Case> cases;
  while ((int)cases.size() < count) {
    const int i = (int)cases.size();
    const double a = alphas[i % 6];
    const bool exiting = (i / 6) % 2 == 1;
    const dvec3 wo = spherical(0.05 + 0.95 * u(rng), 2 * kRefPi * u(rng));
    const int kind = (i / 12) % 4;
    Case c;
    for (int l = 0; l < kNwl; ++l) {
      const int m = (l + i) % kNwl;
      c.params[l] = (float)kMetalN[m];
      c.params[kNwl + l] = (float)kMetalK[m];
      c.params[2 * kNwl + l] = (float)(exiting ? 1.0 / kEta[m] : kEta[m]);
    }
    dvec3 wi;
    if (kind == 0 || kind == 2) {
      wi = spherical((kind == 0 ? 1 : -1) * (0.05 + 0.95 * u(rng)), 2 * kRefPi * u(rng));
    } else {
      const dvec3 m = glm::normalize(dvec3(a * g(rng), a * g(rng), 1.0));
      const double dm = glm::dot(wo, m);
      if (dm <= 0) continue;
      if (kind == 1) {
        wi = 2 * dm * m - wo;
      } else {
        const double e = c.params[2 * kNwl], s2t = (1 - dm * dm) / (e * e);
        if (s2t >= 1) continue;
        wi = -wo / e + (dm / e - std::sqrt(1 - s2t)) * m;
      }
      wi = glm::normalize(wi);
    }
    if (std::abs(wi.z) < 0.05) continue;
    c.wo_alpha = f4(wo, a);
    c.wi = f4(wi);
    cases.push_back(c);
  }
  return cases;
}

TEST(MicrofacetEval, RoughConductorAndDielectricMatchDoublePrecisionFormulas) {
  const std::vector<Case> cases = make_cases(6144);
  ComputeDevice& dev = test_device();
  std::vector<cl_float4> wo, wi;
  std::vector<float> params;
  for (const Case& c : cases) {
    wo.push_back(c.wo_alpha);
    wi.push_back(c.wi);
    params.insert(params.end(), c.params.begin(), c.params.end());
  }
  cl::Kernel k = make_kernel(program(), "microfacet_eval");
  cl::Buffer bwo = dev.upload(wo, "wo"), bwi = dev.upload(wi, "wi"), bp = dev.upload(params, "params");
  cl::Buffer out = out_buffer<float>(cases.size() * kRec, "eval");
  set_args(k, (cl_int)cases.size(), bwo, bwi, bp, out);
  launch(k, cases.size());
  const std::vector<float> got = dev.download<float>(out, cases.size() * kRec, "eval");

  const char* names[4] = {"conductor f", "conductor pdf", "dielectric f", "dielectric pdf"};
  double worst[4] = {0, 0, 0, 0};
  long checked[4] = {0, 0, 0, 0}, bad[4] = {0, 0, 0, 0}, ill[4] = {0, 0, 0, 0};
  double worst_cond_ratio[4] = {0, 0, 0, 0};
  auto check = [&](int q, double kernel, double ref, double cond, size_t i, int lane) {
    const double m = std::max(std::abs(kernel), std::abs(ref));
    const double rel = m > 0 ? std::abs(kernel - ref) / m : 0.0;
    ++checked[q];
    worst[q] = std::max(worst[q], rel);
    if (cond > 1e-4) ++ill[q];
    worst_cond_ratio[q] = std::max(worst_cond_ratio[q], std::max(0.0, rel - 1e-4) / std::max(cond, 1e-300));
    // float rounding, 1e-4, plus the measured conditioning (several roundings of its
    // size: the largest (difference − 1e-4) / cond seen is about 1.8)
    if (!(rel <= 1e-4 + 4 * cond)) {
      if (++bad[q] <= 5)
        ADD_FAILURE() << names[q] << ", case " << i << " lane " << lane << ": kernel " << kernel << ", reference "
                      << ref << " cond " << cond << " (alpha " << cases[i].wo_alpha.s[3] << ", wo.z " << cases[i].wo_alpha.s[2]
                      << ", wi.z " << cases[i].wi.s[2] << ", eta " << cases[i].params[2 * kNwl + lane] << ")";
    }
  };
  long transmitted_lanes = 0;
  for (size_t i = 0; i < cases.size(); ++i) {
    const Reference r = reference(cases[i]);
    const Conditioning cond = conditioning(cases[i], r);
    const float* o = &got[i * kRec];
    for (int l = 0; l < kNwl; ++l) {
      check(0, o[l], r.fc[l], cond.fc[l], i, l);
      check(2, o[kNwl + 1 + l], r.fd[l], cond.fd[l], i, l);
      check(3, o[2 * kNwl + 1 + l], r.pd[l], cond.pd[l], i, l);
      transmitted_lanes += cases[i].wi.s[2] < 0 && r.fd[l] > 0;
    }
    check(1, o[kNwl], r.pc, cond.pc, i, -1);
  }
  for (int q = 0; q < 4; ++q) {
    EXPECT_EQ(bad[q], 0) << names[q] << ": " << bad[q] << " of " << checked[q]
                         << " off by more than 1e-4 + 4 × their conditioning";
    // the conditioning allowance must stay the exception, or the test would check nothing
    EXPECT_LT(ill[q], checked[q] / 50) << names[q] << ": too many ill-conditioned values";
    std::cout << "  [eval] " << names[q] << ": " << checked[q] << " values, worst relative difference " << worst[q]
              << ", " << ill[q] << " ill-conditioned (> 1e-4), worst (difference - 1e-4) / cond " << worst_cond_ratio[q] << "\n";
  }
  EXPECT_GT(transmitted_lanes, 10000) << "too few refraction pairs with a nonzero BTDF";
}

// The same models end to end: a large rough plane (y = 0) under a directional light of
// irradiance E = 1, seen through a narrow camera, rendered at max_depth 1 with no other
// light: each sample is next-event estimation of the delta light only,
//   L(wo) = f(wo, wi) E |cos θi|,   wi = −(the light's direction of travel),
// a rough conductor (gold-like n + ik, constant over λ) and a rough dielectric (n = 1.5)
// lit from above (reflection) and the dielectric lit from below through the plane
// (transmission: a single quad, so nothing else is in the way), in the plain and the
// polarised kernels, Material::roughness = α = 0.3. The expected pixel is f averaged over
// the pixel (4 × 4 sub-pixel rays); the noise is the wavelength estimator of Y (the value
// is the same in every lane) and the pixel jitter, the error from each pixel's passes.
double plane_expected(const Scene& s, int w, int h, const Material& m, dvec3 wi, int px, int py) {
  double sum = 0;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const dvec3 d = pixel_ray(s.camera, w, h, px + (i + 0.5) / 4, py + (j + 0.5) / 4);
      // local frame: the plane's normal +y is z (the BSDF is isotropic, so any tangents)
      const dvec3 wo_l(-d.x, -d.z, -d.y), wi_l(wi.x, wi.z, wi.y);
      Case c;
      c.wo_alpha = f4(wo_l, m.roughness);
      c.wi = f4(wi_l);
      for (int l = 0; l < kNwl; ++l) {
        c.params[l] = (float)m.eta(550.0);
        c.params[kNwl + l] = (float)m.k(550.0);
        c.params[2 * kNwl + l] = (float)m.ior;
      }
      const Reference r = reference_at(c, wo_l, wi_l);
      const double f = m.type == MaterialType::kConductor ? r.fc[0] : r.fd[0];
      sum += f * std::abs(wi.y) / 16;
    }
  return sum;
}

TEST(MicrofacetEval, RoughPlanesUnderADirectionalLightRenderTheBsdf) {
  Material gold;
  gold.type = MaterialType::kConductor;
  gold.eta = Spectrum::constant(0.43);
  gold.k = Spectrum::constant(2.45);
  gold.roughness = 0.3;
  Material glass;
  glass.type = MaterialType::kDielectric;
  glass.ior = 1.5;
  glass.roughness = 0.3;
  const double theta_i = 35 * kRefPi / 180, phi_i = -1.9;  // 19° out of the plane of incidence
  struct Setup {
    const char* name;
    Material m;
    double below;  // −1: the light comes from below the plane
  };
  const Setup setups[] = {{"conductor", gold, 1}, {"dielectric reflection", glass, 1}, {"dielectric transmission", glass, -1}};
  for (const Setup& su : setups)
    for (bool polarisation : {false, true}) {
      SCOPED_TRACE(std::string(su.name) + (polarisation ? ", polarised" : ", plain"));
      Scene s;
      add_quad(s, {-100, 0, 100}, {100, 0, 100}, {100, 0, -100}, {-100, 0, -100}, add_material(s, su.m));
      const dvec3 wi(std::sin(theta_i) * std::cos(phi_i), su.below * std::cos(theta_i), std::sin(theta_i) * std::sin(phi_i));
      PunctualLight l;
      l.type = LightType::kDirectional;
      l.direction = glm::vec3(-wi);
      l.emission = Spectrum::constant(1.0);
      s.lights.push_back(l);
      s.camera = look_at({0.0f, 1.8f, 2.2f}, {0.0f, 0.0f, 0.0f}, 0.05f);  // 51° from the normal
      RenderSettings rs;
      rs.width = rs.height = 8;
      rs.max_depth = 1;
      rs.seed = 9;
      rs.polarisation = polarisation;
      const PassStats st = render_passes(s, rs, 16);
      double got = 0, expected = 0, var = 0;
      for (int py = 0; py < 8; ++py)
        for (int px = 0; px < 8; ++px) {
          const int p = py * 8 + px;
          got += st.xyz_mean[p * 3 + 1];
          var += st.xyz_se[p * 3 + 1] * st.xyz_se[p * 3 + 1];
          expected += plane_expected(s, 8, 8, su.m, wi, px, py);
        }
      ASSERT_GT(expected, 1e-3);
      EXPECT_NEAR(got, expected, 4 * std::sqrt(var) + 1e-4 * expected) << "se " << std::sqrt(var);
    }
}

}  // namespace
}  // namespace stokes

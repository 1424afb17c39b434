// BSDF and light sampling (kernels/bsdf.h, lights.h) on the test device: every sampler is
// consistent with its pdf and its eval. Histograms of sampled directions match the
// sampler's pdf (chi-square; expected counts integrate the device's eval pdf over each
// bin), the pdf a sampler returns equals the eval function's pdf for the same directions,
// the weights equal f·|cos θi|/pdf, the pdf integrates to the probability that the sampler
// returns a sample, and delta lobes follow the mirror law, Snell's law and Fresnel. Light
// sampling: choice frequencies match the pmf, triangle directions match their solid-angle
// pdf and light_pdf_triangle, the environment is uniform, one-sided emitters are dark from
// behind, and the MIS weights of the two strategies sum to 1. The formulas live only in
// the kernels (tests/kernels/bsdf_sampling_tests.cl calls them); the host does binning,
// quadrature sums and statistics.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "device/program.h"
#include "kernels/shared/scene_layout.h"
#include "support/chi_square.h"
#include "support/device_fixture.h"

namespace stokes {
namespace {

using test::chi_square;
using test::ChiSquare;
using test::launch;
using test::out_buffer;
using test::set_args;
using test::test_device;

constexpr double kPi = 3.14159265358979323846;
constexpr int kNwl = 8;  // STOKES_NWL the test program is built with (the records below assume 8)
const int kSamples = test::scaled_count(1 << 19);  // per rough BSDF case
const int kDetail = test::scaled_count(1 << 14);   // samples of each case checked against the eval functions
const int kLightSamples = test::scaled_count(1 << 19);

// Relative agreement of a sampler's pdf/weight with the eval function at the same
// directions; the float rounding of the half vector the eval recomputes gives ~1e-6 where
// the eval is well conditioned (elsewhere the measured conditioning is added, see below).
constexpr double kRelTol = 1e-4;

// Chi-square tests in this file; each uses the Šidák-corrected level so that the whole file
// fails by chance with probability 0.01 at most.
constexpr int kConductorCases = 9, kDielectricCases = 8, kSingleLaneCases = 4, kDispersiveCases = 2;
constexpr int kChiSquareTests = kConductorCases + kDielectricCases + kSingleLaneCases + kDispersiveCases +
                                2 /*smooth dispersive lane choice*/ + 1 /*light choice*/ +
                                2 /*triangle directions*/ + 1 /*environment*/;
const double kSignificance = test::sidak_level(0.01, kChiSquareTests);

// ---------------------------------------------------------------- device plumbing

const BuiltProgram& program() {
  static const BuiltProgram& p = test::kept_to_exit(
      build_program(test_device(), test::test_kernel_path("bsdf_sampling_tests.cl"), test::kernel_test_options(kNwl)));
  return p;
}

void expect_chi_square_passes(const std::vector<double>& observed, const std::vector<double>& expected,
                              const std::string& what) {
  const ChiSquare c = chi_square(observed, expected);
  ASSERT_TRUE(c.problem.empty()) << what << ": " << c.problem;
  EXPECT_GE(c.p_value, kSignificance) << what << ": chi-square " << c.statistic << " with " << c.dof
                                      << " degrees of freedom, p = " << c.p_value;
  std::cout << "  [chi2] " << what << ": chi2 = " << c.statistic << ", dof = " << c.dof << ", p = " << c.p_value
            << "\n";
}

// |a − b| <= tol · max(|a|, |b|) (both zero passes).
bool rel_close(double a, double b, double tol) { return std::abs(a - b) <= tol * std::max(std::abs(a), std::abs(b)); }
double rel_diff(double a, double b) {
  const double m = std::max(std::abs(a), std::abs(b));
  return m > 0 ? std::abs(a - b) / m : 0.0;
}

cl_float4 direction(double theta_deg, double phi_rad, float w) {
  const double t = theta_deg * kPi / 180;
  return {{(float)(std::sin(t) * std::cos(phi_rad)), (float)(std::sin(t) * std::sin(phi_rad)), (float)std::cos(t), w}};
}

// ---------------------------------------------------------------- BSDF cases

enum Family : cl_int { kConductor = 0, kDielectric = 1 };

// Gold-ish n + ik over eight visible wavelengths (400 → 750 nm).
const std::array<float, kNwl> kGoldN = {1.47f, 1.25f, 0.62f, 0.36f, 0.21f, 0.16f, 0.14f, 0.13f};
const std::array<float, kNwl> kGoldK = {1.95f, 1.80f, 2.08f, 2.60f, 3.05f, 3.45f, 3.82f, 4.15f};
// A strongly dispersive glass (exaggerated so that the lanes' refractions separate).
const std::array<float, kNwl> kDispersiveEta = {1.80f, 1.72f, 1.65f, 1.59f, 1.54f, 1.50f, 1.46f, 1.43f};

struct BsdfCase {
  Family family = kConductor;
  float alpha = 0.1f;
  double theta_o = 45.0;  // degrees; azimuth 1 rad (not aligned with the bins)
  std::array<float, kNwl> a{}, b{};
  int single_lane = -1;
  int dispersive = 0;
  int power = 1;  // grading of the bins' θ grid: > 0 towards the pole ±z, < 0 towards the horizon
  std::string name;

  cl_float4 wo_alpha() const { return direction(theta_o, 1.0, alpha); }
  std::vector<float> params() const {
    std::vector<float> p(a.begin(), a.end());
    p.insert(p.end(), b.begin(), b.end());
    return p;
  }
};

BsdfCase conductor(float alpha, double theta_o) {
  BsdfCase c;
  c.family = kConductor;
  c.alpha = alpha;
  c.theta_o = theta_o;
  c.a = kGoldN;
  c.b = kGoldK;
  c.power = alpha > 0.1f ? 1 : theta_o < 60 ? 2 : -2;
  std::ostringstream s;
  s << "conductor alpha " << alpha << " theta_o " << theta_o;
  c.name = s.str();
  return c;
}

// eta constant across the lanes, or per lane kDispersiveEta when dispersive or reduced to
// a single lane; exiting inverts it (the path leaves the glass: total internal reflection).
BsdfCase dielectric(float alpha, double theta_o, float eta, bool exiting, int single_lane = -1, int dispersive = 0) {
  BsdfCase c;
  c.family = kDielectric;
  c.alpha = alpha;
  c.theta_o = theta_o;
  for (int l = 0; l < kNwl; ++l) {
    const float e = dispersive || single_lane >= 0 ? kDispersiveEta[l] : eta;
    c.a[l] = exiting ? 1.0f / e : e;
  }
  c.single_lane = single_lane;
  c.dispersive = dispersive;
  c.power = alpha > 0.1f ? 1 : theta_o < 60 ? 2 : -2;
  std::ostringstream s;
  s << "dielectric alpha " << alpha << " theta_o " << theta_o;
  if (dispersive || single_lane >= 0)
    s << " dispersive eta " << c.a[0] << ".." << c.a[kNwl - 1];
  else
    s << " eta " << c.a[0];
  if (single_lane >= 0) s << " single lane " << single_lane;
  else if (dispersive) s << " all lanes";
  c.name = s.str();
  return c;
}

// The grid coordinate t of the polar angle θ from ±z (the inverse of the kernel's grading):
// θ = (π/2) t^p for power p > 0, θ = (π/2) (1 − (1 − t)^p) for power −p.
double grid_t(double theta, int power) {
  const double x = theta / (kPi / 2);
  return power > 0 ? std::pow(x, 1.0 / power) : 1.0 - std::pow(std::max(0.0, 1.0 - x), -1.0 / power);
}

// Where the density jumps inside the lower hemisphere: the sampler's microfacet normals
// have m.z >= 0 and D(m) does not vanish at m.z = 0, and a refraction of wo through m with
// eta η has its generalised half vector wo + η wi ∥ m, so the refracted directions end
// where wo.z + η wi.z = 0: the circle θ = acos(wo.z / η) about −z, one per lane's η. As
// t of the grid (grid_t), ascending.
std::vector<float> refraction_splits(const BsdfCase& c) {
  std::vector<float> t;
  if (c.family != kDielectric) return t;
  const double wo_z = c.wo_alpha().s[2];
  for (int l = 0; l < kNwl; ++l) {
    if (c.single_lane >= 0 && l != c.single_lane) continue;
    const double z = wo_z / c.a[l];
    if (z >= 1.0) continue;
    t.push_back((float)grid_t(std::acos(z), c.power));
  }
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

// Quadrature cells of ∫ density dω over one hemisphere (lower = 0: z > 0), nt × nphi cells.
std::vector<float> bsdf_cells(const BsdfCase& c, int lower, int nt, int nphi) {
  ComputeDevice& dev = test_device();
  cl::Kernel k = make_kernel(program(), "bsdf_pdf_cells");
  const size_t n = (size_t)nt * nphi;
  const std::vector<float> splits = lower ? refraction_splits(c) : std::vector<float>{};
  cl::Buffer params = dev.upload(c.params(), "params");
  cl::Buffer split_buf = dev.upload(splits.empty() ? std::vector<float>{0.0f} : splits, "splits");
  cl::Buffer out = out_buffer<float>(n, "pdf cells");
  set_args(k, (cl_int)c.family, c.wo_alpha(), (cl_int)c.single_lane, params, (cl_int)lower, (cl_int)nt, (cl_int)nphi,
           (cl_int)c.power, (cl_int)splits.size(), split_buf, out);
  launch(k, n);
  return dev.download<float>(out, n, "pdf cells");
}

struct Detail {  // the record of bsdf_samples
  float ok, delta, kept_lane, pdf, wi[3], density, weight[kNwl], f[kNwl], pdf_lane[kNwl];
  float cond_pdf, cond_weight;  // relative change of the eval pdf, f·|cos|/pdf when wi moves by ~4 ulp
  float transmitted, pad0;
  float wm[3], eval_wm[3];  // the sample's microfacet normal; the eval's half vector
  float pad1[2];
  float weight_from_scale[kNwl];  // s.scale · (F or 1 − F) at wo·s.wm
};
static_assert(sizeof(Detail) == 52 * sizeof(float), "detail record of bsdf_samples");

struct BsdfRun {
  std::vector<cl_float4> dirs;  // (wi, s.pdf), or w = −1 when rejected
  std::vector<Detail> detail;
};

BsdfRun bsdf_samples(const BsdfCase& c, cl_uint seed, int count, int detail_count, int first = 0) {
  ComputeDevice& dev = test_device();
  cl::Kernel k = make_kernel(program(), "bsdf_samples");
  cl::Buffer params = dev.upload(c.params(), "params");
  cl::Buffer dirs = out_buffer<cl_float4>(count, "samples");
  cl::Buffer detail = out_buffer<Detail>(detail_count, "sample details");
  set_args(k, (cl_int)c.family, c.wo_alpha(), (cl_int)c.single_lane, (cl_int)c.dispersive, params, seed, (cl_int)first,
           (cl_int)count, (cl_int)detail_count, dirs, detail);
  launch(k, count);
  BsdfRun r;
  r.dirs = dev.download<cl_float4>(dirs, count, "samples");
  r.detail = dev.download<Detail>(detail, detail_count, "sample details");
  return r;
}

struct FresnelLanes {
  std::array<float, kNwl> F;
  float mean;
};
FresnelLanes fresnel_lanes(const BsdfCase& c, float cos_i) {
  ComputeDevice& dev = test_device();
  cl::Kernel k = make_kernel(program(), "fresnel_lanes");
  cl::Buffer params = dev.upload(c.params(), "params");
  cl::Buffer out = out_buffer<float>(kNwl + 1, "fresnel");
  set_args(k, (cl_int)c.family, cos_i, (cl_int)c.single_lane, params, out);
  launch(k, 1);
  const std::vector<float> v = dev.download<float>(out, kNwl + 1, "fresnel");
  FresnelLanes r;
  std::copy(v.begin(), v.begin() + kNwl, r.F.begin());
  r.mean = v[kNwl];
  return r;
}

// Bins: per hemisphere (z > 0, z < 0) nt × nphi cells in (t, φ) with θ(t) from ±z graded as
// in grid_t, and one cell for the samples the sampler rejected. Expected counts integrate
// the device density over sub × sub quadrature cells per bin; the same at sub/2 estimates
// the quadrature error (midpoint rule, O(h²): the fine grid's error is about a third of
// the difference).
constexpr int kBinsT = 32, kBinsPhi = 64;

struct Quadrature {
  int sub = 0;
  std::vector<double> expected, coarse;  // per bin (both hemispheres), probability
  double total = 0, coarse_total = 0;
};

// Probability per bin (both hemispheres) at sub × sub quadrature cells per bin, and its total.
struct BinnedCells {
  std::vector<double> bins;
  double total = 0;
};
BinnedCells binned_cells(const BsdfCase& c, int sub) {
  BinnedCells r;
  r.bins.assign(2 * kBinsT * kBinsPhi, 0.0);
  for (int lower = 0; lower < 2; ++lower) {
    const int nt = kBinsT * sub, nphi = kBinsPhi * sub;
    const std::vector<float> cells = bsdf_cells(c, lower, nt, nphi);
    for (int a = 0; a < nt; ++a)
      for (int b = 0; b < nphi; ++b) {
        const double v = cells[(size_t)a * nphi + b];
        r.bins[(size_t)lower * kBinsT * kBinsPhi + (a / sub) * kBinsPhi + b / sub] += v;
        r.total += v;
      }
  }
  return r;
}

// What the quadrature error of the expected counts can add to the chi-square statistic,
// Σ (n Δ_b)² / (n e_b) with Δ_b the fine-coarse difference of bin b (about 3 times its
// error, so about 9 times too large), against the statistic's standard deviation
// sqrt(2 dof) over the cells the chi-square keeps (n e_b >= 5).
struct Inflation {
  double value = 0, sd = 0;
};
Inflation quadrature_inflation(const Quadrature& q, double n) {
  Inflation r;
  int cells = 0;
  for (size_t b = 0; b < q.expected.size(); ++b) {
    const double e = q.expected[b] * n, d = std::abs(q.expected[b] - q.coarse[b]) * n;
    if (e < 5) continue;
    r.value += d * d / e;
    ++cells;
  }
  r.sd = std::sqrt(2.0 * std::max(cells - 1, 1));
  return r;
}

// The quadrature refined (sub = 8, 16, 32) until its error could shift the chi-square
// statistic by a quarter of its standard deviation at most.
Quadrature resolved_quadrature(const BsdfCase& c, double n) {
  BinnedCells coarse = binned_cells(c, 4);
  Quadrature q;
  for (int sub = 8; sub <= 32; sub *= 2) {
    BinnedCells fine = binned_cells(c, sub);
    q.sub = sub;
    q.expected = fine.bins;
    q.total = fine.total;
    q.coarse = coarse.bins;
    q.coarse_total = coarse.total;
    const Inflation inf = quadrature_inflation(q, n);
    if (inf.value <= 0.25 * inf.sd) break;
    coarse = std::move(fine);
  }
  return q;
}

// The bin of a direction; −1 if it lies on no bin (z == 0, NaN).
int bsdf_bin(double x, double y, double z, int power) {
  if (!(z != 0.0)) return -1;
  const double theta = std::atan2(std::hypot(x, y), std::abs(z));
  const double t = grid_t(theta, power);
  if (!(t <= 1.0 + 1e-9)) return -1;
  double phi = std::atan2(y, x);
  if (phi < 0) phi += 2 * kPi;
  const int i = std::min(kBinsT - 1, (int)(t * kBinsT));
  const int j = std::min(kBinsPhi - 1, (int)(phi / (2 * kPi) * kBinsPhi));
  return (z < 0 ? kBinsT * kBinsPhi : 0) + i * kBinsPhi + j;
}

// The sampler of a rough case against its eval functions.
void expect_rough_case_consistent(const BsdfCase& c, cl_uint seed) {
  SCOPED_TRACE(c.name);
  const BsdfRun run = bsdf_samples(c, seed, kSamples, kDetail);
  const int nbins = 2 * kBinsT * kBinsPhi;
  std::vector<double> observed(nbins + 1, 0.0);
  int off_grid = 0, bad_pdf = 0, not_unit = 0;
  long rejected = 0;
  for (const cl_float4& s : run.dirs) {
    if (s.s[3] < 0.0f) {
      ++rejected;
      continue;
    }
    const double x = s.s[0], y = s.s[1], z = s.s[2];
    if (!(std::abs(std::sqrt(x * x + y * y + z * z) - 1.0) < 1e-5)) ++not_unit;
    if (!(s.s[3] > 0.0f) || !std::isfinite(s.s[3])) ++bad_pdf;
    const int bin = bsdf_bin(x, y, z, c.power);
    if (bin < 0) {
      ++off_grid;
      continue;
    }
    observed[bin] += 1.0;
  }
  observed[nbins] = (double)rejected;
  EXPECT_EQ(off_grid, 0) << "samples on the horizon or not finite";
  EXPECT_EQ(bad_pdf, 0) << "returned samples whose pdf is not positive and finite";
  EXPECT_EQ(not_unit, 0) << "returned directions that are not unit vectors";

  // ∫ pdf dω over the sphere = 1 − P(rejected): the quadrature against the rejection rate,
  // within 3 standard errors of the rate plus the quadrature error (and 5e-6 for float
  // rounding in the device pdf and grid, as in sampling_test).
  const Quadrature q = resolved_quadrature(c, kSamples);
  const Inflation inflation = quadrature_inflation(q, kSamples);
  EXPECT_LE(inflation.value, 0.25 * inflation.sd) << "the quadrature does not resolve the pdf over the bins";
  const double quadrature_error = std::abs(q.total - q.coarse_total);
  const double rate = (double)rejected / kSamples;
  const double se = std::sqrt(rate * (1 - rate) / kSamples);
  EXPECT_LT(quadrature_error, std::max(se, 1e-5)) << "the quadrature error would dominate the tolerance";
  EXPECT_LE(q.total, 1.0 + 5e-6 + quadrature_error) << "the pdf integrates to more than 1";
  EXPECT_NEAR(q.total + rate, 1.0, 3 * se + quadrature_error + 5e-6)
      << "∫ pdf = " << q.total << " but the sampler rejected a fraction " << rate << " (se " << se << ")";
  std::cout << "  [norm] " << c.name << ": integral of pdf " << std::setprecision(7) << q.total
            << " + rejected " << rate << " = " << q.total + rate << " (se " << se << ", quadrature "
            << quadrature_error << ", sub " << q.sub << ", chi-square inflation " << inflation.value << " of sd "
            << inflation.sd << ")" << std::setprecision(6) << "\n";

  std::vector<double> expected(nbins + 1);
  for (int b = 0; b < nbins; ++b) expected[b] = q.expected[b] * kSamples;
  expected[nbins] = std::max(0.0, 1.0 - q.total) * kSamples;
  expect_chi_square_passes(observed, expected, c.name);

  // The sampler's pdf and weights against the eval functions at the sampled directions:
  // equal within kRelTol, plus, where the eval is ill-conditioned, the change of the eval
  // under a ~4 ulp move of wi (the eval recomputes the half vector from wo and the rounded
  // wi; near a lane's critical angle 1 − F has an infinite derivative).
  int checked = 0, pdf_bad = 0, weight_bad = 0, lane_bad = 0, ill_conditioned = 0, scale_bad = 0, wm_bad = 0;
  double pdf_worst = 0, weight_worst = 0, pdf_worst_ratio = 0, weight_worst_ratio = 0, wm_worst = 0;
  std::string pdf_example, weight_example;
  auto compare = [](double got, double want, double cond, double& worst, double& worst_ratio, std::string& example,
                    const std::string& what) {
    const double rd = rel_diff(got, want), tol = kRelTol + cond;
    worst = std::max(worst, rd);
    if (rd / tol > worst_ratio) {
      worst_ratio = rd / tol;
      std::ostringstream s;
      s << what << ": " << got << " against " << want << " (relative " << rd << ", conditioning " << cond << ")";
      example = s.str();
    }
    return rd <= tol;
  };
  for (int i = 0; i < kDetail; ++i) {
    const Detail& d = run.detail[i];
    if (d.ok == 0.0f) {
      EXPECT_LT(run.dirs[i].s[3], 0.0f);
      continue;
    }
    ++checked;
    ill_conditioned += std::max(d.cond_pdf, d.cond_weight) > kRelTol;
    const double cos_i = std::abs(d.wi[2]);
    const bool refracted = d.wi[2] < 0;
    const int kept = (int)d.kept_lane;
    // only a dispersive refraction of all lanes keeps one lane
    const bool expect_kept = c.family == kDielectric && c.dispersive && c.single_lane < 0 && refracted;
    if (d.delta != 0.0f || (kept >= 0) != expect_kept || kept >= kNwl) ++lane_bad;
    if (c.family == kConductor && refracted) ++lane_bad;
    if ((d.transmitted != 0.0f) != refracted) ++lane_bad;
    // the sample's microfacet normal is the eval's half vector, within the rounding of
    // recomputing it as normalize(wo + η wi) from the rounded wi: a few ulp ε of wi and
    // wo, times (1 + η) / |wo + η wi| (η = 1 for reflection), plus normalize's ε: 8 ε each
    {
      const cl_float4 wo = c.wo_alpha();
      const double eta = refracted ? c.a[c.single_lane >= 0 ? c.single_lane : kept >= 0 ? kept : 0] : 1.0;
      const double hx = wo.s[0] + eta * d.wi[0], hy = wo.s[1] + eta * d.wi[1], hz = wo.s[2] + eta * d.wi[2];
      const double eps = std::ldexp(1.0, -24);
      const double tol = 8 * eps * (1 + (1 + eta) / std::sqrt(hx * hx + hy * hy + hz * hz));
      double dwm = 0;
      for (int q = 0; q < 3; ++q) dwm = std::max(dwm, (double)std::abs(d.wm[q] - d.eval_wm[q]));
      wm_worst = std::max(wm_worst, dwm);
      if (!(dwm <= tol)) ++wm_bad;
    }
    std::ostringstream where;
    where << "sample " << i << " wi (" << d.wi[0] << ", " << d.wi[1] << ", " << d.wi[2] << ")";
    // lanes the sample carries, and the factor of its weight (N for a kept lane)
    for (int l = 0; l < kNwl; ++l) {
      const bool active = c.single_lane >= 0 ? l == c.single_lane : kept >= 0 ? l == kept : true;
      if (!active) {
        if (d.weight[l] != 0.0f) ++lane_bad;
        continue;
      }
      const std::string lane = where.str() + " lane " + std::to_string(l);
      if (!compare(d.pdf, d.pdf_lane[l], d.cond_pdf, pdf_worst, pdf_worst_ratio, pdf_example, lane + " s.pdf vs eval pdf"))
        ++pdf_bad;
      // weight = scale · Fresnel factor (the polarised state's split of the weight)
      if (!rel_close(d.weight_from_scale[l], d.weight[l], 1e-6)) ++scale_bad;
      const double split = kept >= 0 ? kNwl : 1.0;
      const double ref = split * d.f[l] * cos_i / d.pdf_lane[l];
      if (!compare(d.weight[l], ref, d.cond_weight, weight_worst, weight_worst_ratio, weight_example,
                   lane + " weight vs f·|cos|/pdf"))
        ++weight_bad;
    }
    // the density the histogram was compared with is that of the lane the sample keeps
    // (or the common one)
    if (c.single_lane < 0 && !(c.dispersive && refracted) &&
        !compare(d.density, d.pdf, d.cond_pdf, pdf_worst, pdf_worst_ratio, pdf_example, where.str() + " density"))
      ++pdf_bad;
  }
  EXPECT_GT(checked, kDetail / 2);
  EXPECT_EQ(lane_bad, 0) << "delta or transmitted flag, kept lane or inactive-lane weights wrong";
  EXPECT_EQ(scale_bad, 0) << "s.scale times the Fresnel factor at s.wm is not s.weight";
  EXPECT_EQ(wm_bad, 0) << "s.wm is not the eval's half vector; worst difference " << wm_worst;
  EXPECT_EQ(pdf_bad, 0) << "s.pdf differs from the eval pdf; worst " << pdf_example;
  EXPECT_EQ(weight_bad, 0) << "s.weight differs from f·|cos|/pdf; worst " << weight_example;
  std::cout << "  [eval] " << c.name << ": " << checked << " samples (" << ill_conditioned
            << " ill-conditioned), worst relative difference: pdf " << pdf_worst << " (" << pdf_worst_ratio
            << " of its tolerance), weight " << weight_worst << " (" << weight_worst_ratio << "), wm " << wm_worst
            << "\n";
}

TEST(BsdfSamplingStatistics, SidakLevel) {
  EXPECT_NEAR(test::sidak_level(0.01, 1), 0.01, 1e-15);
  EXPECT_NEAR(test::sidak_level(0.05, 2), 1 - std::sqrt(0.95), 1e-15);
  EXPECT_GT(kSignificance, 0.01 / kChiSquareTests);  // Šidák is a little less strict than Bonferroni
  EXPECT_LT(kSignificance, 0.01 / kChiSquareTests * 1.01);
}

// ---------------------------------------------------------------- rough conductor

TEST(ConductorSampling, RoughSamplerMatchesItsPdfAndEval) {
  cl_uint seed = 1000;
  int cases = 0;
  for (float alpha : {0.1f, 0.4f, 0.8f})
    for (double theta_o : {10.0, 45.0, 80.0}) {
      expect_rough_case_consistent(conductor(alpha, theta_o), seed++);
      ++cases;
    }
  EXPECT_EQ(cases, kConductorCases);
}

// ---------------------------------------------------------------- rough dielectric

TEST(DielectricSampling, RoughSamplerMatchesItsPdfAndEval) {
  cl_uint seed = 2000;
  int cases = 0;
  for (float alpha : {0.1f, 0.5f})
    for (bool exiting : {false, true})  // eta 1.5, and 1/1.5 with total internal reflection
      for (double theta_o : {30.0, 80.0}) {
        expect_rough_case_consistent(dielectric(alpha, theta_o, 1.5f, exiting), seed++);
        ++cases;
      }
  EXPECT_EQ(cases, kDielectricCases);
}

// Per-lane eta, the path already reduced to one lane (single_lane = 3): only that lane's
// refraction, pdf and weight.
TEST(DielectricSampling, RoughDispersiveSingleLaneMatchesItsPdfAndEval) {
  cl_uint seed = 3000;
  int cases = 0;
  for (float alpha : {0.1f, 0.5f})
    for (bool exiting : {false, true}) {
      expect_rough_case_consistent(dielectric(alpha, 50.0, 0.0f, exiting, 3, 1), seed++);
      ++cases;
    }
  EXPECT_EQ(cases, kSingleLaneCases);
}

// Per-lane eta for all lanes (the Sellmeier case of shade.cl): a refraction keeps one lane
// chosen uniformly, so the directions follow the mixture (1/N) Σ_l pdf_lane[l]; the sample's
// pdf is the kept lane's and its weight N f|cos|/pdf.
TEST(DielectricSampling, RoughDispersiveAllLanesFollowTheLaneMixture) {
  cl_uint seed = 4000;
  int cases = 0;
  for (bool exiting : {false, true}) {
    expect_rough_case_consistent(dielectric(0.3f, 40.0, 0.0f, exiting, -1, 1), seed++);
    ++cases;
  }
  EXPECT_EQ(cases, kDispersiveCases);
}

// ---------------------------------------------------------------- smooth (delta) lobes

// Normal-incidence Fresnel has closed forms: ((n − 1)² + k²)/((n + 1)² + k²) for a conductor,
// ((η − 1)/(η + 1))² for a dielectric. float evaluation: ~1e-6.
TEST(FresnelLanes, NormalIncidenceMatchesClosedForms) {
  const BsdfCase g = conductor(0.0f, 0.0), d = dielectric(0.0f, 0.0, 0.0f, false, -1, 1);
  const FresnelLanes fg = fresnel_lanes(g, 1.0f), fd = fresnel_lanes(d, 1.0f);
  double mean = 0;
  for (int l = 0; l < kNwl; ++l) {
    const double n = kGoldN[l], k = kGoldK[l];
    EXPECT_NEAR(fg.F[l], ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k), 2e-6) << "lane " << l;
    const double e = kDispersiveEta[l];
    EXPECT_NEAR(fd.F[l], (e - 1) * (e - 1) / ((e + 1) * (e + 1)), 2e-7) << "lane " << l;
    mean += fd.F[l] / kNwl;
  }
  EXPECT_NEAR(fd.mean, mean, 1e-7);
}

TEST(ConductorSampling, SmoothIsAMirrorWeightedByFresnel) {
  for (double theta_o : {0.0, 30.0, 60.0, 85.0, 89.5}) {
    const BsdfCase c = conductor(0.0f, theta_o);
    SCOPED_TRACE(c.name);
    const cl_float4 wo = c.wo_alpha();
    const FresnelLanes F = fresnel_lanes(c, wo.s[2]);
    const BsdfRun r = bsdf_samples(c, 50, 256, 256);
    for (const Detail& d : r.detail) {
      ASSERT_EQ(d.ok, 1.0f);
      EXPECT_EQ(d.delta, 1.0f);
      EXPECT_EQ(d.pdf, 0.0f);
      EXPECT_EQ(d.kept_lane, -1.0f);
      EXPECT_EQ(d.wi[0], -wo.s[0]);
      EXPECT_EQ(d.wi[1], -wo.s[1]);
      EXPECT_EQ(d.wi[2], wo.s[2]);
      for (int l = 0; l < kNwl; ++l) EXPECT_NEAR(d.weight[l], F.F[l], 1e-6 * F.F[l]) << "lane " << l;
      // the facet normal is the surface normal; weight = scale · F there
      EXPECT_EQ(d.wm[0], 0.0f);
      EXPECT_EQ(d.wm[1], 0.0f);
      EXPECT_EQ(d.wm[2], 1.0f);
      EXPECT_EQ(d.transmitted, 0.0f);
      for (int l = 0; l < kNwl; ++l) EXPECT_NEAR(d.weight_from_scale[l], d.weight[l], 1e-6 * d.weight[l]);
      // the eval of a delta lobe is 0 everywhere
      for (int l = 0; l < kNwl; ++l) EXPECT_EQ(d.f[l], 0.0f);
    }
  }
}

// Smooth dielectric: reflection is the mirror, refraction obeys Snell's law with the eta of
// the lane it keeps; the reflection frequency is the mean Fresnel over the lanes that take
// part (within 3 standard errors), and weight × probability of the branch reproduces F and
// (1 − F)/η² per lane (for a kept lane of a dispersive refraction, the branch probability
// includes the lane's 1/N).
void expect_smooth_dielectric(const BsdfCase& c, cl_uint seed, int count) {
  SCOPED_TRACE(c.name);
  const cl_float4 wo = c.wo_alpha();
  const FresnelLanes F = fresnel_lanes(c, wo.s[2]);
  const double pr = F.mean;
  const BsdfRun r = bsdf_samples(c, seed, count, count);
  const double sin_o = std::hypot((double)wo.s[0], (double)wo.s[1]);
  long reflected = 0, rejected = 0;
  std::vector<double> kept_count(kNwl, 0.0);
  int geometry_bad = 0, weight_bad = 0, flag_bad = 0;
  std::string example;
  for (const Detail& d : r.detail) {
    if (d.ok == 0.0f) {
      ++rejected;
      continue;
    }
    if (d.delta != 1.0f || d.pdf != 0.0f) ++flag_bad;
    if ((d.transmitted != 0.0f) != (d.wi[2] < 0) || d.wm[0] != 0.0f || d.wm[1] != 0.0f || d.wm[2] != 1.0f) ++flag_bad;
    for (int l = 0; l < kNwl; ++l)
      if (!rel_close(d.weight_from_scale[l], d.weight[l], 1e-6)) ++flag_bad;
    const int kept = (int)d.kept_lane;
    if (d.wi[2] > 0) {
      ++reflected;
      if (kept != -1) ++flag_bad;
      if (d.wi[0] != -wo.s[0] || d.wi[1] != -wo.s[1] || d.wi[2] != wo.s[2]) ++geometry_bad;
      for (int l = 0; l < kNwl; ++l) {
        const bool active = c.single_lane < 0 || l == c.single_lane;
        const double expect = active ? F.F[l] : 0.0;
        // float rounding of F / P_R and of the product: a few ulp (1e-6 ≈ 16 ulp)
        if (!(std::abs(d.weight[l] * pr - expect) <= 1e-6 * std::max(expect, 1e-3))) {
          ++weight_bad;
          if (example.empty()) example = "reflection lane " + std::to_string(l) + ": weight·P_R " +
                                         std::to_string(d.weight[l] * pr) + " F " + std::to_string(expect);
        }
      }
      continue;
    }
    const bool dispersive_split = c.dispersive && c.single_lane < 0;
    if ((kept >= 0) != dispersive_split) ++flag_bad;
    const int lane = c.single_lane >= 0 ? c.single_lane : kept >= 0 ? kept : 0;
    if (kept >= 0) kept_count[kept] += 1.0;
    // Snell: the tangential part is −wo_t/η, the direction a unit vector below the surface
    // (float rounding of refract_local's few operations and normalize: a few ulp of 1,
    // 2^-24 = 6e-8, so 2e-7 per component, 4e-7 for η sin θt)
    const double eta = c.a[lane];
    const double sin_t = std::hypot((double)d.wi[0], (double)d.wi[1]);
    const double len = std::sqrt(sin_t * sin_t + (double)d.wi[2] * d.wi[2]);
    if (std::abs(d.wi[0] + wo.s[0] / eta) > 2e-7 || std::abs(d.wi[1] + wo.s[1] / eta) > 2e-7 ||
        std::abs(eta * sin_t - sin_o) > 4e-7 || std::abs(len - 1) > 2e-7)
      ++geometry_bad;
    const double branch = (1 - pr) / (dispersive_split ? kNwl : 1);
    for (int l = 0; l < kNwl; ++l) {
      const bool active = c.single_lane >= 0 ? l == c.single_lane : kept >= 0 ? l == kept : true;
      const double expect = active ? (1.0 - F.F[l]) / ((double)c.a[l] * c.a[l]) : 0.0;
      if (!(std::abs(d.weight[l] * branch - expect) <= 1e-6 * std::max(expect, 1e-3))) {
        ++weight_bad;
        if (example.empty()) example = "refraction lane " + std::to_string(l) + ": weight·P_T " +
                                       std::to_string(d.weight[l] * branch) + " (1−F)/η² " + std::to_string(expect);
      }
    }
  }
  EXPECT_EQ(flag_bad, 0) << "delta or transmitted flag, pdf, wm, scale or kept lane wrong";
  EXPECT_EQ(geometry_bad, 0) << "not the mirror direction or not Snell's law";
  EXPECT_EQ(weight_bad, 0) << example;
  if (pr >= 1.0) {
    EXPECT_EQ(reflected, count) << "total internal reflection";
  } else {
    const double se = std::sqrt(pr * (1 - pr) / count);
    EXPECT_NEAR((double)reflected / count, pr, 3 * se) << "reflection frequency against the mean Fresnel";
    std::cout << "  [freq] " << c.name << ": reflected " << (double)reflected / count << ", mean Fresnel " << pr
              << " (se " << se << ")\n";
  }
  if (c.dispersive && c.single_lane < 0) {
    // each lane is kept with probability 1/N; a lane under total internal reflection loses
    // its refractions (rejected)
    std::vector<double> observed = kept_count, expected(kNwl, 0.0);
    double expect_rejected = 0;
    for (int l = 0; l < kNwl; ++l) {
      const double p = (1 - pr) / kNwl * count;
      if (F.F[l] >= 1.0f) expect_rejected += p;
      else expected[l] = p;
    }
    observed.push_back((double)rejected);
    expected.push_back(expect_rejected);
    observed.push_back((double)reflected);
    expected.push_back(pr * count);
    expect_chi_square_passes(observed, expected, c.name + ": branch and kept lane");
  } else {
    EXPECT_EQ(rejected, 0);
  }
}

TEST(DielectricSampling, SmoothConstantEtaReflectsAndRefractsByFresnel) {
  cl_uint seed = 5000;
  for (bool exiting : {false, true})
    for (double theta_o : {0.0, 30.0, 60.0, 85.0})  // exiting at 60°, 85°: total internal reflection
      expect_smooth_dielectric(dielectric(0.0f, theta_o, 1.5f, exiting), seed++, 1 << 16);
}

TEST(DielectricSampling, SmoothDispersiveSingleLaneAndAllLanes) {
  cl_uint seed = 6000;
  for (bool exiting : {false, true}) expect_smooth_dielectric(dielectric(0.0f, 35.0, 0.0f, exiting, 5, 1), seed++, 1 << 16);
  // exiting at 36°: the lanes with η = 1/1.80 .. 1/1.72 (critical angles 33.7°, 35.6°) are
  // under total internal reflection, the others are not
  expect_smooth_dielectric(dielectric(0.0f, 30.0, 0.0f, false, -1, 1), seed++, 1 << 17);
  expect_smooth_dielectric(dielectric(0.0f, 36.0, 0.0f, true, -1, 1), seed++, 1 << 17);
}

// ---------------------------------------------------------------- lights

// The light scene: a shading point p, three emissive triangles (A: large and close, one-sided,
// facing p; B: two-sided, p behind it; C: one-sided, p behind it), one plain triangle, a
// point light, a point light of zero power, and an environment.
struct LightScene {
  std::vector<cl_float4> positions;
  std::vector<cl_uint4> triangles;
  std::vector<int> prim_light;
  std::vector<DeviceLight> lights;
  std::vector<float> spectra;
  std::array<float, kNwl> lambda{};
  cl_float4 p{{0.1f, -0.2f, 0.05f, 0.0f}};
};

enum : int { kLightA = 0, kLightPoint = 1, kLightZero = 2, kLightB = 3, kLightEnv = 4, kLightC = 5, kLightCount = 6 };
constexpr int kRowConst = 3, kRowRamp = 4;
constexpr float kConstRadiance = 2.5f;
double ramp(double lambda) { return 1.0 + (lambda - SPECTRUM_LAMBDA_MIN) / 530.0; }

struct V3 {
  double x, y, z;
};
V3 sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double norm(V3 a) { return std::sqrt(dot(a, a)); }
V3 scale(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
V3 v3(const cl_float4& v) { return {v.s[0], v.s[1], v.s[2]}; }
cl_float4 f4(V3 v) { return {{(float)v.x, (float)v.y, (float)v.z, 0.0f}}; }

LightScene light_scene() {
  LightScene s;
  const V3 tris[4][3] = {
      {{-0.8, -0.9, 0.6}, {0.0, 1.1, 0.6}, {1.2, -0.5, 0.6}},      // A: normal −z, towards p
      {{1.5, -0.3, -0.2}, {1.5, 0.6, 0.1}, {1.8, 0.1, 0.9}},       // B: normal +x-ish, away from p
      {{-0.5, -1.5, -0.3}, {0.6, -1.5, 0.4}, {-0.2, -1.5, 0.8}},   // C: normal −y, away from p
      {{-2.0, 2.0, 0.0}, {-1.0, 2.0, 0.0}, {-1.5, 2.5, 1.0}},      // not emissive
  };
  for (int t = 0; t < 4; ++t) {
    for (int v = 0; v < 3; ++v) s.positions.push_back(f4(tris[t][v]));
    s.triangles.push_back({{(cl_uint)(3 * t), (cl_uint)(3 * t + 1), (cl_uint)(3 * t + 2), 0u}});
  }
  s.prim_light = {kLightA, kLightB, kLightC, -1};
  auto tri_light = [&](int prim, unsigned flags) {
    DeviceLight L{};
    L.type = LIGHT_TRIANGLE;
    L.texture = -1;  // no emissive texture
    L.spectrum = kRowConst;
    L.prim = prim;
    L.flags = flags;
    const V3 n = cross(sub(tris[prim][1], tris[prim][0]), sub(tris[prim][2], tris[prim][0]));
    L.area = (float)(0.5 * norm(n));
    const V3 unit = scale(n, 1.0 / norm(n));  // the unit normal, as scene_tables.cpp stores it
    L.dir[0] = (float)unit.x;
    L.dir[1] = (float)unit.y;
    L.dir[2] = (float)unit.z;
    return L;
  };
  auto point_light = [&](V3 pos) {
    DeviceLight L{};
    L.type = LIGHT_POINT;
    L.spectrum = kRowRamp;
    L.prim = -1;
    L.pos[0] = (float)pos.x;
    L.pos[1] = (float)pos.y;
    L.pos[2] = (float)pos.z;
    return L;
  };
  DeviceLight env{};
  env.type = LIGHT_ENVIRONMENT;
  env.spectrum = kRowRamp;
  env.prim = -1;
  s.lights = {tri_light(0, 0u), point_light({-1.0, 0.5, 1.0}), point_light({0.0, 3.0, 0.0}),
              tri_light(1, MATERIAL_FLAG_TWO_SIDED), env, tri_light(2, 0u)};
  // pmf ∝ arbitrary weights, cdf = Σ pmf before, as scene_tables.cpp computes them
  const double weight[kLightCount] = {3.0, 1.0, 0.0, 2.0, 1.5, 1.0};
  double total = 0, cdf = 0;
  for (double w : weight) total += w;
  for (int i = 0; i < kLightCount; ++i) {
    s.lights[i].pmf = (float)(weight[i] / total);
    s.lights[i].cdf = (float)cdf;
    cdf += weight[i] / total;
  }
  s.spectra.assign(5 * SPECTRUM_SAMPLES, 0.0f);
  for (int i = 0; i < SPECTRUM_SAMPLES; ++i) {
    s.spectra[kRowConst * SPECTRUM_SAMPLES + i] = kConstRadiance;
    s.spectra[kRowRamp * SPECTRUM_SAMPLES + i] = (float)ramp(SPECTRUM_LAMBDA_MIN + i);
  }
  for (int k = 0; k < kNwl; ++k) s.lambda[k] = 400.0f + 50.0f * k;
  return s;
}

struct DeviceScene {
  cl::Buffer lights, spectra, positions, triangles, prim_light;
};
DeviceScene upload(const LightScene& s) {
  ComputeDevice& dev = test_device();
  return {dev.upload(s.lights, "lights"), dev.upload(s.spectra, "spectra"), dev.upload(s.positions, "positions"),
          dev.upload(s.triangles, "triangles"), dev.upload(s.prim_light, "prim_light")};
}

struct LightRecord {
  float chosen, ok, delta, pdf, wi[3], dist, point[3], pdf_back, mis_sum, bsdf_pdf, Le_first, Le_last;
};
static_assert(sizeof(LightRecord) == 16 * sizeof(float), "record of light_samples");

// The BSDF at p for the MIS check: a rough gold conductor with normal +z.
const BsdfCase kMisBsdf = conductor(0.5f, 40.0);

std::vector<LightRecord> light_samples(const LightScene& s, const DeviceScene& d, cl_uint seed, int n) {
  ComputeDevice& dev = test_device();
  cl::Kernel k = make_kernel(program(), "light_samples");
  cl::Buffer params = dev.upload(kMisBsdf.params(), "params");
  cl::Buffer lambda = dev.upload(std::vector<float>(s.lambda.begin(), s.lambda.end()), "lambda");
  cl::Buffer out = out_buffer<LightRecord>(n, "light samples");
  set_args(k, d.lights, (cl_uint)s.lights.size(), d.spectra, d.positions, d.triangles, d.prim_light, s.p,
           kMisBsdf.wo_alpha(), params, lambda, seed, (cl_int)n, out);
  launch(k, n);
  return dev.download<LightRecord>(out, n, "light samples");
}

const std::vector<LightRecord>& light_run() {
  static const LightScene s = light_scene();
  static const DeviceScene& d = test::kept_to_exit(upload(s));
  static const std::vector<LightRecord> r = light_samples(s, d, 7000, kLightSamples);
  return r;
}

TEST(LightSampling, SceneIsAsDescribed) {
  const LightScene s = light_scene();
  const V3 p = v3(s.p);
  // A faces p; B and C face away from it
  const double facing[3] = {+1, -1, -1};
  for (int t = 0; t < 3; ++t) {
    const V3 a = v3(s.positions[3 * t]), b = v3(s.positions[3 * t + 1]), c = v3(s.positions[3 * t + 2]);
    const V3 n = cross(sub(b, a), sub(c, a));
    const V3 centroid = scale({a.x + b.x + c.x, a.y + b.y + c.y, a.z + b.z + c.z}, 1.0 / 3);
    EXPECT_GT(facing[t] * dot(n, sub(p, centroid)), 0.0) << "triangle " << t;
  }
  EXPECT_EQ(s.lights[kLightZero].pmf, 0.0f);
  EXPECT_EQ(s.lights[kLightZero].cdf, s.lights[kLightB].cdf);
  double sum = 0;
  for (const DeviceLight& L : s.lights) sum += L.pmf;
  EXPECT_NEAR(sum, 1.0, 1e-6);
}

// (a) light_choose: exact at the cdf steps; over random u the frequencies follow the pmf
// (chi-square), and the light of zero power is never chosen.
TEST(LightSampling, ChoiceFollowsThePmf) {
  const LightScene s = light_scene();
  const DeviceScene d = upload(s);
  ComputeDevice& dev = test_device();
  std::vector<float> u;
  std::vector<int> expect;
  for (int i = 0; i < kLightCount; ++i) {
    if (s.lights[i].pmf <= 0.0f) continue;
    u.push_back(s.lights[i].cdf);  // the step itself belongs to light i
    expect.push_back(i);
    if (i > 0) {
      u.push_back(std::nextafter(s.lights[i].cdf, 0.0f));  // just below: the previous light of nonzero pmf
      int prev = i - 1;
      while (s.lights[prev].pmf <= 0.0f) --prev;
      expect.push_back(prev);
    }
  }
  u.push_back(std::nextafter(1.0f, 0.0f));
  expect.push_back(kLightC);
  cl::Kernel k = make_kernel(program(), "light_choose_eval");
  cl::Buffer ub = dev.upload(u, "u");
  cl::Buffer out = out_buffer<int>(u.size(), "choices");
  set_args(k, d.lights, (cl_uint)s.lights.size(), (cl_int)u.size(), ub, out);
  launch(k, u.size());
  const std::vector<int> got = dev.download<int>(out, u.size(), "choices");
  for (size_t i = 0; i < u.size(); ++i) EXPECT_EQ(got[i], expect[i]) << "u = " << u[i];

  std::vector<double> observed(kLightCount, 0.0), expected(kLightCount, 0.0);
  for (const LightRecord& r : light_run()) observed[(int)r.chosen] += 1.0;
  for (int i = 0; i < kLightCount; ++i) expected[i] = (double)s.lights[i].pmf * kLightSamples;
  EXPECT_EQ(observed[kLightZero], 0.0);
  expect_chi_square_passes(observed, expected, "light choice");
}

// The bins of a triangle light are cones of directions: those from p through the cells of
// an area-uniform grid on the triangle, q(s, b) = p0 + √s (e1 + b (e2 − e1)) with (s, b) in
// ns × nb cells of [0,1]². A direction's bin follows from where its ray meets the
// triangle's plane. A bin's expected count integrates the solid-angle pdf over the cone,
// written over the cell's area with dω = |n·ω|/d² dA, so the integrand is smooth (no cell
// is cut by the triangle's edges).
struct TriangleFrame {
  V3 p0, e1, e2, n;  // n: unit normal of cross(e1, e2)
  double area;
};
TriangleFrame triangle_frame(const LightScene& s, int prim) {
  TriangleFrame f;
  f.p0 = v3(s.positions[3 * prim]);
  f.e1 = sub(v3(s.positions[3 * prim + 1]), f.p0);
  f.e2 = sub(v3(s.positions[3 * prim + 2]), f.p0);
  const V3 c = cross(f.e1, f.e2);
  f.area = 0.5 * norm(c);
  f.n = scale(c, 1.0 / norm(c));
  return f;
}

// (s, b) of the point where the ray p + t w meets the triangle's plane; false when it
// misses the triangle by more than float rounding of w allows.
bool triangle_coordinates(const TriangleFrame& f, V3 p, V3 w, double* s, double* b) {
  const double denom = dot(f.n, w);
  if (denom == 0) return false;
  const double t = dot(f.n, sub(f.p0, p)) / denom;
  if (!(t > 0)) return false;
  const V3 r = sub(sub(scale(w, t), f.p0), scale(p, -1.0));  // q − p0 with q = p + t w
  // r = β1 e1 + β2 e2: solve with the dual basis
  const V3 c = cross(f.e1, f.e2);
  const double cc = dot(c, c);
  const double b1 = dot(cross(r, f.e2), c) / cc, b2 = dot(cross(f.e1, r), c) / cc;
  constexpr double slack = 1e-5;
  if (b1 < -slack || b2 < -slack || b1 + b2 > 1 + slack) return false;
  const double a = std::clamp(b1 + b2, 0.0, 1.0);
  *s = a * a;
  *b = a > 0 ? std::clamp(b2 / (b1 + b2), 0.0, 1.0) : 0.0;
  return true;
}

// light_pdf_triangle · |n·ω|/d² at the midpoints of ns × nb (s, b) cells.
std::vector<float> light_area_density(const LightScene& s, const DeviceScene& d, int prim, int ns, int nb) {
  ComputeDevice& dev = test_device();
  cl::Kernel k = make_kernel(program(), "light_area_density");
  const size_t n = (size_t)ns * nb;
  cl::Buffer out = out_buffer<float>(n, "light area density");
  set_args(k, d.lights, d.prim_light, d.positions, d.triangles, (cl_int)prim, s.p, (cl_int)ns, (cl_int)nb, out);
  launch(k, n);
  return dev.download<float>(out, n, "light area density");
}

// (b), (d) Triangle lights: every sample of A (seen from the front) and of B (two-sided,
// seen from behind) is returned, C (one-sided, seen from behind) returns none; the returned
// pdf equals light_pdf_triangle for the same direction and distance; the sample point is
// p + wi·dist; the directions follow pdf/pmf (chi-square over cones of directions through
// the triangle, expected counts from light_pdf_triangle), and that pdf is the solid-angle
// form of uniform area sampling: pdf · |n·ω|/d² = pmf/area at every point of the triangle,
// so it integrates to pmf over the directions the triangle subtends.
TEST(LightSampling, TriangleDirectionsMatchTheirPdf) {
  const LightScene s = light_scene();
  const DeviceScene d = upload(s);
  const std::vector<LightRecord>& run = light_run();
  const V3 p = v3(s.p);
  long c_returned = 0, c_count = 0;
  for (const LightRecord& r : run)
    if ((int)r.chosen == kLightC) {
      ++c_count;
      c_returned += r.ok != 0.0f;
    }
  EXPECT_GT(c_count, 0);
  EXPECT_EQ(c_returned, 0) << "a one-sided emitter seen from behind gave light samples";

  for (int light : {kLightA, kLightB}) {
    const DeviceLight& L = s.lights[light];
    const std::string name = light == kLightA ? "triangle A (front)" : "triangle B (two-sided, from behind)";
    SCOPED_TRACE(name);
    const TriangleFrame tf = triangle_frame(s, L.prim);
    constexpr int ns = 12, nb = 24, sub_cells = 8;
    std::vector<double> observed(ns * nb + 1, 0.0), expected(ns * nb + 1, 0.0);
    long n = 0, not_ok = 0, pdf_bad = 0, geometry_bad = 0, le_bad = 0;
    double pdf_worst = 0;
    for (const LightRecord& r : run) {
      if ((int)r.chosen != light) continue;
      ++n;
      if (r.ok == 0.0f) {
        ++not_ok;
        continue;
      }
      if (r.delta != 0.0f || !(r.pdf > 0.0f)) ++pdf_bad;
      pdf_worst = std::max(pdf_worst, rel_diff(r.pdf, r.pdf_back));
      if (!rel_close(r.pdf, r.pdf_back, kRelTol)) ++pdf_bad;
      const V3 w{r.wi[0], r.wi[1], r.wi[2]}, q{r.point[0], r.point[1], r.point[2]};
      const V3 miss = sub(sub(q, p), scale(w, r.dist));
      if (norm(miss) > 1e-6 * (1 + r.dist) || std::abs(norm(w) - 1) > 1e-6) ++geometry_bad;
      if (r.Le_first != kConstRadiance || r.Le_last != kConstRadiance) ++le_bad;
      double cs, cb;
      if (!triangle_coordinates(tf, p, w, &cs, &cb)) {
        observed[ns * nb] += 1;  // a direction that does not reach the triangle: none expected
        continue;
      }
      observed[std::min(ns - 1, (int)(cs * ns)) * nb + std::min(nb - 1, (int)(cb * nb))] += 1;
    }
    EXPECT_EQ(not_ok, 0) << "samples that were not returned";
    EXPECT_EQ(pdf_bad, 0) << "ls.pdf differs from light_pdf_triangle by more than " << kRelTol << " (worst "
                          << pdf_worst << ") or is not positive";
    EXPECT_EQ(geometry_bad, 0) << "the sample point is not p + wi·dist";
    EXPECT_EQ(le_bad, 0) << "Le is not the emission spectrum";

    const std::vector<float> density = light_area_density(s, d, L.prim, ns * sub_cells, nb * sub_cells);
    const double uniform = (double)L.pmf / tf.area, cell_area = tf.area / ((double)ns * nb * sub_cells * sub_cells);
    double total = 0, worst = 0;
    for (int a = 0; a < ns * sub_cells; ++a)
      for (int b = 0; b < nb * sub_cells; ++b) {
        const double v = density[(size_t)a * nb * sub_cells + b];
        worst = std::max(worst, rel_diff(v, uniform));
        const double prob = v * cell_area / L.pmf;  // of the cell's cone, given this light
        expected[(a / sub_cells) * nb + b / sub_cells] += prob * n;
        total += prob;
      }
    // float evaluation of d², |n·ω| and the normalisation: a few ulp (observed ~3e-7)
    EXPECT_LT(worst, 2e-6) << "light_pdf_triangle · |n·ω|/d² is not pmf/area everywhere on the triangle";
    EXPECT_NEAR(total, 1.0, 2e-6) << "∫ light_pdf_triangle dω / pmf over the triangle";
    std::cout << "  [area] " << name << ": ∫ pdf/pmf " << std::setprecision(8) << total << std::setprecision(6)
              << ", worst deviation of pdf·|cos|/d² from pmf/area " << worst << ", worst ls.pdf difference "
              << pdf_worst << "\n";
    expect_chi_square_passes(observed, expected, name + " directions");
  }
  // a triangle that is no light has no light pdf
  double plain = 0;
  for (float v : light_area_density(s, d, 3, 16, 16)) plain += std::abs(v);
  EXPECT_EQ(plain, 0.0) << "light_pdf_triangle of a triangle that does not emit";
}

// (c) The environment: uniform over the sphere (chi-square over equal-area bins), pdf =
// pmf/(4π), at infinity.
TEST(LightSampling, EnvironmentIsUniformOverTheSphere) {
  const LightScene s = light_scene();
  const double pdf = s.lights[kLightEnv].pmf / (4 * kPi);
  long chosen = 0;
  for (const LightRecord& r : light_run()) chosen += (int)r.chosen == kLightEnv;
  // 32 × 64 cells, fewer when the sample count is divided (STOKES_TEST_SIZE_DIVISOR): at
  // least about 20 samples a cell
  const int nt = chosen >= 20 * 32 * 64 ? 32 : 8, nphi = 2 * nt;
  std::vector<double> observed(nt * nphi, 0.0);
  long n = 0, bad = 0;
  for (const LightRecord& r : light_run()) {
    if ((int)r.chosen != kLightEnv) continue;
    ++n;
    if (r.ok == 0.0f || r.delta != 0.0f || !std::isinf(r.dist) || !rel_close(r.pdf, pdf, 1e-6) ||
        r.pdf_back != r.pdf || !rel_close(r.Le_first, ramp(s.lambda[0]), 1e-6) ||
        !rel_close(r.Le_last, ramp(s.lambda[kNwl - 1]), 1e-6)) {
      ++bad;
      continue;
    }
    const double x = r.wi[0], y = r.wi[1], z = r.wi[2];
    if (std::abs(std::sqrt(x * x + y * y + z * z) - 1) > 1e-6) ++bad;
    double phi = std::atan2(y, x);
    if (phi < 0) phi += 2 * kPi;
    const int i = std::clamp((int)((1 - z) / 2 * nt), 0, nt - 1);
    observed[i * nphi + std::min(nphi - 1, (int)(phi / (2 * kPi) * nphi))] += 1;
  }
  EXPECT_EQ(bad, 0) << "environment samples with a wrong pdf, distance, radiance or direction";
  std::vector<double> expected(nt * nphi, (double)(n - bad) / (nt * nphi));
  expect_chi_square_passes(observed, expected, "environment directions");
}

// Point light: towards its position at its distance, pdf = pmf (delta), Le = I/d².
TEST(LightSampling, PointLightIsADeltaTowardsItsPosition) {
  const LightScene s = light_scene();
  const DeviceLight& L = s.lights[kLightPoint];
  const V3 to = sub(V3{L.pos[0], L.pos[1], L.pos[2]}, v3(s.p));
  const double dist = norm(to);
  long n = 0;
  for (const LightRecord& r : light_run()) {
    if ((int)r.chosen != kLightPoint) continue;
    ++n;
    ASSERT_EQ(r.ok, 1.0f);
    EXPECT_EQ(r.delta, 1.0f);
    EXPECT_EQ(r.pdf, L.pmf);
    EXPECT_NEAR(r.dist, dist, 1e-6 * dist);
    for (int q = 0; q < 3; ++q) {
      EXPECT_NEAR(r.wi[q], (q == 0 ? to.x : q == 1 ? to.y : to.z) / dist, 1e-6);
      EXPECT_EQ(r.point[q], L.pos[q]);
    }
    EXPECT_NEAR(r.Le_first, ramp(s.lambda[0]) / (dist * dist), 2e-6 * r.Le_first);
    EXPECT_NEAR(r.Le_last, ramp(s.lambda[kNwl - 1]) / (dist * dist), 2e-6 * r.Le_last);
    if (HasFailure()) break;
  }
  EXPECT_GT(n, 0);
}

// (e) For every direction a non-delta light sample gives, the power-heuristic weight of the
// light strategy (shade.cl: power_heuristic(ls.pdf, bsdf pdf)) and of the BSDF strategy
// (sort.cl: power_heuristic(bsdf pdf, light pdf at the hit)) sum to 1. Tolerance: float
// rounding, 3 ulp for each weight (ratio, square, quotient) and 1 for the sum, plus what the
// two light pdfs' own rounding difference δ (relative) moves the weights, at most δ/2
// (|d w/d ln p| = 2 w (1 − w) <= 1/2).
TEST(LightSampling, MisWeightsOfLightAndBsdfSumToOne) {
  long n = 0, both = 0, bad = 0;
  double worst = 0;
  const double ulp = std::ldexp(1.0, -24);
  for (const LightRecord& r : light_run()) {
    if (r.ok == 0.0f || r.delta != 0.0f) continue;
    ++n;
    both += r.bsdf_pdf > 0.0f;
    worst = std::max(worst, std::abs(r.mis_sum - 1.0));
    const double tol = 7 * ulp + 0.5 * rel_diff(r.pdf, r.pdf_back);
    bad += !(std::abs(r.mis_sum - 1.0) <= tol);
  }
  EXPECT_EQ(bad, 0) << "MIS weights that do not sum to 1; worst |sum − 1| = " << worst;
  EXPECT_GT(both, n / 10) << "too few directions where both strategies have density";
  std::cout << "  [mis] " << n << " light samples, " << both << " with BSDF density, worst |sum - 1| " << worst
            << "\n";
}

}  // namespace
}  // namespace stokes

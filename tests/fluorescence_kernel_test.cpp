// The kernels of fluorescence.h on the test device, against the host model
// (ReradiationMatrix::fluorescence) and the tables the host builds for them
// (render/fluorescence_tables.h): the density F, the light-side sampler and its density,
// the crosstalk matrix, and the unbiasedness of the crosstalk estimator.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "device/program.h"
#include "render/scene_tables.h"
#include "spectra/reradiation.h"
#include "support/chi_square.h"
#include "support/device_fixture.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;
constexpr int kN = 8;  // STOKES_NWL of the test kernels (the default)

const BuiltProgram& program() {
  static const BuiltProgram& p =
      kept_to_exit(build_program(test_device(), test::test_kernel_path("fluorescence_tests.cl"), kernel_test_options(kN)));
  return p;
}

// A scene whose tables hold two fluorescent materials: 0 = a dye whose emission overlaps
// its excitation, 1 = the measured HERPICER; lit by D65 (the light shapes the density).
struct Tables {
  std::vector<ReradiationMatrix> matrices;
  SceneTables t;
  cl::Buffer table, materials;
};

const Tables& tables() {
  static const Tables& tb = kept_to_exit([] {
    Tables r;
    r.matrices.push_back(parametric_reradiation(Spectrum::constant(0.2), Spectrum::tabulated({380, 400, 560, 580}, {0, 1, 1, 0}),
                                                Spectrum::tabulated({480, 520, 620, 660}, {0, 1, 1, 0}), 0.9));
    r.matrices.push_back(named_reradiation("bfc450:HERPICER"));
    Scene s;
    for (const ReradiationMatrix& m : r.matrices) {
      Material mat;
      mat.type = MaterialType::kFluorescent;
      mat.reradiation = std::make_shared<ReradiationMatrix>(m);
      mat.reflectance = m.reflectance();
      add_quad(s, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, add_material(s, mat));
    }
    PunctualLight l;
    l.type = LightType::kDirectional;
    l.emission = named_spectrum("D65");
    s.lights.push_back(l);
    r.t = build_scene_tables(s);
    r.table = test_device().upload(r.t.fluorescence, "fluorescence table");
    r.materials = test_device().upload(r.t.materials, "materials");
    return r;
  }());
  return tb;
}

// The light-side density the kernels sample (kernels/fluorescence.h), from the uploaded Q.
struct InverseCdf {
  std::vector<double> Q;
  double pdf(double lambda) const {
    const int M = (int)Q.size() - 1;
    for (int c = 0; c < M; ++c)
      if (lambda >= Q[c] && lambda <= Q[c + 1]) return 1.0 / (M * (Q[c + 1] - Q[c]));
    return 0.0;
  }
  bool reports(double lambda, double reported) const {
    const int M = (int)Q.size() - 1;
    for (int c = 0; c < M; ++c)
      if (lambda >= Q[c] - 1e-4 && lambda <= Q[c + 1] + 1e-4) {
        const double p = 1.0 / (M * (Q[c + 1] - Q[c]));
        if (std::abs(reported - p) <= 1e-4 * p) return true;  // float: q1 − q0 of ~1 nm at ~500 nm
      }
    return false;
  }
};
InverseCdf inverse_cdf(int mat) {
  const Tables& tb = tables();
  const float* block = &tb.t.fluorescence[tb.t.materials[mat].fluo_offset];
  InverseCdf q;
  for (int i = 0; i <= (int)block[3]; ++i) q.Q.push_back(block[4 + i]);
  return q;
}

struct Batches {
  std::vector<float> camera, lambda, pdf, X;
};
Batches light_side_batches(int mat, int count, uint32_t seed, const std::vector<float>& camera_batch) {
  ComputeDevice& dev = test_device();
  const Tables& tb = tables();
  Batches b;
  for (int i = 0; i < count; ++i) b.camera.insert(b.camera.end(), camera_batch.begin(), camera_batch.end());
  cl::Buffer cam = dev.upload(b.camera, "camera batches");
  cl::Buffer lambda = out_buffer<float>((size_t)count * kN, "lambda"), pdf = out_buffer<float>((size_t)count * kN, "pdf");
  cl::Buffer X = out_buffer<float>((size_t)count * kN * kN, "crosstalk");
  cl::Kernel k = make_kernel(program(), "light_side_batches");
  set_args(k, (cl_uint)seed, (cl_int)count, tb.table, tb.materials, (cl_int)mat, cam, lambda, pdf, X);
  launch(k, count);
  b.lambda = dev.download<float>(lambda, (size_t)count * kN, "lambda");
  b.pdf = dev.download<float>(pdf, (size_t)count * kN, "pdf");
  b.X = dev.download<float>(X, (size_t)count * kN * kN, "crosstalk");
  return b;
}

TEST(FluorescenceKernels, DensityMatchesTheHostModel) {
  ComputeDevice& dev = test_device();
  const Tables& tb = tables();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> ux(280.0f, 800.0f), uo(280.0f, 850.0f);
  for (int mat = 0; mat < 2; ++mat) {
    const int n = 20000;
    std::vector<float> lx(n), lo(n);
    for (int i = 0; i < n; ++i) {
      lx[i] = ux(rng);
      lo[i] = i % 4 == 0 ? lx[i] - 3.0f : uo(rng);  // a quarter below the excitation
    }
    cl::Buffer bx = dev.upload(lx, "lx"), bo = dev.upload(lo, "lo"), out = out_buffer<float>(n, "F");
    cl::Kernel k = make_kernel(program(), "fluorescence_eval");
    set_args(k, (cl_int)n, tb.table, tb.materials, (cl_int)mat, bx, bo, out);
    launch(k, n);
    const std::vector<float> F = dev.download<float>(out, n, "F");
    double peak = 0.0;
    for (int i = 0; i < n; ++i) peak = std::max(peak, tb.matrices[mat].fluorescence(lx[i], lo[i]));
    ASSERT_GT(peak, 0.0);
    int nonzero = 0;
    for (int i = 0; i < n; ++i) {
      const double host = tb.matrices[mat].fluorescence(lx[i], lo[i]);
      if (lo[i] <= lx[i]) ASSERT_EQ(F[i], 0.0f) << "anti-Stokes " << lx[i] << " -> " << lo[i];
      // float interpolation weights: t = (λ − lo)/step in float is off by up to ulp(λ)/step
      // ≈ 6e-6 at 10 nm steps, and F changes by at most the peak over one step, so per axis
      // the error is ≤ 6e-6 · peak; with the float matrix entries, < 2e-5 · peak
      EXPECT_NEAR(F[i], host, 2e-5 * peak) << "material " << mat << ": " << lx[i] << " -> " << lo[i];
      nonzero += F[i] > 0.0f;
    }
    EXPECT_GT(nonzero, n / 20);
  }
}

TEST(FluorescenceKernels, LightSideSamplerMatchesTheDensityItReports) {
  for (int mat = 0; mat < 2; ++mat) {
    const InverseCdf q = inverse_cdf(mat);
    const int count = 40000;
    const Batches b = light_side_batches(mat, count, 11 + mat, std::vector<float>(kN, 600.0f));
    // every lane of every batch: a uniformly chosen lane has the density p itself
    const double lo = SPECTRUM_LAMBDA_MIN, hi = SPECTRUM_LAMBDA_MAX;
    const int bins = 265;  // 2 nm
    std::vector<double> observed(bins, 0.0), expected(bins, 0.0);
    for (size_t i = 0; i < b.lambda.size(); ++i) {
      const double l = b.lambda[i];
      ASSERT_TRUE(l >= q.Q.front() && l <= q.Q.back()) << l;
      const double p = q.pdf(l);
      ASSERT_GT(p, 0.0);
      // the density of the u cell the sample came from (at a cell edge, where float
      // rounding may put the sample, either neighbour's)
      EXPECT_TRUE(q.reports(l, b.pdf[i])) << "reported density " << b.pdf[i] << " at " << l << ", expected " << p;
      observed[std::min(bins - 1, (int)((l - lo) / (hi - lo) * bins))] += 1.0;
    }
    const int sub = 40;
    for (int c = 0; c < bins * sub; ++c) {
      const double l = lo + (c + 0.5) * (hi - lo) / (bins * sub);
      expected[c / sub] += q.pdf(l) * (hi - lo) / (bins * sub) * (double)b.lambda.size();
    }
    // the lanes of a batch are stratified, not independent: chi-square of lane 0 alone
    // (independent across batches, density N p on the first stratum) would need the
    // strata; instead compare all lanes, whose counts are less variable than independent
    // ones (stratification), so the test is conservative
    const ChiSquare c = chi_square(observed, expected);
    ASSERT_TRUE(c.problem.empty()) << c.problem;
    EXPECT_GE(c.p_value, 1e-4) << "material " << mat << ": chi2 " << c.statistic << " dof " << c.dof;
    // the designed support: every excitation wavelength that re-emits has density > 0
    const ReradiationMatrix& m = tables().matrices[mat];
    for (double l = 300.5; l < 780; l += 1.0)
      if (m.fluorescent_energy(l) > 1e-9) EXPECT_GT(q.pdf(l), 0.0) << "no light-side density at " << l << " nm";
  }
}

// E[Σ_j X_aj L(λ'_j)] = ∫ F(λ' → λ_a) L(λ') dλ' for every camera lane a: the crosstalk
// estimator converges to the continuous integral (here with L = D65).
TEST(FluorescenceKernels, CrosstalkEstimatesTheContinuousIntegral) {
  const Spectrum L = named_spectrum("D65");
  for (int mat = 0; mat < 2; ++mat) {
    const ReradiationMatrix& m = tables().matrices[mat];
    const std::vector<float> camera{505.0f, 530.0f, 555.0f, 580.0f, 605.0f, 630.0f, 655.0f, 700.0f};
    const int count = 20000;
    const Batches b = light_side_batches(mat, count, 31 + mat, camera);
    double peak = 0.0;  // the largest F (per nm)
    for (size_t o = 0; o < m.emission_nm.size(); ++o)
      for (size_t i = 0; i < m.excitation_nm.size(); ++i)
        if (m.emission_nm[o] > m.excitation_nm[i]) peak = std::max(peak, m.at(o, i) / m.step_nm());
    for (int a = 0; a < kN; ++a) {
      double s1 = 0.0, s2 = 0.0;
      for (int i = 0; i < count; ++i) {
        double v = 0.0;
        for (int j = 0; j < kN; ++j) {
          const size_t at = ((size_t)i * kN + a) * kN + j;
          const float lx = b.lambda[(size_t)i * kN + j];
          // X is F over N p (F within the float bound of DensityMatchesTheHostModel)
          const double w = 1.0 / (kN * b.pdf[(size_t)i * kN + j]);
          const double expect_x = m.fluorescence(lx, camera[a]) * w;
          ASSERT_NEAR(b.X[at], expect_x, 2e-5 * peak * w + 1e-6 * expect_x) << "X at lane " << a << "," << j;
          v += b.X[at] * L(lx);
        }
        s1 += v;
        s2 += v * v;
      }
      const double mean = s1 / count, se = std::sqrt(std::max(0.0, s2 / count - mean * mean) / (count - 1));
      double integral = 0.0;
      for (double lx = 280.025; lx < camera[a]; lx += 0.05) integral += m.fluorescence(lx, camera[a]) * L(lx) * 0.05;
      EXPECT_NEAR(mean, integral, 3 * se + 1e-4 * integral) << "material " << mat << " camera " << camera[a] << " nm";
    }
  }
}

}  // namespace
}  // namespace stokes

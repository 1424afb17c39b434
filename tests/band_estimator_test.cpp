// The spectral bands' estimator (kernels/accumulate.cl, host/film/band_estimator.h): the
// ratio of each band's weighted radiance to its accumulated wavelength weight, so that a
// spectrum flat over a band is exact at any sample count and a varying one converges to
// its band averages (docs/rendering.md, "Spectral bands"); the coverage recovers the
// unbiased estimate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "film/band_estimator.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;

RenderSettings small(int w, int h, uint32_t max_depth) {
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.max_depth = max_depth;
  rs.seed = 7;
  return rs;
}

FilmImage render(const Scene& s, const RenderSettings& rs, int spp) {
  Renderer r(test_device(), s, rs);
  for (int i = 0; i < spp; ++i) r.render_pass();
  return r.film();
}

// ---- rendered ---------------------------------------------------------------------------

// Every band of every pixel within float precision of `expected`.
void expect_every_band(const FilmImage& f, double expected, const char* what) {
  const int nb = f.bands.count();
  size_t off = 0;
  double worst = 0;
  for (size_t p = 0; p < f.pixel_count(); ++p)
    for (int b = 0; b < nb; ++b) {
      const double err = std::fabs(f.s0[p * nb + b] - expected) / expected;
      worst = std::max(worst, err);
      off += err > 2e-6;
    }
  EXPECT_EQ(off, 0u) << what << ": " << off << " of " << f.pixel_count() * nb
                     << " band values off by more than 2e-6 (relative; worst " << worst << ")";
}

TEST(BandEstimator, FlatEmitterIsExactInEveryBandAt4Spp) {
  // the emitter fills the view: every sample of every pixel sees radiance 2.5 at every
  // wavelength
  Scene s;
  add_quad(s, {-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}, add_material(s, emitter(Spectrum::constant(2.5))));
  s.camera = look_at({0, 0, 3}, {0, 0, 0}, 0.5f);
  const FilmImage f = render(s, small(16, 16, 0), 4);
  expect_every_band(f, 2.5, "flat emitter, 4 spp");
}

TEST(BandEstimator, UniformEnvironmentFurnaceIsExactInEveryBandAt4Spp) {
  // a constant environment of radiance 1 all round the camera (the white sphere is behind
  // it): every camera ray escapes and brings 1 at every wavelength
  Scene s;
  add_sphere(s, glm::vec3(0.0f, 0.0f, 6.0f), 1.0f, 12, 6, add_material(s, diffuse(1.0)));
  s.environment = Spectrum::constant(1.0);
  s.camera = look_at({0, 0, 0}, {0, 0, -1}, 1.2f);
  const FilmImage f = render(s, small(16, 16, 8), 4);
  expect_every_band(f, 1.0, "uniform environment, 4 spp");
}

TEST(BandEstimator, VaryingEmitterConvergesToItsBandAverages) {
  // a smooth spectrum with structure at the bands' scale: 1 + 0.6 sin(2π (λ − 360) / 160),
  // tabulated every 2 nm; each band's pixel mean (over independent pixels) against its
  // exact band average within 3 standard errors, at several sample counts
  const Spectrum e = Spectrum::sampled(360, 830, 2, [](double l) {
    return 1.0 + 0.6 * std::sin(2.0 * 3.14159265358979 * (l - 360.0) / 160.0);
  });
  Scene s;
  add_quad(s, {-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}, add_material(s, emitter(e)));
  s.camera = look_at({0, 0, 3}, {0, 0, 0}, 0.5f);
  const RenderSettings rs = small(32, 32, 0);
  Renderer r(test_device(), s, rs);
  int done = 0;
  for (int spp : {128, 512, 2048}) {
    for (; done < spp; ++done) r.render_pass();
    const FilmImage f = r.film();
    const int nb = f.bands.count();
    for (int b = 0; b < nb; ++b) {
      const double exact = e.integral(f.bands.lo(b), f.bands.hi(b)) / (f.bands.hi(b) - f.bands.lo(b));
      std::vector<double> v;
      for (size_t p = 0; p < f.pixel_count(); ++p) v.push_back(f.s0[p * nb + b]);
      const RegionEstimate est = region_estimate(v);
      EXPECT_NEAR(est.mean, exact, 3 * est.se + 1e-6 * exact)
          << spp << " spp, band " << f.bands.centre(b) << " nm (se " << est.se << ")";
      EXPECT_GT(*std::min_element(v.begin(), v.end()), 0.0) << spp << " spp, band " << f.bands.centre(b);
    }
  }
}

TEST(BandEstimator, CoverageRecoversTheUnbiasedEstimate) {
  // s0 × band_coverage = Σ w_k L_k / (n Δ), the per-sample unbiased band estimate: at a low
  // sample count, where the ratio is biased and bands are filled, it is within 3 standard
  // errors of the exact band averages in every band, and the coverage's mean is 1
  const Spectrum e = Spectrum::sampled(360, 830, 2, [](double l) {
    return 1.0 + 0.6 * std::sin(2.0 * 3.14159265358979 * (l - 360.0) / 160.0);
  });
  Scene s;
  add_quad(s, {-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}, add_material(s, emitter(e)));
  s.camera = look_at({0, 0, 3}, {0, 0, 0}, 0.5f);
  const FilmImage f = render(s, small(32, 32, 0), 8);
  const int nb = f.bands.count();
  ASSERT_EQ(f.band_coverage.size(), f.s0.size());
  const std::vector<double> u = unbiased_bands(f.s0, f);
  for (int b = 0; b < nb; ++b) {
    const double exact = e.integral(f.bands.lo(b), f.bands.hi(b)) / (f.bands.hi(b) - f.bands.lo(b));
    std::vector<double> v, c;
    for (size_t p = 0; p < f.pixel_count(); ++p) {
      v.push_back(u[p * nb + b]);
      c.push_back(f.band_coverage[p * nb + b]);
    }
    const RegionEstimate est = region_estimate(v), cov = region_estimate(c);
    EXPECT_NEAR(est.mean, exact, 3 * est.se) << "band " << f.bands.centre(b) << " nm";
    EXPECT_NEAR(cov.mean, 1.0, 3 * cov.se) << "band " << f.bands.centre(b) << " nm";
  }
}

TEST(BandEstimator, StokesRowsShareTheWeights) {
  // a unit emitter seen through a horizontal polarising sheet (--stokes; stokes_output_test's
  // configuration): S0 and S1 are exact in every band at 2 spp (0.5 each, every row's sums
  // divided by the same lanes' weights), S2 and S3 0
  Material pol;
  pol.type = MaterialType::kPolarizer;
  pol.axis = glm::vec3(1.0f, 0.0f, 0.0f);
  RenderSettings rs;
  rs.width = rs.height = 10;
  rs.max_depth = 8;
  rs.stokes = true;
  Renderer r(test_device(), sheets_scene({pol}), rs);
  for (int i = 0; i < 2; ++i) r.render_pass();
  ExrLayers layers;
  const FilmImage f = r.film(&layers);
  expect_every_band(f, 0.5, "S0 through a polariser, 2 spp");
  FilmImage s1 = f;
  s1.s0 = layers.stokes[0];
  expect_every_band(s1, 0.5, "S1 through a polariser, 2 spp");
  for (int c = 1; c < 3; ++c)
    for (float v : layers.stokes[size_t(c)]) ASSERT_NEAR(v, 0.0f, 1e-6f) << "S" << c + 1;
}

}  // namespace
}  // namespace stokes

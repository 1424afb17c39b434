// Tests of the host spectra module: tabulated spectra, CSV loading, Planck, named data
// (illuminants, CMFs, metals, glasses), colorimetry and the sigmoid-polynomial RGB uplift.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"
#include "support/expect_error.h"
#include "spectra/colour.h"
#include "spectra/spectrum.h"

namespace stokes {
namespace {

using test::input_error_message;

// Runs `f`, expects an InputError and returns its message ("" and a failure otherwise).

#define EXPECT_CONTAINS(haystack, needle)                                                   \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos)                         \
      << "message '" << (haystack) << "' does not mention '" << (needle) << "'"

// Writes `text` to a fresh file in the test's temporary directory.
std::string write_temp_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "stokes_spectra_test_" + name;
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

// ---- Spectrum --------------------------------------------------------------------------

// The piecewise-linear test spectrum 400 → 1, 500 → 3, 600 → 2.
Spectrum three_point() { return Spectrum::tabulated({400, 500, 600}, {1, 3, 2}); }

// Results below only suffer rounding of a handful of operations on O(1000) numbers.
constexpr double kExact = 1e-12;

TEST(Spectrum, DefaultIsZeroEverywhere) {
  Spectrum s;
  EXPECT_TRUE(s.is_constant());
  EXPECT_EQ(s(300), 0.0);
  EXPECT_EQ(s(1e6), 0.0);
  EXPECT_EQ(s.integral(300, 800), 0.0);
}

TEST(Spectrum, ConstantEvaluatesEverywhereAndIntegratesToValueTimesWidth) {
  Spectrum s = Spectrum::constant(0.25);
  EXPECT_TRUE(s.is_constant());
  EXPECT_TRUE(s.wavelengths().empty());
  EXPECT_EQ(s(100), 0.25);
  EXPECT_EQ(s(900), 0.25);
  EXPECT_NEAR(s.integral(360, 830), 0.25 * 470, kExact);
  EXPECT_EQ(s.min_value(), 0.25);
  EXPECT_EQ(s.max_value(), 0.25);
  EXPECT_EQ(s.scaled(4)(555), 1.0);
}

TEST(Spectrum, TabulatedInterpolatesLinearlyBetweenSamples) {
  Spectrum s = three_point();
  EXPECT_FALSE(s.is_constant());
  EXPECT_EQ(s(400), 1.0);
  EXPECT_EQ(s(500), 3.0);
  EXPECT_EQ(s(600), 2.0);
  EXPECT_NEAR(s(450), 2.0, kExact);
  EXPECT_NEAR(s(425), 1.5, kExact);
  EXPECT_NEAR(s(550), 2.5, kExact);
  EXPECT_NEAR(s(590), 2.1, kExact);
  EXPECT_EQ(s.min_value(), 1.0);
  EXPECT_EQ(s.max_value(), 3.0);
  EXPECT_NEAR(s.scaled(-2)(450), -4.0, kExact);
}

TEST(Spectrum, TabulatedHoldsEndValuesOutsideItsSamples) {
  Spectrum s = three_point();
  EXPECT_EQ(s(399.999), 1.0);
  EXPECT_EQ(s(0), 1.0);
  EXPECT_EQ(s(-1e9), 1.0);
  EXPECT_EQ(s(600.001), 2.0);
  EXPECT_EQ(s(1e9), 2.0);
}

TEST(Spectrum, IntegralIsExactForThePiecewiseLinearFunction) {
  Spectrum s = three_point();
  // Trapezoids: ½·100·(1+3) + ½·100·(3+2) = 200 + 250.
  EXPECT_NEAR(s.integral(400, 600), 450.0, kExact);
  // Inside one segment: f(410) = 1.2, f(420) = 1.4.
  EXPECT_NEAR(s.integral(410, 420), 13.0, kExact);
  // Across the middle sample: ½·50·(2+3) + ½·50·(3+2.5).
  EXPECT_NEAR(s.integral(450, 550), 125.0 + 137.5, kExact);
  // Partly and wholly outside: the constant ends count.
  EXPECT_NEAR(s.integral(300, 700), 100 * 1.0 + 450.0 + 100 * 2.0, kExact);
  EXPECT_NEAR(s.integral(350, 450), 50 * 1.0 + 75.0, kExact);
  EXPECT_NEAR(s.integral(100, 200), 100.0, kExact);
  EXPECT_NEAR(s.integral(700, 750), 100.0, kExact);
  // Empty and reversed intervals.
  EXPECT_EQ(s.integral(480, 480), 0.0);
  EXPECT_NEAR(s.integral(600, 400), -450.0, kExact);
}

TEST(Spectrum, IntegralAgreesWithFineTrapezoidSumOnIrregularGrid) {
  // An independent check: the trapezoid rule on a grid that contains every sample point
  // is exact for a piecewise-linear function, so it must match integral() to rounding.
  std::vector<double> wl = {301.5, 333.25, 400, 401, 512.75, 640, 777.7, 829.9};
  std::vector<double> v = {0.3, -0.2, 1.7, 1.65, 0.0, 2.5, 2.5, 0.1};
  Spectrum s = Spectrum::tabulated(wl, v);
  const double lo = 250, hi = 900;
  std::vector<double> grid = wl;
  for (double l = lo; l <= hi; l += 0.5) grid.push_back(l);
  std::sort(grid.begin(), grid.end());
  double sum = 0;
  for (size_t i = 1; i < grid.size(); ++i)
    sum += 0.5 * (s(grid[i - 1]) + s(grid[i])) * (grid[i] - grid[i - 1]);
  EXPECT_NEAR(s.integral(lo, hi), sum, 1e-9 * std::fabs(sum));
}

TEST(Spectrum, SampledTakesEveryStepIncludingTheEnd) {
  Spectrum s = Spectrum::sampled(300, 830, 10, [](double l) { return l / 100; });
  ASSERT_EQ(s.wavelengths().size(), 54u);
  EXPECT_EQ(s.wavelengths().front(), 300.0);
  EXPECT_EQ(s.wavelengths().back(), 830.0);
  EXPECT_NEAR(s(555), 5.55, kExact);
}

TEST(SpectrumErrors, SizeMismatchThrowsNamingBothSizes) {
  std::string msg = input_error_message([] { Spectrum::tabulated({400, 500, 600}, {1, 2}); });
  EXPECT_CONTAINS(msg, "3 wavelengths");
  EXPECT_CONTAINS(msg, "2 values");
}

TEST(SpectrumErrors, FewerThanTwoSamplesThrows) {
  EXPECT_CONTAINS(input_error_message([] { Spectrum::tabulated({500}, {1}); }), "at least 2");
  EXPECT_CONTAINS(input_error_message([] { Spectrum::tabulated({}, {}); }), "at least 2");
}

TEST(SpectrumErrors, NonIncreasingWavelengthsThrowNamingTheSample) {
  std::string msg =
      input_error_message([] { Spectrum::tabulated({400, 500, 450, 600}, {1, 2, 3, 4}); });
  EXPECT_CONTAINS(msg, "strictly increasing");
  EXPECT_CONTAINS(msg, "450");
  // Repeated wavelengths are not strictly increasing either.
  EXPECT_CONTAINS(input_error_message([] { Spectrum::tabulated({400, 400}, {1, 2}); }),
                  "strictly increasing");
}

TEST(SpectrumErrors, NonFiniteValuesAndWavelengthsThrow) {
  const double nan = std::nan("");
  const double inf = HUGE_VAL;
  EXPECT_CONTAINS(input_error_message([&] { Spectrum::tabulated({400, 500}, {1, nan}); }),
                  "not finite");
  EXPECT_CONTAINS(input_error_message([&] { Spectrum::tabulated({400, nan}, {1, 2}); }),
                  "not finite");
  EXPECT_CONTAINS(input_error_message([&] { Spectrum::tabulated({400, inf}, {1, 2}); }),
                  "not finite");
  EXPECT_CONTAINS(input_error_message([&] { Spectrum::constant(nan); }), "not finite");
}

TEST(SpectrumErrors, NegativeValuesAreAllowed) {
  EXPECT_NO_THROW(Spectrum::tabulated({400, 500}, {-1, 2}));
}

// ---- CSV files --------------------------------------------------------------------------

TEST(SpectrumCsv, ReadsCommentsHeaderExtraColumnsAndCrlf) {
  const std::string path = write_temp_file(
      "good.csv",
      "# a comment\r\n# another\r\nlambda_nm, value, other\r\n\r\n400, 0.5, 7\r\n"
      "500,1.5,8\r\n  600 ,2.5e0, 9\r\n");
  Spectrum s = load_spectrum_csv(path);
  ASSERT_EQ(s.wavelengths().size(), 3u);
  EXPECT_EQ(s(500), 1.5);
  EXPECT_EQ(s(600), 2.5);
  Spectrum other = load_spectrum_csv(path, 2);
  EXPECT_EQ(other(400), 7.0);
}

TEST(SpectrumCsv, ReadsAFileWithoutHeader) {
  Spectrum s = load_spectrum_csv(write_temp_file("noheader.csv", "400,1\n500,2\n"));
  EXPECT_NEAR(s(450), 1.5, kExact);
}

TEST(SpectrumCsv, MalformedNumberNamesFileAndLine) {
  const std::string path =
      write_temp_file("badnum.csv", "# c\nlambda_nm,value\n400,1\n500,abc\n600,3\n");
  std::string msg = input_error_message([&] { load_spectrum_csv(path); });
  EXPECT_CONTAINS(msg, path + ":4:");
  EXPECT_CONTAINS(msg, "abc");
}

TEST(SpectrumCsv, NanInFileIsRejected) {
  const std::string path = write_temp_file("nan.csv", "lambda_nm,value\n400,1\n500,nan\n");
  EXPECT_CONTAINS(input_error_message([&] { load_spectrum_csv(path); }), path + ":3:");
}

TEST(SpectrumCsv, DecreasingWavelengthNamesFileAndLine) {
  const std::string path =
      write_temp_file("decreasing.csv", "lambda_nm,value\n400,1\n500,2\n450,3\n");
  std::string msg = input_error_message([&] { load_spectrum_csv(path); });
  EXPECT_CONTAINS(msg, path + ":4:");
  EXPECT_CONTAINS(msg, "does not increase");
}

TEST(SpectrumCsv, MissingColumnNamesFileAndLine) {
  const std::string path = write_temp_file("short.csv", "400,1,2\n500,2\n");
  std::string msg = input_error_message([&] { load_spectrum_csv(path, 2); });
  EXPECT_CONTAINS(msg, path + ":2:");
}

TEST(SpectrumCsv, MissingFileAndEmptyFileAreNamed) {
  const std::string missing = ::testing::TempDir() + "stokes_no_such_file.csv";
  EXPECT_CONTAINS(input_error_message([&] { load_spectrum_csv(missing); }), missing);
  const std::string empty = write_temp_file("empty.csv", "# only a comment\nlambda,value\n");
  EXPECT_CONTAINS(input_error_message([&] { load_spectrum_csv(empty); }), empty);
  const std::string one = write_temp_file("one.csv", "400,1\n");
  EXPECT_CONTAINS(input_error_message([&] { load_spectrum_csv(one); }), one);
}

// ---- Planck -----------------------------------------------------------------------------

// Planck's law written out independently of the implementation (exp − 1, not expm1),
// SI 2019 exact constants; per metre of wavelength, converted to per nm.
double planck_reference(double lambda_nm, double kelvin) {
  const double h = 6.62607015e-34, c = 299792458.0, kb = 1.380649e-23;
  const double l = lambda_nm * 1e-9;
  const double per_metre = 2 * h * c * c / std::pow(l, 5) / (std::exp(h * c / (l * kb * kelvin)) - 1);
  return per_metre * 1e-9;
}

TEST(Planck, MatchesTheFormulaAtSeveralPoints) {
  const double points[][2] = {{500, 5000}, {300, 3000}, {560, 6504}, {830, 1000},
                              {10000, 300}, {400, 20000}};
  for (const auto& p : points) {
    const double expected = planck_reference(p[0], p[1]);
    // Same mathematics, different operation order: agreement to ~1e-15 relative; the
    // 1e-12 bound leaves room for exp vs expm1 at small h c / λ k T.
    EXPECT_NEAR(planck_radiance(p[0], p[1]), expected, 1e-12 * expected)
        << p[0] << " nm, " << p[1] << " K";
  }
  // Order of magnitude sanity from the textbook value: the Sun-like 5000 K body at
  // 500 nm radiates ≈ 1.21e13 W m⁻² sr⁻¹ m⁻¹ = 1.21e4 W m⁻² sr⁻¹ nm⁻¹.
  EXPECT_NEAR(planck_radiance(500, 5000), 1.2098e4, 0.001e4);
}

TEST(Planck, PeakFollowsWiensDisplacementLaw) {
  const double b_nm_kelvin = 2.897771955e6;  // CODATA 2018 Wien wavelength constant
  for (double kelvin : {2000.0, 3000.0, 5778.0, 10000.0}) {
    // Golden-section search for the maximum in ±30 % of the expected peak.
    const double expected = b_nm_kelvin / kelvin;
    double a = 0.7 * expected, b = 1.3 * expected;
    const double g = (std::sqrt(5.0) - 1) / 2;
    for (int i = 0; i < 200 && b - a > 1e-9 * expected; ++i) {
      const double c = b - g * (b - a), d = a + g * (b - a);
      if (planck_radiance(c, kelvin) > planck_radiance(d, kelvin)) b = d;
      else a = c;
    }
    // The flat top limits the search to ~√ε relative (1e-8); b is given to 10 digits.
    EXPECT_NEAR(0.5 * (a + b), expected, 1e-7 * expected) << kelvin << " K";
  }
}

TEST(Planck, NonPositiveTemperatureOrWavelengthThrows) {
  EXPECT_CONTAINS(input_error_message([] { planck_radiance(500, 0); }), "temperature");
  EXPECT_CONTAINS(input_error_message([] { planck_radiance(500, -10); }), "temperature");
  EXPECT_CONTAINS(input_error_message([] { planck_radiance(0, 5000); }), "wavelength");
  EXPECT_CONTAINS(input_error_message([] { blackbody_spectrum(0); }), "temperature");
  EXPECT_CONTAINS(input_error_message([] { blackbody_spectrum(std::nan("")); }), "temperature");
}

TEST(Planck, BlackbodySpectrumIsNormalisedAt560nmOn1nmGrid) {
  for (double kelvin : {1000.0, 2856.0, 6504.0, 20000.0}) {
    Spectrum s = blackbody_spectrum(kelvin);
    ASSERT_EQ(s.wavelengths().size(), 531u);
    EXPECT_EQ(s.wavelengths().front(), 300.0);
    EXPECT_EQ(s.wavelengths().back(), 830.0);
    EXPECT_NEAR(s(560), 1.0, 1e-15);
    for (double l : {300.0, 450.0, 700.0, 830.0}) {
      const double expected = planck_reference(l, kelvin) / planck_reference(560, kelvin);
      EXPECT_NEAR(s(l), expected, 1e-12 * expected) << l << " nm, " << kelvin << " K";
    }
  }
}

TEST(Planck, BlackbodyStaysFiniteAtLowTemperatureOrRefuses) {
  // 100 K: B(300 nm)/B(560 nm) ≈ e^-220, far below anything the renderer resolves, but
  // the normalisation must not become 0/0.
  Spectrum cold = blackbody_spectrum(100);
  EXPECT_TRUE(std::isfinite(cold.max_value()));
  EXPECT_NEAR(cold(560), 1.0, 1e-15);
  EXPECT_LT(cold(300), 1e-90);
  // 1 K: B(830)/B(560) = e^{+8400}, not representable: an error, not an infinity.
  EXPECT_CONTAINS(input_error_message([] { blackbody_spectrum(1); }), "too low");
}

// ---- named data -------------------------------------------------------------------------

TEST(NamedSpectra, IlluminantsAreOneAt560nm) {
  Spectrum d65 = named_spectrum("D65");
  EXPECT_NEAR(d65(560), 1.0, 1e-15);
  EXPECT_NEAR(d65(500), 1.093540, 1e-12);  // table 109.3540
  EXPECT_NEAR(d65(300), 0.000341, 1e-12);  // table 0.0341
  EXPECT_EQ(d65.wavelengths().front(), 300.0);
  EXPECT_EQ(d65.wavelengths().back(), 830.0);
  Spectrum a = named_spectrum("A");
  EXPECT_NEAR(a(560), 1.0, 1e-15);
  EXPECT_NEAR(a(300), 0.00930483, 1e-12);  // table 0.930483
  // A is a 2848 K Planckian with c2 = 1.435e-2 m K: check the shape at 800 nm from the
  // table's defining formula.
  const double c2 = 1.435e7;  // nm K
  const double expected = std::pow(560.0 / 800, 5) * (std::exp(c2 / (2848 * 560.0)) - 1) /
                          (std::exp(c2 / (2848 * 800.0)) - 1);
  EXPECT_NEAR(a(800), expected, 1e-8);  // table printed to 6 decimals of the /100 value
}

TEST(NamedSpectra, EqualEnergyIsOneEverywhere) {
  Spectrum e = named_spectrum("E");
  EXPECT_TRUE(e.is_constant());
  EXPECT_EQ(e(380), 1.0);
  EXPECT_EQ(e(780), 1.0);
}

TEST(NamedSpectra, CieColourMatchingFunctions) {
  EXPECT_EQ(named_spectrum("cie1931-y")(555), 1.0);
  // CIE 15:2004 table values (data/cie1931_2deg.csv), read exactly at sample points.
  EXPECT_NEAR(named_spectrum("cie1931-x")(600), 1.0622, 1e-12);
  EXPECT_NEAR(named_spectrum("cie1931-z")(450), 1.77211, 1e-12);
  const CieObserver& obs = cie1931();
  EXPECT_EQ(obs.y.wavelengths().size(), 471u);
  // data/README.md: sum of y_bar at 1 nm = 106.856917.
  EXPECT_NEAR(obs.y_integral, 106.856917, 1e-6);
}

TEST(NamedSpectra, EveryListedNameLoads) {
  for (const std::string& name : named_spectrum_names()) {
    Spectrum s = named_spectrum(name);
    EXPECT_TRUE(std::isfinite(s(550))) << name;
  }
}

TEST(NamedSpectra, UnknownNameThrowsListingKnownNames) {
  std::string msg = input_error_message([] { named_spectrum("D66"); });
  EXPECT_CONTAINS(msg, "'D66'");
  for (const std::string& name : named_spectrum_names()) EXPECT_CONTAINS(msg, name);
  EXPECT_CONTAINS(input_error_message([] { named_spectrum("metal-Pb-eta"); }), "metal-Au-k");
}

// Normal-incidence reflectance of a conductor, ((n−1)² + k²) / ((n+1)² + k²).
double normal_reflectance(double n, double k) {
  return ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
}

TEST(NamedMetals, GoldIsPlausibleAt600nm) {
  ComplexIor au = named_metal("Au");
  // Johnson & Christy 1972 and Palik give n ≈ 0.2–0.25, k ≈ 2.9–3.1 near 600 nm.
  EXPECT_GT(au.eta(600), 0.15);
  EXPECT_LT(au.eta(600), 0.35);
  EXPECT_GT(au.k(600), 2.8);
  EXPECT_LT(au.k(600), 3.2);
  // Gold is yellow: it reflects red far better than blue (≈ 0.9 vs ≈ 0.4).
  EXPECT_GT(normal_reflectance(au.eta(650), au.k(650)), 0.9);
  EXPECT_LT(normal_reflectance(au.eta(450), au.k(450)), 0.45);
  // It is the same data as the named spectra, a table sample read exactly.
  EXPECT_EQ(named_spectrum("metal-Au-eta")(590.400818), 0.236);
  EXPECT_EQ(named_spectrum("metal-Au-k")(590.400818), 2.97);
}

TEST(NamedMetals, AllMetalsLoadWithPositiveConstantsOverTheVisible) {
  for (const std::string& m : named_metal_names()) {
    ComplexIor ior = named_metal(m);
    for (double l = 360; l <= 830; l += 5) {
      EXPECT_GT(ior.eta(l), 0.0) << m << " " << l;
      EXPECT_GT(ior.k(l), 0.0) << m << " " << l;
    }
    // Every one of these is a good mirror in the red.
    EXPECT_GT(normal_reflectance(ior.eta(700), ior.k(700)), 0.6) << m;
  }
  EXPECT_EQ(named_metal_names().size(), 5u);
}

TEST(NamedMetals, UnknownMetalThrowsListingKnownMetals) {
  std::string msg = input_error_message([] { named_metal("Pb"); });
  EXPECT_CONTAINS(msg, "'Pb'");
  for (const std::string& m : named_metal_names()) EXPECT_CONTAINS(msg, m);
}

// Fraunhofer lines: d (He) 587.5618, F (H) 486.1327, C (H) 656.2725 nm.
constexpr double kLineD = 587.5618, kLineF = 486.1327, kLineC = 656.2725;

TEST(NamedGlasses, RefractiveIndicesMatchCatalogue) {
  // Catalogue nd is given to 5 decimals; the Sellmeier fit reproduces it to < 1e-5.
  EXPECT_NEAR(named_glass("N-BK7").ior(kLineD), 1.5168, 1e-4);
  EXPECT_NEAR(named_glass("N-BK7").ior(kLineD), 1.51680, 1e-5);
  EXPECT_NEAR(named_glass("N-SF11").ior(kLineD), 1.78472, 1e-5);
  EXPECT_NEAR(named_glass("N-SF66").ior(kLineD), 1.92286, 1e-5);
  EXPECT_NEAR(named_glass("fused-silica").ior(587.6), 1.4585, 1e-4);
  EXPECT_NEAR(named_glass("fused_silica_Malitson").ior(kLineD), 1.45846, 1e-5);
}

TEST(NamedGlasses, AbbeNumberOfNBK7) {
  // Vd = (nd − 1) / (nF − nC) = 64.17 (catalogue, 2 decimals): checks the dispersion,
  // not just one index.
  Sellmeier g = named_glass("N-BK7");
  const double vd = (g.ior(kLineD) - 1) / (g.ior(kLineF) - g.ior(kLineC));
  EXPECT_NEAR(vd, 64.17, 0.01);
}

TEST(NamedGlasses, EveryListedGlassIsNormallyDispersive) {
  const std::vector<std::string> names = named_glass_names();
  EXPECT_GE(names.size(), 9u);
  for (const std::string& name : names) {
    Sellmeier g = named_glass(name);
    EXPECT_GT(g.ior(400), g.ior(700)) << name;
    EXPECT_GT(g.ior(700), 1.4) << name;
    EXPECT_LT(g.ior(400), 2.1) << name;
  }
}

TEST(NamedGlasses, UnknownGlassThrowsListingKnownGlasses) {
  std::string msg = input_error_message([] { named_glass("BK7"); });
  EXPECT_CONTAINS(msg, "'BK7'");
  EXPECT_CONTAINS(msg, "N-BK7");
  EXPECT_CONTAINS(msg, "fused-silica");
  EXPECT_CONTAINS(msg, "F2");
}

TEST(NamedData, ConcurrentFirstUseIsSafe) {
  // Run as its own process under ctest, so the caches really are cold here.
  std::vector<std::thread> threads;
  std::vector<double> results(8);
  for (int i = 0; i < 8; ++i)
    threads.emplace_back([i, &results] {
      results[i] = named_spectrum("D65")(555) + named_metal("Cu").k(555) +
                   named_glass("N-BK7").ior(555) + cie1931().y(555) +
                   fit_sigmoid_polynomial({0.2, 0.5, 0.7})(555);
    });
  for (auto& t : threads) t.join();
  for (int i = 1; i < 8; ++i) EXPECT_EQ(results[i], results[0]);
}

// ---- colorimetry ------------------------------------------------------------------------

TEST(Colour, D65ChromaticityIsTheSrgbWhite) {
  const auto xy = xyz_to_xy(spectrum_to_xyz(named_spectrum("D65")));
  // The 5 nm table with the 1 nm CMFs gives (0.31272, 0.32903); CIE 15 quotes
  // (0.31271, 0.32902) for 5 nm and sRGB rounds to (0.3127, 0.3290).
  EXPECT_NEAR(xy[0], 0.3127, 1e-3);
  EXPECT_NEAR(xy[1], 0.3290, 1e-3);
  EXPECT_NEAR(xy[0], 0.31272, 5e-5);
  EXPECT_NEAR(xy[1], 0.32903, 5e-5);
}

TEST(Colour, IlluminantAAndEChromaticities) {
  const auto a = xyz_to_xy(spectrum_to_xyz(named_spectrum("A")));
  EXPECT_NEAR(a[0], 0.44757, 1e-4);  // CIE 15:2004
  EXPECT_NEAR(a[1], 0.40745, 1e-4);
  const auto e = xyz_to_xy(spectrum_to_xyz(named_spectrum("E")));
  EXPECT_NEAR(e[0], 1.0 / 3, 1e-3);
  EXPECT_NEAR(e[1], 1.0 / 3, 1e-3);
}

TEST(Colour, SpectrumToXyzOfOneIsTheCmfSums) {
  const Vec3d xyz = spectrum_to_xyz(Spectrum::constant(1));
  EXPECT_NEAR(xyz[1], cie1931().y_integral, 1e-9);
}

TEST(Colour, PerfectWhiteHasLuminanceOne) {
  for (const char* illum : {"D65", "A", "E"}) {
    const Vec3d xyz = reflectance_to_xyz(Spectrum::constant(1), named_spectrum(illum));
    EXPECT_NEAR(xyz[1], 1.0, 1e-14) << illum;
  }
  // Scaling the illuminant does not change a reflectance's XYZ.
  const Vec3d a = reflectance_to_xyz(Spectrum::constant(0.4), named_spectrum("D65"));
  const Vec3d b = reflectance_to_xyz(Spectrum::constant(0.4), named_spectrum("D65").scaled(7));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-14);
  EXPECT_CONTAINS(input_error_message([] {
                    reflectance_to_xyz(Spectrum::constant(1), Spectrum::constant(0));
                  }),
                  "illuminant");
}

TEST(Colour, SrgbMatricesMatchIec61966) {
  // IEC 61966-2-1 prints RGB→XYZ to 4 decimals; ours derives it from the primaries
  // and D65, so agreement is to the printed rounding (±5e-5).
  const double iec[3][3] = {
      {0.4124, 0.3576, 0.1805}, {0.2126, 0.7152, 0.0722}, {0.0193, 0.1192, 0.9505}};
  for (int c = 0; c < 3; ++c) {
    Vec3d unit{0, 0, 0};
    unit[c] = 1;
    const Vec3d col = linear_srgb_to_xyz(unit);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(col[r], iec[r][c], 5e-5) << r << "," << c;
  }
  // White is D65 with Y = 1, chromaticity exactly (0.3127, 0.3290).
  const auto white = xyz_to_xy(linear_srgb_to_xyz({1, 1, 1}));
  EXPECT_NEAR(white[0], 0.3127, 1e-12);
  EXPECT_NEAR(white[1], 0.3290, 1e-12);
  EXPECT_NEAR(linear_srgb_to_xyz({1, 1, 1})[1], 1.0, 1e-12);
  // The two directions are inverse.
  const Vec3d rgb{0.2, 0.7, -0.1};
  const Vec3d back = xyz_to_linear_srgb(linear_srgb_to_xyz(rgb));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(back[c], rgb[c], 1e-14);
  // And the standard's XYZ→RGB (computed there from the rounded forward matrix) agrees
  // to its own rounding error (≈ 4e-4).
  EXPECT_NEAR(xyz_to_linear_srgb({1, 0, 0})[0], 3.2406, 5e-4);
  EXPECT_NEAR(xyz_to_linear_srgb({0, 1, 0})[1], 1.8758, 5e-4);
}

// ---- RGB uplift -------------------------------------------------------------------------

// The floor of the round trip is the white-point mismatch: the tabulated D65 seen by
// the CMFs is at xy (0.31272, 0.32903), the sRGB white at (0.3127, 0.3290), so the
// perfect reflector comes back as rgb (1.00016, 0.99998, 0.99976). Near-white colours
// reproduce to that ~2.5e-4; the brief's requirement is 1e-2, we hold 1e-3.
constexpr double kRoundTrip = 1e-3;

Vec3d round_trip(const Vec3d& rgb) {
  const Spectrum s = rgb_reflectance_spectrum(rgb);
  return xyz_to_linear_srgb(reflectance_to_xyz(s, named_spectrum("D65")));
}

std::vector<Vec3d> test_colours() {
  std::vector<Vec3d> colours;
  const double levels[] = {0.05, 0.2, 0.5, 0.8, 0.95};
  for (double r : levels)
    for (double g : levels)
      for (double b : levels) colours.push_back({r, g, b});
  const double hi = 0.9, lo = 0.1;
  for (const Vec3d& c : std::vector<Vec3d>{{hi, lo, lo}, {lo, hi, lo}, {lo, lo, hi},
                                           {hi, hi, lo}, {lo, hi, hi}, {hi, lo, hi},
                                           {1, 0, 0}, {0, 1, 0}, {0, 0, 1},
                                           {1, 1, 0}, {0, 1, 1}, {1, 0, 1},
                                           {0.02, 0.01, 0.3}, {0.7, 0.35, 0.0}})
    colours.push_back(c);
  return colours;
}

TEST(RgbUplift, RoundTripReproducesInGamutColours) {
  double worst = 0;
  for (const Vec3d& rgb : test_colours()) {
    const Vec3d out = round_trip(rgb);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(out[c], rgb[c], kRoundTrip)
          << "rgb (" << rgb[0] << ", " << rgb[1] << ", " << rgb[2] << ") channel " << c;
      worst = std::max(worst, std::fabs(out[c] - rgb[c]));
    }
  }
  RecordProperty("worst_round_trip_error", std::to_string(worst));
}

TEST(RgbUplift, UpliftedSpectraStayWithinZeroAndOne) {
  for (const Vec3d& rgb : test_colours()) {
    const Spectrum s = rgb_reflectance_spectrum(rgb);
    EXPECT_EQ(s.wavelengths().front(), 300.0);
    EXPECT_EQ(s.wavelengths().back(), 830.0);
    EXPECT_EQ(s.wavelengths().size(), 531u);
    EXPECT_GE(s.min_value(), 0.0) << rgb[0] << " " << rgb[1] << " " << rgb[2];
    EXPECT_LE(s.max_value(), 1.0) << rgb[0] << " " << rgb[1] << " " << rgb[2];
    // The polynomial itself too, far outside the table.
    const SigmoidPolynomial p = fit_sigmoid_polynomial(rgb);
    for (double l : {1.0, 200.0, 2000.0, 1e6}) {
      EXPECT_GE(p(l), 0.0);
      EXPECT_LE(p(l), 1.0);
    }
  }
}

TEST(RgbUplift, GreysAreExactConstants) {
  for (double g : {0.01, 0.18, 0.5, 0.73, 0.99}) {
    const SigmoidPolynomial p = fit_sigmoid_polynomial({g, g, g});
    EXPECT_EQ(p.c0, 0.0);
    EXPECT_EQ(p.c1, 0.0);
    for (double l : {360.0, 555.0, 830.0}) EXPECT_NEAR(p(l), g, 1e-15) << g;
  }
  const SigmoidPolynomial black = fit_sigmoid_polynomial({0, 0, 0});
  const SigmoidPolynomial white = fit_sigmoid_polynomial({1, 1, 1});
  for (double l : {300.0, 555.0, 830.0}) {
    EXPECT_LE(black(l), 1e-15);
    EXPECT_GE(black(l), 0.0);
    EXPECT_EQ(white(l), 1.0);
  }
  EXPECT_TRUE(std::isfinite(black.c2));
  EXPECT_TRUE(std::isfinite(white.c2));
}

TEST(RgbUplift, ComponentsAreClampedToTheUnitRange) {
  const SigmoidPolynomial a = fit_sigmoid_polynomial({-0.5, 2.0, 0.5});
  const SigmoidPolynomial b = fit_sigmoid_polynomial({0.0, 1.0, 0.5});
  EXPECT_EQ(a.c0, b.c0);
  EXPECT_EQ(a.c1, b.c1);
  EXPECT_EQ(a.c2, b.c2);
  const SigmoidPolynomial w = fit_sigmoid_polynomial({3, 3, 3});
  EXPECT_EQ(w(555), 1.0);
}

TEST(RgbUplift, SaturatedColoursHaveTheExpectedSpectralShape) {
  // Red reflects long wavelengths, blue short, green the middle.
  const SigmoidPolynomial red = fit_sigmoid_polynomial({0.9, 0.1, 0.1});
  EXPECT_GT(red(650), 0.8);
  EXPECT_LT(red(450), 0.2);
  const SigmoidPolynomial blue = fit_sigmoid_polynomial({0.1, 0.1, 0.9});
  EXPECT_GT(blue(440), 0.8);
  EXPECT_LT(blue(620), 0.2);
  const SigmoidPolynomial green = fit_sigmoid_polynomial({0.1, 0.9, 0.1});
  EXPECT_GT(green(530), 0.8);
  EXPECT_LT(green(440), 0.3);
  EXPECT_LT(green(660), 0.3);
}

TEST(RgbIlluminant, WhiteIsExactlyD65) {
  const Spectrum s = rgb_illuminant_spectrum({1, 1, 1});
  const Spectrum d65 = named_spectrum("D65");
  for (double l = 300; l <= 830; l += 0.5) EXPECT_DOUBLE_EQ(s(l), d65(l)) << l;
}

TEST(RgbIlluminant, BlackIsZero) {
  const Spectrum s = rgb_illuminant_spectrum({0, 0, 0});
  EXPECT_EQ(s.max_value(), 0.0);
  EXPECT_EQ(s.min_value(), 0.0);
}

TEST(RgbIlluminant, BrightColourIsReproducedByTheEmission) {
  // The radiance's XYZ relative to D65's luminance is the colour: scale · (rgb/scale).
  const Spectrum d65 = named_spectrum("D65");
  const double y_d65 = spectrum_to_xyz(d65)[1];
  for (const Vec3d& rgb : std::vector<Vec3d>{{4, 2, 1}, {0.3, 0.3, 0.3}, {10, 0.5, 0.5},
                                             {0.2, 3, 0.1}}) {
    const Spectrum s = rgb_illuminant_spectrum(rgb);
    EXPECT_GE(s.min_value(), 0.0);
    Vec3d xyz = spectrum_to_xyz(s);
    for (double& v : xyz) v /= y_d65;
    const Vec3d out = xyz_to_linear_srgb(xyz);
    const double scale = 2 * std::max({rgb[0], rgb[1], rgb[2]});
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[c], rgb[c], kRoundTrip * scale) << c;
  }
  EXPECT_CONTAINS(input_error_message([] { rgb_illuminant_spectrum({HUGE_VAL, 0, 0}); }),
                  "not finite");
}

}  // namespace
}  // namespace stokes

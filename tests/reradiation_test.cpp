// Tests of fluorescent re-radiation matrices (host/spectra/reradiation.h): the eight
// measured BFC-450 Donaldson matrices in CSV and raw .BFC form, the load-time energy
// check, the parametric construction, and the UV light spectra.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "support/expect_error.h"
#include "common/paths.h"
#include "spectra/reradiation.h"
#include "spectra/spectrum.h"

namespace stokes {
namespace {

using test::input_error_message;



const std::vector<std::string> kStems = {"CIBA12",   "CIPLAW10", "HERPICER", "HERPIORA",
                                         "IXCRLALE", "PHP8HP1C", "POLGREE",  "TEXTYELL"};

std::filesystem::path bfc_dir() { return data_dir() / "fluorescence" / "bispectral_BFC450"; }

std::string write_temp_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "stokes_reradiation_test_" + name;
  std::ofstream(path) << text;
  return path;
}

// The raw (uncleaned) matrix of a _donaldson.csv, parsed independently of the library:
// rows[o][i], with emission and excitation wavelengths.
struct RawCsv {
  std::vector<double> ex, em;
  std::vector<std::vector<double>> rows;
};
RawCsv read_raw_csv(const std::filesystem::path& path) {
  RawCsv raw;
  std::ifstream in(path);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string field;
    std::vector<std::string> fields;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    if (header) {
      for (size_t c = 1; c < fields.size(); ++c) raw.ex.push_back(std::stod(fields[c]));
      header = false;
      continue;
    }
    raw.em.push_back(std::stod(fields[0]));
    raw.rows.emplace_back();
    for (size_t c = 1; c < fields.size(); ++c) raw.rows.back().push_back(std::stod(fields[c]));
  }
  return raw;
}

// A small Donaldson CSV on ex 400..440, em 400..440 (10 nm) with the given rows.
std::string small_csv(const std::vector<std::vector<double>>& rows) {
  std::ostringstream ss;
  ss << "# synthetic\nem_nm\\ex_nm,400,410,420,430,440\n";
  for (size_t o = 0; o < rows.size(); ++o) {
    ss << 400 + 10 * o;
    for (double v : rows[o]) ss << "," << v;
    ss << "\n";
  }
  return ss.str();
}

TEST(Reradiation, EightMeasuredFilesLoadWithSaneShape) {
  for (const std::string& stem : kStems) {
    SCOPED_TRACE(stem);
    const ReradiationMatrix m = load_donaldson_csv(bfc_dir() / (stem + "_donaldson.csv"));
    ASSERT_EQ(m.excitation_nm.size(), 49u);
    ASSERT_EQ(m.emission_nm.size(), 41u);
    EXPECT_DOUBLE_EQ(m.excitation_nm.front(), 300);
    EXPECT_DOUBLE_EQ(m.excitation_nm.back(), 780);
    EXPECT_DOUBLE_EQ(m.emission_nm.front(), 380);
    EXPECT_DOUBLE_EQ(m.emission_nm.back(), 780);
    EXPECT_DOUBLE_EQ(m.step_nm(), 10);
    for (size_t o = 0; o < m.emission_nm.size(); ++o)
      for (size_t i = 0; i < m.excitation_nm.size(); ++i) {
        EXPECT_GE(m.at(o, i), 0.0);
        if (m.emission_nm[o] < m.excitation_nm[i]) EXPECT_EQ(m.at(o, i), 0.0);
      }
    // The files all hold negative noise and non-zero anti-Stokes noise: one warning each.
    ASSERT_EQ(m.warnings.size(), 2u);
    EXPECT_CONTAINS(m.warnings[0], "shorter wavelength");
    EXPECT_CONTAINS(m.warnings[1], "negative");
    EXPECT_CONTAINS(m.warnings[0], stem);
  }
}

TEST(Reradiation, BfcEqualsCsvForEverySample) {
  for (const std::string& stem : kStems) {
    SCOPED_TRACE(stem);
    const ReradiationMatrix csv = load_donaldson_csv(bfc_dir() / (stem + "_donaldson.csv"));
    const ReradiationMatrix bfc = load_bfc(bfc_dir() / (stem + ".BFC"));
    EXPECT_EQ(bfc.excitation_nm, csv.excitation_nm);
    EXPECT_EQ(bfc.emission_nm, csv.emission_nm);
    EXPECT_EQ(bfc.values, csv.values);  // exact: the CSV holds the BFC values verbatim
    EXPECT_EQ(bfc.worst_column_energy, csv.worst_column_energy);
    EXPECT_EQ(bfc.worst_column_nm, csv.worst_column_nm);
    EXPECT_EQ(bfc.warnings.size(), csv.warnings.size());
    // Dispatch by extension.
    EXPECT_EQ(load_reradiation_file(bfc_dir() / (stem + ".BFC")).values, csv.values);
  }
}

TEST(Reradiation, DiagonalIsTheCsvDiagonal) {
  for (const std::string& stem : kStems) {
    SCOPED_TRACE(stem);
    const auto path = bfc_dir() / (stem + "_donaldson.csv");
    const RawCsv raw = read_raw_csv(path);
    const ReradiationMatrix m = load_donaldson_csv(path);
    const Spectrum r = m.reflectance();
    // the excitation wavelengths below the emission grid (300-370 nm) come first
    const size_t below = static_cast<size_t>(std::lround((raw.em[0] - raw.ex[0]) / 10.0));
    ASSERT_EQ(r.wavelengths().size(), raw.em.size() + below);
    for (size_t o = 0; o < raw.em.size(); ++o) {
      const size_t i = static_cast<size_t>(std::lround((raw.em[o] - raw.ex[0]) / 10.0));
      ASSERT_DOUBLE_EQ(raw.ex[i], raw.em[o]);
      EXPECT_DOUBLE_EQ(r.wavelengths()[below + o], raw.em[o]);
      EXPECT_DOUBLE_EQ(r.values()[below + o], std::max(0.0, raw.rows[o][i]));
      EXPECT_DOUBLE_EQ(r(raw.em[o]), std::max(0.0, raw.rows[o][i]));
    }
    // below it, unmeasured: the first measured value, capped by energy conservation
    for (size_t i = 0; i < below; ++i) {
      const double expect = std::min(r(raw.em[0]), std::max(0.0, 1.0 - m.fluorescent_energy(raw.ex[i])));
      EXPECT_DOUBLE_EQ(r(raw.ex[i]), expect) << raw.ex[i] << " nm";
      EXPECT_LE(r(raw.ex[i]) + m.fluorescent_energy(raw.ex[i]), 1.0 + 1e-12);
    }
  }
}

TEST(Reradiation, EnergyCheckPassesForAllEightAndReportsWorstColumn) {
  // Worst columns (diagonal + Σ_{λo>λi} of the clamped entries), computed independently.
  struct Expect {
    const char* stem;
    double energy, nm;
  };
  const Expect expected[] = {{"CIBA12", 0.9079, 490},   {"CIPLAW10", 0.9170, 450},
                             {"HERPICER", 0.9583, 760}, {"HERPIORA", 0.9316, 760},
                             {"IXCRLALE", 0.8352, 760}, {"PHP8HP1C", 0.5520, 470},
                             {"POLGREE", 0.3365, 530},  {"TEXTYELL", 0.7927, 780}};
  double worst = 0;
  for (const Expect& e : expected) {
    SCOPED_TRACE(e.stem);
    const ReradiationMatrix m = named_reradiation(std::string("bfc450:") + e.stem);
    EXPECT_NEAR(m.worst_column_energy, e.energy, 5e-5);
    EXPECT_DOUBLE_EQ(m.worst_column_nm, e.nm);
    EXPECT_LE(m.worst_column_energy, 1.0);  // the shipped data needs no tolerance
    worst = std::max(worst, m.worst_column_energy);
    // worst_column_energy is the max of the column energies, which split into the
    // diagonal and fluorescent_energy.
    const Spectrum r = m.reflectance();
    for (size_t i = 0; i < m.excitation_nm.size(); ++i) {
      const double l = m.excitation_nm[i];
      const double diag = l >= 380 ? r(l) : 0.0;
      EXPECT_NEAR(m.column_energy(i), diag + m.fluorescent_energy(l), 1e-12);
      EXPECT_LE(m.column_energy(i), m.worst_column_energy);
    }
  }
  EXPECT_NEAR(worst, 0.9583, 5e-5);
  // The fluorescent samples really fluoresce: CIBA12 (optical brightener) re-emits
  // most of what it takes at 380 nm.
  EXPECT_GT(named_reradiation("bfc450:CIBA12").fluorescent_energy(380), 0.5);
}

TEST(Reradiation, NamedMaterialsAndUnknownName) {
  const std::vector<std::string> names = named_reradiation_names();
  ASSERT_EQ(names.size(), 8u);
  EXPECT_EQ(names[2], "bfc450:HERPICER");
  const std::string msg = input_error_message([] { named_reradiation("bfc450:NOPE"); });
  EXPECT_CONTAINS(msg, "bfc450:NOPE");
  for (const std::string& n : names) EXPECT_CONTAINS(msg, n);
}

TEST(Reradiation, EnergyCreatingMatrixIsRefusedNamingFileWavelengthAndValue) {
  // Column 420 nm: 0.9 reflected + 0.2 + 0.1 re-emitted = 1.2.
  const std::string path = write_temp_file("creates.csv", small_csv({
                                                              {0.5, 0, 0, 0, 0},
                                                              {0, 0.5, 0, 0, 0},
                                                              {0, 0, 0.9, 0, 0},
                                                              {0, 0, 0.2, 0.5, 0},
                                                              {0, 0, 0.1, 0, 0.5},
                                                          }));
  const std::string msg = input_error_message([&] { load_donaldson_csv(path); });
  EXPECT_CONTAINS(msg, path);
  EXPECT_CONTAINS(msg, "420 nm");
  EXPECT_CONTAINS(msg, "1.2");
  // Within the tolerance (1.04) passes, beyond it (1.06) fails.
  auto with_column = [](double extra) {
    return small_csv({{0.5, 0, 0, 0, 0},
                      {0, 0.5, 0, 0, 0},
                      {0, 0, 0.9, 0, 0},
                      {0, 0, extra, 0.5, 0},
                      {0, 0, 0, 0, 0.5}});
  };
  const ReradiationMatrix ok = load_donaldson_csv(write_temp_file("ok.csv", with_column(0.14)));
  EXPECT_NEAR(ok.worst_column_energy, 1.04, 1e-12);
  EXPECT_DOUBLE_EQ(ok.worst_column_nm, 420);
  const std::string bad = write_temp_file("bad.csv", with_column(0.16));
  EXPECT_CONTAINS(input_error_message([&] { load_donaldson_csv(bad); }), "1.06");
  // An explicit zero tolerance refuses the 1.04 column too.
  EXPECT_CONTAINS(input_error_message([&] {
                    load_donaldson_csv(write_temp_file("ok0.csv", with_column(0.14)), 0.0);
                  }),
                  "1.04");
}

TEST(Reradiation, NegativesClampedAndAntiStokesDroppedWithOneWarningEach) {
  const std::string path = write_temp_file("noise.csv", small_csv({
                                                            {0.5, 0.02, -0.07, 0, 0},
                                                            {-0.01, 0.5, 0, 0.01, 0},
                                                            {0.1, 0, 0.5, 0, 0},
                                                            {-0.03, 0.1, 0, 0.5, 0},
                                                            {0, 0, 0, 0, 0.5},
                                                        }));
  const ReradiationMatrix m = load_donaldson_csv(path);
  ASSERT_EQ(m.warnings.size(), 2u);
  EXPECT_CONTAINS(m.warnings[0], path);
  EXPECT_CONTAINS(m.warnings[0], "dropped 3");
  EXPECT_CONTAINS(m.warnings[0], "0.07");
  EXPECT_CONTAINS(m.warnings[1], "clamped 2");
  EXPECT_CONTAINS(m.warnings[1], "0.03");
  EXPECT_EQ(m.at(0, 1), 0.0);  // anti-Stokes
  EXPECT_EQ(m.at(0, 2), 0.0);
  EXPECT_EQ(m.at(1, 3), 0.0);
  EXPECT_EQ(m.at(1, 0), 0.0);  // negative
  EXPECT_EQ(m.at(3, 0), 0.0);
  EXPECT_EQ(m.at(2, 0), 0.1);  // kept
  EXPECT_NEAR(m.worst_column_energy, 0.6, 1e-12);
  // Interpolation: value() on the grid is the entry, 0 outside; fluorescence() is a
  // per-nm density that is 0 at and below the excitation wavelength.
  EXPECT_DOUBLE_EQ(m.value(400, 420), 0.1);
  EXPECT_DOUBLE_EQ(m.value(400, 415), 0.05);
  EXPECT_EQ(m.value(390, 420), 0.0);
  EXPECT_EQ(m.value(400, 450), 0.0);
  EXPECT_DOUBLE_EQ(m.fluorescence(400, 420), 0.01);
  EXPECT_EQ(m.fluorescence(400, 400), 0.0);
  EXPECT_EQ(m.fluorescence(420, 410), 0.0);
  EXPECT_DOUBLE_EQ(m.fluorescent_energy(400), 0.1);
  EXPECT_DOUBLE_EQ(m.fluorescent_energy(405), 0.1);  // (0.1 + 0.1) / 2
  // A clean file gives no warnings.
  const ReradiationMatrix clean = load_donaldson_csv(write_temp_file(
      "clean.csv", small_csv({{0.5, 0, 0, 0, 0},
                              {0, 0.5, 0, 0, 0},
                              {0, 0, 0.5, 0, 0},
                              {0, 0, 0, 0.5, 0},
                              {0, 0, 0, 0, 0.5}})));
  EXPECT_TRUE(clean.warnings.empty());
}

TEST(Reradiation, MalformedFilesNameTheFile) {
  const std::string ragged = write_temp_file("ragged.csv", "em_nm\\ex_nm,400,410\n400,0.5\n");
  EXPECT_CONTAINS(input_error_message([&] { load_donaldson_csv(ragged); }), ragged);
  const std::string trunc = write_temp_file(
      "trunc.BFC", "VEC_01\t5167\r\nBFC-450 Matrix File\r\n;x\r\n400\t410\t10\t2\t400\t10\r\n"
                   "r:c:\t400\t410\r\n400\t0.5\t0\r\n410\t0.1\t0.5\r\n");
  EXPECT_CONTAINS(input_error_message([&] { load_bfc(trunc); }), "EOD");
  const ReradiationMatrix ok = load_bfc(write_temp_file(
      "ok.BFC", "VEC_01\t5167\r\nBFC-450 Matrix File\r\n;x\r\n400\t410\t10\t2\t400\t10\r\n"
                "r:c:\t400\t410\r\n400\t0.5\t0\r\n410\t0.1\t0.5\r\nEOD\r\n"));
  EXPECT_NEAR(ok.worst_column_energy, 0.6, 1e-12);
  const std::string grid = write_temp_file(
      "grid.BFC", "VEC_01\t5167\r\nBFC-450 Matrix File\r\n400\t420\t10\t2\t400\t10\r\n"
                  "r:c:\t400\t410\r\n400\t0.5\t0\r\n410\t0.1\t0.5\r\nEOD\r\n");
  EXPECT_CONTAINS(input_error_message([&] { load_bfc(grid); }), "does not match");
}

TEST(Reradiation, ParametricConservesEnergyAndOnlyShiftsToLongerWavelengths) {
  // A Calcofluor-like brightener with emission overlapping the excitation.
  const Spectrum refl = Spectrum::constant(0.8);
  const Spectrum ex = Spectrum::sampled(300, 780, 1, [](double l) {
    return std::exp(-0.5 * std::pow((l - 360) / 25, 2));
  });
  const Spectrum em = Spectrum::sampled(300, 780, 1, [](double l) {
    return std::exp(-0.5 * std::pow((l - 440) / 40, 2));
  });
  const double q = 0.9;
  const ReradiationMatrix m = parametric_reradiation(refl, ex, em, q);
  ASSERT_EQ(m.excitation_nm.size(), 49u);
  EXPECT_TRUE(m.warnings.empty());
  // Emission normalisation on the grid (photons per nm, unit integral).
  double e_sum = 0;
  for (double l : m.emission_nm) e_sum += em(l) * 10;
  double ex_peak = 0;
  for (double l : m.excitation_nm) ex_peak = std::max(ex_peak, ex(l));
  for (size_t i = 0; i < m.excitation_nm.size(); ++i) {
    const double li = m.excitation_nm[i];
    const double absorbed = ex(li) / ex_peak * (1 - 0.8);
    double expected = 0.8;
    for (size_t o = 0; o < m.emission_nm.size(); ++o) {
      const double lo = m.emission_nm[o];
      if (lo < li) EXPECT_EQ(m.at(o, i), 0.0);  // never to shorter wavelengths
      if (lo > li) {
        const double want = q * absorbed * em(lo) / e_sum * 10 * (li / lo);
        EXPECT_NEAR(m.at(o, i), want, 1e-15);
        expected += want;
      }
    }
    EXPECT_NEAR(m.column_energy(i), expected, 1e-12);
    EXPECT_LE(m.column_energy(i), 0.8 + q * absorbed + 1e-12);
    EXPECT_LE(m.column_energy(i), 1.0);
    // Continuous form: 0 for emission at or below excitation.
    EXPECT_EQ(m.fluorescence(li, li - 5), 0.0);
  }
  EXPECT_LE(m.worst_column_energy, 1.0);
  // At the excitation peak, with q = 1 and no reflectance, the column is the mean photon
  // energy ratio (< 1) times the emitted fraction — less than 1, and well above 0.
  const ReradiationMatrix black = parametric_reradiation(Spectrum::constant(0), ex, em, 1.0);
  const size_t peak = 6;  // 360 nm
  ASSERT_DOUBLE_EQ(black.excitation_nm[peak], 360);
  EXPECT_GT(black.column_energy(peak), 0.75);
  EXPECT_LT(black.column_energy(peak), 0.85);  // ≈ 360/440 · (emitted fraction)
  // Bad inputs.
  EXPECT_CONTAINS(input_error_message([&] { parametric_reradiation(refl, ex, em, 1.5); }),
                  "quantum yield");
  EXPECT_CONTAINS(
      input_error_message([&] { parametric_reradiation(Spectrum::constant(1.2), ex, em, 0.5); }),
      "reflectance");
  EXPECT_CONTAINS(
      input_error_message([&] { parametric_reradiation(refl, Spectrum::constant(0), em, 0.5); }),
      "excitation");
}

TEST(Reradiation, UvLightSpectraPeakAtOneNear365) {
  for (const std::string& name : named_uv_light_names()) {
    SCOPED_TRACE(name);
    const Spectrum s = named_uv_light(name);
    EXPECT_DOUBLE_EQ(s.max_value(), 1.0);
    EXPECT_GE(s.min_value(), 0.0);
    double peak_nm = 0;
    for (size_t k = 0; k < s.values().size(); ++k)
      if (s.values()[k] == 1.0) peak_nm = s.wavelengths()[k];
    EXPECT_GT(peak_nm, 360);
    EXPECT_LT(peak_nm, 370);
    EXPECT_EQ(s(200), 0.0);
    EXPECT_EQ(s(900), 0.0);
    EXPECT_LT(s(550), 0.05);  // UV sources: little visible output
  }
  EXPECT_CONTAINS(input_error_message([] { named_uv_light("sun"); }), "blacklight");
  // D65 reaches down to 300 nm.
  const Spectrum d65 = named_spectrum("D65");
  EXPECT_DOUBLE_EQ(d65.wavelengths().front(), 300);
  EXPECT_GT(d65(300), 0.0);
  EXPECT_GT(d65(365), 0.3);
}

}  // namespace
}  // namespace stokes

#include "spectra/spectrum.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <sstream>

#include "common/error.h"
#include "spectra/csv.h"

namespace stokes {

namespace {

std::string fmt(double v) {
  std::ostringstream ss;
  ss.precision(10);
  ss << v;
  return ss.str();
}

}  // namespace

// ---- Spectrum ---------------------------------------------------------------------------

Spectrum Spectrum::constant(double value) {
  if (!std::isfinite(value))
    throw InputError("constant spectrum value is not finite (" + fmt(value) + ")");
  Spectrum s;
  s.values_ = {value};
  return s;
}

Spectrum Spectrum::tabulated(std::vector<double> wavelengths, std::vector<double> values) {
  if (wavelengths.size() != values.size())
    throw InputError("tabulated spectrum has " + std::to_string(wavelengths.size()) +
                     " wavelengths but " + std::to_string(values.size()) + " values");
  if (wavelengths.size() < 2)
    throw InputError("tabulated spectrum needs at least 2 samples, got " +
                     std::to_string(wavelengths.size()));
  for (size_t i = 0; i < wavelengths.size(); ++i) {
    if (!std::isfinite(wavelengths[i]))
      throw InputError("tabulated spectrum sample " + std::to_string(i) +
                       ": wavelength is not finite (" + fmt(wavelengths[i]) + ")");
    if (!std::isfinite(values[i]))
      throw InputError("tabulated spectrum sample " + std::to_string(i) + " at " +
                       fmt(wavelengths[i]) + " nm: value is not finite (" + fmt(values[i]) +
                       ")");
    if (i > 0 && !(wavelengths[i] > wavelengths[i - 1]))
      throw InputError("tabulated spectrum wavelengths must be strictly increasing: sample " +
                       std::to_string(i) + " (" + fmt(wavelengths[i]) + " nm) follows " +
                       fmt(wavelengths[i - 1]) + " nm");
  }
  Spectrum s;
  s.wavelengths_ = std::move(wavelengths);
  s.values_ = std::move(values);
  return s;
}

double Spectrum::operator()(double lambda_nm) const {
  if (wavelengths_.empty()) return values_[0];
  if (!(lambda_nm > wavelengths_.front())) return values_.front();  // also NaN -> front
  if (lambda_nm >= wavelengths_.back()) return values_.back();
  // First sample strictly above lambda; 1 <= i <= n-1 here.
  size_t i = static_cast<size_t>(
      std::upper_bound(wavelengths_.begin(), wavelengths_.end(), lambda_nm) -
      wavelengths_.begin());
  double l0 = wavelengths_[i - 1], l1 = wavelengths_[i];
  double t = (lambda_nm - l0) / (l1 - l0);
  return values_[i - 1] + t * (values_[i] - values_[i - 1]);
}

double Spectrum::min_value() const { return *std::min_element(values_.begin(), values_.end()); }
double Spectrum::max_value() const { return *std::max_element(values_.begin(), values_.end()); }

Spectrum Spectrum::scaled(double factor) const {
  Spectrum s = *this;
  for (double& v : s.values_) v *= factor;
  return s;
}

double Spectrum::integral(double lo, double hi) const {
  if (hi < lo) return -integral(hi, lo);
  if (wavelengths_.empty()) return values_[0] * (hi - lo);
  const double first = wavelengths_.front(), last = wavelengths_.back();
  double sum = 0;
  // Constant parts outside the samples.
  if (lo < first) sum += values_.front() * (std::min(hi, first) - lo);
  if (hi > last) sum += values_.back() * (hi - std::max(lo, last));
  // Linear segments clipped to [lo, hi]: the trapezoid is exact for a linear piece.
  const double a = std::max(lo, first), b = std::min(hi, last);
  if (a < b) {
    size_t i = static_cast<size_t>(
        std::upper_bound(wavelengths_.begin(), wavelengths_.end(), a) - wavelengths_.begin());
    if (i == 0) i = 1;  // not reached (a >= first), kept for safety
    for (; i < wavelengths_.size(); ++i) {
      const double l0 = wavelengths_[i - 1], l1 = wavelengths_[i];
      if (l0 >= b) break;
      const double s0 = std::max(a, l0), s1 = std::min(b, l1);
      if (s1 <= s0) continue;
      const double slope = (values_[i] - values_[i - 1]) / (l1 - l0);
      const double f0 = values_[i - 1] + slope * (s0 - l0);
      const double f1 = values_[i - 1] + slope * (s1 - l0);
      sum += 0.5 * (f0 + f1) * (s1 - s0);
    }
  }
  return sum;
}

// ---- files ------------------------------------------------------------------------------

namespace {
Spectrum load_spectrum_csv_unguarded(const std::filesystem::path& path, int column, QuoteFileText quote) {
  if (column < 1)
    throw InputError(path.string() + ": spectrum value column must be >= 1, got " +
                     std::to_string(column));
  detail::CsvTable table = detail::read_csv_table(path, quote == QuoteFileText::kYes);
  std::vector<double> wl, v;
  wl.reserve(table.rows.size());
  v.reserve(table.rows.size());
  for (const detail::CsvRow& row : table.rows) {
    double l = table.number(row, 0);
    double x = table.number(row, column);
    if (!wl.empty() && !(l > wl.back()))
      throw InputError(table.where(row) + "wavelength " + fmt(l) +
                       " nm does not increase (previous row has " + fmt(wl.back()) + " nm)");
    wl.push_back(l);
    v.push_back(x);
  }
  if (wl.size() < 2)
    throw InputError(path.string() + ": a spectrum needs at least 2 data rows, found " +
                     std::to_string(wl.size()));
  return Spectrum::tabulated(std::move(wl), std::move(v));
}
}  // namespace

Spectrum load_spectrum_csv(const std::filesystem::path& path, int column, QuoteFileText quote) {
  try {
    return load_spectrum_csv_unguarded(path, column, quote);
  } catch (const std::bad_alloc&) {
    throw InputError(path.string() + ": out of host memory reading the spectrum");
  }
}

// ---- Planck -----------------------------------------------------------------------------

namespace {
// SI defining constants (exact since 2019; CODATA 2018).
constexpr double kPlanck = 6.62607015e-34;     // J s
constexpr double kLightSpeed = 299792458.0;    // m / s
constexpr double kBoltzmann = 1.380649e-23;    // J / K
constexpr double kC2 = kPlanck * kLightSpeed / kBoltzmann;  // second radiation constant, m K

void check_temperature(double kelvin) {
  if (!(kelvin > 0) || !std::isfinite(kelvin))
    throw InputError("blackbody temperature must be a positive number of kelvin, got " +
                     fmt(kelvin));
}
}  // namespace

double planck_radiance(double lambda_nm, double kelvin) {
  check_temperature(kelvin);
  if (!(lambda_nm > 0) || !std::isfinite(lambda_nm))
    throw InputError("Planck radiance needs a positive wavelength, got " + fmt(lambda_nm) +
                     " nm");
  const double l = lambda_nm * 1e-9;  // m
  const double x = kC2 / (l * kelvin);
  // 2hc²/λ⁵ / (e^x − 1) is per metre of wavelength; × 1e-9 gives per nanometre.
  const double l5 = l * l * l * l * l;
  return 2.0 * kPlanck * kLightSpeed * kLightSpeed / l5 / std::expm1(x) * 1e-9;
}

Spectrum blackbody_spectrum(double kelvin) {
  check_temperature(kelvin);
  // B(λ)/B(560) = (560/λ)^5 · (e^x560 − 1)/(e^xλ − 1), evaluated in logs so that low
  // temperatures do not underflow to 0/0.
  auto x_of = [kelvin](double lambda_nm) { return kC2 / (lambda_nm * 1e-9 * kelvin); };
  const double x560 = x_of(560.0);
  auto log_expm1 = [](double x) {
    return x > 30 ? x + std::log1p(-std::exp(-x)) : std::log(std::expm1(x));
  };
  const double log_e560 = log_expm1(x560);
  std::vector<double> wl, v;
  for (int l = 300; l <= 830; ++l) {
    const double lambda = l;
    const double x = x_of(lambda);
    const double b = std::exp(5.0 * std::log(560.0 / lambda) + log_e560 - log_expm1(x));
    if (!std::isfinite(b))
      throw InputError("blackbody temperature " + fmt(kelvin) +
                       " K is too low to normalise its spectrum at 560 nm");
    wl.push_back(lambda);
    v.push_back(b);
  }
  return Spectrum::tabulated(std::move(wl), std::move(v));
}

}  // namespace stokes

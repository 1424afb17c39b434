#pragma once
// Spectra on the host. Wavelengths are in nanometres (vacuum). A Spectrum is a
// piecewise-linear function of wavelength given at strictly increasing sample
// points; outside its sampled range it holds its end values (constant extrapolation).
// A constant spectrum has a single sample and no wavelength.
//
// Units are whatever the caller put in: reflectances are unitless, emitters are
// spectral radiance in W·m⁻²·sr⁻¹·nm⁻¹ (see docs/scene-format.md).
#include <filesystem>
#include <string>
#include <vector>

namespace stokes {

class Spectrum {
 public:
  Spectrum() : values_{0.0} {}  // zero everywhere
  static Spectrum constant(double value);
  // Throws InputError when sizes differ, fewer than 2 samples are given,
  // wavelengths are not strictly increasing, or a value/wavelength is not finite.
  // Negative values are allowed here (callers that need non-negative data check it).
  static Spectrum tabulated(std::vector<double> wavelengths, std::vector<double> values);
  // Samples `f` at lo, lo+step, ..., hi.
  template <class F>
  static Spectrum sampled(double lo, double hi, double step, F f);

  double operator()(double lambda_nm) const;
  bool is_constant() const { return wavelengths_.empty(); }
  const std::vector<double>& wavelengths() const { return wavelengths_; }
  const std::vector<double>& values() const { return values_; }
  double min_value() const;
  double max_value() const;
  Spectrum scaled(double factor) const;
  // ∫ f(λ) dλ over [lo, hi] (exact for the piecewise-linear function).
  double integral(double lo, double hi) const;

 private:
  std::vector<double> wavelengths_;  // empty for a constant
  std::vector<double> values_;       // one value for a constant
};

template <class F>
Spectrum Spectrum::sampled(double lo, double hi, double step, F f) {
  std::vector<double> wl, v;
  for (int i = 0;; ++i) {
    double l = lo + i * step;
    if (l > hi + 1e-9) break;
    wl.push_back(l);
    v.push_back(f(l));
  }
  return tabulated(std::move(wl), std::move(v));
}

// ---- files ----------------------------------------------------------------------------
// A spectrum CSV: '#' comment lines, an optional header row, then rows of
// "wavelength_nm,value[,more columns]". `column` picks the value column (1 = first after
// the wavelength). Throws InputError naming the file and the line on malformed data.
// Whether the messages about a malformed file may quote the offending field (kYes: a file
// the user named directly) or give only its line and field number (kNo: a file a scene file
// names, which may be any readable file; docs/scene-format.md, "Limits and hostile input").
// The file must be a regular file of at most 64 MiB (common/input_file.h) either way.
enum class QuoteFileText { kYes, kNo };
Spectrum load_spectrum_csv(const std::filesystem::path& path, int column = 1,
                           QuoteFileText quote = QuoteFileText::kYes);

// ---- Planck -----------------------------------------------------------------------------
// Blackbody spectral radiance in W·m⁻²·sr⁻¹·nm⁻¹ at wavelength λ (nm), temperature T (K).
double planck_radiance(double lambda_nm, double kelvin);
// Blackbody spectrum normalised to 1 at 560 nm (the normalisation of every named
// illuminant), tabulated at 1 nm over 300–830 nm. Throws InputError if kelvin <= 0.
Spectrum blackbody_spectrum(double kelvin);

// ---- named data -------------------------------------------------------------------------
// Named spectra usable wherever a spectrum is expected (docs/scene-format.md lists them):
//   "D65", "A"    CIE illuminants, scaled to 1 at 560 nm (the CIE tables divided by 100)
//   "E"           equal energy, 1 everywhere
//   "cie1931-x", "cie1931-y", "cie1931-z"   colour matching functions
//   "metal-<M>-eta", "metal-<M>-k" for M in Au, Ag, Cu, Al, CuZn
//   "blacklight", "uv-led-365"   measured UV sources, peak normalised to 1 (reradiation.h)
// Throws InputError("unknown spectrum name 'X'; known names: ...") otherwise.
Spectrum named_spectrum(const std::string& name);
std::vector<std::string> named_spectrum_names();

// Complex refractive index n + ik of a named metal ("Au", "Ag", "Cu", "Al", "CuZn").
struct ComplexIor {
  Spectrum eta;
  Spectrum k;
};
ComplexIor named_metal(const std::string& name);  // throws InputError listing known metals
std::vector<std::string> named_metal_names();

// Sellmeier dispersion n²(λ) = 1 + Σ B_i λ² / (λ² − C_i), λ in micrometres, C_i in µm².
struct Sellmeier {
  double B[3] = {0, 0, 0};
  double C[3] = {0, 0, 0};
  double ior(double lambda_nm) const;
};
// "N-BK7", "N-SF11", "N-SF66", "fused-silica" and the other glasses of data/glass_sellmeier.csv.
Sellmeier named_glass(const std::string& name);  // throws InputError listing known glasses
std::vector<std::string> named_glass_names();

}  // namespace stokes

#pragma once
// Colorimetry: CIE 1931 2° observer, XYZ <-> linear sRGB (Rec. 709 primaries, D65 white),
// and the RGB -> spectrum uplift.
#include <array>
#include <vector>

#include "spectra/spectrum.h"

namespace stokes {

using Vec3d = std::array<double, 3>;

// The CIE 1931 2° colour matching functions, 1 nm, 360–830 nm (data/cie1931_2deg.csv).
struct CieObserver {
  Spectrum x, y, z;
  double y_integral;  // ∫ ȳ dλ over the table (≈ 106.857)
};
const CieObserver& cie1931();

// XYZ of a spectral radiance (∫ S x̄ dλ etc., 1 nm steps over 360–830 nm), unnormalised.
Vec3d spectrum_to_xyz(const Spectrum& s);
// XYZ of a reflectance under an illuminant, normalised so the perfect white has Y = 1.
Vec3d reflectance_to_xyz(const Spectrum& reflectance, const Spectrum& illuminant);
// Chromaticity (x, y) of an XYZ triple.
std::array<double, 2> xyz_to_xy(const Vec3d& xyz);

Vec3d xyz_to_linear_srgb(const Vec3d& xyz);
Vec3d linear_srgb_to_xyz(const Vec3d& rgb);

// Smooth, bounded reflectance spectrum for a linear-sRGB colour, in the sigmoid-polynomial
// form of Jakob & Hanika (2019): s(λ) = ½ + x / (2 √(1 + x²)), x = c0 λ² + c1 λ + c2.
// The coefficients are fitted (Gauss–Newton) so that the spectrum under D65 seen by the
// CIE 1931 observer reproduces the colour. Components are clamped to [0, 1].
struct SigmoidPolynomial {
  double c0 = 0, c1 = 0, c2 = 0;
  double operator()(double lambda_nm) const;
};
SigmoidPolynomial fit_sigmoid_polynomial(const Vec3d& linear_srgb);
// The same for many colours at once (texels), fast: greys exactly, other colours from
// coefficients interpolated trilinearly in a grid of fitted colours (the layout of Jakob &
// Hanika's tables: the largest component z on a smoothstep² scale, the other two as
// fractions of it, kSigmoidGridSize nodes per axis). The nodes a batch needs are fitted
// on first use (on every core) and kept for the process; thread-safe. The spectra stay in
// [0, 1] (they are sigmoids); the grid's colour error is below 1e-2 per linear-sRGB
// component (tests/texture_test.cpp).
constexpr int kSigmoidGridSize = 24;
std::vector<SigmoidPolynomial> fit_sigmoid_polynomials(const std::vector<Vec3d>& linear_srgb);
// The uplifted reflectance as a tabulated spectrum (1 nm, 300–830 nm).
Spectrum rgb_reflectance_spectrum(const Vec3d& linear_srgb);
// An emission spectrum for an unbounded linear-sRGB colour: scale · s(λ) · D65(λ) with
// scale = 2·max(rgb) and s the uplift of rgb/scale, D65 normalised to 1 at 560 nm;
// so rgb (1,1,1) gives exactly that D65, and (0,0,0) gives zero.
Spectrum rgb_illuminant_spectrum(const Vec3d& linear_srgb);

}  // namespace stokes

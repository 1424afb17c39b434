#pragma once
// STOKES_environment {"image": ...}: an equirectangular environment image (OpenEXR RGB(A),
// OpenEXR spectral with S0.<λ>nm channels as stokes writes them, or Radiance .hdr), read,
// checked and uplifted to spectra per pixel on the host (docs/scene-format.md,
// "STOKES_environment"; the device tables: render/environment_tables.h).
//
// Orientation (+Y up, as glTF): pixel column u ∈ [0, 1) (left to right) and row v ∈ [0, 1)
// (top to bottom) look along
//   d = (−sin θ sin φ, cos θ, sin θ cos φ),  θ = π v (from +Y), φ = 2π u,
// so the top row is +Y, the bottom row −Y, the left edge +Z, a quarter across −X, the
// centre −Z (the direction a default glTF camera looks), three quarters +X: seen from
// inside, the image is not mirrored. `rotation` (degrees) turns the image about +Y,
// counter-clockwise seen from above: world direction = R_y(rotation) · d.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "spectra/spectrum.h"

namespace stokes {

struct JsonContext;

// Limits (docs/scene-format.md, "Limits and hostile input").
constexpr uint64_t kMaxEnvironmentPixels = uint64_t(1) << 25;  // 8192 × 4096
constexpr uint64_t kMaxEnvironmentFloats = uint64_t(1) << 27;  // stored per-pixel data, 512 MiB
constexpr uint64_t kMaxEnvironmentFileBytes = uint64_t(1) << 30;  // 1 GiB (spectral EXRs are large)
constexpr int kMaxEnvironmentBands = 512;
// RGB uplift: an image of at most kExactFitColours distinct colours (rgb / max) gets each
// fitted exactly; a larger palette gets the fits on a grid of kFitGrid intervals over each
// face of the colour cube, interpolated bilinearly (Jakob & Hanika's tabulation, in 2-D
// because the scale is factored out).
constexpr size_t kExactFitColours = 1024;
constexpr int kFitGrid = 32;

// STOKES_environment {"sky": {...}}: single-scattering Rayleigh skylight under a blackbody
// sun (docs/scene-format.md, "A polarised sky"; docs/rendering.md). Above the horizon
//   L(λ, γ) = radiance · Ŝ(λ) · (550 nm / λ)⁴ · (1 + cos²γ) / 2,
// γ the angle between the view direction and the sun, Ŝ the sun's spectrum normalised to 1
// at 550 nm; 0 below. Linearly polarised with DoLP δ_max sin²γ / (1 + cos²γ), the E-vector
// ⊥ the plane of sun, observer and sky point. The sun: a disc of `sun_angular_radius`
// radiating sun_radiance · Ŝ(λ), unpolarised.
struct SkyModel {
  double sun_direction[3] = {0, 1, 0};  // unit, toward the sun
  double dolp_max = 0.8;
  double radiance = 1.0;
  double sun_radiance = 1e4;            // 0: no sun disc
  double sun_angular_radius_rad = 0.265 * 3.14159265358979323846 / 180.0;
  double sun_temperature = 5778.0;      // K, the blackbody of Ŝ
  Spectrum sky_spectrum() const;        // radiance · Ŝ(λ) (550/λ)⁴ (the value at γ = 0)
  Spectrum sun_spectrum() const;        // sun_radiance · Ŝ(λ)
  double value(const double d[3]) const;  // (1 + cos²γ)/2 above the horizon, else 0
};

struct EnvironmentImage {
  // a sky instead of an image: then width × height is the grid its sampling distribution
  // is tabulated on (luminance ∝ the sky's value at each cell's centre) and no pixels
  std::optional<SkyModel> sky;
  std::filesystem::path file;
  int width = 0, height = 0;
  double rotation_rad = 0.0;  // about +Y, counter-clockwise seen from above
  double radiance = 1.0;      // the multiplier, already applied to the data below
  bool spectral = false;
  // RGB images: per pixel (row-major, row 0 at the top) c0, c1, c2, scale — the
  // illuminant uplift of rgb_illuminant_spectrum: L(λ) = scale · s(λ) · D65(λ), s the
  // sigmoid polynomial of rgb/scale with scale = 2·max(rgb)·radiance.
  std::vector<float> coefficients;
  // Spectral images: `bands` values per pixel at band_start + i·band_step nm (linear in
  // between, held beyond the ends), radiance applied.
  int bands = 0;
  double band_start = 0.0, band_step = 0.0;
  std::vector<float> values;
  // Per pixel: the luminance Y (∫ L ȳ dλ / ∫ ȳ dλ) the importance sampling follows.
  std::vector<float> luminance;
  // The solid-angle weighted mean radiance (for the light's power and `stokes info`).
  Spectrum mean = Spectrum::constant(0.0);
  size_t distinct_colours = 0;  // RGB: the number of uplift fits made
  bool interpolated = false;    // RGB: the coefficients interpolated from the grid of fits
  double load_ms = 0.0;
};

// The world direction of image coordinates (u, v) ∈ [0, 1]², and back ((u, v) of a unit
// world direction), with the convention above.
void environment_direction(double u, double v, double rotation_rad, double d[3]);
void environment_coordinates(const double d[3], double rotation_rad, double* u, double* v);

// Reads `ext` (a STOKES_environment object with "image") relative to ctx.base_dir. Throws
// InputError through ctx naming the scene, "STOKES_environment.<field>" and the image file.
std::shared_ptr<const EnvironmentImage> parse_environment_image(const nlohmann::json& ext, const JsonContext& ctx);

// STOKES_environment {"sky": {...}}: the sky, tabulated for its sampling (kSkyGrid).
std::shared_ptr<const EnvironmentImage> parse_environment_sky(const nlohmann::json& ext, const JsonContext& ctx);
std::shared_ptr<EnvironmentImage> make_environment_sky(const SkyModel& sky);
constexpr int kSkyGridWidth = 128, kSkyGridHeight = 64;

// The image alone (tests, tools): throws InputError "<file>: <problem>".
std::shared_ptr<EnvironmentImage> load_environment_image(const std::filesystem::path& file, double radiance,
                                                         double rotation_deg);

}  // namespace stokes

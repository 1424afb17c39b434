#pragma once
// The film: what the renderer accumulated per pixel (band-averaged spectral radiance and
// CIE XYZ), and the files made from it: an OpenEXR image in the spectral layout of Fichet,
// Pacanowski & Wilkie, "An OpenEXR Layout for Spectral Images" (JCGT 10(3), 2021), and an
// 8-bit sRGB PNG preview beside it.
//
// Both writers are atomic: they write a temporary file in the target's directory and
// rename(2) it over the target only once everything was written and flushed to disk. On
// any failure the temporary is removed and the target is neither created nor replaced,
// so a file at the output path is always complete.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace stokes {

// Spectral bands of the film: [start, end) cut into count() equal bands of width `step`
// nm (the command line's --bands START:END:STEP; the default 380:780:10 gives 40 bands
// centred at 385, 395, ..., 775 nm).
struct BandLayout {
  double start = 380, end = 780, step = 10;

  // round((end - start) / step); 0 for a layout with no band.
  int count() const;
  // Edges and centre of band i (0 <= i < count()). Computed from start, end and count()
  // so that lo(0) == start and hi(count() - 1) == end exactly.
  double lo(int i) const;
  double hi(int i) const;
  double centre(int i) const;
  // "START:END:STEP" in the notation parse() accepts (shortest round-trip decimals).
  std::string spec() const;

  // Parses "START:END:STEP" (nanometres, decimal point '.', independent of the locale).
  // Throws UsageError (exit status 2) naming --bands when the text is malformed or not
  // finite, STEP <= 0, END <= START, START < 300 or END > 830, (END - START) is not a
  // whole multiple of STEP, or there would be more than 1000 bands.
  static BandLayout parse(const std::string& spec);

  static constexpr double kMinWavelength = 300, kMaxWavelength = 830;
  static constexpr int kMaxBands = 1000;
};

// What the renderer's kernels refused over a render (kernels/shared/wavefront_params.h,
// STOKES_FILM_COUNTERS): nothing that is not finite ever reaches the film.
struct FilmCounters {
  // Samples left out because a value they would add to their pixel was NaN or infinite;
  // a pixel's mean is over the samples it kept.
  uint64_t nonfinite_samples = 0;
  // Rays not traced because their origin or direction was not finite, or the direction
  // was zero (a camera without a basis, ...): their paths ended there.
  uint64_t invalid_rays = 0;
  bool any() const { return nonfinite_samples != 0 || invalid_rays != 0; }
  // "3 samples with a NaN or infinite value dropped, 5 rays not traced (non-finite or zero
  // direction)"; "" when there is nothing to say.
  std::string summary() const;
};

// The accumulated image. Pixel (x, y) with y = 0 the top row.
struct FilmImage {
  int width = 0, height = 0;
  BandLayout bands;
  // bands.count() floats per pixel, pixel-major: index (y*width + x)*bands.count() + b.
  // Band-averaged spectral radiance in W·m⁻²·sr⁻¹·nm⁻¹: the ratio estimator of
  // docs/rendering.md, "Spectral bands" (film/band_estimator.h).
  std::vector<float> s0;
  // bands.count() floats per pixel, laid out like s0: how much of each band the pixel's
  // samples covered, C = Σ w_k / (n Δ) over the wavelength lanes k that fell in the band
  // (w_k = 1 / (N p(λ_k)), n the pixel's samples, Δ the band's width); its expectation is
  // 1, and 0 means no lane fell in the band (s0 was filled from elsewhere). s0 × C is the
  // unbiased per-sample band estimate Σ w_k L_k / (n Δ) (0 where C is 0), linear in the
  // samples: what merges of images add up (film/film_merge.h) and what the sensor and
  // camera-response outputs integrate. Written as the channels stokes.coverage.<λ>nm.
  // Empty for an image that does not come from a film (or from an EXR without them).
  std::vector<float> band_coverage;
  // 3 floats per pixel: CIE 1931 XYZ normalised so that a constant spectral radiance of 1
  // has Y = 1 (XYZ = ∫ L x̄ dλ / ∫ ȳ dλ).
  std::vector<float> xyz;
  uint64_t samples_per_pixel = 0;
  // What the user asked for; samples_per_pixel < samples_requested when interrupted.
  uint64_t samples_requested = 0;
  // What the kernels dropped (written as stokes:nonFiniteSamples, stokes:invalidRays).
  FilmCounters counters;
  // Extra string attributes of the EXR, e.g. "stokes:scene", "stokes:device",
  // "stokes:commit", "stokes:wavelengths". Keys must not be names the writer sets itself.
  std::map<std::string, std::string> metadata;

  bool complete() const { return samples_per_pixel >= samples_requested; }
  size_t pixel_count() const {
    return width > 0 && height > 0 ? size_t(width) * size_t(height) : 0;
  }
  // 3 floats per pixel: linear sRGB (Rec. 709 primaries, D65 white) from xyz.
  std::vector<float> linear_srgb() const;
};

// Layers of the EXR beyond S0 and its RGB preview. Everything here is optional; an empty
// ExrLayers gives a plain (unpolarised) spectral image.
struct ExrLayers {
  // Stokes components S1, S2, S3 (index 0, 1, 2), each laid out like FilmImage::s0
  // (bands.count() floats per pixel, pixel-major); an empty vector leaves the component
  // out. Written as channels S1.<λ>nm, S2.<λ>nm, S3.<λ>nm.
  std::array<std::vector<float>, 3> stokes;
  // Further named channels, one float per pixel (index y*width + x), e.g. RGB views of
  // the Stokes components "S1.R", "S1.G", "S1.B". Names must be unique and must not clash
  // with the channels written from the image and `stokes`.
  std::vector<std::pair<std::string, std::vector<float>>> channels;
  // "left" or "right" (the JCGT layout's polarisationHandedness attribute). Required when
  // any S1, S2 or S3 channel is written (from `stokes` or a channel name starting with
  // "S1.", "S2." or "S3."); the attribute is written only then.
  std::string polarisation_handedness;
  // Camera raw colour (film/camera_response.h): 3 floats per pixel written as R, G, B
  // instead of image.linear_srgb(); the chromaticities attribute is then left out (the
  // channels are not sRGB). Empty: linear sRGB from the image's XYZ.
  std::vector<float> rgb;
};

// Name of the channel of Stokes component `component` (0..3) at wavelength `lambda_nm` in
// the JCGT spectral layout: "S<component>.<λ>nm" with six decimals and a comma as decimal
// separator, e.g. (0, 550) -> "S0.550,000000nm", (0, 397.5) -> "S0.397,500000nm".
std::string spectral_channel_name(int component, double lambda_nm);

// Writes the image as OpenEXR (single part, scan lines, ZIP compression, 32-bit FLOAT
// channels):
//   S0.<λ>nm for each band centre, R, G, B (linear sRGB), the S1..S3 and extra channels
//   of `layers`;
//   attributes spectralLayoutVersion = "1.0", emissiveUnits = "W.m^-2.sr^-1",
//   chromaticities (Rec. 709 primaries, D65 white), polarisationHandedness (only with
//   S1..S3), int stokes:samplesPerPixel, stokes:samplesRequested, stokes:nonFiniteSamples
//   and stokes:invalidRays (image.counters; each written as a decimal string attribute
//   instead when the count does not fit an int), string stokes:complete
//   ("true"/"false"), string stokes:bands (BandLayout::spec()), and the image's metadata
//   as string attributes.
// Compression runs on OpenEXR's global thread pool; when the program has not sized it
// (Imf::globalThreadCount() == 0), the first call sets it to the hardware thread count
// (at most 16).
// Throws InputError "cannot write <path>: <reason>" when the file cannot be written
// (directory missing or not writable, disk full, ...), and Error when the image or layers
// are inconsistent (sizes, names, handedness); in every case nothing is left at `path`
// that was not there before, and no temporary file remains.
// With ExrPixels::kHalf every channel is written as a 16-bit half float instead (half the
// file; 11 significant bits, values beyond ±65504 become infinite, below 6e-8 zero).
enum class ExrPixels { kFloat, kHalf };
void write_exr(const std::filesystem::path& path, const FilmImage& image,
               const ExrLayers& layers = {}, ExrPixels pixels = ExrPixels::kFloat);

// The `percent` (0..100) percentile of the pixels' luminance Y (FilmImage::xyz), nearest
// rank over every pixel (dark ones included); 0 for an empty image.
double luminance_percentile(const FilmImage& image, double percent);
// --exposure auto: the exposure in stops that brings this percentile of Y to 1 (white in
// the preview): log2(1 / Y_p); 0 when Y_p is not positive (a black image).
constexpr double kAutoExposurePercentile = 99;
double auto_exposure_ev(const FilmImage& image);

// The sRGB transfer function of a linear value scaled to 8 bits: clamp to [0, 1] (NaN
// counts as 0), encode (12.92 v below 0.0031308, else 1.055 v^(1/2.4) - 0.055), and
// round to the nearest of 0..255.
uint8_t encode_srgb8(double linear);

// Writes an 8-bit RGB PNG of image.linear_srgb() multiplied by 2^exposure_ev, each
// component through encode_srgb8. Atomic like write_exr, with the same errors.
void write_png_preview(const std::filesystem::path& path, const FilmImage& image,
                       double exposure_ev = 0.0);

// An 8-bit RGB PNG (rows from the top, 3 bytes per pixel), written atomically.
void write_rgb8_png(const std::filesystem::path& path, int width, int height, const std::vector<uint8_t>& rgb);

// The PNG preview's path beside an EXR: "out.exr" -> "out.png", "dir/a.b.exr" ->
// "dir/a.b.png"; a path with no extension gets ".png" appended.
std::filesystem::path preview_path_for(const std::filesystem::path& exr_path);

}  // namespace stokes

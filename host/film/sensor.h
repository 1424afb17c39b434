#pragma once
// What a division-of-focal-plane polarisation camera records (docs/polarisation-imaging.md):
// a mosaic of sub-pixels, each behind a partial linear polariser, in 2×2 cells (the Sony
// layout by default: row 0: 90°, 45°; row 1: 135°, 0°), for polcam-rgb under an RGGB colour
// filter array whose colours change from cell to cell (the IMX250MYR arrangement).
//
// A sub-pixel is one rendered pixel, so the mosaic is computed exactly on the host from the
// Stokes film of a --stokes render: for the sub-pixel at (x, y) with polariser angle θ and
// channel c,
//   mosaic(x, y) = Σ_b w_c(b) · [a0 S0_b + a1 S1_b + a2 S2_b],
//   a0 = ½ t (1 + 1/e),  (a1, a2) = ½ t (1 − 1/e) (cos 2θ, sin 2θ)
// (the first row of the Mueller matrix of a polariser at θ with transmittance t and
// extinction ratio e, ideal: 1/e = 0), with S_b the band-averaged Stokes components in the
// image's frame (x = the image's horizontal, y = up: docs/polarisation.md) — their unbiased
// per-sample estimates (the bands times their coverage: film/band_estimator.h), so that
// the mosaic is linear in the film like XYZ and merges exactly — and w_c(b) the
// channel's spectral response integrated over band b. Nothing here touches the device.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "film/film.h"
#include "scene/scene.h"

namespace stokes {

// The channels a sensor reads from the spectral bands.
struct SensorChannels {
  std::vector<std::string> names;                 // "Y", or "R", "G", "B"
  std::vector<std::vector<double>> band_weights;  // [channel][band]: w_c(b)
  bool camera_raw = false;                        // from a CameraResponse (else CIE 1931)
  std::string description;                        // for the headers
};

// CIE 1931 channels over `bands`: one channel Y, w(b) = ∫_band ȳ dλ / ∫ ȳ dλ (so a constant
// spectral radiance of 1 reads 1, the film's normalisation), or three channels of linear
// sRGB (Rec. 709 primaries, D65 white) from x̄, ȳ, z̄ the same way.
SensorChannels cie_sensor_channels(int channel_count, const BandLayout& bands);

// Coefficients (a0, a1, a2) of S0, S1, S2 that the sub-pixel's polariser at `angle_deg`
// passes (the formula above).
std::array<double, 3> analyser_row(const CameraSensor& sensor, double angle_deg);

// The polariser angle (degrees, as given) and the colour channel (0 for mono; 0 R, 1 G,
// 2 B for polcam-rgb) of the sub-pixel at column x, row y (row 0 at the top).
double subpixel_angle_deg(const CameraSensor& sensor, int x, int y);
int subpixel_channel(const CameraSensor& sensor, int x, int y);

// The channels a sensor of this type needs: 1 (polcam-mono) or 3 (polcam-rgb).
int sensor_channel_count(SensorType type);

// The mosaic, one float per pixel (index y·width + x), from the film of a --stokes render
// (image.s0 and layers.stokes[0], [1]: S1, S2). Throws Error when the sensor's type is
// kNone, the channel count does not fit the sensor, or S1/S2 are missing.
std::vector<float> sensor_mosaic(const CameraSensor& sensor, const SensorChannels& channels,
                                 const FilmImage& image, const ExrLayers& layers);

// The Stokes image in the sensor's channels at every pixel (what an ideal demosaicing of an
// ideal sensor recovers): S0, S1, S2 of the bands weighted by each channel's response,
// named "sensor.S0", "sensor.S1", "sensor.S2" (one channel) or "sensor.S0.R", ...,
// "sensor.S2.B" (three). One float per pixel each; from the same film as sensor_mosaic.
std::vector<std::pair<std::string, std::vector<float>>> sensor_stokes_channels(const SensorChannels& channels,
                                                                               const FilmImage& image,
                                                                               const ExrLayers& layers);

// String attributes describing the mosaic, for the EXR header and the PNG's text chunks:
// stokes:sensor, stokes:sensorAngles ("90 45; 135 0": row 0; row 1, degrees from the
// image's horizontal, counter-clockwise, y up), stokes:sensorCFA, stokes:sensorTransmittance,
// stokes:sensorExtinctionRatio ("ideal" or the number), stokes:sensorResponse and, when
// png_scale > 0, stokes:mosaicPngScale (the PNG holds round(mosaic × scale)).
std::map<std::string, std::string> sensor_metadata(const CameraSensor& sensor, const SensorChannels& channels,
                                                   double png_scale);

// The 16-bit PNG's scale: PNG value = mosaic × 65535 · 2^exposure_ev (so a mosaic value of
// 1 is white at exposure 0, as in the preview), clamped to [0, 65535] and rounded.
double mosaic_png_scale(double exposure_ev);
// Converts the mosaic to 16-bit values with that scale (NaN and negatives: 0).
std::vector<uint16_t> quantise_mosaic(const std::vector<float>& mosaic, double scale);

// A 16-bit greyscale PNG (rows from the top), with tEXt chunks for `text` (keys of 1..79
// Latin-1 characters), written atomically (InputError "cannot write <path>: ...").
void write_gray16_png(const std::filesystem::path& path, int width, int height, const std::vector<uint16_t>& pixels,
                      const std::map<std::string, std::string>& text = {});

// The paths of the mosaic PNG ("out.exr" -> "out.mosaic.png") and of the four demosaiced
// angle previews written with --polvis ("out.pol090.png", ..., named after the cell's
// angles in [0, 180); positions r0c0 ... appended when two names would clash), in the order
// of the cell: row 0 column 0, row 0 column 1, row 1 column 0, row 1 column 1.
std::filesystem::path mosaic_png_path(const std::filesystem::path& exr_path);
std::vector<std::filesystem::path> polcam_view_paths(const std::filesystem::path& exr_path,
                                                     const CameraSensor& sensor);

// Bilinear demosaicing: for each of the four cell positions (order as above), the image of
// that polariser angle at every pixel, channels.size() floats per pixel, interpolated from
// the sub-pixels of that angle (and, for polcam-rgb, that colour) with a tent of the
// sampling period (2 pixels mono, 4 colour) normalised over the samples it covers.
std::vector<std::vector<float>> demosaic_angles(const CameraSensor& sensor, int channel_count, int width, int height,
                                                const std::vector<float>& mosaic);

// Writes the four demosaiced angle images as 8-bit sRGB PNGs (value × 2^exposure_ev ×
// gain per channel; mono as grey) at polcam_view_paths(exr_path, sensor). Returns them.
std::vector<std::filesystem::path> write_polcam_views(const std::filesystem::path& exr_path,
                                                      const CameraSensor& sensor, int channel_count, int width,
                                                      int height, const std::vector<float>& mosaic,
                                                      double exposure_ev, const std::vector<double>& gains = {});

}  // namespace stokes

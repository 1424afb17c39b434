#pragma once
// Camera raw colour (docs/polarisation-imaging.md, "Camera spectral response"): a camera's
// spectral response, one curve per channel (STOKES_camera "response"), applied to the
// film's bands instead of the CIE 1931 observer:
//   raw_c = Σ_b L_b ∫_band b r_c(λ) dλ  (≈ ∫ L(λ) r_c(λ) dλ over the film's bands),
// with L_b the band-averaged spectral radiance (its unbiased per-sample estimate, the band
// times its coverage: film/band_estimator.h, linear in the film as XYZ is). No normalisation: a constant spectral
// radiance of 1 under a response of 1 over [a, b] reads b − a. The response outside the
// film's bands (--bands, default 380–780 nm) is not seen.
#include <filesystem>
#include <vector>

#include "film/film.h"
#include "film/sensor.h"
#include "scene/scene.h"

namespace stokes {

// The response's channels over `bands` (camera_raw = true).
SensorChannels response_sensor_channels(const CameraResponse& response, const BandLayout& bands);

// 3 floats per pixel of camera raw colour from image.s0 (a one-channel response gives
// R = G = B), for ExrLayers::rgb.
std::vector<float> camera_raw_rgb(const SensorChannels& channels, const FilmImage& image);

// The PNG preview of camera raw colour: each channel × gain (white_balance, none: 1) ×
// 2^exposure_ev through the sRGB transfer function (encode_srgb8). Atomic like the
// other writers.
void write_camera_raw_preview(const std::filesystem::path& path, int width, int height,
                              const std::vector<float>& raw_rgb, double exposure_ev,
                              const std::vector<double>& white_balance);

}  // namespace stokes

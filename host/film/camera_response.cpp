#include "film/camera_response.h"

#include "film/band_estimator.h"

#include <cmath>

#include "common/error.h"

namespace stokes {

SensorChannels response_sensor_channels(const CameraResponse& response, const BandLayout& bands) {
  if (response.channels.empty() || response.channels.size() != response.curves.size())
    throw Error("a camera response needs one curve per channel", kExitInputError);
  SensorChannels ch;
  ch.names = response.channels;
  ch.camera_raw = true;
  for (const Spectrum& r : response.curves) {
    std::vector<double> w(size_t(bands.count()));
    for (int b = 0; b < bands.count(); ++b) w[size_t(b)] = r.integral(bands.lo(b), bands.hi(b));
    ch.band_weights.push_back(std::move(w));
  }
  ch.description = "STOKES_camera.response (" + std::to_string(ch.names.size()) +
                   (ch.names.size() == 1 ? " channel" : " channels") +
                   "), integral of L(lambda) r(lambda) d(lambda) over the film's bands " + bands.spec() + " nm";
  return ch;
}

std::vector<float> camera_raw_rgb(const SensorChannels& channels, const FilmImage& image) {
  const size_t npix = image.pixel_count(), nb = size_t(image.bands.count());
  const size_t nc = channels.band_weights.size();
  if ((nc != 1 && nc != 3) || image.s0.size() != npix * nb)
    throw Error("camera raw colour needs 1 or 3 channels and the film's bands", kExitInputError);
  for (const auto& w : channels.band_weights)
    if (w.size() != nb) throw Error("the camera response does not fit the bands", kExitInputError);
  // the unbiased band estimates: camera raw colour is linear in the film, as XYZ is
  // (film/band_estimator.h)
  const std::vector<double> u = unbiased_bands(image.s0, image);
  std::vector<float> rgb(npix * 3);
  for (size_t p = 0; p < npix; ++p)
    for (size_t c = 0; c < 3; ++c) {
      const std::vector<double>& w = channels.band_weights[nc == 1 ? 0 : c];
      double v = 0.0;
      for (size_t b = 0; b < nb; ++b) v += w[b] * u[p * nb + b];
      rgb[p * 3 + c] = float(v);
    }
  return rgb;
}

void write_camera_raw_preview(const std::filesystem::path& path, int width, int height,
                              const std::vector<float>& raw_rgb, double exposure_ev,
                              const std::vector<double>& white_balance) {
  if (width <= 0 || height <= 0 || raw_rgb.size() != size_t(width) * size_t(height) * 3)
    throw Error("cannot write " + path.string() + ": wrong image size", kExitInputError);
  if (!std::isfinite(exposure_ev))
    throw Error("cannot write " + path.string() + ": the exposure is not finite", kExitInputError);
  const double scale = std::exp2(exposure_ev);
  std::vector<uint8_t> px(raw_rgb.size());
  for (size_t i = 0; i < raw_rgb.size(); ++i) {
    const size_t c = white_balance.size() == 1 ? 0 : i % 3;
    const double g = c < white_balance.size() ? white_balance[c] : 1.0;
    px[i] = encode_srgb8(double(raw_rgb[i]) * g * scale);
  }
  write_rgb8_png(path, width, height, px);
}

}  // namespace stokes

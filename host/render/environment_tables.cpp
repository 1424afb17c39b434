#include "render/environment_tables.h"

#include <cmath>

namespace stokes {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kHeader = 16;  // ENV_HEADER, kernels/environment.h
}  // namespace

std::vector<double> environment_pixel_probabilities(const EnvironmentImage& img) {
  const size_t W = (size_t)img.width, H = (size_t)img.height;
  std::vector<double> p(W * H, 0.0);
  double total = 0.0;
  for (size_t y = 0; y < H; ++y) {
    const double omega = 4.0 * kPi / (double)W * std::sin(kPi * ((double)y + 0.5) / (double)H) *
                         std::sin(0.5 * kPi / (double)H);
    for (size_t x = 0; x < W; ++x) total += p[y * W + x] = (double)img.luminance[y * W + x] * omega;
  }
  if (!(total > 0.0) || !std::isfinite(total)) {  // nothing to follow: uniform in solid angle
    total = 0.0;
    for (size_t y = 0; y < H; ++y)
      for (size_t x = 0; x < W; ++x)
        total += p[y * W + x] = std::sin(kPi * ((double)y + 0.5) / (double)H);
  }
  for (double& v : p) v /= total;
  return p;
}

DeviceLight add_environment_sky(const EnvironmentImage& img, int sky_row, int mean_row, std::vector<float>& spectra) {
  DeviceLight l = add_environment_image(img, sky_row, mean_row, spectra);
  l.type = LIGHT_ENVIRONMENT_SKY;
  float* e = &spectra[(size_t)l.prim * SPECTRUM_SAMPLES];
  const SkyModel& sky = *img.sky;
  for (int i = 0; i < 3; ++i) e[8 + i] = (float)sky.sun_direction[i];
  e[11] = (float)sky.dolp_max;
  e[12] = (float)std::cos(sky.sun_angular_radius_rad);
  e[13] = -1.0f;  // no sun (set_environment_sun)
  return l;
}

DeviceLight environment_sun_light(const DeviceLight& sky_light, int sun_row, int sun_index, double sun_radius_rad,
                                  std::vector<float>& spectra) {
  float* e = &spectra[(size_t)sky_light.prim * SPECTRUM_SAMPLES];
  e[13] = (float)sun_index;
  DeviceLight l{};
  l.type = LIGHT_SUN;
  l.spectrum = sun_row;
  l.prim = -1;
  for (int i = 0; i < 3; ++i) l.dir[i] = e[8 + i];
  l.cos_outer = e[12];
  // 1 − cos(radius) = 2 sin²(radius / 2), without float's cancellation
  l.area = (float)(2.0 * std::sin(0.5 * sun_radius_rad) * std::sin(0.5 * sun_radius_rad));
  return l;
}

DeviceLight add_environment_image(const EnvironmentImage& img, int d65_row, int mean_row, std::vector<float>& spectra) {
  const size_t W = (size_t)img.width, H = (size_t)img.height;
  const std::vector<double> p = environment_pixel_probabilities(img);
  const size_t per_pixel = img.sky ? 0 : img.spectral ? (size_t)img.bands : 4;
  const size_t floats = kHeader + (H + 1) + H * (W + 1) + W * H * per_pixel;
  const size_t rows = (floats + SPECTRUM_SAMPLES - 1) / SPECTRUM_SAMPLES;
  const size_t base = spectra.size();
  DeviceLight l{};
  l.type = LIGHT_ENVIRONMENT_IMAGE;
  l.prim = (int)(base / SPECTRUM_SAMPLES);
  l.spectrum = mean_row;
  spectra.resize(base + rows * SPECTRUM_SAMPLES, 0.0f);
  float* e = &spectra[base];
  e[0] = (float)W;
  e[1] = (float)H;
  e[2] = img.spectral ? (float)img.bands : 0.0f;
  e[3] = (float)img.band_start;
  e[4] = (float)img.band_step;
  e[5] = (float)std::cos(img.rotation_rad);
  e[6] = (float)std::sin(img.rotation_rad);
  e[7] = (float)d65_row;
  // marginal over rows, then each row's conditional over its columns (double sums, so the
  // last entry is exactly 1)
  float* marginal = e + kHeader;
  float* conditional = marginal + (H + 1);
  std::vector<double> row_sum(H, 0.0);
  for (size_t y = 0; y < H; ++y)
    for (size_t x = 0; x < W; ++x) row_sum[y] += p[y * W + x];
  double acc = 0.0;
  marginal[0] = 0.0f;
  for (size_t y = 0; y < H; ++y) {
    acc += row_sum[y];
    marginal[y + 1] = (float)acc;
  }
  marginal[H] = 1.0f;
  for (size_t y = 0; y < H; ++y) {
    float* c = conditional + y * (W + 1);
    double a = 0.0;
    c[0] = 0.0f;
    for (size_t x = 0; x < W; ++x) {
      a += row_sum[y] > 0.0 ? p[y * W + x] / row_sum[y] : 1.0 / (double)W;
      c[x + 1] = (float)a;
    }
    c[W] = 1.0f;
  }
  float* px = conditional + H * (W + 1);
  if (img.sky) {
  } else if (img.spectral)
    std::copy(img.values.begin(), img.values.end(), px);
  else
    std::copy(img.coefficients.begin(), img.coefficients.end(), px);
  return l;
}

}  // namespace stokes

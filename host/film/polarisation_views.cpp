#include "film/polarisation_views.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "common/error.h"
#include "film/film.h"

namespace stokes {
namespace {

constexpr double kPi = 3.14159265358979323846;

uint8_t to8(double linear) { return encode_srgb8(std::clamp(linear, 0.0, 1.0)); }

// HSV (h in [0, 1)) to linear RGB
void hsv(double h, double s, double v, double rgb[3]) {
  const double h6 = (h - std::floor(h)) * 6.0;
  const int i = (int)h6 % 6;
  const double f = h6 - std::floor(h6), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  const double table[6][3] = {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}};
  for (int c = 0; c < 3; ++c) rgb[c] = table[i][c];
}

}  // namespace

PolarisationView polarisation_view(float s0, float s1, float s2, float s3) {
  PolarisationView v{0, 0, 0, 0};
  if (!(s0 > 0.0f)) return v;
  const double lin = std::sqrt((double)s1 * s1 + (double)s2 * s2);
  v.dop = (float)std::min(1.0, std::sqrt(lin * lin + (double)s3 * s3) / s0);
  v.dolp = (float)std::min(1.0, lin / s0);
  double a = 0.5 * std::atan2((double)s2, (double)s1);
  if (a < 0) a += kPi;
  v.aolp = (float)a;
  v.circular = (float)std::clamp((double)s3 / s0, -1.0, 1.0);
  return v;
}

std::vector<std::filesystem::path> polarisation_view_paths(const std::filesystem::path& exr_path) {
  std::filesystem::path base = exr_path;
  base.replace_extension();
  return {base.string() + ".dop.png", base.string() + ".aolp.png", base.string() + ".circular.png"};
}

std::vector<std::filesystem::path> write_polarisation_views(const std::filesystem::path& exr_path, int width,
                                                             int height, const std::vector<float>& xyz) {
  const size_t npix = (size_t)width * height;
  if (xyz.size() != npix * 12)
    throw Error("polarisation views need S0..S3 (render with --stokes)", kExitUsageError);
  std::vector<uint8_t> dop(npix * 3), aolp(npix * 3), circ(npix * 3);
  for (size_t p = 0; p < npix; ++p) {
    const float* c = &xyz[p * 12];
    const PolarisationView v = polarisation_view(c[1], c[4], c[7], c[10]);  // Y of S0..S3
    for (int k = 0; k < 3; ++k) dop[p * 3 + k] = to8(v.dop);
    double rgb[3] = {0, 0, 0};
    if (c[1] > 0.0f) hsv(v.aolp / kPi, v.dolp, 1.0, rgb);
    for (int k = 0; k < 3; ++k) aolp[p * 3 + k] = to8(rgb[k]);
    const double m = std::fabs(v.circular);
    const double blue[3] = {0.0, 0.35, 1.0}, yellow[3] = {1.0, 0.8, 0.0};
    for (int k = 0; k < 3; ++k) circ[p * 3 + k] = to8(m * (v.circular > 0 ? blue[k] : yellow[k]));
  }
  const std::vector<std::filesystem::path> out = polarisation_view_paths(exr_path);
  write_rgb8_png(out[0], width, height, dop);
  write_rgb8_png(out[1], width, height, aolp);
  write_rgb8_png(out[2], width, height, circ);
  return out;
}

}  // namespace stokes

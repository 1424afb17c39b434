// The polarisation camera's mosaic, its 16-bit PNG and its demosaiced angle previews.
#include "film/sensor.h"

#include "film/band_estimator.h"

#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "common/error.h"
#include "film/atomic_file.h"
#include "spectra/colour.h"

// stb_image_write's deflate, exported by the stb library but declared only in its
// implementation part.
extern "C" unsigned char* stbi_zlib_compress(unsigned char* data, int data_len, int* out_len, int quality);

namespace stokes {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string fmt(double v) {
  std::ostringstream ss;
  ss.precision(9);
  ss << v;
  return ss.str();
}

// ∫ over band b of a spectrum, divided by `norm`.
std::vector<double> band_integrals(const Spectrum& s, const BandLayout& bands, double norm) {
  std::vector<double> w(size_t(bands.count()));
  for (int b = 0; b < bands.count(); ++b) w[size_t(b)] = s.integral(bands.lo(b), bands.hi(b)) / norm;
  return w;
}

uint32_t crc32(const unsigned char* data, size_t n, uint32_t crc = 0) {
  static uint32_t table[256];
  static bool ready = [] {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
      table[i] = c;
    }
    return true;
  }();
  (void)ready;
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

void put_u32(std::string& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(char((v >> s) & 0xff));
}

void put_chunk(std::string& out, const char type[4], const std::string& data) {
  put_u32(out, uint32_t(data.size()));
  const size_t start = out.size();
  out.append(type, 4);
  out += data;
  put_u32(out, crc32(reinterpret_cast<const unsigned char*>(out.data() + start), out.size() - start));
}

// The name of an angle's preview: "pol" and the angle in [0, 180) in whole degrees, or
// with up to three decimals when it is not whole ("pol022.5").
std::string angle_tag(double deg) {
  double a = std::fmod(deg, 180.0);
  if (a < 0) a += 180.0;
  const long long milli = std::llround(a * 1000.0) % 180000;
  std::string s = std::to_string(milli / 1000);
  s.insert(0, s.size() < 3 ? 3 - s.size() : 0, '0');
  long long frac = milli % 1000;
  if (frac) {
    std::string f = std::to_string(frac);
    f.insert(0, 3 - f.size(), '0');
    while (f.back() == '0') f.pop_back();
    s += "." + f;
  }
  return "pol" + s;
}

void check_sensor_image(const CameraSensor& sensor, int channel_count, int width, int height, size_t values,
                        const char* what) {
  if (sensor.type == SensorType::kNone) throw Error(std::string(what) + ": no sensor", kExitInputError);
  if (channel_count != sensor_channel_count(sensor.type))
    throw Error(std::string(what) + ": " + std::to_string(channel_count) + " channels for a sensor that reads " +
                    std::to_string(sensor_channel_count(sensor.type)),
                kExitInputError);
  if (width <= 0 || height <= 0 || values != size_t(width) * size_t(height))
    throw Error(std::string(what) + ": the mosaic does not fit the image size", kExitInputError);
}

}  // namespace

SensorChannels cie_sensor_channels(int channel_count, const BandLayout& bands) {
  const CieObserver& cie = cie1931();
  SensorChannels ch;
  if (channel_count == 1) {
    ch.names = {"Y"};
    ch.band_weights = {band_integrals(cie.y, bands, cie.y_integral)};
    ch.description = "CIE 1931 y-bar / integral of y-bar (luminance, a constant spectral radiance of 1 reads 1)";
    return ch;
  }
  if (channel_count != 3) throw Error("a sensor reads 1 or 3 channels", kExitInputError);
  const std::vector<double> x = band_integrals(cie.x, bands, cie.y_integral),
                            y = band_integrals(cie.y, bands, cie.y_integral),
                            z = band_integrals(cie.z, bands, cie.y_integral);
  ch.names = {"R", "G", "B"};
  ch.band_weights.assign(3, std::vector<double>(x.size()));
  for (size_t b = 0; b < x.size(); ++b) {
    const Vec3d rgb = xyz_to_linear_srgb({x[b], y[b], z[b]});
    for (size_t c = 0; c < 3; ++c) ch.band_weights[c][b] = rgb[c];
  }
  ch.description = "linear sRGB (Rec. 709 primaries, D65 white) from CIE 1931 x-bar, y-bar, z-bar";
  return ch;
}

int sensor_channel_count(SensorType type) { return type == SensorType::kPolcamRgb ? 3 : 1; }

std::array<double, 3> analyser_row(const CameraSensor& sensor, double angle_deg) {
  const double leak = sensor.extinction_ratio > 0.0 ? 1.0 / sensor.extinction_ratio : 0.0;
  const double t = sensor.transmittance;
  const double two = 2.0 * angle_deg * kPi / 180.0;
  const double d = 0.5 * t * (1.0 - leak);
  return {0.5 * t * (1.0 + leak), d * std::cos(two), d * std::sin(two)};
}

double subpixel_angle_deg(const CameraSensor& sensor, int x, int y) {
  return sensor.angles_deg[size_t(y & 1)][size_t(x & 1)];
}

int subpixel_channel(const CameraSensor& sensor, int x, int y) {
  if (sensor.type != SensorType::kPolcamRgb) return 0;
  const int cy = (y >> 1) & 1, cx = (x >> 1) & 1;  // the 2×2 polariser cell's place in RGGB
  return cy == 0 ? (cx == 0 ? 0 : 1) : (cx == 0 ? 1 : 2);
}

std::vector<float> sensor_mosaic(const CameraSensor& sensor, const SensorChannels& channels, const FilmImage& image,
                                 const ExrLayers& layers) {
  const int nb = image.bands.count();
  const size_t npix = image.pixel_count();
  check_sensor_image(sensor, int(channels.names.size()), image.width, image.height, npix, "the sensor's mosaic");
  if (image.s0.size() != npix * size_t(nb) || layers.stokes[0].size() != image.s0.size() ||
      layers.stokes[1].size() != image.s0.size())
    throw Error("the sensor's mosaic needs S0, S1 and S2 of every band (a --stokes render)", kExitInputError);
  for (const auto& w : channels.band_weights)
    if (w.size() != size_t(nb)) throw Error("the sensor's response does not fit the bands", kExitInputError);
  std::array<std::array<std::array<double, 3>, 2>, 2> rows;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) rows[size_t(r)][size_t(c)] = analyser_row(sensor, sensor.angles_deg[size_t(r)][size_t(c)]);
  // the unbiased band estimates: the mosaic is linear in the film (film/band_estimator.h)
  const std::vector<double> u0 = unbiased_bands(image.s0, image), u1 = unbiased_bands(layers.stokes[0], image),
                            u2 = unbiased_bands(layers.stokes[1], image);
  std::vector<float> out(npix);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const size_t p = size_t(y) * size_t(image.width) + size_t(x);
      const std::array<double, 3>& a = rows[size_t(y & 1)][size_t(x & 1)];
      const std::vector<double>& w = channels.band_weights[size_t(subpixel_channel(sensor, x, y))];
      const double* s0 = &u0[p * size_t(nb)];
      const double* s1 = &u1[p * size_t(nb)];
      const double* s2 = &u2[p * size_t(nb)];
      double v = 0.0;
      for (int b = 0; b < nb; ++b) v += w[size_t(b)] * (a[0] * s0[b] + a[1] * s1[b] + a[2] * s2[b]);
      out[p] = float(v);
    }
  return out;
}

std::vector<std::pair<std::string, std::vector<float>>> sensor_stokes_channels(const SensorChannels& channels,
                                                                               const FilmImage& image,
                                                                               const ExrLayers& layers) {
  const int nb = image.bands.count();
  const size_t npix = image.pixel_count();
  if (image.s0.size() != npix * size_t(nb) || layers.stokes[0].size() != image.s0.size() ||
      layers.stokes[1].size() != image.s0.size())
    throw Error("the sensor's Stokes image needs S0, S1 and S2 of every band (a --stokes render)", kExitInputError);
  std::vector<std::pair<std::string, std::vector<float>>> out;
  for (int k = 0; k < 3; ++k) {
    const std::vector<double> src = unbiased_bands(k == 0 ? image.s0 : layers.stokes[size_t(k - 1)], image);
    for (size_t c = 0; c < channels.names.size(); ++c) {
      const std::vector<double>& w = channels.band_weights[c];
      if (w.size() != size_t(nb)) throw Error("the sensor's response does not fit the bands", kExitInputError);
      std::vector<float> v(npix);
      for (size_t p = 0; p < npix; ++p) {
        double sum = 0.0;
        for (int b = 0; b < nb; ++b) sum += w[size_t(b)] * src[p * size_t(nb) + size_t(b)];
        v[p] = float(sum);
      }
      std::string name = "sensor.S" + std::to_string(k);
      if (channels.names.size() > 1) name += "." + channels.names[c];
      out.emplace_back(std::move(name), std::move(v));
    }
  }
  return out;
}

std::map<std::string, std::string> sensor_metadata(const CameraSensor& sensor, const SensorChannels& channels,
                                                   double png_scale) {
  std::map<std::string, std::string> m;
  m["stokes:sensor"] = sensor_type_name(sensor.type);
  const auto& a = sensor.angles_deg;
  m["stokes:sensorAngles"] = fmt(a[0][0]) + " " + fmt(a[0][1]) + "; " + fmt(a[1][0]) + " " + fmt(a[1][1]) +
                             " (degrees, 2x2 cell row 0; row 1, from the image's horizontal, counter-clockwise "
                             "as seen on the image with y up)";
  m["stokes:sensorCFA"] = sensor.type == SensorType::kPolcamRgb
                              ? "RGGB over the 2x2 polariser cells (4x4 superpixel; row 0: R R G G)"
                              : "none";
  m["stokes:sensorTransmittance"] = fmt(sensor.transmittance);
  m["stokes:sensorExtinctionRatio"] = sensor.extinction_ratio > 0.0 ? fmt(sensor.extinction_ratio) : "ideal";
  m["stokes:sensorResponse"] = (channels.camera_raw ? "camera raw: " : "") + channels.description;
  if (png_scale > 0.0) m["stokes:mosaicPngScale"] = fmt(png_scale);
  return m;
}

double mosaic_png_scale(double exposure_ev) { return 65535.0 * std::exp2(exposure_ev); }

std::vector<uint16_t> quantise_mosaic(const std::vector<float>& mosaic, double scale) {
  std::vector<uint16_t> q(mosaic.size());
  for (size_t i = 0; i < mosaic.size(); ++i) {
    const double v = double(mosaic[i]) * scale;
    q[i] = !(v > 0.0) ? 0 : v >= 65535.0 ? 65535 : uint16_t(std::lround(v));
  }
  return q;
}

void write_gray16_png(const std::filesystem::path& path, int width, int height, const std::vector<uint16_t>& pixels,
                      const std::map<std::string, std::string>& text) {
  if (width <= 0 || height <= 0 || pixels.size() != size_t(width) * size_t(height))
    throw Error("cannot write " + path.string() + ": wrong image size", kExitInputError);
  // scan lines with filter type 0 (none), big-endian samples
  const size_t row = 1 + 2 * size_t(width);
  std::vector<unsigned char> raw(row * size_t(height));
  for (int y = 0; y < height; ++y) {
    unsigned char* r = &raw[size_t(y) * row];
    r[0] = 0;
    for (int x = 0; x < width; ++x) {
      const uint16_t v = pixels[size_t(y) * size_t(width) + size_t(x)];
      r[1 + 2 * size_t(x)] = (unsigned char)(v >> 8);
      r[2 + 2 * size_t(x)] = (unsigned char)(v & 0xff);
    }
  }
  if (raw.size() > size_t(1) << 30) throw Error("cannot write " + path.string() + ": the image is too large for PNG", kExitInputError);
  int zlen = 0;
  unsigned char* z = stbi_zlib_compress(raw.data(), int(raw.size()), &zlen, 6);
  if (!z) throw Error("cannot write " + path.string() + ": PNG compression failed", kExitInputError);
  const std::string idat(reinterpret_cast<const char*>(z), size_t(zlen));
  std::free(z);

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_u32(ihdr, uint32_t(width));
  put_u32(ihdr, uint32_t(height));
  ihdr += std::string("\x10\x00\x00\x00\x00", 5);  // 16 bits, greyscale, deflate, filter 0, no interlace
  put_chunk(png, "IHDR", ihdr);
  for (const auto& [key, value] : text) {
    if (key.empty() || key.size() > 79 || key.find('\0') != std::string::npos || value.find('\0') != std::string::npos)
      throw Error("cannot write " + path.string() + ": bad PNG text key '" + key + "'", kExitInputError);
    put_chunk(png, "tEXt", key + std::string(1, '\0') + value);
  }
  put_chunk(png, "IDAT", idat);
  put_chunk(png, "IEND", "");
  write_file_atomically(path, png);
}

std::filesystem::path mosaic_png_path(const std::filesystem::path& exr_path) {
  std::filesystem::path p = exr_path;
  return p.replace_extension(".mosaic.png");
}

std::vector<std::filesystem::path> polcam_view_paths(const std::filesystem::path& exr_path,
                                                     const CameraSensor& sensor) {
  std::vector<std::string> tags;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) tags.push_back(angle_tag(sensor.angles_deg[size_t(r)][size_t(c)]));
  bool clash = false;
  for (size_t i = 0; i < 4; ++i)
    for (size_t j = 0; j < i; ++j) clash |= tags[i] == tags[j];
  std::vector<std::filesystem::path> out;
  for (size_t i = 0; i < 4; ++i) {
    std::string tag = tags[i];
    if (clash) tag += "_r" + std::to_string(i / 2) + "c" + std::to_string(i % 2);
    std::filesystem::path p = exr_path;
    out.push_back(p.replace_extension("." + tag + ".png"));
  }
  return out;
}

std::vector<std::vector<float>> demosaic_angles(const CameraSensor& sensor, int channel_count, int width, int height,
                                                const std::vector<float>& mosaic) {
  check_sensor_image(sensor, channel_count, width, height, mosaic.size(), "demosaicing");
  const int period = sensor.type == SensorType::kPolcamRgb ? 4 : 2;
  const size_t npix = size_t(width) * size_t(height), nc = size_t(channel_count);
  std::vector<std::vector<float>> out(4, std::vector<float>(npix * nc, 0.0f));
  std::vector<double> sum(npix * nc), weight(npix * nc);
  for (int pos = 0; pos < 4; ++pos) {
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(weight.begin(), weight.end(), 0.0);
    const int r = pos / 2, c = pos % 2;
    // splat every sample of this angle onto the pixels within its tent
    for (int sy = r; sy < height; sy += 2)
      for (int sx = c; sx < width; sx += 2) {
        const size_t ch = size_t(subpixel_channel(sensor, sx, sy));
        const double v = mosaic[size_t(sy) * size_t(width) + size_t(sx)];
        for (int dy = -(period - 1); dy <= period - 1; ++dy) {
          const int y = sy + dy;
          if (y < 0 || y >= height) continue;
          const double wy = 1.0 - std::abs(dy) / double(period);
          for (int dx = -(period - 1); dx <= period - 1; ++dx) {
            const int x = sx + dx;
            if (x < 0 || x >= width) continue;
            const double w = wy * (1.0 - std::abs(dx) / double(period));
            const size_t i = (size_t(y) * size_t(width) + size_t(x)) * nc + ch;
            sum[i] += w * v;
            weight[i] += w;
          }
        }
      }
    for (size_t i = 0; i < npix * nc; ++i) out[size_t(pos)][i] = weight[i] > 0.0 ? float(sum[i] / weight[i]) : 0.0f;
  }
  return out;
}

std::vector<std::filesystem::path> write_polcam_views(const std::filesystem::path& exr_path,
                                                      const CameraSensor& sensor, int channel_count, int width,
                                                      int height, const std::vector<float>& mosaic,
                                                      double exposure_ev, const std::vector<double>& gains) {
  const std::vector<std::vector<float>> images = demosaic_angles(sensor, channel_count, width, height, mosaic);
  const std::vector<std::filesystem::path> paths = polcam_view_paths(exr_path, sensor);
  const double scale = std::exp2(exposure_ev);
  const size_t npix = size_t(width) * size_t(height), nc = size_t(channel_count);
  std::vector<std::filesystem::path> written;
  for (size_t k = 0; k < 4; ++k) {
    std::vector<uint8_t> rgb(npix * 3);
    for (size_t p = 0; p < npix; ++p)
      for (size_t c = 0; c < 3; ++c) {
        const size_t ch = nc == 1 ? 0 : c;
        const double g = ch < gains.size() ? gains[ch] : 1.0;
        rgb[p * 3 + c] = encode_srgb8(double(images[k][p * nc + ch]) * scale * g);
      }
    try {
      write_rgb8_png(paths[k], width, height, rgb);
    } catch (...) {
      std::error_code ec;
      for (const auto& p : written) std::filesystem::remove(p, ec);
      throw;
    }
    written.push_back(paths[k]);
  }
  return written;
}

}  // namespace stokes

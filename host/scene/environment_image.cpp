#include "scene/environment_image.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <thread>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include <stb_image.h>

#include "common/error.h"
#include "common/input_file.h"
#include "scene/stokes_material.h"
#include "spectra/colour.h"

namespace stokes {
namespace {

constexpr double kPi = 3.14159265358979323846;
using json = nlohmann::json;

[[noreturn]] void bad(const std::filesystem::path& file, const std::string& problem) {
  throw InputError(file.string() + ": " + problem);
}

// OpenEXR reads from the bytes stokes read (and checked) itself.
class MemoryStream : public Imf::IStream {
 public:
  MemoryStream(const std::string& bytes, const std::string& name) : Imf::IStream(name.c_str()), bytes_(bytes) {}
  bool read(char c[], int n) override {
    if (n < 0 || pos_ + (uint64_t)n > bytes_.size()) throw std::runtime_error("unexpected end of file");
    std::memcpy(c, bytes_.data() + pos_, (size_t)n);
    pos_ += (uint64_t)n;
    return pos_ < bytes_.size();
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override { pos_ = pos; }

 private:
  const std::string& bytes_;
  uint64_t pos_ = 0;
};

// "S0.385,000000nm" (stokes' own names, a comma or a point as the decimal mark) -> 385.
bool spectral_channel_wavelength(const std::string& name, double* lambda) {
  if (name.size() < 6 || name.compare(0, 3, "S0.") != 0 || name.compare(name.size() - 2, 2, "nm") != 0) return false;
  std::string number = name.substr(3, name.size() - 5);
  std::replace(number.begin(), number.end(), ',', '.');
  if (number.empty() || number.find_first_not_of("0123456789.") != std::string::npos) return false;
  char* end = nullptr;
  const double v = std::strtod(number.c_str(), &end);
  if (end != number.c_str() + number.size() || !(v > 0.0) || v > kMaxWavelengthNm) return false;
  *lambda = v;
  return true;
}

void check_size(const std::filesystem::path& file, long long w, long long h, long long floats_per_pixel) {
  if (w <= 0 || h <= 0) bad(file, "the image is empty");
  if ((uint64_t)w * (uint64_t)h > kMaxEnvironmentPixels)
    bad(file, std::to_string(w) + " x " + std::to_string(h) + " pixels, more than the limit of " +
                  std::to_string(kMaxEnvironmentPixels) + " (8192 x 4096)");
  if ((uint64_t)w * (uint64_t)h * (uint64_t)floats_per_pixel > kMaxEnvironmentFloats)
    bad(file, std::to_string(w) + " x " + std::to_string(h) + " pixels of " + std::to_string(floats_per_pixel) +
                  " values, more than the limit of " + std::to_string(kMaxEnvironmentFloats) + " values");
  if (w < 2 || h < 1) bad(file, "an equirectangular image needs at least 2 x 1 pixels");
}

struct Raw {
  int width = 0, height = 0;
  std::vector<double> lambdas;  // spectral: the channels' wavelengths, ascending; empty: RGB
  std::vector<float> data;      // per pixel: 3 (RGB) or lambdas.size() values
};

Raw read_exr_bytes(const std::filesystem::path& file, const std::string& bytes) {
  Raw raw;
  try {
    MemoryStream stream(bytes, file.string());
    Imf::InputFile in(stream);
    const Imf::Header& h = in.header();
    const Imath::Box2i dw = h.dataWindow();
    const long long w = (long long)dw.max.x - dw.min.x + 1, hh = (long long)dw.max.y - dw.min.y + 1;
    std::vector<std::pair<double, std::string>> spectral;
    bool r = false, g = false, b = false;
    int channels = 0;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
      ++channels;
      const std::string name = it.name();
      double l = 0;
      if (spectral_channel_wavelength(name, &l)) spectral.emplace_back(l, name);
      r |= name == "R";
      g |= name == "G";
      b |= name == "B";
    }
    std::vector<std::string> names;
    if (!spectral.empty()) {
      std::sort(spectral.begin(), spectral.end());
      for (size_t i = 1; i < spectral.size(); ++i)
        if (spectral[i].first == spectral[i - 1].first)
          bad(file, "two spectral channels at " + std::to_string(spectral[i].first) + " nm");
      if (spectral.size() > (size_t)kMaxEnvironmentBands)
        bad(file, std::to_string(spectral.size()) + " spectral channels, more than the limit of " +
                      std::to_string(kMaxEnvironmentBands));
      for (auto& s : spectral) {
        raw.lambdas.push_back(s.first);
        names.push_back(s.second);
      }
    } else if (r && g && b) {
      names = {"R", "G", "B"};
    } else {
      bad(file, "has neither R, G and B channels nor spectral S0.<wavelength>nm channels (" +
                    std::to_string(channels) + " channels)");
    }
    for (const std::string& n : names) {
      const Imf::Channel* c = h.channels().findChannel(n);
      if (c->xSampling != 1 || c->ySampling != 1) bad(file, "a subsampled colour channel (not supported)");
    }
    check_size(file, w, hh, (long long)names.size());
    raw.width = (int)w;
    raw.height = (int)hh;
    const size_t stride = names.size();
    raw.data.assign((size_t)w * (size_t)hh * stride, 0.0f);
    Imf::FrameBuffer frame;
    const ptrdiff_t origin = (ptrdiff_t)dw.min.y * w + dw.min.x;
    for (size_t c = 0; c < names.size(); ++c)
      frame.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(raw.data.data() + c - origin * (ptrdiff_t)stride),
                                        sizeof(float) * stride, sizeof(float) * stride * (size_t)w));
    in.setFrameBuffer(frame);
    in.readPixels(dw.min.y, dw.max.y);
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    bad(file, "out of memory reading the image");
  } catch (const std::exception& e) {
    (void)e;  // (OpenEXR's message may quote the file's own names: not passed on)
    bad(file, "not a readable OpenEXR image (damaged, truncated or of an unsupported kind)");
  }
  return raw;
}

Raw read_hdr_bytes(const std::filesystem::path& file, const std::string& bytes) {
  Raw raw;
  const auto* p = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int n = (int)std::min<size_t>(bytes.size(), (size_t)INT32_MAX);
  int w = 0, h = 0, comp = 0;
  if (!stbi_info_from_memory(p, n, &w, &h, &comp)) bad(file, "not a readable Radiance .hdr image");
  check_size(file, w, h, 3);
  float* px = stbi_loadf_from_memory(p, n, &w, &h, &comp, 3);
  if (!px) bad(file, "not a readable Radiance .hdr image (its pixel data is malformed)");
  raw.width = w;
  raw.height = h;
  raw.data.assign(px, px + (size_t)w * (size_t)h * 3);
  stbi_image_free(px);
  return raw;
}

struct RgbKey {
  float c[3];
  bool operator==(const RgbKey& o) const { return std::memcmp(c, o.c, sizeof c) == 0; }
};
struct RgbKeyHash {
  size_t operator()(const RgbKey& k) const {
    uint32_t b[3];
    std::memcpy(b, k.c, sizeof b);
    uint64_t h = 1469598103934665603ull;
    for (uint32_t v : b) h = (h ^ v) * 1099511628211ull;
    return (size_t)h;
  }
};

// f(i) for i in [0, n), on the machine's cores.
void parallel_for(size_t n, const std::function<void(size_t)>& f) {
  const size_t threads = std::min<size_t>(std::max(1u, std::thread::hardware_concurrency()), (n + 63) / 64);
  if (threads <= 1) {
    for (size_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  for (size_t t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (size_t i; (i = next.fetch_add(1)) < n;) f(i);
    });
  for (std::thread& t : pool) t.join();
}

}  // namespace

void environment_direction(double u, double v, double rotation_rad, double d[3]) {
  const double theta = kPi * v, phi = 2.0 * kPi * u;
  const double x = -std::sin(theta) * std::sin(phi), y = std::cos(theta), z = std::sin(theta) * std::cos(phi);
  const double c = std::cos(rotation_rad), s = std::sin(rotation_rad);
  d[0] = c * x + s * z;  // R_y(rotation): counter-clockwise seen from above (+Y)
  d[1] = y;
  d[2] = -s * x + c * z;
}

void environment_coordinates(const double d[3], double rotation_rad, double* u, double* v) {
  const double c = std::cos(rotation_rad), s = std::sin(rotation_rad);
  const double x = c * d[0] - s * d[2], z = s * d[0] + c * d[2];
  *v = std::acos(std::clamp(d[1], -1.0, 1.0)) / kPi;
  double phi = std::atan2(-x, z);
  if (phi < 0) phi += 2.0 * kPi;
  *u = phi / (2.0 * kPi);
}

std::shared_ptr<EnvironmentImage> load_environment_image(const std::filesystem::path& file, double radiance,
                                                         double rotation_deg) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string bytes = read_input_file(file, kMaxEnvironmentFileBytes);
  Raw raw;
  if (bytes.size() >= 4 && (unsigned char)bytes[0] == 0x76 && (unsigned char)bytes[1] == 0x2f &&
      (unsigned char)bytes[2] == 0x31 && (unsigned char)bytes[3] == 0x01)
    raw = read_exr_bytes(file, bytes);
  else if (bytes.compare(0, 2, "#?") == 0)
    raw = read_hdr_bytes(file, bytes);
  else
    bad(file, "not an OpenEXR or Radiance .hdr image");

  auto img = std::make_shared<EnvironmentImage>();
  img->file = file;
  img->width = raw.width;
  img->height = raw.height;
  img->rotation_rad = rotation_deg * kPi / 180.0;
  img->radiance = radiance;
  const size_t W = (size_t)raw.width, H = (size_t)raw.height, npix = W * H;
  const size_t stride = raw.lambdas.empty() ? 3 : raw.lambdas.size();
  double peak = 0.0;
  for (size_t i = 0; i < npix; ++i)
    for (size_t c = 0; c < stride; ++c) {
      const float v = raw.data[i * stride + c];
      if (!std::isfinite(v) || v < 0.0f) {
        const std::string what = raw.lambdas.empty() ? std::string(1, "RGB"[c])
                                                     : "S0 at " + std::to_string(raw.lambdas[c]) + " nm";
        bad(file, "pixel (" + std::to_string(i % W) + ", " + std::to_string(i / W) + ") channel " + what + " is " +
                      (std::isfinite(v) ? "negative" : "not finite") + " (radiance must be finite and >= 0)");
      }
      peak = std::max(peak, (double)v);
    }
  if (peak * radiance > kMaxSpectralValue)
    bad(file, "radiance x the brightest pixel reaches " + std::to_string(peak * radiance) + ", more than 1e30");

  // solid angle of a pixel of each row: (2π / W) (cos θ0 − cos θ1)
  std::vector<double> row_omega(H);
  for (size_t y = 0; y < H; ++y)
    row_omega[y] = 2.0 * kPi / (double)W * (std::cos(kPi * (double)y / H) - std::cos(kPi * (double)(y + 1) / H));
  img->luminance.assign(npix, 0.0f);

  if (raw.lambdas.empty()) {
    img->coefficients.assign(npix * 4, 0.0f);
    double mean[3] = {0, 0, 0};
    // the normalised colours rgb / (2 max(rgb)) (max component 0.5); black pixels: scale 0
    std::unordered_map<RgbKey, size_t, RgbKeyHash> distinct;
    bool few = true;
    for (size_t i = 0; i < npix; ++i) {
      const float* p = &raw.data[i * 3];
      img->luminance[i] = (float)(radiance * (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]));
      for (int c = 0; c < 3; ++c) mean[c] += row_omega[i / W] * p[c];
      const double scale = 2.0 * std::max({p[0], p[1], p[2]});
      img->coefficients[i * 4 + 3] = (float)(scale * radiance);
      if (!(scale > 0.0) || !few) continue;
      const RgbKey key{{(float)(p[0] / scale), (float)(p[1] / scale), (float)(p[2] / scale)}};
      distinct.emplace(key, distinct.size());
      few = distinct.size() <= kExactFitColours;
    }
    if (few) {
      // every distinct colour fitted exactly (rgb_illuminant_spectrum's fit)
      std::vector<RgbKey> keys(distinct.size());
      for (const auto& [k, i] : distinct) keys[i] = k;
      std::vector<SigmoidPolynomial> fits(keys.size());
      parallel_for(keys.size(), [&](size_t i) { fits[i] = fit_sigmoid_polynomial({keys[i].c[0], keys[i].c[1], keys[i].c[2]}); });
      for (size_t i = 0; i < npix; ++i) {
        const float* p = &raw.data[i * 3];
        const double scale = 2.0 * std::max({p[0], p[1], p[2]});
        if (!(scale > 0.0)) continue;
        const SigmoidPolynomial& f =
            fits[distinct.at(RgbKey{{(float)(p[0] / scale), (float)(p[1] / scale), (float)(p[2] / scale)}})];
        float* o = &img->coefficients[i * 4];
        o[0] = (float)f.c0;
        o[1] = (float)f.c1;
        o[2] = (float)f.c2;
      }
      img->distinct_colours = keys.size();
    } else {
      // many colours: the fits on a grid over each face of the colour cube (the channel
      // that is largest, the other two in [0, 0.5] at kFitGrid intervals), only the nodes
      // the image needs, and the coefficients interpolated bilinearly in between
      constexpr int G = kFitGrid + 1;
      std::vector<int> node_index(3 * G * G, -1);
      std::vector<std::array<double, 3>> node_rgb;
      // pixel i's grid cell: its face, the cell's lower node (ia, ib) and the position in
      // the cell (fa, fb); false for a black pixel (no colour to fit)
      auto pixel_cell = [&](size_t i, int* face, int* ia, int* ib, double* fa, double* fb) {
        const float* p = &raw.data[i * 3];
        const double scale = 2.0 * std::max({p[0], p[1], p[2]});
        if (!(scale > 0.0)) return false;
        const double n[3] = {p[0] / scale, p[1] / scale, p[2] / scale};
        *face = n[0] >= n[1] && n[0] >= n[2] ? 0 : n[1] >= n[2] ? 1 : 2;
        const int i0 = *face == 0 ? 1 : 0, i1 = *face == 2 ? 1 : 2;
        const double a = std::clamp(n[i0] / 0.5, 0.0, 1.0) * kFitGrid;
        const double b = std::clamp(n[i1] / 0.5, 0.0, 1.0) * kFitGrid;
        *ia = std::min((int)a, kFitGrid - 1);
        *ib = std::min((int)b, kFitGrid - 1);
        *fa = a - *ia;
        *fb = b - *ib;
        return true;
      };
      auto node_colour = [](int face, int ia, int ib) {
        std::array<double, 3> c;
        const int i0 = face == 0 ? 1 : 0, i1 = face == 2 ? 1 : 2;
        c[face] = 0.5;
        c[i0] = 0.5 * ia / kFitGrid;
        c[i1] = 0.5 * ib / kFitGrid;
        return c;
      };
      for (size_t i = 0; i < npix; ++i) {
        int face, ia, ib;
        double fa, fb;
        if (!pixel_cell(i, &face, &ia, &ib, &fa, &fb)) continue;
        for (int da = 0; da < 2; ++da)
          for (int db = 0; db < 2; ++db) {
            int& slot = node_index[(face * G + ia + da) * G + ib + db];
            if (slot < 0) {
              slot = (int)node_rgb.size();
              node_rgb.push_back(node_colour(face, ia + da, ib + db));
            }
          }
      }
      std::vector<SigmoidPolynomial> fits(node_rgb.size());
      parallel_for(node_rgb.size(), [&](size_t i) { fits[i] = fit_sigmoid_polynomial(node_rgb[i]); });
      for (size_t i = 0; i < npix; ++i) {
        int face, ia, ib;
        double fa, fb;
        if (!pixel_cell(i, &face, &ia, &ib, &fa, &fb)) continue;
        double c[3] = {0, 0, 0};
        for (int da = 0; da < 2; ++da)
          for (int db = 0; db < 2; ++db) {
            const double w = (da ? fa : 1 - fa) * (db ? fb : 1 - fb);
            const SigmoidPolynomial& f = fits[node_index[(face * G + ia + da) * G + ib + db]];
            c[0] += w * f.c0;
            c[1] += w * f.c1;
            c[2] += w * f.c2;
          }
        float* o = &img->coefficients[i * 4];
        for (int k = 0; k < 3; ++k) o[k] = (float)c[k];
      }
      img->distinct_colours = node_rgb.size();
      img->interpolated = true;
    }
    img->mean = rgb_illuminant_spectrum({mean[0] / (4 * kPi), mean[1] / (4 * kPi), mean[2] / (4 * kPi)}).scaled(radiance);
  } else {
    // the bands on a uniform grid: the file's own when uniform, else resampled linearly at
    // the smallest spacing
    const std::vector<double>& L = raw.lambdas;
    const size_t nin = L.size();
    double step = nin > 1 ? L[1] - L[0] : 1.0;
    bool uniform = true;
    for (size_t i = 1; i < nin; ++i) {
      step = std::min(step, L[i] - L[i - 1]);
      uniform &= std::abs((L[i] - L[i - 1]) - (L[1] - L[0])) <= 1e-6 * (L[1] - L[0]) + 1e-9;
    }
    size_t nb = nin;
    if (!uniform) {
      nb = (size_t)std::floor((L.back() - L.front()) / step + 1e-9) + 1;
      if (L.front() + (double)(nb - 1) * step < L.back() - 1e-9) ++nb;
      if (nb > (size_t)kMaxEnvironmentBands)
        bad(file, "the spectral channels are unevenly spaced and would need " + std::to_string(nb) +
                      " bands, more than the limit of " + std::to_string(kMaxEnvironmentBands));
      check_size(file, (long long)W, (long long)H, (long long)nb);
    } else if (nin > 1) {
      step = (L.back() - L.front()) / (double)(nin - 1);
    }
    img->spectral = true;
    img->bands = (int)nb;
    img->band_start = L.front();
    img->band_step = nb > 1 ? step : 1.0;
    img->values.assign(npix * nb, 0.0f);
    const CieObserver& cie = cie1931();
    std::vector<double> ybar(nb);
    double ysum = 0.0;
    for (size_t b = 0; b < nb; ++b) ysum += ybar[b] = cie.y(img->band_start + (double)b * img->band_step);
    std::vector<double> mean(nb, 0.0);
    for (size_t i = 0; i < npix; ++i) {
      const float* p = &raw.data[i * nin];
      float* o = &img->values[i * nb];
      double y = 0.0, total = 0.0;
      for (size_t b = 0; b < nb; ++b) {
        double v;
        if (uniform) {
          v = p[b];
        } else {
          const double l = img->band_start + (double)b * img->band_step;
          const size_t j = std::min<size_t>(std::upper_bound(L.begin(), L.end(), l) - L.begin(), nin - 1);
          const size_t i0 = j == 0 ? 0 : j - 1;
          const double f = j == i0 ? 0.0 : std::clamp((l - L[i0]) / (L[j] - L[i0]), 0.0, 1.0);
          v = (1 - f) * p[i0] + f * p[j];
        }
        o[b] = (float)(v * radiance);
        y += ybar[b] * o[b];
        total += o[b];
        mean[b] += row_omega[i / W] * o[b];
      }
      // Y where the bands reach ȳ, else (bands outside the visible) their mean
      img->luminance[i] = (float)(ysum > 0.0 ? y / ysum : total / (double)nb);
    }
    std::vector<double> wl(nb), mv(nb);
    for (size_t b = 0; b < nb; ++b) {
      wl[b] = img->band_start + (double)b * img->band_step;
      mv[b] = mean[b] / (4 * kPi);
    }
    img->mean = nb == 1 ? Spectrum::constant(mv[0]) : Spectrum::tabulated(wl, mv);
  }
  img->load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return img;
}

std::shared_ptr<const EnvironmentImage> parse_environment_image(const json& ext, const JsonContext& ctx) {
  const std::string prefix = "STOKES_environment";
  for (auto it = ext.begin(); it != ext.end(); ++it)
    if (it.key() != "image" && it.key() != "rotation" && it.key() != "radiance")
      ctx.fail(prefix + "." + printable_token(it.key()),
               "unknown parameter for an image environment (known: image, rotation, radiance)");
  const json& im = ext["image"];
  if (!im.is_string() || im.get<std::string>().empty())
    ctx.fail(prefix + ".image", std::string("expected an image file name (.exr or .hdr), got ") +
                                    (im.is_string() ? "an empty string" : im.type_name()));
  auto number = [&](const char* key, double fallback) {
    if (!ext.contains(key)) return fallback;
    const json& v = ext[key];
    if (!v.is_number()) ctx.fail(prefix + "." + key, std::string("expected a number, got ") + v.type_name());
    const double d = v.get<double>();
    if (!std::isfinite(d) || std::abs(d) > kMaxFloat) ctx.fail(prefix + "." + key, "must be finite in single precision");
    return d;
  };
  const double radiance = number("radiance", 1.0);
  if (radiance < 0.0 || radiance > kMaxSpectralValue)
    ctx.fail(prefix + ".radiance", "must lie in [0, 1e30], got " + std::to_string(radiance));
  const double rotation = number("rotation", 0.0);
  if (std::abs(rotation) > kMaxAngleDeg)
    ctx.fail(prefix + ".rotation", "must lie within +-1e6 degrees, got " + std::to_string(rotation));
  std::filesystem::path p = im.get<std::string>();
  if (p.is_relative()) p = ctx.base_dir / p;
  if (ctx.files) ctx.files->push_back(p);
  try {
    return load_environment_image(p, radiance, rotation);
  } catch (const InputError& e) {
    ctx.fail(prefix + ".image", e.what());
  } catch (const std::bad_alloc&) {
    ctx.fail(prefix + ".image", p.string() + ": out of memory");
  }
}

// ---- the polarised sky ---------------------------------------------------------------------

Spectrum SkyModel::sky_spectrum() const {
  const double n = planck_radiance(550.0, sun_temperature);
  return Spectrum::sampled(300.0, 830.0, 1.0, [&](double l) {
    const double r = 550.0 / l;
    return radiance * planck_radiance(l, sun_temperature) / n * r * r * r * r;
  });
}

Spectrum SkyModel::sun_spectrum() const {
  const double n = planck_radiance(550.0, sun_temperature);
  return Spectrum::sampled(300.0, 830.0, 1.0, [&](double l) { return sun_radiance * planck_radiance(l, sun_temperature) / n; });
}

double SkyModel::value(const double d[3]) const {
  if (!(d[1] > 0.0)) return 0.0;
  const double c = d[0] * sun_direction[0] + d[1] * sun_direction[1] + d[2] * sun_direction[2];
  return 0.5 * (1.0 + c * c);
}

std::shared_ptr<EnvironmentImage> make_environment_sky(const SkyModel& sky) {
  auto img = std::make_shared<EnvironmentImage>();
  img->sky = sky;
  img->width = kSkyGridWidth;
  img->height = kSkyGridHeight;
  const size_t W = (size_t)img->width, H = (size_t)img->height;
  img->luminance.assign(W * H, 0.0f);
  double mean = 0.0;
  for (size_t y = 0; y < H; ++y)
    for (size_t x = 0; x < W; ++x) {
      double d[3];
      environment_direction((x + 0.5) / W, (y + 0.5) / H, 0.0, d);
      const double omega = 2.0 * kPi / (double)W * (std::cos(kPi * (double)y / H) - std::cos(kPi * (double)(y + 1) / H));
      // (cells that straddle nothing: the horizon is a row edge, H even)
      img->luminance[y * W + x] = (float)sky.value(d);
      mean += omega * sky.value(d);
    }
  img->mean = sky.sky_spectrum().scaled(mean / (4.0 * kPi));
  return img;
}

std::shared_ptr<const EnvironmentImage> parse_environment_sky(const json& ext, const JsonContext& ctx) {
  const std::string prefix = "STOKES_environment";
  for (auto it = ext.begin(); it != ext.end(); ++it)
    if (it.key() != "sky")
      ctx.fail(prefix + "." + printable_token(it.key()), "unknown parameter beside \"sky\" (its parameters go inside it)");
  const json& o = ext["sky"];
  const std::string f = prefix + ".sky";
  if (!o.is_object()) ctx.fail(f, std::string("expected a JSON object, got ") + o.type_name());
  static const char* known[] = {"sun_direction", "dolp_max", "radiance", "sun_radiance", "sun_angular_radius",
                                "sun_temperature"};
  for (auto it = o.begin(); it != o.end(); ++it)
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return it.key() == k; }) == std::end(known))
      ctx.fail(f + "." + printable_token(it.key()),
               "unknown parameter (known: sun_direction, dolp_max, radiance, sun_radiance, sun_angular_radius, "
               "sun_temperature)");
  auto number = [&](const char* key, double fallback, double lo, double hi, const char* range) {
    if (!o.contains(key)) return fallback;
    const json& v = o[key];
    if (!v.is_number()) ctx.fail(f + "." + key, std::string("expected a number, got ") + v.type_name());
    const double d = v.get<double>();
    if (!std::isfinite(d) || !(d >= lo && d <= hi)) ctx.fail(f + "." + key, std::string("must lie in ") + range + ", got " + std::to_string(d));
    return d;
  };
  SkyModel sky;
  if (!o.contains("sun_direction")) ctx.fail(f + ".sun_direction", "missing required parameter");
  const json& sd = o["sun_direction"];
  if (!sd.is_array() || sd.size() != 3 || !sd[0].is_number() || !sd[1].is_number() || !sd[2].is_number())
    ctx.fail(f + ".sun_direction", "expected 3 numbers [x, y, z] (toward the sun)");
  double len = 0.0;
  for (int i = 0; i < 3; ++i) {
    sky.sun_direction[i] = sd[i].get<double>();
    if (!std::isfinite(sky.sun_direction[i]) || std::abs(sky.sun_direction[i]) > kMaxFloat)
      ctx.fail(f + ".sun_direction", "must be finite in single precision");
    len += sky.sun_direction[i] * sky.sun_direction[i];
  }
  len = std::sqrt(len);
  if (!(len > 0.0) || !std::isfinite(len)) ctx.fail(f + ".sun_direction", "must not be the zero vector");
  for (double& c : sky.sun_direction) c /= len;
  sky.dolp_max = number("dolp_max", 0.8, 0.0, 1.0, "[0, 1]");
  sky.radiance = number("radiance", 1.0, 0.0, 1e25, "[0, 1e25]");
  sky.sun_radiance = number("sun_radiance", 1e4, 0.0, 1e25, "[0, 1e25]");
  sky.sun_angular_radius_rad = number("sun_angular_radius", 0.265, 1e-3, 10.0, "[0.001, 10] degrees") * kPi / 180.0;
  sky.sun_temperature = number("sun_temperature", 5778.0, 1000.0, 1e5, "[1000, 100000] K");
  const double peak = std::max(sky.sky_spectrum().max_value(), sky.sun_spectrum().max_value());
  if (!(peak <= kMaxSpectralValue)) ctx.fail(f + ".radiance", "the sky or sun radiance reaches more than 1e30");
  return make_environment_sky(sky);
}

}  // namespace stokes

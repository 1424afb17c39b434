#include "film/band_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "spectra/colour.h"

namespace stokes {

void resolve_bands(const float* sums, const float* weights, int count, float* out) {
  int prev = -1;  // the last sampled band before b
  for (int b = 0; b < count; ++b) {
    if (!(weights[b] > 0)) continue;
    out[b] = sums[b] / weights[b];
    // the unsampled bands since the previous sampled one
    for (int g = prev + 1; g < b; ++g) {
      if (prev < 0) {
        out[g] = out[b];
      } else {
        const float t = float(g - prev) / float(b - prev);
        out[g] = out[prev] + t * (out[b] - out[prev]);
      }
    }
    prev = b;
  }
  for (int g = prev + 1; g < count; ++g) out[g] = prev < 0 ? 0.0f : out[prev];
}

template <class T>
std::vector<float> resolve_band_image(int width, int height, int rows, int count, const std::vector<T>& sums,
                                      const std::vector<T>& weights, const std::vector<bool>& empty) {
  const size_t npix = size_t(width) * size_t(height), nb = size_t(count);
  if (sums.size() != npix * size_t(rows) * nb || weights.size() != npix * nb ||
      (!empty.empty() && empty.size() != npix))
    throw std::invalid_argument("resolve_band_image: sums, weights or the empty pixels of the wrong size");
  std::vector<float> out(npix * size_t(rows) * nb, 0.0f);
  std::vector<float> value(nb), have(nb);
  std::vector<double> num(static_cast<size_t>(rows));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t p = size_t(y) * size_t(width) + size_t(x);
      if (!empty.empty() && empty[p]) continue;  // no sample: 0
      bool gaps = false;
      for (size_t b = 0; b < nb; ++b) {
        const T w = weights[p * nb + b];
        if (w > 0) {
          for (int c = 0; c < rows; ++c)
            out[(p * size_t(rows) + size_t(c)) * nb + b] = float(sums[(p * size_t(rows) + size_t(c)) * nb + b] / w);
          have[b] = 1;
          continue;
        }
        // the smallest square around the pixel in which the band was sampled
        have[b] = 0;
        for (int r = 1; r <= kBandFillRadius && !have[b]; ++r) {
          double den = 0;
          std::fill(num.begin(), num.end(), 0.0);
          for (int j = std::max(0, y - r); j <= std::min(height - 1, y + r); ++j)
            for (int i = std::max(0, x - r); i <= std::min(width - 1, x + r); ++i) {
              const size_t q = size_t(j) * size_t(width) + size_t(i);
              if (!(weights[q * nb + b] > 0)) continue;
              den += double(weights[q * nb + b]);
              for (int c = 0; c < rows; ++c) num[size_t(c)] += double(sums[(q * size_t(rows) + size_t(c)) * nb + b]);
            }
          if (den > 0) {
            for (int c = 0; c < rows; ++c) out[(p * size_t(rows) + size_t(c)) * nb + b] = float(num[size_t(c)] / den);
            have[b] = 1;
          }
        }
        gaps |= !have[b];
      }
      if (!gaps) continue;
      // the rest from the pixel's other bands
      for (int c = 0; c < rows; ++c) {
        float* o = &out[(p * size_t(rows) + size_t(c)) * nb];
        for (size_t b = 0; b < nb; ++b) value[b] = have[b] ? o[b] : 0.0f;
        resolve_bands(value.data(), have.data(), count, o);
      }
    }
  return out;
}

template std::vector<float> resolve_band_image<float>(int, int, int, int, const std::vector<float>&,
                                                      const std::vector<float>&, const std::vector<bool>&);
template std::vector<float> resolve_band_image<double>(int, int, int, int, const std::vector<double>&,
                                                       const std::vector<double>&, const std::vector<bool>&);

void FilmSums::add(const FilmSums& o) {
  if (o.width != width || o.height != height || o.rows != rows || o.bands.spec() != bands.spec() ||
      o.band_sums.size() != band_sums.size() || o.band_weights.size() != band_weights.size() ||
      o.xyz.size() != xyz.size() || o.samples.size() != samples.size())
    throw std::invalid_argument("FilmSums::add: the films differ in size, rows or bands");
  samples_per_pixel += o.samples_per_pixel;
  counters.nonfinite_samples += o.counters.nonfinite_samples;
  counters.invalid_rays += o.counters.invalid_rays;
  for (size_t i = 0; i < band_sums.size(); ++i) band_sums[i] += o.band_sums[i];
  for (size_t i = 0; i < band_weights.size(); ++i) band_weights[i] += o.band_weights[i];
  for (size_t i = 0; i < xyz.size(); ++i) xyz[i] += o.xyz[i];
  for (size_t i = 0; i < samples.size(); ++i) samples[i] += o.samples[i];
  if (o.aov.size() != aov.size()) throw std::invalid_argument("FilmSums::add: only one film has the first hits");
  for (size_t i = 0; i < aov.size(); ++i) aov[i] += o.aov[i];
}

bool is_aov_channel(const std::string& name) { return name == "N.X" || name == "N.Y" || name == "N.Z" || name == "Z"; }

FilmImage resolve_film(const FilmSums& f, ExrLayers* layers) {
  FilmImage img;
  img.width = f.width;
  img.height = f.height;
  img.bands = f.bands;
  img.samples_per_pixel = f.samples_per_pixel;
  img.counters = f.counters;
  const size_t npix = f.pixel_count(), rows = size_t(f.rows);
  const size_t nb = size_t(f.bands.count());
  // 1 / samples of each pixel: 1 / spp for all when no sample was dropped (every pixel
  // kept every one), else per pixel (0 for a pixel that kept none)
  const float inv_spp = f.samples_per_pixel > 0 ? 1.0f / float(f.samples_per_pixel) : 0.0f;
  const bool all_kept = f.counters.nonfinite_samples == 0 || f.samples.size() != npix;
  auto inv_of = [&](size_t p) {
    if (all_kept) return inv_spp;
    const uint32_t n = f.samples[p];
    return n == f.samples_per_pixel ? inv_spp : n > 0 ? 1.0f / float(n) : 0.0f;
  };
  std::vector<bool> empty;
  if (f.samples.size() == npix) {
    empty.resize(npix);
    for (size_t p = 0; p < npix; ++p) empty[p] = f.samples[p] == 0;
  }
  const std::vector<float> est =
      resolve_band_image(f.width, f.height, f.rows, int(nb), f.band_sums, f.band_weights, empty);
  img.s0.resize(npix * nb);
  img.band_coverage.resize(npix * nb);
  img.xyz.resize(npix * 3);
  for (size_t p = 0; p < npix; ++p) {
    const float inv = inv_of(p);
    std::copy_n(&est[(p * rows) * nb], nb, &img.s0[p * nb]);
    for (size_t b = 0; b < nb; ++b) img.band_coverage[p * nb + b] = f.band_weights[p * nb + b] * inv;
    for (size_t c = 0; c < 3; ++c) img.xyz[p * 3 + c] = f.xyz[(p * rows) * 3 + c] * inv;
  }
  if (layers && rows == 4) {
    static const char* names[3] = {"S1", "S2", "S3"};
    for (size_t s = 1; s < 4; ++s) {
      std::vector<float>& comp = layers->stokes[s - 1];
      comp.resize(npix * nb);
      std::vector<float> r(npix), g(npix), bl(npix);
      for (size_t p = 0; p < npix; ++p) {
        const float inv = inv_of(p);
        std::copy_n(&est[(p * rows + s) * nb], nb, &comp[p * nb]);
        const float* x = &f.xyz[(p * rows + s) * 3];
        const Vec3d rgb = xyz_to_linear_srgb({x[0] * inv, x[1] * inv, x[2] * inv});
        r[p] = (float)rgb[0];
        g[p] = (float)rgb[1];
        bl[p] = (float)rgb[2];
      }
      layers->channels.emplace_back(std::string(names[s - 1]) + ".R", std::move(r));
      layers->channels.emplace_back(std::string(names[s - 1]) + ".G", std::move(g));
      layers->channels.emplace_back(std::string(names[s - 1]) + ".B", std::move(bl));
    }
    // kernels/mueller.h, convention 3: S3 > 0 is counter-clockwise seen toward the source
    layers->polarisation_handedness = "left";
  }
  if (layers && f.aov.size() == npix * kAovFloats && (f.aov_normal || f.aov_depth)) {
    std::vector<float> n[3], z, hits(npix);
    const float inv_spp_hits = f.samples_per_pixel > 0 ? 1.0f / float(f.samples_per_pixel) : 0.0f;
    for (auto& v : n) v.assign(f.aov_normal ? npix : 0, 0.0f);
    z.assign(f.aov_depth ? npix : 0, INFINITY);
    for (size_t p = 0; p < npix; ++p) {
      const float* a = &f.aov[p * kAovFloats];
      hits[p] = a[4] * inv_spp_hits;
      if (!(a[4] > 0)) continue;
      const float inv = 1.0f / a[4];
      if (f.aov_normal)
        for (int c = 0; c < 3; ++c) n[c][p] = a[c] * inv;
      if (f.aov_depth) z[p] = a[3] * inv;
    }
    if (f.aov_normal) {
      layers->channels.emplace_back("N.X", std::move(n[0]));
      layers->channels.emplace_back("N.Y", std::move(n[1]));
      layers->channels.emplace_back("N.Z", std::move(n[2]));
    }
    if (f.aov_depth) layers->channels.emplace_back("Z", std::move(z));
    layers->channels.emplace_back(kAovHitsChannel, std::move(hits));
  }
  return img;
}

std::vector<double> unbiased_bands(const std::vector<float>& bands, const FilmImage& image) {
  const bool cov = !image.band_coverage.empty() && image.band_coverage.size() == bands.size();
  std::vector<double> out(bands.size());
  for (size_t i = 0; i < bands.size(); ++i) out[i] = cov ? double(bands[i]) * double(image.band_coverage[i]) : bands[i];
  return out;
}

std::string coverage_channel_name(double lambda_nm) {
  return "stokes.coverage." + spectral_channel_name(0, lambda_nm).substr(3);
}

}  // namespace stokes

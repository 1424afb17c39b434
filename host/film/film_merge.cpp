#include "film/film_merge.h"

#include "film/band_estimator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace stokes {

void FilmAccumulator::add(const FilmImage& im, const ExrLayers& l, const std::vector<uint32_t>& pixel_samples) {
  const size_t npix = im.pixel_count();
  const int nb = im.bands.count();
  if (im.s0.size() != npix * size_t(nb) || im.xyz.size() != npix * 3)
    throw std::invalid_argument("FilmAccumulator: an image's S0 or XYZ has the wrong size");
  if (!im.band_coverage.empty() && im.band_coverage.size() != im.s0.size())
    throw std::invalid_argument("FilmAccumulator: an image's band coverage has the wrong size");
  if (!pixel_samples.empty() && pixel_samples.size() != npix)
    throw std::invalid_argument("FilmAccumulator: per-pixel sample counts of the wrong size");
  for (const auto& [name, data] : l.channels)
    if (data.size() != npix) throw std::invalid_argument("FilmAccumulator: channel " + name + " has the wrong size");
  if (!l.rgb.empty() && l.rgb.size() != npix * 3)
    throw std::invalid_argument("FilmAccumulator: an image's camera raw RGB has the wrong size");
  if (images_ == 0) {
    first_ = FilmImage{};
    first_.width = im.width;
    first_.height = im.height;
    first_.bands = im.bands;
    first_.metadata = im.metadata;
    first_layers_ = ExrLayers{};
    first_layers_.polarisation_handedness = l.polarisation_handedness;
    s0_.assign(im.s0.size(), 0.0);
    coverage_.assign(im.band_coverage.empty() ? 0 : im.s0.size(), 0.0);
    xyz_.assign(im.xyz.size(), 0.0);
    rgb_.assign(l.rgb.size(), 0.0);
    weights_.assign(npix, 0.0);
    for (int s = 0; s < 3; ++s) stokes_[s].assign(l.stokes[size_t(s)].size(), 0.0);
    channels_.clear();
    int hits = -1;
    for (size_t c = 0; c < l.channels.size(); ++c)
      if (l.channels[c].first == kAovHitsChannel) hits = int(c);
    aov_weight_.clear();
    aov_sums_.clear();
    for (size_t c = 0; c < l.channels.size(); ++c) {
      const std::string& name = l.channels[c].first;
      first_layers_.channels.emplace_back(name, std::vector<float>{});
      channels_.emplace_back(npix, 0.0);
      const int kind = hits < 0 ? -1 : int(c) == hits ? kFirstHits : is_aov_channel(name) ? hits : -1;
      aov_weight_.push_back(kind);
      aov_sums_.emplace_back(kind == -1 ? 0 : npix, 0.0);
    }
  } else {
    if (im.width != first_.width || im.height != first_.height || im.bands.spec() != first_.bands.spec())
      throw std::invalid_argument("FilmAccumulator: the images differ in size or bands");
    if (im.band_coverage.empty() != coverage_.empty())
      throw std::invalid_argument("FilmAccumulator: only some images have the bands' coverage");
    if (l.rgb.empty() != rgb_.empty())
      throw std::invalid_argument("FilmAccumulator: only some images have camera raw RGB");
    for (int s = 0; s < 3; ++s)
      if (l.stokes[size_t(s)].size() != stokes_[s].size())
        throw std::invalid_argument("FilmAccumulator: the images differ in their Stokes components");
    if (l.channels.size() != channels_.size())
      throw std::invalid_argument("FilmAccumulator: the images differ in their channels");
    for (size_t c = 0; c < l.channels.size(); ++c)
      if (l.channels[c].first != first_layers_.channels[c].first)
        throw std::invalid_argument("FilmAccumulator: the images differ in their channels");
  }
  ++images_;
  first_.samples_per_pixel += im.samples_per_pixel;
  first_.samples_requested += im.samples_requested;
  first_.counters.nonfinite_samples += im.counters.nonfinite_samples;
  first_.counters.invalid_rays += im.counters.invalid_rays;
  for (size_t p = 0; p < npix; ++p) {
    // --aov's channels: counted where a camera ray first hits (kernels/aov.h), over every
    // sample drawn, a dropped one included: the first hits are a fraction of the samples
    // drawn (weighted by those), N.X .. Z means over the hits (weighted by their count,
    // samples drawn × first hits; a pixel none of whose samples hit adds nothing)
    const double drawn = double(im.samples_per_pixel);
    for (size_t c = 0; c < channels_.size(); ++c) {
      if (aov_weight_[c] == -1) continue;
      const double wc = aov_weight_[c] == kFirstHits ? drawn : drawn * double(l.channels[size_t(aov_weight_[c])].second[p]);
      if (wc > 0.0) channels_[c][p] += wc * l.channels[c].second[p];
      aov_sums_[c][p] += wc;
    }
    const double w = double(pixel_samples.empty() ? im.samples_per_pixel : pixel_samples[p]);
    if (w == 0.0) continue;
    weights_[p] += w;
    // with the bands' coverage C: the sums of the unbiased estimate s0 × C and of C, whose
    // quotient is the ratio estimate of all the samples (film/band_estimator.h)
    const float* cov = coverage_.empty() ? nullptr : &im.band_coverage[p * nb];
    auto unbiased = [&](float v, size_t k) { return cov ? double(v) * double(cov[k]) : double(v); };
    for (size_t k = 0; k < size_t(nb); ++k) s0_[p * nb + k] += w * unbiased(im.s0[p * nb + k], k);
    if (cov)
      for (size_t k = 0; k < size_t(nb); ++k) coverage_[p * nb + k] += w * double(cov[k]);
    for (size_t k = 0; k < 3; ++k) xyz_[p * 3 + k] += w * im.xyz[p * 3 + k];
    if (!rgb_.empty())
      for (size_t k = 0; k < 3; ++k) rgb_[p * 3 + k] += w * l.rgb[p * 3 + k];
    for (int s = 0; s < 3; ++s)
      if (!stokes_[s].empty())
        for (size_t k = 0; k < size_t(nb); ++k)
          stokes_[s][p * nb + k] += w * unbiased(l.stokes[size_t(s)][p * nb + k], k);
    for (size_t c = 0; c < channels_.size(); ++c)  // the other channels: over the samples kept
      if (aov_weight_[c] == -1) channels_[c][p] += w * l.channels[c].second[p];
  }
}

FilmImage FilmAccumulator::result(ExrLayers* layers) const {
  if (images_ == 0) throw std::invalid_argument("FilmAccumulator: no image");
  FilmImage out = first_;
  const size_t npix = out.pixel_count();
  const size_t nb = size_t(out.bands.count());
  auto mean = [&](const std::vector<double>& sums, size_t per) {
    std::vector<float> v(sums.size());
    for (size_t i = 0; i < sums.size(); ++i) {
      const double w = weights_[i / per];
      v[i] = w > 0.0 ? float(sums[i] / w) : 0.0f;
    }
    return v;
  };
  // the bands: the ratio of the sums (resolved as a device film is), or the mean of images
  // without the coverage
  std::vector<bool> empty;
  if (!coverage_.empty()) {
    empty.resize(npix);
    for (size_t p = 0; p < npix; ++p) empty[p] = !(weights_[p] > 0.0);
  }
  auto bands = [&](const std::vector<double>& sums) {
    if (coverage_.empty()) return mean(sums, nb);
    return resolve_band_image(out.width, out.height, 1, int(nb), sums, coverage_, empty);
  };
  out.s0 = bands(s0_);
  if (!coverage_.empty()) out.band_coverage = mean(coverage_, nb);
  out.xyz = mean(xyz_, 3);
  if (layers) {
    *layers = first_layers_;
    layers->rgb = mean(rgb_, 3);
    for (int s = 0; s < 3; ++s)
      layers->stokes[size_t(s)] = stokes_[s].empty() ? std::vector<float>{} : bands(stokes_[s]);
    for (size_t c = 0; c < channels_.size(); ++c) {
      if (aov_weight_[c] == -1) {
        layers->channels[c].second = mean(channels_[c], 1);
        continue;
      }
      std::vector<float>& v = layers->channels[c].second;  // over the samples drawn or the first hits
      v.resize(npix);
      for (size_t p = 0; p < npix; ++p)
        v[p] = aov_sums_[c][p] > 0.0 ? float(channels_[c][p] / aov_sums_[c][p])
                                     : (layers->channels[c].first == "Z" ? INFINITY : 0.0f);
    }
  }
  (void)npix;
  return out;
}

FilmImage combine_films(const std::vector<FilmPart>& parts, ExrLayers* layers) {
  static const ExrLayers kNoLayers;
  FilmAccumulator acc;
  for (const FilmPart& p : parts) acc.add(*p.image, p.layers ? *p.layers : kNoLayers, p.pixel_samples);
  return acc.result(layers);
}

ImageDifference compare_images(const ExrImage& a, const ExrImage& b) {
  ImageDifference d;
  const FilmImage &x = a.image, &y = b.image;
  auto layout = [&](const std::string& why) {
    d.same_layout = false;
    d.layout = why;
    return d;
  };
  if (x.width != y.width || x.height != y.height)
    return layout("the sizes differ (" + std::to_string(x.width) + "x" + std::to_string(x.height) + " and " +
                  std::to_string(y.width) + "x" + std::to_string(y.height) + ")");
  if (x.bands.spec() != y.bands.spec()) return layout("the bands differ (" + x.bands.spec() + " and " + y.bands.spec() + ")");
  const int nb = y.bands.count();
  const size_t npix = y.pixel_count();
  if (x.s0.size() != npix * size_t(nb) || y.s0.size() != npix * size_t(nb) || a.rgb.size() != npix * 3 ||
      b.rgb.size() != npix * 3)
    return layout("an image's S0 or RGB has the wrong size");
  std::vector<double> scale(npix, 0.0);
  for (size_t p = 0; p < npix; ++p) {
    for (int k = 0; k < nb; ++k) scale[p] = std::max(scale[p], std::fabs(double(y.s0[p * size_t(nb) + size_t(k)])));
    for (int c = 0; c < 3; ++c) scale[p] = std::max(scale[p], std::fabs(double(b.rgb[p * 3 + size_t(c)])));
  }
  auto check = [&](const std::string& name, const std::vector<float>& u, const std::vector<float>& v, size_t per) {
    const bool own_scale = is_aov_channel(name);  // a normal or a depth, not a radiance
    for (size_t i = 0; i < v.size(); ++i) {
      const double s = own_scale ? std::max(1.0, std::fabs(double(v[i]))) : scale[i / per];
      const double diff = u[i] == v[i] ? 0.0 : std::fabs(double(u[i]) - double(v[i]));
      const double rel = s > 0 ? diff / s : (diff > 0 || std::isnan(diff) ? INFINITY : 0.0);
      if (rel > d.worst || std::isnan(diff)) {
        d.worst = std::isnan(diff) ? INFINITY : rel;
        std::ostringstream w;
        w << name << " at pixel (" << (i / per) % size_t(y.width) << ", " << (i / per) / size_t(y.width) << "): " << u[i]
          << " and " << v[i];
        d.where = w.str();
      }
    }
  };
  check("S0", x.s0, y.s0, size_t(nb));
  if (x.band_coverage.size() != y.band_coverage.size()) return layout("only one image has the bands' coverage");
  // (the coverage's scale is 1: compared against 1 rather than the pixel's radiance)
  for (size_t i = 0; i < y.band_coverage.size(); ++i) {
    const double diff = std::fabs(double(x.band_coverage[i]) - double(y.band_coverage[i]));
    if (diff > d.worst || std::isnan(diff)) {
      d.worst = std::isnan(diff) ? INFINITY : diff;
      std::ostringstream w;
      w << "band coverage at pixel (" << (i / size_t(nb)) % size_t(y.width) << ", " << (i / size_t(nb)) / size_t(y.width)
        << "): " << x.band_coverage[i] << " and " << y.band_coverage[i];
      d.where = w.str();
    }
  }
  for (int s = 0; s < 3; ++s) {
    const auto &u = a.layers.stokes[size_t(s)], &v = b.layers.stokes[size_t(s)];
    if (u.size() != v.size()) return layout("only one image has S" + std::to_string(s + 1));
    check("S" + std::to_string(s + 1), u, v, size_t(nb));
  }
  check("RGB", a.rgb, b.rgb, 3);
  if (a.layers.channels.size() != b.layers.channels.size()) return layout("the images have different channels");
  for (const auto& [name, v] : b.layers.channels) {
    const auto it = std::find_if(a.layers.channels.begin(), a.layers.channels.end(),
                                 [&](const auto& ch) { return ch.first == name; });
    if (it == a.layers.channels.end() || it->second.size() != v.size()) return layout("channel " + name + " is not in both");
    check(name, it->second, v, 1);
  }
  return d;
}

}  // namespace stokes

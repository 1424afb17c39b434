#pragma once
// Images of disjoint samples of one render combined into one (stokes merge: EXR files of
// shards; docs/scaling.md). Every channel but the bands is a mean over a pixel's samples,
// so its combination is the mean weighted by each part's samples. The bands are a ratio
// estimate (film/band_estimator.h): with their coverage C (FilmImage::band_coverage, the
// EXR's stokes.coverage.<λ>nm), each part's unbiased estimate s0 × C and C are combined
// that way and the bands resolved from the totals, as a device film is, so that the merge
// equals the render of all the samples. (Several devices of one process add their raw
// film sums instead: render/multi_device.h.)
#include <cstdint>
#include <string>
#include <vector>

#include "film/exr_reader.h"
#include "film/film.h"

namespace stokes {

// A running weighted mean of images of one size, bands and channels, one image at a time
// (stokes merge holds one input and the sums, whatever the number of inputs): sums in
// double of each value times its pixel's samples.
class FilmAccumulator {
 public:
  // `pixel_samples`: the samples each pixel of the image kept (film/film.h: some may be
  // dropped for a non-finite value); empty: image.samples_per_pixel for every pixel.
  // (--aov's channels count every sample drawn, image.samples_per_pixel: kernels/aov.h.)
  // samples_per_pixel, samples_requested and the counters are summed; bands, size,
  // metadata and the polarisation handedness come from the first image; the R, G, B that
  // are not sRGB (layers.rgb: camera raw) are averaged like the rest. Throws
  // std::invalid_argument when the image differs from the first in size, bands, channels,
  // in having the bands' coverage or in having such R, G, B (callers check and name the
  // difference first).
  void add(const FilmImage& image, const ExrLayers& layers, const std::vector<uint32_t>& pixel_samples = {});
  bool empty() const { return images_ == 0; }
  // The weighted mean; `layers` receives S1..S3 and the extra channels.
  FilmImage result(ExrLayers* layers) const;
  // The samples of each pixel over the images added (the weights' sums).
  std::vector<float> pixel_samples() const { return std::vector<float>(weights_.begin(), weights_.end()); }

 private:
  size_t images_ = 0;
  FilmImage first_;  // size, bands, metadata, counts (no pixels)
  ExrLayers first_layers_;  // names, handedness (no pixels)
  std::vector<double> s0_, coverage_, xyz_, weights_;  // coverage_ empty: images without it
  std::vector<double> rgb_;  // layers.rgb's sums (empty: the images' R, G, B are sRGB of XYZ)
  std::vector<double> stokes_[3];
  std::vector<std::vector<double>> channels_;
  // per channel: the index of kAovHitsChannel for --aov's N.X .. Z (weighted by the first
  // hits: film/band_estimator.h), kFirstHits for kAovHitsChannel itself (weighted by the
  // samples drawn, a dropped one included), else -1 (weighted by the samples kept); and the
  // sums of those weights
  static constexpr int kFirstHits = -2;
  std::vector<int> aov_weight_;
  std::vector<std::vector<double>> aov_sums_;
};

struct FilmPart {
  const FilmImage* image = nullptr;
  const ExrLayers* layers = nullptr;  // may be null: no layers
  std::vector<uint32_t> pixel_samples;  // as FilmAccumulator::add
};

// The parts' weighted mean (FilmAccumulator over them).
FilmImage combine_films(const std::vector<FilmPart>& parts, ExrLayers* layers);

// How far two images of one render lie apart: each value's |a - b| over the pixel's scale
// (the largest of its S0 bands and |R|, |G|, |B| in `b`; S1..S3 and the RGB views are
// bounded by it). Images of the same samples summed in another order (shards merged,
// devices combined) differ by float rounding: a film sum of n float samples is exact to
// about n·2^-24 of its scale, and kFloatRounding (~170 ulp) stays far below the Monte
// Carlo difference of another set of samples (percent and more).
constexpr double kFloatRounding = 1e-5;

struct ImageDifference {
  bool same_layout = true;
  std::string layout;  // what differs in size, bands or channels
  double worst = 0.0;  // the largest |a - b| / scale
  std::string where;   // channel, pixel and both values of it
};
ImageDifference compare_images(const ExrImage& a, const ExrImage& b);

}  // namespace stokes

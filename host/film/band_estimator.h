#pragma once
// The spectral bands' ratio estimator (docs/rendering.md, "Spectral bands"). The film holds
// two sums per pixel and band (kernels/accumulate.cl): Σ w_k L_k / Δ over the wavelength
// lanes k of the pixel's samples that fell in the band (w_k = 1 / (N p(λ_k)), Δ the band's
// width), and Σ w_k / Δ over the same lanes whatever they carried. Both are linear in the
// samples, so films of disjoint samples (devices, shards) combine by adding them; the band
// estimate is their quotient, formed once, after every combination (resolve_band_image):
// exact for a spectrum flat over the band at any sample count, converging to the band
// average, with the noise of the transport and not of the wavelength draw.
//
// Divided by the pixel's sample count n the two sums are the unbiased per-sample band
// estimate U (what the bands held before the ratio) and the band's coverage C = Σ w_k /
// (n Δ) (expectation 1; 0 where no lane fell in the band): the estimate is U / C, and
// U = estimate × C recovers the unbiased one wherever C > 0 (and is 0 where C = 0). An EXR
// carries C beside the estimate (channels stokes.coverage.<λ>nm), which is all stokes merge
// needs to recombine images exactly (film/film_merge.h).
#include <cstdint>
#include <string>
#include <vector>

#include "film/film.h"

namespace stokes {

// One pixel's band estimates from its sums: band b is sums[b] / weights[b] where the weight
// is positive; a band no lane of the pixel fell in (weight 0) takes the linear
// interpolation, in band index, of the nearest sampled bands below and above it (the
// nearest one's value beyond the first or last sampled band); every band is 0 when none
// was sampled. `count` floats each; `out` may not alias the inputs.
void resolve_bands(const float* sums, const float* weights, int count, float* out);

// The band estimates of a whole image from the film's sums: `sums` holds rows × count
// values per pixel ((p·rows + c)·count + b), `weights` count values per pixel (p·count + b,
// shared by the rows). Band b of pixel p is sums / weights where its weight is positive;
// where no lane of the pixel fell in the band, the quotient of the sums over the smallest
// square of pixels around it (3 × 3, 5 × 5, ... up to (2 kBandFillRadius + 1)²) in which
// some lane did; where none did, resolve_bands' interpolation over the pixel's other bands.
// Pixels with `empty[p]` true (no sample kept; `empty` may be an empty vector: none) are 0
// in every band. A flat spectrum stays exact through every step. Returns the estimates in
// the layout of `sums`. (T: float for a device film, double for the merge's sums.)
constexpr int kBandFillRadius = 4;
template <class T>
std::vector<float> resolve_band_image(int width, int height, int rows, int count, const std::vector<T>& sums,
                                      const std::vector<T>& weights, const std::vector<bool>& empty);

// A film's sums as the device accumulated them (kernels/shared/wavefront_params.h,
// STOKES_FILM_FIELDS), on the host: what several devices' films add up to before the
// bands are resolved once (render/multi_device.h).
struct FilmSums {
  int width = 0, height = 0, rows = 1;
  BandLayout bands;
  uint64_t samples_per_pixel = 0;    // passes rendered
  std::vector<float> band_sums;      // rows × count per pixel: Σ w_k L_k / Δ
  std::vector<float> band_weights;   // count per pixel: Σ w_k / Δ
  std::vector<float> xyz;            // rows × 3 per pixel: Σ of the samples' XYZ
  std::vector<uint32_t> samples;     // per pixel: the samples it kept (film_samples)
  // --aov (kernels/aov.h): kAovFloats per pixel, the sums over the samples whose camera ray
  // hit a surface of the shading normal (x, y, z) and camera-space depth, and their count;
  // empty without --aov. aov_normal / aov_depth: which channels resolve_film writes.
  std::vector<float> aov;
  bool aov_normal = false, aov_depth = false;
  FilmCounters counters;

  size_t pixel_count() const { return size_t(width) * size_t(height); }
  // Adds a film of the same size, rows and bands (std::invalid_argument otherwise).
  void add(const FilmSums& other);
};

// The image of a film's sums: the bands resolved (resolve_band_image), their coverage
// (FilmImage::band_coverage), XYZ divided by each pixel's kept samples (1 / spp when no
// sample was dropped), the counters; with four rows `layers` (when given) receives S1..S3
// per band (resolved with the same weights) and their linear sRGB images (S1.R ... S3.B)
// and the polarisation handedness; with --aov (sums.aov) `layers` receives the AOV
// channels (kAovFloats, above).
FilmImage resolve_film(const FilmSums& sums, ExrLayers* layers);

// The unbiased per-sample band estimate of `bands` (s0 or one of S1..S3 of `image`, laid out
// like image.s0): each value times the band's coverage, linear in the samples like XYZ.
// The outputs that integrate the bands over wavelength (the sensor's mosaic and Stokes
// channels, camera raw colour) use it, so that they stay linear in the film (they merge
// exactly, as XYZ does) and carry XYZ's noise, not that of a band. An image without
// coverage: `bands` as they are.
std::vector<double> unbiased_bands(const std::vector<float>& bands, const FilmImage& image);

// --aov: the first hits per pixel (kernels/aov.h, AOV_FLOATS) and the EXR channels
// resolve_film writes from them: N.X, N.Y, N.Z (the mean shading normal, world space, not
// renormalised), Z (the mean camera-space depth), each over the pixel's samples whose camera
// ray hit a surface (N 0 and Z +infinity where none did), and kAovHitsChannel, the fraction
// of the pixel's samples that did (what stokes merge weights N and Z by). Both count every
// sample drawn (FilmSums::samples_per_pixel), one dropped later for a non-finite value
// included: the first hit is added before the sample's radiance is known (kernels/aov.h).
constexpr int kAovFloats = 5;
inline constexpr const char* kAovHitsChannel = "stokes.firstHits";
bool is_aov_channel(const std::string& name);  // N.X, N.Y, N.Z or Z

// The EXR channel of band `b`'s coverage: "stokes.coverage.<λ>nm" with the band centre
// written as in spectral_channel_name ("stokes.coverage.555,000000nm").
std::string coverage_channel_name(double lambda_nm);

}  // namespace stokes

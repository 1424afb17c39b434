#pragma once
// The film on the device: per-pixel sums of band radiance and of the bands' wavelength
// weights (their quotient is the band estimate: film/band_estimator.h), CIE XYZ and the
// sample count
// (STOKES_FILM_FIELDS of kernels/shared/wavefront_params.h), which the accumulate stage
// adds finished paths to; apart from the path tracer, so that several tracers (devices,
// shards) or none (a loaded film) can share the type.
#include <CL/opencl.hpp>
#include <vector>

#include "device/device.h"
#include "film/band_estimator.h"
#include "film/film.h"

namespace stokes {

class DeviceFilm {
 public:
  // A zeroed film of width × height pixels, `rows` Stokes components, `bands`; `clamp`:
  // RenderSettings::clamp, applied where samples are added (0: off); `aov`: the first hits'
  // normals and depths are summed (kernels/aov.h).
  DeviceFilm(ComputeDevice& device, int width, int height, int rows, const BandLayout& bands, float clamp = 0.0f,
             bool aov = false);

  // STOKES_FILM_FIELDS: one member per line.
  struct Args {
    cl::Buffer film_bands, film_band_weights, film_xyz, film_samples;
    cl::Buffer film_counters;  // FILM_COUNTER_COUNT entries (STOKES_FILM_COUNTERS)
    cl_float band_start = 0, band_step = 1;
    cl_int band_count = 0;
    cl_float sample_clamp = 0;  // RenderSettings::clamp (0: off)
    cl::Buffer film_aov;        // kAovFloats per pixel with --aov, else 1 float
    cl_int aov_enabled = 0;
    cl_float inv_y_integral = 0;
  };
  const Args& args() const { return args_; }

  int width() const { return width_; }
  int height() const { return height_; }
  int rows() const { return rows_; }
  const BandLayout& bands() const { return bands_; }

  // The image so far: resolve_film(sums(samples_per_pixel)) — XYZ sums divided by the
  // samples (by the samples a pixel kept when some were dropped for a non-finite value:
  // FilmCounters), band sums by their weights, with the counters. With Stokes output,
  // `layers` (when given) receives S1..S3 per band and their linear sRGB images (S1.R ...
  // S3.B).
  FilmImage image(uint32_t samples_per_pixel, ExrLayers* layers = nullptr) const;
  // The film's sums as they are (several devices' films add these before resolving).
  FilmSums sums(uint32_t samples_per_pixel) const;
  // XYZ of every Stokes component: rows() × 3 floats per pixel, averaged like image().
  std::vector<float> stokes_xyz(uint32_t samples_per_pixel) const;
  // The samples each pixel received (those dropped not included).
  std::vector<uint32_t> sample_counts() const;
  // What the kernels refused so far (one read of the device's counters).
  FilmCounters counters() const;

 private:
  // 1 / samples of each pixel: one factor for all (1 / spp) when no sample was dropped,
  // else per pixel (0 for a pixel that kept none); and the counters read for it.
  std::vector<float> inverse_samples(uint32_t spp, FilmCounters* counters) const;

  ComputeDevice& device_;
  int width_, height_, rows_;
  BandLayout bands_;
  Args args_;
};

}  // namespace stokes

#include "render/device_film.h"

#include "common/error.h"
#include "kernels/shared/wavefront_params.h"
#include "spectra/colour.h"

namespace stokes {

DeviceFilm::DeviceFilm(ComputeDevice& device, int width, int height, int rows, const BandLayout& bands, float clamp,
                       bool aov)
    : device_(device), width_(width), height_(height), rows_(rows), bands_(bands) {
  const size_t npix = (size_t)width * height;
  const int nb = bands.count();
  args_.film_bands = device.buffer(npix * rows * nb * sizeof(float), "the film's spectral bands");
  args_.film_band_weights = device.buffer(npix * nb * sizeof(float), "the film's band weights");
  args_.film_xyz = device.buffer(npix * rows * 3 * sizeof(float), "the film's XYZ");
  args_.film_samples = device.buffer(npix * sizeof(cl_uint), "the film's sample counts");
  args_.film_counters = device.buffer(FILM_COUNTER_COUNT * sizeof(cl_uint), "the film's counters");
  args_.band_start = (cl_float)bands.start;
  args_.band_step = (cl_float)bands.step;
  args_.band_count = (cl_int)nb;
  args_.sample_clamp = (cl_float)clamp;
  args_.aov_enabled = aov ? 1 : 0;
  const size_t aov_floats = aov ? npix * kAovFloats : 1;
  args_.film_aov = device.buffer(aov_floats * sizeof(float), "the film's first hits (--aov)");
  args_.inv_y_integral = (cl_float)(1.0 / cie1931().y_integral);
  const float zero = 0.0f;
  const cl_uint zero_count = 0;
  const char* what = "the film's spectral bands";
  try {
    device.queue().enqueueFillBuffer(args_.film_bands, zero, 0, npix * rows * nb * sizeof(float));
    what = "the film's band weights";
    device.queue().enqueueFillBuffer(args_.film_band_weights, zero, 0, npix * nb * sizeof(float));
    what = "the film's first hits (--aov)";
    device.queue().enqueueFillBuffer(args_.film_aov, zero, 0, aov_floats * sizeof(float));
    what = "the film's XYZ";
    device.queue().enqueueFillBuffer(args_.film_xyz, zero, 0, npix * rows * 3 * sizeof(float));
    what = "the film's sample counts";
    device.queue().enqueueFillBuffer(args_.film_samples, zero_count, 0, npix * sizeof(cl_uint));
    what = "the film's counters";
    device.queue().enqueueFillBuffer(args_.film_counters, zero_count, 0, FILM_COUNTER_COUNT * sizeof(cl_uint));
  } catch (const cl::Error& e) {
    throw DeviceError("cannot clear " + std::string(what) + " on '" + device.info().name + "': " +
                      cl_error_name(e.err()));
  }
  device.finish();
}

FilmCounters DeviceFilm::counters() const {
  const std::vector<cl_uint> c =
      device_.download<cl_uint>(args_.film_counters, FILM_COUNTER_COUNT, "the film's counters");
  FilmCounters f;
  f.nonfinite_samples = c[FILM_NONFINITE_SAMPLES];
  f.invalid_rays = c[FILM_INVALID_RAYS];
  return f;
}

std::vector<float> DeviceFilm::inverse_samples(uint32_t spp, FilmCounters* counters) const {
  *counters = this->counters();
  const float inv = spp > 0 ? 1.0f / spp : 0.0f;
  if (counters->nonfinite_samples == 0) return {inv};  // every pixel kept every sample
  const std::vector<uint32_t> n = sample_counts();
  std::vector<float> out(n.size());
  for (size_t p = 0; p < n.size(); ++p) out[p] = n[p] == spp ? inv : n[p] > 0 ? 1.0f / (float)n[p] : 0.0f;
  return out;
}

std::vector<uint32_t> DeviceFilm::sample_counts() const {
  return device_.download<uint32_t>(args_.film_samples, (size_t)width_ * height_, "the film's sample counts");
}

FilmSums DeviceFilm::sums(uint32_t spp) const {
  FilmSums f;
  f.width = width_;
  f.height = height_;
  f.rows = rows_;
  f.bands = bands_;
  f.samples_per_pixel = spp;
  const size_t npix = (size_t)width_ * height_;
  const int nb = bands_.count();
  f.band_sums = device_.download<float>(args_.film_bands, npix * rows_ * nb, "the film");
  f.band_weights = device_.download<float>(args_.film_band_weights, npix * nb, "the film");
  f.xyz = device_.download<float>(args_.film_xyz, npix * rows_ * 3, "the film");
  f.samples = sample_counts();
  if (args_.aov_enabled) f.aov = device_.download<float>(args_.film_aov, npix * kAovFloats, "the film's first hits");
  f.counters = counters();
  return f;
}

FilmImage DeviceFilm::image(uint32_t spp, ExrLayers* layers) const { return resolve_film(sums(spp), layers); }

std::vector<float> DeviceFilm::stokes_xyz(uint32_t spp) const {
  const size_t npix = (size_t)width_ * height_;
  std::vector<float> xyz = device_.download<float>(args_.film_xyz, npix * rows_ * 3, "the film");
  FilmCounters counters;
  const std::vector<float> invs = inverse_samples(spp, &counters);
  for (size_t p = 0; p < npix; ++p)
    for (int c = 0; c < rows_ * 3; ++c) xyz[p * rows_ * 3 + c] *= invs.size() == 1 ? invs[0] : invs[p];
  return xyz;
}

}  // namespace stokes

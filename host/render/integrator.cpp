#include "render/integrator.h"

#include <algorithm>

#include "common/error.h"
#include "kernels/shared/scene_layout.h"
#include "spectra/colour.h"

namespace stokes {

namespace {
// The pool holds one path per pixel of a run, at most max_pool, and at most what fits in a
// quarter of the device's memory (the fluorescent state's crosstalk matrices take N² floats
// per path); never below 4096 paths (an allocation failure then names the buffer).
size_t pool_size_for(const RenderSettings& s, const ComputeDevice& device, bool polarised, bool fluorescent) {
  if (s.width <= 0 || s.height <= 0) throw UsageError("the image size must be positive");
  size_t pool = std::min((size_t)s.width * s.height, std::max<size_t>(s.max_pool, 1));
  const size_t per_path = PathPool::bytes_per_path(s.wavelengths, polarised, s.stokes ? 4 : 1, fluorescent);
  const uint64_t mem = device.info().global_memory;
  if (mem > 0) pool = std::min(pool, std::max<size_t>(4096, (size_t)(mem / 4 / per_path)));
  return pool;
}
StageOptions stage_options(const RenderSettings& s, bool polarised, bool fluorescent) {
  StageOptions o;
  o.wavelengths = s.wavelengths;
  o.local_size = s.local_size;
  o.polarisation = polarised;
  o.rows = s.stokes ? 4 : 1;
  o.depolarised_return = s.depolarised_return;
  o.fluorescence = fluorescent;
  o.state_stats = s.state_stats;
  return o;
}
}  // namespace

PathTracer::PathTracer(ComputeDevice& device, const Scene& scene, const SceneBuffers& buffers,
                       const RenderSettings& settings)
    : polarised_(settings.polarisation && buffers.tables.has_polarising),
      fluorescent_(settings.fluorescence && buffers.tables.has_fluorescent),
      rows_(settings.stokes ? 4 : 1),
      device_(device),
      scene_(scene),
      buffers_(buffers),
      settings_(settings),
      stages_(device, buffers, stage_options(settings, polarised_, fluorescent_)),
      pool_(device, pool_size_for(settings, device, polarised_, fluorescent_), settings.wavelengths, polarised_,
            rows_, fluorescent_) {
  const ProgramOptions& po = stages_.program_options();
  sort_prog_ = build_program(device, "sort.cl", po);
  shade_prog_ = build_program(device, "shade.cl", po);
  accumulate_prog_ = build_program(device, "accumulate.cl", po);
  BuiltProgram connect_prog = build_program(device, "connect.cl", po);
  build_ms_ = stages_.build_ms() + sort_prog_.build_ms + shade_prog_.build_ms + accumulate_prog_.build_ms +
              connect_prog.build_ms;
  sort_ = make_kernel(sort_prog_, "sort_hits");
  shade_[SHADE_DIFFUSE] = make_kernel(shade_prog_, "shade_diffuse");
  shade_[SHADE_CONDUCTOR] = make_kernel(shade_prog_, "shade_conductor");
  shade_[SHADE_DIELECTRIC] = make_kernel(shade_prog_, "shade_dielectric");
  // The matrix kernels (and the sheet kernel) only for scenes that have what they shade:
  // a scene without polarising parts never builds them.
  const SceneTables& t = buffers.tables;
  shade_used_[SHADE_DIFFUSE] = shade_used_[SHADE_CONDUCTOR] = shade_used_[SHADE_DIELECTRIC] = true;
  if (polarised_ || t.has_sheets) {
    shade_pol_prog_ = build_program(device, "shade_polarised.cl", po);
    build_ms_ += shade_pol_prog_.build_ms;
    shade_[SHADE_SHEET] = make_kernel(shade_pol_prog_, "shade_sheet");
    shade_used_[SHADE_SHEET] = t.has_sheets;
    if (polarised_) {
      shade_[SHADE_POL_CONDUCTOR] = make_kernel(shade_pol_prog_, "shade_pol_conductor");
      shade_[SHADE_POL_DIELECTRIC] = make_kernel(shade_pol_prog_, "shade_pol_dielectric");
      shade_used_[SHADE_POL_CONDUCTOR] = shade_used_[SHADE_POL_DIELECTRIC] = true;
      if (rows_ == 4 || !settings.depolarised_return) {
        shade_[SHADE_POL_DIFFUSE] = make_kernel(shade_pol_prog_, "shade_pol_diffuse");
        shade_used_[SHADE_POL_DIFFUSE] = true;
      }
      shade_used_[SHADE_CONDUCTOR] = shade_used_[SHADE_DIELECTRIC] = false;
    }
  }
  // the fluorescent state's kernel only for scenes with fluorescent materials
  if (fluorescent_) {
    shade_fluo_prog_ = build_program(device, "shade_fluorescent.cl", po);
    build_ms_ += shade_fluo_prog_.build_ms;
    shade_[SHADE_FLUORESCENT] = make_kernel(shade_fluo_prog_, "shade_fluorescent");
    shade_used_[SHADE_FLUORESCENT] = true;
  }
  connect_ = make_kernel(connect_prog, "connect_shadow_rays");
  accumulate_ = make_kernel(accumulate_prog_, "accumulate_film");
  if (fluorescent_) accumulate_fluo_ = make_kernel(accumulate_prog_, "accumulate_fluorescent");

  const size_t npix = (size_t)settings.width * settings.height;
  const int nb = settings.bands.count();
  film_bands_ = device.buffer(npix * rows_ * nb * sizeof(float), "the film's spectral bands");
  film_xyz_ = device.buffer(npix * rows_ * 3 * sizeof(float), "the film's XYZ");
  const float zero = 0.0f;
  device.queue().enqueueFillBuffer(film_bands_, zero, 0, npix * rows_ * nb * sizeof(float));
  device.queue().enqueueFillBuffer(film_xyz_, zero, 0, npix * rows_ * 3 * sizeof(float));
}

void PathTracer::render_pass() {
  const uint32_t npix = (uint32_t)settings_.width * settings_.height;
  for (uint32_t first = 0; first < npix; first += (uint32_t)pool_.size) {
    const uint32_t count = std::min<uint32_t>((uint32_t)pool_.size, npix - first);
    run(passes_ * npix + first, count);
  }
  ++passes_;
  counters_.samples += npix;
}

void PathTracer::run(uint32_t first_sample, uint32_t count) {
  stages_.generate(pool_, scene_.camera, settings_.width, settings_.height, first_sample, count, settings_.seed);
  counters_.camera_rays += count;
  uint32_t rays = count;
  for (uint32_t depth = 0;; ++depth) {
    stages_.extend(pool_, count);
    // clear every counter but the ray queue's
    const cl_int zeros[QUEUE_COUNT - 1] = {};
    device_.queue().enqueueWriteBuffer(pool_.queue_counts, CL_TRUE, sizeof(cl_int), sizeof zeros, zeros);

    int a = 0;
    sort_.setArg(a++, pool_.ray_queue);
    a = pool_.set_args(sort_, a);
    a = buffers_.set_args(sort_, a);
    sort_.setArg(a++, (cl_uint)settings_.max_depth);
    sort_.setArg(a++, pool_.queue_counts);
    for (const auto& q : pool_.shade_queue) sort_.setArg(a++, q);
    stages_.launch(sort_, "sort_hits", count);

    for (int f = 0; f < QUEUE_SHADE_COUNT; ++f) {
      if (!shade_used_[f]) continue;
      cl::Kernel& k = shade_[f];
      a = 0;
      k.setArg(a++, pool_.shade_queue[f]);
      a = pool_.set_args(k, a);
      a = buffers_.set_args(k, a);
      k.setArg(a++, (cl_uint)settings_.seed);
      k.setArg(a++, (cl_uint)settings_.max_depth);
      k.setArg(a++, pool_.queue_counts);
      k.setArg(a++, pool_.next_queue);
      k.setArg(a++, pool_.shadow_o);
      k.setArg(a++, pool_.shadow_d);
      k.setArg(a++, pool_.shadow_path);
      k.setArg(a++, pool_.shadow_contrib);
      if (f == SHADE_FLUORESCENT) {
        k.setArg(a++, buffers_.fluorescence);
        a = pool_.set_fluo_args(k, a);
      }
      static const char* names[QUEUE_SHADE_COUNT] = {"shade_diffuse",       "shade_conductor",      "shade_dielectric",
                                                     "shade_sheet",         "shade_pol_conductor",  "shade_pol_dielectric",
                                                     "shade_pol_diffuse",   "shade_fluorescent"};
      if (f == SHADE_FLUORESCENT) stages_.launch_bounded(k, names[f], count, 32);
      else stages_.launch(k, names[f], count);
    }

    a = 0;
    connect_.setArg(a++, (cl_uint)pool_.size);
    connect_.setArg(a++, pool_.queue_counts);
    connect_.setArg(a++, pool_.shadow_o);
    connect_.setArg(a++, pool_.shadow_d);
    connect_.setArg(a++, pool_.shadow_path);
    connect_.setArg(a++, pool_.shadow_contrib);
    connect_.setArg(a++, buffers_.bvh_nodes);
    connect_.setArg(a++, buffers_.bvh_packs);
    connect_.setArg(a++, pool_.radiance);
    connect_.setArg(a++, pool_.fluo_radiance);
    stages_.launch(connect_, "connect_shadow_rays", count);

    cl_int counts[QUEUE_COUNT];
    device_.read(pool_.queue_counts, counts, sizeof counts, "the queue counters");
    stages_.sync();
    counters_.bounces++;
    counters_.occupancy_sum += (double)rays / pool_.size;
    counters_.shadow_rays += (uint64_t)counts[QUEUE_SHADOW];
    for (int f = 0; f < QUEUE_SHADE_COUNT; ++f) counters_.shade_paths[f] += (uint64_t)counts[QUEUE_SHADE + f];
    for (int s = 0; s < 4; ++s) counters_.state_paths[s] += (uint64_t)counts[QUEUE_STATE + s];
    const uint32_t next = (uint32_t)counts[QUEUE_NEXT];
    if (next == 0) break;
    counters_.bounce_rays += next;
    rays = next;
    pool_.swap_ray_queues();
    const cl_int n = (cl_int)next;
    device_.queue().enqueueWriteBuffer(pool_.queue_counts, CL_TRUE, QUEUE_RAY * sizeof(cl_int), sizeof n, &n);
  }

  // the film's arguments of both accumulate kernels: spectra, bands, Y normalisation, film
  auto set_film_args = [&](cl::Kernel& k, int a) {
    k.setArg(a++, buffers_.spectra);
    k.setArg(a++, (cl_float)settings_.bands.start);
    k.setArg(a++, (cl_float)settings_.bands.step);
    k.setArg(a++, (cl_int)settings_.bands.count());
    k.setArg(a++, (cl_float)(1.0 / cie1931().y_integral));
    k.setArg(a++, film_bands_);
    k.setArg(a++, film_xyz_);
    return a;
  };
  int a = 0;
  accumulate_.setArg(a++, (cl_uint)count);
  a = pool_.set_args(accumulate_, a);
  a = set_film_args(accumulate_, a);
  accumulate_.setArg(a++, pool_.next_queue);
  accumulate_.setArg(a++, pool_.queue_counts);
  stages_.launch(accumulate_, "accumulate_film", count);
  if (fluorescent_) {
    // the paths accumulate_film queued: their camera-side radiance (N² each)
    a = 0;
    accumulate_fluo_.setArg(a++, pool_.next_queue);
    accumulate_fluo_.setArg(a++, pool_.queue_counts);
    a = pool_.set_args(accumulate_fluo_, a);
    a = set_film_args(accumulate_fluo_, a);
    a = pool_.set_fluo_args(accumulate_fluo_, a);
    accumulate_fluo_.setArg(a++, buffers_.fluorescence);
    accumulate_fluo_.setArg(a++, buffers_.materials);
    stages_.launch_bounded(accumulate_fluo_, "accumulate_fluorescent", count, 32);
  }
  stages_.sync();
}

FilmImage PathTracer::film(ExrLayers* layers) const {
  FilmImage img;
  img.width = settings_.width;
  img.height = settings_.height;
  img.bands = settings_.bands;
  img.samples_per_pixel = passes_;
  const size_t npix = (size_t)img.width * img.height;
  const int nb = settings_.bands.count();
  ComputeDevice& dev = device_;
  std::vector<float> bands = dev.download<float>(film_bands_, npix * rows_ * nb, "the film");
  std::vector<float> xyz = dev.download<float>(film_xyz_, npix * rows_ * 3, "the film");
  const float inv = passes_ > 0 ? 1.0f / passes_ : 0.0f;
  img.s0.resize(npix * nb);
  img.xyz.resize(npix * 3);
  for (size_t p = 0; p < npix; ++p) {
    for (int b = 0; b < nb; ++b) img.s0[p * nb + b] = bands[(p * rows_) * nb + b] * inv;
    for (int c = 0; c < 3; ++c) img.xyz[p * 3 + c] = xyz[(p * rows_) * 3 + c] * inv;
  }
  if (layers && rows_ == 4) {
    static const char* names[3] = {"S1", "S2", "S3"};
    for (int s = 1; s < 4; ++s) {
      std::vector<float>& comp = layers->stokes[s - 1];
      comp.resize(npix * nb);
      std::vector<float> r(npix), g(npix), bl(npix);
      for (size_t p = 0; p < npix; ++p) {
        for (int b = 0; b < nb; ++b) comp[p * nb + b] = bands[(p * rows_ + s) * nb + b] * inv;
        const float* x = &xyz[(p * rows_ + s) * 3];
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
  return img;
}

std::vector<float> PathTracer::stokes_xyz() const {
  const size_t npix = (size_t)settings_.width * settings_.height;
  std::vector<float> xyz = device_.download<float>(film_xyz_, npix * rows_ * 3, "the film");
  const float inv = passes_ > 0 ? 1.0f / passes_ : 0.0f;
  for (float& v : xyz) v *= inv;
  return xyz;
}

}  // namespace stokes

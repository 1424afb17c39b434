#include "render/integrator.h"

#include <algorithm>
#include <string>

#include "common/error.h"

namespace stokes {

namespace {

// The shade kernels of STOKES_SHADE_QUEUES (kernels/shared/path_state.h) as data.
enum class BuiltWhen { ALWAYS, PLAIN_FRESNEL, SHEETS, POLARISED, POLARISED_DIFFUSE, FLUORESCENT };
struct ShadeKernel {
  int queue;
  const char* kernel;
  const char* file;
  BuiltWhen when;
};
const ShadeKernel kShadeKernels[] = {
#define STOKES_SHADE_KERNEL_(id, kernel, file, when, vertex, family) {id, #kernel, file, BuiltWhen::when},
    STOKES_SHADE_QUEUES(STOKES_SHADE_KERNEL_)
#undef STOKES_SHADE_KERNEL_
};

bool needed(BuiltWhen w, const KernelConfig& c, const SceneTables& t) {
  switch (w) {
    case BuiltWhen::ALWAYS: return true;
    case BuiltWhen::PLAIN_FRESNEL: return !c.polarisation;
    case BuiltWhen::SHEETS: return t.has_sheets;
    case BuiltWhen::POLARISED: return c.polarisation;
    case BuiltWhen::POLARISED_DIFFUSE: return c.polarisation && (c.rows == 4 || !c.depolarised_return);
    case BuiltWhen::FLUORESCENT: return c.fluorescence;
  }
  return false;
}

// Kernels with N × N private arrays (the fluorescent state's crosstalk) get small groups:
// PoCL runs a whole group's private arrays on one stack.
constexpr size_t kFluorescentMaxLocal = 32;

// The pool holds at most max_pool paths (by default 2^15 on a CPU, where a few megabytes of
// path state stay in the caches, and 2^18 elsewhere: enough to keep a GPU busy, small
// enough that regeneration keeps it full over a pass), at most one per pixel, and at most
// what fits in a quarter of the device's memory; never below 4096 paths (an allocation
// failure then names the buffer).
bool chunked_schedule(const RenderSettings& s, const ComputeDevice& device) {
  return s.schedule == PassSchedule::kChunks || (s.schedule == PassSchedule::kAuto && device.info().type == "CPU");
}

uint32_t samples_per_run_for(const RenderSettings& s, const ComputeDevice& device) {
  // (the AOVs are added to the film where a camera ray first hits, kernels/aov.h: one sample
  // per pixel in flight at a time; fluorescent paths are folded in accumulate_film with
  // the other samples of their pixel when a run is read from its slots, as every chunk is)
  if (!chunked_schedule(s, device) || s.aov_normal || s.aov_depth) return 1;
  return s.samples_per_run ? s.samples_per_run : kSamplesPerRun;
}

size_t pool_size_for(const RenderSettings& s, const ComputeDevice& device, const KernelConfig& c) {
  if (s.width <= 0 || s.height <= 0) throw UsageError("the image size must be positive");
  const bool cpu = device.info().type == "CPU";
  const size_t max_pool = s.max_pool ? s.max_pool : (size_t(1) << (cpu ? 15 : 18));
  size_t pool = std::min((size_t)s.width * s.height * samples_per_run_for(s, device), max_pool);
  const size_t per_path = PathPool::bytes_per_path(c.wavelengths, c.polarisation, c.rows, c.fluorescence);
  const uint64_t mem = device.info().global_memory;
  if (mem > 0) pool = std::min(pool, std::max<size_t>(4096, (size_t)(mem / 4 / per_path)));
  return std::max<size_t>(pool, 1);
}

}  // namespace

KernelConfig kernel_config_for(const RenderSettings& s, const SceneBuffers& scene, const DeviceInfo& device) {
  KernelConfig c;
  c.wavelengths = s.wavelengths;
  c.rows = s.stokes ? 4 : 1;
  c.polarisation = s.polarisation && scene.tables.has_polarising;
  c.fluorescence = s.fluorescence && scene.tables.has_fluorescent;
  c.depolarised_return = s.depolarised_return;
  c.state_stats = s.state_stats;
  c.bvh_stack_size = scene.stack_size;
  // __builtin_prefetch is a compiler extension: only where it is known to be one (PoCL's
  // CPU devices; Oclgrind, say, cannot run it)
  c.prefetch = is_pocl(device.platform_name) && device.type == "CPU";
  c.validate();
  return c;
}

PathTracer::PathTracer(ComputeDevice& device, const SceneBuffers& scene, const Camera& camera,
                       const RenderSettings& settings, DeviceFilm& film)
    : device_(device),
      settings_(settings),
      fused_(settings.fusion == StageFusion::kFused ||
             (settings.fusion == StageFusion::kAuto && device.info().type == "CPU")),
      config_(kernel_config_for(settings, scene, device.info())),
      pool_(device, pool_size_for(settings, device, config_), config_.wavelengths, config_.polarisation, config_.rows,
            config_.fluorescence),
      film_(film),
      programs_(device, config_.program_options()),
      launcher_(device, settings.local_size),
      control_(QUEUE_COUNT, 0),
      counts_(QUEUE_COUNT, 0) {
  if (film.width() != settings.width || film.height() != settings.height || film.rows() != config_.rows)
    throw std::logic_error("PathTracer: the film does not match the render settings");
  WavefrontBindings b;
  b.pool = &pool_;
  b.scene = &scene;
  b.run = RunConstants::make(camera, settings.width, settings.height, settings.seed, settings.max_depth);
  b.film = &film;
  auto stage = [&](const char* file, const char* kernel, size_t max_local = 0) {
    return Stage(device, programs_, file, kernel, b, launcher_, max_local);
  };
  chunked_ = chunked_schedule(settings, device);
  samples_per_run_ = samples_per_run_for(settings, device);
  if (fused_) {
    // the path kernel shades every family this configuration builds (trace.cl) and traces
    // its own shadow rays: no shade kernel, no connect
    static_assert(kFluorescentMaxLocal <= TRACE_GROUP_MAX, "the path kernel's tallies hold TRACE_GROUP_MAX rows");
    trace_ = stage("trace.cl", "trace_paths", config_.fluorescence ? kFluorescentMaxLocal : TRACE_GROUP_MAX);
  } else {
    generate_ = stage("generate.cl", "generate_camera_rays");
    extend_ = stage("extend.cl", "extend_closest_hit");
    sort_ = stage("sort.cl", "sort_hits");
    for (const ShadeKernel& s : kShadeKernels)
      if (needed(s.when, config_, scene.tables))
        shade_[s.queue] = stage(s.file, s.kernel, s.queue == SHADE_FLUORESCENT ? kFluorescentMaxLocal : 0);
    connect_ = stage("connect.cl", "connect_shadow_rays");
  }
  // (with the fluorescent state accumulate_film folds fluorescent paths itself, a run read
  // from its slots: its private arrays are the fluorescent kernels')
  accumulate_ = stage("accumulate.cl", "accumulate_film", config_.fluorescence ? kFluorescentMaxLocal : 0);
  if (config_.fluorescence) accumulate_fluo_ = stage("accumulate.cl", "accumulate_fluorescent", kFluorescentMaxLocal);

  // the free stack of a pass's start: every slot, popped in increasing order
  free_stack_.resize(pool_.size);
  for (size_t i = 0; i < pool_.size; ++i) free_stack_[i] = (cl_int)(pool_.size - 1 - i);
  // The first launch of each kernel compiles it for its work-group size (PoCL): done here,
  // with every count zero, so that rendering times hold no compilation.
  const auto t0 = std::chrono::steady_clock::now();
  device.write(pool_.queue_counts, control_.data(), control_.size() * sizeof(cl_int), "the queue counters");
  for (Stage* s : {&generate_, &extend_, &sort_, &trace_, &connect_, &accumulate_, &accumulate_fluo_})
    if (s->built()) s->launch(launcher_, 1);
  for (Stage& s : shade_)
    if (s.built()) s.launch(launcher_, 1);
  launcher_.sync();
  launcher_.times() = KernelTimes{};
  build_ms_ = programs_.build_ms() +
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  counters_.launched_items = 0;
  launched_base_ = launcher_.launched_items();
}

void PathTracer::write_control() {
  try {
    // non-blocking: control_ is not touched again before the next blocking read
    device_.queue().enqueueWriteBuffer(pool_.queue_counts, CL_FALSE, 0, control_.size() * sizeof(cl_int),
                                       control_.data());
  } catch (const cl::Error& e) {
    throw DeviceError("cannot write the queue counters: " + cl_error_name(e.err()));
  }
}

void PathTracer::read_counts() {
  device_.read(pool_.queue_counts, counts_.data(), counts_.size() * sizeof(cl_int), "the queue counters");
}

void PathTracer::render_samples(uint32_t samples) {
  const uint32_t npix = (uint32_t)settings_.width * settings_.height;
  while (samples > 0) {
    const uint32_t k = std::min(samples, samples_per_run_);
    if (chunked_) {
      // runs of whole pixels, each pixel's k samples in consecutive slots
      const uint32_t pixels = std::max<uint32_t>(1, (uint32_t)(pool_.size / k));
      for (uint32_t first = 0; first < npix; first += pixels)
        run_pixels(first, std::min<uint32_t>(pixels, npix - first), k);
    } else {
      run_pixels(0, npix, k);
    }
    launcher_.sync();
    counters_.launched_items = launcher_.launched_items() - launched_base_;
    passes_ += k;
    next_sample_ += k;
    counters_.samples += (uint64_t)npix * k;
    samples -= k;
  }
}

void PathTracer::run_pixels(uint32_t first, uint32_t count, uint32_t samples) {
  if (samples > 1 && (uint64_t)count * samples > pool_.size)
    throw std::logic_error("PathTracer: a run of several samples per pixel must fit in the pool");
  const uint32_t paths = count * samples;  // pixel first + p / samples, sample p % samples
  // The pool is empty between runs: every slot on the free stack, in order.
  device_.write(pool_.free_queue, free_stack_.data(), free_stack_.size() * sizeof(cl_int), "the free slot stack");
  // A run that fits in the pool runs without regeneration, and its paths go to the film at
  // its end, in slot order = pixel order, then sample order (the film swept in memory
  // order); otherwise the paths that ended are added every bounce, before their slots take
  // new camera rays.
  const bool whole_pass = paths <= pool_.size;
  uint32_t free_top = (uint32_t)pool_.size;  // slots on the free stack
  uint32_t recycled = 0;    // slots of the paths that ended last bounce (finished queue)
  uint32_t next_path = 0;   // the first path of this run not started yet
  uint32_t live = 0;        // paths going on into this bounce
  int parity = 0;
  for (;;) {
    // The slots of the paths that ended last bounce: generate takes them first, from the
    // finished queue. The path kernel ends paths into that queue while it starts new ones,
    // so for it they go onto the free stack first (an in-order copy after accumulate has
    // read them) and its new paths take their slots from there.
    uint32_t reuse = recycled;
    if (fused_ && recycled > 0) {
      device_.queue().enqueueCopyBuffer(pool_.finished_queue, pool_.free_queue, 0, free_top * sizeof(cl_int),
                                        recycled * sizeof(cl_int));
      free_top += recycled;
      reuse = 0;
    }
    const uint32_t gen = std::min(reuse + free_top, paths - next_path);
    const uint32_t rays = live + gen;
    std::fill(control_.begin(), control_.end(), 0);
    control_[QUEUE_RAY] = (cl_int)rays;
    control_[QUEUE_PARITY] = parity;
    control_[QUEUE_FREE] = (cl_int)free_top;
    control_[QUEUE_RECYCLED] = (cl_int)reuse;
    control_[QUEUE_GEN_COUNT] = (cl_int)gen;
    control_[QUEUE_GEN_PIXEL] = (cl_int)(first + next_path / samples);  // (next_path is 0 unless samples is 1)
    control_[QUEUE_GEN_SAMPLE] = (cl_int)next_sample_;
    control_[QUEUE_GEN_SAMPLES] = (cl_int)samples;
    const uint32_t accumulate = whole_pass ? (rays == 0 ? count : 0) : recycled;
    control_[QUEUE_ACCUMULATE] = (cl_int)accumulate;
    control_[QUEUE_ACCUMULATE_SLOTS] = whole_pass ? 1 : 0;
    write_control();
    // paths that ended go to the film (their slots are generate's first)
    accumulate_.launch(launcher_, accumulate);
    // (from the slots accumulate_film folds the fluorescent paths itself: none is queued)
    if (accumulate_fluo_.built() && !whole_pass) accumulate_fluo_.launch(launcher_, accumulate);
    counters_.working_items += whole_pass ? (uint64_t)accumulate * samples : accumulate;
    if (rays == 0) break;
    if (!fused_) generate_.launch(launcher_, gen);  // (the path kernel starts its new paths itself)
    if (gen < reuse) {  // the finished slots generate did not take go onto the free stack
      device_.queue().enqueueCopyBuffer(pool_.finished_queue, pool_.free_queue, gen * sizeof(cl_int),
                                        free_top * sizeof(cl_int), (reuse - gen) * sizeof(cl_int));
      free_top += reuse - gen;
    } else {
      free_top -= gen - reuse;
    }
    if (fused_) {
      trace_.launch(launcher_, rays);  // every path to its end
    } else {
      extend_.launch(launcher_, rays);
      sort_.launch(launcher_, rays);
    }
    read_counts();  // the shade queues (and the fluorescent paths accumulate_film queued)
    if (accumulate_fluo_.built()) counters_.working_items += (uint64_t)counts_[QUEUE_FLUO];
    uint64_t shaded = 0;  // paths in the shade queues (each sends at most one shadow ray)
    for (int f = 0; f < QUEUE_SHADE_COUNT; ++f) {
      const uint32_t n = (uint32_t)counts_[QUEUE_SHADE + f];
      if (n == 0) continue;
      if (!shade_[f].built()) throw std::logic_error("paths were queued for a shade kernel that was not built");
      shade_[f].launch(launcher_, n);
      shaded += n;
      counters_.shade_paths[f] += n;
    }
    if (shaded > 0) {
      connect_.launch(launcher_, fused_ ? 0 : shaded);  // (the path kernel's shade functions trace theirs)
      read_counts();  // the shadow rays and the next ray queue
    }
    for (int s = 0; s < 4; ++s) counters_.state_paths[s] += (uint64_t)counts_[QUEUE_STATE + s];
    counters_.working_items += (fused_ ? rays : gen + 2ull * rays) + shaded + (uint64_t)counts_[QUEUE_SHADOW];
    counters_.camera_rays += gen;
    counters_.bounce_rays += live + (uint64_t)counts_[QUEUE_TRACED_RAYS];
    for (int f = 0; f < QUEUE_SHADE_COUNT; ++f) counters_.shade_paths[f] += (uint64_t)counts_[QUEUE_TRACED_SHADE + f];
    counters_.shadow_rays += (uint64_t)counts_[QUEUE_SHADOW];  // (those traced in shade are not counted)
    counters_.bounces++;
    counters_.occupancy_sum += (double)rays / pool_.size;
    live = (uint32_t)counts_[QUEUE_NEXT];
    recycled = whole_pass ? 0 : (uint32_t)counts_[QUEUE_FINISHED];
    next_path += gen;
    parity ^= 1;
  }
}

}  // namespace stokes

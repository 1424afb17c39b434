#include "render/traversal_stages.h"

#include <vector>

namespace stokes {

namespace {
KernelConfig traversal_config(const SceneBuffers& scene, const StageOptions& o) {
  KernelConfig c;
  c.wavelengths = o.wavelengths;
  c.bvh_stack_size = scene.stack_size;
  return c;
}
}  // namespace

TraversalStages::TraversalStages(ComputeDevice& device, const SceneBuffers& scene, PathPool& pool,
                                 const StageOptions& options)
    : device_(device),
      scene_(scene),
      pool_(pool),
      config_(traversal_config(scene, options)),
      film_(device, 1, 1, 1, BandLayout{}),
      programs_(device, config_.program_options()),
      launcher_(device, options.local_size) {
  rebind(Camera{}, 1, 1, 0);
}

void TraversalStages::rebind(const Camera& camera, int width, int height, uint32_t seed) {
  WavefrontBindings b;
  b.pool = &pool_;
  b.scene = &scene_;
  b.run = RunConstants::make(camera, width, height, seed, 0);
  b.film = &film_;
  generate_ = Stage(device_, programs_, "generate.cl", "generate_camera_rays", b, launcher_);
  extend_ = Stage(device_, programs_, "extend.cl", "extend_closest_hit", b, launcher_);
  connect_ = Stage(device_, programs_, "connect.cl", "connect_any_hit", b, launcher_);
}

void TraversalStages::set_counts(int ray, int shadow, int gen, int gen_pixel, int gen_sample, int free_slots) {
  std::vector<cl_int> c(QUEUE_COUNT, 0);
  c[QUEUE_RAY] = ray;
  c[QUEUE_SHADOW] = shadow;
  c[QUEUE_GEN_COUNT] = gen;
  c[QUEUE_GEN_PIXEL] = gen_pixel;
  c[QUEUE_GEN_SAMPLE] = gen_sample;
  c[QUEUE_FREE] = free_slots;
  device_.write(pool_.queue_counts, c.data(), c.size() * sizeof(cl_int), "the queue counters");
}

void TraversalStages::generate(const Camera& camera, int width, int height, uint32_t first_pixel, uint32_t count,
                               uint32_t sample, uint32_t seed) {
  rebind(camera, width, height, seed);
  // a free stack that pops slots 0, 1, 2, ...
  std::vector<cl_int> slots(count);
  for (uint32_t i = 0; i < count; ++i) slots[i] = (cl_int)(count - 1 - i);
  device_.write(pool_.free_queue, slots.data(), slots.size() * sizeof(cl_int), "the free slot stack");
  set_counts((int)count, 0, (int)count, (int)first_pixel, (int)sample, (int)count);
  generate_.launch(launcher_, count);
}

void TraversalStages::extend(size_t items) {
  set_counts((int)items, 0, 0, 0, 0, 0);
  extend_.launch(launcher_, items);
}

void TraversalStages::connect(size_t items) {
  set_counts(0, (int)items, 0, 0, 0, 0);
  connect_.launch(launcher_, items);
}

}  // namespace stokes

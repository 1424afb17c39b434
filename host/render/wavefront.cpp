#include "render/wavefront.h"

#include <cmath>
#include <cstdio>

#include "common/error.h"

namespace stokes {

void KernelTimes::add(const std::string& kernel, const cl::Event& e) {
  const cl_ulong start = e.getProfilingInfo<CL_PROFILING_COMMAND_START>();
  const cl_ulong end = e.getProfilingInfo<CL_PROFILING_COMMAND_END>();
  ms[kernel] += (double)(end - start) * 1e-6;
  launches[kernel]++;
}

TraversalStages::TraversalStages(ComputeDevice& device, const SceneBuffers& scene, const StageOptions& options)
    : device_(device), scene_(scene), stage_(options) {
  if (options.wavelengths != 4 && options.wavelengths != 8 && options.wavelengths != 16)
    throw UsageError("the wavelength count must be 4, 8 or 16 (got " + std::to_string(options.wavelengths) + ")");
  options_.defines["STOKES_NWL"] = std::to_string(options.wavelengths);
  options_.defines["BVH_STACK_SIZE"] = std::to_string(scene.stack_size);
  options_.defines["STOKES_POLARISATION"] = options.polarisation ? "1" : "0";
  options_.defines["STOKES_ROWS"] = std::to_string(options.rows);
  options_.defines["STOKES_DEPOLARISED_RETURN"] = options.depolarised_return ? "1" : "0";
  options_.defines["STOKES_FLUORESCENCE"] = options.fluorescence ? "1" : "0";
  options_.defines["STOKES_STATE_STATS"] = options.state_stats ? "1" : "0";
  // T(a), T(b) of kernels/wavelength.h for the sensor range, as literals
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9ef", std::tanh(0.0072 * (360.0 - 538.0)));
  options_.defines["STOKES_WL_TA"] = buf;
  std::snprintf(buf, sizeof buf, "%.9ef", std::tanh(0.0072 * (830.0 - 538.0)));
  options_.defines["STOKES_WL_TB"] = buf;
  generate_prog_ = build_program(device, "generate.cl", options_);
  extend_prog_ = build_program(device, "extend.cl", options_);
  connect_prog_ = build_program(device, "connect.cl", options_);
  build_ms_ = generate_prog_.build_ms + extend_prog_.build_ms + connect_prog_.build_ms;
  generate_ = make_kernel(generate_prog_, "generate_camera_rays");
  extend_ = make_kernel(extend_prog_, "extend_closest_hit");
  connect_ = make_kernel(connect_prog_, "connect_any_hit");
}

cl::NDRange TraversalStages::local_range() const {
  return stage_.local_size ? cl::NDRange(stage_.local_size) : cl::NullRange;
}

cl::NDRange TraversalStages::global_range(size_t items) const {
  // PoCL 3.1 has no non-uniform work-groups: pad to a multiple of the group size.
  const size_t l = stage_.local_size ? stage_.local_size : 64;
  return cl::NDRange(std::max<size_t>(l, (items + l - 1) / l * l));
}

void TraversalStages::launch(cl::Kernel& k, const std::string& name, size_t items) {
  enqueue(k, name, global_range(items), local_range());
}

void TraversalStages::launch_bounded(cl::Kernel& k, const std::string& name, size_t items, size_t max_local) {
  // Without a size PoCL chooses one per launch, up to thousands of work-items, whose
  // private arrays then share one stack: bound it (a size set by the user too), and by
  // what the device allows for this kernel. Global size padded to the group size.
  size_t l = std::min<size_t>(max_local, stage_.local_size ? stage_.local_size : 64);
  try {
    l = std::min<size_t>(l, k.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device_.info().device));
  } catch (const cl::Error&) {
  }
  l = std::max<size_t>(l, 1);
  enqueue(k, name, cl::NDRange(std::max<size_t>(l, (items + l - 1) / l * l)), cl::NDRange(l));
}

void TraversalStages::enqueue(cl::Kernel& k, const std::string& name, const cl::NDRange& global,
                              const cl::NDRange& local) {
  cl::Event e;
  try {
    device_.queue().enqueueNDRangeKernel(k, cl::NullRange, global, local, nullptr, &e);
  } catch (const cl::Error& err) {
    throw DeviceError("cannot launch kernel " + name + " on '" + device_.info().name + "': " +
                      cl_error_name(err.err()));
  }
  pending_.emplace_back(name, e);
}

void TraversalStages::sync() {
  device_.finish();
  for (const auto& [name, e] : pending_) times_.add(name, e);
  pending_.clear();
}

void TraversalStages::generate(PathPool& pool, const Camera& camera, int width, int height,
                               uint32_t first_sample, uint32_t count, uint32_t seed) {
  const float tan_half = std::tan(0.5f * camera.yfov);
  const float aspect = (float)width / (float)height;
  const glm::vec3 r = camera.right * (tan_half * aspect), u = camera.up * tan_half;
  const cl_float4 origin{{camera.position.x, camera.position.y, camera.position.z, 0.0f}};
  const cl_float4 forward{{camera.forward.x, camera.forward.y, camera.forward.z, 0.0f}};
  const cl_float4 right{{r.x, r.y, r.z, 0.0f}}, up{{u.x, u.y, u.z, 0.0f}};
  int a = 0;
  generate_.setArg(a++, first_sample);
  generate_.setArg(a++, count);
  generate_.setArg(a++, (cl_uint)width);
  generate_.setArg(a++, (cl_uint)height);
  generate_.setArg(a++, seed);
  generate_.setArg(a++, origin);
  generate_.setArg(a++, forward);
  generate_.setArg(a++, right);
  generate_.setArg(a++, up);
  a = pool.set_args(generate_, a);
  generate_.setArg(a++, pool.ray_queue);
  generate_.setArg(a++, pool.queue_counts);
  generate_.setArg(a++, scene_.camera_filters);
  generate_.setArg(a++, (cl_uint)scene_.tables.camera_filters.size());
  generate_.setArg(a++, scene_.spectra);
  launch(generate_, "generate_camera_rays", count);
}

void TraversalStages::extend(PathPool& pool, size_t max_items) {
  int a = 0;
  extend_.setArg(a++, pool.ray_queue);
  extend_.setArg(a++, pool.queue_counts);
  extend_.setArg(a++, pool.ray_o);
  extend_.setArg(a++, pool.ray_d);
  extend_.setArg(a++, scene_.bvh_nodes);
  extend_.setArg(a++, scene_.bvh_packs);
  extend_.setArg(a++, pool.hit);
  launch(extend_, "extend_closest_hit", max_items);
}

void TraversalStages::connect(PathPool& pool, size_t max_items) {
  int a = 0;
  connect_.setArg(a++, pool.queue_counts);
  connect_.setArg(a++, pool.shadow_o);
  connect_.setArg(a++, pool.shadow_d);
  connect_.setArg(a++, scene_.bvh_nodes);
  connect_.setArg(a++, scene_.bvh_packs);
  connect_.setArg(a++, pool.shadow_visible);
  launch(connect_, "connect_any_hit", max_items);
}

}  // namespace stokes

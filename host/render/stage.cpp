#include "render/stage.h"

#include <algorithm>

#include "common/error.h"

namespace stokes {

void KernelTimes::add(const std::string& kernel, const cl::Event& e) {
  const cl_ulong start = e.getProfilingInfo<CL_PROFILING_COMMAND_START>();
  const cl_ulong end = e.getProfilingInfo<CL_PROFILING_COMMAND_END>();
  ms[kernel] += (double)(end - start) * 1e-6;
  launches[kernel]++;
}

const BuiltProgram& ProgramSet::program(const std::string& file) {
  auto it = programs_.find(file);
  if (it != programs_.end()) return it->second;
  BuiltProgram p = build_program(device_, file, options_);
  build_ms_ += p.build_ms;
  return programs_.emplace(file, std::move(p)).first->second;
}

Launcher::Launcher(ComputeDevice& device, size_t local_size) : device_(device), local_(local_size ? local_size : 64) {}

void Launcher::launch(cl::Kernel& k, const std::string& name, size_t items, size_t local) {
  if (items == 0) return;
  const size_t global = (items + local - 1) / local * local;
  cl::Event e;
  try {
    device_.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global), cl::NDRange(local), nullptr, &e);
  } catch (const cl::Error& err) {
    throw DeviceError("cannot launch kernel " + name + " on '" + device_.info().name + "': " +
                      cl_error_name(err.err()) +
                      (is_out_of_memory(err.err()) ? " (out of device memory: " +
                                                         std::to_string(device_.allocated_bytes() >> 20) +
                                                         " MiB in buffers)"
                                                   : std::string()));
  }
  launched_ += global;
  pending_.emplace_back(name, e);
}

void Launcher::sync() {
  device_.finish();
  cl_ulong first = ~cl_ulong(0), last = 0;
  for (const auto& [name, e] : pending_) {
    times_.add(name, e);
    first = std::min(first, e.getProfilingInfo<CL_PROFILING_COMMAND_START>());
    last = std::max(last, e.getProfilingInfo<CL_PROFILING_COMMAND_END>());
  }
  if (!pending_.empty()) times_.span_ms += (double)(last - first) * 1e-6;
  pending_.clear();
}

Stage::Stage(ComputeDevice& device, ProgramSet& programs, const std::string& file, const std::string& kernel,
             const WavefrontBindings& bindings, const Launcher& launcher, size_t max_local)
    : built_(true), name_(kernel) {
  kernel_ = make_kernel(programs.program(file), kernel);
  bind_wavefront_args(kernel_, kernel, bindings);
  local_ = launcher.local_size();
  if (max_local) local_ = std::min(local_, max_local);
  try {
    local_ = std::min<size_t>(local_, kernel_.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device.info().device));
  } catch (const cl::Error&) {
  }
  local_ = std::max<size_t>(local_, 1);
}

void Stage::launch(Launcher& launcher, size_t items) { launcher.launch(kernel_, name_, items, local_); }

}  // namespace stokes

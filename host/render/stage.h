#pragma once
// The pieces every wavefront stage is made of:
//   ProgramSet  the programs of one kernel configuration, each source file built once
//   Launcher    launches with a fixed work-group size, keeps each launch's profiling event
//               (KernelTimes) and counts launched against working work-items
//   Stage       one kernel with every wavefront argument bound once (wavefront_args.h);
//               a launch only says how many queue entries there are
// PoCL compiles a work-group function per work-group size, so a stage always launches
// with the same size (whatever its global size), and is warmed (compiled) before timing.
#include <CL/opencl.hpp>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "device/device.h"
#include "device/program.h"
#include "render/wavefront_args.h"

namespace stokes {

// Per-kernel device time from OpenCL profiling events, accumulated over launches.
struct KernelTimes {
  std::map<std::string, double> ms;
  std::map<std::string, int> launches;
  double span_ms = 0.0;  // Σ over syncs of first start to last end (device busy or idle)
  void add(const std::string& kernel, const cl::Event& e);
};

class ProgramSet {
 public:
  ProgramSet(ComputeDevice& device, ProgramOptions options) : device_(device), options_(std::move(options)) {}
  // `file` relative to kernels/, built on first use.
  const BuiltProgram& program(const std::string& file);
  double build_ms() const { return build_ms_; }
  const ProgramOptions& options() const { return options_; }

 private:
  ComputeDevice& device_;
  ProgramOptions options_;
  std::map<std::string, BuiltProgram> programs_;
  double build_ms_ = 0.0;
};

class Launcher {
 public:
  // `local_size` 0: 64 work-items per group.
  Launcher(ComputeDevice& device, size_t local_size);
  // Enqueues `items` work-items (at least one group, rounded up to whole groups) of
  // `kernel` with groups of `local`; nothing for 0 items.
  void launch(cl::Kernel& kernel, const std::string& name, size_t items, size_t local);
  // Waits for everything enqueued and adds the finished launches to times().
  void sync();
  size_t local_size() const { return local_; }
  KernelTimes& times() { return times_; }
  uint64_t launched_items() const { return launched_; }  // Σ global sizes

 private:
  ComputeDevice& device_;
  size_t local_;
  KernelTimes times_;
  uint64_t launched_ = 0;
  std::vector<std::pair<std::string, cl::Event>> pending_;
};

class Stage {
 public:
  Stage() = default;
  // Kernel `kernel` of `file`, bound to `bindings`; work-groups of the launcher's size, at
  // most `max_local` (kernels with large private arrays) and what the device allows.
  Stage(ComputeDevice& device, ProgramSet& programs, const std::string& file, const std::string& kernel,
        const WavefrontBindings& bindings, const Launcher& launcher, size_t max_local = 0);
  bool built() const { return built_; }
  const std::string& name() const { return name_; }
  // Launches over `items` queue entries (the kernel reads the exact count on the device).
  void launch(Launcher& launcher, size_t items);

 private:
  bool built_ = false;
  std::string name_;
  cl::Kernel kernel_;
  size_t local_ = 64;
};

}  // namespace stokes

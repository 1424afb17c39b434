#pragma once
// The traversal stages of the wavefront loop (DESIGN.md): generate -> extend -> connect.
// Each stage is one kernel over a queue; queue lengths stay on the device (the kernels
// read the counters), so stages are enqueued back to back without host round trips.
// The shade/sort/accumulate stages of the path tracer slot in between extend and
// connect, over the same PathPool.
#include <CL/opencl.hpp>
#include <map>
#include <utility>
#include <vector>
#include <string>

#include "device/device.h"
#include "device/program.h"
#include "render/path_pool.h"
#include "render/scene_buffers.h"
#include "scene/scene.h"

namespace stokes {

struct StageOptions {
  int wavelengths = 8;     // STOKES_NWL
  size_t local_size = 0;   // work-group size; 0 lets the OpenCL implementation choose
  bool polarisation = false;  // build the polarised state (-D STOKES_POLARISATION=1)
  int rows = 1;               // Stokes components recorded (-D STOKES_ROWS): 1 or 4
  bool depolarised_return = true;  // -D STOKES_DEPOLARISED_RETURN
  bool fluorescence = false;       // build the fluorescent state (-D STOKES_FLUORESCENCE=1)
  bool state_stats = false;        // sort counts the paths of each state (-D STOKES_STATE_STATS=1)
};

// Per-kernel device time from OpenCL profiling events, accumulated over launches.
struct KernelTimes {
  std::map<std::string, double> ms;
  std::map<std::string, int> launches;
  void add(const std::string& kernel, const cl::Event& e);
};

class TraversalStages {
 public:
  TraversalStages(ComputeDevice& device, const SceneBuffers& scene, const StageOptions& options);

  // Camera rays for path slots [0, count): sample ids first_sample .. first_sample+count-1
  // of a width × height image. Fills the ray queue with those slots.
  void generate(PathPool& pool, const Camera& camera, int width, int height, uint32_t first_sample,
                uint32_t count, uint32_t seed);
  // Closest hit for every path in the ray queue; `max_items` bounds the queue length.
  void extend(PathPool& pool, size_t max_items);
  // Any hit for the first `max_items` entries of the shadow queue.
  void connect(PathPool& pool, size_t max_items);

  // Waits for everything enqueued and adds the finished launches to times().
  void sync();

  double build_ms() const { return build_ms_; }
  KernelTimes& times() { return times_; }
  const ProgramOptions& program_options() const { return options_; }
  // Global size rounded up to the work-group size.
  cl::NDRange global_range(size_t items) const;
  cl::NDRange local_range() const;
  void launch(cl::Kernel& k, const std::string& name, size_t items);
  // The same with a work-group size of at most `max_local` (kernels with large private
  // arrays: the fluorescent state's N × N crosstalk), whatever size was set.
  void launch_bounded(cl::Kernel& k, const std::string& name, size_t items, size_t max_local);

 private:
  // Enqueues one launch and keeps its event for times().
  void enqueue(cl::Kernel& k, const std::string& name, const cl::NDRange& global, const cl::NDRange& local);

  ComputeDevice& device_;
  const SceneBuffers& scene_;
  StageOptions stage_;
  ProgramOptions options_;
  BuiltProgram generate_prog_, extend_prog_, connect_prog_;
  cl::Kernel generate_, extend_, connect_;
  double build_ms_ = 0.0;
  KernelTimes times_;
  std::vector<std::pair<std::string, cl::Event>> pending_;
};

}  // namespace stokes

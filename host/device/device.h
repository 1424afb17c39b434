#pragma once
// OpenCL platform and device choice, and the context + in-order profiling queue that
// every stage uses. Errors are DeviceError with one readable sentence.
#include <CL/opencl.hpp>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace stokes {

struct DeviceInfo {
  int index = 0;  // position in the list `stokes devices` prints
  cl::Platform platform;
  cl::Device device;
  std::string platform_name;
  std::string name;
  std::string type;  // "GPU", "CPU", "accelerator", ...
  bool is_gpu = false;
  uint32_t compute_units = 0;
  uint64_t global_memory = 0;   // bytes
  uint64_t max_allocation = 0;  // bytes, CL_DEVICE_MAX_MEM_ALLOC_SIZE
  std::string opencl_c_version;
  std::string driver_version;
};

// The platform is PoCL (Portable Computing Language).
bool is_pocl(const std::string& platform_name);

// Every device of every platform, in platform order. Throws DeviceError when there is no
// platform or no device (naming PoCL's kernel cache directory when PoCL reports no device
// because that directory is not writable). Points PoCL's kernel cache at the per-user
// stokes cache unless POCL_CACHE_DIR is already set.
std::vector<DeviceInfo> list_devices();

// "" when the device's platform has no kernel cache of its own or its cache directory is
// writable; otherwise why not, in one sentence that names the directory and what to do
// (PoCL: $POCL_CACHE_DIR, else its default under $XDG_CACHE_HOME or $HOME).
std::string kernel_cache_problem(const DeviceInfo& device);

// `spec` empty: the first GPU, else the first CPU, else the first device.
// Otherwise an index into list_devices() or a case-insensitive substring of the device
// (or platform) name. Throws DeviceError (listing the devices) when nothing matches.
DeviceInfo select_device(const std::string& spec);

// Several devices (stokes render --device all|0,2): "all" is every GPU, or every device
// when there is no GPU; otherwise a comma-separated list of what select_device takes.
// Throws DeviceError for a device that does not exist, UsageError for one named twice or an
// empty item.
std::vector<DeviceInfo> select_devices(const std::string& spec);

// Context + command queue on one device.
class ComputeDevice {
 public:
  explicit ComputeDevice(const DeviceInfo& info);
  const DeviceInfo& info() const { return info_; }
  const cl::Context& context() const { return context_; }
  cl::CommandQueue& queue() { return queue_; }

  // A device buffer of `bytes`; throws DeviceError naming `what` and the size when the
  // device is out of memory: checked before allocating against CL_DEVICE_MAX_MEM_ALLOC_SIZE
  // and against the global memory the device's live buffers leave (some drivers allocate
  // only at first use, where a failure could no longer name the buffer), and after, for
  // the driver's own refusal. Zero-sized requests allocate a tiny buffer.
  cl::Buffer buffer(size_t bytes, const std::string& what, cl_mem_flags flags = CL_MEM_READ_WRITE);
  // Throws the same DeviceError as buffer() when `bytes` more (in buffers of at most
  // `largest` bytes each) would not fit: for checking a set of buffers before any of them
  // is allocated.
  void check_fits(uint64_t bytes, uint64_t largest, const std::string& what) const;
  // Bytes held by the live buffers made through buffer().
  uint64_t allocated_bytes() const { return live_bytes_->load(); }
  template <class T>
  cl::Buffer upload(const std::vector<T>& data, const std::string& what,
                    cl_mem_flags flags = CL_MEM_READ_ONLY) {
    cl::Buffer b = buffer(data.size() * sizeof(T), what, flags);
    if (!data.empty()) write(b, data.data(), data.size() * sizeof(T), what);
    return b;
  }
  void write(cl::Buffer& b, const void* src, size_t bytes, const std::string& what);
  void read(const cl::Buffer& b, void* dst, size_t bytes, const std::string& what);
  template <class T>
  std::vector<T> download(const cl::Buffer& b, size_t count, const std::string& what) {
    std::vector<T> out(count);
    if (count) read(b, out.data(), count * sizeof(T), what);
    return out;
  }
  void finish();

 private:
  DeviceInfo info_;
  cl::Context context_;
  cl::CommandQueue queue_;
  // shared with the buffers' release callbacks, which may outlive the device
  std::shared_ptr<std::atomic<uint64_t>> live_bytes_ = std::make_shared<std::atomic<uint64_t>>(0);
};

// "CL_OUT_OF_RESOURCES (-5)" style name of an OpenCL error code.
std::string cl_error_name(cl_int code);
// True for the codes a driver reports when memory runs out (CL_MEM_OBJECT_ALLOCATION_FAILURE,
// CL_OUT_OF_RESOURCES, CL_OUT_OF_HOST_MEMORY, CL_INVALID_BUFFER_SIZE).
bool is_out_of_memory(cl_int code);

}  // namespace stokes

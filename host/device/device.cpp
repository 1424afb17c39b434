#include "device/device.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "common/error.h"
#include "common/paths.h"

namespace stokes {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\0' || std::isspace((unsigned char)s.back()))) s.pop_back();
  size_t b = 0;
  while (b < s.size() && std::isspace((unsigned char)s[b])) ++b;
  return s.substr(b);
}

std::string type_name(cl_device_type t) {
  if (t & CL_DEVICE_TYPE_GPU) return "GPU";
  if (t & CL_DEVICE_TYPE_CPU) return "CPU";
  if (t & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

namespace fs = std::filesystem;


// The directory PoCL keeps its kernel cache in, by its own rule (lib/CL/pocl_cache.c):
// $POCL_CACHE_DIR, else $XDG_CACHE_HOME/pocl/kcache, else $HOME/.cache/pocl/kcache.
fs::path pocl_cache_dir() {
  if (const char* d = std::getenv("POCL_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "pocl" / "kcache";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache" / "pocl" / "kcache";
  return "/tmp/POCL_CACHE";
}

// Why files cannot be made in `dir` ("" when they can): it is created when missing, and a
// file is made in it and removed.
std::string unwritable_reason(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return "cannot create it: " + ec.message();
  const fs::path probe = dir / (".stokes-write-test-" + std::to_string(getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return "cannot create a file in it: " + std::string(std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
  return "";
}

std::string pocl_cache_problem() {
  const fs::path dir = pocl_cache_dir();
  const std::string why = unwritable_reason(dir);
  if (why.empty()) return "";
  return "PoCL's kernel cache directory " + dir.string() + " is not writable (" + why +
         "): set POCL_CACHE_DIR to a writable directory";
}

void point_pocl_cache_at_stokes_cache() {
  if (std::getenv("POCL_CACHE_DIR")) return;
  auto dir = cache_dir() / "pocl";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!ec) setenv("POCL_CACHE_DIR", dir.c_str(), 0);
}

std::string device_list_text(const std::vector<DeviceInfo>& devices) {
  std::ostringstream s;
  for (const auto& d : devices) s << "\n  [" << d.index << "] " << d.name << " (" << d.type << ", " << d.platform_name << ")";
  return s.str();
}

}  // namespace

bool is_pocl(const std::string& platform_name) {
  const std::string p = lower(platform_name);
  return p.find("portable computing language") != std::string::npos || p.find("pocl") != std::string::npos;
}

std::string cl_error_name(cl_int code) {
  switch (code) {
#define STOKES_CL_ERR(e) \
  case e:                \
    return std::string(#e) + " (" + std::to_string(code) + ")";
    STOKES_CL_ERR(CL_DEVICE_NOT_FOUND)
    STOKES_CL_ERR(CL_DEVICE_NOT_AVAILABLE)
    STOKES_CL_ERR(CL_COMPILER_NOT_AVAILABLE)
    STOKES_CL_ERR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    STOKES_CL_ERR(CL_OUT_OF_RESOURCES)
    STOKES_CL_ERR(CL_OUT_OF_HOST_MEMORY)
    STOKES_CL_ERR(CL_BUILD_PROGRAM_FAILURE)
    STOKES_CL_ERR(CL_INVALID_VALUE)
    STOKES_CL_ERR(CL_INVALID_BUFFER_SIZE)
    STOKES_CL_ERR(CL_INVALID_KERNEL_ARGS)
    STOKES_CL_ERR(CL_INVALID_WORK_GROUP_SIZE)
    STOKES_CL_ERR(CL_INVALID_WORK_ITEM_SIZE)
    STOKES_CL_ERR(CL_INVALID_GLOBAL_WORK_SIZE)
    STOKES_CL_ERR(CL_INVALID_ARG_SIZE)
    STOKES_CL_ERR(CL_INVALID_ARG_VALUE)
    STOKES_CL_ERR(CL_INVALID_MEM_OBJECT)
    STOKES_CL_ERR(CL_INVALID_PROGRAM_EXECUTABLE)
    STOKES_CL_ERR(CL_PLATFORM_NOT_FOUND_KHR)
#undef STOKES_CL_ERR
    default:
      return "OpenCL error " + std::to_string(code);
  }
}

bool is_out_of_memory(cl_int code) {
  return code == CL_MEM_OBJECT_ALLOCATION_FAILURE || code == CL_OUT_OF_RESOURCES || code == CL_OUT_OF_HOST_MEMORY ||
         code == CL_INVALID_BUFFER_SIZE;
}

std::string kernel_cache_problem(const DeviceInfo& device) {
  return is_pocl(device.platform_name) ? pocl_cache_problem() : "";
}

std::vector<DeviceInfo> list_devices() {
  point_pocl_cache_at_stokes_cache();
  std::vector<cl::Platform> platforms;
  try {
    cl::Platform::get(&platforms);
  } catch (const cl::Error&) {
    platforms.clear();
  }
  if (platforms.empty())
    throw DeviceError(
        "no OpenCL platform found: install an OpenCL driver (for the CPU: apt-get install "
        "pocl-opencl-icd)");
  std::vector<DeviceInfo> out;
  std::string cache_problem;  // why PoCL reported no device, when it is its kernel cache
  for (auto& p : platforms) {
    std::vector<cl::Device> devices;
    try {
      p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
      devices.clear();
    }
    if (devices.empty()) {
      // a platform without devices reports CL_DEVICE_NOT_FOUND; so does PoCL when it
      // cannot make its kernel cache directory
      std::string name;
      try {
        name = trim(p.getInfo<CL_PLATFORM_NAME>());
      } catch (const cl::Error&) {
      }
      if (is_pocl(name) && cache_problem.empty()) {
        const std::string why = pocl_cache_problem();
        if (!why.empty()) cache_problem = "the OpenCL platform '" + name + "' reports no device because " + why;
      }
      continue;
    }
    for (auto& d : devices) {
      DeviceInfo info;
      info.index = (int)out.size();
      info.platform = p;
      info.device = d;
      info.platform_name = trim(p.getInfo<CL_PLATFORM_NAME>());
      info.name = trim(d.getInfo<CL_DEVICE_NAME>());
      cl_device_type t = d.getInfo<CL_DEVICE_TYPE>();
      info.type = type_name(t);
      info.is_gpu = (t & CL_DEVICE_TYPE_GPU) != 0;
      info.compute_units = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
      info.global_memory = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
      info.max_allocation = d.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
      info.opencl_c_version = trim(d.getInfo<CL_DEVICE_OPENCL_C_VERSION>());
      info.driver_version = trim(d.getInfo<CL_DRIVER_VERSION>());
      out.push_back(info);
    }
  }
  if (out.empty() && !cache_problem.empty()) throw DeviceError(cache_problem);
  if (out.empty())
    throw DeviceError("no OpenCL device found on any of the " + std::to_string(platforms.size()) +
                      " OpenCL platform(s)");
  return out;
}

DeviceInfo select_device(const std::string& spec) {
  std::vector<DeviceInfo> devices = list_devices();
  if (spec.empty()) {
    for (const auto& d : devices)
      if (d.is_gpu) return d;
    for (const auto& d : devices)
      if (d.type == "CPU") return d;
    return devices.front();
  }
  bool numeric = std::all_of(spec.begin(), spec.end(), [](unsigned char c) { return std::isdigit(c); });
  if (numeric) {
    size_t idx = std::stoul(spec);
    if (idx < devices.size()) return devices[idx];
    throw DeviceError("no OpenCL device with index " + spec + "; the devices are:" + device_list_text(devices));
  }
  const std::string needle = lower(spec);
  for (const auto& d : devices)
    if (lower(d.name).find(needle) != std::string::npos) return d;
  for (const auto& d : devices)
    if (lower(d.platform_name).find(needle) != std::string::npos) return d;
  throw DeviceError("no OpenCL device matches '" + spec + "'; the devices are:" + device_list_text(devices));
}

std::vector<DeviceInfo> select_devices(const std::string& spec) {
  if (lower(trim(spec)) == "all") {
    const std::vector<DeviceInfo> devices = list_devices();
    std::vector<DeviceInfo> gpus;
    for (const auto& d : devices)
      if (d.is_gpu) gpus.push_back(d);
    return gpus.empty() ? devices : gpus;
  }
  std::vector<DeviceInfo> out;
  size_t pos = 0;
  for (;;) {
    size_t comma = spec.find(',', pos);
    if (comma == std::string::npos) comma = spec.size();
    const std::string item = trim(spec.substr(pos, comma - pos));
    if (item.empty()) throw UsageError("--device: an empty device in the list '" + spec + "'");
    DeviceInfo d = select_device(item);
    for (const auto& o : out)
      if (o.index == d.index)
        throw UsageError("--device: device " + std::to_string(d.index) + " (" + d.name + ") is named twice in '" +
                         spec + "'");
    out.push_back(d);
    if (comma == spec.size()) break;
    pos = comma + 1;
  }
  return out;
}

ComputeDevice::ComputeDevice(const DeviceInfo& info) : info_(info) {
  cl_int err = CL_SUCCESS;
  try {
    context_ = cl::Context(info.device);
    queue_ = cl::CommandQueue(context_, info.device, CL_QUEUE_PROFILING_ENABLE, &err);
  } catch (const cl::Error& e) {
    throw DeviceError("cannot open OpenCL device '" + info.name + "': " + cl_error_name(e.err()));
  }
}

namespace {

std::string mib(uint64_t b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; }

// What a buffer's release gives back to its device's count of live bytes.
struct BufferRelease {
  std::shared_ptr<std::atomic<uint64_t>> live;
  uint64_t bytes;
};

void CL_CALLBACK release_buffer(cl_mem, void* user) {
  BufferRelease* r = static_cast<BufferRelease*>(user);
  r->live->fetch_sub(r->bytes);
  delete r;
}

}  // namespace

void ComputeDevice::check_fits(uint64_t bytes, uint64_t largest, const std::string& what) const {
  if (info_.max_allocation > 0 && largest > info_.max_allocation)
    throw DeviceError("out of device memory: " + what + " needs " + mib(largest) + " in one buffer but '" +
                      info_.name + "' allows at most " + mib(info_.max_allocation) + " per buffer");
  const uint64_t global = info_.global_memory, live = live_bytes_->load();
  if (global > 0 && bytes > global - std::min(live, global))
    throw DeviceError("out of device memory: " + what + " needs " + mib(bytes) + " but only " +
                      mib(global - std::min(live, global)) + " of the " + mib(global) + " of '" + info_.name +
                      "' are left (" + mib(live) + " in other buffers)");
}

cl::Buffer ComputeDevice::buffer(size_t bytes, const std::string& what, cl_mem_flags flags) {
  const size_t size = std::max<size_t>(bytes, 16);
  check_fits(size, size, what);
  cl::Buffer b;
  try {
    b = cl::Buffer(context_, flags, size);
  } catch (const cl::Error& e) {
    throw DeviceError("out of device memory allocating " + what + " (" + mib(size) + ") on '" + info_.name +
                      "': " + cl_error_name(e.err()));
  }
  BufferRelease* r = new BufferRelease{live_bytes_, size};
  if (clSetMemObjectDestructorCallback(b(), release_buffer, r) == CL_SUCCESS)
    live_bytes_->fetch_add(size);
  else
    delete r;  // not counted: the check sees less than there is
  return b;
}

void ComputeDevice::write(cl::Buffer& b, const void* src, size_t bytes, const std::string& what) {
  try {
    queue_.enqueueWriteBuffer(b, CL_TRUE, 0, bytes, src);
  } catch (const cl::Error& e) {
    throw DeviceError((is_out_of_memory(e.err()) ? "out of device memory: " : "") + std::string("cannot upload ") +
                      what + " (" + mib(bytes) + ") to '" + info_.name + "': " + cl_error_name(e.err()));
  }
}

void ComputeDevice::read(const cl::Buffer& b, void* dst, size_t bytes, const std::string& what) {
  try {
    queue_.enqueueReadBuffer(b, CL_TRUE, 0, bytes, dst);
  } catch (const cl::Error& e) {
    throw DeviceError("cannot read " + what + " back from '" + info_.name + "': " + cl_error_name(e.err()));
  }
}

void ComputeDevice::finish() {
  try {
    queue_.finish();
  } catch (const cl::Error& e) {
    throw DeviceError("OpenCL device '" + info_.name + "' failed: " + cl_error_name(e.err()) +
                      (is_out_of_memory(e.err()) ? " (out of device memory: " + mib(allocated_bytes()) +
                                                       " in buffers)"
                                                 : std::string()));
  }
}

}  // namespace stokes

#pragma once
// The OpenCL device the kernel tests run on: $STOKES_TEST_DEVICE when set, otherwise the
// default choice (first GPU, else first CPU: PoCL on a machine without a GPU).
#include <algorithm>
#include <cstdlib>
#include <memory>
#include <string>

#include "device/device.h"
#include "device/kernel_config.h"
#include "device/program.h"

namespace stokes::test {

// The test device, and the programs and buffers the tests keep on it (kept_to_exit), live
// until the process ends and are never released: OpenCL implementations tear themselves
// down at exit in an order of their own (Oclgrind before the program's static objects,
// which then crash releasing into it), and the process's end frees them anyway.
template <class T>
T& kept_to_exit(T&& value) {
  return *new T(std::forward<T>(value));
}

// A kernel test's sample or ray count n divided by STOKES_TEST_SIZE_DIVISOR (default 1;
// at least 1): scripts/oclgrind.sh divides them so that a checking OpenCL implementation,
// which interprets every work-item, gets through the statistical tests. Their tolerances
// follow from the counts.
inline int scaled_count(int n) {
  static const int divisor = [] {
    const char* d = std::getenv("STOKES_TEST_SIZE_DIVISOR");
    const int v = d ? std::atoi(d) : 1;
    return v >= 1 ? v : 1;
  }();
  return n / divisor > 0 ? n / divisor : 1;
}

inline ComputeDevice& test_device() {
  static ComputeDevice& device = [] () -> ComputeDevice& {
    const char* spec = std::getenv("STOKES_TEST_DEVICE");
    return kept_to_exit(ComputeDevice(select_device(spec ? spec : "")));
  }();
  return device;
}

// Sets every argument of a test kernel, in order.
template <class... A>
void set_args(cl::Kernel& k, const A&... a) {
  cl_uint i = 0;
  (k.setArg(i++, a), ...);
}

// Launches n work-items with one fixed work-group size, the global size padded to it (the
// test kernels guard the tail): PoCL compiles a work-group function per local size, so
// letting it pick one per global size would recompile the kernel for every problem size.
inline void launch(cl::Kernel& k, size_t n) {
  constexpr size_t local = 64;
  const size_t global = std::max<size_t>(local, (n + local - 1) / local * local);
  test_device().queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global), cl::NDRange(local));
}

// A device buffer for n results of type T.
template <class T>
cl::Buffer out_buffer(size_t n, const char* what) {
  return test_device().buffer(std::max<size_t>(n, 1) * sizeof(T), what);
}

// The kernel options of a default configuration with `wavelengths` per path: what a
// test kernel that includes the renderer's headers is built with (kernels/config.h
// refuses to compile without them).
inline ProgramOptions kernel_test_options(int wavelengths = 8) {
  KernelConfig c;
  c.wavelengths = wavelengths;
  return c.program_options();
}

// tests/kernels/<name>
inline std::string test_kernel_path(const std::string& name) {
  return std::string(STOKES_TEST_DATA_DIR) + "/../kernels/" + name;
}

}  // namespace stokes::test

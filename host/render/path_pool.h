#pragma once
// The path pool on the device: one buffer per line of STOKES_POOL_FIELDS
// (kernels/shared/path_state.h, where each is documented), allocated from that list for a
// configuration; a member of the same name each, so the binder (wavefront_args.h) and the
// kernels' parameter list (kernels/path_args.h) come from the same declaration.
#include <CL/opencl.hpp>
#include <cstddef>
#include <string>
#include <vector>

#include "device/device.h"
#include "kernels/shared/path_state.h"

namespace stokes {

struct PathPool {
  size_t size = 0;      // path slots P
  int wavelengths = 0;  // STOKES_NWL
  int rows = 1;         // STOKES_ROWS: Stokes components recorded (1 or 4)
  bool polarised = false;    // the polarised state's buffers are allocated
  bool fluorescent = false;  // the fluorescent state's buffers are allocated

#define STOKES_POOL_MEMBER_(name, type, extent, state) cl::Buffer name;
  STOKES_POOL_FIELDS(STOKES_POOL_MEMBER_)
#undef STOKES_POOL_MEMBER_

  PathPool(ComputeDevice& device, size_t paths, int wavelengths, bool polarised = false, int rows = 1,
           bool fluorescent = false);
  // Bytes per path slot of a pool with these settings (for sizing the pool).
  static size_t bytes_per_path(int wavelengths, bool polarised, int rows, bool fluorescent);
  size_t bytes() const { return bytes_; }

  // One buffer of the pool as declared: its name, element size and element count for
  // this configuration (the token buffer's 1 when its state is not allocated).
  struct Field {
    const char* name;
    size_t element_bytes;
    size_t elements;
  };
  std::vector<Field> fields() const;

 private:
  size_t bytes_ = 0;
};

}  // namespace stokes

#pragma once
// The path pool: structure-of-arrays device buffers, one entry per path slot, and the
// queues between wavefront stages. Field meanings and layouts are documented in
// kernels/shared/path_state.h (the kernels' side of the same contract); the kernels'
// parameter list for them is PATH_POOL_PARAMS in kernels/path_args.h.
#include <CL/opencl.hpp>
#include <array>
#include <cstddef>

#include "device/device.h"
#include "kernels/shared/path_state.h"

namespace stokes {

struct PathPool {
  size_t size = 0;      // path slots P
  int wavelengths = 0;  // STOKES_NWL
  int rows = 1;         // STOKES_ROWS: Stokes components recorded (1 or 4)

  // per path (PATH_POOL_PARAMS order)
  cl::Buffer ray_o, ray_d, hit;                // float4 each
  cl::Buffer pixel, sample, depth, flags;      // uint each
  cl::Buffer lambda, beta, radiance;           // float, wavelengths × P
  cl::Buffer prev_pdf;                         // float
  cl::Buffer row;                              // float4, wavelengths × P (polarised state only)
  cl::Buffer frame;                            // float4 (polarised state only)
  bool polarised = false;                      // row/frame allocated
  // fluorescent state (FLUO_POOL_PARAMS order; token buffers without it)
  cl::Buffer fluo_lambda;                      // float, wavelengths × P
  cl::Buffer fluo_column, fluo_radiance;       // float, rows × wavelengths × P
  cl::Buffer crosstalk;                        // float, wavelengths² × P
  cl::Buffer fluo_material;                    // uint, P
  bool fluorescent = false;                    // the fluorescent state is allocated
  // queues
  cl::Buffer ray_queue;     // int, path indices needing extension
  cl::Buffer next_queue;    // int, paths queued by the shade stage for the next bounce
  std::array<cl::Buffer, QUEUE_SHADE_COUNT> shade_queue;  // int, per material family
  cl::Buffer queue_counts;  // int[QUEUE_COUNT]
  cl::Buffer shadow_o, shadow_d;  // float4 per shadow ray (P entries)
  cl::Buffer shadow_path;         // int
  cl::Buffer shadow_contrib;      // float, wavelengths × P
  cl::Buffer shadow_visible;      // uint, written by connect_any_hit

  // `polarised`: allocate the polarised state's Mueller rows and frames; `fluorescent`:
  // the fluorescent state's buffers.
  PathPool(ComputeDevice& device, size_t paths, int wavelengths, bool polarised = false, int rows = 1,
           bool fluorescent = false);
  // Bytes per path slot of a pool with these settings (for sizing the pool).
  static size_t bytes_per_path(int wavelengths, bool polarised, int rows, bool fluorescent);
  size_t bytes() const { return bytes_; }
  // Sets the PATH_POOL_PARAMS arguments of `k` from argument `index` on; returns the
  // index after them.
  int set_args(cl::Kernel& k, int index) const;
  // The same for FLUO_POOL_PARAMS.
  int set_fluo_args(cl::Kernel& k, int index) const;
  // After a bounce: the next queue becomes the ray queue (buffers swap on the host).
  void swap_ray_queues() { std::swap(ray_queue, next_queue); }

 private:
  size_t bytes_ = 0;
};

}  // namespace stokes

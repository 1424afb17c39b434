#include "render/path_pool.h"

#include <string>

namespace stokes {

size_t PathPool::bytes_per_path(int nwl, bool pol, int nrows, bool fluo) {
  const size_t f4 = sizeof(cl_float4), f = sizeof(cl_float), i = sizeof(cl_int);
  size_t b = 3 * f4 + 4 * sizeof(cl_uint) + 2 * nwl * f + nwl * nrows * f + f;  // path state
  b += 2 * i + QUEUE_SHADE_COUNT * i;                                            // queues
  b += 2 * f4 + i + nwl * nrows * f + sizeof(cl_uint);                           // shadow rays
  if (pol) b += nwl * nrows * f4 + f4;
  if (fluo) b += nwl * f + 2 * nrows * nwl * f + (size_t)nwl * nwl * f + sizeof(cl_uint);
  return b;
}

PathPool::PathPool(ComputeDevice& device, size_t paths, int nwl, bool pol, int nrows, bool fluo)
    : size(paths), wavelengths(nwl), rows(nrows), polarised(pol), fluorescent(fluo) {
  auto make = [&](size_t bytes, const char* what) {
    bytes_ += bytes;
    return device.buffer(bytes, std::string("the path pool's ") + what);
  };
  const size_t f4 = sizeof(cl_float4), u = sizeof(cl_uint), f = sizeof(cl_float), i = sizeof(cl_int);
  ray_o = make(paths * f4, "ray origins");
  ray_d = make(paths * f4, "ray directions");
  hit = make(paths * f4, "hits");
  pixel = make(paths * u, "pixels");
  sample = make(paths * u, "sample indices");
  depth = make(paths * u, "depths");
  flags = make(paths * u, "flags");
  lambda = make(paths * nwl * f, "wavelengths");
  beta = make(paths * nwl * f, "throughputs");
  radiance = make(paths * nwl * nrows * f, "radiance");
  prev_pdf = make(paths * f, "BSDF pdfs");
  // without the polarised state the kernels never touch these: a token buffer each
  row = make(pol ? paths * nwl * nrows * f4 : f4, "Mueller rows");
  frame = make(pol ? paths * f4 : f4, "Stokes frames");
  fluo_lambda = make(fluo ? paths * nwl * f : f, "camera-side wavelengths");
  fluo_column = make(fluo ? paths * nwl * nrows * f : f, "camera-side filters");
  fluo_radiance = make(fluo ? paths * nwl * nrows * f : f, "camera-side radiance");
  crosstalk = make(fluo ? paths * nwl * nwl * f : f, "crosstalk matrices");
  fluo_material = make(fluo ? paths * u : u, "fluorescent materials");
  ray_queue = make(paths * i, "ray queue");
  next_queue = make(paths * i, "next ray queue");
  for (auto& q : shade_queue) q = make(paths * i, "shade queue");
  queue_counts = make(QUEUE_COUNT * i, "queue counters");
  shadow_o = make(paths * f4, "shadow ray origins");
  shadow_d = make(paths * f4, "shadow ray directions");
  shadow_path = make(paths * i, "shadow ray paths");
  shadow_contrib = make(paths * nwl * nrows * f, "shadow ray contributions");
  shadow_visible = make(paths * u, "shadow visibility");
}

int PathPool::set_args(cl::Kernel& k, int a) const {
  k.setArg(a++, (cl_uint)size);
  k.setArg(a++, ray_o);
  k.setArg(a++, ray_d);
  k.setArg(a++, hit);
  k.setArg(a++, pixel);
  k.setArg(a++, sample);
  k.setArg(a++, depth);
  k.setArg(a++, flags);
  k.setArg(a++, lambda);
  k.setArg(a++, beta);
  k.setArg(a++, radiance);
  k.setArg(a++, prev_pdf);
  k.setArg(a++, row);
  k.setArg(a++, frame);
  return a;
}

int PathPool::set_fluo_args(cl::Kernel& k, int a) const {
  k.setArg(a++, fluo_lambda);
  k.setArg(a++, fluo_column);
  k.setArg(a++, fluo_radiance);
  k.setArg(a++, crosstalk);
  k.setArg(a++, fluo_material);
  return a;
}

}  // namespace stokes

#include "render/path_pool.h"

#include <algorithm>

namespace stokes {

namespace {

enum class Extent { PER_PATH, PER_LANE, PER_COMPONENT, PER_CROSSTALK, PER_RAY_QUEUES, PER_SHADE_QUEUES, COUNTERS };
enum class State { ALWAYS, POLARISED, FLUORESCENT };

struct Declared {
  const char* name;
  size_t element_bytes;
  Extent extent;
  State state;
};

// STOKES_POOL_FIELDS as data: the OpenCL C element type `t` is the host's cl_t.
const Declared kDeclared[] = {
#define STOKES_POOL_DECLARED_(name, type, extent, state) {#name, sizeof(cl_##type), Extent::extent, State::state},
    STOKES_POOL_FIELDS(STOKES_POOL_DECLARED_)
#undef STOKES_POOL_DECLARED_
};

size_t elements(const Declared& d, size_t paths, int nwl, int rows, bool pol, bool fluo) {
  if ((d.state == State::POLARISED && !pol) || (d.state == State::FLUORESCENT && !fluo)) return 1;  // token
  switch (d.extent) {
    case Extent::PER_PATH: return paths;
    case Extent::PER_LANE: return paths * nwl;
    case Extent::PER_COMPONENT: return paths * nwl * rows;
    case Extent::PER_CROSSTALK: return paths * nwl * nwl;
    case Extent::PER_RAY_QUEUES: return paths * 2;
    case Extent::PER_SHADE_QUEUES: return paths * QUEUE_SHADE_COUNT;
    case Extent::COUNTERS: return QUEUE_COUNT;
  }
  return 1;
}

}  // namespace

size_t PathPool::bytes_per_path(int nwl, bool pol, int rows, bool fluo) {
  size_t b = 0;
  for (const Declared& d : kDeclared)
    if (d.extent != Extent::COUNTERS) b += d.element_bytes * elements(d, 1, nwl, rows, pol, fluo);
  return b;
}

std::vector<PathPool::Field> PathPool::fields() const {
  std::vector<Field> f;
  for (const Declared& d : kDeclared)
    f.push_back({d.name, d.element_bytes, elements(d, size, wavelengths, rows, polarised, fluorescent)});
  return f;
}

PathPool::PathPool(ComputeDevice& device, size_t paths, int nwl, bool pol, int nrows, bool fluo)
    : size(paths), wavelengths(nwl), rows(nrows), polarised(pol), fluorescent(fluo) {
  auto make = [&](const Field& f) {
    bytes_ += f.element_bytes * f.elements;
    return device.buffer(f.element_bytes * f.elements, std::string("the path pool's ") + f.name);
  };
  const std::vector<Field> all = fields();
  // all of it checked before any of it is allocated: the buffer that cannot be, by name
  const std::string paths_text = " (" + std::to_string(paths) + " paths)";
  uint64_t total = 0;
  for (const Field& f : all) {
    const uint64_t b = std::max<uint64_t>(f.element_bytes * f.elements, 16);
    device.check_fits(b, b, std::string("the path pool's ") + f.name + paths_text);
    total += b;
  }
  device.check_fits(total, 0, "the path pool" + paths_text);
  size_t i = 0;
#define STOKES_POOL_ALLOCATE_(name, type, extent, state) name = make(all[i++]);
  STOKES_POOL_FIELDS(STOKES_POOL_ALLOCATE_)
#undef STOKES_POOL_ALLOCATE_
}

}  // namespace stokes

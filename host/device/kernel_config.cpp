#include "device/kernel_config.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/error.h"
#include "kernels/shared/bvh_layout.h"
#include "kernels/shared/kernel_options.h"

namespace stokes {

namespace {
std::string float_literal(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9ef", v);
  return buf;
}
}  // namespace

const std::vector<std::string>& kernel_option_names() {
#define STOKES_OPTION_NAME_(name, what) #name,
  static const std::vector<std::string> names{STOKES_KERNEL_OPTIONS(STOKES_OPTION_NAME_)};
#undef STOKES_OPTION_NAME_
  return names;
}

void KernelConfig::validate() const {
  if (wavelengths != 4 && wavelengths != 8 && wavelengths != 16)
    throw UsageError("the wavelength count must be 4, 8 or 16 (got " + std::to_string(wavelengths) + ")");
  if (rows != 1 && rows != 4) throw UsageError("the Stokes rows must be 1 or 4 (got " + std::to_string(rows) + ")");
  const double lo = lambda_min > 0 ? lambda_min : STOKES_SENSOR_LAMBDA_MIN;
  const double hi = lambda_max > 0 ? lambda_max : STOKES_SENSOR_LAMBDA_MAX;
  if (!(lo >= 300.0 && hi <= 830.0 && lo < hi))
    throw UsageError("the sensor's wavelength range must lie in [300, 830] nm (got " + std::to_string(lo) + " to " +
                     std::to_string(hi) + ")");
  if (bvh_stack_size < 0 || bvh_stack_size > 4096)
    throw UsageError("the traversal stack size must lie in [0, 4096] (got " + std::to_string(bvh_stack_size) + ")");
}

ProgramOptions KernelConfig::program_options() const {
  validate();
  const double lo = lambda_min > 0 ? lambda_min : STOKES_SENSOR_LAMBDA_MIN;
  const double hi = lambda_max > 0 ? lambda_max : STOKES_SENSOR_LAMBDA_MAX;
  ProgramOptions o;
  auto& d = o.defines;
  d["STOKES_NWL"] = std::to_string(wavelengths);
  d["STOKES_ROWS"] = std::to_string(rows);
  d["STOKES_POLARISATION"] = polarisation ? "1" : "0";
  d["STOKES_FLUORESCENCE"] = fluorescence ? "1" : "0";
  d["STOKES_DEPOLARISED_RETURN"] = depolarised_return ? "1" : "0";
  d["STOKES_STATE_STATS"] = state_stats ? "1" : "0";
  d["STOKES_LAMBDA_MIN"] = float_literal(lo);
  d["STOKES_LAMBDA_MAX"] = float_literal(hi);
  // T(a), T(b) of kernels/wavelength.h for that range, as literals (OpenCL compilers do
  // not fold builtins of constants)
  d["STOKES_WL_TA"] = float_literal(std::tanh(STOKES_WL_B_PER_NM * (lo - STOKES_WL_C_NM)));
  d["STOKES_WL_TB"] = float_literal(std::tanh(STOKES_WL_B_PER_NM * (hi - STOKES_WL_C_NM)));
  d["STOKES_PREFETCH"] = prefetch ? "1" : "0";
  d["BVH_STACK_SIZE"] = std::to_string(bvh_stack_size > 0 ? bvh_stack_size : BVH_MIN_STACK_SIZE);
  for (const std::string& n : kernel_option_names())
    if (!d.count(n)) throw std::logic_error("KernelConfig sets no value for kernel option " + n);
  if (d.size() != kernel_option_names().size())
    throw std::logic_error("KernelConfig sets an option kernels/shared/kernel_options.h does not declare");
  return o;
}

std::vector<KernelConfig> KernelConfig::all_combinations() {
  std::vector<KernelConfig> all;
  for (int n : {4, 8, 16})
    for (int pol = 0; pol < 2; ++pol)
      for (int fluo = 0; fluo < 2; ++fluo)
        for (int rows : {1, 4})
          for (int ret = 0; ret < 2; ++ret) {
            if (!pol && !ret) continue;  // the return only matters with the polarised state
            KernelConfig c;
            c.wavelengths = n;
            c.polarisation = pol;
            c.fluorescence = fluo;
            c.rows = rows;
            c.depolarised_return = ret;
            all.push_back(c);
          }
  return all;
}

}  // namespace stokes

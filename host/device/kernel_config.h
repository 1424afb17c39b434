#pragma once
// The host's one record of the kernel options (kernels/shared/kernel_options.h): validated
// once, turned into the -D flags of every program. kernels/config.h refuses to compile a
// kernel that lacks one of them, so a program built without this record fails loudly.
#include <string>
#include <vector>

#include "device/program.h"

namespace stokes {

struct KernelConfig {
  int wavelengths = 8;             // STOKES_NWL: 4, 8 or 16
  int rows = 1;                    // STOKES_ROWS: 1 (S0) or 4 (S0..S3)
  bool polarisation = false;       // STOKES_POLARISATION: the polarised state is built
  bool fluorescence = false;       // STOKES_FLUORESCENCE: the fluorescent state is built
  bool depolarised_return = true;  // STOKES_DEPOLARISED_RETURN
  bool state_stats = false;        // STOKES_STATE_STATS
  double lambda_min = 0.0, lambda_max = 0.0;  // the sensor's range, nm (0: the default)
  int bvh_stack_size = 0;          // BVH_STACK_SIZE (0: the minimum of shared/bvh_layout.h)
  bool prefetch = false;           // STOKES_PREFETCH: cache prefetch hints (PoCL CPU devices only)

  // Throws UsageError naming the option when a value is out of range.
  void validate() const;
  // Every option of kernels/shared/kernel_options.h as a -D flag (validated first).
  ProgramOptions program_options() const;
  // Every combination the host can produce for one scene (N 4/8/16 × polarisation ×
  // fluorescence × rows 1/4 × depolarised return), for the test that
  // compiles them all.
  static std::vector<KernelConfig> all_combinations();
};

// The option names of kernels/shared/kernel_options.h, in their order.
const std::vector<std::string>& kernel_option_names();

}  // namespace stokes

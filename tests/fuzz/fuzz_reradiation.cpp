// Fuzz target: re-radiation (bispectral) matrix files (stokes::load_reradiation_file,
// host/spectra/reradiation.cpp): inputs starting with "VEC_01" are written as a raw
// Labsphere .BFC file, all others as a Donaldson .csv. A loaded matrix is queried the way
// the renderer's tables are built from it (reflectance, fluorescence, column energies).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.h"
#include "spectra/reradiation.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  const bool bfc = stokes::fuzz::starts_with(input, "VEC_01");
  auto path = stokes::fuzz::write_input(bfc ? "matrix.BFC" : "matrix_donaldson.csv", input);
  stokes::fuzz::expect_only_stokes_errors("load_reradiation_file", [&] {
    stokes::ReradiationMatrix m = stokes::load_reradiation_file(path);
    volatile double sink = 0.0;
    if (!m.excitation_nm.empty() && !m.emission_nm.empty()) {
      const double ex = m.excitation_nm.front(), em = m.emission_nm.back();
      sink = sink + m.value(ex, em) + m.fluorescence(ex, em) + m.fluorescent_energy(ex) +
             m.column_energy(0) + m.reflectance()(ex) + m.step_nm();
    }
    (void)sink;
  });
  return 0;
}

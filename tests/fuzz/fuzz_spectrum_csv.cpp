// Fuzz target: spectrum CSV files (stokes::load_spectrum_csv, host/spectra/csv.cpp and
// spectrum.cpp). The first byte picks the value column (1..4), the rest is the file. What a
// loaded spectrum offers (evaluation, extrema, integral, scaling) is exercised too.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.h"
#include "spectra/spectrum.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  const int column = input.empty() ? 1 : 1 + static_cast<unsigned char>(input[0]) % 4;
  if (!input.empty()) input.remove_prefix(1);
  auto path = stokes::fuzz::write_input("spectrum.csv", input);
  stokes::fuzz::expect_only_stokes_errors("load_spectrum_csv", [&] {
    stokes::Spectrum s = stokes::load_spectrum_csv(path, column);
    volatile double sink = s(300.0) + s(555.5) + s(830.0) + s.min_value() + s.max_value() +
                           s.integral(360.0, 830.0) + s.scaled(0.5)(500.0);
    (void)sink;
  });
  return 0;
}

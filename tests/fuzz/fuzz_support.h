#pragma once
// Shared by the fuzz targets of tests/fuzz (docs/testing.md): the loaders take paths, so each
// input is written to a file in a directory of this process's own, then loaded.
// A stokes::Error is the expected rejection of bad input; any other exception is a finding
// and aborts (libFuzzer then keeps the input), as do crashes and sanitizer reports.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "common/error.h"

namespace stokes::fuzz {

// $TMPDIR/stokes-fuzz-<pid>/, created on first use and removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                              ("stokes-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return d;
  }();
  return dir;
}

// Writes `data` to scratch_dir()/name and returns its path.
inline std::filesystem::path write_input(const std::string& name, std::string_view data) {
  std::filesystem::path p = scratch_dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "stokes fuzz: cannot write %s\n", p.c_str());
    std::abort();
  }
  return p;
}

// Runs `load`; stokes::Error is fine, anything else aborts with its message.
template <class F>
void expect_only_stokes_errors(const char* what, F&& load) {
  try {
    load();
  } catch (const stokes::Error&) {
    // bad input, rejected as it should be
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stokes fuzz: %s threw a non-stokes exception: %s\n", what, e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "stokes fuzz: %s threw something that is not a std::exception\n", what);
    std::abort();
  }
}

// Small valid data files next to the scratch inputs, for inputs that name files relative to
// the scene: s.csv (a spectrum with two value columns), d.csv (a Donaldson matrix) and
// d.bfc (the same as a raw BFC-450 matrix file).
inline void write_aux_files() {
  write_input("s.csv", "# wavelength_nm,a,b\nwavelength_nm,a,b\n350,0.1,0\n450,0.9,0.2\n"
                       "550,0.5,1\n650,0.2,0.4\n750,0.1,0\n");
  write_input("d.csv", "# Donaldson matrix\nem_nm\\ex_nm,400,410,420\n400,0.5,0,0\n"
                       "410,0.1,0.5,0\n420,0.05,0.1,0.5\n");
  write_input("d.bfc", "VEC_01\t3\nBFC-450 Matrix File\n;d.bfc\n;sample\n;operator\n;x\n;x\n"
                       ";date\n;time\n400\t420\t10\t3\t400\t10\nr:c:\t400\t410\t420\n"
                       "400\t0.5\t0\t0\n410\t0.1\t0.5\t0\n420\t0.05\t0.1\t0.5\nEOD\n");
}

inline bool starts_with(std::string_view data, std::string_view prefix) {
  return data.substr(0, prefix.size()) == prefix;
}

}  // namespace stokes::fuzz

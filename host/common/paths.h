#pragma once
// Where stokes finds its own files at run time (kernel sources, physical data).
// Search order: $STOKES_ROOT, the install prefix next to the executable
// (<prefix>/share/stokes), then the source tree the binary was built from.
#include <filesystem>
#include <string>

namespace stokes {

// Directory holding the OpenCL C sources (kernels/).
std::filesystem::path kernel_dir();
// Directory holding the physical data tables (data/).
std::filesystem::path data_dir();
// Per-user cache directory for compiled kernels ($XDG_CACHE_HOME/stokes or ~/.cache/stokes),
// created on first use.
std::filesystem::path cache_dir();

// Whole file as a string; throws InputError naming the file when it cannot be read, is not a
// regular file or is larger than kMaxTextFileBytes (common/input_file.h).
std::string read_text_file(const std::filesystem::path& path);

}  // namespace stokes

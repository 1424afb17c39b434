#include "common/paths.h"

#include <unistd.h>

#include <cstdlib>
#include <system_error>

#include "common/error.h"
#include "common/input_file.h"

namespace stokes {
namespace fs = std::filesystem;

namespace {

fs::path executable_dir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

// First of the candidate roots that has `sub` in it.
fs::path find_resource(const std::string& sub) {
  if (const char* root = std::getenv("STOKES_ROOT")) {
    fs::path p = fs::path(root) / sub;
    if (fs::is_directory(p)) return p;
  }
  fs::path exe = executable_dir();
  if (!exe.empty()) {
    fs::path p = exe.parent_path() / "share" / "stokes" / sub;
    if (fs::is_directory(p)) return p;
  }
  fs::path p = fs::path(STOKES_SOURCE_DIR) / sub;
  if (fs::is_directory(p)) return p;
  throw InputError("cannot find the '" + sub +
                   "' directory of stokes (looked in $STOKES_ROOT, next to the executable and in " +
                   std::string(STOKES_SOURCE_DIR) + ")");
}

}  // namespace

fs::path kernel_dir() {
  static const fs::path dir = find_resource("kernels");
  return dir;
}

fs::path data_dir() {
  static const fs::path dir = find_resource("data");
  return dir;
}

fs::path cache_dir() {
  fs::path base;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
    base = xdg;
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    base = fs::path(home) / ".cache";
  } else {
    base = fs::temp_directory_path();
  }
  fs::path dir = base / "stokes";
  std::error_code ec;
  fs::create_directories(dir, ec);
  return dir;
}

std::string read_text_file(const fs::path& path) { return read_input_file(path, kMaxTextFileBytes); }

}  // namespace stokes

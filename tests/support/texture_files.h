#pragma once
// What the texture tests write and read back: a scratch directory per test executable,
// 8-bit PNG images, and the sRGB decoding the loader applies to their colours.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

extern "C" int stbi_write_png(char const* filename, int w, int h, int comp, const void* data, int stride_in_bytes);

namespace stokes::test {

// An sRGB-encoded value in [0, 1] decoded to linear (glTF's colour textures).
inline double srgb_to_linear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

// The test executable's scratch directory, <tmp>/<prefix>_<pid>, made on first use and
// removed at exit.
inline std::filesystem::path scratch_dir(const std::string& prefix) {
  struct Dir {
    std::filesystem::path path;
    explicit Dir(const std::string& p)
        : path(std::filesystem::temp_directory_path() / (p + "_" + std::to_string(getpid()))) {
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir(prefix);
  return dir.path;
}

// An 8-bit PNG of w × h texels of `comp` channels each (3: RGB, 4: RGBA), rows from the top.
inline void write_png(const std::filesystem::path& path, int w, int h, int comp, const unsigned char* texels) {
  ASSERT_NE(stbi_write_png(path.c_str(), w, h, comp, texels, w * comp), 0) << path;
}
inline void write_png(const std::filesystem::path& path, int w, int h, const std::vector<unsigned char>& rgb) {
  ASSERT_EQ(rgb.size(), size_t(w) * size_t(h) * 3) << path;
  write_png(path, w, h, 3, rgb.data());
}

}  // namespace stokes::test

#pragma once
// For the camera tests: small glTF files of emissive quads written on the fly, the CLI
// render of one read back as a luminance image, and the luminance-weighted centroid of a
// window of it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "film/exr_reader.h"
#include "support/run_command.h"

namespace stokes::test {

inline std::string base64(const std::vector<unsigned char>& data) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < data.size(); i += 3) {
    const uint32_t b0 = data[i], b1 = i + 1 < data.size() ? data[i + 1] : 0, b2 = i + 2 < data.size() ? data[i + 2] : 0;
    const uint32_t v = b0 << 16 | b1 << 8 | b2;
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += i + 1 < data.size() ? k[v >> 6 & 63] : '=';
    out += i + 2 < data.size() ? k[v & 63] : '=';
  }
  return out;
}

// A quad p0 p1 p2 p3 (world space) of one material.
struct TestQuad {
  glm::vec3 p[4];
  int material = 0;
};

// A glTF document of `quads` (one mesh, world coordinates, no normals) with the given
// materials; the caller adds cameras and their nodes (node 0 is the mesh's).
inline nlohmann::json quads_gltf(const std::vector<TestQuad>& quads, const nlohmann::json& materials) {
  using nlohmann::json;
  std::vector<unsigned char> bytes;
  auto f32 = [&](float f) {
    unsigned char b[4];
    std::memcpy(b, &f, 4);
    bytes.insert(bytes.end(), b, b + 4);
  };
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "tests/support/camera_support.h"}}},
              {"extensionsUsed", {"STOKES_material", "STOKES_camera"}},
              {"scene", 0},
              {"scenes", {{{"nodes", {0}}}}},
              {"nodes", {{{"name", "quads"}, {"mesh", 0}}}},
              {"materials", materials}};
  json prims = json::array(), accessors = json::array(), views = json::array();
  for (const TestQuad& q : quads) {
    const size_t pos_at = bytes.size();
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : q.p) {
      f32(p.x), f32(p.y), f32(p.z);
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    const size_t idx_at = bytes.size();
    for (uint16_t i : {0, 1, 2, 0, 2, 3}) {
      bytes.push_back(uint8_t(i & 255));
      bytes.push_back(uint8_t(i >> 8));
    }
    const int v = int(views.size());
    views.push_back({{"buffer", 0}, {"byteOffset", pos_at}, {"byteLength", 48}});
    views.push_back({{"buffer", 0}, {"byteOffset", idx_at}, {"byteLength", 12}});
    while (bytes.size() % 4) bytes.push_back(0);
    const int a = int(accessors.size());
    accessors.push_back({{"bufferView", v}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
                         {"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}});
    accessors.push_back({{"bufferView", v + 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}});
    prims.push_back({{"attributes", {{"POSITION", a}}}, {"indices", a + 1}, {"material", q.material}});
  }
  doc["meshes"] = {{{"name", "quads"}, {"primitives", prims}}};
  doc["accessors"] = accessors;
  doc["bufferViews"] = views;
  doc["buffers"] = {{{"byteLength", bytes.size()}, {"uri", "data:application/octet-stream;base64," + base64(bytes)}}};
  return doc;
}

// An emitter material: constant spectral radiance `radiance` (so Y = radiance), two-sided.
inline nlohmann::json emitter_material(const std::string& name, double radiance = 1.0) {
  return {{"name", name},
          {"extensions", {{"STOKES_material", {{"type", "emitter"}, {"spectrum", 1}, {"radiance", radiance},
                                               {"two_sided", true}}}}}};
}

inline std::filesystem::path write_json(const std::filesystem::path& path, const nlohmann::json& doc) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << doc.dump(1);
  return path;
}

// Luminance Y per pixel, row-major from the top row.
struct LuminanceImage {
  int width = 0, height = 0;
  std::vector<double> y;
  double at(int x, int yy) const { return y[size_t(yy) * width + x]; }
};

inline LuminanceImage luminance(const FilmImage& f) {
  LuminanceImage l;
  l.width = f.width;
  l.height = f.height;
  l.y.resize(f.pixel_count());
  for (size_t p = 0; p < l.y.size(); ++p) l.y[p] = f.xyz[p * 3 + 1];
  return l;
}

// `stokes render SCENE args` into OUT.exr; the command's output in *log.
inline LuminanceImage render_cli(const std::filesystem::path& scene, const std::filesystem::path& exr,
                                 const std::string& args, std::string* log) {
  const CommandResult r = run_command(stokes_cli() + " render '" + scene.string() + "' -o '" + exr.string() +
                                      "' --quiet " + args);
  if (log) *log = r.output;
  if (r.status != 0) return {};
  return luminance(read_exr(exr).image);
}

// The luminance-weighted centroid of the pixels in [x0, x1) × [y0, y1), in pixel
// coordinates (pixel (i, j) covers [i, i + 1) × [j, j + 1), from the top-left corner);
// *sum receives the window's total.
inline glm::dvec2 centroid(const LuminanceImage& img, int x0, int y0, int x1, int y1, double* sum = nullptr) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, img.width), y1 = std::min(y1, img.height);
  double s = 0, sx = 0, sy = 0;
  for (int j = y0; j < y1; ++j)
    for (int i = x0; i < x1; ++i) {
      const double v = img.at(i, j);
      s += v;
      sx += v * (i + 0.5);
      sy += v * (j + 0.5);
    }
  if (sum) *sum = s;
  return s > 0 ? glm::dvec2(sx / s, sy / s) : glm::dvec2(-1.0);
}

}  // namespace stokes::test

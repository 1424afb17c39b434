// glTF 2.0 -> Scene: geometry, node hierarchy, cameras (+ STOKES_camera filters),
// KHR_lights_punctual, core materials (+ KHR_materials_{emissive_strength,ior,transmission})
// and the STOKES_* extensions (stokes_material.h). docs/scene-format.md describes the
// result for users.
#include "scene/gltf_loader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "common/error.h"
#include "common/input_file.h"
#include "scene/environment_image.h"
#include "scene/stokes_lens.h"
#include "scene/stokes_material.h"
#include "scene/stokes_sensor.h"
#include "scene/tangent_space.h"
#include "scene/tinygltf_config.h"
#include "spectra/colour.h"
#include "spectra/spectrum.h"

#include <stb_image.h>

namespace stokes {
namespace {

namespace fs = std::filesystem;
namespace tg = tinygltf;
using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFramingYfov = 40.0 * kPi / 180.0;  // vertical fov of the made-up camera
constexpr double kLumensPerWatt = 683.0;             // K_m, photopic luminous efficacy

// Limits of docs/scene-format.md, "Limits and hostile input" (and stokes_material.h).
constexpr long long kMaxIndex = 2147483647;         // every glTF index and int field
constexpr long long kMaxBytes = 4294967296LL;       // byteOffset, byteLength, count
constexpr uint64_t kMaxImagePixels = uint64_t(1) << 26;  // 8192 x 8192
constexpr double kMaxCoordinate = 1e18;             // world-space positions (products stay in float32)
constexpr uint64_t kMinMaxNodeInstances = uint64_t(1) << 24;  // node instances: max(this, max_triangles)
constexpr double kMinYfov = 1e-4, kMinAspect = 1e-4, kMaxAspect = 1e4;
constexpr int kMaxJsonDepth = 64;                        // JSON nesting
constexpr uint64_t kMaxTotalImagePixels = uint64_t(1) << 28;  // all images of a file together

uint64_t saturating_add(uint64_t a, uint64_t b) {
  return a > std::numeric_limits<uint64_t>::max() - b ? std::numeric_limits<uint64_t>::max() : a + b;
}
uint64_t saturating_mul(uint64_t a, uint64_t b) {
  if (a == 0 || b == 0) return 0;
  return a > std::numeric_limits<uint64_t>::max() / b ? std::numeric_limits<uint64_t>::max() : a * b;
}
std::string count_text(uint64_t n) {
  return n == std::numeric_limits<uint64_t>::max() ? std::string("more than 1.8e19") : std::to_string(n);
}

// Extensions this loader understands; any other in extensionsRequired is an error.
const std::set<std::string>& supported_extensions() {
  static const std::set<std::string> s = {"KHR_lights_punctual", "KHR_materials_emissive_strength",
                                          "KHR_materials_ior",   "KHR_materials_transmission",
                                          "STOKES_material",     "STOKES_environment",
                                          "STOKES_camera",       "KHR_texture_transform"};
  return s;
}

std::string quoted_name(const std::string& kind, const std::string& name, int index) {
  if (name.empty()) return kind + " " + std::to_string(index);
  return kind + " '" + printable_token(name) + "' (index " + std::to_string(index) + ")";
}

// tinygltf's multi-line error/warning text as single lines.
std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

double srgb_to_linear(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// Gulbrandsen, "Artist Friendly Metallic Fresnel", JCGT 3(4), 2014: the complex index
// n + ik whose normal-incidence reflectance is r and whose edge tint is g.
ComplexIor artist_friendly_metal(const Spectrum& reflectivity, const Spectrum& edge_tint) {
  auto eval = [](double r, double g, double* n_out, double* k_out) {
    r = std::clamp(r, 0.0, 0.99);
    g = std::clamp(g, 0.0, 1.0);
    const double sr = std::sqrt(r);
    const double n = g * (1.0 - r) / (1.0 + r) + (1.0 - g) * (1.0 + sr) / (1.0 - sr);
    const double k2 = (r * (n + 1.0) * (n + 1.0) - (n - 1.0) * (n - 1.0)) / (1.0 - r);
    *n_out = n;
    *k_out = std::sqrt(std::max(0.0, k2));
  };
  std::vector<double> wl = reflectivity.wavelengths();
  if (wl.empty()) wl = edge_tint.wavelengths();
  if (wl.empty()) {
    double n, k;
    eval(reflectivity(550.0), edge_tint(550.0), &n, &k);
    return {Spectrum::constant(n), Spectrum::constant(k)};
  }
  std::vector<double> ns(wl.size()), ks(wl.size());
  for (size_t i = 0; i < wl.size(); ++i) eval(reflectivity(wl[i]), edge_tint(wl[i]), &ns[i], &ks[i]);
  return {Spectrum::tabulated(wl, std::move(ns)), Spectrum::tabulated(wl, std::move(ks))};
}

// glTF photometric light (cd for point/spot, lux for directional) -> spectral radiometric:
// intensity × s(λ) / (683 ∫ s ȳ dλ), s = rgb_illuminant_spectrum(color), ∫ in 1 nm steps.
Spectrum photometric_to_radiometric(const Vec3d& color, double intensity) {
  Spectrum s = rgb_illuminant_spectrum(color);
  const CieObserver& cie = cie1931();
  double y = 0.0;
  const auto& wl = cie.y.wavelengths();
  const auto& ybar = cie.y.values();
  for (size_t i = 0; i < wl.size(); ++i) y += s(wl[i]) * ybar[i];  // Δλ = 1 nm
  if (!(y > 0.0) || intensity == 0.0) return Spectrum::constant(0.0);
  return s.scaled(intensity / (kLumensPerWatt * y));
}

glm::dmat4 quaternion_matrix(double x, double y, double z, double w) {
  const double len = std::sqrt(x * x + y * y + z * z + w * w);
  if (len > 0.0) {
    x /= len;
    y /= len;
    z /= len;
    w /= len;
  } else {
    w = 1.0;
  }
  glm::dmat4 m(1.0);  // m[column][row]
  // clang-format off
  m[0][0] = 1 - 2 * (y * y + z * z); m[1][0] = 2 * (x * y - z * w);     m[2][0] = 2 * (x * z + y * w);
  m[0][1] = 2 * (x * y + z * w);     m[1][1] = 1 - 2 * (x * x + z * z); m[2][1] = 2 * (y * z - x * w);
  m[0][2] = 2 * (x * z - y * w);     m[1][2] = 2 * (y * z + x * w);     m[2][2] = 1 - 2 * (x * x + y * y);
  // clang-format on
  return m;
}

glm::vec3 safe_normalize(const glm::dvec3& v, const glm::vec3& fallback) {
  const double len = glm::length(v);
  if (!(len > 0.0) || !std::isfinite(len)) return fallback;
  return glm::vec3(v / len);
}

// A validated view of an accessor's elements.
struct AccessorView {
  const unsigned char* base = nullptr;
  size_t stride = 0, count = 0;
  int component_type = 0, components = 0;
  bool normalized = false;

  double get(size_t i, int c) const {
    const unsigned char* p = base + i * stride;
    switch (component_type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p + 4 * c, 4);
        return f;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        double v = p[c];
        return normalized ? v / 255.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        double v = static_cast<signed char>(p[c]);
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t u;
        std::memcpy(&u, p + 2 * c, 2);
        return normalized ? u / 65535.0 : double(u);
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t s;
        std::memcpy(&s, p + 2 * c, 2);
        return normalized ? std::max(s / 32767.0, -1.0) : double(s);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t u;
        std::memcpy(&u, p + 4 * c, 4);
        return normalized ? u / 4294967295.0 : double(u);
      }
    }
    return 0.0;
  }
  uint32_t index(size_t i) const {
    const unsigned char* p = base + i * stride;
    switch (component_type) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t u;
        std::memcpy(&u, p, 2);
        return u;
      }
      default: {
        uint32_t u;
        std::memcpy(&u, p, 4);
        return u;
      }
    }
  }
};

const char* component_type_name(int t) {
  switch (t) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "byte";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "unsigned byte";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "unsigned short";
    case TINYGLTF_COMPONENT_TYPE_INT: return "int";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "unsigned int";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "float";
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "double";
  }
  return "unknown";
}

struct CameraInstance {
  int node;
  int camera;
  glm::dmat4 world;
};

class Loader {
 public:
  Loader(const fs::path& path, const LoadOptions& options)
      : path_(path), file_(path.string()), options_(options) {
    base_dir_ = path.parent_path();
  }

  Scene run() {
    scene_.source = file_;
    read_model();
    check_extensions();
    convert_materials();
    convert_camera_filters();
    read_environment();
    traverse_default_scene();
    add_generated_tangents(scene_);  // normal maps without TANGENT (scene/tangent_space.h)
    check_sheet_axes();
    choose_camera();
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(file_ + ": " + what); }
  void warn(const std::string& what) { scene_.warnings.push_back(file_ + ": " + what); }

  // ---- file ---------------------------------------------------------------------------------
  // The whole file is read here (a regular file of at most kMaxBinaryFileBytes; a .gltf at
  // most kMaxTextFileBytes), a .glb's header and chunks are checked, the JSON is parsed and
  // pre-scanned (prescan()) before tinygltf sees it: tinygltf narrows indices to int and
  // ignores wrongly typed values. tinygltf then reads buffers and images only through
  // fs_read(), which serves exactly the files the pre-scan checked.
  void read_model() {
    // A .gltf (text) file is refused by its size before it is read.
    if (input_file_problem(path_, kMaxTextFileBytes).find("more than the limit") != std::string::npos &&
        read_input_file_prefix(path_, 4) != "glTF")
      fail(input_file_problem(path_, kMaxTextFileBytes) + " for a .gltf file (use .glb with binary buffers)");
    const std::string bytes = read_input_file(path_, kMaxBinaryFileBytes);
    const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (!glb && bytes.size() > kMaxTextFileBytes)
      fail("is " + std::to_string(bytes.size()) + " bytes, more than the limit of " +
           byte_limit_text(kMaxTextFileBytes) + " for a .gltf file (use .glb with binary buffers)");
    size_t json_begin = 0, json_size = bytes.size();
    if (glb) check_glb(bytes, &json_begin, &json_size);
    // Nesting deeper than kMaxJsonDepth is refused while parsing: tinygltf converts extras
    // and extensions recursively.
    struct TooDeep {};
    try {
      doc_ = json::parse(bytes.begin() + std::ptrdiff_t(json_begin),
                         bytes.begin() + std::ptrdiff_t(json_begin + json_size),
                         [](int depth, json::parse_event_t, json&) {
                           if (depth > kMaxJsonDepth) throw TooDeep{};
                           return true;
                         });
    } catch (const json::parse_error& e) {
      // The byte offset only: the text may be anything (docs/scene-format.md).
      fail(std::string(glb ? "cannot read binary glTF (.glb): the JSON chunk is" : "cannot read glTF: the file is") +
           " not valid JSON (syntax error at byte " + std::to_string(e.byte) + ")");
    } catch (const TooDeep&) {
      fail("JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    prescan();

    tg::TinyGLTF gltf;
    gltf.SetStoreOriginalJSONForExtrasAndExtensions(true);
    tg::FsCallbacks callbacks;
    callbacks.FileExists = &fs_exists;
    callbacks.ExpandFilePath = &fs_expand;
    callbacks.ReadWholeFile = &fs_read;
    callbacks.WriteWholeFile = &fs_write;
    callbacks.user_data = this;
    gltf.SetFsCallbacks(callbacks);
    gltf.SetImageLoader(&load_image, this);
    std::string err, warn_text;
    const std::string base = base_dir_.string();
    const bool ok =
        glb ? gltf.LoadBinaryFromMemory(&model_, &err, &warn_text,
                                        reinterpret_cast<const unsigned char*>(bytes.data()),
                                        static_cast<unsigned int>(bytes.size()), base)
            : gltf.LoadASCIIFromString(&model_, &err, &warn_text, bytes.data(),
                                       static_cast<unsigned int>(bytes.size()), base);
    if (!image_error_.empty()) fail(image_error_);
    for (const auto& w : split_lines(warn_text)) warn(printable_token(w, 200));
    if (!ok) {
      std::string msg;
      for (const auto& l : split_lines(err)) msg += (msg.empty() ? "" : "; ") + l;
      fail(std::string(glb ? "cannot read binary glTF (.glb)" : "cannot read glTF") +
           (msg.empty() ? std::string() : ": " + printable_token(msg, 300)));
    }
  }

  // GLB header and chunks (glTF 2.0, "Binary glTF Layout"): magic, version 2, a total length
  // equal to the file's; a JSON chunk first, then an optional BIN chunk, any further chunks
  // skipped; every chunk inside the file and its length a multiple of 4.
  void check_glb(const std::string& b, size_t* json_begin, size_t* json_size) const {
    auto u32 = [&](size_t at) {
      uint32_t v;
      std::memcpy(&v, b.data() + at, 4);
      return v;
    };
    if (b.size() < 12) fail("binary glTF (.glb): the file is shorter than the 12-byte header");
    if (u32(4) != 2) fail("binary glTF (.glb): version " + std::to_string(u32(4)) + " (only 2 is supported)");
    if (u32(8) != b.size())
      fail("binary glTF (.glb): the header's total length " + std::to_string(u32(8)) +
           " differs from the file's length " + std::to_string(b.size()));
    size_t at = 12;
    for (int chunk = 0; at < b.size(); ++chunk) {
      if (b.size() - at < 8)
        fail("binary glTF (.glb): chunk " + std::to_string(chunk) + " at byte " + std::to_string(at) +
             " has no room for its 8-byte header");
      const uint32_t length = u32(at), type = u32(at + 4);
      const char* name = type == 0x4E4F534Au ? "JSON chunk" : type == 0x004E4942u ? "BIN chunk" : "chunk";
      const std::string what = std::string(name) + " (chunk " + std::to_string(chunk) + ")";
      if (chunk == 0 && type != 0x4E4F534Au) fail("binary glTF (.glb): the first chunk must be the JSON chunk");
      if (chunk > 0 && type == 0x4E4F534Au) fail("binary glTF (.glb): a second JSON chunk");
      if (chunk == 1 && type != 0x004E4942u)
        fail("binary glTF (.glb): the second chunk must be the BIN chunk");
      if (length > b.size() - at - 8)
        fail("binary glTF (.glb): the " + what + " claims " + std::to_string(length) + " bytes but only " +
             std::to_string(b.size() - at - 8) + " bytes follow its header");
      if (length % 4 != 0)
        fail("binary glTF (.glb): the " + what + " length " + std::to_string(length) +
             " is not a multiple of 4");
      if (chunk == 0) {
        *json_begin = at + 8;
        *json_size = length;
      }
      at += 8 + size_t(length);
    }
    if (*json_begin == 0) fail("binary glTF (.glb): no JSON chunk");
  }

  // ---- pre-scan of the JSON: indices, types, numbers, URIs ----------------------------------
  // docs/scene-format.md, "Limits and hostile input". Each problem fails naming the object
  // ("node 'n' (index 3)") and the field ("children[2]").
  static std::string type_of(const json& v) { return v.type_name(); }

  // A top-level array (empty when absent).
  const json& top(const char* key) const {
    static const json empty = json::array();
    auto it = doc_.find(key);
    return it == doc_.end() ? empty : *it;
  }
  size_t top_size(const char* key) const { return top(key).size(); }

  std::string object_label(const char* kind, const json& o, size_t index) const {
    std::string name;
    if (o.is_object()) {
      auto it = o.find("name");
      if (it != o.end() && it->is_string()) name = it->get<std::string>();
    }
    return quoted_name(kind, name, int(index));
  }

  [[noreturn]] void fail_at(const std::string& object, const std::string& field, const std::string& what) const {
    fail((object.empty() ? std::string() : object + ": ") + field + ": " + what);
  }

  // The member `key` of `o` when present (nullptr otherwise).
  static const json* member(const json& o, const char* key) {
    auto it = o.find(key);
    return it == o.end() ? nullptr : &*it;
  }

  void want_object(const json& v, const std::string& object, const std::string& field) const {
    if (!v.is_object()) fail_at(object, field, "expected a JSON object, got " + type_of(v));
  }
  void want_array(const json& v, const std::string& object, const std::string& field) const {
    if (!v.is_array()) fail_at(object, field, "expected an array, got " + type_of(v));
  }
  void opt_string(const json& o, const char* key, const std::string& object, const std::string& prefix = "") const {
    if (const json* v = member(o, key); v && !v->is_string())
      fail_at(object, prefix + key, "expected a string, got " + type_of(*v));
  }
  void opt_bool(const json& o, const char* key, const std::string& object, const std::string& prefix = "") const {
    if (const json* v = member(o, key); v && !v->is_boolean())
      fail_at(object, prefix + key, "expected true or false, got " + type_of(*v));
  }
  void opt_object(const json& o, const char* key, const std::string& object, const std::string& prefix = "") const {
    if (const json* v = member(o, key)) want_object(*v, object, prefix + key);
  }
  // A number finite in single precision.
  void check_number(const json& v, const std::string& object, const std::string& field) const {
    if (!v.is_number()) fail_at(object, field, "expected a number, got " + type_of(v));
    const double d = v.get<double>();
    if (!std::isfinite(d) || std::fabs(d) > kMaxFloat)
      fail_at(object, field, "must be finite in single precision (|x| <= 3.4e+38), got " + v.dump());
  }
  void opt_number(const json& o, const char* key, const std::string& object, const std::string& prefix = "") const {
    if (const json* v = member(o, key)) check_number(*v, object, prefix + key);
  }
  // An array of `n` numbers (any number of them when n == 0).
  void opt_numbers(const json& o, const char* key, size_t n, const std::string& object,
                   const std::string& prefix = "") const {
    const json* v = member(o, key);
    if (!v) return;
    const std::string field = prefix + key;
    if (!v->is_array() || (n && v->size() != n))
      fail_at(object, field,
              "expected an array of " + (n ? std::to_string(n) + " numbers" : std::string("numbers")) + ", got " +
                  (v->is_array() ? std::to_string(v->size()) + " elements" : type_of(*v)));
    for (size_t i = 0; i < v->size(); ++i) check_number((*v)[i], object, field + "[" + std::to_string(i) + "]");
  }
  // An integer in [lo, hi].
  void check_integer(const json& v, const std::string& object, const std::string& field, long long lo,
                     long long hi) const {
    if (!v.is_number_integer()) fail_at(object, field, "expected an integer, got " + (v.is_number() ? v.dump() : type_of(v)));
    const bool neg = v.is_number_unsigned() ? false : v.get<long long>() < 0;
    if ((neg && v.get<long long>() < lo) || (!neg && v.get<unsigned long long>() > (unsigned long long)hi) ||
        (!neg && lo > 0 && v.get<unsigned long long>() < (unsigned long long)lo))
      fail_at(object, field, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                 "], got " + v.dump());
  }
  void opt_integer(const json& o, const char* key, const std::string& object, long long lo, long long hi,
                   const std::string& prefix = "") const {
    if (const json* v = member(o, key)) check_integer(*v, object, prefix + key, lo, hi);
  }
  // An index into an array of `n` `what` ("materials"): a non-negative integer below n,
  // checked before tinygltf narrows it to int. With `late_range`, an index that fits an int
  // but lies beyond the array is left to the loader's check where it is used (a primitive's
  // material: its accessors are checked first there).
  void check_index(const json& v, const std::string& object, const std::string& field, size_t n,
                   const char* what, bool late_range = false) const {
    std::string one = what;  // "materials" -> "material", "meshes" -> "mesh"
    one.erase(one.size() - (one == "meshes" ? 2 : 1));
    if (!v.is_number_integer())
      fail_at(object, field, "expected an integer index of a " + one + ", got " +
                                 (v.is_number() ? v.dump() : type_of(v)));
    if (!v.is_number_unsigned() && v.get<long long>() < 0)
      fail_at(object, field, one + " index " + v.dump() + " must not be negative");
    const unsigned long long u = v.get<unsigned long long>();
    if (u >= n && !(late_range && u <= (unsigned long long)kMaxIndex))
      fail_at(object, field, one + " " + v.dump() + " is out of range (" + std::to_string(n) + " " + what + ")");
  }
  void opt_index(const json& o, const char* key, const std::string& object, size_t n, const char* what,
                 const std::string& prefix = "", bool late_range = false) const {
    if (const json* v = member(o, key)) check_index(*v, object, prefix + key, n, what, late_range);
  }
  void opt_indices(const json& o, const char* key, const std::string& object, size_t n, const char* what) const {
    const json* v = member(o, key);
    if (!v) return;
    want_array(*v, object, key);
    for (size_t i = 0; i < v->size(); ++i)
      check_index((*v)[i], object, std::string(key) + "[" + std::to_string(i) + "]", n, what);
  }
  // A textureInfo object (material textures).
  void opt_texture_info(const json& o, const char* key, const std::string& object, const std::string& prefix) const {
    const json* v = member(o, key);
    if (!v) return;
    const std::string field = prefix + key;
    want_object(*v, object, field);
    if (!member(*v, "index")) fail_at(object, field + ".index", "missing");
    opt_index(*v, "index", object, top_size("textures"), "textures", field + ".");
    opt_integer(*v, "texCoord", object, 0, kMaxIndex, field + ".");
    opt_number(*v, "scale", object, field + ".");
    opt_number(*v, "strength", object, field + ".");
    opt_object(*v, "extensions", object, field + ".");
    if (const json* e = member(*v, "extensions")) {
      const std::string tf = field + ".extensions.KHR_texture_transform";
      if (const json* t = member(*e, "KHR_texture_transform")) {
        want_object(*t, object, tf);
        opt_numbers(*t, "offset", 2, object, tf + ".");
        opt_number(*t, "rotation", object, tf + ".");
        opt_numbers(*t, "scale", 2, object, tf + ".");
        opt_integer(*t, "texCoord", object, 0, kMaxIndex, tf + ".");
      }
    }
  }

  void prescan() {
    if (!doc_.is_object()) fail("expected a JSON object at the top level, got " + type_of(doc_));
    for (const char* key : {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials",
                            "meshes", "nodes", "samplers", "scenes", "skins", "textures", "extensionsUsed",
                            "extensionsRequired"})
      if (const json* v = member(doc_, key)) {
        want_array(*v, "", key);
        if (std::string(key).rfind("extensions", 0) == 0) {
          for (size_t i = 0; i < v->size(); ++i)
            if (!(*v)[i].is_string())
              fail_at("", std::string(key) + "[" + std::to_string(i) + "]", "expected a string, got " + type_of((*v)[i]));
        } else {
          for (size_t i = 0; i < v->size(); ++i)
            if (!(*v)[i].is_object())
              fail_at("", std::string(key) + "[" + std::to_string(i) + "]",
                      "expected a JSON object, got " + type_of((*v)[i]));
        }
      }
    opt_object(doc_, "asset", "");
    opt_object(doc_, "extensions", "");
    opt_index(doc_, "scene", "", top_size("scenes"), "scenes");
    const json* lights = nullptr;
    if (const json* e = member(doc_, "extensions"))
      if (const json* k = member(*e, "KHR_lights_punctual")) {
        want_object(*k, "", "extensions.KHR_lights_punctual");
        if ((lights = member(*k, "lights"))) want_array(*lights, "", "extensions.KHR_lights_punctual.lights");
      }
    const size_t n_lights = lights ? lights->size() : 0;
    const size_t n_nodes = top_size("nodes"), n_accessors = top_size("accessors"),
                 n_views = top_size("bufferViews");

    for (size_t i = 0; i < top_size("scenes"); ++i) {
      const json& s = top("scenes")[i];
      const std::string obj = object_label("scene", s, i);
      opt_string(s, "name", obj);
      opt_indices(s, "nodes", obj, n_nodes, "nodes");
    }
    for (size_t i = 0; i < n_nodes; ++i) {
      const json& n = top("nodes")[i];
      const std::string obj = object_label("node", n, i);
      opt_string(n, "name", obj);
      opt_indices(n, "children", obj, n_nodes, "nodes");
      opt_index(n, "mesh", obj, top_size("meshes"), "meshes");
      opt_index(n, "camera", obj, top_size("cameras"), "cameras");
      opt_index(n, "skin", obj, top_size("skins"), "skins");
      opt_numbers(n, "matrix", 16, obj);
      opt_numbers(n, "translation", 3, obj);
      opt_numbers(n, "rotation", 4, obj);
      opt_numbers(n, "scale", 3, obj);
      opt_numbers(n, "weights", 0, obj);
      opt_object(n, "extensions", obj);
      if (const json* e = member(n, "extensions"))
        if (const json* l = member(*e, "KHR_lights_punctual")) {
          want_object(*l, obj, "extensions.KHR_lights_punctual");
          if (!member(*l, "light")) fail_at(obj, "extensions.KHR_lights_punctual.light", "missing");
          opt_index(*l, "light", obj, n_lights, "lights", "extensions.KHR_lights_punctual.");
        }
    }
    for (size_t i = 0; i < top_size("meshes"); ++i) {
      const json& m = top("meshes")[i];
      const std::string obj = object_label("mesh", m, i);
      opt_string(m, "name", obj);
      opt_numbers(m, "weights", 0, obj);
      const json* prims = member(m, "primitives");
      if (!prims) fail_at(obj, "primitives", "missing");
      want_array(*prims, obj, "primitives");
      for (size_t p = 0; p < prims->size(); ++p) {
        const json& pr = (*prims)[p];
        const std::string f = "primitives[" + std::to_string(p) + "]";
        want_object(pr, obj, f);
        const json* attrs = member(pr, "attributes");
        if (!attrs) fail_at(obj, f + ".attributes", "missing");
        want_object(*attrs, obj, f + ".attributes");
        for (auto it = attrs->begin(); it != attrs->end(); ++it)
          check_index(*it, obj, f + ".attributes." + printable_token(it.key()), n_accessors, "accessors");
        opt_index(pr, "indices", obj, n_accessors, "accessors", f + ".");
        opt_index(pr, "material", obj, top_size("materials"), "materials", f + ".", /*late_range=*/true);
        opt_integer(pr, "mode", obj, 0, 6, f + ".");
        if (const json* t = member(pr, "targets")) {
          want_array(*t, obj, f + ".targets");
          for (size_t k = 0; k < t->size(); ++k) {
            const std::string tf = f + ".targets[" + std::to_string(k) + "]";
            want_object((*t)[k], obj, tf);
            for (auto it = (*t)[k].begin(); it != (*t)[k].end(); ++it)
              check_index(*it, obj, tf + "." + printable_token(it.key()), n_accessors, "accessors");
          }
        }
      }
    }
    for (size_t i = 0; i < n_accessors; ++i) {
      const json& a = top("accessors")[i];
      const std::string obj = object_label("accessor", a, i);
      opt_index(a, "bufferView", obj, n_views, "bufferViews");
      opt_integer(a, "byteOffset", obj, 0, kMaxBytes);
      opt_integer(a, "componentType", obj, 5120, 5130);
      opt_integer(a, "count", obj, 0, kMaxBytes);
      opt_bool(a, "normalized", obj);
      opt_string(a, "type", obj);
      opt_numbers(a, "min", 0, obj);
      opt_numbers(a, "max", 0, obj);
      if (const json* s = member(a, "sparse")) {
        want_object(*s, obj, "sparse");
        opt_integer(*s, "count", obj, 0, kMaxBytes, "sparse.");
        for (const char* part : {"indices", "values"})
          if (const json* p = member(*s, part)) {
            const std::string f = std::string("sparse.") + part;
            want_object(*p, obj, f);
            opt_index(*p, "bufferView", obj, n_views, "bufferViews", f + ".");
            opt_integer(*p, "byteOffset", obj, 0, kMaxBytes, f + ".");
            opt_integer(*p, "componentType", obj, 5120, 5130, f + ".");
          }
      }
    }
    for (size_t i = 0; i < n_views; ++i) {
      const json& v = top("bufferViews")[i];
      const std::string obj = object_label("bufferView", v, i);
      if (!member(v, "buffer")) fail_at(obj, "buffer", "missing");
      opt_index(v, "buffer", obj, top_size("buffers"), "buffers");
      opt_integer(v, "byteOffset", obj, 0, kMaxBytes);
      opt_integer(v, "byteLength", obj, 0, kMaxBytes);
      opt_integer(v, "byteStride", obj, 0, 252);
      opt_integer(v, "target", obj, 0, kMaxIndex);
    }
    for (size_t i = 0; i < top_size("buffers"); ++i) {
      const json& b = top("buffers")[i];
      const std::string obj = object_label("buffer", b, i);
      opt_string(b, "uri", obj);
      opt_integer(b, "byteLength", obj, 0, (long long)kMaxBinaryFileBytes);
      if (const json* u = member(b, "uri")) check_uri(u->get<std::string>(), obj, kMaxBinaryFileBytes, false);
    }
    for (size_t i = 0; i < top_size("images"); ++i) {
      const json& im = top("images")[i];
      const std::string obj = object_label("image", im, i);
      opt_string(im, "uri", obj);
      opt_string(im, "mimeType", obj);
      opt_string(im, "name", obj);
      opt_index(im, "bufferView", obj, n_views, "bufferViews");
      if (const json* u = member(im, "uri")) check_uri(u->get<std::string>(), obj, kMaxImageFileBytes, true);
    }
    for (size_t i = 0; i < top_size("textures"); ++i) {
      const json& t = top("textures")[i];
      const std::string obj = object_label("texture", t, i);
      opt_index(t, "source", obj, top_size("images"), "images");
      opt_index(t, "sampler", obj, top_size("samplers"), "samplers");
      opt_object(t, "extensions", obj);
    }
    for (size_t i = 0; i < top_size("samplers"); ++i) {
      const json& s = top("samplers")[i];
      const std::string obj = object_label("sampler", s, i);
      for (const char* k : {"magFilter", "minFilter", "wrapS", "wrapT"}) opt_integer(s, k, obj, 0, kMaxIndex);
      for (const char* k : {"wrapS", "wrapT"})
        if (const json* w = member(s, k); w && *w != 10497 && *w != 33071 && *w != 33648)
          fail_at(obj, k, "must be 10497 (REPEAT), 33071 (CLAMP_TO_EDGE) or 33648 (MIRRORED_REPEAT), got " + w->dump());
      if (const json* f = member(s, "magFilter"); f && *f != 9728 && *f != 9729)
        fail_at(obj, "magFilter", "must be 9728 (NEAREST) or 9729 (LINEAR), got " + f->dump());
      if (const json* f = member(s, "minFilter"); f && !(*f >= 9728 && *f <= 9729) && !(*f >= 9984 && *f <= 9987))
        fail_at(obj, "minFilter", "must be 9728, 9729 or 9984-9987 (NEAREST, LINEAR, the mipmap modes), got " + f->dump());
    }
    for (size_t i = 0; i < top_size("materials"); ++i) {
      const json& m = top("materials")[i];
      const std::string obj = object_label("material", m, i);
      opt_string(m, "name", obj);
      if (const json* pbr = member(m, "pbrMetallicRoughness")) {
        const std::string f = "pbrMetallicRoughness.";
        want_object(*pbr, obj, "pbrMetallicRoughness");
        opt_numbers(*pbr, "baseColorFactor", 4, obj, f);
        opt_number(*pbr, "metallicFactor", obj, f);
        opt_number(*pbr, "roughnessFactor", obj, f);
        opt_texture_info(*pbr, "baseColorTexture", obj, f);
        opt_texture_info(*pbr, "metallicRoughnessTexture", obj, f);
      }
      for (const char* t : {"normalTexture", "occlusionTexture", "emissiveTexture"}) opt_texture_info(m, t, obj, "");
      opt_numbers(m, "emissiveFactor", 3, obj);
      opt_string(m, "alphaMode", obj);
      opt_number(m, "alphaCutoff", obj);
      opt_bool(m, "doubleSided", obj);
      opt_object(m, "extensions", obj);
      if (const json* e = member(m, "extensions"))
        for (const char* k : {"KHR_materials_emissive_strength", "KHR_materials_ior", "KHR_materials_transmission"})
          opt_object(*e, k, obj, "extensions.");
    }
    for (size_t i = 0; i < top_size("cameras"); ++i) {
      const json& c = top("cameras")[i];
      const std::string obj = object_label("camera", c, i);
      opt_string(c, "type", obj);
      opt_string(c, "name", obj);
      opt_object(c, "extensions", obj);
      for (const char* proj : {"perspective", "orthographic"})
        if (const json* p = member(c, proj)) {
          want_object(*p, obj, proj);
          for (const char* k : {"yfov", "aspectRatio", "znear", "zfar", "xmag", "ymag"})
            opt_number(*p, k, obj, std::string(proj) + ".");
        }
    }
    for (size_t i = 0; i < top_size("skins"); ++i) {
      const json& s = top("skins")[i];
      const std::string obj = object_label("skin", s, i);
      opt_indices(s, "joints", obj, n_nodes, "nodes");
      opt_index(s, "skeleton", obj, n_nodes, "nodes");
      opt_index(s, "inverseBindMatrices", obj, n_accessors, "accessors");
    }
    for (size_t i = 0; i < top_size("animations"); ++i) {
      const json& a = top("animations")[i];
      const std::string obj = object_label("animation", a, i);
      const json* samplers = member(a, "samplers");
      if (samplers) want_array(*samplers, obj, "samplers");
      const size_t n_samplers = samplers ? samplers->size() : 0;
      for (size_t k = 0; k < n_samplers; ++k) {
        const std::string f = "samplers[" + std::to_string(k) + "]";
        want_object((*samplers)[k], obj, f);
        opt_index((*samplers)[k], "input", obj, n_accessors, "accessors", f + ".");
        opt_index((*samplers)[k], "output", obj, n_accessors, "accessors", f + ".");
        opt_string((*samplers)[k], "interpolation", obj, f + ".");
      }
      if (const json* ch = member(a, "channels")) {
        want_array(*ch, obj, "channels");
        for (size_t k = 0; k < ch->size(); ++k) {
          const std::string f = "channels[" + std::to_string(k) + "]";
          want_object((*ch)[k], obj, f);
          opt_index((*ch)[k], "sampler", obj, n_samplers, "samplers", f + ".");
          if (const json* t = member((*ch)[k], "target")) {
            want_object(*t, obj, f + ".target");
            opt_index(*t, "node", obj, n_nodes, "nodes", f + ".target.");
            opt_string(*t, "path", obj, f + ".target.");
          }
        }
      }
    }
    for (size_t i = 0; i < n_lights; ++i) {
      const json& l = (*lights)[i];
      const std::string obj = object_label("KHR_lights_punctual light", l, i);
      want_object(l, "", "extensions.KHR_lights_punctual.lights[" + std::to_string(i) + "]");
      opt_string(l, "type", obj);
      opt_string(l, "name", obj);
      opt_numbers(l, "color", 3, obj);
      opt_number(l, "intensity", obj);
      opt_number(l, "range", obj);
      if (const json* s = member(l, "spot")) {
        want_object(*s, obj, "spot");
        opt_number(*s, "innerConeAngle", obj, "spot.");
        opt_number(*s, "outerConeAngle", obj, "spot.");
      }
    }
  }

  // A buffer's or image's uri: a data: URI (decoded by tinygltf), or a file name, relative
  // to the scene's directory or absolute, with %XX escapes; the file must be a regular file
  // of at most `limit` bytes. A missing image file is left to tinygltf (a warning; a texture
  // that uses it fails in texture_for, naming the image).
  void check_uri(const std::string& uri, const std::string& object, uint64_t limit, bool image) {
    if (uri.empty()) fail_at(object, "uri", "empty (give a file name or a data: URI)");
    if (uri.rfind("data:", 0) == 0) return;
    const std::string shown = "'" + printable_token(uri) + "'";
    std::string decoded;
    auto hex = [](char c) {
      return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
    };
    auto val = [](char c) { return c <= '9' ? c - '0' : (c | 0x20) - 'a' + 10; };
    for (size_t i = 0; i < uri.size(); ++i) {
      if (uri[i] == '%') {
        if (i + 2 >= uri.size() || !hex(uri[i + 1]) || !hex(uri[i + 2]))
          fail_at(object, "uri", shown + ": malformed %-escape at character " + std::to_string(i + 1) +
                                     " (expected % and two hex digits)");
        const char c = char(val(uri[i + 1]) * 16 + val(uri[i + 2]));
        if (c == '\0') fail_at(object, "uri", shown + ": %00 is not allowed in a file name");
        decoded += c;
        i += 2;
      } else {
        decoded += uri[i] == '+' ? ' ' : uri[i];  // as tinygltf decodes it
      }
    }
    const size_t colon = decoded.find(':'), slash = decoded.find('/');
    if (colon != std::string::npos && (slash == std::string::npos || colon < slash))
      fail_at(object, "uri", shown + ": only file names and data: URIs are supported");
    fs::path file = decoded;
    if (file.is_relative()) file = base_dir_ / file;
    const std::string problem = input_file_problem(file, limit);
    if (!problem.empty() && !(image && problem == "file not found"))
      fail_at(object, "uri", shown + ": " + file.string() + ": " + problem);
    // The name tinygltf will ask fs_read for (its JoinPath(base_dir, decoded)).
    const std::string base = base_dir_.string();
    const std::string asked = base.empty() ? decoded : base.back() == '/' ? base + decoded : base + "/" + decoded;
    allowed_files_[asked] = {file, limit};
    scene_.input_files.push_back(file);
  }

  // ---- tinygltf callbacks: reads only what check_uri allowed, with its checks ----------------
  static bool fs_exists(const std::string& name, void* self) {
    const Loader* l = static_cast<const Loader*>(self);
    auto it = l->allowed_files_.find(name);
    return it != l->allowed_files_.end() && input_file_problem(it->second.path, it->second.limit).empty();
  }
  static std::string fs_expand(const std::string& name, void*) { return name; }
  static bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& name, void* self) {
    const Loader* l = static_cast<const Loader*>(self);
    auto it = l->allowed_files_.find(name);
    if (it == l->allowed_files_.end()) {
      if (err) *err = "not a file named by a checked uri";
      return false;
    }
    std::string problem;
    if (!read_input_file(it->second.path, it->second.limit, out, &problem)) {
      if (err) *err = problem;
      return false;
    }
    return true;
  }
  static bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "stokes does not write glTF files";
    return false;
  }

  // "image 'name' (index 2) ('file.png')" for messages.
  std::string image_label(int index) const {
    const json& images = top("images");
    if (index < 0 || size_t(index) >= images.size()) return "image " + std::to_string(index);
    const json& im = images[size_t(index)];
    std::string s = object_label("image", im, size_t(index));
    if (const json* u = member(im, "uri"); u && u->is_string() && u->get<std::string>().rfind("data:", 0) != 0)
      s += " ('" + printable_token(u->get<std::string>()) + "')";
    return s;
  }

  // The image's dimensions from its header (stbi_info_from_memory) against kMaxImagePixels
  // before anything is decoded; then tinygltf's own decoder.
  static bool load_image(tg::Image* image, const int index, std::string* err, std::string* warn, int req_w,
                         int req_h, const unsigned char* bytes, int size, void* self) {
    Loader* l = static_cast<Loader*>(self);
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_memory(bytes, size, &w, &h, &comp)) {
      const char* why = stbi_failure_reason();
      l->image_error_ = l->image_label(index) + ": not an image stb_image can read (PNG, JPEG, BMP, ...)" +
                        (why ? std::string(": ") + why : std::string());
      if (err) *err += l->image_error_ + "\n";
      return false;
    }
    if (w <= 0 || h <= 0 || uint64_t(w) * uint64_t(h) > kMaxImagePixels) {
      l->image_error_ = l->image_label(index) + ": " + std::to_string(w) + " x " + std::to_string(h) +
                        " pixels, more than the limit of " + std::to_string(kMaxImagePixels) +
                        " pixels (8192 x 8192)";
      if (err) *err += l->image_error_ + "\n";
      return false;
    }
    l->image_pixels_ += uint64_t(w) * uint64_t(h);
    if (l->image_pixels_ > kMaxTotalImagePixels) {
      l->image_error_ = l->image_label(index) + ": the file's images together have more than " +
                        std::to_string(kMaxTotalImagePixels) + " pixels (4 x 8192 x 8192)";
      return false;
    }
    try {
      if (tg::LoadImageData(image, index, err, warn, req_w, req_h, bytes, size, nullptr)) return true;
    } catch (const std::bad_alloc&) {
    }
    l->image_error_ = l->image_label(index) + ": could not be decoded";
    return false;
  }

  void check_extensions() {
    for (const auto& e : model_.extensionsRequired)
      if (!supported_extensions().count(e))
        fail("required extension '" + printable_token(e) + "' is not supported");
    for (const auto& e : model_.extensionsUsed)
      if (!supported_extensions().count(e))
        warn("extension '" + printable_token(e) + "' is not supported and is ignored");
  }

  static json parse_ext(const std::string& s) {
    if (s.empty()) return json::object();
    json j = json::parse(s, nullptr, /*allow_exceptions=*/false);
    return j.is_object() ? j : json::object();
  }

  // ---- materials -----------------------------------------------------------------------------
  std::string material_label(int i) const {
    return quoted_name("material", model_.materials[size_t(i)].name, i);
  }

  // A number inside a KHR_materials_* extension object, with its default.
  double ext_number(const json& exts, const char* ext, const char* key, double fallback,
                    const JsonContext& ctx) const {
    if (!exts.contains(ext)) return fallback;
    const json& o = exts[ext];
    const std::string field = std::string("extensions.") + ext + "." + key;
    if (!o.is_object()) ctx.fail(std::string("extensions.") + ext, "expected a JSON object");
    if (!o.contains(key)) return fallback;
    if (!o[key].is_number()) ctx.fail(field, std::string("expected a number, got ") + o[key].type_name());
    double v = o[key].get<double>();
    if (!std::isfinite(v) || std::fabs(v) > kMaxFloat)
      ctx.fail(field, "must be finite in single precision (|x| <= 3.4e+38)");
    return v;
  }

  void convert_materials() {
    for (size_t i = 0; i < model_.materials.size(); ++i) scene_.materials.push_back(convert_material(int(i)));
  }

  Material convert_material(int index) {
    const tg::Material& gm = model_.materials[size_t(index)];
    JsonContext ctx{file_, material_label(index), base_dir_, &scene_.warnings, &scene_.input_files};
    const json exts = parse_ext(gm.extensions_json_string);
    Material m;
    m.name = gm.name.empty() ? "material " + std::to_string(index) : gm.name;

    if (exts.contains("STOKES_material")) {
      ctx.texture = [&](const json& info, const std::string& field, TextureSampling* sampling) {
        tg::TextureInfo ti;  // its form checked by the parser
        ti.index = info["index"].get<int>();
        if (info.contains("texCoord")) ti.texCoord = info["texCoord"].get<int>();
        if (info.contains("extensions")) ti.extensions_json_string = info["extensions"].dump();
        const int t = texture_for(ti.index, ctx.object, field);
        *sampling = texture_sampling(ti, field, ctx);
        return t;
      };
      parse_stokes_material(exts["STOKES_material"], ctx, m);
      if (const char* key = stokes_material_axis_key(exts["STOKES_material"]))
        axis_field_[index] = std::string("STOKES_material.") + key;
      return m;
    }

    const tg::PbrMetallicRoughness& pbr = gm.pbrMetallicRoughness;
    auto unit_interval = [&](double v, const std::string& field) {
      if (!std::isfinite(v) || v < 0.0 || v > 1.0)
        ctx.fail(field, "must lie in [0, 1], got " + std::to_string(v));
      return v;
    };
    if (pbr.baseColorFactor.size() != 4)
      ctx.fail("pbrMetallicRoughness.baseColorFactor", "expected 4 numbers");
    Vec3d base{};
    for (int c = 0; c < 3; ++c)
      base[size_t(c)] = unit_interval(pbr.baseColorFactor[size_t(c)], "pbrMetallicRoughness.baseColorFactor");
    const double metallic = unit_interval(pbr.metallicFactor, "pbrMetallicRoughness.metallicFactor");
    const double perceptual = unit_interval(pbr.roughnessFactor, "pbrMetallicRoughness.roughnessFactor");
    const double transmission =
        unit_interval(ext_number(exts, "KHR_materials_transmission", "transmissionFactor", 0.0, ctx),
                      "extensions.KHR_materials_transmission.transmissionFactor");
    const double ior = ext_number(exts, "KHR_materials_ior", "ior", 1.5, ctx);
    const double strength = ext_number(exts, "KHR_materials_emissive_strength", "emissiveStrength", 1.0, ctx);
    if (strength < 0.0 || strength > kMaxSpectralValue)
      ctx.fail("extensions.KHR_materials_emissive_strength.emissiveStrength", "must lie in [0, 1e+30]");

    m.reflectance = rgb_reflectance_spectrum(base);
    m.roughness = perceptual * perceptual;
    for (int c = 0; c < 4; ++c)
      m.base_color_factor[size_t(c)] = unit_interval(pbr.baseColorFactor[size_t(c)], "pbrMetallicRoughness.baseColorFactor");
    if (pbr.baseColorTexture.index >= 0) {
      m.base_color_texture = texture_for(pbr.baseColorTexture.index, ctx.object);
      m.base_color_sampling = texture_sampling(pbr.baseColorTexture, "pbrMetallicRoughness.baseColorTexture", ctx);
    }
    std::vector<std::string> ignored;
    if (pbr.metallicRoughnessTexture.index >= 0) {  // B metallic, G roughness (kernels/material_textures.h)
      m.roughness_texture = texture_for(pbr.metallicRoughnessTexture.index, ctx.object,
                                        "pbrMetallicRoughness.metallicRoughnessTexture");
      m.roughness_sampling =
          texture_sampling(pbr.metallicRoughnessTexture, "pbrMetallicRoughness.metallicRoughnessTexture", ctx);
      m.roughness_perceptual = true;
      m.metallic_factor = metallic;
    }
    if (gm.normalTexture.index >= 0) {
      m.normal_texture = texture_for(gm.normalTexture.index, ctx.object, "normalTexture");
      tg::TextureInfo info;
      info.index = gm.normalTexture.index;
      info.texCoord = gm.normalTexture.texCoord;
      info.extensions = gm.normalTexture.extensions;
      info.extensions_json_string = gm.normalTexture.extensions_json_string;  // (texture_sampling reads this)
      m.normal_sampling = texture_sampling(info, "normalTexture", ctx);
      m.normal_scale = gm.normalTexture.scale;
      if (!std::isfinite(m.normal_scale)) ctx.fail("normalTexture.scale", "must be finite");
    }
    if (gm.occlusionTexture.index >= 0) ignored.push_back("occlusionTexture");
    if (gm.emissiveTexture.index >= 0) {
      m.emissive_texture = texture_for(gm.emissiveTexture.index, ctx.object, "emissiveTexture");
      m.emissive_sampling = texture_sampling(gm.emissiveTexture, "emissiveTexture", ctx);
    }
    if (!ignored.empty()) {
      std::string list;
      for (const auto& s : ignored) list += (list.empty() ? "" : ", ") + s;
      warn(ctx.object + ": ignored textures: " + list);
    }
    if (gm.alphaMode == "MASK") {
      m.alpha_mask = true;
      m.alpha_cutoff = gm.alphaCutoff;
      if (!std::isfinite(m.alpha_cutoff) || m.alpha_cutoff < 0.0) ctx.fail("alphaCutoff", "must be finite and >= 0");
    } else if (gm.alphaMode == "BLEND") {
      m.alpha_mask = true;
      m.alpha_cutoff = 0.5;
      warn(ctx.object + ": alphaMode BLEND is rendered as MASK with alphaCutoff 0.5 (no partial transparency)");
    } else if (gm.alphaMode != "OPAQUE") {
      warn(ctx.object + ": alphaMode " + printable_token(gm.alphaMode) + " is unknown (rendered opaque)");
    }

    if (transmission > 0.0) {
      if (ior <= 0.0) ctx.fail("extensions.KHR_materials_ior.ior", "must be > 0 for a transmissive material");
      if (ior > kMaxIor) ctx.fail("extensions.KHR_materials_ior.ior", "must be at most 1e+06");
      m.type = MaterialType::kDielectric;
      m.ior_model = IorModel::kConstant;
      m.ior = ior;
    } else if (metallic >= 0.5) {
      m.type = MaterialType::kConductor;
      ComplexIor c = artist_friendly_metal(m.reflectance, m.reflectance);
      m.eta = c.eta;
      m.k = c.k;
      m.metallic_texture = m.roughness_texture >= 0;  // its texels below 0.5: the diffuse base
      m.metal_from_base_color = true;
    } else {
      m.type = MaterialType::kDiffuse;
    }

    if (gm.emissiveFactor.size() == 3) {
      Vec3d e{};
      for (int c = 0; c < 3; ++c) {
        double v = gm.emissiveFactor[size_t(c)];
        if (!std::isfinite(v) || v < 0.0) ctx.fail("emissiveFactor", "components must be finite and >= 0");
        e[size_t(c)] = v * strength;
      }
      if (e[0] > 0.0 || e[1] > 0.0 || e[2] > 0.0) {
        m.emission = rgb_illuminant_spectrum(e);
        if (!(m.emission.max_value() <= kMaxSpectralValue))
          ctx.fail("emissiveFactor x extensions.KHR_materials_emissive_strength.emissiveStrength",
                   "the emitted radiance reaches " + std::to_string(m.emission.max_value()) +
                       ", more than the limit of 1e+30");
        m.emissive = m.emission.max_value() > 0.0;
        m.two_sided = gm.doubleSided;
      }
    } else if (!gm.emissiveFactor.empty()) {
      ctx.fail("emissiveFactor", "expected 3 numbers");
    }
    return m;
  }

  // How a material reads a texture: the sampler of glTF texture `info.index` (its wrap
  // modes and magnification filter), the texture coordinate set and KHR_texture_transform.
  TextureSampling texture_sampling(const tg::TextureInfo& info, const std::string& field, const JsonContext& ctx) {
    TextureSampling ts;
    const tg::Texture& tex = model_.textures[size_t(info.index)];
    if (tex.sampler >= 0 && size_t(tex.sampler) < model_.samplers.size()) {
      const tg::Sampler& sm = model_.samplers[size_t(tex.sampler)];
      auto wrap = [](int w) {
        return w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? TextureWrap::kClampToEdge
               : w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? TextureWrap::kMirroredRepeat
                                                            : TextureWrap::kRepeat;
      };
      ts.wrap_s = wrap(sm.wrapS);
      ts.wrap_t = wrap(sm.wrapT);
      ts.nearest = sm.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    int texcoord = info.texCoord;
    const json exts = parse_ext(info.extensions_json_string);
    if (exts.contains("KHR_texture_transform")) {
      const json& t = exts["KHR_texture_transform"];  // types checked by the prescan
      double ox = 0, oy = 0, rot = 0, sx = 1, sy = 1;
      if (t.contains("offset")) ox = t["offset"][0].get<double>(), oy = t["offset"][1].get<double>();
      if (t.contains("rotation")) rot = t["rotation"].get<double>();
      if (t.contains("scale")) sx = t["scale"][0].get<double>(), sy = t["scale"][1].get<double>();
      if (t.contains("texCoord")) texcoord = t["texCoord"].get<int>();
      // offset · rotation · scale: u' = cos r · sx u + sin r · sy v + ox, v' = −sin r · sx u + cos r · sy v + oy
      const double c = std::cos(rot), sn = std::sin(rot);
      const double m[6] = {c * sx, sn * sy, ox, -sn * sx, c * sy, oy};
      for (int k = 0; k < 6; ++k) {
        if (!(std::fabs(m[k]) <= kMaxFloat))
          ctx.fail(field + ".extensions.KHR_texture_transform", "the transform is not finite in single precision");
        ts.transform[size_t(k)] = float(m[k]);
      }
    }
    if (texcoord > 1) {
      warn(ctx.object + ": " + field + " uses TEXCOORD_" + std::to_string(texcoord) +
           "; only TEXCOORD_0 and TEXCOORD_1 are read (TEXCOORD_0 used)");
      texcoord = 0;
    }
    ts.texcoord = texcoord;
    return ts;
  }

  int texture_for(int texture_index, const std::string& owner, const std::string& field = "baseColorTexture") {
    if (texture_index < 0 || size_t(texture_index) >= model_.textures.size())
      fail(owner + ": " + field + ".index " + std::to_string(texture_index) + " is out of range (" +
           std::to_string(model_.textures.size()) + " textures)");
    const int source = model_.textures[size_t(texture_index)].source;
    if (source < 0 || size_t(source) >= model_.images.size())
      fail(owner + ": " + field + ": texture " + std::to_string(texture_index) + " has no image source");
    auto cached = image_to_texture_.find(source);
    if (cached != image_to_texture_.end()) return cached->second;
    const tg::Image& img = model_.images[size_t(source)];
    const size_t bytes = img.bits == 16 ? 2 : 1;
    if (img.width <= 0 || img.height <= 0 || img.component < 1 || img.component > 4 ||
        (img.bits != 8 && img.bits != 16) ||
        img.image.size() < size_t(img.width) * size_t(img.height) * size_t(img.component) * bytes) {
      fail(owner + ": " + field + ": " + image_label(source) +
           " could not be loaded or decoded (8- or 16-bit PNG/JPEG/BMP/... that stb_image reads)");
    }
    Texture t;
    t.name = !img.name.empty()
                 ? img.name
                 : (!img.uri.empty() && img.uri.rfind("data:", 0) != 0 ? img.uri
                                                                       : "image " + std::to_string(source));
    t.width = img.width;
    t.height = img.height;
    {
      std::string kind = img.mimeType == "image/png" ? "PNG" : img.mimeType == "image/jpeg" ? "JPEG" : "";
      const std::string ext = img.uri.size() >= 4 ? img.uri.substr(img.uri.size() - 4) : "";
      if (kind.empty()) kind = ext == ".png" || ext == ".PNG" ? "PNG" : ext == ".jpg" || ext == ".JPG" || ext == "jpeg" ? "JPEG" : "image";
      t.format = kind + ", " + std::to_string(img.bits) + "-bit";
    }
    const size_t texels = size_t(img.width) * size_t(img.height);
    t.rgba.resize(texels * 4);
    std::array<float, 256> lut8{};
    for (int v = 0; v < 256; ++v) lut8[size_t(v)] = float(srgb_to_linear(v / 255.0));
    const int nc = img.component;
    auto raw = [&](size_t texel, int c) -> double {
      const size_t at = (texel * size_t(nc) + size_t(c)) * bytes;
      if (bytes == 1) return img.image[at] / 255.0;
      uint16_t u;
      std::memcpy(&u, &img.image[at], 2);
      return u / 65535.0;
    };
    auto colour = [&](size_t texel, int c) -> float {
      if (bytes == 1) return lut8[img.image[(texel * size_t(nc) + size_t(c))]];
      return float(srgb_to_linear(raw(texel, c)));
    };
    for (size_t i = 0; i < texels; ++i) {
      float* out = &t.rgba[i * 4];
      if (nc >= 3) {
        for (int c = 0; c < 3; ++c) out[c] = colour(i, c);
      } else {
        out[0] = out[1] = out[2] = colour(i, 0);
      }
      out[3] = (nc == 2 || nc == 4) ? float(raw(i, nc - 1)) : 1.0f;
    }
    const int idx = int(scene_.textures.size());
    scene_.textures.push_back(std::move(t));
    image_to_texture_[source] = idx;
    return idx;
  }

  uint32_t default_material() {
    if (default_material_ < 0) {
      Material m;
      m.name = "default";
      m.type = MaterialType::kDiffuse;
      m.reflectance = Spectrum::constant(0.8);
      default_material_ = int(scene_.materials.size());
      scene_.materials.push_back(m);
    }
    return uint32_t(default_material_);
  }

  // ---- sheets ------------------------------------------------------------------------------
  // A polarizer's or retarder's axis is projected onto the sheet's plane at render time: an
  // axis (nearly) along the normal of any of its triangles has no direction left there.
  void check_sheet_axes() const {
    constexpr double kMaxAxisDotNormal = 0.999;
    for (const PrimitiveRange& r : primitive_ranges_) {
      for (size_t t = r.first; t < r.end; ++t) {
        const Triangle& tri = scene_.triangles[t];
        auto field = axis_field_.find(int(tri.material));
        if (field == axis_field_.end()) continue;
        const Material& m = scene_.materials[tri.material];
        const glm::dvec3 p0(scene_.positions[tri.v[0]]), p1(scene_.positions[tri.v[1]]),
            p2(scene_.positions[tri.v[2]]);
        const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
        const double len = glm::length(n);
        if (!(len > 0.0) || !std::isfinite(len)) continue;  // degenerate: never hit
        const glm::dvec3 nn = n / len, a = glm::normalize(glm::dvec3(m.axis));
        const double c = std::abs(glm::dot(a, nn));
        if (c > kMaxAxisDotNormal) {
          auto vec = [](const glm::dvec3& v) {
            std::ostringstream ss;
            ss.precision(4);
            ss << "[" << v.x << ", " << v.y << ", " << v.z << "]";
            return ss.str();
          };
          std::ostringstream dot;
          dot.precision(6);
          dot << c;
          JsonContext ctx{file_, material_label(int(tri.material)), base_dir_};
          ctx.fail(field->second, "axis " + vec(a) + " is perpendicular to the sheet (along the normal " +
                                      vec(nn) + " of triangle " + std::to_string(t - r.first) + " of " +
                                      r.label + ", |axis · normal| = " + dot.str() +
                                      " > 0.999); give an axis that lies in the sheet's plane");
        }
      }
    }
  }

  // ---- camera filters ----------------------------------------------------------------------
  // STOKES_camera of every camera in the file (used or not, so typos surface at once).
  void convert_camera_filters() {
    camera_filters_.resize(model_.cameras.size());
    camera_sensors_.resize(model_.cameras.size());
    camera_responses_.resize(model_.cameras.size());
    camera_lenses_.resize(model_.cameras.size());
    for (size_t i = 0; i < model_.cameras.size(); ++i) {
      const tg::Camera& gc = model_.cameras[i];
      const json exts = parse_ext(gc.extensions_json_string);
      if (!exts.contains("STOKES_camera")) continue;
      JsonContext ctx{file_, quoted_name("camera", gc.name, int(i)), base_dir_, nullptr, &scene_.input_files};
      json ext = exts["STOKES_camera"];
      if (ext.is_object()) {  // sensor and response: scene/stokes_sensor.h; the rest: the filters
        for (auto it = ext.begin(); it != ext.end(); ++it)
          if (it.key() != "filters" && it.key() != "sensor" && it.key() != "response" &&
              it.key() != "aperture_radius" && it.key() != "focus_distance")
            ctx.fail("STOKES_camera." + printable_token(it.key()),
                     "unknown parameter (known: filters, sensor, response, aperture_radius, focus_distance)");
        if (ext.contains("sensor")) camera_sensors_[i] = parse_stokes_sensor(ext["sensor"], ctx);
        if (ext.contains("response")) camera_responses_[i] = parse_stokes_response(ext["response"], ctx);
        camera_lenses_[i] = parse_stokes_lens(ext, ctx);  // the thin lens: scene/stokes_lens.h
        ext.erase("sensor");
        ext.erase("response");
        ext.erase("aperture_radius");
        ext.erase("focus_distance");
      }
      camera_filters_[i] = parse_stokes_camera(ext, ctx);
    }
  }

  // ---- environment -------------------------------------------------------------------------
  void read_environment() {
    const json exts = parse_ext(model_.extensions_json_string);
    if (!exts.contains("STOKES_environment")) return;
    JsonContext ctx{file_, "", base_dir_, nullptr, &scene_.input_files};
    const json& env = exts["STOKES_environment"];
    if (env.is_object() && (env.contains("image") || env.contains("sky"))) {  // scene/environment_image.h
      scene_.environment_image = env.contains("sky") ? parse_environment_sky(env, ctx) : parse_environment_image(env, ctx);
      scene_.environment = scene_.environment_image->mean;
      return;
    }
    scene_.environment = parse_stokes_environment(env, ctx);
  }

  // ---- nodes -------------------------------------------------------------------------------
  // Instances are counted before anything is expanded: a node graph that is a DAG places a
  // mesh once per path from a root, which a few kilobytes can make 2^60. The traversal is
  // iterative (a chain of 10^5 nested nodes is fine) and refuses cycles.
  void traverse_default_scene() {
    std::vector<int> roots;
    if (model_.scenes.empty()) {
      std::vector<char> is_child(model_.nodes.size(), 0);
      for (const auto& n : model_.nodes)
        for (int c : n.children)
          if (c >= 0 && size_t(c) < is_child.size()) is_child[size_t(c)] = 1;
      for (size_t i = 0; i < model_.nodes.size(); ++i)
        if (!is_child[i]) roots.push_back(int(i));
      if (!roots.empty()) warn("no scenes in the file: using every root node");
      if (roots.empty() && !model_.nodes.empty())
        fail("no scenes in the file and every node is a child (cycle in the node hierarchy)");
    } else {
      int s = model_.defaultScene < 0 ? 0 : model_.defaultScene;
      if (size_t(s) >= model_.scenes.size())
        fail("scene " + std::to_string(s) + " is out of range (" + std::to_string(model_.scenes.size()) +
             " scenes)");
      roots = model_.scenes[size_t(s)].nodes;
    }
    const size_t n_nodes = model_.nodes.size();
    for (int r : roots)
      if (r < 0 || size_t(r) >= n_nodes)
        fail("node " + std::to_string(r) + " is out of range (" + std::to_string(n_nodes) + " nodes)");

    // Depth-first order with an explicit stack; a child still on the stack is a cycle.
    std::vector<uint8_t> state(n_nodes, 0);  // 0 unseen, 1 on the stack, 2 done
    std::vector<int> post;
    struct Frame {
      int node;
      size_t next_child;
    };
    std::vector<Frame> stack;
    for (int r : roots) {
      if (state[size_t(r)]) continue;
      state[size_t(r)] = 1;
      stack.push_back({r, 0});
      while (!stack.empty()) {
        Frame& f = stack.back();
        const std::vector<int>& children = model_.nodes[size_t(f.node)].children;
        if (f.next_child < children.size()) {
          const int c = children[f.next_child++];
          if (c < 0 || size_t(c) >= n_nodes)
            fail(node_label(f.node) + ": child " + std::to_string(c) + " is out of range (" +
                 std::to_string(n_nodes) + " nodes)");
          if (state[size_t(c)] == 1)
            fail(node_label(c) + " is its own ancestor (cycle in the node hierarchy, through " +
                 node_label(f.node) + ")");
          if (state[size_t(c)] == 0) {
            state[size_t(c)] = 1;
            stack.push_back({c, 0});
          }
        } else {
          state[size_t(f.node)] = 2;
          post.push_back(f.node);
          stack.pop_back();
        }
      }
    }

    // Instances of each node: the number of paths to it from the roots (reverse post-order
    // visits parents before children), saturating.
    std::vector<uint64_t> instances(n_nodes, 0);
    for (int r : roots) instances[size_t(r)] = saturating_add(instances[size_t(r)], 1);
    for (auto it = post.rbegin(); it != post.rend(); ++it)
      for (int c : model_.nodes[size_t(*it)].children)
        instances[size_t(c)] = saturating_add(instances[size_t(c)], instances[size_t(*it)]);
    std::vector<uint64_t> mesh_triangles(model_.meshes.size(), std::numeric_limits<uint64_t>::max());
    uint64_t triangles = 0, node_instances = 0;
    for (int n : post) {
      if (!instances[size_t(n)]) continue;
      node_instances = saturating_add(node_instances, instances[size_t(n)]);
      const int mesh = model_.nodes[size_t(n)].mesh;
      if (mesh < 0) continue;
      if (size_t(mesh) >= model_.meshes.size())
        fail(node_label(n) + ": mesh " + std::to_string(mesh) + " is out of range (" +
             std::to_string(model_.meshes.size()) + " meshes)");
      uint64_t& t = mesh_triangles[size_t(mesh)];
      if (t == std::numeric_limits<uint64_t>::max()) t = triangle_count(mesh);
      triangles = saturating_add(triangles, saturating_mul(t, instances[size_t(n)]));
    }
    if (triangles > options_.max_triangles)
      fail("the scene has " + count_text(triangles) + " triangles after instancing (meshes times the nodes "
           "that place them), more than the limit of " + std::to_string(options_.max_triangles) +
           "; stokes render/info --max-triangles N raises it");
    const uint64_t max_nodes = std::max<uint64_t>(kMinMaxNodeInstances, options_.max_triangles);
    if (node_instances > max_nodes)
      fail("the node hierarchy places " + count_text(node_instances) + " node instances, more than the limit of " +
           std::to_string(max_nodes) + " (the larger of 2^24 and --max-triangles)");

    // Expand, in the order of a recursive pre-order visit.
    struct Item {
      int node;
      glm::dmat4 parent;
    };
    std::vector<Item> todo;
    for (auto r = roots.rbegin(); r != roots.rend(); ++r) todo.push_back({*r, glm::dmat4(1.0)});
    while (!todo.empty()) {
      const Item item = todo.back();
      todo.pop_back();
      const glm::dmat4 world = visit(item.node, item.parent);
      const std::vector<int>& children = model_.nodes[size_t(item.node)].children;
      for (size_t k = children.size(); k-- > 0;) todo.push_back({children[k], world});
    }
  }

  std::string node_label(int index) const {
    return quoted_name("node", model_.nodes[size_t(index)].name, index);
  }

  // Triangles one instance of mesh `m` adds (its accessors checked on the way).
  uint64_t triangle_count(int m) const {
    const tg::Mesh& mesh = model_.meshes[size_t(m)];
    uint64_t total = 0;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tg::Primitive& prim = mesh.primitives[p];
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          mode != TINYGLTF_MODE_TRIANGLE_FAN)
        continue;
      const std::string label = quoted_name("mesh", mesh.name, m) + " primitive " + std::to_string(p);
      size_t n = 0;
      if (prim.indices >= 0) {
        n = accessor(prim.indices, label + " indices", TINYGLTF_TYPE_SCALAR,
                     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                     false)
                .count;
      } else {
        auto it = prim.attributes.find("POSITION");
        if (it == prim.attributes.end()) fail(label + ": has no POSITION attribute");
        n = accessor(it->second, label + " POSITION", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT}, false)
                .count;
      }
      total = saturating_add(total, mode == TINYGLTF_MODE_TRIANGLES ? n / 3 : n >= 3 ? n - 2 : 0);
    }
    return total;
  }

  glm::dmat4 local_matrix(const tg::Node& n, int index) const {
    if (!n.matrix.empty()) {
      if (n.matrix.size() != 16) fail(quoted_name("node", n.name, index) + ": matrix must have 16 numbers");
      glm::dmat4 m;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[size_t(c * 4 + r)];  // column-major
      return m;
    }
    glm::dmat4 t(1.0), s(1.0), r(1.0);
    if (!n.translation.empty()) {
      if (n.translation.size() != 3)
        fail(quoted_name("node", n.name, index) + ": translation must have 3 numbers");
      t[3] = glm::dvec4(n.translation[0], n.translation[1], n.translation[2], 1.0);
    }
    if (!n.rotation.empty()) {
      if (n.rotation.size() != 4) fail(quoted_name("node", n.name, index) + ": rotation must have 4 numbers");
      r = quaternion_matrix(n.rotation[0], n.rotation[1], n.rotation[2], n.rotation[3]);
    }
    if (!n.scale.empty()) {
      if (n.scale.size() != 3) fail(quoted_name("node", n.name, index) + ": scale must have 3 numbers");
      s[0][0] = n.scale[0];
      s[1][1] = n.scale[1];
      s[2][2] = n.scale[2];
    }
    return t * r * s;
  }

  // One node instance: its mesh, camera and light; returns its world matrix.
  glm::dmat4 visit(int index, const glm::dmat4& parent) {
    const tg::Node& n = model_.nodes[size_t(index)];
    const glm::dmat4 world = parent * local_matrix(n, index);
    const std::string label = quoted_name("node", n.name, index);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(world[c][r]) || std::fabs(world[c][r]) > kMaxFloat)
          fail(label + ": its world transform (the product of its and its ancestors' transforms) is not "
                       "finite in single precision");

    if (n.mesh >= 0) {
      if (size_t(n.mesh) >= model_.meshes.size())
        fail(label + ": mesh " + std::to_string(n.mesh) + " is out of range (" +
             std::to_string(model_.meshes.size()) + " meshes)");
      const tg::Mesh& mesh = model_.meshes[size_t(n.mesh)];
      for (size_t p = 0; p < mesh.primitives.size(); ++p) {
        const std::string prim_label =
            quoted_name("mesh", mesh.name, n.mesh) + " primitive " + std::to_string(p);
        const size_t first = scene_.triangles.size();
        add_primitive(mesh.primitives[p], prim_label, label, world);
        primitive_ranges_.push_back({first, scene_.triangles.size(), prim_label + " in " + label});
      }
    }
    if (n.skin >= 0) warn(label + ": skinning is ignored (the mesh is used in its bind pose)");
    if (n.camera >= 0) {
      if (size_t(n.camera) >= model_.cameras.size())
        fail(label + ": camera " + std::to_string(n.camera) + " is out of range (" +
             std::to_string(model_.cameras.size()) + " cameras)");
      cameras_.push_back({index, n.camera, world});
    }
    const json exts = parse_ext(n.extensions_json_string);
    if (exts.contains("KHR_lights_punctual")) {
      const json& l = exts["KHR_lights_punctual"];
      if (!l.is_object() || !l.contains("light") || !l["light"].is_number_integer())
        fail(label + ": extensions.KHR_lights_punctual.light must be a light index");
      add_light(l["light"].get<long long>(), n, label, world);
    }
    return world;
  }

  // ---- geometry ----------------------------------------------------------------------------
  AccessorView accessor(int index, const std::string& what, int type,
                        std::initializer_list<int> component_types, bool integer_must_be_normalized) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
      fail(what + ": accessor " + std::to_string(index) + " is out of range (" +
           std::to_string(model_.accessors.size()) + " accessors)");
    const tg::Accessor& a = model_.accessors[size_t(index)];
    const std::string label = what + ": accessor " + std::to_string(index);
    if (a.sparse.isSparse) fail(label + ": sparse accessors are not supported");
    if (a.type != type)
      fail(label + " has the wrong type (expected " +
           (type == TINYGLTF_TYPE_SCALAR ? "SCALAR"
            : type == TINYGLTF_TYPE_VEC2 ? "VEC2"
            : type == TINYGLTF_TYPE_VEC4 ? "VEC4"
                                         : "VEC3") +
           ")");
    if (std::find(component_types.begin(), component_types.end(), a.componentType) == component_types.end())
      fail(label + ": component type " + component_type_name(a.componentType) + " is not allowed here");
    if (integer_must_be_normalized && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !a.normalized)
      fail(label + ": integer components must be normalized here");
    if (a.bufferView < 0 || size_t(a.bufferView) >= model_.bufferViews.size())
      fail(label + ": bufferView " + std::to_string(a.bufferView) + " is missing or out of range");
    const tg::BufferView& bv = model_.bufferViews[size_t(a.bufferView)];
    if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size())
      fail(label + ": buffer " + std::to_string(bv.buffer) + " is out of range");
    const tg::Buffer& buf = model_.buffers[size_t(bv.buffer)];
    if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
      fail(label + ": bufferView " + std::to_string(a.bufferView) + " (offset " +
           std::to_string(bv.byteOffset) + ", length " + std::to_string(bv.byteLength) +
           ") is out of range of buffer " + std::to_string(bv.buffer) + " (" +
           std::to_string(buf.data.size()) + " bytes)");
    const int stride = a.ByteStride(bv);
    if (stride <= 0) fail(label + ": invalid byte stride");
    const size_t comp_size = size_t(tg::GetComponentSizeInBytes(uint32_t(a.componentType)));
    const size_t ncomp = size_t(tg::GetNumComponentsInType(uint32_t(a.type)));
    const size_t elem = comp_size * ncomp;
    if (a.count > 0) {
      const size_t need = a.byteOffset + size_t(stride) * (a.count - 1) + elem;
      if (a.byteOffset > bv.byteLength || need > bv.byteLength ||
          (a.count - 1) > (std::numeric_limits<size_t>::max() - elem - a.byteOffset) / size_t(stride))
        fail(label + ": " + std::to_string(a.count) + " elements from offset " +
             std::to_string(a.byteOffset) + " are out of range of bufferView " +
             std::to_string(a.bufferView) + " (" + std::to_string(bv.byteLength) + " bytes)");
    }
    AccessorView v;
    v.base = buf.data.data() + bv.byteOffset + a.byteOffset;
    v.stride = size_t(stride);
    v.count = a.count;
    v.component_type = a.componentType;
    v.components = int(ncomp);
    v.normalized = a.normalized;
    return v;
  }

  void add_primitive(const tg::Primitive& prim, const std::string& label, const std::string& node,
                     const glm::dmat4& world) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE || mode == TINYGLTF_MODE_LINE_LOOP ||
        mode == TINYGLTF_MODE_LINE_STRIP) {
      warn(label + ": points and lines are not rendered; primitive skipped");
      return;
    }
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN)
      fail(label + ": unknown primitive mode " + std::to_string(mode));
    if (!prim.targets.empty()) warn(label + ": morph targets are ignored");

    auto attr = [&](const char* name) {
      auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    const int pos_index = attr("POSITION");
    if (pos_index < 0) fail(label + ": has no POSITION attribute");
    const AccessorView pos =
        accessor(pos_index, label + " POSITION", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT}, false);
    const size_t n = pos.count;
    std::optional<AccessorView> nrm, uv, uv1, col, tan;
    if (int i = attr("NORMAL"); i >= 0) {
      nrm = accessor(i, label + " NORMAL", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT}, false);
      if (nrm->count != n)
        fail(label + ": NORMAL has " + std::to_string(nrm->count) + " elements but POSITION has " +
             std::to_string(n));
    }
    if (int i = attr("TEXCOORD_0"); i >= 0) {
      uv = accessor(i, label + " TEXCOORD_0", TINYGLTF_TYPE_VEC2,
                    {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                    true);
      if (uv->count != n)
        fail(label + ": TEXCOORD_0 has " + std::to_string(uv->count) + " elements but POSITION has " +
             std::to_string(n));
    }
    if (int i = attr("TEXCOORD_1"); i >= 0) {
      uv1 = accessor(i, label + " TEXCOORD_1", TINYGLTF_TYPE_VEC2,
                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                     true);
      if (uv1->count != n)
        fail(label + ": TEXCOORD_1 has " + std::to_string(uv1->count) + " elements but POSITION has " +
             std::to_string(n));
    }

    if (int i = attr("TANGENT"); i >= 0 && attr("NORMAL") >= 0) {  // (without NORMAL: flat normals, generated tangents)
      tan = accessor(i, label + " TANGENT", TINYGLTF_TYPE_VEC4, {TINYGLTF_COMPONENT_TYPE_FLOAT}, false);
      if (tan->count != n)
        fail(label + ": TANGENT has " + std::to_string(tan->count) + " elements but POSITION has " +
             std::to_string(n));
    }
    if (int i = attr("COLOR_0"); i >= 0) {
      // VEC3 or VEC4; float, or normalized unsigned byte / short
      const int type = i < int(model_.accessors.size()) && model_.accessors[size_t(i)].type == TINYGLTF_TYPE_VEC3
                           ? TINYGLTF_TYPE_VEC3
                           : TINYGLTF_TYPE_VEC4;
      col = accessor(i, label + " COLOR_0", type,
                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                     true);
      if (col->count != n)
        fail(label + ": COLOR_0 has " + std::to_string(col->count) + " elements but POSITION has " +
             std::to_string(n));
    }

    // Vertex indices in drawing order.
    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
      const AccessorView ia =
          accessor(prim.indices, label + " indices", TINYGLTF_TYPE_SCALAR,
                   {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                   false);
      idx.resize(ia.count);
      for (size_t i = 0; i < ia.count; ++i) {
        idx[i] = ia.index(i);
        if (idx[i] >= n)
          fail(label + ": index " + std::to_string(idx[i]) + " (element " + std::to_string(i) +
               " of accessor " + std::to_string(prim.indices) + ") is out of range (" + std::to_string(n) +
               " vertices)");
      }
    } else {
      idx.resize(n);
      for (size_t i = 0; i < n; ++i) idx[i] = uint32_t(i);
    }

    std::vector<std::array<uint32_t, 3>> tris;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (idx.size() % 3 != 0)
        warn(label + ": " + std::to_string(idx.size()) + " vertices is not a multiple of 3; the last " +
             std::to_string(idx.size() % 3) + " are ignored");
      for (size_t i = 0; i + 2 < idx.size(); i += 3) tris.push_back({idx[i], idx[i + 1], idx[i + 2]});
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 0; i + 2 < idx.size(); ++i)
        tris.push_back({idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]});
    } else {  // fan
      for (size_t i = 0; i + 2 < idx.size(); ++i) tris.push_back({idx[i + 1], idx[i + 2], idx[0]});
    }

    uint32_t material;
    if (prim.material < 0) {
      material = default_material();
    } else {
      if (size_t(prim.material) >= model_.materials.size())
        fail(label + ": material " + std::to_string(prim.material) + " is out of range (" +
             std::to_string(model_.materials.size()) + " materials)");
      material = uint32_t(prim.material);
    }

    const glm::dmat3 m3(world);
    const double det = glm::determinant(m3);
    const glm::dmat3 normal_matrix = det != 0.0 ? glm::transpose(glm::inverse(m3)) : m3;
    const bool flip = det < 0.0;
    auto world_pos = [&](uint32_t i) {
      const glm::dvec3 p(world * glm::dvec4(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2), 1.0));
      if (!(std::fabs(p.x) <= kMaxCoordinate && std::fabs(p.y) <= kMaxCoordinate &&
            std::fabs(p.z) <= kMaxCoordinate))
        fail(label + " in " + node + ": vertex " + std::to_string(i) +
             " lies beyond +-1e18 in world space (or is not finite)");
      return p;
    };
    auto texcoord = [&](uint32_t i) {
      return uv ? glm::vec2(float(uv->get(i, 0)), float(uv->get(i, 1))) : glm::vec2(0.0f);
    };
    // TEXCOORD_1: kept once any primitive has it, (0, 0) for the vertices of those without
    if (uv1 && scene_.texcoords1.size() < scene_.positions.size())
      scene_.texcoords1.resize(scene_.positions.size(), glm::vec2(0.0f));
    auto push_texcoord1 = [&](uint32_t i) {
      if (!scene_.texcoords1.empty() || uv1)
        scene_.texcoords1.push_back(uv1 ? glm::vec2(float(uv1->get(i, 0)), float(uv1->get(i, 1))) : glm::vec2(0.0f));
    };

    // TANGENT: kept once any primitive has it, w = 0 (none) where none
    if (tan && scene_.tangents.size() < scene_.positions.size())
      scene_.tangents.resize(scene_.positions.size(), glm::vec4(0.0f));
    auto push_tangent = [&](uint32_t i) {
      if (scene_.tangents.empty() && !tan) return;
      glm::vec4 t(0.0f);
      if (tan) {
        const glm::dvec3 d = m3 * glm::dvec3(tan->get(i, 0), tan->get(i, 1), tan->get(i, 2));
        const double w = tan->get(i, 3) < 0.0 ? -1.0 : 1.0;
        if (glm::length(d) > 0.0 && std::isfinite(glm::length(d)))
          t = glm::vec4(glm::vec3(glm::normalize(d)), float(flip ? -w : w));
      }
      scene_.tangents.push_back(t);
    };
    // COLOR_0: kept once any primitive has it, white where none; linear, clamped to [0, 1]
    if (col && scene_.colors.size() < scene_.positions.size())
      scene_.colors.resize(scene_.positions.size(), glm::vec4(1.0f));
    auto push_color = [&](uint32_t i) {
      if (scene_.colors.empty() && !col) return;
      glm::vec4 c(1.0f);
      if (col)
        for (int k = 0; k < col->components; ++k) {
          const double v = col->get(i, k);
          c[k] = std::isfinite(v) ? float(std::clamp(v, 0.0, 1.0)) : 0.0f;
        }
      scene_.colors.push_back(c);
    };

    if (scene_.positions.size() + (nrm ? n : 3 * tris.size()) > std::numeric_limits<uint32_t>::max())
      fail(label + ": the scene has more than 2^32 vertices");
    const uint32_t base = uint32_t(scene_.positions.size());
    if (nrm) {
      // Shared vertices with the file's shading normals.
      for (uint32_t i = 0; i < n; ++i) {
        scene_.positions.push_back(glm::vec3(world_pos(i)));
        glm::dvec3 nn = normal_matrix * glm::dvec3(nrm->get(i, 0), nrm->get(i, 1), nrm->get(i, 2));
        scene_.normals.push_back(safe_normalize(nn, glm::vec3(0.0f, 0.0f, 1.0f)));
        scene_.texcoords.push_back(texcoord(i));
        push_texcoord1(i);
        push_color(i);
        push_tangent(i);
      }
      for (auto t : tris) {
        if (flip) std::swap(t[1], t[2]);
        scene_.triangles.push_back({{base + t[0], base + t[1], base + t[2]}, material});
      }
    } else {
      // No normals in the file: flat shading, three vertices per triangle with its face normal.
      for (auto t : tris) {
        if (flip) std::swap(t[1], t[2]);
        const glm::dvec3 p0 = world_pos(t[0]), p1 = world_pos(t[1]), p2 = world_pos(t[2]);
        const glm::vec3 fn = safe_normalize(glm::cross(p1 - p0, p2 - p0), glm::vec3(0.0f, 0.0f, 1.0f));
        const uint32_t v0 = uint32_t(scene_.positions.size());
        const glm::dvec3 ps[3] = {p0, p1, p2};
        for (int k = 0; k < 3; ++k) {
          scene_.positions.push_back(glm::vec3(ps[k]));
          scene_.normals.push_back(fn);
          scene_.texcoords.push_back(texcoord(t[size_t(k)]));
          push_texcoord1(t[size_t(k)]);
          push_color(t[size_t(k)]);
          push_tangent(t[size_t(k)]);
        }
        scene_.triangles.push_back({{v0, v0 + 1, v0 + 2}, material});
      }
    }
  }

  // ---- lights ------------------------------------------------------------------------------
  void add_light(long long light_index, const tg::Node& node, const std::string& node_label,
                 const glm::dmat4& world) {
    if (light_index < 0 || size_t(light_index) >= model_.lights.size())
      fail(node_label + ": KHR_lights_punctual light " + std::to_string(light_index) + " is out of range (" +
           std::to_string(model_.lights.size()) + " lights)");
    const tg::Light& gl = model_.lights[size_t(light_index)];
    const std::string label = quoted_name("KHR_lights_punctual light", gl.name, int(light_index));
    PunctualLight l;
    l.name = !gl.name.empty() ? gl.name : node.name;
    if (gl.type == "point")
      l.type = LightType::kPoint;
    else if (gl.type == "spot")
      l.type = LightType::kSpot;
    else if (gl.type == "directional")
      l.type = LightType::kDirectional;
    else
      fail(label + ": type: unknown light type '" + printable_token(gl.type) + "' (known: point, spot, directional)");
    Vec3d colour{1.0, 1.0, 1.0};
    if (!gl.color.empty()) {
      if (gl.color.size() != 3) fail(label + ": color: expected 3 numbers");
      for (int c = 0; c < 3; ++c) {
        colour[size_t(c)] = gl.color[size_t(c)];
        if (!std::isfinite(colour[size_t(c)]) || colour[size_t(c)] < 0.0)
          fail(label + ": color: components must be finite and >= 0");
      }
    }
    if (!std::isfinite(gl.intensity) || gl.intensity < 0.0)
      fail(label + ": intensity: must be finite and >= 0");
    if (!std::isfinite(gl.range) || gl.range < 0.0)
      fail(label + ": range: must be finite and >= 0 (0: infinite)");
    l.emission = photometric_to_radiometric(colour, gl.intensity);
    if (!(l.emission.max_value() <= kMaxSpectralValue))
      fail(label + ": intensity: " + std::to_string(gl.intensity) + " gives a spectral radiometric value of " +
           std::to_string(l.emission.max_value()) + ", more than the limit of 1e+30");
    l.range = float(gl.range);
    if (l.type == LightType::kSpot) {
      const double inner = gl.spot.innerConeAngle, outer = gl.spot.outerConeAngle;
      if (!(inner >= 0.0) || !(outer > 0.0) || inner >= outer || outer > kPi / 2 + 1e-9)
        fail(label + ": spot: cone angles need 0 <= innerConeAngle < outerConeAngle <= pi/2");
      l.inner_cone = float(inner);
      l.outer_cone = float(outer);
    }
    const glm::dvec3 at(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
    if (!(std::fabs(at.x) <= kMaxCoordinate && std::fabs(at.y) <= kMaxCoordinate &&
          std::fabs(at.z) <= kMaxCoordinate))
      fail(label + " in " + node_label + ": position beyond +-1e18 in world space");
    l.position = glm::vec3(at);
    l.direction =
        safe_normalize(glm::dmat3(world) * glm::dvec3(0.0, 0.0, -1.0), glm::vec3(0.0f, 0.0f, -1.0f));
    scene_.lights.push_back(l);
  }

  // ---- camera ------------------------------------------------------------------------------
  std::string camera_label(const CameraInstance& ci) const {
    const auto& cam = model_.cameras[size_t(ci.camera)];
    const auto& node = model_.nodes[size_t(ci.node)];
    std::string s = "'" + (cam.name.empty() ? "camera " + std::to_string(ci.camera) : printable_token(cam.name)) + "'";
    if (!node.name.empty()) s += " (node '" + printable_token(node.name) + "')";
    return s;
  }

  Camera make_camera(const CameraInstance& ci) const {
    const tg::Camera& gc = model_.cameras[size_t(ci.camera)];
    const tg::Node& node = model_.nodes[size_t(ci.node)];
    Camera c;
    c.name = !gc.name.empty() ? gc.name : node.name;
    c.from_file = true;
    const glm::dmat3 m3(ci.world);
    const std::string who = "camera " + camera_label(ci);
    const glm::dvec3 at(ci.world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
    if (!(std::fabs(at.x) <= kMaxCoordinate && std::fabs(at.y) <= kMaxCoordinate &&
          std::fabs(at.z) <= kMaxCoordinate))
      fail(who + ": position beyond +-1e18 in world space (or not finite)");
    c.position = glm::vec3(at);
    // A singular transform (a zero scale, an all-zero matrix) gives no viewing direction.
    const double det = glm::determinant(m3);
    const glm::dvec3 f_raw = m3 * glm::dvec3(0.0, 0.0, -1.0), u_raw = m3 * glm::dvec3(0.0, 1.0, 0.0);
    const double fl = glm::length(f_raw), ul = glm::length(u_raw);
    if (!std::isfinite(det) || det == 0.0 || !(fl > 0.0) || !(ul > 0.0) || !std::isfinite(fl) || !std::isfinite(ul))
      fail(who + ": its world transform is singular or not finite (a zero scale or matrix?); a camera needs "
                 "an invertible transform");
    const glm::dvec3 f = f_raw / fl;
    glm::dvec3 u = u_raw / ul;
    u = u - glm::dot(u, f) * f;
    if (!(glm::length(u) > 1e-9))
      fail(who + ": its world transform is singular (the up and viewing directions are parallel)");
    u = glm::normalize(u);
    c.forward = glm::vec3(f);
    c.up = glm::vec3(u);
    c.right = glm::vec3(glm::cross(f, u));
    c.filters = camera_filters_[size_t(ci.camera)];
    c.sensor = camera_sensors_[size_t(ci.camera)];
    c.response = camera_responses_[size_t(ci.camera)];
    c.aperture_radius = camera_lenses_[size_t(ci.camera)].aperture_radius;
    c.focus_distance = camera_lenses_[size_t(ci.camera)].focus_distance;
    if (gc.type == "orthographic") return orthographic_camera(ci, std::move(c));
    const auto& p = gc.perspective;
    if (!(p.yfov >= kMinYfov) || !(p.yfov <= kPi - kMinYfov))
      fail(who + ": perspective.yfov must lie in [1e-4, pi - 1e-4] radians, got " + std::to_string(p.yfov));
    c.yfov = float(p.yfov);
    const json& given = top("cameras")[size_t(ci.camera)].value("perspective", json::object());
    if (given.contains("aspectRatio") && !(p.aspectRatio >= kMinAspect && p.aspectRatio <= kMaxAspect))
      fail(who + ": perspective.aspectRatio must lie in [1e-4, 1e4], got " + given["aspectRatio"].dump());
    if (given.contains("znear") && !(p.znear > 0.0 && p.znear <= kMaxCoordinate))
      fail(who + ": perspective.znear must lie in (0, 1e18], got " + given["znear"].dump());
    if (given.contains("zfar") && !(p.zfar > p.znear))
      fail(who + ": perspective.zfar must be greater than znear, got " + given["zfar"].dump());
    c.aspect_ratio = p.aspectRatio > 0.0 ? float(p.aspectRatio) : 0.0f;
    c.znear = p.znear > 0.0 ? float(p.znear) : 0.0f;
    return c;
  }

  // glTF's orthographic camera: xmag and ymag, half the view's width and height in metres
  // (both required, > 0); the rays run along -Z of the node from its xy-plane.
  Camera orthographic_camera(const CameraInstance& ci, Camera c) const {
    const std::string who = "camera " + camera_label(ci);
    const json& given = top("cameras")[size_t(ci.camera)].value("orthographic", json::object());
    const auto& o = model_.cameras[size_t(ci.camera)].orthographic;
    for (const char* k : {"xmag", "ymag"}) {
      if (!given.contains(k)) fail(who + ": orthographic." + k + " is missing (required: half the view's extent in metres)");
      const double v = given[k].get<double>();
      if (!(v > 0.0 && v <= kMaxCoordinate))
        fail(who + ": orthographic." + k + " must lie in (0, 1e18] metres, got " + given[k].dump());
    }
    const double aspect = o.xmag / o.ymag;
    if (!(aspect >= kMinAspect && aspect <= kMaxAspect))
      fail(who + ": orthographic xmag / ymag must lie in [1e-4, 1e4], got " + std::to_string(aspect));
    if (given.contains("znear") && !(o.znear >= 0.0 && o.znear <= kMaxCoordinate))
      fail(who + ": orthographic.znear must lie in [0, 1e18], got " + given["znear"].dump());
    if (given.contains("zfar") && !(o.zfar > o.znear))
      fail(who + ": orthographic.zfar must be greater than znear, got " + given["zfar"].dump());
    c.projection = CameraProjection::kOrthographic;
    c.ymag = float(o.ymag);
    c.aspect_ratio = float(aspect);
    c.znear = float(o.znear);
    return c;
  }

  // The camera of a scene without one: from the +Z side looking down -Z (glTF's front view,
  // +Y up) at the centre of the bounding box, with a 40° vertical field of view, as close as
  // the box allows: its nearest face (z = hi.z) spans kFramingFill of the image's width or
  // height, whichever is limiting, so the whole box lies inside the image.
  Camera framing_camera() const {
    Bounds3 b = scene_.bounds();
    glm::dvec3 centre(0.0), half(0.0);
    if (!b.empty()) {
      centre = 0.5 * (glm::dvec3(b.lo) + glm::dvec3(b.hi));
      half = 0.5 * (glm::dvec3(b.hi) - glm::dvec3(b.lo));
    }
    const double aspect = options_.default_aspect > 0.0f ? double(options_.default_aspect) : 1.0;
    const double tan_v = std::tan(0.5 * kFramingYfov), tan_h = tan_v * aspect;
    constexpr double kFramingFill = 0.9;
    double across = std::max(half.x / tan_h, half.y / tan_v) / kFramingFill;
    // a box without width or height (a point, a line along z): as if it were a unit sphere
    if (!(across > 0.0)) across = 1.0 / std::sin(std::atan(std::min(tan_v, tan_h)));
    const double distance = half.z + across;
    Camera c;
    c.name = "default";
    c.position = glm::vec3(centre + glm::dvec3(0.0, 0.0, distance));
    c.forward = glm::vec3(0.0f, 0.0f, -1.0f);
    c.up = glm::vec3(0.0f, 1.0f, 0.0f);
    c.right = glm::vec3(1.0f, 0.0f, 0.0f);
    c.yfov = float(kFramingYfov);
    c.aspect_ratio = float(aspect);
    c.znear = 0.0f;
    c.from_file = false;
    return c;
  }

  void choose_camera() {
    for (const auto& ci : cameras_) {  // every camera placed is checked
      (void)make_camera(ci);
      scene_.cameras_placed.push_back(camera_label(ci) + ", " + model_.cameras[size_t(ci.camera)].type);
    }
    if (!options_.camera_name.empty()) {
      for (const auto& ci : cameras_) {
        const auto& cam = model_.cameras[size_t(ci.camera)];
        const auto& node = model_.nodes[size_t(ci.node)];
        if (cam.name != options_.camera_name && node.name != options_.camera_name) continue;
        scene_.camera = make_camera(ci);
        return;
      }
      std::string list;
      for (const auto& ci : cameras_) list += (list.empty() ? "" : ", ") + camera_label(ci);
      fail("no camera named '" + options_.camera_name + "'; " +
           (list.empty() ? std::string("the scene has no cameras") : "available cameras: " + list));
    }
    if (!cameras_.empty()) {  // the first camera met in node order, perspective or orthographic
      scene_.camera = make_camera(cameras_.front());
      return;
    }
    scene_.camera = framing_camera();
  }

  fs::path path_;
  std::string file_;
  json doc_;  // the file's JSON, as pre-scanned
  struct AllowedFile {
    fs::path path;
    uint64_t limit;
  };
  std::map<std::string, AllowedFile> allowed_files_;  // what fs_read may read (check_uri)
  std::string image_error_;                            // set by load_image
  uint64_t image_pixels_ = 0;                          // pixels of the images decoded so far
  fs::path base_dir_;
  LoadOptions options_;
  tg::Model model_;
  Scene scene_;
  std::map<int, int> image_to_texture_;
  int default_material_ = -1;
  std::vector<CameraInstance> cameras_;
  std::vector<std::vector<CameraFilter>> camera_filters_;  // per glTF camera (STOKES_camera)
  std::vector<CameraSensor> camera_sensors_;                   // per glTF camera (STOKES_camera.sensor)
  std::vector<std::optional<CameraResponse>> camera_responses_;  // per glTF camera (STOKES_camera.response)
  std::vector<CameraLens> camera_lenses_;  // per glTF camera (STOKES_camera.aperture_radius, focus_distance)
  std::map<int, std::string> axis_field_;                  // polarizer/retarder material -> its axis field
  struct PrimitiveRange {
    size_t first, end;  // scene_.triangles [first, end)
    std::string label;  // "mesh 'm' (index 0) primitive 0 in node 'n' (index 1)"
  };
  std::vector<PrimitiveRange> primitive_ranges_;
};

}  // namespace

Scene load_gltf(const std::filesystem::path& path, const LoadOptions& options) {
  // Bad input ends in an InputError naming the file, whatever fails underneath.
  try {
    return Loader(path, options).run();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw InputError(path.string() + ": out of host memory while loading the scene");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": malformed JSON value (" + printable_token(e.what(), 64) + ")");
  } catch (const std::exception& e) {
    throw InputError(path.string() + ": cannot load the scene (" + printable_token(e.what(), 64) + ")");
  }
}

}  // namespace stokes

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
#include "scene/stokes_material.h"
#include "scene/tinygltf_config.h"
#include "spectra/colour.h"
#include "spectra/spectrum.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
namespace tg = tinygltf;
using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFramingYfov = 40.0 * kPi / 180.0;  // vertical fov of the made-up camera
constexpr double kLumensPerWatt = 683.0;             // K_m, photopic luminous efficacy

// Extensions this loader understands; any other in extensionsRequired is an error.
const std::set<std::string>& supported_extensions() {
  static const std::set<std::string> s = {"KHR_lights_punctual", "KHR_materials_emissive_strength",
                                          "KHR_materials_ior",   "KHR_materials_transmission",
                                          "STOKES_material",     "STOKES_environment",
                                          "STOKES_camera"};
  return s;
}

std::string quoted_name(const std::string& kind, const std::string& name, int index) {
  if (name.empty()) return kind + " " + std::to_string(index);
  return kind + " '" + name + "' (index " + std::to_string(index) + ")";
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
    check_sheet_axes();
    choose_camera();
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(file_ + ": " + what); }
  void warn(const std::string& what) { scene_.warnings.push_back(file_ + ": " + what); }

  // ---- file ---------------------------------------------------------------------------------
  void read_model() {
    std::error_code ec;
    if (!fs::exists(path_, ec)) fail("file not found");
    if (fs::is_directory(path_, ec)) fail("is a directory, not a glTF file");
    bool glb = false;
    {
      std::ifstream in(path_, std::ios::binary);
      if (!in) fail("cannot open file");
      char magic[4] = {0, 0, 0, 0};
      glb = in.read(magic, 4) && std::memcmp(magic, "glTF", 4) == 0;
    }
    tg::TinyGLTF gltf;
    gltf.SetStoreOriginalJSONForExtrasAndExtensions(true);
    std::string err, warn_text;
    const bool ok = glb ? gltf.LoadBinaryFromFile(&model_, &err, &warn_text, file_)
                        : gltf.LoadASCIIFromFile(&model_, &err, &warn_text, file_);
    for (const auto& w : split_lines(warn_text)) warn(w);
    if (!ok) {
      std::string msg;
      for (const auto& l : split_lines(err)) msg += (msg.empty() ? "" : "; ") + l;
      fail(std::string(glb ? "cannot read binary glTF (.glb)" : "cannot read glTF") +
           (msg.empty() ? std::string() : ": " + msg));
    }
  }

  void check_extensions() {
    for (const auto& e : model_.extensionsRequired)
      if (!supported_extensions().count(e)) fail("required extension '" + e + "' is not supported");
    for (const auto& e : model_.extensionsUsed)
      if (!supported_extensions().count(e)) warn("extension '" + e + "' is not supported and is ignored");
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
    if (!std::isfinite(v)) ctx.fail(field, "must be finite");
    return v;
  }

  void convert_materials() {
    for (size_t i = 0; i < model_.materials.size(); ++i) scene_.materials.push_back(convert_material(int(i)));
  }

  Material convert_material(int index) {
    const tg::Material& gm = model_.materials[size_t(index)];
    JsonContext ctx{file_, material_label(index), base_dir_, &scene_.warnings};
    const json exts = parse_ext(gm.extensions_json_string);
    Material m;
    m.name = gm.name.empty() ? "material " + std::to_string(index) : gm.name;

    if (exts.contains("STOKES_material")) {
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
    if (strength < 0.0)
      ctx.fail("extensions.KHR_materials_emissive_strength.emissiveStrength", "must not be negative");

    m.reflectance = rgb_reflectance_spectrum(base);
    m.roughness = perceptual * perceptual;
    if (pbr.baseColorTexture.index >= 0) {
      if (pbr.baseColorTexture.texCoord != 0)
        warn(ctx.object + ": baseColorTexture uses TEXCOORD_" +
             std::to_string(pbr.baseColorTexture.texCoord) + "; only TEXCOORD_0 is read");
      m.base_color_texture = texture_for(pbr.baseColorTexture.index, ctx.object);
    }
    std::vector<std::string> ignored;
    if (pbr.metallicRoughnessTexture.index >= 0) ignored.push_back("metallicRoughnessTexture");
    if (gm.normalTexture.index >= 0) ignored.push_back("normalTexture");
    if (gm.occlusionTexture.index >= 0) ignored.push_back("occlusionTexture");
    if (gm.emissiveTexture.index >= 0) ignored.push_back("emissiveTexture");
    if (!ignored.empty()) {
      std::string list;
      for (const auto& s : ignored) list += (list.empty() ? "" : ", ") + s;
      warn(ctx.object + ": ignored textures: " + list);
    }
    if (gm.alphaMode != "OPAQUE")
      warn(ctx.object + ": alphaMode " + gm.alphaMode + " is ignored (rendered opaque)");

    if (transmission > 0.0) {
      if (ior <= 0.0) ctx.fail("extensions.KHR_materials_ior.ior", "must be > 0 for a transmissive material");
      m.type = MaterialType::kDielectric;
      m.ior_model = IorModel::kConstant;
      m.ior = ior;
    } else if (metallic >= 0.5) {
      m.type = MaterialType::kConductor;
      ComplexIor c = artist_friendly_metal(m.reflectance, m.reflectance);
      m.eta = c.eta;
      m.k = c.k;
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
        m.emissive = m.emission.max_value() > 0.0;
        m.two_sided = gm.doubleSided;
      }
    } else if (!gm.emissiveFactor.empty()) {
      ctx.fail("emissiveFactor", "expected 3 numbers");
    }
    return m;
  }

  int texture_for(int texture_index, const std::string& owner) {
    if (texture_index < 0 || size_t(texture_index) >= model_.textures.size())
      fail(owner + ": baseColorTexture.index " + std::to_string(texture_index) + " is out of range (" +
           std::to_string(model_.textures.size()) + " textures)");
    const int source = model_.textures[size_t(texture_index)].source;
    if (source < 0 || size_t(source) >= model_.images.size())
      fail(owner + ": baseColorTexture: texture " + std::to_string(texture_index) + " has no image source");
    auto cached = image_to_texture_.find(source);
    if (cached != image_to_texture_.end()) return cached->second;
    const tg::Image& img = model_.images[size_t(source)];
    const size_t bytes = img.bits == 16 ? 2 : 1;
    if (img.width <= 0 || img.height <= 0 || img.component < 1 || img.component > 4 ||
        (img.bits != 8 && img.bits != 16) ||
        img.image.size() < size_t(img.width) * size_t(img.height) * size_t(img.component) * bytes) {
      fail(owner + ": baseColorTexture: image " + std::to_string(source) +
           (img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? std::string() : " ('" + img.uri + "')") +
           " could not be loaded or decoded (8- or 16-bit PNG/JPEG/BMP/... that stb_image reads)");
    }
    Texture t;
    t.name = !img.name.empty()
                 ? img.name
                 : (!img.uri.empty() && img.uri.rfind("data:", 0) != 0 ? img.uri
                                                                       : "image " + std::to_string(source));
    t.width = img.width;
    t.height = img.height;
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
    for (size_t i = 0; i < model_.cameras.size(); ++i) {
      const tg::Camera& gc = model_.cameras[i];
      const json exts = parse_ext(gc.extensions_json_string);
      if (!exts.contains("STOKES_camera")) continue;
      JsonContext ctx{file_, quoted_name("camera", gc.name, int(i)), base_dir_};
      camera_filters_[i] = parse_stokes_camera(exts["STOKES_camera"], ctx);
    }
  }

  // ---- environment -------------------------------------------------------------------------
  void read_environment() {
    const json exts = parse_ext(model_.extensions_json_string);
    if (!exts.contains("STOKES_environment")) return;
    JsonContext ctx{file_, "", base_dir_};
    scene_.environment = parse_stokes_environment(exts["STOKES_environment"], ctx);
  }

  // ---- nodes -------------------------------------------------------------------------------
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
    } else {
      int s = model_.defaultScene < 0 ? 0 : model_.defaultScene;
      if (size_t(s) >= model_.scenes.size())
        fail("scene " + std::to_string(s) + " is out of range (" + std::to_string(model_.scenes.size()) +
             " scenes)");
      roots = model_.scenes[size_t(s)].nodes;
    }
    on_path_.assign(model_.nodes.size(), 0);
    for (int r : roots) visit(r, glm::dmat4(1.0));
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

  void visit(int index, const glm::dmat4& parent) {
    if (index < 0 || size_t(index) >= model_.nodes.size())
      fail("node " + std::to_string(index) + " is out of range (" + std::to_string(model_.nodes.size()) +
           " nodes)");
    if (on_path_[size_t(index)])
      fail("node " + std::to_string(index) + " is its own ancestor (cycle in the node hierarchy)");
    on_path_[size_t(index)] = 1;
    const tg::Node& n = model_.nodes[size_t(index)];
    const glm::dmat4 world = parent * local_matrix(n, index);
    const std::string label = quoted_name("node", n.name, index);

    if (n.mesh >= 0) {
      if (size_t(n.mesh) >= model_.meshes.size())
        fail(label + ": mesh " + std::to_string(n.mesh) + " is out of range (" +
             std::to_string(model_.meshes.size()) + " meshes)");
      const tg::Mesh& mesh = model_.meshes[size_t(n.mesh)];
      for (size_t p = 0; p < mesh.primitives.size(); ++p) {
        const std::string prim_label =
            quoted_name("mesh", mesh.name, n.mesh) + " primitive " + std::to_string(p);
        const size_t first = scene_.triangles.size();
        add_primitive(mesh.primitives[p], prim_label, world);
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
    for (int c : n.children) visit(c, world);
    on_path_[size_t(index)] = 0;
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

  void add_primitive(const tg::Primitive& prim, const std::string& label, const glm::dmat4& world) {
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
    std::optional<AccessorView> nrm, uv;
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
      return glm::dvec3(world * glm::dvec4(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2), 1.0));
    };
    auto texcoord = [&](uint32_t i) {
      return uv ? glm::vec2(float(uv->get(i, 0)), float(uv->get(i, 1))) : glm::vec2(0.0f);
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
      fail(label + ": type: unknown light type '" + gl.type + "' (known: point, spot, directional)");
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
    l.range = float(gl.range);
    if (l.type == LightType::kSpot) {
      const double inner = gl.spot.innerConeAngle, outer = gl.spot.outerConeAngle;
      if (!(inner >= 0.0) || !(outer > 0.0) || inner >= outer || outer > kPi / 2 + 1e-9)
        fail(label + ": spot: cone angles need 0 <= innerConeAngle < outerConeAngle <= pi/2");
      l.inner_cone = float(inner);
      l.outer_cone = float(outer);
    }
    l.position = glm::vec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
    l.direction =
        safe_normalize(glm::dmat3(world) * glm::dvec3(0.0, 0.0, -1.0), glm::vec3(0.0f, 0.0f, -1.0f));
    scene_.lights.push_back(l);
  }

  // ---- camera ------------------------------------------------------------------------------
  std::string camera_label(const CameraInstance& ci) const {
    const auto& cam = model_.cameras[size_t(ci.camera)];
    const auto& node = model_.nodes[size_t(ci.node)];
    std::string s = "'" + (cam.name.empty() ? "camera " + std::to_string(ci.camera) : cam.name) + "'";
    if (!node.name.empty()) s += " (node '" + node.name + "')";
    return s;
  }

  Camera make_camera(const CameraInstance& ci) const {
    const tg::Camera& gc = model_.cameras[size_t(ci.camera)];
    const tg::Node& node = model_.nodes[size_t(ci.node)];
    Camera c;
    c.name = !gc.name.empty() ? gc.name : node.name;
    c.from_file = true;
    const glm::dmat3 m3(ci.world);
    c.position = glm::vec3(ci.world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
    const glm::dvec3 f = glm::normalize(m3 * glm::dvec3(0.0, 0.0, -1.0));
    glm::dvec3 u = m3 * glm::dvec3(0.0, 1.0, 0.0);
    u = glm::normalize(u - glm::dot(u, f) * f);
    c.forward = glm::vec3(f);
    c.up = glm::vec3(u);
    c.right = glm::vec3(glm::cross(f, u));
    const auto& p = gc.perspective;
    if (!(p.yfov > 0.0) || !(p.yfov < kPi)) fail("camera " + camera_label(ci) + ": yfov must lie in (0, pi)");
    c.yfov = float(p.yfov);
    c.aspect_ratio = p.aspectRatio > 0.0 ? float(p.aspectRatio) : 0.0f;
    c.znear = p.znear > 0.0 ? float(p.znear) : 0.0f;
    c.filters = camera_filters_[size_t(ci.camera)];
    return c;
  }

  Camera framing_camera() const {
    Bounds3 b = scene_.bounds();
    glm::dvec3 centre(0.0);
    double radius = 1.0;
    if (!b.empty()) {
      centre = 0.5 * (glm::dvec3(b.lo) + glm::dvec3(b.hi));
      radius = 0.5 * glm::length(glm::dvec3(b.hi) - glm::dvec3(b.lo));
      if (!(radius > 0.0)) radius = 1.0;
    }
    const double aspect = options_.default_aspect > 0.0f ? double(options_.default_aspect) : 1.0;
    const double half_v = 0.5 * kFramingYfov;
    const double half_h = std::atan(std::tan(half_v) * aspect);
    const double distance = radius / std::sin(std::min(half_v, half_h));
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
    if (!options_.camera_name.empty()) {
      for (const auto& ci : cameras_) {
        const auto& cam = model_.cameras[size_t(ci.camera)];
        const auto& node = model_.nodes[size_t(ci.node)];
        if (cam.name != options_.camera_name && node.name != options_.camera_name) continue;
        if (cam.type != "perspective")
          fail("camera " + camera_label(ci) + ": orthographic cameras are not supported");
        scene_.camera = make_camera(ci);
        return;
      }
      std::string list;
      for (const auto& ci : cameras_) list += (list.empty() ? "" : ", ") + camera_label(ci);
      fail("no camera named '" + options_.camera_name + "'; " +
           (list.empty() ? std::string("the scene has no cameras") : "available cameras: " + list));
    }
    for (const auto& ci : cameras_) {
      if (model_.cameras[size_t(ci.camera)].type == "perspective") {
        scene_.camera = make_camera(ci);
        return;
      }
      warn("camera " + camera_label(ci) + ": orthographic cameras are not supported; skipped");
    }
    scene_.camera = framing_camera();
  }

  fs::path path_;
  std::string file_;
  fs::path base_dir_;
  LoadOptions options_;
  tg::Model model_;
  Scene scene_;
  std::map<int, int> image_to_texture_;
  int default_material_ = -1;
  std::vector<char> on_path_;
  std::vector<CameraInstance> cameras_;
  std::vector<std::vector<CameraFilter>> camera_filters_;  // per glTF camera (STOKES_camera)
  std::map<int, std::string> axis_field_;                  // polarizer/retarder material -> its axis field
  struct PrimitiveRange {
    size_t first, end;  // scene_.triangles [first, end)
    std::string label;  // "mesh 'm' (index 0) primitive 0 in node 'n' (index 1)"
  };
  std::vector<PrimitiveRange> primitive_ranges_;
};

}  // namespace

Scene load_gltf(const std::filesystem::path& path, const LoadOptions& options) {
  return Loader(path, options).run();
}

}  // namespace stokes

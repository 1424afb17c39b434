#include "render/texture_tables.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <climits>
#include <map>
#include <tuple>

#include "scene/tangent_space.h"
#include "spectra/colour.h"

namespace stokes {
namespace {

// "'a', 'b' and 3 more" for a warning (the names quoted already).
std::string name_list(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < 5; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 5) s += " and " + std::to_string(names.size() - 5) + " more";
  return s;
}

// Up to 16 levels (level 0: 8192 x 8192 at most, 2^26 pixels, needs 14)
constexpr int kMaxLevels = 16;
// The levels after level 0 in DeviceTexture::flags (kernels/texture.h: TEXTURE_LEVELS)
constexpr int TEXTURE_LEVELS_SHIFT = 8;

// The uplift of a block of linear RGBA texels (4 floats each) into (c0, c1, c2, alpha):
// few distinct colours (charts, checkers, flat-coloured atlases) each fitted exactly, once;
// many (photographs) through the coefficient grid of fit_sigmoid_polynomials.
void uplift_block(const std::vector<float>& rgba, float* out) {
  const size_t n = rgba.size() / 4;
  constexpr size_t kExactColours = 1024;
  std::map<std::array<float, 3>, SigmoidPolynomial> exact;
  for (size_t i = 0; i < n && exact.size() <= kExactColours; ++i)
    exact.emplace(std::array<float, 3>{rgba[i * 4], rgba[i * 4 + 1], rgba[i * 4 + 2]}, SigmoidPolynomial{});
  if (exact.size() <= kExactColours) {
    for (auto& [rgb, p] : exact) p = fit_sigmoid_polynomial({double(rgb[0]), double(rgb[1]), double(rgb[2])});
    for (size_t i = 0; i < n; ++i) {
      const SigmoidPolynomial& p = exact.at(std::array<float, 3>{rgba[i * 4], rgba[i * 4 + 1], rgba[i * 4 + 2]});
      out[i * 4] = float(p.c0);
      out[i * 4 + 1] = float(p.c1);
      out[i * 4 + 2] = float(p.c2);
      out[i * 4 + 3] = rgba[i * 4 + 3];
    }
    return;
  }
  constexpr size_t kChunk = 1 << 16;
  std::vector<Vec3d> rgb;
  for (size_t b = 0; b < n; b += kChunk) {
    const size_t e = std::min(n, b + kChunk);
    rgb.resize(e - b);
    for (size_t i = b; i < e; ++i) rgb[i - b] = {double(rgba[i * 4]), double(rgba[i * 4 + 1]), double(rgba[i * 4 + 2])};
    const std::vector<SigmoidPolynomial> p = fit_sigmoid_polynomials(rgb);
    for (size_t i = b; i < e; ++i) {
      out[i * 4] = float(p[i - b].c0);
      out[i * 4 + 1] = float(p[i - b].c1);
      out[i * 4 + 2] = float(p[i - b].c2);
      out[i * 4 + 3] = rgba[i * 4 + 3];
    }
  }
}

uint32_t wrap_id(TextureWrap w) {
  switch (w) {
    case TextureWrap::kClampToEdge: return TEXTURE_WRAP_CLAMP;
    case TextureWrap::kMirroredRepeat: return TEXTURE_WRAP_MIRROR;
    default: return TEXTURE_WRAP_REPEAT;
  }
}

// The device record of a texture block at texel `offset` read with sampler `ts`:
// `levels` mip levels (1: level 0 only); TEXCOORD_1 only where the scene has it.
DeviceTexture texture_record(const Texture& tex, const TextureSampling& ts, int offset, int levels,
                             bool has_texcoord1) {
  DeviceTexture d{};
  d.offset = offset;
  d.width = tex.width;
  d.height = tex.height;
  d.texcoord = ts.texcoord == 1 && has_texcoord1 ? 1 : 0;
  d.wrap_s = wrap_id(ts.wrap_s);
  d.wrap_t = wrap_id(ts.wrap_t);
  d.flags = (ts.nearest ? TEXTURE_FLAG_NEAREST : 0u) | (uint32_t(levels - 1) << TEXTURE_LEVELS_SHIFT);
  for (int k = 0; k < 6; ++k) d.transform[k] = ts.transform[size_t(k)];
  return d;
}


// A data texture's texel value: the raw channel in [0, 1], the image's sRGB decoding
// (Texture::rgba is linear) undone.
double raw_channel(float v) {
  const double c = std::clamp(double(v), 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

// Appends a level-0 block of tex's texels to the texel table, each float4 made by
// fill(raw channels r, g, b, out) from the texel's raw channels; returns its first texel.
template <class Fill>
int raw_block(const Texture& tex, std::vector<float>& texels, Fill fill) {
  const size_t n = size_t(tex.width) * size_t(tex.height), at = texels.size();
  texels.resize(at + n * 4);
  for (size_t i = 0; i < n; ++i)
    fill(raw_channel(tex.rgba[i * 4]), raw_channel(tex.rgba[i * 4 + 1]), raw_channel(tex.rgba[i * 4 + 2]),
         &texels[at + i * 4]);
  return int(at / 4);
}

}  // namespace

TextureTables build_texture_tables(const Scene& scene) {
  static_assert(sizeof(DeviceTexture) == 64, "DeviceTexture must match the kernels' layout");
  const auto t0 = std::chrono::steady_clock::now();
  TextureTables t;
  t.material_texture.assign(scene.materials.size(), -1);
  // (texture, factor) -> its texel block, shared by the records that differ only in sampling
  std::map<std::tuple<int, double, double, double, double>, int> blocks;
  std::map<int, int> block_levels;  // a block's mip levels (level 0 included)
  // The block of scene texture `ti` times `factor` (linear RGBA), made on first use: its
  // first texel, its levels in *levels; -1 when the table would exceed 2^31 texels.
  auto mip_block = [&](int ti, const std::array<double, 4>& factor, int* levels) {
    const Texture& tex = scene.textures[size_t(ti)];
    const auto key = std::make_tuple(ti, factor[0], factor[1], factor[2], factor[3]);
    if (auto it = blocks.find(key); it != blocks.end()) {
      *levels = block_levels[it->second];
      return it->second;
    }
    const size_t n = size_t(tex.width) * size_t(tex.height);
    if (t.texels.size() / 4 + n + n / 3 + kMaxLevels > size_t(INT_MAX)) return -1;  // with its mip levels
    const int offset = int(t.texels.size() / 4);
    blocks[key] = offset;
    // level 0: the texels times the factor (linear RGBA), then the mip levels, each box-
    // filtered from the one before (2 x 2 texels, the last row or column repeated for an
    // odd size) down to 1 x 1, all uplifted and stored one after the other
    std::vector<float> level(tex.rgba.size());
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 4; ++k) level[i * 4 + size_t(k)] = float(double(tex.rgba[i * 4 + size_t(k)]) * factor[size_t(k)]);
    int w = tex.width, h = tex.height;
    *levels = 0;
    for (;;) {
      const size_t at = t.texels.size();
      t.texels.resize(at + level.size());
      uplift_block(level, &t.texels[at]);
      ++*levels;
      if ((w == 1 && h == 1) || *levels == kMaxLevels) break;
      const int nw = std::max(1, w / 2), nh = std::max(1, h / 2);
      std::vector<float> next(size_t(nw) * size_t(nh) * 4);
      for (int y = 0; y < nh; ++y)
        for (int x = 0; x < nw; ++x)
          for (int k = 0; k < 4; ++k) {
            float sum = 0.0f;
            for (int dy = 0; dy < 2; ++dy)
              for (int dx = 0; dx < 2; ++dx)
                sum += level[(size_t(std::min(2 * y + dy, h - 1)) * size_t(w) + size_t(std::min(2 * x + dx, w - 1))) * 4 + size_t(k)];
            next[(size_t(y) * size_t(nw) + size_t(x)) * 4 + size_t(k)] = 0.25f * sum;
          }
      level.swap(next);
      w = nw;
      h = nh;
    }
    block_levels[offset] = *levels;
    return offset;
  };
  std::vector<std::string> not_diffuse, no_texcoord1;
  for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
    const Material& m = scene.materials[mi];
    if (m.base_color_texture < 0 || size_t(m.base_color_texture) >= scene.textures.size()) continue;
    const std::string name = m.name.empty() ? "#" + std::to_string(mi) : m.name;
    if (m.type != MaterialType::kDiffuse && !m.metal_from_base_color) {  // a glTF metal's: material_textures.h
      not_diffuse.push_back("'" + name + "' (" + material_type_name(m.type) + ")");
      // the colour is not rendered; an alpha mask still reads the texture's alpha
      if (!m.alpha_mask || m.type == MaterialType::kFluorescent) continue;
    }
    const Texture& tex = scene.textures[size_t(m.base_color_texture)];
    if (tex.width <= 0 || tex.height <= 0 || tex.rgba.size() < size_t(tex.width) * size_t(tex.height) * 4) {
      t.warnings.push_back("texture '" + tex.name + "' has no texels: the base colour texture of material '" + name +
                           "' is not rendered (it uses its baseColorFactor only)");
      continue;
    }
    const TextureSampling& ts = m.base_color_sampling;
    int levels = 1;
    const int offset = mip_block(m.base_color_texture, m.base_color_factor, &levels);
    if (offset < 0) {
      t.warnings.push_back("the texel table would exceed 2^31 texels: the base colour texture of material '" +
                           name + "' is not rendered (it uses its baseColorFactor only)");
      continue;
    }
    const bool has_texcoord1 = scene.texcoords1.size() >= scene.positions.size();
    if (ts.texcoord == 1 && !has_texcoord1) no_texcoord1.push_back("'" + name + "'");
    const DeviceTexture d = texture_record(tex, ts, offset, levels, has_texcoord1);
    t.material_texture[mi] = int(t.records.size());
    t.records.push_back(d);
    t.uses.push_back({m.base_color_texture, name});
  }
  // STOKES_material reflectance_texture: the blocks as base colour textures' (factor 1: the
  // kernel multiplies the reflectance row's spectrum by the texels'), a record per material
  t.material_reflectance.assign(scene.materials.size(), -1);
  for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
    const Material& m = scene.materials[mi];
    if (m.reflectance_texture < 0 || size_t(m.reflectance_texture) >= scene.textures.size()) continue;
    if (m.type != MaterialType::kDiffuse && m.type != MaterialType::kPlastic && m.type != MaterialType::kFluorescent)
      continue;  // (the parser takes it for these only)
    const std::string name = m.name.empty() ? "#" + std::to_string(mi) : m.name;
    const Texture& tex = scene.textures[size_t(m.reflectance_texture)];
    int levels = 1;
    const int offset = tex.width <= 0 || tex.height <= 0 || tex.rgba.size() < size_t(tex.width) * size_t(tex.height) * 4
                           ? -1
                           : mip_block(m.reflectance_texture, {{1.0, 1.0, 1.0, 1.0}}, &levels);
    if (offset < 0) {
      t.warnings.push_back("texture '" + tex.name + "': the reflectance texture of material '" + name +
                           "' is not rendered (its reflectance applies untextured)");
      continue;
    }
    const bool has_texcoord1 = scene.texcoords1.size() >= scene.positions.size();
    if (m.reflectance_sampling.texcoord == 1 && !has_texcoord1) no_texcoord1.push_back("'" + name + "'");
    t.material_reflectance[mi] = int(t.records.size());
    t.records.push_back(texture_record(tex, m.reflectance_sampling, offset, levels, has_texcoord1));
    t.uses.push_back({m.reflectance_texture, name, "reflectance"});
  }
  // emissiveTexture: a level-0 block of the texels' uplift (factor 1: the emission spectrum
  // holds emissiveFactor), one per texture, and a record per emissive material
  t.material_emission.assign(scene.materials.size(), -1);
  std::map<int, int> emission_blocks;
  for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
    const Material& m = scene.materials[mi];
    if (!m.emissive || m.emissive_texture < 0 || size_t(m.emissive_texture) >= scene.textures.size()) continue;
    const std::string name = m.name.empty() ? "#" + std::to_string(mi) : m.name;
    const Texture& tex = scene.textures[size_t(m.emissive_texture)];
    const size_t n = size_t(tex.width) * size_t(tex.height);
    if (tex.width <= 0 || tex.height <= 0 || tex.rgba.size() < n * 4 || t.texels.size() / 4 + n > size_t(INT_MAX)) {
      t.warnings.push_back("texture '" + tex.name + "': the emissive texture of material '" + name +
                           "' is not rendered (it emits its emissiveFactor only)");
      continue;
    }
    auto it = emission_blocks.find(m.emissive_texture);
    if (it == emission_blocks.end()) {
      const size_t at = t.texels.size();
      t.texels.resize(at + n * 4);
      uplift_block(std::vector<float>(tex.rgba.begin(), tex.rgba.begin() + std::ptrdiff_t(n * 4)), &t.texels[at]);
      it = emission_blocks.emplace(m.emissive_texture, int(at / 4)).first;
    }
    const DeviceTexture d = texture_record(tex, m.emissive_sampling, it->second, /*levels=*/1,
                                           scene.texcoords1.size() >= scene.positions.size());
    t.material_emission[mi] = int(t.records.size());
    t.records.push_back(d);
    t.uses.push_back({m.emissive_texture, name, "emission"});
  }
  // normalTexture: a level-0 block of tangent-space normals per (texture, scale): the raw
  // texel values (the image's sRGB decoding undone), 2 v - 1, x and y times the scale
  t.material_normal.assign(scene.materials.size(), -1);
  std::map<std::pair<int, double>, int> normal_blocks;
  for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
    const Material& m = scene.materials[mi];
    if (m.normal_texture < 0 || size_t(m.normal_texture) >= scene.textures.size()) continue;
    const std::string name = m.name.empty() ? "#" + std::to_string(mi) : m.name;
    const Texture& tex = scene.textures[size_t(m.normal_texture)];
    const size_t n = size_t(tex.width) * size_t(tex.height);
    if (tex.width <= 0 || tex.height <= 0 || tex.rgba.size() < n * 4 || t.texels.size() / 4 + n > size_t(INT_MAX)) {
      t.warnings.push_back("texture '" + tex.name + "': the normal texture of material '" + name + "' is not rendered");
      continue;
    }
    const auto key = std::make_pair(m.normal_texture, m.normal_scale);
    auto it = normal_blocks.find(key);
    if (it == normal_blocks.end()) {
      const double scale = m.normal_scale;
      const int at = raw_block(tex, t.texels, [scale](double r, double g, double b, float* out) {
        out[0] = float((2.0 * r - 1.0) * scale);
        out[1] = float((2.0 * g - 1.0) * scale);
        out[2] = float(2.0 * b - 1.0);
        out[3] = 0.0f;
      });
      it = normal_blocks.emplace(key, at).first;
    }
    const DeviceTexture d = texture_record(tex, m.normal_sampling, it->second, /*levels=*/1,
                                           scene.texcoords1.size() >= scene.positions.size());
    t.material_normal[mi] = int(t.records.size());
    t.records.push_back(d);
    t.uses.push_back({m.normal_texture, name, "normal map"});
  }
  // roughness textures (glTF metallicRoughnessTexture, STOKES_material roughness_texture): a
  // level-0 block per texture of its raw channels (the image's sRGB decoding undone: the data
  // are linear), (B, G, 0, 0): metallic and roughness (kernels/material_textures.h)
  t.material_roughness.assign(scene.materials.size(), -1);
  std::map<int, int> roughness_blocks;
  for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
    const Material& m = scene.materials[mi];
    if (m.roughness_texture < 0 || size_t(m.roughness_texture) >= scene.textures.size()) continue;
    // read by the GGX lobes only (a glTF material of metallicFactor < 0.5 is diffuse everywhere)
    if (m.type != MaterialType::kConductor && m.type != MaterialType::kDielectric && m.type != MaterialType::kPlastic)
      continue;
    const std::string name = m.name.empty() ? "#" + std::to_string(mi) : m.name;
    const Texture& tex = scene.textures[size_t(m.roughness_texture)];
    const size_t n = size_t(tex.width) * size_t(tex.height);
    if (tex.width <= 0 || tex.height <= 0 || tex.rgba.size() < n * 4 || t.texels.size() / 4 + n > size_t(INT_MAX)) {
      t.warnings.push_back("texture '" + tex.name + "': the " +
                           (m.roughness_perceptual ? "metallic-roughness" : "roughness") +
                           " texture of material '" + name + "' is not rendered");
      continue;
    }
    auto it = roughness_blocks.find(m.roughness_texture);
    if (it == roughness_blocks.end()) {
      const int at = raw_block(tex, t.texels, [](double, double g, double b, float* out) {
        out[0] = float(b);  // metallic
        out[1] = float(g);  // roughness
        out[2] = out[3] = 0.0f;
      });
      it = roughness_blocks.emplace(m.roughness_texture, at).first;
    }
    const DeviceTexture d = texture_record(tex, m.roughness_sampling, it->second, /*levels=*/1,
                                           scene.texcoords1.size() >= scene.positions.size());
    t.material_roughness[mi] = int(t.records.size());
    t.records.push_back(d);
    t.uses.push_back({m.roughness_texture, name, m.roughness_perceptual ? "metallic-roughness" : "roughness"});
  }
  // tangents for the normal maps: the file's TANGENT, else MikkTSpace's, which the loader
  // generates (scene/tangent_space.h: add_generated_tangents, which also splits the vertices
  // that mirrored UV islands share); for a scene that did not come through it, generated
  // here without the split (a shared vertex keeps its unmirrored corners' tangent)
  if (!normal_blocks.empty()) {
    const size_t nv = scene.positions.size();
    t.tangents.assign(nv * 4, 0.0f);
    for (size_t i = 0; i < nv && i < scene.tangents.size(); ++i)
      for (int k = 0; k < 4; ++k) t.tangents[i * 4 + size_t(k)] = scene.tangents[i][k];
    const SceneTangentInput in = scene_tangent_input(scene);
    if (!in.triangles.empty()) {
      std::vector<std::array<uint32_t, 3>> tris;
      for (uint32_t i : in.triangles) tris.push_back(scene.triangles[i].v);
      const GeneratedTangents g = generate_tangents(scene.positions.data(), scene.normals.data(), in.set->data(), nv, tris);
      for (const auto& tr : tris)
        for (uint32_t v : tr)
          if (v < nv && t.tangents[v * 4 + 3] == 0.0f)
            for (int k = 0; k < 4; ++k) t.tangents[v * 4 + size_t(k)] = g.tangents[v][k];
    }
  }
  // COLOR_0: every vertex's colour uplifted (exactly for at most 1024 distinct colours)
  if (!scene.colors.empty()) {
    std::vector<float> rgba(scene.positions.size() * 4, 1.0f);
    for (size_t i = 0; i < scene.colors.size() && i < scene.positions.size(); ++i)
      for (int k = 0; k < 3; ++k) rgba[i * 4 + size_t(k)] = scene.colors[i][k];
    t.vertex_colors.resize(rgba.size());
    uplift_block(rgba, t.vertex_colors.data());
    for (size_t i = 0; i < scene.positions.size(); ++i) t.vertex_colors[i * 4 + 3] = 0.0f;
    // the materials that do not render them: those of the triangles with a coloured vertex
    std::vector<bool> coloured(scene.materials.size(), false);
    for (const Triangle& tr : scene.triangles)
      for (uint32_t v : tr.v)
        if (v < scene.colors.size() && tr.material < coloured.size() &&
            (scene.colors[v].x != 1.0f || scene.colors[v].y != 1.0f || scene.colors[v].z != 1.0f))
          coloured[tr.material] = true;
    std::vector<std::string> names;
    for (size_t mi = 0; mi < scene.materials.size(); ++mi)
      if (coloured[mi] && scene.materials[mi].type != MaterialType::kDiffuse)
        names.push_back("'" + (scene.materials[mi].name.empty() ? "#" + std::to_string(mi) : scene.materials[mi].name) +
                        "' (" + material_type_name(scene.materials[mi].type) + ")");
    if (!names.empty())
      t.warnings.push_back("vertex colours (COLOR_0) are rendered on diffuse materials only: material" +
                           std::string(names.size() > 1 ? "s " : " ") + name_list(names) +
                           (names.size() > 1 ? " ignore them" : " ignores them"));
  }
  if (!not_diffuse.empty())
    t.warnings.push_back("base colour textures are rendered on diffuse materials and glTF metals only: material" +
                         std::string(not_diffuse.size() > 1 ? "s " : " ") + name_list(not_diffuse) +
                         (not_diffuse.size() > 1 ? " use their" : " uses its") + " baseColorFactor only");
  if (!no_texcoord1.empty())
    t.warnings.push_back("no primitive has TEXCOORD_1: material" + std::string(no_texcoord1.size() > 1 ? "s " : " ") +
                         name_list(no_texcoord1) + " read" + (no_texcoord1.size() > 1 ? "" : "s") +
                         " its base colour or reflectance texture with TEXCOORD_0");
  t.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

double emission_texture_mean(const Scene& scene, const Triangle& tri) {
  if (tri.material >= scene.materials.size()) return 1.0;
  const Material& m = scene.materials[tri.material];
  if (m.emissive_texture < 0 || size_t(m.emissive_texture) >= scene.textures.size()) return 1.0;
  const Texture& tex = scene.textures[size_t(m.emissive_texture)];
  if (tex.width <= 0 || tex.height <= 0 || tex.rgba.size() < size_t(tex.width) * size_t(tex.height) * 4) return 1.0;
  const TextureSampling& ts = m.emissive_sampling;
  const std::vector<glm::vec2>& tc =
      ts.texcoord == 1 && scene.texcoords1.size() >= scene.positions.size() ? scene.texcoords1 : scene.texcoords;
  if (tc.size() < scene.positions.size()) return 1.0;
  auto wrap = [](double u, TextureWrap w, int n) {
    int i = int(std::floor(std::isfinite(u) ? std::clamp(u, -1e6, 1e6) * n : 0.0));
    if (w == TextureWrap::kClampToEdge) return std::clamp(i, 0, n - 1);
    if (w == TextureWrap::kMirroredRepeat) {
      i = ((i % (2 * n)) + 2 * n) % (2 * n);
      return i < n ? i : 2 * n - 1 - i;
    }
    return ((i % n) + n) % n;
  };
  constexpr int kGrid = 16;
  double sum = 0.0;
  for (int a = 0; a < kGrid; ++a)
    for (int b = 0; b < kGrid; ++b) {  // stratified barycentrics (sampling.h's sample_triangle)
      const double su = std::sqrt((a + 0.5) / kGrid), b0 = 1.0 - su, b1 = (b + 0.5) / kGrid * su, b2 = 1.0 - b0 - b1;
      const glm::vec2 uv = float(b0) * tc[tri.v[0]] + float(b1) * tc[tri.v[1]] + float(b2) * tc[tri.v[2]];
      const std::array<float, 6>& t = ts.transform;
      const int x = wrap(t[0] * uv.x + t[1] * uv.y + t[2], ts.wrap_s, tex.width);
      const int y = wrap(t[3] * uv.x + t[4] * uv.y + t[5], ts.wrap_t, tex.height);
      const float* c = &tex.rgba[(size_t(y) * size_t(tex.width) + size_t(x)) * 4];
      sum += 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    }
  // a small floor: a triangle whose texels the grid misses is still chosen sometimes
  return std::max(sum / (kGrid * kGrid), 1e-3);
}

}  // namespace stokes

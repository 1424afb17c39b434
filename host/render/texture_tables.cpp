#include "render/texture_tables.h"

#include <chrono>
#include <climits>
#include <map>
#include <tuple>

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

Vec3d colour_of(const std::array<float, 3>& rgb, const std::array<double, 4>& factor) {
  return {double(rgb[0]) * factor[0], double(rgb[1]) * factor[1], double(rgb[2]) * factor[2]};
}

uint32_t wrap_id(TextureWrap w) {
  switch (w) {
    case TextureWrap::kClampToEdge: return TEXTURE_WRAP_CLAMP;
    case TextureWrap::kMirroredRepeat: return TEXTURE_WRAP_MIRROR;
    default: return TEXTURE_WRAP_REPEAT;
  }
}

}  // namespace

TextureTables build_texture_tables(const Scene& scene) {
  static_assert(sizeof(DeviceTexture) == 64, "DeviceTexture must match the kernels' layout");
  const auto t0 = std::chrono::steady_clock::now();
  TextureTables t;
  t.material_texture.assign(scene.materials.size(), -1);
  // (texture, factor) -> its texel block, shared by the records that differ only in sampling
  std::map<std::tuple<int, double, double, double>, int> blocks;
  std::vector<std::string> not_diffuse, no_texcoord1;
  for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
    const Material& m = scene.materials[mi];
    if (m.base_color_texture < 0 || size_t(m.base_color_texture) >= scene.textures.size()) continue;
    const std::string name = m.name.empty() ? "#" + std::to_string(mi) : m.name;
    if (m.type != MaterialType::kDiffuse) {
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
    const auto key = std::make_tuple(m.base_color_texture, m.base_color_factor[0], m.base_color_factor[1],
                                     m.base_color_factor[2]);
    int offset;
    if (auto it = blocks.find(key); it != blocks.end()) {
      offset = it->second;
    } else {
      const size_t n = size_t(tex.width) * size_t(tex.height);
      if (t.texels.size() / 4 + n > size_t(INT_MAX)) {
        t.warnings.push_back("the texel table would exceed 2^31 texels: the base colour texture of material '" +
                             name + "' is not rendered (it uses its baseColorFactor only)");
        continue;
      }
      offset = int(t.texels.size() / 4);
      blocks[key] = offset;
      t.texels.resize(t.texels.size() + 4 * n);
      auto colour = [&](size_t i) {
        Vec3d c;
        for (int k = 0; k < 3; ++k) c[size_t(k)] = double(tex.rgba[i * 4 + size_t(k)]) * m.base_color_factor[size_t(k)];
        return c;
      };
      // Few distinct colours (charts, checkers, flat-coloured atlases): each fitted exactly,
      // once. Many (photographs): the coefficient grid of fit_sigmoid_polynomials.
      constexpr size_t kExactColours = 1024;
      std::map<std::array<float, 3>, SigmoidPolynomial> exact;
      for (size_t i = 0; i < n && exact.size() <= kExactColours; ++i)
        exact.emplace(std::array<float, 3>{tex.rgba[i * 4], tex.rgba[i * 4 + 1], tex.rgba[i * 4 + 2]}, SigmoidPolynomial{});
      const bool few = exact.size() <= kExactColours;
      if (few)
        for (auto& [rgb, p] : exact) p = fit_sigmoid_polynomial(colour_of(rgb, m.base_color_factor));
      constexpr size_t kChunk = 1 << 16;
      std::vector<Vec3d> rgb;
      for (size_t b = 0; b < n && few; b += kChunk)
        for (size_t i = b; i < std::min(n, b + kChunk); ++i) {
          const SigmoidPolynomial& p =
              exact.at(std::array<float, 3>{tex.rgba[i * 4], tex.rgba[i * 4 + 1], tex.rgba[i * 4 + 2]});
          float* o = &t.texels[(size_t(offset) + i) * 4];
          o[0] = float(p.c0);
          o[1] = float(p.c1);
          o[2] = float(p.c2);
          o[3] = float(double(tex.rgba[i * 4 + 3]) * m.base_color_factor[3]);
        }
      for (size_t b = 0; b < n && !few; b += kChunk) {
        const size_t e = std::min(n, b + kChunk);
        rgb.resize(e - b);
        for (size_t i = b; i < e; ++i) rgb[i - b] = colour(i);
        const std::vector<SigmoidPolynomial> p = fit_sigmoid_polynomials(rgb);
        for (size_t i = b; i < e; ++i) {
          float* o = &t.texels[(size_t(offset) + i) * 4];
          o[0] = float(p[i - b].c0);
          o[1] = float(p[i - b].c1);
          o[2] = float(p[i - b].c2);
          o[3] = float(double(tex.rgba[i * 4 + 3]) * m.base_color_factor[3]);
        }
      }
    }
    DeviceTexture d{};
    d.offset = offset;
    d.width = tex.width;
    d.height = tex.height;
    d.texcoord = ts.texcoord;
    if (ts.texcoord == 1 && scene.texcoords1.size() < scene.positions.size()) {
      no_texcoord1.push_back("'" + name + "'");
      d.texcoord = 0;
    }
    d.wrap_s = wrap_id(ts.wrap_s);
    d.wrap_t = wrap_id(ts.wrap_t);
    d.flags = ts.nearest ? TEXTURE_FLAG_NEAREST : 0u;
    for (int k = 0; k < 6; ++k) d.transform[k] = ts.transform[size_t(k)];
    t.material_texture[mi] = int(t.records.size());
    t.records.push_back(d);
    t.uses.push_back({m.base_color_texture, name});
  }
  if (!not_diffuse.empty())
    t.warnings.push_back("base colour textures are rendered on diffuse materials only: material" +
                         std::string(not_diffuse.size() > 1 ? "s " : " ") + name_list(not_diffuse) +
                         (not_diffuse.size() > 1 ? " use their" : " uses its") + " baseColorFactor only");
  if (!no_texcoord1.empty())
    t.warnings.push_back("no primitive has TEXCOORD_1: material" + std::string(no_texcoord1.size() > 1 ? "s " : " ") +
                         name_list(no_texcoord1) + " read" + (no_texcoord1.size() > 1 ? "" : "s") +
                         " its base colour texture with TEXCOORD_0");
  t.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

}  // namespace stokes

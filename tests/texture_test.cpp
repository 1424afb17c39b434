// Base colour textures rendered on the device (kernels/texture.h, render/texture_tables.h),
// through real renders of glTF files written here: the texture furnace (a textured plane
// under a uniform environment reflects each texel's colour), the sampler's wrap modes and
// KHR_texture_transform against texel lookups computed by hand, and the uplift's colour.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/texture_tables.h"
#include "scene/gltf_loader.h"
#include "spectra/colour.h"
#include "support/gltf_writer.h"
#include "support/scene_builder.h"
#include "support/texture_files.h"

namespace stokes {
namespace {

using namespace test;
using json = nlohmann::json;
namespace fs = std::filesystem;

fs::path temp_dir() { return scratch_dir("stokes_texture_test"); }

// One quad of a test scene: corners counter-clockwise seen from +z, their TEXCOORD_0 (and
// TEXCOORD_1 if any) and the material (glTF JSON) it uses.
struct Quad {
  std::array<glm::vec3, 4> p;
  std::array<glm::vec2, 4> uv;
  std::vector<glm::vec2> uv1;
  json material;
  // COLOR_0 if any: 3 or 4 components per corner (color_components), written as float
  // (5126) or normalized unsigned byte (5121) / short (5123), color_type
  std::vector<float> color;
  int color_components = 0, color_type = 5126;
  std::vector<glm::vec4> tangent;  // TANGENT if any, per corner
};

// The quad [xl, xr] × [yb, yt] of the plane z = 0, facing +z, its texture coordinates from
// lo at the top-left corner (xl, yt) to hi at the bottom-right (glTF: v grows downwards).
Quad plane_quad(float xl, float xr, float yb, float yt, float lo, float hi, json material) {
  Quad q;
  q.p = {glm::vec3(xl, yb, 0), glm::vec3(xr, yb, 0), glm::vec3(xr, yt, 0), glm::vec3(xl, yt, 0)};
  q.uv = {glm::vec2(lo, hi), glm::vec2(hi, hi), glm::vec2(hi, lo), glm::vec2(lo, lo)};
  q.material = std::move(material);
  return q;
}

// Writes scene.gltf (+ scene.bin) into dir: the quads, a camera at (0, 0, distance) looking
// down -z with the given yfov and aspect, a constant environment and, in `extensions`, more
// root extensions (KHR_lights_punctual's lights: a node for each, pointing down -z).
fs::path write_scene(const fs::path& dir, const std::vector<Quad>& quads, const json& images, const json& textures,
                     const json& samplers, float distance, float yfov, float aspect, const json& environment,
                     const json& extensions = json::object()) {
  GltfWriter g;
  json doc;
  doc["asset"] = {{"version", "2.0"}};
  doc["extensionsUsed"] = json::array({"KHR_texture_transform", "STOKES_environment"});
  json materials = json::array();
  for (const Quad& q : quads) {
    float pos[12], nrm[12], uv[8], uv1[8];
    for (int k = 0; k < 4; ++k) {
      for (int c = 0; c < 3; ++c) pos[k * 3 + c] = q.p[size_t(k)][c];
      nrm[k * 3] = 0, nrm[k * 3 + 1] = 0, nrm[k * 3 + 2] = 1;
      uv[k * 2] = q.uv[size_t(k)].x, uv[k * 2 + 1] = q.uv[size_t(k)].y;
      if (!q.uv1.empty()) uv1[k * 2] = q.uv1[size_t(k)].x, uv1[k * 2 + 1] = q.uv1[size_t(k)].y;
    }
    const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    json attrs;
    attrs["POSITION"] = g.add(pos, sizeof pos, 4, "VEC3", 5126);
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], pos[k * 3 + c]), hi[c] = std::max(hi[c], pos[k * 3 + c]);
    g.accessors.back()["min"] = {lo[0], lo[1], lo[2]};
    g.accessors.back()["max"] = {hi[0], hi[1], hi[2]};
    attrs["NORMAL"] = g.add(nrm, sizeof nrm, 4, "VEC3", 5126);
    attrs["TEXCOORD_0"] = g.add(uv, sizeof uv, 4, "VEC2", 5126);
    if (!q.uv1.empty()) attrs["TEXCOORD_1"] = g.add(uv1, sizeof uv1, 4, "VEC2", 5126);
    if (!q.tangent.empty()) attrs["TANGENT"] = g.add(q.tangent.data(), 16 * 4, 4, "VEC4", 5126);
    if (q.color_components > 0) {
      const char* type = q.color_components == 3 ? "VEC3" : "VEC4";
      if (q.color_type == 5126) {
        attrs["COLOR_0"] = g.add(q.color.data(), q.color.size() * sizeof(float), 4, type, 5126);
      } else if (q.color_type == 5121) {
        std::vector<unsigned char> c;
        for (float f : q.color) c.push_back((unsigned char)std::lround(f * 255.0f));
        attrs["COLOR_0"] = g.add(c.data(), c.size(), 4, type, 5121);
      } else {
        std::vector<uint16_t> c;
        for (float f : q.color) c.push_back((uint16_t)std::lround(f * 65535.0f));
        attrs["COLOR_0"] = g.add(c.data(), c.size() * 2, 4, type, 5123);
      }
      g.accessors.back()["normalized"] = q.color_type != 5126;
    }
    const int ind = g.add(idx, sizeof idx, 6, "SCALAR", 5123);
    materials.push_back(q.material);
    g.meshes.push_back({{"primitives", json::array({{{"attributes", attrs}, {"indices", ind}, {"material", materials.size() - 1}}})}});
    g.add_root({{"mesh", g.meshes.size() - 1}});
  }
  doc["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", yfov}, {"aspectRatio", aspect}, {"znear", 0.01}}}}});
  g.add_root({{"camera", 0}, {"translation", {0, 0, distance}}});
  doc["materials"] = materials;
  doc["images"] = images;
  doc["textures"] = textures;
  doc["samplers"] = samplers;
  doc["extensions"] = {{"STOKES_environment", environment}};
  for (const auto& [k, v] : extensions.items()) doc["extensions"][k] = v;
  if (extensions.contains("KHR_lights_punctual")) {
    doc["extensionsUsed"].push_back("KHR_lights_punctual");
    for (size_t i = 0; i < extensions["KHR_lights_punctual"]["lights"].size(); ++i)
      g.add_root({{"translation", {0, 0, 10}}, {"extensions", {{"KHR_lights_punctual", {{"light", i}}}}}});
  }
  return g.write(dir, doc);
}

json diffuse_textured(int texture, const json& extra = json::object()) {
  json info = {{"index", texture}};
  info.update(extra);
  return {{"pbrMetallicRoughness", {{"baseColorTexture", info}, {"metallicFactor", 0.0}}}};
}

// The ray through a point (px, py) of the image (pixels, from the top-left) of the scene
// camera at (0, 0, d) looking down -z (generate.h: yfov vertical, +x right, +y up), where
// it meets z = 0.
glm::vec2 plane_point(double px, double py, int w, int h, float d, float yfov) {
  const double t = std::tan(0.5 * yfov);
  const double sx = 2.0 * px / w - 1.0, sy = 1.0 - 2.0 * py / h;
  return glm::vec2(float(d * sx * t * w / h), float(d * sy * t));
}

RenderSettings settings(int w, int h) {
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.max_depth = 4;
  rs.seed = 7;
  return rs;
}

// ---- the texture furnace --------------------------------------------------------------------

// A 4 × 4 texture of colours (greys, black, white, saturated and pastel colours) on a plane
// that fills the middle of the view, under a uniform D65 environment: every cell's
// luminance Y, relative to the environment's (seen past the plane), is the cell's
// linear-sRGB luminance, within 3 standard errors; and its colour (XYZ -> linear sRGB) is the
// texel's within 1e-2 (+ 3 standard errors).
TEST(TextureFurnace, EveryCheckerCellReflectsItsLinearSrgbColour) {
  const fs::path dir = temp_dir() / "furnace";
  fs::create_directories(dir);
  const unsigned char cells[16][3] = {{0, 0, 0},       {255, 255, 255}, {128, 128, 128}, {200, 30, 30},
                                      {30, 200, 30},   {30, 30, 200},   {250, 220, 60},  {90, 200, 230},
                                      {180, 90, 200},  {64, 64, 64},    {230, 160, 120}, {20, 90, 40},
                                      {240, 240, 200}, {120, 60, 20},   {10, 40, 120},   {255, 0, 128}};
  std::vector<unsigned char> img;
  for (auto& c : cells) img.insert(img.end(), c, c + 3);
  write_png(dir / "checker.png", 4, 4, img);
  const float d = 3.0f, yfov = 2.0f * std::atan(1.25f / 3.0f);
  const int W = 48, H = 48;
  const fs::path file = write_scene(
      dir, {plane_quad(-1, 1, -1, 1, 0, 1, diffuse_textured(0))}, json::array({{{"uri", "checker.png"}}}),
      json::array({{{"source", 0}, {"sampler", 0}}}), json::array({{{"magFilter", 9728}, {"minFilter", 9728}}}), d,
      yfov, 1.0f, {{"spectrum", "D65"}, {"radiance", 1.0}});
  const Scene scene = load_gltf(file);
  const SceneTables tables = build_scene_tables(scene);
  for (const std::string& w : tables.warnings) EXPECT_EQ(w.find("texture"), std::string::npos) << w;
  const PassStats st = render_passes(scene, settings(W, H), 24);

  std::vector<std::vector<double>> cell_y(16), cell_x(16), cell_z(16);
  std::vector<double> sky_y, sky_x, sky_z;
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px) {
      const int p = py * W + px;
      // the pixel's footprint on the plane (its corners)
      const glm::vec2 a = plane_point(px, py, W, H, d, yfov), b = plane_point(px + 1, py + 1, W, H, d, yfov);
      const float lo_x = std::min(a.x, b.x), hi_x = std::max(a.x, b.x), lo_y = std::min(a.y, b.y), hi_y = std::max(a.y, b.y);
      if (lo_x > 1.01f || hi_x < -1.01f || lo_y > 1.01f || hi_y < -1.01f) {
        sky_x.push_back(st.xyz_mean[p * 3]), sky_y.push_back(st.xyz_mean[p * 3 + 1]), sky_z.push_back(st.xyz_mean[p * 3 + 2]);
        continue;
      }
      // texel (x from the left, y from the top): u = (x + 1) / 2, v = (1 - y) / 2
      const int cx0 = int(std::floor((lo_x + 1) * 2)), cx1 = int(std::floor((hi_x + 1) * 2));
      const int cy0 = int(std::floor((1 - hi_y) * 2)), cy1 = int(std::floor((1 - lo_y) * 2));
      if (cx0 != cx1 || cy0 != cy1 || cx0 < 0 || cx0 > 3 || cy0 < 0 || cy0 > 3) continue;
      const int c = cy0 * 4 + cx0;
      cell_x[size_t(c)].push_back(st.xyz_mean[p * 3]);
      cell_y[size_t(c)].push_back(st.xyz_mean[p * 3 + 1]);
      cell_z[size_t(c)].push_back(st.xyz_mean[p * 3 + 2]);
    }
  const RegionEstimate ex = region_estimate(sky_x), ey = region_estimate(sky_y), ez = region_estimate(sky_z);
  ASSERT_GT(ey.n, 50u);
  for (int c = 0; c < 16; ++c) {
    ASSERT_GT(cell_y[size_t(c)].size(), 20u) << "cell " << c;
    Vec3d lin;
    for (int k = 0; k < 3; ++k) lin[size_t(k)] = srgb_to_linear(cells[c][k] / 255.0);
    const double lum = 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2];
    const RegionEstimate y = region_estimate(cell_y[size_t(c)]);
    const double se = std::sqrt(y.se * y.se + lum * lum * ey.se * ey.se);
    EXPECT_NEAR(y.mean, lum * ey.mean, 3 * se) << "cell " << c << " se " << se;
    // the colour: XYZ relative to the white environment's -> linear sRGB
    const RegionEstimate x = region_estimate(cell_x[size_t(c)]), z = region_estimate(cell_z[size_t(c)]);
    const Vec3d white = linear_srgb_to_xyz({1, 1, 1});
    const Vec3d rgb = xyz_to_linear_srgb({x.mean / ex.mean * white[0], y.mean / ey.mean * white[1], z.mean / ez.mean * white[2]});
    const double rel_se = 3 * (y.se / std::max(y.mean, 1e-9) + ey.se / ey.mean) + 1e-3;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(rgb[size_t(k)], lin[size_t(k)], 1e-2 + rel_se) << "cell " << c << " component " << k;
  }
}

// The uplift of many colours (a photograph's texels: fit_sigmoid_polynomials' grid) keeps
// every colour within 1e-2 per linear-sRGB component, and the spectra stay in [0, 1].
TEST(TextureUplift, ManyColoursKeepTheirRgbWithin1e2) {
  std::mt19937 g(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3d> colours;
  for (int i = 0; i < 400; ++i) colours.push_back({u(g), u(g), u(g)});
  colours.push_back({1, 0, 0});
  colours.push_back({0.001, 0.5, 0.002});
  const std::vector<SigmoidPolynomial> p = fit_sigmoid_polynomials(colours);
  const Spectrum d65 = named_spectrum("D65");
  double worst = 0;
  for (size_t i = 0; i < colours.size(); ++i) {
    const Spectrum s = Spectrum::sampled(360, 830, 1, p[i]);
    for (double l = 360; l <= 830; l += 5) {
      ASSERT_GE(s(l), 0.0);
      ASSERT_LE(s(l), 1.0);
    }
    const Vec3d exact = xyz_to_linear_srgb(reflectance_to_xyz(rgb_reflectance_spectrum(colours[i]), d65));
    const Vec3d rgb = xyz_to_linear_srgb(reflectance_to_xyz(s, d65));
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::fabs(rgb[size_t(k)] - exact[size_t(k)]));
  }
  EXPECT_LT(worst, 1e-2);
}

// ---- samplers and KHR_texture_transform -----------------------------------------------------

// The texel a hand-computed lookup reads (NEAREST) at (u, v) of a 4 × 4 texture.
int wrap_texel(double u, int mode) {  // mode: 0 repeat, 1 clamp, 2 mirror
  const int i = int(std::floor(u * 4));
  if (mode == 1) return std::clamp(i, 0, 3);
  if (mode == 2) {
    const int m = ((i % 8) + 8) % 8;
    return m < 4 ? m : 7 - m;
  }
  return ((i % 4) + 4) % 4;
}

// Four planes side by side with a 4 × 4 texture of 16 greys under a unit environment (the
// rendered Y of a pixel is its texel's grey): texture coordinates from -0.25 to 1.25 read
// with REPEAT, CLAMP_TO_EDGE and MIRRORED_REPEAT, and a fourth with KHR_texture_transform
// (offset, rotation, scale) whose texCoord override selects TEXCOORD_1. Every pixel whose
// footprint lies in one texel, by the lookups computed here, averaged per texel and plane,
// has that texel's grey, within 3 standard errors.
TEST(TextureSampler, WrapModesAndTextureTransformReadTheHandComputedTexels) {
  const fs::path dir = temp_dir() / "sampler";
  fs::create_directories(dir);
  std::vector<unsigned char> img;
  std::vector<double> grey(16);
  for (int i = 0; i < 16; ++i) {
    const unsigned char v = (unsigned char)(8 + i * 16);
    grey[size_t(i)] = srgb_to_linear(v / 255.0);
    img.insert(img.end(), {v, v, v});
  }
  write_png(dir / "greys.png", 4, 4, img);
  const double rot = 0.4, sx = 1.3, sy = 0.8, ox = 0.15, oy = -0.2;
  const json transform = {{"KHR_texture_transform", {{"offset", {ox, oy}}, {"rotation", rot}, {"scale", {sx, sy}}, {"texCoord", 1}}}};
  std::vector<Quad> quads;
  const float half = 0.9f;
  const float centres[4] = {-3, -1, 1, 3};
  for (int q = 0; q < 4; ++q)
    quads.push_back(plane_quad(centres[q] - half, centres[q] + half, -half, half, -0.25f, 1.25f,
                               diffuse_textured(q == 3 ? 0 : q, q == 3 ? json{{"extensions", transform}} : json::object())));
  // TEXCOORD_1 of the fourth: the mirror image of TEXCOORD_0 in u
  quads[3].uv1 = {glm::vec2(1.25f, 1.25f), glm::vec2(-0.25f, 1.25f), glm::vec2(-0.25f, -0.25f), glm::vec2(1.25f, -0.25f)};
  const json samplers = json::array({{{"magFilter", 9728}, {"wrapS", 10497}, {"wrapT", 10497}},
                                     {{"magFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33071}},
                                     {{"magFilter", 9728}, {"wrapS", 33648}, {"wrapT", 33648}}});
  const json textures = json::array({{{"source", 0}, {"sampler", 0}}, {{"source", 0}, {"sampler", 1}}, {{"source", 0}, {"sampler", 2}}});
  const float d = 4.0f, yfov = 2.0f * std::atan(1.0f / 4.0f);
  const int W = 192, H = 48;
  const fs::path file = write_scene(dir, quads, json::array({{{"uri", "greys.png"}}}), textures, samplers, d, yfov, 4.0f,
                                    {{"spectrum", 1.0}, {"radiance", 1.0}});
  const Scene scene = load_gltf(file);
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  const PassStats st = render_passes(scene, settings(W, H), 12);

  // (u, v) of a plane point of quad q: TEXCOORD_0 from -0.25 (left/top) to 1.25
  auto uv_of = [&](int q, glm::vec2 p) {
    const double u = -0.25 + 1.5 * (p.x - (centres[q] - half)) / (2 * half);
    const double v = -0.25 + 1.5 * (half - p.y) / (2 * half);
    if (q < 3) return std::array<double, 2>{u, v};
    const double u1 = 1.0 - u, v1 = v;  // TEXCOORD_1
    const double c = std::cos(rot), s = std::sin(rot);
    return std::array<double, 2>{c * sx * u1 + s * sy * v1 + ox, -s * sx * u1 + c * sy * v1 + oy};
  };
  std::map<std::pair<int, int>, std::vector<double>> groups;  // (quad, texel) -> Y of its pixels
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px) {
      int texel = -1, quad = -1, first_period = 0;
      bool one = true;
      for (int k = 0; k < 4 && one; ++k) {  // the footprint's corners (a lookup is affine in between)
        const glm::vec2 p = plane_point(px + (k & 1), py + (k >> 1), W, H, d, yfov);
        int q = -1;
        for (int i = 0; i < 4; ++i)
          if (std::fabs(p.x - centres[i]) < half && std::fabs(p.y) < half) q = i;
        if (q < 0) {
          one = false;
          break;
        }
        const auto uv = uv_of(q, p);
        const int mode = q == 3 ? 0 : q;
        // the same texel and the same wrap period at every corner
        const int t = wrap_texel(uv[1], mode) * 4 + wrap_texel(uv[0], mode);
        const int period = int(std::floor(uv[0] * 4)) * 1000 + int(std::floor(uv[1] * 4));
        if (k == 0) texel = t, quad = q, first_period = period;
        else if (t != texel || q != quad || (mode != 1 && period != first_period)) one = false;
      }
      if (one) groups[{quad, texel}].push_back(st.xyz_mean[(py * W + px) * 3 + 1]);
    }
  std::vector<int> texels_seen(4, 0);
  for (const auto& [key, ys] : groups) {
    if (ys.size() < 3) continue;
    ++texels_seen[size_t(key.first)];
    const RegionEstimate r = region_estimate(ys);
    EXPECT_NEAR(r.mean, grey[size_t(key.second)], 3 * r.se + 1e-6)
        << "plane " << key.first << " texel " << key.second << " (" << ys.size() << " pixels, se " << r.se << ")";
  }
  for (int q = 0; q < 4; ++q) EXPECT_GE(texels_seen[size_t(q)], q == 1 ? 9 : 12) << "plane " << q;
}

// ---- alpha MASK ---------------------------------------------------------------------------

// A plane at z = 0.5 over a grey floor, lit straight down by a directional light and seen
// from above (direct light only): its base colour texture (NEAREST) is transparent in its
// left half (alpha 0, below alphaCutoff 0.5) and opaque in its right half. Through the cut
// half the camera sees the floor, lit as the floor beside the plane is (the shadow ray
// passes the cut-out too); the opaque half shows the plane's own grey, its shadow hiding the
// floor below.
TEST(TextureAlpha, MaskCutsOutGeometryForCameraAndShadowRays) {
  const fs::path dir = temp_dir() / "alpha";
  fs::create_directories(dir);
  const unsigned char g8 = 100;
  const std::vector<unsigned char> rgba = {g8, g8, g8, 0, g8, g8, g8, 255};
  write_png(dir / "mask.png", 2, 1, 4, rgba.data());
  json occluder = diffuse_textured(0);
  occluder["alphaMode"] = "MASK";
  occluder["alphaCutoff"] = 0.5;
  occluder["doubleSided"] = true;
  Quad plane = plane_quad(-1, 1, -1, 1, 0, 1, occluder);
  for (auto& p : plane.p) p.z = 0.5f;
  const std::vector<Quad> quads = {
      plane_quad(-2.5f, 2.5f, -2.5f, 2.5f, 0, 1, {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}, {"metallicFactor", 0.0}}}}),
      plane};
  const float d = 4.0f, yfov = 2.0f * std::atan(2.5f / 4.0f);
  const int W = 40, H = 40;
  json extra = {{"KHR_lights_punctual", {{"lights", json::array({{{"type", "directional"}, {"intensity", 1000.0}}})}}}};
  const fs::path file = write_scene(dir, quads, json::array({{{"uri", "mask.png"}}}),
                                    json::array({{{"source", 0}, {"sampler", 0}}}),
                                    json::array({{{"magFilter", 9728}, {"minFilter", 9728}}}), d, yfov, 1.0f,
                                    {{"spectrum", 1.0}, {"radiance", 0.0}}, extra);
  const Scene scene = load_gltf(file);
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  RenderSettings rs = settings(W, H);
  rs.max_depth = 1;  // direct light only
  const PassStats st = render_passes(scene, rs, 16);
  std::vector<double> ref, hole, opaque;
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px) {
      const glm::vec2 a = plane_point(px, py, W, H, d, yfov), b = plane_point(px + 1, py + 1, W, H, d, yfov);
      // where the pixel's rays cross z = 0.5 (the plane) and z = 0 (the floor)
      const glm::vec2 lo = glm::min(a, b) * (3.5f / 4.0f), hi = glm::max(a, b) * (3.5f / 4.0f);
      const double y = st.xyz_mean[(py * W + px) * 3 + 1];
      if (std::min(a.x, b.x) > 1.3f && std::max(a.x, b.x) < 2.2f && std::fabs(a.y) < 0.8f && std::fabs(b.y) < 0.8f)
        ref.push_back(y);
      else if (lo.x > -0.8f && hi.x < -0.2f && lo.y > -0.7f && hi.y < 0.7f)
        hole.push_back(y);
      else if (lo.x > 0.2f && hi.x < 0.8f && lo.y > -0.7f && hi.y < 0.7f)
        opaque.push_back(y);
    }
  const RegionEstimate r = region_estimate(ref), h = region_estimate(hole), o = region_estimate(opaque);
  ASSERT_GT(r.n, 20u);
  ASSERT_GT(h.n, 20u);
  ASSERT_GT(o.n, 20u);
  ASSERT_GT(r.mean, 0.0);
  EXPECT_NEAR(h.mean, r.mean, 3 * std::sqrt(h.se * h.se + r.se * r.se)) << "through the cut-out";
  const double k = srgb_to_linear(g8 / 255.0) / 0.8;  // the plane's grey against the floor's
  EXPECT_NEAR(o.mean, k * r.mean, 3 * std::sqrt(o.se * o.se + k * k * r.se * r.se)) << "the opaque half";
}

// ---- minification -----------------------------------------------------------------------------

// A checker of 1-texel black and white cells (256 × 256, linear 0 and 1) seen from so far
// that a pixel covers about 8 × 8 texels, under a unit environment, at 4 samples per pixel:
// with the mip level of the pixel's footprint every pixel reads the checker's mean, 0.5, so
// the image is as flat as that of an untextured plane of reflectance 0.5 rendered alike (the
// renderer's own noise: no moiré, no black-or-white texels per sample), and its mean is the
// checker's mean within 3 standard errors.
TEST(TextureMinification, AFineCheckerFarAwayIsItsMeanInEveryPixel) {
  const fs::path dir = temp_dir() / "minification";
  fs::create_directories(dir);
  const int n = 256;
  std::vector<unsigned char> img;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const unsigned char v = (x + y) % 2 ? 255 : 0;
      img.insert(img.end(), {v, v, v});
    }
  write_png(dir / "fine.png", n, n, img);
  const float d = 3.0f, yfov = 2.0f * std::atan(1.0f / 3.0f);  // [-1, 1]^2 of the plane fills the view
  const int W = 32, H = 32;                                     // 8 texels per pixel
  auto render = [&](const json& material) {
    const fs::path file = write_scene(dir, {plane_quad(-1.2f, 1.2f, -1.2f, 1.2f, -0.1f, 1.1f, material)},
                                      json::array({{{"uri", "fine.png"}}}), json::array({{{"source", 0}, {"sampler", 0}}}),
                                      json::array({{{"magFilter", 9729}, {"minFilter", 9987}}}), d, yfov, 1.0f,
                                      {{"spectrum", 1.0}, {"radiance", 1.0}});
    const PassStats st = render_passes(load_gltf(file), settings(W, H), 4);
    std::vector<double> y;
    double rms = 0;
    for (int p = 0; p < W * H; ++p) {
      y.push_back(st.xyz_mean[p * 3 + 1]);
      rms += (y.back() - 0.5) * (y.back() - 0.5);
    }
    return std::make_pair(region_estimate(y), std::sqrt(rms / y.size()));
  };
  const auto [checker, checker_rms] = render(diffuse_textured(0));
  const auto [flat, flat_rms] = render({{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1.0}}, {"metallicFactor", 0.0}}}});
  EXPECT_NEAR(checker.mean, 0.5, 3 * checker.se + 1e-6) << "se " << checker.se;
  EXPECT_NEAR(flat.mean, 0.5, 3 * flat.se + 1e-6) << "se " << flat.se;
  // level 0 read at each sample: rms 0.095 against the flat plane's 0.030
  EXPECT_LT(checker_rms, 1.25 * flat_rms) << "flat plane's rms " << flat_rms;
}

// The same plane seen by an orthographic camera (ymag 1: [-1, 1]² of the plane fills the
// view): a camera ray's footprint is a pixel's width, 2 ymag / height, whatever the
// distance. (a) The fine checker (8 texels per pixel) 5 cm in front of the plane is its mean
// in every pixel, as flat as the untextured plane of 0.5 (a footprint taken as the
// perspective one, 2 ymag / height per metre of distance, would read level 0 there); (b) a
// coarse checker (NEAREST, half a texel per pixel) 50 m away keeps its texels, black or
// white in every pixel as its texel is (a perspective footprint at 50 m covers the whole
// texture, its mean).
TEST(TextureMinification, AnOrthographicFootprintIsAPixelAtAnyDistance) {
  const fs::path dir = temp_dir() / "minification_ortho";
  fs::create_directories(dir);
  auto checker = [&](const char* name, int n) {
    std::vector<unsigned char> img;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const unsigned char v = (x + y) % 2 ? 255 : 0;
        img.insert(img.end(), {v, v, v});
      }
    write_png(dir / name, n, n, img);
  };
  checker("fine.png", 256);
  checker("coarse.png", 16);
  const int W = 32, H = 32;
  auto render = [&](const json& material, const char* png, int mag, float distance) {
    const fs::path file = write_scene(dir, {plane_quad(-1.2f, 1.2f, -1.2f, 1.2f, -0.1f, 1.1f, material)},
                                      json::array({{{"uri", png}}}), json::array({{{"source", 0}, {"sampler", 0}}}),
                                      json::array({{{"magFilter", mag}, {"minFilter", 9987}}}), distance, 0.5f, 1.0f,
                                      {{"spectrum", 1.0}, {"radiance", 1.0}});
    json doc = json::parse(std::ifstream(file));
    doc["cameras"][0] = {{"type", "orthographic"}, {"orthographic", {{"xmag", 1.0}, {"ymag", 1.0}, {"znear", 0.0}, {"zfar", 1000.0}}}};
    std::ofstream(file) << doc.dump(1);
    const Scene s = load_gltf(file);
    EXPECT_EQ(s.camera.projection, CameraProjection::kOrthographic);
    const PassStats st = render_passes(s, settings(W, H), 4);
    std::vector<double> y;
    for (int p = 0; p < W * H; ++p) y.push_back(st.xyz_mean[p * 3 + 1]);
    return y;
  };
  auto rms_about = [](const std::vector<double>& y, double m) {
    double s = 0;
    for (double v : y) s += (v - m) * (v - m);
    return std::sqrt(s / y.size());
  };
  // (a) near: the mean
  const std::vector<double> fine = render(diffuse_textured(0), "fine.png", 9729, 0.05f);
  const std::vector<double> flat =
      render({{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1.0}}, {"metallicFactor", 0.0}}}},
             "fine.png", 9729, 0.05f);
  const RegionEstimate fine_e = region_estimate(fine), flat_e = region_estimate(flat);
  EXPECT_NEAR(fine_e.mean, 0.5, 3 * fine_e.se + 1e-6) << "se " << fine_e.se;
  EXPECT_NEAR(flat_e.mean, 0.5, 3 * flat_e.se + 1e-6) << "se " << flat_e.se;
  EXPECT_LT(rms_about(fine, 0.5), 1.25 * rms_about(flat, 0.5)) << "flat plane's rms " << rms_about(flat, 0.5);
  // (b) far: pixel (x, y) lies inside texel (x / 2, y / 2) (the view's [-1, 1] is u and v in
  // [0, 1]), black or white; the mean level would be 0.5 everywhere
  const std::vector<double> coarse = render(diffuse_textured(0), "coarse.png", 9728, 50.0f);
  double off = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) off += std::fabs(coarse[size_t(y * W + x)] - ((x / 2 + y / 2) % 2 ? 1.0 : 0.0));
  EXPECT_LT(off / (W * H), 0.1) << "mean |Y - texel| (0.5 for the texture's mean)";
}

// ---- vertex colours (COLOR_0) ------------------------------------------------------------------

// The loader reads COLOR_0 as float VEC3 and as normalized unsigned byte VEC4 and unsigned
// short VEC3 (white for the vertices of a primitive without it), and the device tables hold
// each vertex's uplift: a white vertex's spectrum is 1, a coloured one's its colour's.
TEST(VertexColour, LoaderReadsFloatAndNormalizedIntegerForms) {
  const fs::path dir = temp_dir() / "colour_loader";
  fs::create_directories(dir);
  const json grey = {{"pbrMetallicRoughness", {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"metallicFactor", 0.0}}}};
  std::vector<Quad> quads;
  for (int q = 0; q < 4; ++q) quads.push_back(plane_quad(3.0f * q, 3.0f * q + 2, 0, 2, 0, 1, grey));
  quads[0].color = {0.2f, 0.4f, 0.6f, 0.2f, 0.4f, 0.6f, 0.2f, 0.4f, 0.6f, 0.2f, 0.4f, 0.6f};
  quads[0].color_components = 3;
  for (int k = 0; k < 4; ++k) quads[1].color.insert(quads[1].color.end(), {51 / 255.0f, 1.0f, 0.0f, 0.5f});
  quads[1].color_components = 4;
  quads[1].color_type = 5121;
  for (int k = 0; k < 4; ++k) quads[2].color.insert(quads[2].color.end(), {0.25f, 0.5f, 0.75f});
  quads[2].color_components = 3;
  quads[2].color_type = 5123;
  // quads[3]: no COLOR_0
  const fs::path file = write_scene(dir, quads, json::array(), json::array(), json::array(), 5.0f, 1.0f, 1.0f,
                                    {{"spectrum", 1.0}, {"radiance", 1.0}});
  const Scene scene = load_gltf(file);
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  ASSERT_EQ(scene.colors.size(), scene.positions.size());
  ASSERT_EQ(scene.positions.size(), 16u);
  const glm::vec4 want[4] = {{0.2f, 0.4f, 0.6f, 1.0f}, {0.2f, 1.0f, 0.0f, 0.5f}, {0.25f, 0.5f, 0.75f, 1.0f}, {1, 1, 1, 1}};
  for (size_t v = 0; v < 16; ++v)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(scene.colors[v][c], want[v / 4][c], c == 3 && v / 4 == 1 ? 1.0 / 255 : 1e-4) << "vertex " << v << " component " << c;
  const SceneTables tables = build_scene_tables(scene);
  const std::vector<float>& vc = tables.textures.vertex_colors;
  ASSERT_EQ(vc.size(), 16u * 4);
  for (size_t v = 0; v < 16; ++v) {
    const SigmoidPolynomial p{vc[v * 4], vc[v * 4 + 1], vc[v * 4 + 2]};
    const SigmoidPolynomial exact = fit_sigmoid_polynomial({want[v / 4].x, want[v / 4].y, want[v / 4].z});
    for (double l = 400; l <= 700; l += 50) EXPECT_NEAR(p(l), exact(l), 1e-5) << "vertex " << v << " at " << l << " nm";
  }
  // a scene without COLOR_0 has no vertex colours
  const Scene plain = load_gltf(write_scene(dir, {quads[3]}, json::array(), json::array(), json::array(), 5.0f, 1.0f, 1.0f,
                                            {{"spectrum", 1.0}, {"radiance", 1.0}}));
  EXPECT_TRUE(plain.colors.empty());
  EXPECT_TRUE(build_scene_tables(plain).textures.vertex_colors.empty());
}

// Two planes side by side under a uniform D65 environment: the left white (baseColorFactor
// 1) with COLOR_0 one colour at all four vertices, the right untextured with that colour
// as its baseColorFactor. Both reflect the same luminance and colour, within 3 standard
// errors.
TEST(VertexColour, AConstantVertexColourRendersAsTheSameBaseColourFactor) {
  const fs::path dir = temp_dir() / "colour_render";
  fs::create_directories(dir);
  const float rgb[3] = {0.7f, 0.25f, 0.1f};
  const json white = {{"pbrMetallicRoughness", {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"metallicFactor", 0.0}}}};
  const json factor = {{"pbrMetallicRoughness", {{"baseColorFactor", {rgb[0], rgb[1], rgb[2], 1.0}}, {"metallicFactor", 0.0}}}};
  std::vector<Quad> quads = {plane_quad(-2.1f, -0.1f, -1, 1, 0, 1, white), plane_quad(0.1f, 2.1f, -1, 1, 0, 1, factor)};
  for (int k = 0; k < 4; ++k) quads[0].color.insert(quads[0].color.end(), {rgb[0], rgb[1], rgb[2], 1.0f});
  quads[0].color_components = 4;
  const float d = 4.0f, yfov = 2.0f * std::atan(1.1f / 4.0f);
  const int W = 64, H = 32;
  const fs::path file = write_scene(dir, quads, json::array(), json::array(), json::array(), d, yfov, 2.0f,
                                    {{"spectrum", "D65"}, {"radiance", 1.0}});
  const Scene scene = load_gltf(file);
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  const PassStats st = render_passes(scene, settings(W, H), 16);
  std::vector<double> left[3], right[3];
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px) {
      const glm::vec2 a = plane_point(px, py, W, H, d, yfov), b = plane_point(px + 1, py + 1, W, H, d, yfov);
      const float lo_x = std::min(a.x, b.x), hi_x = std::max(a.x, b.x), lo_y = std::min(a.y, b.y), hi_y = std::max(a.y, b.y);
      if (lo_y < -0.95f || hi_y > 0.95f) continue;
      std::vector<double>* side = lo_x > -2.05f && hi_x < -0.15f ? left : lo_x > 0.15f && hi_x < 2.05f ? right : nullptr;
      if (!side) continue;
      for (int c = 0; c < 3; ++c) side[c].push_back(st.xyz_mean[(py * W + px) * 3 + c]);
    }
  for (int c = 0; c < 3; ++c) {
    const RegionEstimate l = region_estimate(left[c]), r = region_estimate(right[c]);
    ASSERT_GT(l.n, 100u);
    ASSERT_GT(r.n, 100u);
    ASSERT_GT(r.mean, 0.01);
    EXPECT_NEAR(l.mean, r.mean, 3 * std::sqrt(l.se * l.se + r.se * r.se)) << "XYZ component " << c;
  }
}

// ---- emissive textures ------------------------------------------------------------------------

// Under a black environment, a grey floor beside an emitter (seen by the camera, in the
// floor's plane: it does not light it) and lit by a second, unseen emitter above it, facing
// down. Scene A: both emitters are 2 x 1 quads with an emissive texture black in their
// left half and white in their right (NEAREST) times emissiveFactor; scene B: only the
// right halves, untextured, with the same factor. Both images agree, pixel region by region
// (the floor, the left and the right half of the seen emitter), within 3 standard errors:
// the texture is read where the camera sees the emitter, where light sampling picks a point
// on it (the floor's direct light) and in the light's power.
TEST(TextureEmissive, AHalfBlackEmissiveTextureLightsAsTheWhiteHalfAlone) {
  const fs::path dir = temp_dir() / "emissive";
  fs::create_directories(dir);
  write_png(dir / "half.png", 2, 1, {0, 0, 0, 255, 255, 255});
  const json floor = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}, {"metallicFactor", 0.0}}}};
  auto emitter = [](bool textured) {
    json m = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.0, 0.0, 0.0, 1.0}}, {"metallicFactor", 0.0}}},
              {"emissiveFactor", {1.0, 0.9, 0.7}}};
    if (textured) m["emissiveTexture"] = {{"index", 0}};
    return m;
  };
  // the unseen emitter at z = 1.5 over x in [-3, -1] (left) and [-2, -1] (right half), facing -z
  auto overhead = [&](float xl, bool textured) {
    Quad q;
    q.p = {glm::vec3(xl, -1, 1.5f), glm::vec3(xl, 1, 1.5f), glm::vec3(-1, 1, 1.5f), glm::vec3(-1, -1, 1.5f)};
    const float u0 = textured ? 0.0f : 0.5f;
    q.uv = {glm::vec2(u0, 1), glm::vec2(u0, 0), glm::vec2(1, 0), glm::vec2(1, 1)};
    q.material = emitter(textured);
    return q;
  };
  auto render = [&](bool textured) {
    const std::vector<Quad> quads = {plane_quad(-1, 0, -0.5f, 0.5f, 0, 1, floor),
                                     plane_quad(textured ? 0.2f : 0.6f, 1.0f, -0.2f, 0.2f, textured ? 0.0f : 0.5f, 1, emitter(textured)),
                                     overhead(textured ? -3.0f : -2.0f, textured)};
    const fs::path file = write_scene(dir, quads, json::array({{{"uri", "half.png"}}}),
                                      json::array({{{"source", 0}, {"sampler", 0}}}),
                                      json::array({{{"magFilter", 9728}, {"minFilter", 9728}}}), 3.0f,
                                      2.0f * std::atan(0.6f / 3.0f), 2.0f, {{"spectrum", 1.0}, {"radiance", 0.0}});
    const Scene scene = load_gltf(file);
    for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
    RenderSettings rs = settings(48, 24);
    rs.max_depth = 2;
    return render_passes(scene, rs, 12);
  };
  const PassStats a = render(true), b = render(false);
  const float d = 3.0f, yfov = 2.0f * std::atan(0.6f / 3.0f);
  const int W = 48, H = 24;
  std::vector<double> ya[3], yb[3];  // the floor, the left and the right half of the seen emitter
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px) {
      const glm::vec2 p = plane_point(px, py, W, H, d, yfov), q = plane_point(px + 1, py + 1, W, H, d, yfov);
      const glm::vec2 lo = glm::min(p, q), hi = glm::max(p, q);
      int r = -1;
      if (lo.x > -0.95f && hi.x < -0.05f && lo.y > -0.45f && hi.y < 0.45f) r = 0;
      else if (lo.x > 0.22f && hi.x < 0.58f && lo.y > -0.18f && hi.y < 0.18f) r = 1;
      else if (lo.x > 0.62f && hi.x < 0.98f && lo.y > -0.18f && hi.y < 0.18f) r = 2;
      if (r < 0) continue;
      ya[r].push_back(a.xyz_mean[(py * W + px) * 3 + 1]);
      yb[r].push_back(b.xyz_mean[(py * W + px) * 3 + 1]);
    }
  for (int r = 0; r < 3; ++r) {
    const RegionEstimate ea = region_estimate(ya[r]), eb = region_estimate(yb[r]);
    ASSERT_GT(ea.n, 8u) << "region " << r;
    if (r != 1) ASSERT_GT(eb.mean, 0.01) << "region " << r;
    EXPECT_NEAR(ea.mean, eb.mean, 3 * std::sqrt(ea.se * ea.se + eb.se * eb.se) + 1e-6) << "region " << r;
  }
}

// ---- normal maps -----------------------------------------------------------------------------

// Three planes side by side facing +z under a black environment, lit by a tilted
// directional light (toward L) only, direct light only: the left two with a constant normal
// map (one texel: the tangent-space normal (0.3, 0.4, 0.866), 8-bit, scale 0.8), the first
// with TANGENT (+x, w 1) in the file, the second with tangents generated from its texture
// coordinates (u along +x, v down: the same frame); the third untextured. Each mapped plane
// reflects the untextured one's radiance times the cosine law of the tilted normal,
// n · L / (z · L), within 3 standard errors.
TEST(TextureNormal, AConstantTiltFollowsTheCosineLawWithSuppliedAndGeneratedTangents) {
  const fs::path dir = temp_dir() / "normal";
  fs::create_directories(dir);
  const unsigned char raw[3] = {(unsigned char)std::lround((0.3 * 0.5 + 0.5) * 255), (unsigned char)std::lround((0.4 * 0.5 + 0.5) * 255),
                                (unsigned char)std::lround((0.866 * 0.5 + 0.5) * 255)};
  write_png(dir / "tilt.png", 1, 1, {raw[0], raw[1], raw[2]});
  const double scale = 0.8;
  json mapped = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}, {"metallicFactor", 0.0}}},
                 {"normalTexture", {{"index", 0}, {"scale", scale}}}};
  json plain = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}, {"metallicFactor", 0.0}}}};
  const float centres[3] = {-2.2f, 0.0f, 2.2f};
  std::vector<Quad> quads;
  for (int q = 0; q < 3; ++q) quads.push_back(plane_quad(centres[q] - 1, centres[q] + 1, -1, 1, 0, 1, q < 2 ? mapped : plain));
  quads[0].tangent.assign(4, glm::vec4(1, 0, 0, 1));
  const glm::dvec3 L = glm::normalize(glm::dvec3(0.5, 0.3, 0.81));  // toward the light
  const float d = 5.0f, yfov = 2.0f * std::atan(1.1f / 5.0f);
  const int W = 96, H = 32;
  json extra = {{"KHR_lights_punctual", {{"lights", json::array({{{"type", "directional"}, {"intensity", 500.0}}})}}}};
  fs::path file = write_scene(dir, quads, json::array({{{"uri", "tilt.png"}}}), json::array({{{"source", 0}, {"sampler", 0}}}),
                              json::array({{{"magFilter", 9728}, {"minFilter", 9728}}}), d, yfov, 3.3f,
                              {{"spectrum", 1.0}, {"radiance", 0.0}}, extra);
  {  // the light's node turned so that it shines along -L: the rotation of +z onto L
    json doc = json::parse(std::ifstream(file));
    const glm::dvec3 axis = glm::normalize(glm::cross(glm::dvec3(0, 0, 1), L));
    const double half = 0.5 * std::acos(L.z);
    doc["nodes"].back()["rotation"] = {axis.x * std::sin(half), axis.y * std::sin(half), axis.z * std::sin(half), std::cos(half)};
    std::ofstream(file) << doc.dump(1);
  }
  const Scene scene = load_gltf(file);
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  {  // the generated tangents of the second plane are the file's of the first: (+x, w 1)
    const std::vector<float> tg = build_scene_tables(scene).textures.tangents;
    ASSERT_EQ(tg.size(), scene.positions.size() * 4);
    for (size_t v = 0; v < 8; ++v)
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(tg[v * 4 + size_t(c)], c == 0 || c == 3 ? 1.0 : 0.0, 1e-6) << "vertex " << v;
  }
  RenderSettings rs = settings(W, H);
  rs.max_depth = 1;
  const PassStats st = render_passes(scene, rs, 8);
  std::vector<double> y[3];
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px) {
      const glm::vec2 a = plane_point(px, py, W, H, d, yfov), b = plane_point(px + 1, py + 1, W, H, d, yfov);
      const glm::vec2 lo = glm::min(a, b), hi = glm::max(a, b);
      for (int q = 0; q < 3; ++q)
        if (lo.x > centres[q] - 0.95f && hi.x < centres[q] + 0.95f && lo.y > -0.95f && hi.y < 0.95f)
          y[q].push_back(st.xyz_mean[(py * W + px) * 3 + 1]);
    }
  glm::dvec3 n((2.0 * raw[0] / 255 - 1) * scale, (2.0 * raw[1] / 255 - 1) * scale, 2.0 * raw[2] / 255 - 1);
  n = glm::normalize(n);
  const double k = glm::dot(n, L) / L.z;
  const RegionEstimate ref = region_estimate(y[2]);
  ASSERT_GT(ref.n, 100u);
  ASSERT_GT(ref.mean, 0.0);
  for (int q = 0; q < 2; ++q) {
    const RegionEstimate r = region_estimate(y[q]);
    ASSERT_GT(r.n, 100u);
    EXPECT_NEAR(r.mean, k * ref.mean, 3 * std::sqrt(r.se * r.se + k * k * ref.se * ref.se))
        << (q == 0 ? "TANGENT" : "generated tangents") << ", expected ratio " << k;
  }
}

// A normalTexture's KHR_texture_transform is read as any textureInfo's (glTF's
// normalTextureInfo carries the same extensions): the sampling of the normal map is the
// transform offset · rotation · scale, here offset (0.25, 0.5), scale (2, 3).
TEST(TextureNormal, ReadsTheNormalTexturesTextureTransform) {
  const fs::path dir = temp_dir() / "normal_transform";
  fs::create_directories(dir);
  write_png(dir / "flat.png", 1, 1, {128, 128, 255});
  json mapped = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}, {"metallicFactor", 0.0}}},
                 {"normalTexture",
                  {{"index", 0},
                   {"extensions", {{"KHR_texture_transform", {{"offset", {0.25, 0.5}}, {"scale", {2.0, 3.0}}}}}}}}};
  std::vector<Quad> quads = {plane_quad(-1, 1, -1, 1, 0, 1, mapped)};
  const fs::path file =
      write_scene(dir, quads, json::array({{{"uri", "flat.png"}}}), json::array({{{"source", 0}}}), json::array(), 5.0f,
                  0.5f, 1.0f, {{"spectrum", 1.0}, {"radiance", 1.0}});
  const Scene scene = load_gltf(file);
  ASSERT_EQ(scene.materials.size(), 1u);
  ASSERT_GE(scene.materials[0].normal_texture, 0);
  const float expected[6] = {2.0f, 0.0f, 0.25f, 0.0f, 3.0f, 0.5f};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(scene.materials[0].normal_sampling.transform[size_t(k)], expected[k], 1e-6f) << k;
}

}  // namespace
}  // namespace stokes

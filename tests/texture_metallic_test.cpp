// Roughness textures rendered on the device (kernels/material_textures.h): glTF's
// metallicRoughnessTexture (B metallic, G roughness, both linear) and STOKES_material's
// roughness_texture (G scales the GGX alpha), through real renders of glTF files written
// here, each against the untextured material of the same parameters; the base colour of a
// textured glTF metal (the artist-friendly mapping on the device); the loader's errors and
// `stokes info`.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "render/scene_tables.h"
#include "scene/gltf_loader.h"
#include "support/run_command.h"
#include "support/gltf_writer.h"
#include "support/scene_builder.h"
#include "support/texture_files.h"

namespace stokes {
namespace {

using namespace test;
using json = nlohmann::json;
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = scratch_dir("stokes_texture_metallic_test") / name;
  fs::create_directories(d);
  return d;
}

// The quad [xl, xr] × [yb, yt] of the plane z = 0, facing +z, with texture coordinates from
// (u0, 0) at its top-left corner to (u1, 1) at its bottom-right, and its material.
struct Quad {
  float xl, xr, yb, yt, u0 = 0.0f, u1 = 1.0f;
  json material;
};

// Writes scene.gltf (+ scene.bin) into dir: the quads, a camera at (0, 0, kDistance) looking
// down -z (kYfov, aspect W / H), a constant environment of radiance `env`, a directional
// light shining along -kToLight, and the images (PNG files), one texture per image with a
// NEAREST sampler.
constexpr float kDistance = 4.0f;
constexpr int W = 40, H = 20;
const float kYfov = 2.0f * std::atan(1.05f / kDistance);
const glm::dvec3 kToLight = glm::normalize(glm::dvec3(-0.3, 0.2, 0.93));

fs::path write_scene(const fs::path& dir, const std::vector<Quad>& quads, const std::vector<std::string>& images,
                     double env, double light = 3.0) {
  GltfWriter g;
  json materials = json::array();
  for (const Quad& q : quads) {
    const float pos[12] = {q.xl, q.yb, 0, q.xr, q.yb, 0, q.xr, q.yt, 0, q.xl, q.yt, 0};
    const float nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const float uv[8] = {q.u0, 1, q.u1, 1, q.u1, 0, q.u0, 0};
    const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    json attrs;
    attrs["POSITION"] = g.add(pos, sizeof pos, 4, "VEC3", 5126);
    g.accessors.back()["min"] = {q.xl, q.yb, 0};
    g.accessors.back()["max"] = {q.xr, q.yt, 0};
    attrs["NORMAL"] = g.add(nrm, sizeof nrm, 4, "VEC3", 5126);
    attrs["TEXCOORD_0"] = g.add(uv, sizeof uv, 4, "VEC2", 5126);
    const int ind = g.add(idx, sizeof idx, 6, "SCALAR", 5123);
    materials.push_back(q.material);
    g.meshes.push_back({{"primitives", json::array({{{"attributes", attrs}, {"indices", ind}, {"material", materials.size() - 1}}})}});
    g.add_root({{"mesh", g.meshes.size() - 1}});
  }
  json doc;
  doc["asset"] = {{"version", "2.0"}};
  doc["extensionsUsed"] = json::array({"STOKES_environment", "STOKES_material", "KHR_lights_punctual"});
  doc["cameras"] = json::array(
      {{{"type", "perspective"}, {"perspective", {{"yfov", kYfov}, {"aspectRatio", double(W) / H}, {"znear", 0.01}}}}});
  g.add_root({{"camera", 0}, {"translation", {0, 0, kDistance}}});
  {  // the light's node turned so that it shines along -kToLight: the rotation of +z onto kToLight
    const glm::dvec3 axis = glm::normalize(glm::cross(glm::dvec3(0, 0, 1), kToLight));
    const double half = 0.5 * std::acos(kToLight.z);
    g.add_root({{"rotation", {axis.x * std::sin(half), axis.y * std::sin(half), axis.z * std::sin(half), std::cos(half)}},
                {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  }
  doc["materials"] = materials;
  json imgs = json::array(), texs = json::array();
  for (size_t i = 0; i < images.size(); ++i) {
    imgs.push_back({{"uri", images[i]}});
    texs.push_back({{"source", i}, {"sampler", 0}});
  }
  if (!images.empty()) {
    doc["images"] = imgs;
    doc["textures"] = texs;
    doc["samplers"] = json::array({{{"magFilter", 9728}, {"minFilter", 9728}}});
  }
  doc["extensions"] = {{"STOKES_environment", {{"spectrum", 1.0}, {"radiance", env}}},
                       {"KHR_lights_punctual", {{"lights", json::array({{{"type", "directional"}, {"intensity", light * 683.0}}})}}}};
  return g.write(dir, doc);
}

// glTF's core material: base colour factor (linear), metallicFactor, roughnessFactor.
json pbr(double r, double g, double b, double metallic, double roughness) {
  return {{"pbrMetallicRoughness", {{"baseColorFactor", {r, g, b, 1.0}}, {"metallicFactor", metallic}, {"roughnessFactor", roughness}}}};
}

// The ray through a point (px, py) of the image (pixels, from the top-left) where it meets z = 0.
glm::dvec2 plane_point(double px, double py) {
  const double t = std::tan(0.5 * kYfov);
  return {kDistance * (2.0 * px / W - 1.0) * t * W / H, kDistance * (1.0 - 2.0 * py / H) * t};
}

PassStats render(const fs::path& file, int passes = 8, int max_depth = 3) {
  const Scene scene = load_gltf(file);
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  RenderSettings rs;
  rs.width = W;
  rs.height = H;
  rs.max_depth = max_depth;
  rs.seed = 11;
  return render_passes(scene, rs, passes);
}

// The pixels whose footprint lies inside [xl, xr] × [yb, yt] (shrunk by a margin): their
// X, Y, Z estimates (c = 0, 1, 2).
RegionEstimate region(const PassStats& st, float xl, float xr, float yb, float yt, int c) {
  std::vector<double> v;
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px) {
      const glm::dvec2 a = plane_point(px, py), b = plane_point(px + 1, py + 1);
      const glm::dvec2 lo = glm::min(a, b), hi = glm::max(a, b);
      if (lo.x > xl + 0.02 && hi.x < xr - 0.02 && lo.y > yb + 0.02 && hi.y < yt - 0.02)
        v.push_back(st.xyz_mean[size_t(py * W + px) * 3 + size_t(c)]);
    }
  return region_estimate(v);
}

// Region [xl, xr] × [yb, yt] of a and b agree in X, Y and Z within 3 standard errors; the
// mean of b's Y is at least min_y (a region that is lit).
void expect_same(const PassStats& a, const PassStats& b, float xl, float xr, float yb, float yt, const std::string& what,
                 double min_y = 1e-3) {
  for (int c = 0; c < 3; ++c) {
    const RegionEstimate ea = region(a, xl, xr, yb, yt, c), eb = region(b, xl, xr, yb, yt, c);
    ASSERT_GT(ea.n, 10u) << what;
    if (c == 1) EXPECT_GE(eb.mean, min_y) << what;
    EXPECT_NEAR(ea.mean, eb.mean, 3 * std::sqrt(ea.se * ea.se + eb.se * eb.se) + 1e-7)
        << what << ", component " << c << ": " << ea.mean << " vs " << eb.mean;
  }
}

// Y of region [xl, xr] × [yb, yt] differs between a and b by more than 5 standard errors.
void expect_different(const PassStats& a, const PassStats& b, float xl, float xr, float yb, float yt, const std::string& what) {
  const RegionEstimate ea = region(a, xl, xr, yb, yt, 1), eb = region(b, xl, xr, yb, yt, 1);
  EXPECT_GT(std::fabs(ea.mean - eb.mean), 5 * std::sqrt(ea.se * ea.se + eb.se * eb.se) + 1e-4)
      << what << ": " << ea.mean << " vs " << eb.mean;
}

// ---- glTF metallicRoughnessTexture ---------------------------------------------------------------

// Two planes, each with a one-texel metallicRoughnessTexture (roughnessFactor 1,
// metallicFactor 1): the left's texel metallic (B 255) with roughness G 128, the right's
// not metallic (B 0). Each renders as the untextured material of the same values: the left
// as a conductor of roughnessFactor 128 / 255, the right as a diffuse surface (metallicFactor
// 0), region by region within 3 standard errors (and the two textured planes differ from
// what the factors alone would give).
TEST(TextureMetallicRoughness, AUniformTexelRendersAsTheFactorsOfTheSameValues) {
  const fs::path dir = temp_dir("uniform");
  write_png(dir / "metal.png", 1, 1, {0, 128, 255});
  write_png(dir / "plain.png", 1, 1, {0, 128, 0});
  const double colour[3] = {0.9, 0.6, 0.3};
  auto textured = [&](int texture) {
    json m = pbr(colour[0], colour[1], colour[2], 1.0, 1.0);
    m["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", texture}};
    return m;
  };
  const PassStats a = render(write_scene(dir, {{-2.0f, -0.1f, -0.9f, 0.9f, 0, 1, textured(0)}, {0.1f, 2.0f, -0.9f, 0.9f, 0, 1, textured(1)}},
                                         {"metal.png", "plain.png"}, 0.3));
  const PassStats b = render(write_scene(dir, {{-2.0f, -0.1f, -0.9f, 0.9f, 0, 1, pbr(colour[0], colour[1], colour[2], 1.0, 128.0 / 255.0)},
                                               {0.1f, 2.0f, -0.9f, 0.9f, 0, 1, pbr(colour[0], colour[1], colour[2], 0.0, 1.0)}},
                                         {}, 0.3));
  const PassStats c = render(write_scene(dir, {{-2.0f, -0.1f, -0.9f, 0.9f, 0, 1, pbr(colour[0], colour[1], colour[2], 1.0, 1.0)},
                                               {0.1f, 2.0f, -0.9f, 0.9f, 0, 1, pbr(colour[0], colour[1], colour[2], 1.0, 1.0)}},
                                         {}, 0.3));
  expect_same(a, b, -2.0f, -0.1f, -0.9f, 0.9f, "the metallic texel (conductor, roughness 128/255)");
  expect_same(a, b, 0.1f, 2.0f, -0.9f, 0.9f, "the non-metallic texel (diffuse)");
  expect_different(a, c, -2.0f, -0.1f, -0.9f, 0.9f, "the metallic texel against roughness 1");
  expect_different(a, c, 0.1f, 2.0f, -0.9f, 0.9f, "the non-metallic texel against the conductor");
}

// One plane with a 2 × 1 metallicRoughnessTexture (NEAREST): its left texel metallic (B 255,
// G 200), its right not (B 0): the left half renders as the untextured conductor (roughness
// factor 0.8 × 200 / 255), the right half as the untextured diffuse material, each
// against two untextured planes in the same places, within 3 standard errors.
TEST(TextureMetallicRoughness, AHalfMetalTextureShadesEachHalfAsItsMaterial) {
  const fs::path dir = temp_dir("half");
  write_png(dir / "half.png", 2, 1, {0, 200, 255, 0, 200, 0});
  json m = pbr(0.8, 0.7, 0.5, 1.0, 0.8);
  m["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}};
  const PassStats a = render(write_scene(dir, {{-2.0f, 2.0f, -0.9f, 0.9f, 0, 1, m}}, {"half.png"}, 0.3));
  const PassStats b = render(write_scene(dir, {{-2.0f, 0.0f, -0.9f, 0.9f, 0.0f, 0.5f, pbr(0.8, 0.7, 0.5, 1.0, 0.8 * 200.0 / 255.0)},
                                               {0.0f, 2.0f, -0.9f, 0.9f, 0.5f, 1.0f, pbr(0.8, 0.7, 0.5, 0.0, 0.8)}},
                                         {}, 0.3));
  expect_same(a, b, -2.0f, 0.0f, -0.9f, 0.9f, "the metallic half");
  expect_same(a, b, 0.0f, 2.0f, -0.9f, 0.9f, "the diffuse half");
}

// A glTF metal (metallicFactor 1) with a one-texel base colour texture renders as the
// untextured metal whose baseColorFactor is that texel's linear colour: the device's
// artist-friendly mapping of the texel's uplifted reflectance against the host's of the
// factor's, in X, Y and Z within 3 standard errors (and unlike the white factor alone);
// rough (roughness 0.6) and smooth (0, under the environment only).
TEST(TextureMetallicRoughness, ATexturedMetalsColourIsTheFactorsOfTheSameColour) {
  const fs::path dir = temp_dir("colour");
  const unsigned char texel[3] = {240, 170, 60};
  write_png(dir / "gold.png", 1, 1, {texel[0], texel[1], texel[2]});
  const double lin[3] = {srgb_to_linear(texel[0] / 255.0), srgb_to_linear(texel[1] / 255.0), srgb_to_linear(texel[2] / 255.0)};
  auto textured = [](double roughness) {
    json m = pbr(1.0, 1.0, 1.0, 1.0, roughness);
    m["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    return m;
  };
  const PassStats a = render(write_scene(dir, {{-2.0f, -0.1f, -0.9f, 0.9f, 0, 1, textured(0.6)}, {0.1f, 2.0f, -0.9f, 0.9f, 0, 1, textured(0.0)}},
                                         {"gold.png"}, 0.5));
  const PassStats b = render(write_scene(dir, {{-2.0f, -0.1f, -0.9f, 0.9f, 0, 1, pbr(lin[0], lin[1], lin[2], 1.0, 0.6)},
                                               {0.1f, 2.0f, -0.9f, 0.9f, 0, 1, pbr(lin[0], lin[1], lin[2], 1.0, 0.0)}},
                                         {}, 0.5));
  const PassStats c = render(write_scene(dir, {{-2.0f, -0.1f, -0.9f, 0.9f, 0, 1, pbr(1.0, 1.0, 1.0, 1.0, 0.6)},
                                               {0.1f, 2.0f, -0.9f, 0.9f, 0, 1, pbr(1.0, 1.0, 1.0, 1.0, 0.0)}},
                                         {}, 0.5));
  expect_same(a, b, -2.0f, -0.1f, -0.9f, 0.9f, "the rough textured metal");
  expect_same(a, b, 0.1f, 2.0f, -0.9f, 0.9f, "the smooth textured metal");
  expect_different(a, c, -2.0f, -0.1f, -0.9f, 0.9f, "the rough textured metal against white");
  expect_different(a, c, 0.1f, 2.0f, -0.9f, 0.9f, "the smooth textured metal against white");
}

// ---- STOKES_material roughness_texture ---------------------------------------------------------

// Three rows of planes (a conductor, a plastic and a dielectric), each
// with a 2 × 1 roughness_texture (NEAREST) whose left texel's G is 0 and right texel's 255:
// the left half renders as the untextured smooth material (a mirror), the right as the
// untextured one of the material's roughness, within 3 standard errors.
TEST(TextureRoughness, ZeroAndOneHalvesRenderAsTheSmoothAndTheRoughMaterial) {
  const fs::path dir = temp_dir("roughness");
  write_png(dir / "rough.png", 2, 1, {255, 0, 255, 0, 255, 0});
  auto conductor = [](double r, bool tex) {
    json s = {{"type", "conductor"}, {"eta", 0.3}, {"k", 3.0}, {"roughness", r}};
    if (tex) s["roughness_texture"] = {{"index", 0}};
    return json{{"extensions", {{"STOKES_material", s}}}};
  };
  auto plastic = [](double r, bool tex) {
    json s = {{"type", "plastic"}, {"reflectance", 0.4}, {"ior", 1.5}, {"roughness", r}};
    if (tex) s["roughness_texture"] = {{"index", 0}, {"texCoord", 0}};
    return json{{"extensions", {{"STOKES_material", s}}}};
  };
  auto dielectric = [](double r, bool tex) {
    json s = {{"type", "dielectric"}, {"ior", 1.5}, {"roughness", r}};
    if (tex) s["roughness_texture"] = {{"index", 0}};
    return json{{"extensions", {{"STOKES_material", s}}}};
  };
  const float rows[3][2] = {{0.35f, 0.95f}, {-0.3f, 0.3f}, {-0.95f, -0.35f}};
  json (*kinds[3])(double, bool) = {conductor, plastic, dielectric};
  std::vector<Quad> textured, plain;
  for (int r = 0; r < 3; ++r) {
    textured.push_back({-2.0f, 2.0f, rows[r][0], rows[r][1], 0, 1, kinds[r](0.3, true)});
    plain.push_back({-2.0f, 0.0f, rows[r][0], rows[r][1], 0.0f, 0.5f, kinds[r](0.0, false)});
    plain.push_back({0.0f, 2.0f, rows[r][0], rows[r][1], 0.5f, 1.0f, kinds[r](0.3, false)});
  }
  const PassStats a = render(write_scene(dir, textured, {"rough.png"}, 0.05, 300.0));
  const PassStats b = render(write_scene(dir, plain, {}, 0.05, 300.0));
  const char* names[3] = {"conductor", "plastic", "dielectric"};
  for (int r = 0; r < 3; ++r) {
    expect_same(a, b, -2.0f, 0.0f, rows[r][0], rows[r][1], std::string(names[r]) + ", the smooth half", 0.0);
    expect_same(a, b, 0.0f, 2.0f, rows[r][0], rows[r][1], std::string(names[r]) + ", the rough half");
  }
  for (int r = 0; r < 3; ++r) {  // the mirror and the rough material differ, so that the halves tell them apart
    const RegionEstimate smooth = region(b, -2.0f, 0.0f, rows[r][0], rows[r][1], 1), rough = region(b, 0.0f, 2.0f, rows[r][0], rows[r][1], 1);
    EXPECT_GT(std::fabs(smooth.mean - rough.mean), 5 * std::sqrt(smooth.se * smooth.se + rough.se * rough.se))
        << names[r] << ": " << smooth.mean << " vs " << rough.mean;
  }
}

// KHR_texture_transform on a roughness_texture: an offset of half the texture (REPEAT) swaps
// the halves of the conductor above: the left renders as the rough conductor, the right as
// the mirror, within 3 standard errors.
TEST(TextureRoughness, TextureTransformMovesTheRoughness) {
  const fs::path dir = temp_dir("transform");
  write_png(dir / "rough.png", 2, 1, {255, 0, 255, 0, 255, 0});
  auto conductor = [](double r, const json& texture) {
    json s = {{"type", "conductor"}, {"eta", 0.3}, {"k", 3.0}, {"roughness", r}};
    if (!texture.is_null()) s["roughness_texture"] = texture;
    return json{{"extensions", {{"STOKES_material", s}}}};
  };
  const json shifted = {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0.0}}}}}}};
  const PassStats a = render(write_scene(dir, {{-2.0f, 2.0f, -0.9f, 0.9f, 0, 1, conductor(0.3, shifted)}}, {"rough.png"}, 0.05, 300.0));
  const PassStats b = render(write_scene(dir, {{-2.0f, 0.0f, -0.9f, 0.9f, 0.0f, 0.5f, conductor(0.3, nullptr)},
                                               {0.0f, 2.0f, -0.9f, 0.9f, 0.5f, 1.0f, conductor(0.0, nullptr)}},
                                         {}, 0.05, 300.0));
  expect_same(a, b, -2.0f, 0.0f, -0.9f, 0.9f, "the left half (the right texel: rough)");
  expect_same(a, b, 0.0f, 2.0f, -0.9f, 0.9f, "the right half (the left texel: a mirror)", 0.0);
}

// ---- input errors and `stokes info` -------------------------------------------------------------

// A bad roughness_texture is an InputError naming the file, the material and the field: an
// index out of range, not an object, an index that is not an integer, a bad texCoord, a bad
// KHR_texture_transform, and on a type that has no roughness (diffuse).
TEST(TextureRoughness, BadTextureInfoIsAnInputErrorNamingFileMaterialAndField) {
  const fs::path dir = temp_dir("errors");
  write_png(dir / "rough.png", 2, 1, {255, 0, 255, 0, 255, 0});
  struct Case {
    json info;
    const char* type;
    const char* expect;
  } cases[] = {
      {{{"index", 3}}, "conductor", "STOKES_material.roughness_texture.index"},
      {"rough.png", "conductor", "STOKES_material.roughness_texture"},
      {{{"index", "0"}}, "dielectric", "STOKES_material.roughness_texture.index"},
      {{{"index", 0}, {"texCoord", -1}}, "plastic", "STOKES_material.roughness_texture.texCoord"},
      {{{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"scale", "big"}}}}}}, "conductor",
       "STOKES_material.roughness_texture.extensions.KHR_texture_transform.scale"},
      {{{"index", 0}}, "diffuse", "STOKES_material.roughness_texture"},
  };
  for (const Case& c : cases) {
    json s = {{"type", c.type}, {"roughness_texture", c.info}};
    if (std::string(c.type) == "conductor") s["metal"] = "Au";
    if (std::string(c.type) == "dielectric") s["ior"] = 1.5;
    if (std::string(c.type) == "plastic" || std::string(c.type) == "diffuse") s["reflectance"] = 0.5;
    json m = {{"name", "bad"}, {"extensions", {{"STOKES_material", s}}}};
    const fs::path file = write_scene(dir, {{-1, 1, -1, 1, 0, 1, m}}, {"rough.png"}, 1.0);
    try {
      load_gltf(file);
      ADD_FAILURE() << "no error for " << c.info.dump() << " (" << c.type << ")";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file.string()), std::string::npos) << what;
      EXPECT_NE(what.find("material 'bad'"), std::string::npos) << what;
      EXPECT_NE(what.find(c.expect), std::string::npos) << what;
    }
  }
}

// `stokes info` names what each texture is read as: a glTF metallicRoughnessTexture
// ("metallic-roughness of 'metal'") and a STOKES_material roughness_texture ("roughness of
// 'brushed'"), sharing one image, and warns about neither.
TEST(TextureRoughness, InfoListsTheTexturesUses) {
  const fs::path dir = temp_dir("info");
  write_png(dir / "rough.png", 2, 1, {255, 0, 255, 0, 255, 0});
  json metal = pbr(0.9, 0.8, 0.6, 1.0, 1.0);
  metal["name"] = "metal";
  metal["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}};
  const json brushed = {{"name", "brushed"},
                        {"extensions", {{"STOKES_material", {{"type", "conductor"}, {"metal", "Au"}, {"roughness", 0.4}, {"roughness_texture", {{"index", 0}}}}}}}};
  const fs::path file = write_scene(dir, {{-2, 0, -1, 1, 0, 1, metal}, {0, 2, -1, 1, 0, 1, brushed}}, {"rough.png"}, 1.0);
  const CommandResult r = run_command("'" + stokes_cli() + "' info '" + file.string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("metallic-roughness of 'metal'; roughness of 'brushed'"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("ignored"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("not rendered"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace stokes

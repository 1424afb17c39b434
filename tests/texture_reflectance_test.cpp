// STOKES_material reflectance_texture (docs/scene-format.md, "Reflectance textures"): a
// texture whose texels' uplifted spectra multiply a diffuse, plastic or fluorescent
// material's reflectance spectrum (of a fluorescent one only the elastic reflectance), on
// the device (kernels/texture.h: texture_lanes) through real renders of glTF files written
// here. Quads side by side under a uniform environment, one textured with a 3 x 1 texture
// (white, black, a grey; NEAREST) and the others the same material untextured and with
// reflectance 0; every pixel whose footprint lies inside one third of a quad is one
// independent estimate of that third's expectation, compared within 3 standard errors.
// And the loader's errors, naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/scene_tables.h"
#include "scene/gltf_loader.h"
#include "spectra/colour.h"
#include "support/expect_error.h"
#include "support/gltf_writer.h"
#include "support/scene_builder.h"
#include "support/texture_files.h"

namespace stokes {
namespace {

using namespace test;
using json = nlohmann::json;
namespace fs = std::filesystem;

fs::path temp_dir() { return scratch_dir("stokes_texture_reflectance_test"); }

// The texture: 3 x 1 texels, white, black and this grey (8-bit sRGB), read NEAREST and
// clamped, across each quad's width (u from 0 at its left edge to 1 at its right).
constexpr unsigned char kGrey = 128;
// An orthographic camera at (0, 0, 4) looking down -z (so that every point is seen at the
// same angle: a plastic's reflection depends on it) over x in [-K, K], y in [-1, 1].
constexpr float kDistance = 4.0f;
constexpr int kH = 24;  // image rows; 24 columns per quad

// Writes <name>/scene.gltf (+ scene.bin, texture.png): one quad per material (glTF JSON),
// quad q over x in [2q - K + 0.1, 2q - K + 1.9], y in [-0.9, 0.9] of the plane z = 0,
// facing +z, under a constant environment of radiance 1.
fs::path write_scene(const std::string& name, const std::vector<json>& materials) {
  const fs::path dir = temp_dir() / name;
  fs::create_directories(dir);
  const unsigned char texels[9] = {255, 255, 255, 0, 0, 0, kGrey, kGrey, kGrey};
  write_png(dir / "texture.png", 3, 1, 3, texels);
  const int k = int(materials.size());
  GltfWriter g;
  const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
  const int indices = g.add(idx, sizeof idx, 6, "SCALAR", 5123);
  for (int q = 0; q < k; ++q) {
    const float x0 = 2.0f * q - k + 0.1f, x1 = x0 + 1.8f;
    const float p[12] = {x0, -0.9f, 0, x1, -0.9f, 0, x1, 0.9f, 0, x0, 0.9f, 0};
    const float n[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const float uv[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    json attrs;
    attrs["POSITION"] = g.add(p, sizeof p, 4, "VEC3", 5126);
    g.accessors.back()["min"] = {x0, -0.9, 0};
    g.accessors.back()["max"] = {x1, 0.9, 0};
    attrs["NORMAL"] = g.add(n, sizeof n, 4, "VEC3", 5126);
    attrs["TEXCOORD_0"] = g.add(uv, sizeof uv, 4, "VEC2", 5126);
    g.meshes.push_back({{"primitives", json::array({{{"attributes", attrs}, {"indices", indices}, {"material", q}}})}});
    g.add_root({{"mesh", q}});
  }
  json doc;
  doc["asset"] = {{"version", "2.0"}};
  doc["extensionsUsed"] = json::array({"STOKES_material", "STOKES_environment"});
  doc["cameras"] = json::array(
      {{{"type", "orthographic"}, {"orthographic", {{"xmag", double(k)}, {"ymag", 1.0}, {"znear", 0.01}, {"zfar", 100.0}}}}});
  g.add_root({{"camera", 0}, {"translation", {0, 0, kDistance}}});
  doc["materials"] = materials;
  doc["images"] = json::array({{{"uri", "texture.png"}}});
  doc["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
  doc["samplers"] = json::array({{{"magFilter", 9728}, {"minFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33071}}});
  doc["extensions"] = {{"STOKES_environment", {{"spectrum", 1.0}, {"radiance", 1.0}}}};
  return g.write(dir, doc);
}

json stokes_material(json params, const char* name) {
  return {{"name", name}, {"extensions", {{"STOKES_material", std::move(params)}}}};
}

// `params` with the texture (glTF texture 0) as its reflectance_texture.
json textured(json params) {
  params["reflectance_texture"] = {{"index", 0}};
  return params;
}

// A spectral reflectance (not flat: the product is taken per wavelength).
const json kReflectance = {{"wavelengths", {360, 450, 550, 650, 830}}, {"values", {0.3, 0.8, 0.2, 0.6, 0.5}}};

RenderSettings settings(int quads, int depth = 3) {
  RenderSettings rs;
  rs.width = 24 * quads;
  rs.height = kH;
  rs.max_depth = uint32_t(depth);
  rs.seed = 7;
  return rs;
}

// The point of the plane z = 0 that the ray through image point (px, py) (pixels from the
// top-left) of the camera meets.
glm::vec2 plane_point(double px, double py, int w, int h) {
  const double sx = 2.0 * px / w - 1.0, sy = 1.0 - 2.0 * py / h;
  return glm::vec2(float(sx * w / h), float(sy));
}

// X, Y, Z over the pixels whose footprint lies inside third `third` (0 white, 1 black, 2
// grey) of quad q, or (third -1) inside the whole quad, 0.03 from every edge.
struct Cell {
  RegionEstimate xyz[3];
};
Cell cell(const PassStats& st, int quads, int q, int third) {
  const float x0 = 2.0f * q - quads + 0.1f;
  const float lo = third < 0 ? x0 : x0 + 0.6f * third, hi = third < 0 ? x0 + 1.8f : lo + 0.6f;
  constexpr float m = 0.03f;
  std::vector<double> v[3];
  for (int py = 0; py < st.height; ++py)
    for (int px = 0; px < st.width; ++px) {
      const glm::vec2 a = plane_point(px, py, st.width, st.height), b = plane_point(px + 1, py + 1, st.width, st.height);
      if (std::min(a.x, b.x) < lo + m || std::max(a.x, b.x) > hi - m || std::min(a.y, b.y) < -0.9f + m ||
          std::max(a.y, b.y) > 0.9f - m)
        continue;
      for (int c = 0; c < 3; ++c) v[c].push_back(st.xyz_mean[size_t(py * st.width + px) * 3 + size_t(c)]);
    }
  Cell out;
  for (int c = 0; c < 3; ++c) out.xyz[c] = region_estimate(v[c]);
  return out;
}

// a = scale × b in X, Y and Z, within 3 standard errors.
void expect_scaled(const Cell& a, const Cell& b, double scale, const std::string& what) {
  const char* names[3] = {"X", "Y", "Z"};
  for (int c = 0; c < 3; ++c) {
    ASSERT_GT(a.xyz[c].n, 40u) << what;
    ASSERT_GT(b.xyz[c].n, 40u) << what;
    const double se = std::hypot(a.xyz[c].se, scale * b.xyz[c].se);
    EXPECT_NEAR(a.xyz[c].mean, scale * b.xyz[c].mean, 3 * se) << what << ": " << names[c] << ", se " << se;
  }
}

void expect_black(const Cell& a, const std::string& what) {
  ASSERT_GT(a.xyz[1].n, 40u) << what;
  for (int c = 0; c < 3; ++c) EXPECT_EQ(a.xyz[c].mean, 0.0) << what;
}

void expect_lit(const Cell& a, const std::string& what) {
  ASSERT_GT(a.xyz[1].n, 40u) << what;
  EXPECT_GT(a.xyz[1].mean, 0.05) << what;
}

// A camera polariser (the polarised path state from the camera on): with Stokes output
// (four rows, which cannot fold into one throughput) the diffuse vertices are the polarised
// kernel's.
void add_camera_polarizer(Scene& s) {
  CameraFilter f;
  f.type = MaterialType::kPolarizer;
  f.angle_rad = 0.3;
  s.camera.filters.push_back(f);
}

// ---- diffuse ----------------------------------------------------------------------------------

// (a) The white third of a textured diffuse quad is the untextured material, the black
// third black; (b) the grey third is g' times the untextured material, g' the uplift of the
// grey's linear value (a flat spectrum). In the plain and the polarised diffuse kernels.
TEST(ReflectanceTexture, DiffuseWhiteIsTheMaterialBlackIsBlackGreyScalesIt) {
  const json diffuse = {{"type", "diffuse"}, {"reflectance", kReflectance}};
  const fs::path file = write_scene("diffuse", {stokes_material(textured(diffuse), "textured"),
                                                stokes_material(diffuse, "untextured")});
  Scene scene = load_gltf(file);
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  ASSERT_EQ(scene.materials[0].reflectance_texture, 0);
  const double g = srgb_to_linear(kGrey / 255.0);
  const SigmoidPolynomial gp = fit_sigmoid_polynomial({g, g, g});
  const double g_uplift = gp(550.0);
  EXPECT_NEAR(gp(400.0), g_uplift, 1e-12);  // a grey's uplift is flat
  for (int polarised = 0; polarised < 2; ++polarised) {
    const std::string what = polarised ? "polarised kernel" : "plain kernel";
    if (polarised) add_camera_polarizer(scene);
    const SceneTables tables = build_scene_tables(scene);
    for (const std::string& w : tables.warnings) ADD_FAILURE() << w;
    RenderSettings rs = settings(2);
    rs.stokes = polarised != 0;
    const PassStats st = render_passes(scene, rs, 12);
    const Cell untextured = cell(st, 2, 1, -1);
    expect_lit(untextured, what);
    expect_scaled(cell(st, 2, 0, 0), untextured, 1.0, what + ", white third");
    expect_black(cell(st, 2, 0, 1), what + ", black third");
    expect_scaled(cell(st, 2, 0, 2), untextured, g_uplift, what + ", grey third");
  }
}

// ---- plastic ----------------------------------------------------------------------------------

// (c) The texture scales a plastic's Lambertian base only: the white third is the
// untextured plastic, the black third the coating's reflection alone (a plastic of
// reflectance 0). In the polarised plastic kernel and, polarisation off, the plain one.
TEST(ReflectanceTexture, PlasticBlackShowsTheCoatingAlone) {
  const json plastic = {{"type", "plastic"}, {"reflectance", kReflectance}, {"ior", 1.5}, {"roughness", 0.2}};
  json black = plastic;
  black["reflectance"] = 0.0;
  const fs::path file = write_scene("plastic", {stokes_material(textured(plastic), "textured"),
                                                stokes_material(plastic, "untextured"),
                                                stokes_material(black, "reflectance 0")});
  const Scene scene = load_gltf(file);
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  for (int polarisation = 1; polarisation >= 0; --polarisation) {
    const std::string what = polarisation ? "polarised kernel" : "plain kernel";
    RenderSettings rs = settings(3);
    rs.polarisation = polarisation != 0;
    const PassStats st = render_passes(scene, rs, 12);
    const Cell untextured = cell(st, 3, 1, -1), coating = cell(st, 3, 2, -1);
    ASSERT_GT(coating.xyz[1].n, 40u) << what;
    EXPECT_GT(coating.xyz[1].mean, 0.02) << what << ", the coating";
    EXPECT_GT(untextured.xyz[1].mean, 2 * coating.xyz[1].mean) << what;
    expect_scaled(cell(st, 3, 0, 0), untextured, 1.0, what + ", white third");
    expect_scaled(cell(st, 3, 0, 1), coating, 1.0, what + ", black third");
  }
}

// ---- fluorescent ------------------------------------------------------------------------------

// (d) The texture scales a fluorescent material's elastic reflectance, not its
// re-radiation: the black third is the same material with reflectance 0 (fluorescence
// only), the white third the untextured material. The reflectance is 0 inside the
// excitation band, so that the parametric matrix's fluorescent part (absorption x̂ (1 − r))
// is the same for both. With fluorescence off (shaded as diffuse) the same texture applies
// to the reflectance: white as untextured, black black.
TEST(ReflectanceTexture, FluorescentTextureScalesTheElasticReflectanceOnly) {
  const json r = {{"wavelengths", {300, 490, 500, 560, 620, 700, 830}}, {"values", {0, 0, 0.5, 0.2, 0.7, 0.4, 0.4}}};
  const json fluorescent = {{"type", "fluorescent"},
                            {"excitation", {{"wavelengths", {400, 420, 480, 500}}, {"values", {0, 1, 1, 0}}}},
                            {"emission", {{"wavelengths", {540, 570, 620, 660}}, {"values", {0, 1, 1, 0}}}},
                            {"yield", 0.8},
                            {"reflectance", r}};
  json elastic_black = fluorescent;
  elastic_black["reflectance"] = 0.0;
  const fs::path file = write_scene("fluorescent", {stokes_material(textured(fluorescent), "textured"),
                                                    stokes_material(fluorescent, "untextured"),
                                                    stokes_material(elastic_black, "reflectance 0")});
  const Scene scene = load_gltf(file);
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  ASSERT_EQ(scene.materials[0].type, MaterialType::kFluorescent);
  ASSERT_EQ(scene.materials[0].reflectance_texture, 0);
  for (int fluorescence = 1; fluorescence >= 0; --fluorescence) {
    const std::string what = fluorescence ? "fluorescence on" : "fluorescence off";
    RenderSettings rs = settings(3, 2);
    rs.fluorescence = fluorescence != 0;
    const PassStats st = render_passes(scene, rs, fluorescence ? 16 : 8);
    const Cell untextured = cell(st, 3, 1, -1), fluorescence_only = cell(st, 3, 2, -1);
    expect_lit(untextured, what);
    expect_scaled(cell(st, 3, 0, 0), untextured, 1.0, what + ", white third");
    if (fluorescence) {
      expect_lit(fluorescence_only, what + ", reflectance 0");
      EXPECT_GT(untextured.xyz[1].mean, 1.5 * fluorescence_only.xyz[1].mean) << what;
      expect_scaled(cell(st, 3, 0, 1), fluorescence_only, 1.0, what + ", black third");
    } else {
      expect_black(fluorescence_only, what + ", reflectance 0");
      expect_black(cell(st, 3, 0, 1), what + ", black third");
    }
  }
}

// ---- the loader -------------------------------------------------------------------------------

// The textureInfo's texCoord, KHR_texture_transform and the texture's sampler are read as
// for a core material's textures.
TEST(ReflectanceTextureLoader, SamplingIsReadAsForGltfTextures) {
  json params = {{"type", "plastic"}, {"reflectance", 0.5}};
  params["reflectance_texture"] = {
      {"index", 0},
      {"texCoord", 0},
      {"extensions", {{"KHR_texture_transform", {{"offset", {0.25, 0.5}}, {"scale", {2.0, 3.0}}}}}}};
  const Scene s = load_gltf(write_scene("sampling", {stokes_material(params, "p")}));
  const Material& m = s.materials[0];
  EXPECT_EQ(m.reflectance_texture, 0);
  EXPECT_EQ(m.reflectance_sampling.texcoord, 0);
  EXPECT_TRUE(m.reflectance_sampling.nearest);
  EXPECT_EQ(m.reflectance_sampling.wrap_s, TextureWrap::kClampToEdge);
  EXPECT_FLOAT_EQ(m.reflectance_sampling.transform[0], 2.0f);
  EXPECT_FLOAT_EQ(m.reflectance_sampling.transform[4], 3.0f);
  EXPECT_FLOAT_EQ(m.reflectance_sampling.transform[2], 0.25f);
  EXPECT_FLOAT_EQ(m.reflectance_sampling.transform[5], 0.5f);
  EXPECT_EQ(m.base_color_texture, -1);  // not the base colour's (which would replace the reflectance)
  const TextureTables t = build_texture_tables(s);
  ASSERT_EQ(t.material_reflectance.size(), 1u);
  EXPECT_EQ(t.material_reflectance[0], 0);
  EXPECT_EQ(t.material_texture[0], -1);
  ASSERT_EQ(t.uses.size(), 1u);  // what `stokes info` names its use
  EXPECT_EQ(t.uses[0].role, "reflectance");
}

std::string load_error(const std::string& name, const json& params) {
  return input_error_message([&] { load_gltf(write_scene(name, {stokes_material(params, "m")})); });
}

TEST(ReflectanceTextureLoader, ABadIndexIsNamed) {
  json params = {{"type", "diffuse"}, {"reflectance", 0.5}};
  params["reflectance_texture"] = {{"index", 3}};
  std::string e = load_error("bad_index", params);
  EXPECT_CONTAINS(e, "material 'm' (index 0)");
  EXPECT_CONTAINS(e, "STOKES_material.reflectance_texture.index 3 is out of range (1 textures)");
  params["reflectance_texture"] = {{"index", -1}};
  e = load_error("negative_index", params);
  EXPECT_CONTAINS(e, "STOKES_material.reflectance_texture.index: must not be negative");
  params["reflectance_texture"] = {{"texCoord", 0}};
  e = load_error("no_index", params);
  EXPECT_CONTAINS(e, "STOKES_material.reflectance_texture.index: missing");
  params["reflectance_texture"] = 0;
  e = load_error("not_an_object", params);
  EXPECT_CONTAINS(e, "STOKES_material.reflectance_texture: expected a textureInfo object");
  params["reflectance_texture"] = {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"scale", {1.0}}}}}}};
  e = load_error("bad_transform", params);
  EXPECT_CONTAINS(e, "STOKES_material.reflectance_texture.extensions.KHR_texture_transform.scale: expected 2 numbers");
}

TEST(ReflectanceTextureLoader, ATypeThatTakesNoReflectanceTextureIsNamed) {
  for (const json& params : {json{{"type", "conductor"}, {"metal", "Au"}}, json{{"type", "dielectric"}, {"ior", 1.5}},
                             json{{"type", "emitter"}, {"spectrum", 1.0}}}) {
    json p = params;
    p["reflectance_texture"] = {{"index", 0}};
    const std::string e = load_error("wrong_type", p);
    EXPECT_CONTAINS(e, "material 'm' (index 0): STOKES_material.reflectance_texture: type '" +
                           params["type"].get<std::string>() + "' takes no reflectance texture");
    EXPECT_CONTAINS(e, "diffuse, plastic and fluorescent");
  }
}

}  // namespace
}  // namespace stokes

// The glTF loader (host/scene): geometry and node transforms, .gltf/.glb/data-URI/external
// buffers, cameras, KHR_lights_punctual, core material mapping, STOKES_material (including
// the sheets: polarizer, retarder, rotator, filter), STOKES_environment, STOKES_camera
// filters, and the error messages for bad input. Fixtures: tests/data/scene/
// (make_glb.py writes the binary ones) and small scenes written to a temporary directory.
#include "scene/scene.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "support/expect_error.h"
#include "scene/gltf_loader.h"
#include "spectra/colour.h"
#include "spectra/reradiation.h"
#include "spectra/spectrum.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace stokes;
using stokes::test::input_error_message;

const fs::path kData = fs::path(STOKES_TEST_DATA_DIR) / "scene";
const fs::path kExamples = fs::path(STOKES_TEST_DATA_DIR) / ".." / ".." / "docs" / "examples";
const fs::path kRepoData = fs::path(STOKES_TEST_DATA_DIR) / ".." / ".." / "data";
const fs::path kBfcDir = kRepoData / "fluorescence" / "bispectral_BFC450";
constexpr double kPi = 3.14159265358979323846;

// Scenes written by the tests go here; removed when the test program exits.
fs::path temp_dir() {
  struct TempDir {
    fs::path path = fs::temp_directory_path() / ("stokes_scene_test_" + std::to_string(getpid()));
    TempDir() { fs::create_directories(path); }
    ~TempDir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const TempDir dir;
  return dir.path;
}

fs::path write_file(const std::string& name, const std::string& text) {
  fs::path p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

fs::path write_scene(const std::string& name, const json& doc) {
  return write_file(name, doc.dump(1));
}

// ---- building buffers -------------------------------------------------------------------------
struct Bytes {
  std::vector<unsigned char> data;
  Bytes& f32(std::initializer_list<float> v) {
    for (float f : v) {
      unsigned char b[4];
      std::memcpy(b, &f, 4);
      data.insert(data.end(), b, b + 4);
    }
    return *this;
  }
  Bytes& u16(std::initializer_list<uint16_t> v) {
    for (uint16_t u : v) {
      data.push_back(uint8_t(u & 0xff));
      data.push_back(uint8_t(u >> 8));
    }
    return *this;
  }
  std::string data_uri() const {
    static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out = "data:application/octet-stream;base64,";
    for (size_t i = 0; i < data.size(); i += 3) {
      uint32_t n = uint32_t(data[i]) << 16;
      if (i + 1 < data.size()) n |= uint32_t(data[i + 1]) << 8;
      if (i + 2 < data.size()) n |= data[i + 2];
      out += kAlphabet[(n >> 18) & 63];
      out += kAlphabet[(n >> 12) & 63];
      out += i + 1 < data.size() ? kAlphabet[(n >> 6) & 63] : '=';
      out += i + 2 < data.size() ? kAlphabet[n & 63] : '=';
    }
    return out;
  }
};

// One triangle (0,0,0), (1,0,0), (0,1,0) in the z = 0 plane, using material 0.
json triangle_scene() {
  json doc = json::parse(R"({
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "buffers": [{"byteLength": 36}]
  })");
  doc["buffers"][0]["uri"] = Bytes().f32({0, 0, 0, 1, 0, 0, 0, 1, 0}).data_uri();
  return doc;
}

json with_material(json doc, const json& material) {
  doc["materials"] = json::array({material});
  return doc;
}

json stokes_material_json(const json& ext) {
  return {{"name", "m"}, {"extensions", {{"STOKES_material", ext}}}};
}

Material load_stokes_material(const std::string& name, const std::string& ext) {
  Scene s = load_gltf(
      write_scene(name + ".gltf", with_material(triangle_scene(), stokes_material_json(json::parse(ext)))));
  EXPECT_FALSE(s.materials.empty());
  return s.materials.at(0);
}

// The message of the InputError that f throws ("" and a test failure if none).

void expect_contains(const std::string& message, const std::vector<std::string>& parts) {
  for (const auto& p : parts)
    EXPECT_NE(message.find(p), std::string::npos) << "'" << p << "' not in: " << message;
}

// A STOKES_material that must be refused: the message names the file, the material and `parts`.
void expect_bad_material(const std::string& name, const std::string& ext,
                         const std::vector<std::string>& parts) {
  SCOPED_TRACE(name);
  fs::path p =
      write_scene(name + ".gltf", with_material(triangle_scene(), stokes_material_json(json::parse(ext))));
  std::string msg = input_error_message([&] { load_gltf(p); });
  expect_contains(msg, {name + ".gltf", "material 'm'"});
  expect_contains(msg, parts);
}

void expect_near_vec(const glm::vec3& got, const glm::vec3& want, double tol = 1e-5) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

double luminous_integral(const Spectrum& s) {  // 683 ∫ s ȳ dλ, 1 nm steps
  const CieObserver& cie = cie1931();
  double y = 0.0;
  for (size_t i = 0; i < cie.y.wavelengths().size(); ++i) y += s(cie.y.wavelengths()[i]) * cie.y.values()[i];
  return 683.0 * y;
}

// ---- geometry ---------------------------------------------------------------------------------
TEST(SceneGeometry, NestedRotatedScaledNodesLandWhereExpected) {
  Scene s = load_gltf(kData / "nested.gltf");
  EXPECT_EQ(s.source, (kData / "nested.gltf").string());
  // Only the default scene (index 1): nodes "child" and "mirror", not "other-scene".
  ASSERT_EQ(s.triangles.size(), 2u);
  ASSERT_EQ(s.positions.size(), 6u);
  ASSERT_EQ(s.normals.size(), 6u);
  ASSERT_EQ(s.texcoords.size(), 6u);
  // child: T(1,2,3) Rz(90°) S(2) T(1,0,0) S(1,3,1): (x,y,z) -> (1 - 6y, 4 + 2x, 3 + 2z)
  expect_near_vec(s.positions[0], {1, 4, 3});
  expect_near_vec(s.positions[1], {1, 6, 3});
  expect_near_vec(s.positions[2], {-5, 4, 3});
  // Normals by the inverse transpose: (1,1,0)/√2 -> Rz(90°) diag(1/2, 1/6, 1/2) -> (-1, 3, 0)/√10.
  expect_near_vec(s.normals[0], {0, 0, 1});
  expect_near_vec(s.normals[1], glm::vec3(-1, 3, 0) / float(std::sqrt(10.0)));
  expect_near_vec(s.normals[2], {0, 0, 1});
  EXPECT_EQ(s.triangles[0].v, (std::array<uint32_t, 3>{0, 1, 2}));
  // mirror: T(1,2,3) Rz(90°) S(2) · [T(0,0,5) diag(1,1,-1)]: (x,y,z) -> (1 - 2y, 2 + 2x, 13 - 2z)
  expect_near_vec(s.positions[3], {1, 2, 13});
  expect_near_vec(s.positions[4], {1, 4, 13});
  expect_near_vec(s.positions[5], {-1, 2, 13});
  expect_near_vec(s.normals[3], {0, 0, -1});
  expect_near_vec(s.normals[4], glm::vec3(-1, 1, 0) / float(std::sqrt(2.0)));
  // Negative determinant: winding flipped, so the geometric normal agrees with the shading normal.
  EXPECT_EQ(s.triangles[1].v, (std::array<uint32_t, 3>{3, 5, 4}));
  const auto& t = s.triangles[1].v;
  glm::vec3 gn = glm::cross(s.positions[t[1]] - s.positions[t[0]], s.positions[t[2]] - s.positions[t[0]]);
  EXPECT_GT(glm::dot(gn, s.normals[3]), 0.0f);
  // No material in the file: the default diffuse material.
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "default");
  EXPECT_EQ(s.materials[0].type, MaterialType::kDiffuse);
  EXPECT_DOUBLE_EQ(s.materials[0].reflectance(550.0), 0.8);
  EXPECT_EQ(s.triangles[0].material, 0u);
  Bounds3 b = s.bounds();
  expect_near_vec(b.lo, {-5, 2, 3});
  expect_near_vec(b.hi, {1, 6, 13});
}

TEST(SceneGeometry, ExternalBufferAndComponentTypes) {
  Scene s = load_gltf(kData / "external.gltf");
  // Three primitives (u8, u16, u32 indices) without normals: flat shading, 3 vertices each.
  ASSERT_EQ(s.triangles.size(), 3u);
  ASSERT_EQ(s.positions.size(), 9u);
  for (int p = 0; p < 3; ++p) {
    expect_near_vec(s.positions[size_t(3 * p + 1)], {1, 0, 0});
    expect_near_vec(s.positions[size_t(3 * p + 2)], {0, 1, 0});
    for (int k = 0; k < 3; ++k) expect_near_vec(s.normals[size_t(3 * p + k)], {0, 0, 1});
  }
  // Normalized u8 and u16 texture coordinates.
  EXPECT_FLOAT_EQ(s.texcoords[1].x, 1.0f);
  EXPECT_FLOAT_EQ(s.texcoords[2].y, 1.0f);
  EXPECT_FLOAT_EQ(s.texcoords[4].x, 1.0f);
  EXPECT_NEAR(s.texcoords[5].y, 13107.0 / 65535.0, 1e-7);
  EXPECT_FLOAT_EQ(s.texcoords[8].y, 0.0f);  // none in the file
}

TEST(SceneGeometry, GlbStripFanPointsAndTexture) {
  Scene s = load_gltf(kData / "primitives.glb");
  // Strip of 4 -> 2 triangles, fan of 4 -> 2 triangles, points skipped with a warning.
  ASSERT_EQ(s.triangles.size(), 4u);
  ASSERT_EQ(s.positions.size(), 12u);
  bool warned = false;
  for (const auto& w : s.warnings) warned |= w.find("points and lines") != std::string::npos;
  EXPECT_TRUE(warned);
  expect_near_vec(s.positions[3], {1, 0, 0});  // strip triangle 1 = (v1, v3, v2)
  expect_near_vec(s.positions[4], {1, 1, 0});
  expect_near_vec(s.positions[5], {0, 1, 0});
  expect_near_vec(s.positions[6], {3, 0, 0});  // fan triangle 0 = (v1, v2, v0)
  expect_near_vec(s.positions[7], {3, 1, 0});
  expect_near_vec(s.positions[8], {2, 0, 0});
  for (const auto& n : s.normals) expect_near_vec(n, {0, 0, 1});
  EXPECT_FLOAT_EQ(s.texcoords[6].x, 1.0f);
  EXPECT_FLOAT_EQ(s.texcoords[6].y, 1.0f);
  EXPECT_FLOAT_EQ(s.texcoords[8].y, 1.0f);
  // The embedded PNG, sRGB decoded to linear; alpha stays linear.
  ASSERT_EQ(s.textures.size(), 1u);
  const Texture& t = s.textures[0];
  EXPECT_EQ(t.name, "checker");
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 2);
  ASSERT_EQ(t.rgba.size(), 16u);
  EXPECT_FLOAT_EQ(t.rgba[0], 1.0f);
  EXPECT_FLOAT_EQ(t.rgba[1], 0.0f);
  EXPECT_FLOAT_EQ(t.rgba[5], 1.0f);
  EXPECT_NEAR(t.rgba[7], 128.0 / 255.0, 1e-6);
  EXPECT_FLOAT_EQ(t.rgba[10], 1.0f);
  EXPECT_NEAR(t.rgba[12], std::pow((188.0 / 255.0 + 0.055) / 1.055, 2.4), 1e-6);
  ASSERT_EQ(s.materials.size(), 1u);  // every primitive that is drawn has material 0
  EXPECT_EQ(s.materials[0].base_color_texture, 0);
  EXPECT_EQ(s.materials[0].type, MaterialType::kDiffuse);
  // The camera in the .glb.
  EXPECT_TRUE(s.camera.from_file);
  EXPECT_EQ(s.camera.name, "glb-camera");
  expect_near_vec(s.camera.position, {1.5, 0.5, 4});
  EXPECT_FLOAT_EQ(s.camera.yfov, 0.5f);
  EXPECT_FLOAT_EQ(s.camera.aspect_ratio, 1.5f);
  EXPECT_FLOAT_EQ(s.camera.znear, 0.1f);
}

TEST(SceneGeometry, DataUriIndexedTriangles) {
  Bytes b;
  b.f32({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}).u16({0, 1, 2, 0, 2, 3});
  json doc = json::parse(R"({
    "asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "translation": [0, 0, -2]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
                  {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
    "buffers": [{"byteLength": 60}]
  })");
  doc["buffers"][0]["uri"] = b.data_uri();
  Scene s = load_gltf(write_scene("datauri_quad.gltf", doc));
  ASSERT_EQ(s.triangles.size(), 2u);
  expect_near_vec(s.positions[4], {1, 1, -2});
  EXPECT_TRUE(s.warnings.empty());
}

// ---- cameras ----------------------------------------------------------------------------------
json camera_scene() {
  json doc = triangle_scene();
  doc.erase("materials");
  doc["meshes"][0]["primitives"][0].erase("material");
  const double s = std::sin(kPi / 4), c = std::cos(kPi / 4);
  doc["scenes"][0]["nodes"] = {0, 1, 2, 3};
  doc["nodes"].push_back({{"name", "ortho-node"}, {"camera", 0}});
  doc["nodes"].push_back(
      {{"name", "node-a"}, {"camera", 1}, {"translation", {1, 2, 3}}, {"rotation", {0, s, 0, c}}});
  doc["nodes"].push_back({{"name", "node-b"}, {"camera", 2}, {"translation", {0, 0, 10}}});
  doc["cameras"] = json::parse(R"([
    {"name": "top", "type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 100}},
    {"name": "cam-a", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.05}},
    {"name": "cam-b", "type": "perspective", "perspective": {"yfov": 0.3, "znear": 0.05, "aspectRatio": 2}}
  ])");
  return doc;
}

TEST(SceneCamera, FirstCameraInNodeOrderOrthographicToo) {
  json doc = camera_scene();
  Scene first = load_gltf(write_scene("cameras_ortho_first.gltf", doc));
  EXPECT_EQ(first.camera.name, "top");
  EXPECT_EQ(first.camera.projection, CameraProjection::kOrthographic);
  EXPECT_FLOAT_EQ(first.camera.ymag, 1.0f);
  EXPECT_FLOAT_EQ(first.camera.aspect_ratio, 1.0f);  // xmag / ymag
  EXPECT_TRUE(first.warnings.empty());
  doc["scenes"][0]["nodes"] = {0, 2, 3, 1};  // cam-a first in node order
  Scene s = load_gltf(write_scene("cameras.gltf", doc));
  EXPECT_EQ(s.camera.name, "cam-a");
  EXPECT_EQ(s.camera.projection, CameraProjection::kPerspective);
  EXPECT_TRUE(s.camera.from_file);
  expect_near_vec(s.camera.position, {1, 2, 3});
  // Rotated 90° about +Y: looking down -X.
  expect_near_vec(s.camera.forward, {-1, 0, 0});
  expect_near_vec(s.camera.up, {0, 1, 0});
  expect_near_vec(s.camera.right, {0, 0, -1});
  EXPECT_FLOAT_EQ(s.camera.yfov, 0.8f);
  EXPECT_FLOAT_EQ(s.camera.aspect_ratio, 0.0f);
}

TEST(SceneCamera, SelectByCameraNameOrNodeName) {
  fs::path p = write_scene("cameras_by_name.gltf", camera_scene());
  LoadOptions by_camera;
  by_camera.camera_name = "cam-b";
  Scene s = load_gltf(p, by_camera);
  EXPECT_EQ(s.camera.name, "cam-b");
  expect_near_vec(s.camera.position, {0, 0, 10});
  EXPECT_FLOAT_EQ(s.camera.aspect_ratio, 2.0f);
  LoadOptions by_node;
  by_node.camera_name = "node-a";
  EXPECT_EQ(load_gltf(p, by_node).camera.name, "cam-a");
}

TEST(SceneCamera, UnknownNameIsAnError) {
  fs::path p = write_scene("cameras_bad_name.gltf", camera_scene());
  LoadOptions missing;
  missing.camera_name = "nope";
  expect_contains(input_error_message([&] { load_gltf(p, missing); }),
                  {"cameras_bad_name.gltf", "'nope'", "cam-a", "cam-b", "top", "node-b"});
}

TEST(SceneCamera, FramingFallback) {
  json doc = triangle_scene();
  doc["meshes"][0]["primitives"][0].erase("material");
  fs::path p = write_scene("no_camera.gltf", doc);
  for (float aspect : {1.5f, 0.5f}) {
    LoadOptions o;
    o.default_aspect = aspect;
    Scene s = load_gltf(p, o);
    EXPECT_FALSE(s.camera.from_file);
    const double half_v = 20.0 * kPi / 180.0;
    // the unit triangle's box (z = 0) spans 90 % of the limiting side: 0.5 = 0.9 tan(half) d
    const double tan_half = std::min(std::tan(half_v), std::tan(half_v) * aspect);
    const double d = 0.5 / (0.9 * tan_half);
    expect_near_vec(s.camera.position, {0.5, 0.5, float(d)});
    expect_near_vec(s.camera.forward, {0, 0, -1});
    expect_near_vec(s.camera.up, {0, 1, 0});
    EXPECT_NEAR(s.camera.yfov, 2 * half_v, 1e-6);
    EXPECT_FLOAT_EQ(s.camera.aspect_ratio, aspect);
  }
}

// ---- lights -----------------------------------------------------------------------------------
TEST(SceneLights, PunctualLightsPhotometricToRadiometric) {
  json doc = triangle_scene();
  doc["meshes"][0]["primitives"][0].erase("material");
  doc["extensionsUsed"] = {"KHR_lights_punctual"};
  doc["extensions"] = json::parse(R"({"KHR_lights_punctual": {"lights": [
    {"name": "bulb", "type": "point", "intensity": 683, "color": [1, 1, 1]},
    {"name": "sun", "type": "directional", "intensity": 2.5, "color": [1, 0.5, 0.25]},
    {"name": "cone", "type": "spot", "intensity": 10, "range": 20,
     "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.5}}]}})");
  const double s = std::sin(-kPi / 4), c = std::cos(-kPi / 4);  // -90° about X: -Z -> -Y
  doc["scenes"][0]["nodes"] = {0, 1, 2, 3};
  doc["nodes"].push_back(
      {{"translation", {1, 2, 3}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  doc["nodes"].push_back(
      {{"rotation", {s, 0, 0, c}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  doc["nodes"].push_back({{"translation", {0, 5, 0}},
                          {"rotation", {s, 0, 0, c}},
                          {"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}});
  Scene sc = load_gltf(write_scene("lights.gltf", doc));
  ASSERT_EQ(sc.lights.size(), 3u);
  const PunctualLight& bulb = sc.lights[0];
  EXPECT_EQ(bulb.type, LightType::kPoint);
  EXPECT_EQ(bulb.name, "bulb");
  expect_near_vec(bulb.position, {1, 2, 3});
  // 683 ∫ emission ȳ dλ gives the photometric intensity back; the shape is the colour's spectrum.
  EXPECT_NEAR(luminous_integral(bulb.emission), 683.0, 1e-9 * 683.0);
  Spectrum white = rgb_illuminant_spectrum({1, 1, 1});
  EXPECT_NEAR(bulb.emission(450) / bulb.emission(600), white(450) / white(600), 1e-9);

  const PunctualLight& sun = sc.lights[1];
  EXPECT_EQ(sun.type, LightType::kDirectional);
  EXPECT_NEAR(luminous_integral(sun.emission), 2.5, 1e-9);
  expect_near_vec(sun.direction, {0, -1, 0});
  Spectrum warm = rgb_illuminant_spectrum({1, 0.5, 0.25});
  EXPECT_NEAR(sun.emission(450) / sun.emission(620), warm(450) / warm(620), 1e-9);

  const PunctualLight& cone = sc.lights[2];
  EXPECT_EQ(cone.type, LightType::kSpot);
  EXPECT_NEAR(luminous_integral(cone.emission), 10.0, 1e-8);
  expect_near_vec(cone.position, {0, 5, 0});
  expect_near_vec(cone.direction, {0, -1, 0});
  EXPECT_FLOAT_EQ(cone.inner_cone, 0.1f);
  EXPECT_FLOAT_EQ(cone.outer_cone, 0.5f);
  EXPECT_FLOAT_EQ(cone.range, 20.0f);
}

// ---- core materials ---------------------------------------------------------------------------
TEST(SceneMaterials, CoreMaterialMapping) {
  json doc = triangle_scene();
  doc["materials"] = json::parse(R"([
    {"name": "plain", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.5, 0.2, 1], "metallicFactor": 0, "roughnessFactor": 0.5}},
    {"name": "metal", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.6, 0.3, 1], "metallicFactor": 1, "roughnessFactor": 0.4}},
    {"name": "glass", "pbrMetallicRoughness": {"roughnessFactor": 0.2},
     "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1}, "KHR_materials_ior": {"ior": 1.7}}},
    {"name": "glass-default-ior", "extensions": {"KHR_materials_transmission": {"transmissionFactor": 0.5}}},
    {"name": "lamp", "emissiveFactor": [1, 0.5, 0.25], "doubleSided": true,
     "pbrMetallicRoughness": {"metallicFactor": 0},
     "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}}}
  ])");
  doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}});  // no material
  Scene s = load_gltf(write_scene("core_materials.gltf", doc));
  ASSERT_EQ(s.materials.size(), 6u);

  const Material& plain = s.materials[0];
  EXPECT_EQ(plain.name, "plain");
  EXPECT_EQ(plain.type, MaterialType::kDiffuse);
  Spectrum base = rgb_reflectance_spectrum({0.8, 0.5, 0.2});
  for (double l : {450.0, 550.0, 650.0}) EXPECT_NEAR(plain.reflectance(l), base(l), 1e-12);
  EXPECT_FALSE(plain.emissive);

  const Material& metal = s.materials[1];
  EXPECT_EQ(metal.type, MaterialType::kConductor);
  EXPECT_NEAR(metal.roughness, 0.16, 1e-12);
  Spectrum r = rgb_reflectance_spectrum({0.9, 0.6, 0.3});
  for (double l : {450.0, 600.0}) {
    // Gulbrandsen 2014 with reflectivity = edge tint = the base colour spectrum.
    const double rr = std::min(r(l), 0.99), sr = std::sqrt(rr);
    const double n = rr * (1 - rr) / (1 + rr) + (1 - rr) * (1 + sr) / (1 - sr);
    const double k = std::sqrt(std::max(0.0, (rr * (n + 1) * (n + 1) - (n - 1) * (n - 1)) / (1 - rr)));
    EXPECT_NEAR(metal.eta(l), n, 1e-9) << l;
    EXPECT_NEAR(metal.k(l), k, 1e-9) << l;
    // ...whose normal-incidence Fresnel reflectance is the base colour.
    const double F0 = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
    EXPECT_NEAR(F0, rr, 1e-9) << l;
  }

  const Material& glass = s.materials[2];
  EXPECT_EQ(glass.type, MaterialType::kDielectric);
  EXPECT_EQ(glass.ior_model, IorModel::kConstant);
  EXPECT_DOUBLE_EQ(glass.ior, 1.7);
  EXPECT_NEAR(glass.roughness, 0.04, 1e-12);
  EXPECT_DOUBLE_EQ(s.materials[3].ior, 1.5);
  EXPECT_EQ(s.materials[3].type, MaterialType::kDielectric);

  const Material& lamp = s.materials[4];
  EXPECT_EQ(lamp.type, MaterialType::kDiffuse);
  EXPECT_TRUE(lamp.emissive);
  EXPECT_TRUE(lamp.two_sided);
  Spectrum e = rgb_illuminant_spectrum({4, 2, 1});
  for (double l : {450.0, 550.0, 650.0}) EXPECT_NEAR(lamp.emission(l), e(l), 1e-9 * e(l));

  EXPECT_EQ(s.materials[5].name, "default");
  EXPECT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.triangles[0].material, 0u);
  EXPECT_EQ(s.triangles[1].material, 5u);
}

// ---- STOKES_material ----------------------------------------------------------------------------
TEST(StokesMaterial, Diffuse) {
  Material m = load_stokes_material("diffuse_const", R"({"type": "diffuse", "reflectance": 0.25})");
  EXPECT_EQ(m.name, "m");
  EXPECT_EQ(m.type, MaterialType::kDiffuse);
  EXPECT_DOUBLE_EQ(m.reflectance(400), 0.25);
  EXPECT_DOUBLE_EQ(m.reflectance(700), 0.25);

  m = load_stokes_material("diffuse_rgb", R"({"type": "diffuse", "reflectance": {"rgb": [0.2, 0.4, 0.6]}})");
  Spectrum want = rgb_reflectance_spectrum({0.2, 0.4, 0.6});
  for (double l : {450.0, 610.0}) EXPECT_NEAR(m.reflectance(l), want(l), 1e-12);

  m = load_stokes_material(
      "diffuse_table",
      R"({"type": "diffuse", "reflectance": {"wavelengths": [400, 500, 700], "values": [0.1, 0.5, 0.9]}})");
  EXPECT_NEAR(m.reflectance(450), 0.3, 1e-12);
  EXPECT_NEAR(m.reflectance(600), 0.7, 1e-12);
  EXPECT_NEAR(m.reflectance(800), 0.9, 1e-12);
}

TEST(StokesMaterial, Conductor) {
  Material m =
      load_stokes_material("conductor_named", R"({"type": "conductor", "metal": "Au", "roughness": 0.1})");
  EXPECT_EQ(m.type, MaterialType::kConductor);
  EXPECT_DOUBLE_EQ(m.roughness, 0.1);
  ComplexIor au = named_metal("Au");
  for (double l : {450.0, 650.0}) {
    EXPECT_DOUBLE_EQ(m.eta(l), au.eta(l));
    EXPECT_DOUBLE_EQ(m.k(l), au.k(l));
  }
  m = load_stokes_material(
      "conductor_nk",
      R"({"type": "conductor", "eta": 0.2, "k": {"wavelengths": [400, 800], "values": [2, 6]}})");
  EXPECT_DOUBLE_EQ(m.eta(500), 0.2);
  EXPECT_NEAR(m.k(600), 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.roughness, 0.0);
}

TEST(StokesMaterial, Dielectric) {
  Material m =
      load_stokes_material("dielectric_ior", R"({"type": "dielectric", "ior": 1.33, "roughness": 0.3})");
  EXPECT_EQ(m.type, MaterialType::kDielectric);
  EXPECT_EQ(m.ior_model, IorModel::kConstant);
  EXPECT_DOUBLE_EQ(m.ior, 1.33);
  EXPECT_DOUBLE_EQ(m.roughness, 0.3);

  m = load_stokes_material("dielectric_glass", R"({"type": "dielectric", "glass": "N-BK7"})");
  EXPECT_EQ(m.ior_model, IorModel::kSellmeier);
  Sellmeier bk7 = named_glass("N-BK7");
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(m.sellmeier.B[i], bk7.B[i]);
    EXPECT_DOUBLE_EQ(m.sellmeier.C[i], bk7.C[i]);
  }
  EXPECT_NEAR(m.ior, 1.5168, 1e-4);  // n_d of N-BK7
  EXPECT_DOUBLE_EQ(m.roughness, 0.0);

  m = load_stokes_material(
      "dielectric_sellmeier",
      R"({"type": "dielectric", "sellmeier": [1.1, 0.006, 0.2, 0.02, 1.0, 100.0], "roughness": 0.05})");
  EXPECT_EQ(m.ior_model, IorModel::kSellmeier);
  EXPECT_DOUBLE_EQ(m.sellmeier.B[0], 1.1);
  EXPECT_DOUBLE_EQ(m.sellmeier.C[0], 0.006);
  EXPECT_DOUBLE_EQ(m.sellmeier.B[1], 0.2);
  EXPECT_DOUBLE_EQ(m.sellmeier.C[1], 0.02);
  EXPECT_DOUBLE_EQ(m.sellmeier.B[2], 1.0);
  EXPECT_DOUBLE_EQ(m.sellmeier.C[2], 100.0);
  EXPECT_DOUBLE_EQ(m.roughness, 0.05);
}

TEST(StokesMaterial, Emitter) {
  Material m = load_stokes_material("emitter_unit", R"({"type": "emitter", "spectrum": 1, "radiance": 1})");
  EXPECT_EQ(m.type, MaterialType::kEmitter);
  EXPECT_TRUE(m.emissive);
  EXPECT_FALSE(m.two_sided);
  EXPECT_DOUBLE_EQ(m.emission(380), 1.0);
  EXPECT_DOUBLE_EQ(m.emission(720), 1.0);
  EXPECT_DOUBLE_EQ(m.reflectance(550), 0.0);

  m = load_stokes_material(
      "emitter_blackbody",
      R"({"type": "emitter", "spectrum": {"blackbody": 3000}, "radiance": 3, "two_sided": true})");
  EXPECT_TRUE(m.two_sided);
  Spectrum bb = blackbody_spectrum(3000);
  for (double l : {450.0, 650.0}) EXPECT_NEAR(m.emission(l), 3.0 * bb(l), 1e-12 * bb(l) + 1e-15);

  m = load_stokes_material("emitter_named", R"({"type": "emitter", "spectrum": "D65"})");
  Spectrum d65 = named_spectrum("D65");
  EXPECT_DOUBLE_EQ(m.emission(500), d65(500));  // radiance defaults to 1

  m = load_stokes_material("emitter_rgb",
                           R"({"type": "emitter", "spectrum": {"rgb": [2, 1, 0.5]}, "radiance": 0.5})");
  Spectrum rgb = rgb_illuminant_spectrum({2, 1, 0.5});
  for (double l : {450.0, 600.0}) EXPECT_NEAR(m.emission(l), 0.5 * rgb(l), 1e-12);

  write_file("emission.csv", "# test spectrum\nwavelength_nm,value\n400,1\n500,2\n600,3\n");
  m = load_stokes_material("emitter_file",
                           R"({"type": "emitter", "spectrum": {"file": "emission.csv"}, "radiance": 2})");
  EXPECT_NEAR(m.emission(450), 3.0, 1e-12);
  EXPECT_NEAR(m.emission(600), 6.0, 1e-12);
}

TEST(StokesMaterial, OverridesCoreMaterial) {
  json mat = {{"name", "both"},
              {"emissiveFactor", {1, 1, 1}},
              {"pbrMetallicRoughness", {{"metallicFactor", 1}}},
              {"extensions", {{"STOKES_material", {{"type", "diffuse"}, {"reflectance", 0.5}}}}}};
  Scene s = load_gltf(write_scene("override.gltf", with_material(triangle_scene(), mat)));
  EXPECT_EQ(s.materials[0].type, MaterialType::kDiffuse);
  EXPECT_FALSE(s.materials[0].emissive);
  EXPECT_DOUBLE_EQ(s.materials[0].reflectance(550), 0.5);
}

TEST(StokesEnvironment, SpectrumTimesRadiance) {
  json doc = triangle_scene();
  doc["meshes"][0]["primitives"][0].erase("material");
  doc["extensions"] = {{"STOKES_environment", {{"spectrum", "D65"}, {"radiance", 2}}}};
  Scene s = load_gltf(write_scene("environment.gltf", doc));
  ASSERT_TRUE(s.environment.has_value());
  EXPECT_DOUBLE_EQ((*s.environment)(560), 2.0 * named_spectrum("D65")(560));

  doc["extensions"] = {{"STOKES_environment", {{"spectrum", 1}, {"radiance", -1}}}};
  expect_contains(input_error_message([&] { load_gltf(write_scene("environment_bad.gltf", doc)); }),
                  {"environment_bad.gltf", "STOKES_environment.radiance"});
  doc["extensions"] = {{"STOKES_environment", {{"spectrum", 1}, {"colour", 1}}}};
  expect_contains(input_error_message([&] { load_gltf(write_scene("environment_key.gltf", doc)); }),
                  {"environment_key.gltf", "STOKES_environment.colour"});
}

// ---- sheets: polarizer, retarder, rotator, filter --------------------------------------------
TEST(StokesSheet, Polarizer) {
  Material m = load_stokes_material("polarizer_ideal", R"({"type": "polarizer", "axis": [2, 0, 0]})");
  EXPECT_EQ(m.name, "m");
  EXPECT_EQ(m.type, MaterialType::kPolarizer);
  EXPECT_STREQ(material_type_name(m.type), "polarizer");
  expect_near_vec(m.axis, {1, 0, 0}, 1e-7);  // normalised
  EXPECT_DOUBLE_EQ(m.transmittance(450), 1.0);
  EXPECT_DOUBLE_EQ(m.transmittance(650), 1.0);
  EXPECT_DOUBLE_EQ(m.extinction_ratio, 0.0);  // ideal
  EXPECT_FALSE(m.emissive);

  m = load_stokes_material("polarizer_real", R"({"type": "polarizer", "axis": [1, 1, 0],
      "transmittance": {"wavelengths": [400, 700], "values": [0.6, 0.9]}, "extinction_ratio": 1000})");
  expect_near_vec(m.axis, glm::vec3(1, 1, 0) / float(std::sqrt(2.0)), 1e-7);
  EXPECT_NEAR(m.transmittance(400), 0.6, 1e-12);
  EXPECT_NEAR(m.transmittance(550), 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(m.extinction_ratio, 1000.0);

  // Close to the normal (+Z) but not within |axis·n| > 0.999: accepted.
  m = load_stokes_material("polarizer_steep", R"({"type": "polarizer", "axis": [0, 0.05, 1]})");
  EXPECT_LT(std::abs(m.axis.z), 0.999f);
}

TEST(StokesSheet, Retarder) {
  Material m = load_stokes_material("retarder_deg",
                                    R"({"type": "retarder", "retardance_deg": 90, "fast_axis": [0, 3, 0]})");
  EXPECT_EQ(m.type, MaterialType::kRetarder);
  EXPECT_STREQ(material_type_name(m.type), "retarder");
  expect_near_vec(m.axis, {0, 1, 0}, 1e-7);
  EXPECT_NEAR(m.retardance_rad, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(m.retardance_wavelength, 0.0);  // the same at every wavelength

  // A quarter-wave plate at 550 nm: δ = 2π · 0.25 there.
  m = load_stokes_material("retarder_waves",
                           R"({"type": "retarder", "waves": 0.25, "wavelength": 550, "axis": [1, 0, 0]})");
  expect_near_vec(m.axis, {1, 0, 0}, 1e-7);
  EXPECT_NEAR(m.retardance_rad, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(m.retardance_wavelength, 550.0);

  m = load_stokes_material(
      "retarder_deg_wl",
      R"({"type": "retarder", "retardance_deg": 180, "wavelength": 600, "fast_axis": [1, 1, 0]})");
  EXPECT_NEAR(m.retardance_rad, kPi, 1e-12);
  EXPECT_DOUBLE_EQ(m.retardance_wavelength, 600.0);
  expect_near_vec(m.axis, glm::vec3(1, 1, 0) / float(std::sqrt(2.0)), 1e-7);

  m = load_stokes_material("retarder_negative",
                           R"({"type": "retarder", "retardance_deg": -45, "fast_axis": [1, 0, 0]})");
  EXPECT_NEAR(m.retardance_rad, -kPi / 4, 1e-12);
}

TEST(StokesSheet, RotatorAndFilter) {
  Material m = load_stokes_material("rotator", R"({"type": "rotator", "angle_deg": 45})");
  EXPECT_EQ(m.type, MaterialType::kRotator);
  EXPECT_STREQ(material_type_name(m.type), "rotator");
  EXPECT_NEAR(m.rotation_rad, kPi / 4, 1e-12);

  m = load_stokes_material("filter_nd", R"({"type": "filter", "transmittance": 0.5})");
  EXPECT_EQ(m.type, MaterialType::kFilter);
  EXPECT_STREQ(material_type_name(m.type), "filter");
  EXPECT_DOUBLE_EQ(m.transmittance(400), 0.5);
  EXPECT_DOUBLE_EQ(m.transmittance(700), 0.5);

  m = load_stokes_material("filter_rgb", R"({"type": "filter", "transmittance": {"rgb": [0.9, 0.2, 0.1]}})");
  Spectrum want = rgb_reflectance_spectrum({0.9, 0.2, 0.1});
  for (double l : {450.0, 650.0}) EXPECT_NEAR(m.transmittance(l), want(l), 1e-12);
}

// The triangle twice: node 0 as it is (normal +Z), node 1 turned 90° about +Y (normal +X).
json two_facing_triangles(const json& material) {
  json doc = with_material(triangle_scene(), material);
  const double h = std::sin(kPi / 4);
  doc["nodes"].push_back({{"name", "turned"}, {"mesh", 0}, {"rotation", {0, h, 0, h}}});
  doc["scenes"][0]["nodes"] = {0, 1};
  doc["meshes"][0]["name"] = "sheet";
  return doc;
}

TEST(StokesSheet, AxisAlongTheNormalOfAnyTriangleIsAnError) {
  // [0, 1, 0] lies in both sheets' planes.
  Scene s = load_gltf(write_scene("sheet_axis_ok.gltf", two_facing_triangles(stokes_material_json(
                                                            {{"type", "polarizer"}, {"axis", {0, 1, 0}}}))));
  ASSERT_EQ(s.triangles.size(), 2u);
  // [1, 0, 0] is the normal of the turned copy only.
  std::string msg = input_error_message([&] {
    load_gltf(write_scene("sheet_axis_x.gltf", two_facing_triangles(stokes_material_json(
                                                   {{"type", "polarizer"}, {"axis", {1, 0, 0.001}}}))));
  });
  expect_contains(msg, {"sheet_axis_x.gltf", "material 'm'", "STOKES_material.axis",
                        "perpendicular to the sheet", "mesh 'sheet'", "node 'turned'"});
  // A retarder names its fast_axis.
  msg = input_error_message([&] {
    load_gltf(
        write_scene("sheet_fast_axis_z.gltf",
                    two_facing_triangles(stokes_material_json(
                        {{"type", "retarder"}, {"retardance_deg", 90}, {"fast_axis", {0, 0.01, -1}}}))));
  });
  expect_contains(msg, {"sheet_fast_axis_z.gltf", "material 'm'", "STOKES_material.fast_axis",
                        "perpendicular to the sheet"});
  // Rotators and filters have no axis: any orientation is fine.
  EXPECT_NO_THROW(load_gltf(
      write_scene("sheet_rotator.gltf",
                  two_facing_triangles(stokes_material_json({{"type", "rotator"}, {"angle_deg", 10}})))));
}

TEST(StokesSheetErrors, Polarizer) {
  expect_bad_material("bad_polarizer_no_axis", R"({"type": "polarizer"})",
                      {"STOKES_material.axis", "missing"});
  expect_bad_material("bad_polarizer_along_normal", R"({"type": "polarizer", "axis": [0, 0, 1]})",
                      {"STOKES_material.axis", "perpendicular to the sheet", "triangle 0"});
  expect_bad_material("bad_polarizer_zero_axis", R"({"type": "polarizer", "axis": [0, 0, 0]})",
                      {"STOKES_material.axis", "zero vector"});
  expect_bad_material("bad_polarizer_axis_size", R"({"type": "polarizer", "axis": [1, 0]})",
                      {"STOKES_material.axis", "3 numbers"});
  expect_bad_material("bad_polarizer_axis_json", R"({"type": "polarizer", "axis": "x"})",
                      {"STOKES_material.axis", "array"});
  expect_bad_material("bad_polarizer_transmittance",
                      R"({"type": "polarizer", "axis": [1, 0, 0], "transmittance": 1.2})",
                      {"STOKES_material.transmittance", "[0, 1]"});
  expect_bad_material("bad_polarizer_transmittance_table",
                      R"({"type": "polarizer", "axis": [1, 0, 0],
                          "transmittance": {"wavelengths": [400, 700], "values": [0.5, 1.01]}})",
                      {"STOKES_material.transmittance", "[0, 1]", "700"});
  expect_bad_material("bad_polarizer_extinction",
                      R"({"type": "polarizer", "axis": [1, 0, 0], "extinction_ratio": 0.5})",
                      {"STOKES_material.extinction_ratio", ">= 1"});
  expect_bad_material("bad_polarizer_key", R"({"type": "polarizer", "axis": [1, 0, 0], "angle_deg": 30})",
                      {"STOKES_material.angle_deg", "unknown parameter", "axis"});
}

TEST(StokesSheetErrors, RetarderRotatorFilter) {
  expect_bad_material("bad_retarder_no_axis", R"({"type": "retarder", "retardance_deg": 90})",
                      {"STOKES_material.fast_axis", "missing"});
  expect_bad_material(
      "bad_retarder_two_axes",
      R"({"type": "retarder", "retardance_deg": 90, "axis": [1, 0, 0], "fast_axis": [1, 0, 0]})",
      {"STOKES_material.axis", "not both"});
  expect_bad_material("bad_retarder_no_retardance", R"({"type": "retarder", "fast_axis": [1, 0, 0]})",
                      {"STOKES_material.retardance_deg", "missing"});
  expect_bad_material(
      "bad_retarder_deg_and_waves",
      R"({"type": "retarder", "retardance_deg": 90, "waves": 0.25, "wavelength": 550, "axis": [1, 0, 0]})",
      {"STOKES_material.waves", "not both"});
  expect_bad_material("bad_retarder_waves_no_wavelength",
                      R"({"type": "retarder", "waves": 0.25, "axis": [1, 0, 0]})",
                      {"STOKES_material.wavelength", "missing"});
  expect_bad_material("bad_retarder_wavelength",
                      R"({"type": "retarder", "waves": 0.5, "wavelength": 0, "axis": [1, 0, 0]})",
                      {"STOKES_material.wavelength", "> 0"});
  // 2π · 1e308 waves overflows to infinity.
  expect_bad_material("bad_retarder_inf_waves",
                      R"({"type": "retarder", "waves": 1e308, "wavelength": 550, "axis": [1, 0, 0]})",
                      {"STOKES_material.waves", "finite"});
  // A number JSON cannot hold (1e999) stops the glTF reader itself, naming the file.
  const std::string text =
      with_material(
          triangle_scene(),
          stokes_material_json({{"type", "retarder"}, {"retardance_deg", 12345.5}, {"axis", {1, 0, 0}}}))
          .dump();
  const std::string inf = std::regex_replace(text, std::regex("12345\\.5"), "1e999");
  ASSERT_NE(inf, text);
  expect_contains(input_error_message([&] { load_gltf(write_file("bad_retarder_inf_deg.gltf", inf)); }),
                  {"bad_retarder_inf_deg.gltf", "1e999"});
  expect_bad_material("bad_retarder_key", R"({"type": "retarder", "retardance": 90, "axis": [1, 0, 0]})",
                      {"STOKES_material.retardance", "unknown parameter", "retardance_deg"});
  expect_bad_material("bad_rotator_missing", R"({"type": "rotator"})",
                      {"STOKES_material.angle_deg", "missing"});
  expect_bad_material("bad_rotator_json", R"({"type": "rotator", "angle_deg": "45"})",
                      {"STOKES_material.angle_deg", "number"});
  expect_bad_material("bad_rotator_key", R"({"type": "rotator", "angle_deg": 45, "axis": [1, 0, 0]})",
                      {"STOKES_material.axis", "unknown parameter"});
  expect_bad_material("bad_filter_missing", R"({"type": "filter"})",
                      {"STOKES_material.transmittance", "missing"});
  expect_bad_material("bad_filter_above_one", R"({"type": "filter", "transmittance": 1.5})",
                      {"STOKES_material.transmittance", "transmittance must lie in [0, 1]"});
  expect_bad_material("bad_filter_rgb", R"({"type": "filter", "transmittance": {"rgb": [1.5, 0, 0]}})",
                      {"STOKES_material.transmittance.rgb", "[0, 1]"});
  expect_bad_material("bad_filter_negative", R"({"type": "filter", "transmittance": -0.1})",
                      {"STOKES_material.transmittance", "[0, 1]"});
}

// ---- STOKES_camera ------------------------------------------------------------------------------
json filter_camera_scene(const json& stokes_camera) {
  json doc = triangle_scene();
  doc["meshes"][0]["primitives"][0].erase("material");
  doc["extensionsUsed"] = {"STOKES_camera"};
  doc["scenes"][0]["nodes"] = {0, 1, 2};
  doc["nodes"].push_back({{"name", "cam-node"}, {"camera", 0}, {"translation", {0, 0, 5}}});
  doc["nodes"].push_back({{"name", "plain-node"}, {"camera", 1}, {"translation", {0, 0, 6}}});
  doc["cameras"] = json::array();
  doc["cameras"].push_back({{"name", "main"},
                            {"type", "perspective"},
                            {"perspective", {{"yfov", 0.7}, {"znear", 0.01}}},
                            {"extensions", {{"STOKES_camera", stokes_camera}}}});
  doc["cameras"].push_back(
      {{"name", "plain"}, {"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.01}}}});
  return doc;
}

TEST(StokesCamera, FiltersInOrder) {
  json doc = filter_camera_scene(json::parse(R"({"filters": [
      {"type": "retarder", "waves": 0.25, "wavelength": 550, "angle_deg": 45},
      {"type": "polarizer", "angle_deg": 0, "transmittance": 0.9, "extinction_ratio": 500},
      {"type": "rotator", "angle_deg": 30},
      {"type": "filter", "transmittance": 0.5},
      {"type": "retarder", "retardance_deg": 90, "angle_deg": -30},
      {"type": "polarizer", "angle_deg": 90}]})"));
  doc["extensionsRequired"] = {"STOKES_camera"};
  fs::path p = write_scene("camera_filters.gltf", doc);
  Scene s = load_gltf(p);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.camera.name, "main");
  ASSERT_EQ(s.camera.filters.size(), 6u);
  const auto& f = s.camera.filters;
  EXPECT_EQ(f[0].type, MaterialType::kRetarder);
  EXPECT_NEAR(f[0].retardance_rad, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(f[0].retardance_wavelength, 550.0);
  EXPECT_NEAR(f[0].angle_rad, kPi / 4, 1e-12);
  EXPECT_EQ(f[1].type, MaterialType::kPolarizer);
  EXPECT_DOUBLE_EQ(f[1].angle_rad, 0.0);
  EXPECT_DOUBLE_EQ(f[1].transmittance(500), 0.9);
  EXPECT_DOUBLE_EQ(f[1].extinction_ratio, 500.0);
  EXPECT_EQ(f[2].type, MaterialType::kRotator);
  EXPECT_NEAR(f[2].rotation_rad, kPi / 6, 1e-12);
  EXPECT_EQ(f[3].type, MaterialType::kFilter);
  EXPECT_DOUBLE_EQ(f[3].transmittance(400), 0.5);
  EXPECT_EQ(f[4].type, MaterialType::kRetarder);
  EXPECT_NEAR(f[4].retardance_rad, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(f[4].retardance_wavelength, 0.0);
  EXPECT_NEAR(f[4].angle_rad, -kPi / 6, 1e-12);
  EXPECT_EQ(f[5].type, MaterialType::kPolarizer);
  EXPECT_NEAR(f[5].angle_rad, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(f[5].transmittance(600), 1.0);
  EXPECT_DOUBLE_EQ(f[5].extinction_ratio, 0.0);

  // The other camera has none; the made-up camera has none.
  LoadOptions plain;
  plain.camera_name = "plain";
  EXPECT_TRUE(load_gltf(p, plain).camera.filters.empty());
  json no_camera = triangle_scene();
  no_camera["meshes"][0]["primitives"][0].erase("material");
  EXPECT_TRUE(load_gltf(write_scene("camera_filters_none.gltf", no_camera)).camera.filters.empty());
  // An empty list, or no "filters" at all, is no filters.
  EXPECT_TRUE(
      load_gltf(write_scene("camera_filters_empty.gltf", filter_camera_scene({{"filters", json::array()}})))
          .camera.filters.empty());
  EXPECT_TRUE(load_gltf(write_scene("camera_filters_absent.gltf", filter_camera_scene(json::object())))
                  .camera.filters.empty());
}

void expect_bad_camera(const std::string& name, const std::string& stokes_camera,
                       const std::vector<std::string>& parts) {
  SCOPED_TRACE(name);
  fs::path p = write_scene(name + ".gltf", filter_camera_scene(json::parse(stokes_camera)));
  std::string msg = input_error_message([&] { load_gltf(p); });
  expect_contains(msg, {name + ".gltf", "camera 'main' (index 0)"});
  expect_contains(msg, parts);
}

TEST(StokesCameraErrors, BadFilters) {
  expect_bad_camera("bad_cam_not_object", R"("polarizer")", {"STOKES_camera", "object"});
  expect_bad_camera("bad_cam_key", R"({"filter": []})",
                    {"STOKES_camera.filter", "unknown parameter", "filters"});
  expect_bad_camera("bad_cam_filters_json", R"({"filters": {"type": "polarizer"}})",
                    {"STOKES_camera.filters", "array"});
  expect_bad_camera("bad_cam_element_json", R"({"filters": [3]})", {"STOKES_camera.filters[0]", "object"});
  expect_bad_camera("bad_cam_no_type", R"({"filters": [{"angle_deg": 3}]})",
                    {"STOKES_camera.filters[0].type", "missing", "polarizer"});
  expect_bad_camera("bad_cam_type",
                    R"({"filters": [{"type": "polarizer", "angle_deg": 0}, {"type": "lens"}]})",
                    {"STOKES_camera.filters[1].type", "'lens'", "retarder"});
  expect_bad_camera("bad_cam_no_angle",
                    R"({"filters": [{"type": "filter", "transmittance": 1}, {"type": "polarizer"}]})",
                    {"STOKES_camera.filters[1].angle_deg", "missing"});
  expect_bad_camera("bad_cam_angle_json", R"({"filters": [{"type": "polarizer", "angle_deg": "0"}]})",
                    {"STOKES_camera.filters[0].angle_deg", "number"});
  expect_bad_camera("bad_cam_unknown_key",
                    R"({"filters": [{"type": "polarizer", "angle_deg": 0, "axis": [1, 0, 0]}]})",
                    {"STOKES_camera.filters[0].axis", "unknown parameter", "angle_deg"});
  expect_bad_camera("bad_cam_transmittance", R"({"filters": [{"type": "filter", "transmittance": 2}]})",
                    {"STOKES_camera.filters[0].transmittance", "[0, 1]"});
  expect_bad_camera("bad_cam_filter_missing", R"({"filters": [{"type": "filter"}]})",
                    {"STOKES_camera.filters[0].transmittance", "missing"});
  expect_bad_camera("bad_cam_extinction",
                    R"({"filters": [{"type": "polarizer", "angle_deg": 0, "extinction_ratio": 0}]})",
                    {"STOKES_camera.filters[0].extinction_ratio", ">= 1"});
  expect_bad_camera("bad_cam_retardance", R"({"filters": [{"type": "retarder", "angle_deg": 0}]})",
                    {"STOKES_camera.filters[0].retardance_deg", "missing"});
  expect_bad_camera(
      "bad_cam_retardance_inf",
      R"({"filters": [{"type": "retarder", "waves": -1e308, "wavelength": 500, "angle_deg": 0}]})",
      {"STOKES_camera.filters[0].waves", "finite"});
  expect_bad_camera("bad_cam_waves", R"({"filters": [{"type": "retarder", "waves": 0.5, "angle_deg": 0}]})",
                    {"STOKES_camera.filters[0].wavelength", "missing"});
  expect_bad_camera("bad_cam_rotator", R"({"filters": [{"type": "rotator", "rotation_deg": 10}]})",
                    {"STOKES_camera.filters[0].rotation_deg", "unknown parameter"});

  // A camera that is not the one rendered is checked too; an unnamed one is named by index.
  json doc = filter_camera_scene(json::object());
  doc["cameras"][1]["extensions"] = {{"STOKES_camera", {{"filters", {{{"type", "nd"}}}}}}};
  doc["cameras"][1].erase("name");
  expect_contains(input_error_message([&] { load_gltf(write_scene("bad_cam_unused.gltf", doc)); }),
                  {"bad_cam_unused.gltf", "camera 1", "STOKES_camera.filters[0].type", "'nd'"});
}

// ---- bad STOKES_material ----------------------------------------------------------------------
TEST(StokesMaterialErrors, TypeAndKeys) {
  expect_bad_material("bad_type", R"({"type": "velvet"})", {"STOKES_material.type", "'velvet'", "diffuse"});
  expect_bad_material("bad_type_missing", R"({"reflectance": 0.5})", {"STOKES_material.type", "missing"});
  expect_bad_material("bad_type_json", R"({"type": 3})", {"STOKES_material.type", "string"});
  expect_bad_material("bad_not_object", R"("diffuse")", {"STOKES_material", "object"});
  expect_bad_material("bad_unknown_key", R"({"type": "conductor", "metal": "Au", "roughnes": 0.1})",
                      {"STOKES_material.roughnes", "unknown parameter", "roughness"});
  expect_bad_material("bad_key_of_other_type", R"({"type": "diffuse", "reflectance": 0.5, "ior": 1.5})",
                      {"STOKES_material.ior", "unknown parameter"});
}

TEST(StokesMaterialErrors, MissingParameters) {
  expect_bad_material("bad_missing_reflectance", R"({"type": "diffuse"})",
                      {"STOKES_material.reflectance", "missing"});
  expect_bad_material("bad_missing_metal", R"({"type": "conductor"})", {"STOKES_material.metal", "missing"});
  expect_bad_material("bad_missing_k", R"({"type": "conductor", "eta": 1.2})",
                      {"STOKES_material.k", "missing"});
  expect_bad_material("bad_missing_ior", R"({"type": "dielectric"})", {"STOKES_material.ior", "missing"});
  expect_bad_material("bad_missing_spectrum", R"({"type": "emitter", "radiance": 2})",
                      {"STOKES_material.spectrum", "missing"});
}

TEST(StokesMaterialErrors, SpectrumValues) {
  expect_bad_material("bad_negative", R"({"type": "emitter", "spectrum": -1})",
                      {"STOKES_material.spectrum", "negative"});
  expect_bad_material("bad_negative_table",
                      R"({"type": "emitter", "spectrum": {"wavelengths": [400, 500], "values": [1, -0.5]}})",
                      {"STOKES_material.spectrum", "negative", "500"});
  expect_bad_material("bad_reflectance_above_one", R"({"type": "diffuse", "reflectance": 1.5})",
                      {"STOKES_material.reflectance", "[0, 1]"});
  expect_bad_material("bad_reflectance_rgb", R"({"type": "diffuse", "reflectance": {"rgb": [0.5, 1.2, 0]}})",
                      {"STOKES_material.reflectance.rgb", "[0, 1]"});
  expect_bad_material("bad_rgb_size", R"({"type": "diffuse", "reflectance": {"rgb": [0.5, 0.2]}})",
                      {"STOKES_material.reflectance.rgb", "3"});
  expect_bad_material(
      "bad_wavelengths",
      R"({"type": "diffuse", "reflectance": {"wavelengths": [400, 400, 500], "values": [0.1, 0.2, 0.3]}})",
      {"STOKES_material.reflectance.wavelengths", "strictly increasing"});
  expect_bad_material("bad_table_sizes",
                      R"({"type": "diffuse", "reflectance": {"wavelengths": [400, 500], "values": [0.1]}})",
                      {"STOKES_material.reflectance", "values"});
  expect_bad_material("bad_spectrum_name", R"({"type": "emitter", "spectrum": "D66"})",
                      {"STOKES_material.spectrum", "D66"});
  expect_bad_material("bad_spectrum_json", R"({"type": "diffuse", "reflectance": true})",
                      {"STOKES_material.reflectance", "boolean"});
  expect_bad_material("bad_spectrum_key", R"({"type": "emitter", "spectrum": {"kelvin": 3000}})",
                      {"STOKES_material.spectrum.kelvin", "unknown key"});
  expect_bad_material("bad_spectrum_two_forms",
                      R"({"type": "emitter", "spectrum": {"blackbody": 3000, "rgb": [1, 1, 1]}})",
                      {"STOKES_material.spectrum", "only one"});
  expect_bad_material("bad_blackbody", R"({"type": "emitter", "spectrum": {"blackbody": 0}})",
                      {"STOKES_material.spectrum.blackbody", "> 0"});
  expect_bad_material("bad_spectrum_file",
                      R"({"type": "emitter", "spectrum": {"file": "no_such_spectrum.csv"}})",
                      {"STOKES_material.spectrum.file", "no_such_spectrum.csv"});
  expect_bad_material("bad_rgb_for_eta", R"({"type": "conductor", "eta": {"rgb": [1, 1, 1]}, "k": 1})",
                      {"STOKES_material.eta.rgb", "not allowed"});
}

TEST(StokesMaterialErrors, ConductorDielectricEmitterParameters) {
  expect_bad_material("bad_metal_and_eta", R"({"type": "conductor", "metal": "Au", "eta": 1, "k": 1})",
                      {"STOKES_material.eta", "not both"});
  expect_bad_material("bad_metal_name", R"({"type": "conductor", "metal": "Unobtainium"})",
                      {"STOKES_material.metal", "Unobtainium"});
  expect_bad_material("bad_metal_json", R"({"type": "conductor", "metal": 79})",
                      {"STOKES_material.metal", "string"});
  expect_bad_material("bad_eta_zero", R"({"type": "conductor", "eta": 0, "k": 1})",
                      {"STOKES_material.eta", "> 0"});
  expect_bad_material("bad_k_negative", R"({"type": "conductor", "eta": 1, "k": -1})",
                      {"STOKES_material.k", "negative"});
  expect_bad_material("bad_roughness_range", R"({"type": "conductor", "metal": "Au", "roughness": 1.5})",
                      {"STOKES_material.roughness", "[0, 1]"});
  expect_bad_material("bad_roughness_json", R"({"type": "dielectric", "ior": 1.5, "roughness": "smooth"})",
                      {"STOKES_material.roughness", "number"});
  expect_bad_material("bad_ior_zero", R"({"type": "dielectric", "ior": 0})", {"STOKES_material.ior", "> 0"});
  expect_bad_material("bad_ior_negative", R"({"type": "dielectric", "ior": -1.5})",
                      {"STOKES_material.ior", "> 0"});
  expect_bad_material("bad_ior_and_glass", R"({"type": "dielectric", "ior": 1.5, "glass": "N-BK7"})",
                      {"STOKES_material.glass", "only one"});
  expect_bad_material("bad_glass_and_sellmeier",
                      R"({"type": "dielectric", "glass": "N-BK7", "sellmeier": [1, 0, 0, 0, 0, 0]})",
                      {"STOKES_material.sellmeier", "only one"});
  expect_bad_material("bad_glass_name", R"({"type": "dielectric", "glass": "unobtainium-glass"})",
                      {"STOKES_material.glass", "unobtainium-glass"});
  expect_bad_material("bad_sellmeier_size", R"({"type": "dielectric", "sellmeier": [1.0, 0.01]})",
                      {"STOKES_material.sellmeier", "6"});
  expect_bad_material("bad_sellmeier_pole", R"({"type": "dielectric", "sellmeier": [1.0, 0.25, 0, 0, 0, 0]})",
                      {"STOKES_material.sellmeier", "500 nm"});
  expect_bad_material("bad_radiance", R"({"type": "emitter", "spectrum": 1, "radiance": -2})",
                      {"STOKES_material.radiance", "negative"});
  expect_bad_material("bad_two_sided", R"({"type": "emitter", "spectrum": 1, "two_sided": "yes"})",
                      {"STOKES_material.two_sided", "true or false"});
}

TEST(StokesMaterialErrors, UnnamedMaterialIsNamedByIndex) {
  json doc = triangle_scene();
  doc["materials"] = json::array({{{"extensions", {{"STOKES_material", {{"type", "nope"}}}}}}});
  expect_contains(input_error_message([&] { load_gltf(write_scene("bad_unnamed.gltf", doc)); }),
                  {"bad_unnamed.gltf", "material 0", "STOKES_material.type"});
}

// ---- STOKES_material: fluorescent -------------------------------------------------------------
// A small Donaldson CSV on ex 400..440, em 400..440 (10 nm) with the given rows (emission).
std::string small_donaldson_csv(const std::vector<std::vector<double>>& rows) {
  std::ostringstream ss;
  ss << "# synthetic\nem_nm\\ex_nm,400,410,420,430,440\n";
  for (size_t o = 0; o < rows.size(); ++o) {
    ss << 400 + 10 * o;
    for (double v : rows[o]) ss << "," << v;
    ss << "\n";
  }
  return ss.str();
}

// The scene's warnings that contain every one of `parts`.
std::vector<std::string> warnings_with(const Scene& s, const std::vector<std::string>& parts) {
  std::vector<std::string> out;
  for (const auto& w : s.warnings) {
    bool all = true;
    for (const auto& p : parts) all &= w.find(p) != std::string::npos;
    if (all) out.push_back(w);
  }
  return out;
}

Scene load_fluorescent_scene(const std::string& name, const json& ext) {
  return load_gltf(write_scene(name + ".gltf", with_material(triangle_scene(), stokes_material_json(ext))));
}

TEST(StokesFluorescent, DonaldsonCsvRelativeToTheSceneFile) {
  fs::create_directories(temp_dir() / "matrices");
  fs::copy_file(kBfcDir / "HERPICER_donaldson.csv", temp_dir() / "matrices" / "cerise.csv",
                fs::copy_options::overwrite_existing);
  Scene s =
      load_fluorescent_scene("fluo_csv", {{"type", "fluorescent"}, {"donaldson", "matrices/cerise.csv"}});
  const Material& m = s.materials.at(0);
  EXPECT_EQ(m.type, MaterialType::kFluorescent);
  EXPECT_STREQ(material_type_name(m.type), "fluorescent");
  ASSERT_TRUE(m.reradiation);
  const ReradiationMatrix want = load_donaldson_csv(kBfcDir / "HERPICER_donaldson.csv");
  EXPECT_EQ(m.reradiation->excitation_nm, want.excitation_nm);
  EXPECT_EQ(m.reradiation->emission_nm, want.emission_nm);
  EXPECT_EQ(m.reradiation->values, want.values);
  EXPECT_EQ(m.reradiation->worst_column_energy, want.worst_column_energy);
  // reflectance = the diagonal (the elastic part).
  const ReradiationMatrix& r = *m.reradiation;
  for (size_t o = 0; o < r.emission_nm.size(); ++o)
    for (size_t i = 0; i < r.excitation_nm.size(); ++i)
      if (r.emission_nm[o] == r.excitation_nm[i])
        EXPECT_DOUBLE_EQ(m.reflectance(r.emission_nm[o]), r.at(o, i));
  EXPECT_GT(r.fluorescent_energy(500), 0.0);
  // The measured file's cleaning (negatives clamped, anti-Stokes dropped) is reported, once
  // per kind, naming the scene file, the material, the field and the data file.
  const std::vector<std::string> parts = {"fluo_csv.gltf", "material 'm'", "STOKES_material.donaldson",
                                          "cerise.csv"};
  auto with = [&](const std::string& word) {
    std::vector<std::string> p = parts;
    p.push_back(word);
    return warnings_with(s, p);
  };
  EXPECT_EQ(with("clamped").size(), 1u);
  EXPECT_EQ(with("dropped").size(), 1u);
  EXPECT_EQ(s.warnings.size(), want.warnings.size());
}

TEST(StokesFluorescent, RawBfcFileGivesTheCsvValues) {
  Scene csv = load_fluorescent_scene(
      "fluo_abs_csv", {{"type", "fluorescent"}, {"donaldson", (kBfcDir / "POLGREE_donaldson.csv").string()}});
  Scene bfc = load_fluorescent_scene(
      "fluo_abs_bfc", {{"type", "fluorescent"}, {"donaldson", (kBfcDir / "POLGREE.BFC").string()}});
  ASSERT_TRUE(csv.materials.at(0).reradiation && bfc.materials.at(0).reradiation);
  const ReradiationMatrix &a = *csv.materials[0].reradiation, &b = *bfc.materials[0].reradiation;
  EXPECT_EQ(b.excitation_nm, a.excitation_nm);
  EXPECT_EQ(b.emission_nm, a.emission_nm);
  EXPECT_EQ(b.values, a.values);
  EXPECT_EQ(bfc.materials[0].type, MaterialType::kFluorescent);
  for (double l : {400.0, 550.0, 700.0})
    EXPECT_EQ(bfc.materials[0].reflectance(l), csv.materials[0].reflectance(l));
  EXPECT_EQ(bfc.warnings.size(), csv.warnings.size());
  EXPECT_FALSE(warnings_with(bfc, {"fluo_abs_bfc.gltf", "STOKES_material.donaldson", "POLGREE.BFC"}).empty());
}

TEST(StokesFluorescent, ShippedBfc450Names) {
  const std::vector<std::string> names = named_reradiation_names();
  ASSERT_EQ(names.size(), 8u);
  for (const std::string& stem :
       {"CIBA12", "CIPLAW10", "HERPICER", "HERPIORA", "IXCRLALE", "PHP8HP1C", "POLGREE", "TEXTYELL"}) {
    const std::string name = std::string("bfc450:") + stem;
    SCOPED_TRACE(name);
    Scene s = load_fluorescent_scene("fluo_named", {{"type", "fluorescent"}, {"donaldson", name}});
    const Material& m = s.materials.at(0);
    EXPECT_EQ(m.type, MaterialType::kFluorescent);
    ASSERT_TRUE(m.reradiation);
    const ReradiationMatrix want = named_reradiation(name);
    EXPECT_EQ(m.reradiation->values, want.values);
    EXPECT_DOUBLE_EQ(m.reflectance(600), want.reflectance()(600));
    // Its cleaning warnings reach the scene, prefixed with the material and the field.
    EXPECT_EQ(warnings_with(s, {"fluo_named.gltf", "material 'm'", "STOKES_material.donaldson"}).size(),
              want.warnings.size());
  }
}

TEST(StokesFluorescent, Parametric) {
  const json refl = {{"wavelengths", {400, 700}}, {"values", {0.2, 0.5}}};
  const json ext = {{"type", "fluorescent"},
                    {"reflectance", refl},
                    {"excitation", {{"wavelengths", {400, 450, 500}}, {"values", {0, 1, 0}}}},
                    {"emission", {{"wavelengths", {500, 550, 600}}, {"values", {0, 1, 0}}}},
                    {"yield", 0.8},
                    {"grid", {400, 700, 10}}};
  Scene s = load_fluorescent_scene("fluo_param", ext);
  EXPECT_TRUE(s.warnings.empty());
  const Material& m = s.materials.at(0);
  EXPECT_EQ(m.type, MaterialType::kFluorescent);
  ASSERT_TRUE(m.reradiation);
  const ReradiationMatrix& r = *m.reradiation;
  ASSERT_EQ(r.excitation_nm.size(), 31u);
  EXPECT_DOUBLE_EQ(r.excitation_nm.front(), 400);
  EXPECT_DOUBLE_EQ(r.excitation_nm.back(), 700);
  EXPECT_EQ(r.emission_nm, r.excitation_nm);
  const Spectrum want_r = Spectrum::tabulated({400, 700}, {0.2, 0.5});
  for (size_t i = 0; i < r.excitation_nm.size(); ++i) {
    const double l = r.excitation_nm[i];
    EXPECT_NEAR(r.at(i, i), want_r(l), 1e-12) << l;
    EXPECT_NEAR(m.reflectance(l), want_r(l), 1e-12) << l;
  }
  // 450 nm (row/column 5) re-emits at 550 nm (row 15); never toward shorter wavelengths.
  EXPECT_GT(r.at(15, 5), 0.0);
  EXPECT_EQ(r.at(5, 15), 0.0);
  EXPECT_GT(r.fluorescent_energy(450), 0.0);
  EXPECT_LE(r.worst_column_energy, 1.0 + 1e-12);
  // Same as building it directly.
  const ReradiationMatrix direct = parametric_reradiation(
      want_r, Spectrum::tabulated({400, 450, 500}, {0, 1, 0}),
      Spectrum::tabulated({500, 550, 600}, {0, 1, 0}), 0.8, WavelengthGrid{400, 700, 10});
  ASSERT_EQ(direct.values.size(), r.values.size());
  for (size_t k = 0; k < r.values.size(); ++k) EXPECT_NEAR(r.values[k], direct.values[k], 1e-15);

  // Defaults: reflectance 0 (only re-emission), grid 300-780 nm step 10.
  s = load_fluorescent_scene("fluo_param_defaults", {{"type", "fluorescent"},
                                                     {"excitation", ext["excitation"]},
                                                     {"emission", ext["emission"]},
                                                     {"yield", 1}});
  const ReradiationMatrix& d = *s.materials.at(0).reradiation;
  ASSERT_EQ(d.excitation_nm.size(), 49u);
  EXPECT_DOUBLE_EQ(d.excitation_nm.front(), 300);
  EXPECT_DOUBLE_EQ(d.excitation_nm.back(), 780);
  for (size_t i = 0; i < d.excitation_nm.size(); ++i) EXPECT_EQ(d.at(i, i), 0.0);
  EXPECT_EQ(s.materials[0].reflectance(550), 0.0);
  EXPECT_GT(d.fluorescent_energy(450), 0.0);

  // Spectra from data files (relative to the scene file), e.g. a dye's excitation/emission.
  fs::copy_file(kRepoData / "fluorescence" / "rhodamine6G_EtOH.csv", temp_dir() / "r6g.csv",
                fs::copy_options::overwrite_existing);
  s = load_fluorescent_scene("fluo_param_files", {{"type", "fluorescent"},
                                                  {"reflectance", 0.1},
                                                  {"excitation", {{"file", "r6g.csv"}, {"column", 1}}},
                                                  {"emission", {{"file", "r6g.csv"}, {"column", 2}}},
                                                  {"yield", 0.95}});
  const ReradiationMatrix& f = *s.materials.at(0).reradiation;
  EXPECT_DOUBLE_EQ(s.materials[0].reflectance(550), 0.1);
  EXPECT_GT(f.fluorescent_energy(530), 0.5);  // the excitation peak: ~0.9 absorbed × ~0.95 × λ_i/λ_o
  EXPECT_LE(f.worst_column_energy, 1.0 + 1e-12);
}

TEST(StokesFluorescentErrors, DonaldsonForm) {
  expect_bad_material("bad_fluo_missing_file",
                      R"({"type": "fluorescent", "donaldson": "no_such_matrix.csv"})",
                      {"STOKES_material.donaldson", "no_such_matrix.csv", "not found", "bfc450:HERPICER"});
  {
    SCOPED_TRACE("unknown name");
    std::string msg;
    fs::path p = write_scene(
        "bad_fluo_name.gltf",
        with_material(triangle_scene(), stokes_material_json(json::parse(
                                            R"({"type": "fluorescent", "donaldson": "bfc450:NOPE"})"))));
    msg = input_error_message([&] { load_gltf(p); });
    expect_contains(msg, {"bad_fluo_name.gltf", "material 'm'", "STOKES_material.donaldson", "bfc450:NOPE"});
    expect_contains(msg, named_reradiation_names());
  }
  // Column 420 nm: 0.9 reflected + 0.2 + 0.1 re-emitted = 1.2 of the incident energy.
  write_file("creates_energy.csv", small_donaldson_csv({{0.5, 0, 0, 0, 0},
                                                        {0, 0.5, 0, 0, 0},
                                                        {0, 0, 0.9, 0, 0},
                                                        {0, 0, 0.2, 0.5, 0},
                                                        {0, 0, 0.1, 0, 0.5}}));
  expect_bad_material("bad_fluo_energy", R"({"type": "fluorescent", "donaldson": "creates_energy.csv"})",
                      {"STOKES_material.donaldson", "creates_energy.csv", "creates energy", "420 nm", "1.2"});
  write_file("malformed.csv", "em_nm\\ex_nm,400,410\n400,0.5\n");
  expect_bad_material("bad_fluo_malformed", R"({"type": "fluorescent", "donaldson": "malformed.csv"})",
                      {"STOKES_material.donaldson", "malformed.csv"});
  write_file("malformed.BFC", "VEC_01\t5167\r\nBFC-450 Matrix File\r\n;x\r\n");
  expect_bad_material("bad_fluo_malformed_bfc", R"({"type": "fluorescent", "donaldson": "malformed.BFC"})",
                      {"STOKES_material.donaldson", "malformed.BFC"});
  expect_bad_material("bad_fluo_donaldson_json", R"({"type": "fluorescent", "donaldson": 3})",
                      {"STOKES_material.donaldson", "string"});
  expect_bad_material("bad_fluo_donaldson_empty", R"({"type": "fluorescent", "donaldson": ""})",
                      {"STOKES_material.donaldson", "empty"});
}

TEST(StokesFluorescentErrors, ParametricForm) {
  const std::string ex = R"("excitation": {"wavelengths": [400, 450, 500], "values": [0, 1, 0]})";
  const std::string em = R"("emission": {"wavelengths": [500, 550, 600], "values": [0, 1, 0]})";
  auto param = [&](const std::string& more) {
    return R"({"type": "fluorescent", )" + ex + ", " + em + (more.empty() ? "" : ", " + more) + "}";
  };
  expect_bad_material("bad_fluo_yield", param(R"("yield": 1.5)"), {"STOKES_material.yield", "[0, 1]", "1.5"});
  expect_bad_material("bad_fluo_yield_negative", param(R"("yield": -0.1)"),
                      {"STOKES_material.yield", "[0, 1]"});
  expect_bad_material("bad_fluo_yield_json", param(R"("yield": "high")"),
                      {"STOKES_material.yield", "number"});
  expect_bad_material("bad_fluo_yield_missing", param(""), {"STOKES_material.yield", "missing"});
  expect_bad_material("bad_fluo_emission_missing", R"({"type": "fluorescent", "yield": 0.5, )" + ex + "}",
                      {"STOKES_material.emission", "missing"});
  expect_bad_material("bad_fluo_reflectance", param(R"("yield": 0.5, "reflectance": 1.2)"),
                      {"STOKES_material.reflectance", "[0, 1]"});
  expect_bad_material("bad_fluo_negative_emission",
                      R"({"type": "fluorescent", "yield": 0.5, "emission": -1, )" + ex + "}",
                      {"STOKES_material.emission", "negative"});
  expect_bad_material("bad_fluo_dark_excitation",
                      R"({"type": "fluorescent", "yield": 0.5, "excitation": 0, )" + em + "}",
                      {"STOKES_material.excitation", "nowhere positive"});
  expect_bad_material("bad_fluo_grid_size", param(R"("yield": 0.5, "grid": [400, 700])"),
                      {"STOKES_material.grid", "3 numbers"});
  expect_bad_material("bad_fluo_grid_order", param(R"("yield": 0.5, "grid": [700, 400, 10])"),
                      {"STOKES_material.grid", "hi_nm"});
  expect_bad_material("bad_fluo_grid_step", param(R"("yield": 0.5, "grid": [400, 700, 0])"),
                      {"STOKES_material.grid", "step_nm"});
  expect_bad_material("bad_fluo_grid_huge", param(R"("yield": 0.5, "grid": [300, 800, 0.01])"),
                      {"STOKES_material.grid", "at most"});
}

TEST(StokesFluorescentErrors, FormsAndKeys) {
  expect_bad_material("bad_fluo_both",
                      R"({"type": "fluorescent", "donaldson": "bfc450:HERPICER", "yield": 0.5})",
                      {"STOKES_material.yield", "\"donaldson\"", "not both"});
  expect_bad_material("bad_fluo_both_reflectance",
                      R"({"type": "fluorescent", "donaldson": "bfc450:HERPICER", "reflectance": 0.5})",
                      {"STOKES_material.reflectance", "not both"});
  expect_bad_material(
      "bad_fluo_neither", R"({"type": "fluorescent"})",
      {"STOKES_material.donaldson", "missing", "bfc450:", "\"excitation\", \"emission\" and \"yield\""});
  expect_bad_material("bad_fluo_unknown_key",
                      R"({"type": "fluorescent", "donaldson": "bfc450:HERPICER", "roughness": 0.1})",
                      {"STOKES_material.roughness", "unknown parameter", "donaldson", "yield"});
}

TEST(StokesFluorescent, MatrixWarningsReachSceneWarnings) {
  // Three anti-Stokes entries (emission below excitation) and two negatives.
  write_file("noisy.csv", small_donaldson_csv({{0.5, 0.02, -0.07, 0, 0},
                                               {-0.01, 0.5, 0, 0.01, 0},
                                               {0.1, 0, 0.5, 0, 0},
                                               {-0.03, 0.1, 0, 0.5, 0},
                                               {0, 0, 0, 0, 0.5}}));
  json doc = with_material(
      triangle_scene(),
      {{"name", "noisy dye"},
       {"extensions", {{"STOKES_material", {{"type", "fluorescent"}, {"donaldson", "noisy.csv"}}}}}});
  Scene s = load_gltf(write_scene("fluo_noisy.gltf", doc));
  ASSERT_EQ(s.warnings.size(), 2u);
  for (const auto& w : s.warnings)
    expect_contains(
        w, {"fluo_noisy.gltf", "material 'noisy dye' (index 0)", "STOKES_material.donaldson", "noisy.csv"});
  EXPECT_EQ(warnings_with(s, {"dropped 3"}).size(), 1u);
  EXPECT_EQ(warnings_with(s, {"clamped 2"}).size(), 1u);
  const ReradiationMatrix& r = *s.materials.at(0).reradiation;
  EXPECT_EQ(r.at(0, 2), 0.0);  // anti-Stokes dropped
  EXPECT_EQ(r.at(3, 0), 0.0);  // negative clamped
  EXPECT_EQ(r.at(2, 0), 0.1);  // kept
  EXPECT_DOUBLE_EQ(s.materials[0].reflectance(420), 0.5);

  // A clean matrix warns about nothing.
  write_file("clean.csv", small_donaldson_csv({{0.5, 0, 0, 0, 0},
                                               {0, 0.5, 0, 0, 0},
                                               {0.1, 0, 0.5, 0, 0},
                                               {0, 0.1, 0, 0.5, 0},
                                               {0, 0, 0, 0, 0.5}}));
  s = load_fluorescent_scene("fluo_clean", {{"type", "fluorescent"}, {"donaldson", "clean.csv"}});
  EXPECT_TRUE(s.warnings.empty());
}

// ---- bad files --------------------------------------------------------------------------------
TEST(SceneFileErrors, MissingAndMalformedFiles) {
  expect_contains(input_error_message([&] { load_gltf(temp_dir() / "does_not_exist.gltf"); }),
                  {"does_not_exist.gltf", "not found"});
  fs::path p = write_file("malformed.gltf", "{ \"asset\": {\"version\": \"2.0\"}, ");
  expect_contains(input_error_message([&] { load_gltf(p); }), {"malformed.gltf"});
  p = write_file("malformed.glb", std::string("glTF\x02\0\0\0\x10\0\0\0", 12));
  expect_contains(input_error_message([&] { load_gltf(p); }), {"malformed.glb"});

  json doc = triangle_scene();
  doc["buffers"][0]["uri"] = "no_such_buffer.bin";
  expect_contains(input_error_message([&] { load_gltf(write_scene("missing_buffer.gltf", doc)); }),
                  {"missing_buffer.gltf", "no_such_buffer.bin"});

  doc = with_material(triangle_scene(), json::parse(R"({"name": "tex", "pbrMetallicRoughness": {
                                                          "baseColorTexture": {"index": 0}, "metallicFactor": 0}})"));
  doc["textures"] = json::parse(R"([{"source": 0}])");
  doc["images"] = json::parse(R"([{"uri": "no_such_image.png"}])");
  expect_contains(input_error_message([&] { load_gltf(write_scene("missing_image.gltf", doc)); }),
                  {"missing_image.gltf", "material 'tex'", "baseColorTexture", "no_such_image.png"});
}

TEST(SceneFileErrors, AccessorAndIndexOutOfRange) {
  json doc = triangle_scene();
  doc["accessors"][0]["count"] = 4;
  expect_contains(input_error_message([&] { load_gltf(write_scene("accessor_range.gltf", doc)); }),
                  {"accessor_range.gltf", "accessor 0", "out of range"});

  doc = triangle_scene();
  doc["accessors"][0]["byteOffset"] = 4;
  expect_contains(input_error_message([&] { load_gltf(write_scene("accessor_offset.gltf", doc)); }),
                  {"accessor_offset.gltf", "accessor 0", "out of range"});

  doc = triangle_scene();
  Bytes b;
  b.f32({0, 0, 0, 1, 0, 0, 0, 1, 0}).u16({0, 1, 7});
  doc["buffers"][0] = {{"byteLength", 42}, {"uri", b.data_uri()}};
  doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 6}});
  doc["accessors"].push_back({{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}});
  doc["meshes"][0]["primitives"][0]["indices"] = 1;
  doc["meshes"][0]["primitives"][0].erase("material");
  expect_contains(input_error_message([&] { load_gltf(write_scene("index_range.gltf", doc)); }),
                  {"index_range.gltf", "index 7", "out of range"});

  doc = triangle_scene();
  doc["meshes"][0]["primitives"][0]["material"] = 3;
  expect_contains(input_error_message([&] { load_gltf(write_scene("material_range.gltf", doc)); }),
                  {"material_range.gltf", "material 3", "out of range"});
}

TEST(SceneFileErrors, SparseAccessorsAndRequiredExtensions) {
  json doc = triangle_scene();
  doc["meshes"][0]["primitives"][0].erase("material");
  doc["accessors"][0]["sparse"] = json::parse(
      R"({"count": 1, "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 0}})");
  expect_contains(input_error_message([&] { load_gltf(write_scene("sparse.gltf", doc)); }),
                  {"sparse.gltf", "sparse accessors are not supported"});

  doc = triangle_scene();
  doc["meshes"][0]["primitives"][0].erase("material");
  doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  expect_contains(input_error_message([&] { load_gltf(write_scene("required_ext.gltf", doc)); }),
                  {"required_ext.gltf", "KHR_draco_mesh_compression", "not supported"});
}

// ---- the documented examples ------------------------------------------------------------------
TEST(SceneExamples, EveryDocsExampleLoads) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kExamples)) {
    if (entry.path().extension() != ".gltf") continue;
    SCOPED_TRACE(entry.path().string());
    ++count;
    Scene s;
    ASSERT_NO_THROW(s = load_gltf(entry.path()));
    EXPECT_FALSE(s.triangles.empty());
    EXPECT_TRUE(s.camera.from_file);
    bool lit = !s.lights.empty() || s.environment.has_value();
    for (const auto& m : s.materials) lit |= m.emissive;
    EXPECT_TRUE(lit);
    for (const auto& w : s.warnings) {
      // The shipped measured Donaldson matrices are cleaned at load time (negatives clamped,
      // anti-Stokes entries dropped) and say so; any other warning is a fault of the example.
      const bool shipped_matrix_cleaned =
          w.find("STOKES_material.donaldson") != std::string::npos &&
          w.find("bispectral_BFC450") != std::string::npos &&
          (w.find(": clamped ") != std::string::npos || w.find(": dropped ") != std::string::npos);
      if (!shipped_matrix_cleaned) ADD_FAILURE() << "warning: " << w;
    }
  }
  EXPECT_GE(count, 9);
}

// The committed scenes (scenes/, made by scenes/generate.py) load, with the materials the
// benchmarks rely on.
TEST(CommittedScenes, EveryCommittedSceneLoads) {
  const fs::path dir = fs::path(STOKES_TEST_DATA_DIR) / ".." / ".." / "scenes";
  int count = 0, fluorescent = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".gltf") continue;
    SCOPED_TRACE(entry.path().string());
    ++count;
    Scene s;
    ASSERT_NO_THROW(s = load_gltf(entry.path()));
    EXPECT_FALSE(s.triangles.empty());
    EXPECT_TRUE(s.camera.from_file);
    for (const auto& m : s.materials) fluorescent += m.type == MaterialType::kFluorescent;
    if (entry.path().stem() == "states") EXPECT_EQ(s.camera.filters.size(), 1u);
  }
  EXPECT_GE(count, 6);
  EXPECT_GE(fluorescent, 2);  // cornell_fluorescent and states
}

const Material& material_named(const Scene& s, const std::string& name) {
  for (const auto& m : s.materials)
    if (m.name == name) return m;
  ADD_FAILURE() << "no material '" << name << "'";
  return s.materials.at(0);
}

TEST(SceneExamples, PolarizerAndSheetsExamples) {
  Scene s = load_gltf(kExamples / "polarizer.gltf");
  const Material& a = material_named(s, "polarizer 0");
  const Material& b = material_named(s, "polarizer 60");
  EXPECT_EQ(a.type, MaterialType::kPolarizer);
  EXPECT_EQ(b.type, MaterialType::kPolarizer);
  // Malus: unpolarised light through both keeps ½ cos² 60° = 1/8.
  EXPECT_NEAR(glm::dot(a.axis, b.axis), 0.5, 1e-6);
  EXPECT_TRUE(material_named(s, "light").emissive);
  EXPECT_TRUE(s.camera.filters.empty());

  s = load_gltf(kExamples / "sheets.gltf");
  EXPECT_EQ(material_named(s, "half-wave 22.5").type, MaterialType::kRetarder);
  EXPECT_NEAR(material_named(s, "half-wave 22.5").retardance_rad, kPi, 1e-12);
  EXPECT_EQ(material_named(s, "rotator 90").type, MaterialType::kRotator);
  EXPECT_NEAR(material_named(s, "rotator 90").rotation_rad, kPi / 2, 1e-12);
  EXPECT_EQ(material_named(s, "nd 50%").type, MaterialType::kFilter);
  EXPECT_DOUBLE_EQ(material_named(s, "nd 50%").transmittance(550), 0.5);
}

TEST(SceneExamples, FluorescentExample) {
  Scene s = load_gltf(kExamples / "fluorescent.gltf");
  const Material& floor = material_named(s, "floor");
  EXPECT_EQ(floor.type, MaterialType::kFluorescent);
  ASSERT_TRUE(floor.reradiation);
  EXPECT_EQ(floor.reradiation->values, named_reradiation("bfc450:HERPICER").values);
  const Material& dye = material_named(s, "rhodamine 6G");
  EXPECT_EQ(dye.type, MaterialType::kFluorescent);
  ASSERT_TRUE(dye.reradiation);
  EXPECT_GT(dye.reradiation->fluorescent_energy(530), 0.0);
  const Material& raw = material_named(s, "polymer green");
  EXPECT_EQ(raw.type, MaterialType::kFluorescent);
  ASSERT_TRUE(raw.reradiation);
  EXPECT_EQ(raw.reradiation->values, named_reradiation("bfc450:POLGREE").values);
  EXPECT_TRUE(material_named(s, "light").emissive);
}

TEST(SceneExamples, CameraFiltersExample) {
  const fs::path p = kExamples / "camera_filters.gltf";
  Scene s = load_gltf(p);  // the first camera: a horizontal polariser
  EXPECT_EQ(s.camera.name, "horizontal");
  ASSERT_EQ(s.camera.filters.size(), 1u);
  EXPECT_EQ(s.camera.filters[0].type, MaterialType::kPolarizer);
  EXPECT_DOUBLE_EQ(s.camera.filters[0].angle_rad, 0.0);
  LoadOptions o;
  o.camera_name = "vertical";
  s = load_gltf(p, o);
  ASSERT_EQ(s.camera.filters.size(), 1u);
  EXPECT_NEAR(s.camera.filters[0].angle_rad, kPi / 2, 1e-12);
  o.camera_name = "circular";
  s = load_gltf(p, o);
  ASSERT_EQ(s.camera.filters.size(), 2u);
  EXPECT_EQ(s.camera.filters[0].type, MaterialType::kRetarder);
  EXPECT_EQ(s.camera.filters[1].type, MaterialType::kPolarizer);
  o.camera_name = "unfiltered";
  EXPECT_TRUE(load_gltf(p, o).camera.filters.empty());
}

}  // namespace

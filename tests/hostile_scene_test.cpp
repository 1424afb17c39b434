// The scene loader against hostile and broken input (docs/scene-format.md, "Limits and hostile
// input"): glTF indices beyond int, wrongly typed properties, numbers beyond float32 or the
// radiance bound, deep and exponentially instanced node graphs, singular cameras, GLB chunk
// lengths, files that are not regular files or are too large, image dimensions, and messages
// that never quote the contents of files a scene points at. Every bad input must end in an
// InputError naming the file (never a crash, a hang or another exception type).
// Fixtures: tests/data/hostile/ (make_hostile.py) and small files written here.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/camera_filters.cpp"  // NOLINT: host/cli is not in stokes_core (see camera_filter_test)
#include "cli/camera_filters.h"
#include "common/error.h"
#include "support/expect_error.h"
#include "scene/gltf_loader.h"
#include "spectra/reradiation.h"
#include "spectra/spectrum.h"
#include "support/run_command.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace stokes;
using stokes::test::input_error_message;

const fs::path kHostile = fs::path(STOKES_TEST_DATA_DIR) / "hostile";

fs::path temp_dir() {
  struct TempDir {
    fs::path path = fs::temp_directory_path() / ("stokes_hostile_test_" + std::to_string(getpid()));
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

fs::path write_scene(const std::string& name, const json& doc) { return write_file(name, doc.dump()); }

std::string base64(const std::string& data) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < data.size(); i += 3) {
    uint32_t n = uint32_t(uint8_t(data[i])) << 16;
    if (i + 1 < data.size()) n |= uint32_t(uint8_t(data[i + 1])) << 8;
    if (i + 2 < data.size()) n |= uint8_t(data[i + 2]);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < data.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < data.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

std::string floats(std::initializer_list<float> v) {
  std::string s;
  for (float f : v) s.append(reinterpret_cast<const char*>(&f), 4);
  return s;
}

// One triangle with positions (accessor 0) and normals (accessor 1), material 0 (a diffuse).
json triangle_scene() {
  json doc = json::parse(R"({
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0, "name": "tri"}],
    "meshes": [{"name": "m", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "material": 0}]}],
    "materials": [{"name": "grey"}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 36}],
    "buffers": [{"byteLength": 72}]
  })");
  doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," +
                             base64(floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1}));
  return doc;
}

json with_stokes_material(json doc, const json& ext) {
  doc["materials"][0] = {{"name", "m"}, {"extensions", {{"STOKES_material", ext}}}};
  return doc;
}


void expect_contains(const std::string& message, const std::vector<std::string>& parts) {
  for (const auto& p : parts)
    EXPECT_NE(message.find(p), std::string::npos) << "'" << p << "' not in: " << message;
}

// Loading `doc` (as `name`) fails with a message holding the file name and `parts`.
void expect_refused(const std::string& name, const json& doc, const std::vector<std::string>& parts) {
  SCOPED_TRACE(name);
  const std::string msg = input_error_message([&] { load_gltf(write_scene(name, doc)); });
  expect_contains(msg, {name});
  expect_contains(msg, parts);
}

// ---- 1: indices beyond int ----------------------------------------------------------------------
TEST(HostileIndices, IndicesBeyondIntAreRefusedByName) {
  json doc = triangle_scene();
  doc["meshes"][0]["primitives"][0]["material"] = 4294967296LL;  // wraps to material 0 in an int
  expect_refused("material_2p32.gltf", doc,
                 {"mesh 'm' (index 0)", "primitives[0].material", "4294967296", "out of range"});

  doc = triangle_scene();
  doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 4294967297LL;  // wraps to 1: the normals
  expect_refused("position_2p32.gltf", doc, {"primitives[0].attributes.POSITION", "out of range"});

  doc = triangle_scene();
  doc["nodes"][0]["mesh"] = -1;
  expect_refused("mesh_negative.gltf", doc, {"node 'tri' (index 0)", "mesh", "-1"});

  doc = triangle_scene();
  doc["scenes"][0]["nodes"][0] = 2147483648LL;
  expect_refused("scene_node_2p31.gltf", doc, {"scene 0", "nodes[0]", "out of range"});

  doc = triangle_scene();
  doc["accessors"][1]["bufferView"] = 1.5;
  expect_refused("bufferview_fraction.gltf", doc, {"accessor 1", "bufferView", "integer"});

  doc = triangle_scene();
  doc["bufferViews"][1]["buffer"] = 4294967296LL;
  expect_refused("buffer_2p32.gltf", doc, {"bufferView 1", "buffer", "out of range"});

  doc = triangle_scene();
  doc["nodes"][0]["children"] = json::array({-4294967295LL});
  expect_refused("child_negative.gltf", doc, {"node 'tri' (index 0)", "children[0]"});

  doc = triangle_scene();
  doc["materials"][0] = json::parse(R"({"name": "t", "pbrMetallicRoughness": {"baseColorTexture": {"index": 4294967296}}})");
  expect_refused("texture_2p32.gltf", doc, {"material 't' (index 0)", "baseColorTexture.index", "out of range"});
}

// ---- 2: wrongly typed properties ------------------------------------------------------------------
TEST(HostileTypes, WronglyTypedPropertiesAreRefused) {
  json doc = triangle_scene();
  doc["materials"][0]["pbrMetallicRoughness"] = {{"baseColorFactor", "red"}};
  expect_refused("basecolor_string.gltf", doc,
                 {"material 'grey' (index 0)", "pbrMetallicRoughness.baseColorFactor", "expected"});

  doc = triangle_scene();
  doc["materials"][0]["emissiveFactor"] = json::array({1, "x", 0});
  expect_refused("emissive_string.gltf", doc, {"material 'grey' (index 0)", "emissiveFactor", "expected"});

  doc = triangle_scene();
  doc["materials"][0]["doubleSided"] = "yes";
  expect_refused("doublesided_string.gltf", doc, {"doubleSided", "expected"});

  doc = triangle_scene();
  doc["nodes"][0]["translation"] = "up";
  expect_refused("translation_string.gltf", doc, {"node 'tri' (index 0)", "translation", "expected"});

  doc = triangle_scene();
  doc["materials"][0]["extensions"] = {{"KHR_materials_emissive_strength", "strong"}};
  expect_refused("ext_not_object.gltf", doc, {"KHR_materials_emissive_strength", "expected"});

  doc = with_stokes_material(triangle_scene(), {{"type", "emitter"}, {"spectrum", 1}, {"two_sided", "yes"}});
  expect_refused("two_sided_string.gltf", doc, {"STOKES_material.two_sided", "expected true or false"});
}

// ---- 3: numbers beyond float32 or the radiance bound -------------------------------------------------
TEST(HostileNumbers, RadiancesAndTransformsBeyondTheBoundsAreRefused) {
  for (double r : {1e38, 1e39, 1e300}) {
    json doc = with_stokes_material(triangle_scene(), {{"type", "emitter"}, {"spectrum", 1}, {"radiance", r}});
    expect_refused("emitter_" + std::to_string(int(std::log10(r))) + ".gltf", doc,
                   {"material 'm' (index 0)", "STOKES_material.radiance"});
  }
  json doc = with_stokes_material(triangle_scene(), {{"type", "emitter"}, {"spectrum", 1e35}});
  expect_refused("emitter_spectrum_1e35.gltf", doc, {"STOKES_material.spectrum", "1e+30"});

  doc = with_stokes_material(triangle_scene(), json::parse(R"({"type": "emitter",
      "spectrum": {"wavelengths": [400, 700], "values": [1, 1e39]}})"));
  expect_refused("emitter_table_1e39.gltf", doc, {"STOKES_material.spectrum"});

  doc = triangle_scene();
  doc["extensions"] = {{"STOKES_environment", {{"spectrum", "E"}, {"radiance", 1e38}}}};
  expect_refused("environment_1e38.gltf", doc, {"STOKES_environment.radiance"});

  doc = triangle_scene();
  doc["materials"][0]["emissiveFactor"] = {1, 1, 1};
  doc["materials"][0]["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", 1e38}}}};
  expect_refused("emissive_strength_1e38.gltf", doc, {"emissiveStrength"});

  doc = triangle_scene();
  doc["extensions"] = {{"KHR_lights_punctual", {{"lights", {{{"type", "point"}, {"intensity", 1e38}}}}}}};
  doc["nodes"].push_back({{"name", "lamp"}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  doc["scenes"][0]["nodes"].push_back(1);
  expect_refused("point_1e38.gltf", doc, {"KHR_lights_punctual light 0", "intensity"});

  doc = triangle_scene();
  doc["nodes"][0]["translation"] = {0, 1e39, 0};
  expect_refused("translation_1e39.gltf", doc, {"node 'tri' (index 0)", "translation"});

  doc = triangle_scene();
  doc["nodes"][0]["scale"] = {1e30, 1e30, 1e30};  // each finite, the vertices beyond float32
  expect_refused("scale_1e30.gltf", doc, {"node 'tri' (index 0)"});

  doc = with_stokes_material(triangle_scene(), {{"type", "dielectric"}, {"ior", 1e37}});
  expect_refused("ior_1e37.gltf", doc, {"STOKES_material.ior"});
  doc = with_stokes_material(triangle_scene(), {{"type", "conductor"}, {"eta", 1e20}, {"k", 1}});
  expect_refused("eta_1e20.gltf", doc, {"STOKES_material.eta"});

  doc = with_stokes_material(triangle_scene(), {{"type", "rotator"}, {"angle_deg", 1e300}});
  expect_refused("rotator_1e300.gltf", doc, {"STOKES_material.angle_deg"});
}

TEST(HostileNumbers, CommandLineFilterAnglesBeyondTheBoundAreUsageErrors) {
  for (const std::string spec : {"polarizer:1e308", "rotator:1e20", "retarder:1e300:0", "retarder:90:1e30"}) {
    SCOPED_TRACE(spec);
    EXPECT_THROW(cli::parse_filter_specs({spec}), UsageError);
  }
  EXPECT_NO_THROW(cli::parse_filter_specs({"polarizer:-720"}));
}

// ---- 4: deep and exponentially instanced node graphs --------------------------------------------------
TEST(HostileNodes, DeepChainLoadsWithoutRecursion) {
  json doc = triangle_scene();
  const int depth = 30000;  // the recursive visit overflowed the stack at about 8000
  doc["nodes"] = json::array();
  for (int i = 0; i < depth; ++i) {
    json n = {{"translation", {0, 0, 0}}};
    if (i + 1 < depth) n["children"] = {i + 1};
    else n["mesh"] = 0;
    doc["nodes"].push_back(n);
  }
  Scene s = load_gltf(write_scene("deep_chain.gltf", doc));
  EXPECT_EQ(s.triangles.size(), 1u);

  doc["nodes"][depth - 1]["children"] = {0};  // a cycle through the whole chain
  expect_refused("deep_cycle.gltf", doc, {"cycle"});
}

TEST(HostileNodes, InstanceExplosionIsCountedBeforeExpanding) {
  json doc = triangle_scene();
  const int levels = 26;  // 2^26 instances of the one-triangle mesh
  doc["nodes"] = json::array();
  for (int i = 0; i < levels; ++i) doc["nodes"].push_back({{"children", {i + 1, i + 1}}});
  doc["nodes"].push_back({{"mesh", 0}});
  const fs::path p = write_scene("instance_bomb.gltf", doc);
  EXPECT_LT(fs::file_size(p), 4096u);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string msg = input_error_message([&] { load_gltf(p); });
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  expect_contains(msg, {"instance_bomb.gltf", "67108864 triangles", "--max-triangles"});

  // The limit is an option: 4 instances pass at 4 and fail at 3.
  doc["nodes"] = json::array({json{{"children", {1, 1}}}, json{{"children", {2, 2}}}, json{{"mesh", 0}}});
  const fs::path q = write_scene("four_instances.gltf", doc);
  LoadOptions o;
  o.max_triangles = 4;
  EXPECT_EQ(load_gltf(q, o).triangles.size(), 4u);
  o.max_triangles = 3;
  expect_contains(input_error_message([&] { load_gltf(q, o); }), {"four_instances.gltf", "4 triangles"});
}

TEST(HostileNodes, MaxTrianglesOnTheCommandLine) {
  json doc = triangle_scene();
  doc["nodes"] = json::array({json{{"children", {1, 1}}}, json{{"children", {2, 2}}}, json{{"mesh", 0}}});
  const std::string scene = write_scene("four_instances_cli.gltf", doc).string();
  const std::string cli = "'" + test::stokes_cli() + "' info '" + scene + "'";
  EXPECT_EQ(test::run_command(cli + " --max-triangles 4").status, 0);
  const test::CommandResult r = test::run_command(cli + " --max-triangles 3");
  EXPECT_EQ(r.status, 1) << r.output;
  expect_contains(r.output, {"four_instances_cli.gltf", "4 triangles", "limit of 3"});
  EXPECT_EQ(test::run_command(cli + " --max-triangles 0").status, 2);
}

// ---- 5: cameras ------------------------------------------------------------------------------------
TEST(HostileCamera, SingularTransformsAndBadParametersAreRefused) {
  auto with_camera = [](const json& node_fields, const json& perspective) {
    json doc = triangle_scene();
    doc["cameras"] = {{{"name", "eye"}, {"type", "perspective"}, {"perspective", perspective}}};
    json node = {{"camera", 0}, {"name", "cam"}, {"translation", {0, 0, 3}}};
    for (auto it = node_fields.begin(); it != node_fields.end(); ++it) node[it.key()] = it.value();
    doc["nodes"].push_back(node);
    doc["scenes"][0]["nodes"].push_back(1);
    return doc;
  };
  const json ok = {{"yfov", 0.8}, {"znear", 0.01}};
  EXPECT_NO_THROW(load_gltf(write_scene("camera_ok.gltf", with_camera(json::object(), ok))));
  expect_refused("camera_zero_scale.gltf", with_camera({{"scale", {0, 0, 0}}}, ok), {"camera 'eye'", "singular"});
  json zero = json::array();
  for (int i = 0; i < 16; ++i) zero.push_back(0);
  json node_matrix = {{"matrix", zero}};
  json cam = with_camera(json::object(), ok);
  cam["nodes"][1].erase("translation");
  cam["nodes"][1]["matrix"] = zero;
  expect_refused("camera_zero_matrix.gltf", cam, {"camera 'eye'", "singular"});
  expect_refused("camera_yfov_tiny.gltf", with_camera(json::object(), {{"yfov", 1e-30}, {"znear", 0.01}}),
                 {"camera 'eye'", "yfov"});
  expect_refused("camera_znear_negative.gltf", with_camera(json::object(), {{"yfov", 0.8}, {"znear", -1}}),
                 {"camera 'eye'", "znear"});
  expect_refused("camera_aspect_huge.gltf",
                 with_camera(json::object(), {{"yfov", 0.8}, {"znear", 0.01}, {"aspectRatio", 1e39}}),
                 {"camera 'eye'", "aspectRatio"});
}

// ---- 6: GLB chunk lengths ----------------------------------------------------------------------------
std::string u32(uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); }

std::string glb(const std::string& json_text, const std::string& bin, uint32_t bin_claimed,
                uint32_t total_claimed = 0) {
  std::string j = json_text;
  while (j.size() % 4) j += ' ';
  std::string b = bin;
  while (b.size() % 4) b += '\0';
  std::string out = u32(0x46546C67) + u32(2) + u32(0);
  out += u32(uint32_t(j.size())) + u32(0x4E4F534A) + j;
  out += u32(bin_claimed) + u32(0x004E4942) + b;
  const uint32_t total = total_claimed ? total_claimed : uint32_t(out.size());
  std::memcpy(&out[8], &total, 4);
  return out;
}

TEST(HostileGlb, ChunkLengthsBeyondTheFileAreRefused) {
  json doc = triangle_scene();
  doc["buffers"][0].erase("uri");
  const std::string bin = floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1});
  const fs::path ok = write_file("ok.glb", glb(doc.dump(), bin, uint32_t(bin.size())));
  EXPECT_EQ(load_gltf(ok).triangles.size(), 1u);

  doc["buffers"][0]["byteLength"] = 0x7fff0000;
  doc["bufferViews"][1]["byteLength"] = 0x7ff00000;
  const fs::path big = write_file("bin_too_long.glb", glb(doc.dump(), bin, 0x7fff0000u, 0));
  expect_contains(input_error_message([&] { load_gltf(big); }), {"bin_too_long.glb", "BIN chunk", "bytes"});

  const fs::path total = write_file("total_too_long.glb", glb(doc.dump(), bin, uint32_t(bin.size()), 1u << 30));
  expect_contains(input_error_message([&] { load_gltf(total); }), {"total_too_long.glb", "length"});

  std::string odd = glb(triangle_scene().dump(), "", 0);
  odd.resize(odd.size() - 8);  // no BIN chunk
  uint32_t jl;
  std::memcpy(&jl, &odd[12], 4);
  jl -= 1;  // not a multiple of 4
  std::memcpy(&odd[12], &jl, 4);
  const uint32_t tl = uint32_t(odd.size());
  std::memcpy(&odd[8], &tl, 4);
  expect_contains(input_error_message([&] { load_gltf(write_file("json_unaligned.glb", odd)); }),
                  {"json_unaligned.glb", "JSON chunk"});

  std::string first_bin = u32(0x46546C67) + u32(2) + u32(20 + 4) + u32(4) + u32(0x004E4942) + u32(0);
  expect_contains(input_error_message([&] { load_gltf(write_file("bin_first.glb", first_bin)); }),
                  {"bin_first.glb", "JSON chunk"});
}

// ---- 7: files a scene points at ----------------------------------------------------------------------
TEST(HostileFiles, SpectrumFilesMustBeRegularAndSmall) {
  auto spectrum_file = [](const std::string& file) {
    return with_stokes_material(triangle_scene(),
                                {{"type", "emitter"}, {"spectrum", {{"file", file}}}});
  };
  const auto t0 = std::chrono::steady_clock::now();
  expect_refused("spectrum_dev_zero.gltf", spectrum_file("/dev/zero"),
                 {"STOKES_material.spectrum.file", "/dev/zero", "not a regular file"});
  const fs::path fifo = temp_dir() / "fifo.csv";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  expect_refused("spectrum_fifo.gltf", spectrum_file("fifo.csv"), {"fifo.csv", "not a regular file"});
  fs::create_directories(temp_dir() / "dir.csv");
  expect_refused("spectrum_dir.gltf", spectrum_file("dir.csv"), {"dir.csv", "not a regular file"});
  {  // a sparse file beyond the 64 MiB text limit
    std::ofstream(temp_dir() / "huge.csv") << "400,1\n";
    fs::resize_file(temp_dir() / "huge.csv", (64u << 20) + 1);
  }
  expect_refused("spectrum_huge.gltf", spectrum_file("huge.csv"), {"huge.csv", "67108865 bytes", "64 MiB"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);

  // The entry points themselves.
  expect_contains(input_error_message([&] { load_spectrum_csv("/dev/zero"); }), {"/dev/zero", "not a regular file"});
  expect_contains(input_error_message([&] { load_reradiation_file(fifo); }), {"fifo.csv", "not a regular file"});
}

TEST(HostileFiles, SceneFileMustBeRegularAndSmall) {
  const auto t0 = std::chrono::steady_clock::now();
  expect_contains(input_error_message([&] { load_gltf("/dev/zero"); }), {"/dev/zero", "not a regular file"});
  const fs::path fifo = temp_dir() / "scene_fifo.gltf";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  expect_contains(input_error_message([&] { load_gltf(fifo); }), {"scene_fifo.gltf", "not a regular file"});
  const fs::path big = temp_dir() / "big.gltf";
  std::ofstream(big) << "{";
  fs::resize_file(big, (64u << 20) + 1);  // sparse
  expect_contains(input_error_message([&] { load_gltf(big); }), {"big.gltf", "67108865 bytes", "64 MiB"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
}

TEST(HostileFiles, BufferAndImageUrisAreChecked) {
  fs::create_directories(temp_dir() / "bufdir");
  json doc = triangle_scene();
  doc["buffers"][0]["uri"] = "bufdir";
  expect_refused("buffer_dir.gltf", doc, {"buffer 0", "uri", "not a regular file"});

  doc["buffers"][0]["uri"] = "a%zzb.bin";
  expect_refused("buffer_bad_escape.gltf", doc, {"buffer 0", "uri", "%-escape"});

  doc["buffers"][0]["uri"] = "";
  expect_refused("buffer_empty_uri.gltf", doc, {"buffer 0", "uri", "empty"});

  const fs::path fifo = temp_dir() / "buf.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  doc["buffers"][0]["uri"] = "buf.fifo";
  expect_refused("buffer_fifo.gltf", doc, {"buffer 0", "not a regular file"});

  // Escapes that decode to a file name work.
  write_file("tri angle.bin", floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1}));
  doc["buffers"][0]["uri"] = "tri%20angle.bin";
  EXPECT_EQ(load_gltf(write_scene("buffer_escaped.gltf", doc)).triangles.size(), 1u);
}

// ---- 8: images ---------------------------------------------------------------------------------------
TEST(HostileImages, DimensionsAreCheckedBeforeDecodingAndErrorsNameTheImage) {
  fs::copy_file(kHostile / "huge_12000_png.bin", temp_dir() / "huge_12000.png", fs::copy_options::overwrite_existing);
  json doc = triangle_scene();
  doc["materials"][0] = json::parse(R"({"name": "tex", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}})");
  doc["textures"] = json::parse(R"([{"source": 0}])");
  doc["images"] = json::parse(R"([{"name": "big", "uri": "huge_12000.png"}])");
  const auto t0 = std::chrono::steady_clock::now();
  expect_refused("huge_image.gltf", doc, {"image 'big' (index 0)", "huge_12000.png", "12000 x 12000"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);

  write_file("not_a.png", "this is not an image at all");
  doc["images"] = json::parse(R"([{"uri": "not_a.png"}])");
  expect_refused("unreadable_image.gltf", doc, {"image 0", "not_a.png"});
}

// ---- 9: messages ---------------------------------------------------------------------------------
TEST(HostileMessages, FileContentsAreNeverQuoted) {
  write_file("secret.csv", "wavelength,value\n400,SECRET-PASSWORD-123\n700,1\n");
  json doc = with_stokes_material(triangle_scene(), {{"type", "emitter"}, {"spectrum", {{"file", "secret.csv"}}}});
  std::string msg = input_error_message([&] { load_gltf(write_scene("quotes_csv.gltf", doc)); });
  expect_contains(msg, {"quotes_csv.gltf", "secret.csv:2", "field 2"});
  EXPECT_EQ(msg.find("SECRET"), std::string::npos) << msg;

  write_file("secret_header.csv", "SECRET-HEADER,TOKEN\n400\n700,1\n");
  doc = with_stokes_material(triangle_scene(), {{"type", "emitter"}, {"spectrum", {{"file", "secret_header.csv"}}}});
  msg = input_error_message([&] { load_gltf(write_scene("quotes_header.gltf", doc)); });
  expect_contains(msg, {"secret_header.csv:2"});
  EXPECT_EQ(msg.find("TOKEN"), std::string::npos) << msg;

  write_file("secret.bin", "SECRET-BUFFER-CONTENTS");
  doc = triangle_scene();
  doc["buffers"][0]["uri"] = "secret.bin";
  msg = input_error_message([&] { load_gltf(write_scene("quotes_buffer.gltf", doc)); });
  EXPECT_EQ(msg.find("SECRET"), std::string::npos) << msg;

  // A scene file's own tokens are quoted at most 32 printable characters long.
  doc = with_stokes_material(triangle_scene(), {{"type", std::string(100, 'T')}});
  doc["materials"][0]["name"] = std::string(200, 'N') + "\x1b[2J";
  msg = input_error_message([&] { load_gltf(write_scene("long_name.gltf", doc)); });
  expect_contains(msg, {"long_name.gltf", "material '" + std::string(32, 'N') + "...' (index 0)",
                        "'" + std::string(32, 'T') + "...'"});
  EXPECT_EQ(msg.find(std::string(33, 'N')), std::string::npos) << msg;
  EXPECT_EQ(msg.find(std::string(33, 'T')), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;

  // A JSON syntax error in a file given as a glTF quotes nothing of it.
  write_file("not_json.gltf", "SECRET-JSON-TEXT and more");
  msg = input_error_message([&] { load_gltf(temp_dir() / "not_json.gltf"); });
  expect_contains(msg, {"not_json.gltf"});
  EXPECT_EQ(msg.find("SECRET"), std::string::npos) << msg;
}

TEST(HostileMessages, DonaldsonGridErrorNamesFileAndMaterial) {
  // Excitation and emission grids that share no wavelength: no reflectance diagonal.
  write_file("disjoint.csv", "em\\ex,300,310\n400,0,0\n410,0,0\n");
  json doc = with_stokes_material(triangle_scene(), {{"type", "fluorescent"}, {"donaldson", "disjoint.csv"}});
  expect_refused("donaldson_grid.gltf", doc,
                 {"material 'm' (index 0)", "STOKES_material.donaldson", "disjoint.csv", "no reflectance"});
}

TEST(HostileMessages, OnlyInputErrorsForGarbage) {
  // Inputs that once escaped as other exception types or crashes.
  const std::vector<std::string> garbage = {
      "", "[]", "null", "{\"asset\": 5}", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": 3}",
      "{\"asset\": {\"version\": \"2.0\"}, \"materials\": [{\"extensions\": {\"STOKES_material\": []}}]}",
      "{\"asset\": {\"version\": \"2.0\"}, \"extensions\": {\"STOKES_environment\": {\"spectrum\": {\"file\": 3}}}}",
      // nested 200000 deep in extras (tinygltf converts extras recursively)
      "{\"asset\": {\"version\": \"2.0\"}, \"extras\": " + std::string(200000, '[') + std::string(200000, ']') + "}",
      std::string("glTF\x02\0\0\0\x0c\0\0\0", 12)};
  for (size_t i = 0; i < garbage.size(); ++i) {
    SCOPED_TRACE(garbage[i].substr(0, 80));
    const std::string name = "garbage_" + std::to_string(i) + (i + 1 == garbage.size() ? ".glb" : ".gltf");
    expect_contains(input_error_message([&] { load_gltf(write_file(name, garbage[i])); }), {name});
  }
}

}  // namespace

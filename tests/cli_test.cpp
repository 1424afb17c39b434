// End-to-end tests of the `stokes` command: the real binary (STOKES_CLI_PATH), run through
// a shell or fork/exec, judged by its exit status, its messages and the files it leaves.
//
// Good scenes: tests/data/cli/lit.gltf (a diffuse floor under a blackbody quad light) and
// tests/data/cli/no_lights.gltf (the floor alone), plus docs/examples/emitter.gltf. Bad
// scenes are generated into temporary directories from the template in scene_text().
// Renders are tiny (<= 32x24 pixels, <= 2 spp) so the whole file runs in well under a
// minute on two cores with a warm kernel cache.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfStringAttribute.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "device/device.h"
#include "support/run_command.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const fs::path kCliData = fs::path(STOKES_TEST_DATA_DIR) / "cli";
const fs::path kExamples = fs::path(STOKES_SOURCE_DIR) / "docs" / "examples";

// ---- processes ----------------------------------------------------------------------------

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
std::string quote(const fs::path& p) { return quote(p.string()); }

// A fresh directory under the temporary directory, removed again at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("stokes-cli-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" + tag);
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

struct Result {
  int status = -1;  // exit status; 1000 + signal number if killed by a signal
  std::string out, err;
  std::string all() const { return "[exit status " + std::to_string(status) + "]\n--- stdout:\n" + out + "--- stderr:\n" + err; }
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << "cannot write " << p;
}

// Runs `stokes ARGS` (ARGS already shell-quoted), stdout and stderr apart.
Result stokes_run(const std::string& args) {
  static std::atomic<int> counter{0};
  const fs::path err_file = fs::temp_directory_path() / ("stokes-cli-test-" + std::to_string(::getpid()) +
                                                         "-stderr-" + std::to_string(counter++));
  const std::string line = quote(test::stokes_cli()) + " " + args + " 2>" + quote(err_file) + " </dev/null";
  Result r;
  FILE* p = popen(line.c_str(), "r");
  if (!p) {
    r.err = "popen failed";
    return r;
  }
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  if (WIFEXITED(st)) {
    r.status = WEXITSTATUS(st);
    // sh reports a child killed by signal N as exit status 128 + N.
  } else if (WIFSIGNALED(st)) {
    r.status = 1000 + WTERMSIG(st);
  }
  r.err = read_file(err_file);
  std::error_code ec;
  fs::remove(err_file, ec);
  return r;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) lines.push_back(l);
  return lines;
}

// The names in a directory, sorted.
std::vector<std::string> dir_entries(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "(nothing)" : s;
}

bool on_path(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

// ---- images -------------------------------------------------------------------------------

struct Exr {
  bool ok = false;
  std::string error;
  int width = 0, height = 0;
  std::map<std::string, std::vector<float>> channels;  // by name (sorted)
  long spp = -1;                                       // stokes:samplesPerPixel
  std::string complete;                                // stokes:complete
  std::vector<std::string> s0() const {
    std::vector<std::string> names;
    for (const auto& [name, data] : channels)
      if (name.rfind("S0.", 0) == 0) names.push_back(name);
    return names;
  }
};

Exr read_exr(const fs::path& path) {
  Exr e;
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& h = file.header();
    const Imath::Box2i dw = h.dataWindow();
    e.width = dw.max.x - dw.min.x + 1;
    e.height = dw.max.y - dw.min.y + 1;
    Imf::FrameBuffer fb;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
      std::vector<float>& v = e.channels[it.name()];
      v.assign(size_t(e.width) * size_t(e.height), -12345.0f);
      char* origin = reinterpret_cast<char*>(v.data()) -
                     (ptrdiff_t(dw.min.x) + ptrdiff_t(dw.min.y) * e.width) * ptrdiff_t(sizeof(float));
      fb.insert(it.name(), Imf::Slice(Imf::FLOAT, origin, sizeof(float), sizeof(float) * size_t(e.width)));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    if (const auto* a = h.findTypedAttribute<Imf::IntAttribute>("stokes:samplesPerPixel")) e.spp = a->value();
    if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("stokes:complete")) e.complete = a->value();
    e.ok = true;
  } catch (const std::exception& ex) {
    e.error = ex.what();
  }
  return e;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Width and height from a PNG's IHDR chunk; false unless the file starts like a PNG.
bool png_size(const fs::path& path, int* w, int* h) {
  const std::string s = read_file(path);
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (s.size() < 24 || std::memcmp(s.data(), kSig, 8) != 0 || s.compare(12, 4, "IHDR") != 0) return false;
  auto be32 = [&](size_t o) {
    return int((unsigned char)s[o] << 24 | (unsigned char)s[o + 1] << 16 | (unsigned char)s[o + 2] << 8 |
               (unsigned char)s[o + 3]);
  };
  *w = be32(16);
  *h = be32(20);
  return true;
}

// ---- scenes -------------------------------------------------------------------------------

const char* kQuadBase64 =
    "AACAvwAAAAAAAIA/AACAPwAAAAAAAIA/AACAPwAAAAAAAIC/AACAvwAAAAAAAIC/AAAAAAAAgD8AAAAAAAAAAAAAgD8AAAAAAAAAAAAAgD8AAAAA"
    "AAAAAAAAgD8AAAAAAAAAAAAAgD8AAIA/AACAPwAAgD8AAAAAAAAAAAAAAAAAAAEAAgAAAAIAAwA=";

struct SceneParts {
  std::string floor = R"({"type": "diffuse", "reflectance": 0.5})";                          // STOKES_material
  std::string light = R"({"type": "emitter", "spectrum": {"blackbody": 2700}, "radiance": 10})";  // STOKES_material
  std::string buffer_uri = std::string("data:application/octet-stream;base64,") + kQuadBase64;
  std::string root_extra;  // more root members, each followed by a comma
};

// lit.gltf with its parts replaced.
std::string scene_text(const SceneParts& p) {
  return std::string("{\n") +
         R"(  "asset": {"version": "2.0", "generator": "tests/cli_test.cpp"},
  "extensionsUsed": ["STOKES_material"],
)" + p.root_extra +
         R"(
  "scene": 0,
  "scenes": [{"nodes": [0, 1, 2]}],
  "nodes": [
    {"name": "camera", "camera": 0, "translation": [0, 1.2, 3.5], "rotation": [-0.084547, 0, 0, 0.996419]},
    {"name": "floor", "mesh": 0, "scale": [2, 1, 2]},
    {"name": "light", "mesh": 1, "translation": [0, 2.2, 0], "rotation": [1, 0, 0, 0], "scale": [0.5, 1, 0.5]}
  ],
  "cameras": [{"name": "main", "type": "perspective", "perspective": {"yfov": 0.6981, "znear": 0.01}}],
  "meshes": [
    {"name": "floor", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]},
    {"name": "light", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 1}]}
  ],
  "materials": [
    {"name": "floor", "extensions": {"STOKES_material": )" +
         p.floor + R"(}},
    {"name": "light", "extensions": {"STOKES_material": )" +
         p.light + R"(}}
  ],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 0, 1]},
    {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
    {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}
  ],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 48},
    {"buffer": 0, "byteOffset": 48, "byteLength": 48},
    {"buffer": 0, "byteOffset": 96, "byteLength": 32},
    {"buffer": 0, "byteOffset": 128, "byteLength": 12}
  ],
  "buffers": [{"byteLength": 140, "uri": ")" +
         p.buffer_uri + R"("}]
}
)";
}

// ---- the command line itself --------------------------------------------------------------

TEST(CliBasics, VersionPrintsVersionAndCommit) {
  const Result r = stokes_run("--version");
  EXPECT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(r.out.rfind(std::string("stokes ") + STOKES_VERSION, 0), 0u) << r.all();
  EXPECT_EQ(lines_of(r.out).size(), 1u) << r.all();
  EXPECT_EQ(r.err, "") << r.all();
}

TEST(CliBasics, HelpDescribesEveryCommandAndTheExitStatuses) {
  for (const char* arg : {"--help", "-h"}) {
    const Result r = stokes_run(arg);
    EXPECT_EQ(r.status, 0) << arg << "\n" << r.all();
    for (const char* s : {"usage", "stokes render", "stokes devices", "stokes info", "--spp", "--res", "Exit status"})
      EXPECT_TRUE(contains(r.out, s)) << arg << ": no '" << s << "' in\n" << r.all();
    EXPECT_EQ(r.err, "") << r.all();
  }
}

TEST(CliBasics, RenderHelpListsItsOptions) {
  const Result r = stokes_run("render --help");
  EXPECT_EQ(r.status, 0) << r.all();
  for (const char* s : {"usage: stokes render SCENE", "-o OUT.exr", "--spp", "--res", "--seed", "--device",
                        "--wavelengths", "--bands", "--quiet"})
    EXPECT_TRUE(contains(r.out, s)) << "no '" << s << "' in\n" << r.all();
  EXPECT_EQ(r.err, "") << r.all();
}

// A usage error: exit status 2, "stokes: error: ..." on stderr, a pointer to --help, and
// nothing on stdout.
void expect_usage_error(const Result& r, const std::string& what, const std::string& mention) {
  EXPECT_EQ(r.status, 2) << what << "\n" << r.all();
  EXPECT_TRUE(contains(r.err, "stokes: error:")) << what << ": no 'stokes: error:' on stderr\n" << r.all();
  EXPECT_TRUE(contains(r.err, "--help")) << what << ": no hint to see --help\n" << r.all();
  if (!mention.empty()) {
    EXPECT_TRUE(contains(r.err, mention)) << what << ": does not name '" << mention << "'\n" << r.all();
  }
  EXPECT_EQ(r.out, "") << what << "\n" << r.all();
}

TEST(CliBasics, NoArgumentsIsAUsageErrorWithAHint) {
  SCOPED_TRACE("`stokes` with no arguments must fail like any other usage error: exit status 2 and a "
               "'stokes: error: ...' line with a hint to see --help (a bare usage text is not an error message)");
  expect_usage_error(stokes_run(""), "stokes (no arguments)", "");
}

TEST(CliBasics, UnknownCommandIsAUsageErrorNamingIt) {
  expect_usage_error(stokes_run("frobnicate"), "stokes frobnicate", "frobnicate");
  expect_usage_error(stokes_run("--frobnicate"), "stokes --frobnicate", "--frobnicate");
}

TEST(CliBasics, UnknownOptionIsAUsageErrorNamingIt) {
  const std::string scene = quote(kCliData / "lit.gltf");
  expect_usage_error(stokes_run("render " + scene + " --frobnicate"), "stokes render SCENE --frobnicate",
                     "--frobnicate");
  expect_usage_error(stokes_run("info " + scene + " --frobnicate"), "stokes info SCENE --frobnicate",
                     "--frobnicate");
  expect_usage_error(stokes_run("devices --frobnicate"), "stokes devices --frobnicate", "--frobnicate");
}

TEST(CliBasics, InfoDescribesAGoodScene) {
  const Result r = stokes_run("info " + quote(kCliData / "lit.gltf"));
  ASSERT_EQ(r.status, 0) << r.all();
  for (const char* s : {"4 triangles", "2 materials", "material 0 'floor': diffuse", "material 1 'light': emitter",
                        "camera 'main'", "BVH:"})
    EXPECT_TRUE(contains(r.out, s)) << "no '" << s << "' in\n" << r.all();
}

// `info` lists the textures (tests/data/scene/primitives.glb has one): size, format, the
// materials that use it, its device memory and the texel table's; a rendered texture is
// not warned about.
TEST(CliBasics, InfoListsTexturesNamingTheMaterial) {
  const Result r = stokes_run("info " + quote(fs::path(STOKES_TEST_DATA_DIR) / "scene" / "primitives.glb"));
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_TRUE(contains(r.out, "texture 0 'checker': 2 x 2, PNG, 8-bit; base colour of 'textured', 80 B on the device "
                              "per material factor"))
      << r.all();
  EXPECT_TRUE(contains(r.out, "texel table: 5 texels in 1 records, 144 B on the device")) << r.all();
  EXPECT_FALSE(contains(r.err, "texture")) << r.all();
}

// `info` describes the environment: an image (its file, size, kind, the colour fits) and
// the polarised sky (sun, degree of polarisation).
TEST(CliBasics, InfoDescribesTheEnvironmentImageAndTheSky) {
  const Result image = stokes_run("info " + quote(kExamples / "environment_image.gltf"));
  ASSERT_EQ(image.status, 0) << image.all();
  for (const char* s : {"environment: image", "environment_sky.hdr", "64 x 32", "RGB (", "colour fits", "rotated 0 deg"})
    EXPECT_TRUE(contains(image.out, s)) << "no '" << s << "' in\n" << image.all();
  const Result sky = stokes_run("info " + quote(kExamples / "environment_sky.gltf"));
  ASSERT_EQ(sky.status, 0) << sky.all();
  for (const char* s : {"environment: polarised sky", "DoLP max 0.8", "radiance 0.3", "sun radiance 30000"})
    EXPECT_TRUE(contains(sky.out, s)) << "no '" << s << "' in\n" << sky.all();
}

// ---- bad input files: exit status 1, one message naming the file ---------------------------

struct BadInput {
  const char* name;
  // Writes the scene (or not) into `dir`; returns its path.
  fs::path (*make)(const fs::path& dir);
  std::vector<std::string> mentions;  // besides the file name
};

fs::path write_scene(const fs::path& dir, const std::string& file, const SceneParts& parts) {
  write_file(dir / file, scene_text(parts));
  return dir / file;
}

const BadInput kBadInputs[] = {
    {"MissingFile", [](const fs::path& dir) { return dir / "absent.gltf"; }, {"not found"}},
    {"MalformedJson",
     [](const fs::path& dir) {
       std::string text = scene_text({});
       text.resize(text.size() / 2);  // cut off in the middle
       write_file(dir / "malformed.gltf", text);
       return dir / "malformed.gltf";
     },
     {"cannot read glTF"}},
    {"MissingBufferFile",
     [](const fs::path& dir) {
       SceneParts p;
       p.buffer_uri = "quad.bin";  // not written
       return write_scene(dir, "missing_buffer.gltf", p);
     },
     {"quad.bin"}},
    {"UnknownMaterialType",
     [](const fs::path& dir) {
       SceneParts p;
       p.floor = R"({"type": "velvet", "reflectance": 0.5})";
       return write_scene(dir, "unknown_type.gltf", p);
     },
     {"material 'floor'", "STOKES_material.type", "velvet"}},
    {"MissingRequiredParameter",
     [](const fs::path& dir) {
       SceneParts p;
       p.floor = R"({"type": "diffuse"})";
       return write_scene(dir, "missing_parameter.gltf", p);
     },
     {"material 'floor'", "reflectance", "missing"}},
    {"NegativeSpectrumValue",
     [](const fs::path& dir) {
       SceneParts p;
       p.light = R"({"type": "emitter", "spectrum": {"wavelengths": [400, 500, 600], "values": [1, -0.5, 1]}})";
       return write_scene(dir, "negative_value.gltf", p);
     },
     {"material 'light'", "spectrum", "negative"}},
    {"NonIncreasingWavelengths",
     [](const fs::path& dir) {
       SceneParts p;
       p.light = R"({"type": "emitter", "spectrum": {"wavelengths": [400, 600, 500], "values": [1, 1, 1]}})";
       return write_scene(dir, "non_increasing.gltf", p);
     },
     {"material 'light'", "spectrum.wavelengths", "increasing"}},
    {"UnknownSpectrumName",
     [](const fs::path& dir) {
       SceneParts p;
       p.light = R"({"type": "emitter", "spectrum": "D99", "radiance": 1})";
       return write_scene(dir, "unknown_spectrum.gltf", p);
     },
     {"material 'light'", "spectrum", "D99"}},
    {"UnknownRequiredExtension",
     [](const fs::path& dir) {
       SceneParts p;
       p.root_extra = R"(  "extensionsRequired": ["EXT_imaginary_feature"],)";
       return write_scene(dir, "unknown_extension.gltf", p);
     },
     {"EXT_imaginary_feature", "not supported"}},
};

class BadInputFile : public ::testing::TestWithParam<BadInput> {};

// One message: exactly one "stokes: error:" line, nothing on stderr but it and warnings,
// naming the file and everything in `mentions`.
void expect_input_error(const Result& r, const std::string& what, const fs::path& scene,
                        const std::vector<std::string>& mentions) {
  EXPECT_EQ(r.status, 1) << what << "\n" << r.all();
  std::vector<std::string> errors;
  for (const auto& l : lines_of(r.err)) {
    if (l.rfind("stokes: error: ", 0) == 0)
      errors.push_back(l);
    else
      EXPECT_EQ(l.rfind("stokes: warning: ", 0), 0u) << what << ": stray line on stderr: " << l << "\n" << r.all();
  }
  ASSERT_EQ(errors.size(), 1u) << what << ": expected exactly one error line\n" << r.all();
  const std::string& e = errors[0];
  EXPECT_TRUE(contains(e, scene.filename().string())) << what << ": the message does not name the file\n" << r.all();
  for (const auto& m : mentions) EXPECT_TRUE(contains(e, m)) << what << ": the message lacks '" << m << "'\n" << r.all();
  EXPECT_EQ(r.out, "") << what << "\n" << r.all();
}

TEST_P(BadInputFile, InfoExitsWith1AndOneMessageNamingTheFile) {
  TempDir dir(GetParam().name);
  const fs::path scene = GetParam().make(dir.path());
  expect_input_error(stokes_run("info " + quote(scene)), "stokes info " + scene.filename().string(), scene,
                     GetParam().mentions);
}

TEST_P(BadInputFile, RenderExitsWith1AndLeavesNoOutput) {
  TempDir dir(GetParam().name);
  const fs::path scene = GetParam().make(dir.path());
  const fs::path out = dir / "out";
  fs::create_directories(out);
  expect_input_error(
      stokes_run("render " + quote(scene) + " -o " + quote(out / "OUT.exr") + " --res 8x8 --spp 1 --quiet"),
      "stokes render " + scene.filename().string(), scene, GetParam().mentions);
  EXPECT_EQ(join(dir_entries(out)), "(nothing)") << "a failed render left files in the output directory";
}

INSTANTIATE_TEST_SUITE_P(Cli, BadInputFile, ::testing::ValuesIn(kBadInputs),
                         [](const ::testing::TestParamInfo<BadInput>& i) { return std::string(i.param.name); });

// ---- output files of failed renders ---------------------------------------------------------

std::string tiny_render_args(const fs::path& scene, const fs::path& exr) {
  return "render " + quote(scene) + " -o " + quote(exr) + " --res 8x8 --spp 1 --quiet";
}

TEST(RenderOutput, ExrPathIsADirectory_Exit1NoPngNoTemporary) {
  TempDir dir("exr-is-dir");
  fs::create_directories(dir / "OUT.exr");
  const Result r = stokes_run(tiny_render_args(kCliData / "lit.gltf", dir / "OUT.exr"));
  EXPECT_EQ(r.status, 1) << r.all();
  EXPECT_TRUE(contains(r.err, "stokes: error: cannot write " + (dir / "OUT.exr").string())) << r.all();
  EXPECT_EQ(join(dir_entries(dir.path())), "OUT.exr") << "expected only the directory OUT.exr; " << r.all();
  EXPECT_TRUE(fs::is_empty(dir / "OUT.exr"));
}

TEST(RenderOutput, PngPathIsADirectory_Exit1NoExrNoTemporary) {
  TempDir dir("png-is-dir");
  fs::create_directories(dir / "OUT.png");
  const Result r = stokes_run(tiny_render_args(kCliData / "lit.gltf", dir / "OUT.exr"));
  EXPECT_EQ(r.status, 1) << r.all();
  EXPECT_TRUE(contains(r.err, "stokes: error: cannot write " + (dir / "OUT.png").string())) << r.all();
  EXPECT_EQ(join(dir_entries(dir.path())), "OUT.png")
      << "CLI BUG: the render failed (exit 1, the PNG preview could not be written) but it left OUT.exr "
         "behind: a failed render must leave no output file (write both to temporaries, then rename both, "
         "or remove the EXR when the PNG fails). "
      << r.all();
}

TEST(RenderOutput, MissingOutputDirectoryIsNamed) {
  TempDir dir("no-out-dir");
  const Result r = stokes_run(tiny_render_args(kCliData / "lit.gltf", dir / "absent" / "OUT.exr"));
  EXPECT_EQ(r.status, 1) << r.all();
  EXPECT_TRUE(contains(r.err, "stokes: error: cannot write " + (dir / "absent" / "OUT.exr").string())) << r.all();
  EXPECT_TRUE(contains(r.err, "does not exist")) << r.all();
  EXPECT_EQ(join(dir_entries(dir.path())), "(nothing)") << r.all();
}

// ---- usage errors of `stokes render`: exit status 2 -----------------------------------------

struct BadOption {
  const char* name;
  std::vector<std::string> args;  // replace the defaults of the same option
  std::string mention;
};

const BadOption kBadOptions[] = {
    {"SppZero", {"--spp", "0"}, "--spp"},
    {"SppNegative", {"--spp", "-3"}, "--spp"},
    {"ResNegative", {"--res", "-5x3"}, "--res"},
    {"ResZeroWidth", {"--res", "0x10"}, "--res"},
    {"ResNotANumber", {"--res", "abc"}, "--res"},
    {"WavelengthsFive", {"--wavelengths", "5"}, "--wavelengths"},
    {"BandsDecreasing", {"--bands", "500:400:10"}, "--bands"},
    {"OutputNotExr", {"-o", "@OUT@/out.png"}, ".exr"},
};

class BadRenderOption : public ::testing::TestWithParam<BadOption> {};

TEST_P(BadRenderOption, ExitsWith2NamingTheOptionAndWritesNothing) {
  const BadOption& c = GetParam();
  TempDir dir(c.name);
  std::map<std::string, std::string> opts = {
      {"-o", (dir / "OUT.exr").string()}, {"--res", "8x8"}, {"--spp", "1"}};
  for (size_t i = 0; i + 1 < c.args.size(); i += 2) {
    std::string v = c.args[i + 1];
    if (size_t at = v.find("@OUT@"); at != std::string::npos) v.replace(at, 5, dir.path().string());
    opts[c.args[i]] = v;
  }
  std::string args = "render " + quote(kCliData / "lit.gltf") + " --quiet";
  std::string shown = "stokes render lit.gltf";
  for (const auto& [k, v] : opts) {
    args += " " + k + " " + quote(v);
    shown += " " + k + " " + v;
  }
  const Result r = stokes_run(args);
  EXPECT_EQ(r.status, 2) << shown << "\n" << r.all();
  EXPECT_TRUE(contains(r.err, "stokes: error:")) << shown << "\n" << r.all();
  EXPECT_TRUE(contains(r.err, c.mention)) << shown << ": the message does not name '" << c.mention << "'\n"
                                          << r.all();
  EXPECT_EQ(r.out, "") << shown << "\n" << r.all();
  EXPECT_EQ(join(dir_entries(dir.path())), "(nothing)") << shown << "\n" << r.all();
}

INSTANTIATE_TEST_SUITE_P(Cli, BadRenderOption, ::testing::ValuesIn(kBadOptions),
                         [](const ::testing::TestParamInfo<BadOption>& i) { return std::string(i.param.name); });

TEST(RenderDevice, UnknownDeviceIsAUsageErrorListingTheDevices) {
  TempDir dir("no-such-device");
  const Result r = stokes_run(tiny_render_args(kCliData / "lit.gltf", dir / "OUT.exr") + " --device no-such-device");
  EXPECT_EQ(r.status, 2) << r.all();
  EXPECT_TRUE(contains(r.err, "stokes: error:")) << r.all();
  EXPECT_TRUE(contains(r.err, "no-such-device")) << r.all();
  for (const DeviceInfo& d : list_devices())
    EXPECT_TRUE(contains(r.err, d.name)) << "the device list lacks '" << d.name << "'\n" << r.all();
  EXPECT_EQ(join(dir_entries(dir.path())), "(nothing)") << r.all();
}

// ---- successful renders ---------------------------------------------------------------------

TEST(RenderNoLights, WarnsAndWritesABlackImage) {
  TempDir dir("no-lights");
  const fs::path exr = dir / "OUT.exr";
  const Result r = stokes_run("render " + quote(kCliData / "no_lights.gltf") + " -o " + quote(exr) +
                              " --res 16x12 --spp 2 --quiet");
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_TRUE(contains(r.err, "stokes: warning:")) << r.all();
  EXPECT_TRUE(contains(r.err, "no lights")) << r.all();
  EXPECT_TRUE(contains(r.err, "no_lights.gltf")) << "the warning should name the scene\n" << r.all();
  ASSERT_TRUE(fs::is_regular_file(exr)) << r.all();
  EXPECT_TRUE(fs::is_regular_file(dir / "OUT.png")) << r.all();
  const Exr e = read_exr(exr);
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_EQ(e.width, 16);
  EXPECT_EQ(e.height, 12);
  ASSERT_FALSE(e.s0().empty()) << "no S0.* channels";
  for (const std::string& name : e.s0()) {
    const std::vector<float>& v = e.channels.at(name);
    const size_t nonzero = size_t(std::count_if(v.begin(), v.end(), [](float x) { return x != 0.0f; }));
    EXPECT_EQ(nonzero, 0u) << name << ": " << nonzero << " of " << v.size() << " pixels are not 0";
  }
}

// One render of docs/examples/emitter.gltf shared by the tests of this suite.
class TinyRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("tiny");
    result_ = new Result(stokes_run("render " + quote(kExamples / "emitter.gltf") + " -o " +
                                    quote(*dir_ / "OUT.exr") + " --res 32x24 --spp 2 --quiet"));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
  }
  void SetUp() override { ASSERT_EQ(result_->status, 0) << result_->all(); }
  static fs::path exr() { return *dir_ / "OUT.exr"; }
  static fs::path png() { return *dir_ / "OUT.png"; }
  static TempDir* dir_;
  static Result* result_;
};
TempDir* TinyRender::dir_ = nullptr;
Result* TinyRender::result_ = nullptr;

TEST_F(TinyRender, PrintsAOneLineSummaryOnStdout) {
  const auto lines = lines_of(result_->out);
  ASSERT_EQ(lines.size(), 1u) << result_->all();
  const std::string& l = lines[0];
  for (const char* s : {"emitter.gltf", "32x24", "2 spp", "Msamples/s", "Mrays/s", "OUT.exr", "OUT.png"})
    EXPECT_TRUE(contains(l, s)) << "no '" << s << "' in the summary: " << l;
  EXPECT_TRUE(std::regex_search(l, std::regex(R"([0-9]+\.[0-9]+ Msamples/s)"))) << l;
  EXPECT_TRUE(std::regex_search(l, std::regex(R"([0-9]+\.[0-9]+ Mrays/s)"))) << l;
  EXPECT_FALSE(contains(result_->err, "error")) << result_->all();
}

TEST_F(TinyRender, WritesExrAndPngAndNothingElse) {
  EXPECT_EQ(join(dir_entries(dir_->path())), "OUT.exr, OUT.png");
}

TEST_F(TinyRender, PngPreviewHasTheImageSize) {
  int w = 0, h = 0;
  ASSERT_TRUE(png_size(png(), &w, &h)) << png() << " is not a PNG";
  EXPECT_EQ(w, 32);
  EXPECT_EQ(h, 24);
}

TEST_F(TinyRender, ExrReadsBackWithSpectralAndRgbChannels) {
  const Exr e = read_exr(exr());
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_EQ(e.width, 32);
  EXPECT_EQ(e.height, 24);
  EXPECT_EQ(e.spp, 2);
  EXPECT_EQ(e.complete, "true");
  for (const char* c : {"R", "G", "B"}) EXPECT_EQ(e.channels.count(c), 1u) << "no channel " << c;
  EXPECT_GE(e.s0().size(), 4u);
  double sum = 0;
  for (const auto& name : e.s0())
    for (float v : e.channels.at(name)) {
      EXPECT_TRUE(std::isfinite(v) && v >= 0.0f) << name << " holds " << v;
      sum += v;
    }
  EXPECT_GT(sum, 0.0) << "the lit scene came out black";
}

TEST_F(TinyRender, ExrheaderListsTheSpectralLayout) {
  if (!on_path("exrheader")) GTEST_SKIP() << "exrheader (Debian package openexr) is not on PATH";
  test::CommandResult h = test::run_command("exrheader " + quote(exr()));
  ASSERT_EQ(h.status, 0) << h.output;
  const std::string& t = h.output;
  std::smatch m;
  EXPECT_TRUE(std::regex_search(t, m, std::regex(R"(S0\.[0-9]+,[0-9]{6}nm)")))
      << "no S0.<nm>,<6 decimals>nm channel in\n" << t;
  EXPECT_FALSE(std::regex_search(t, std::regex(R"(S0\.[0-9]+\.[0-9]+nm)"))) << "a decimal point in a channel name\n" << t;
  for (const char* c : {"\n    R,", "\n    G,", "\n    B,"}) EXPECT_TRUE(contains(t, c)) << "no channel" << c << " in\n" << t;
  EXPECT_TRUE(std::regex_search(t, std::regex(R"(spectralLayoutVersion \(type string\): "[^"]+")"))) << t;
  EXPECT_TRUE(std::regex_search(t, std::regex(R"(emissiveUnits \(type string\): "[^"]+")"))) << t;
  EXPECT_TRUE(contains(t, "stokes:samplesPerPixel (type int): 2\n")) << t;
  EXPECT_TRUE(contains(t, "stokes:complete (type string): \"true\"")) << t;
}

TEST(RenderBands, BandsAndWavelengthsOptionsReachTheFile) {
  TempDir dir("bands");
  const fs::path exr = dir / "OUT.exr";
  const Result r = stokes_run("render " + quote(kCliData / "lit.gltf") + " -o " + quote(exr) +
                              " --res 8x8 --spp 1 --quiet --wavelengths 4 --bands 400:700:100");
  ASSERT_EQ(r.status, 0) << r.all();
  const Exr e = read_exr(exr);
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_EQ(join(e.s0()), "S0.450,000000nm, S0.550,000000nm, S0.650,000000nm");
}

// ---- Ctrl-C ---------------------------------------------------------------------------------

// A child process `stokes ARGS`, stdout into a file. Its stderr goes to a pseudo-terminal
// when `err_file` is empty (so the progress bar, drawn after every pass but only on a
// terminal, tells when the first pass is done and the SIGINT handler is in place), else
// into `err_file`.
struct Child {
  pid_t pid = -1;
  int master = -1;  // pty master: the child's stderr
  std::string err;  // what came through it
};

bool spawn(const std::vector<std::string>& args, const fs::path& out_file, const fs::path& err_file, Child* c) {
  std::string slave;
  if (err_file.empty()) {
    c->master = posix_openpt(O_RDWR | O_NOCTTY);
    if (c->master < 0) return false;
    const char* name = nullptr;
    if (grantpt(c->master) != 0 || unlockpt(c->master) != 0 || !(name = ptsname(c->master))) {
      ::close(c->master);
      c->master = -1;
      return false;
    }
    slave = name;
  }
  std::vector<std::string> argv_s = {test::stokes_cli()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  c->pid = fork();
  if (c->pid < 0) return false;
  if (c->pid == 0) {
    // Default SIGINT (a shell running the tests in the background ignores it), nothing blocked.
    std::signal(SIGINT, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    const int e = err_file.empty() ? ::open(slave.c_str(), O_RDWR | O_NOCTTY)
                                   : ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int o = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int n = ::open("/dev/null", O_RDONLY);
    if (e < 0 || o < 0 || n < 0) _exit(127);
    dup2(n, 0);
    dup2(o, 1);
    dup2(e, 2);
    if (c->master >= 0) ::close(c->master);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return true;
}

// Reads the pty until `until` holds, the child closes it, or the deadline passes.
template <typename Pred>
bool drain(Child* c, std::chrono::steady_clock::time_point deadline, Pred until) {
  while (!until(c->err)) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{c->master, POLLIN, 0};
    const int k = poll(&p, 1, int(std::min<long long>(left.count(), 200)));
    if (k < 0 && errno != EINTR) return false;
    if (k <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(c->master, buf, sizeof buf);
    if (n > 0)
      c->err.append(buf, size_t(n));
    else if (n == 0 || errno != EINTR)
      return until(c->err);  // EIO: the child, the last holder of the terminal, is gone
  }
  return true;
}

// waitpid with a time limit; SIGKILLs the child and returns false when it runs out.
bool wait_for_exit(pid_t pid, std::chrono::seconds limit, int* status) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    const pid_t w = waitpid(pid, status, WNOHANG);
    if (w == pid) return true;
    if (w < 0 && errno != EINTR) return false;
    std::this_thread::sleep_for(50ms);
  }
  ::kill(pid, SIGKILL);
  waitpid(pid, status, 0);
  return false;
}

TEST(RenderInterrupt, CtrlCWritesThePartialImageAndExits130) {
  TempDir dir("interrupt");
  const fs::path exr = dir / "OUT.exr", out_file = dir / "stdout.txt", err_file = dir / "stderr.txt";
  const long requested = 1000000;
  const std::vector<std::string> args = {"render", (kCliData / "lit.gltf").string(), "-o", exr.string(),
                                         "--res", "16x16", "--spp", std::to_string(requested)};
  int st = 0;
  std::string err, how;
  Child c;
  // STOKES_CLI_TEST_NO_PTY=1 forces the fallback below (to test it).
  if (!std::getenv("STOKES_CLI_TEST_NO_PTY") && spawn(args, out_file, "", &c)) {
    how = "pty: SIGINT after the first progress bar";
    // Kernel building can take a while on a cold cache: allow a minute.
    const bool rendering =
        drain(&c, std::chrono::steady_clock::now() + 60s, [](const std::string& s) { return contains(s, "Msamples/s"); });
    if (rendering) std::this_thread::sleep_for(200ms);  // a few more passes
    ::kill(c.pid, SIGINT);
    drain(&c, std::chrono::steady_clock::now() + 60s, [](const std::string&) { return false; });
    const bool exited = wait_for_exit(c.pid, 10s, &st);
    ::close(c.master);
    err = c.err;
    ASSERT_TRUE(rendering) << "no progress bar within 60 s of starting stokes\n" << err;
    ASSERT_TRUE(exited) << "stokes did not exit within 70 s of SIGINT\n" << err;
  } else {
    // No pseudo-terminal: with --quiet nothing shows the first pass, so send SIGINT after a
    // delay; if that came before the handler was installed (still building kernels: killed
    // by SIGINT), start again and wait longer.
    bool got_past_startup = false;
    for (int delay_s : {3, 6, 12, 24}) {
      how = "no pty: SIGINT " + std::to_string(delay_s) + " s after the start";
      Child q;
      ASSERT_TRUE(spawn([&] { auto a = args; a.push_back("--quiet"); return a; }(), out_file, err_file, &q))
          << std::strerror(errno);
      std::this_thread::sleep_for(std::chrono::seconds(delay_s));
      ::kill(q.pid, SIGINT);
      ASSERT_TRUE(wait_for_exit(q.pid, 60s, &st)) << "stokes did not exit within 60 s of SIGINT";
      err = read_file(err_file);
      if (!(WIFSIGNALED(st) && WTERMSIG(st) == SIGINT)) {
        got_past_startup = true;
        break;
      }
    }
    ASSERT_TRUE(got_past_startup) << "SIGINT killed stokes every time (never got past kernel building?)";
    std::error_code ec;
    fs::remove(err_file, ec);
  }
  const std::string out = read_file(out_file);
  const std::string all = how + "\n--- stdout:\n" + out + "--- stderr:\n" + err;
  ASSERT_TRUE(WIFEXITED(st)) << "stokes was killed by signal " << (WIFSIGNALED(st) ? WTERMSIG(st) : 0) << "\n" << all;
  EXPECT_EQ(WEXITSTATUS(st), 130) << all;
  EXPECT_TRUE(contains(err, "interrupted")) << all;
  EXPECT_TRUE(contains(err, "of " + std::to_string(requested) + " samples per pixel")) << all;
  EXPECT_TRUE(contains(out, "Msamples/s")) << "no summary line\n" << all;
  ASSERT_TRUE(fs::is_regular_file(exr)) << all;
  EXPECT_TRUE(fs::is_regular_file(dir / "OUT.png")) << all;
  const Exr e = read_exr(exr);
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_GE(e.spp, 1) << all;
  EXPECT_LT(e.spp, requested) << all;
  EXPECT_EQ(e.complete, "false") << all;
  EXPECT_EQ(join(dir_entries(dir.path())), "OUT.exr, OUT.png, stdout.txt") << "temporaries left behind";
}

// ---- determinism ----------------------------------------------------------------------------

TEST(RenderSeed, SameSeedGivesIdenticalPixelsAndAnotherSeedDifferentOnes) {
  TempDir dir("seed");
  auto render = [&](const std::string& name, int seed) {
    const fs::path exr = dir / name;
    const Result r = stokes_run("render " + quote(kCliData / "lit.gltf") + " -o " + quote(exr) +
                                " --res 16x16 --spp 2 --quiet --seed " + std::to_string(seed));
    EXPECT_EQ(r.status, 0) << r.all();
    return read_exr(exr);
  };
  const Exr a = render("a.exr", 7), b = render("b.exr", 7), c = render("c.exr", 8);
  ASSERT_TRUE(a.ok && b.ok && c.ok) << a.error << b.error << c.error;
  ASSERT_FALSE(a.s0().empty());
  ASSERT_EQ(a.s0(), b.s0());
  ASSERT_EQ(a.s0(), c.s0());
  bool any_difference = false;
  for (const std::string& name : a.s0()) {
    EXPECT_TRUE(same_bits(a.channels.at(name), b.channels.at(name))) << name << " differs between two --seed 7 renders";
    any_difference |= !same_bits(a.channels.at(name), c.channels.at(name));
  }
  for (const char* ch : {"R", "G", "B"})
    EXPECT_TRUE(same_bits(a.channels.at(ch), b.channels.at(ch))) << ch << " differs between two --seed 7 renders";
  EXPECT_TRUE(any_difference) << "--seed 7 and --seed 8 gave bit-identical S0 channels";
}

TEST(RenderPolarisation, StokesPolvisAndFiltersFromTheCommandLine) {
  TempDir dir("stokes-polvis");
  const fs::path scene = fs::path(STOKES_SOURCE_DIR) / "docs" / "examples" / "polarizer.gltf";
  const fs::path exr = dir / "pol.exr";
  Result r = stokes_run("render " + quote(scene) + " -o " + quote(exr) +
                        " --res 24x16 --spp 1 --quiet --polvis --filter polarizer:90 --filter nd:0.5");
  ASSERT_EQ(r.status, 0) << r.all();
  for (const char* f : {"pol.exr", "pol.png", "pol.dop.png", "pol.aolp.png", "pol.circular.png"})
    EXPECT_TRUE(fs::exists(dir / f)) << f << " missing; directory: " << join(dir_entries(dir.path()));
  const Exr e = read_exr(exr);
  ASSERT_TRUE(e.ok) << e.error;
  for (const char* ch : {"S1.385,000000nm", "S2.555,000000nm", "S3.775,000000nm", "S1.R", "S3.B"})
    EXPECT_TRUE(e.channels.count(ch)) << ch << " missing";
  if (on_path("exrheader")) {
    const Result h = [&] {
      Result x;
      FILE* p = popen(("exrheader " + quote(exr)).c_str(), "r");
      char buf[4096];
      size_t n;
      while (p && (n = fread(buf, 1, sizeof buf, p)) > 0) x.out.append(buf, n);
      x.status = p ? pclose(p) : -1;
      return x;
    }();
    EXPECT_TRUE(contains(h.out, "polarisationHandedness")) << h.out;
    EXPECT_TRUE(contains(h.out, "\"left\"")) << h.out;
  }
  // a bad filter spec is a usage error naming it, before anything is loaded
  Result bad = stokes_run("render " + quote(scene) + " -o " + quote(dir / "bad.exr") + " --filter polarised:90");
  EXPECT_EQ(bad.status, 2) << bad.all();
  EXPECT_TRUE(contains(bad.err, "polarised:90")) << bad.all();
  EXPECT_FALSE(fs::exists(dir / "bad.exr"));
  Result off = stokes_run("render " + quote(scene) + " -o " + quote(dir / "off.exr") +
                          " --res 8x8 --spp 1 --quiet --polarization sideways");
  EXPECT_EQ(off.status, 2) << off.all();
}

TEST(RenderFluorescence, OnOffAndBadMatricesFromTheCommandLine) {
  TempDir dir("stokes-fluo");
  const fs::path scene = kExamples / "fluorescent.gltf";
  Result on = stokes_run("render " + quote(scene) + " -o " + quote(dir / "on.exr") + " --res 16x12 --spp 2 --quiet");
  ASSERT_EQ(on.status, 0) << on.all();
  // the measured matrices' cleaning is reported, naming the data file
  EXPECT_TRUE(contains(on.err, "HERPICER_donaldson.csv")) << on.all();
  EXPECT_TRUE(contains(on.err, "shorter wavelength")) << on.all();
  Result off = stokes_run("render " + quote(scene) + " -o " + quote(dir / "off.exr") +
                          " --res 16x12 --spp 2 --quiet --fluorescence off");
  ASSERT_EQ(off.status, 0) << off.all();
  const Exr a = read_exr(dir / "on.exr"), b = read_exr(dir / "off.exr");
  ASSERT_TRUE(a.ok && b.ok) << a.error << b.error;
  // re-emission adds light at long wavelengths: the 600 nm band is brighter with it
  double sa = 0.0, sb = 0.0;
  for (float v : a.channels.at("S0.605,000000nm")) sa += v;
  for (float v : b.channels.at("S0.605,000000nm")) sb += v;
  EXPECT_GT(sa, 1.2 * sb);
  Result bad = stokes_run("render " + quote(scene) + " -o " + quote(dir / "bad.exr") + " --fluorescence maybe");
  EXPECT_EQ(bad.status, 2) << bad.all();
  EXPECT_TRUE(contains(bad.err, "--fluorescence")) << bad.all();

  // a matrix that creates energy: exit 1, naming the scene, the material, the data file,
  // the excitation wavelength and the value
  write_file(dir / "hot.csv",
             "em_nm\\ex_nm,400,410,420\n400,0.5,0,0\n410,0.4,0.5,0\n420,0.4,0.3,0.5\n");
  const std::string doc = R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "scene": 0,
    "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
    "materials": [{"name": "hot", "extensions": {"STOKES_material": {"type": "fluorescent", "donaldson": "hot.csv"}}}],
    "extensionsUsed": ["STOKES_material"],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]})";
  write_file(dir / "hot.gltf", doc);
  Result hot = stokes_run("render " + quote(dir / "hot.gltf") + " -o " + quote(dir / "hot.exr") + " --quiet");
  EXPECT_EQ(hot.status, 1) << hot.all();
  for (const char* what : {"hot.gltf", "'hot'", "hot.csv", "400 nm", "1.3"})
    EXPECT_TRUE(contains(hot.err, what)) << what << " not in: " << hot.err;
  EXPECT_FALSE(fs::exists(dir / "hot.exr"));
}

}  // namespace
}  // namespace stokes

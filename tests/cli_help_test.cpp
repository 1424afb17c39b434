// The command line explains itself: every subcommand's --help, the defaults it shows are
// the ones a render uses, the spellings it accepts, --half, --exposure auto and its hints,
// and the warnings about the shipped data (one line per material unless --verbose).
#include <gtest/gtest.h>
#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfStringAttribute.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_command.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
using test::run_command;
using test::stokes_cli;

const fs::path kLit = fs::path(STOKES_TEST_DATA_DIR) / "cli" / "lit.gltf";
const fs::path kPolarizer = fs::path(STOKES_SOURCE_DIR) / "docs" / "examples" / "polarizer.gltf";

std::string quote(const fs::path& p) {
  std::string q = "'";
  for (char c : p.string()) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> n{0};
    path_ = fs::temp_directory_path() / ("stokes-cli-help-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

test::CommandResult stokes(const std::string& args) { return run_command(quote(stokes_cli()) + " " + args); }

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// The "(default: ...)" of option `name` in a help text (the option's entry runs to the
// next line that starts with "  -").
std::string shown_default(const std::string& help, const std::string& name) {
  const size_t at = help.find("\n  " + name + " ");
  if (at == std::string::npos) return "<option not listed>";
  size_t end = help.find("\n  -", at + 1);
  if (end == std::string::npos) end = help.size();
  std::string entry = help.substr(at, end - at);
  std::string flat;  // the wrapped lines joined
  std::istringstream words(entry);
  for (std::string w; words >> w;) flat += (flat.empty() ? "" : " ") + w;
  const size_t d = flat.find("default: ");
  if (d == std::string::npos) return "<no default shown>";
  const size_t close = flat.find(')', d);
  return flat.substr(d + 9, close - d - 9);
}

struct ExrHeader {
  bool ok = false;
  int width = 0, height = 0;
  std::map<std::string, std::string> strings;
  std::map<std::string, int> ints;
  std::map<std::string, Imf::PixelType> channels;
};

ExrHeader read_header(const fs::path& path) {
  ExrHeader e;
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& h = file.header();
    e.width = h.dataWindow().max.x - h.dataWindow().min.x + 1;
    e.height = h.dataWindow().max.y - h.dataWindow().min.y + 1;
    for (auto it = h.begin(); it != h.end(); ++it) {
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) e.strings[it.name()] = s->value();
      if (const auto* i = dynamic_cast<const Imf::IntAttribute*>(&it.attribute())) e.ints[it.name()] = i->value();
    }
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) e.channels[it.name()] = it.channel().type;
    e.ok = true;
  } catch (const std::exception&) {
  }
  return e;
}

// Every channel of an EXR as floats.
std::map<std::string, std::vector<float>> read_pixels(const fs::path& path) {
  std::map<std::string, std::vector<float>> out;
  Imf::InputFile file(path.c_str());
  const Imath::Box2i dw = file.header().dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  Imf::FrameBuffer fb;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
    std::vector<float>& v = out[it.name()];
    v.resize(size_t(w) * h);
    fb.insert(it.name(), Imf::Slice(Imf::FLOAT, (char*)v.data(), sizeof(float), sizeof(float) * w));
  }
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return out;
}

TEST(CliHelp, EveryCommandAcceptsHelp) {
  for (const char* cmd : {"render", "info", "devices", "fresnel", "reradiation"}) {
    const test::CommandResult r = stokes(std::string(cmd) + " --help");
    EXPECT_EQ(r.status, 0) << cmd << ":\n" << r.output;
    EXPECT_EQ(r.output.rfind(std::string("usage: stokes ") + cmd, 0), 0u) << cmd << ":\n" << r.output;
    EXPECT_TRUE(contains(r.output, "--help")) << cmd;
  }
  // the top level lists the commands and points at their --help, none's options under another's
  const test::CommandResult top = stokes("--help");
  EXPECT_EQ(top.status, 0);
  EXPECT_TRUE(contains(top.output, "stokes COMMAND --help")) << top.output;
  const size_t rerad = top.output.find("stokes reradiation");
  ASSERT_NE(rerad, std::string::npos);
  EXPECT_FALSE(contains(top.output.substr(rerad), "--ior")) << "fresnel's options under reradiation:\n" << top.output;
}

TEST(CliHelp, EveryOptionShowsItsDefaultAndMeaning) {
  const std::string help = stokes("render --help").output;
  for (const char* o : {"-o", "--spp", "--res", "--max-depth", "--seed", "--device", "--wavelengths", "--bands",
                        "--exposure", "--camera", "--polarization", "--fluorescence", "--filter", "--stokes", "--polvis",
                        "--half", "--max-triangles", "--samples-per-run", "--local-size", "--verbose", "--quiet"})
    EXPECT_EQ(shown_default(help, o).find('<'), std::string::npos) << o << ": " << shown_default(help, o) << "\n" << help;
  EXPECT_EQ(shown_default(help, "--spp"), "16");
  EXPECT_EQ(shown_default(help, "--res"), "512x512");
  EXPECT_EQ(shown_default(help, "--max-depth"), "8");
  EXPECT_EQ(shown_default(help, "--wavelengths"), "8");
  EXPECT_EQ(shown_default(help, "--bands"), "380:780:10");
  for (const char* words : {"auto", "99th percentile", "first GPU", "seed", "progress"})
    EXPECT_TRUE(contains(help, words)) << words;
  for (const char* cmd : {"info", "fresnel", "reradiation"}) {
    const std::string h = stokes(std::string(cmd) + " --help").output;
    EXPECT_TRUE(contains(h, "(default: ")) << cmd << ":\n" << h;
  }
}

TEST(CliHelp, TheDefaultsShownAreTheDefaultsUsed) {
  // a render with no option at all, in a fresh current directory: the output's name and
  // the EXR header against what --help says
  const std::string help = stokes("render --help").output;
  const TempDir dir;
  const test::CommandResult r =
      run_command("cd " + quote(dir.path()) + " && " + quote(stokes_cli()) + " render " + quote(kLit) + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(contains(shown_default(help, "-o"), "SCENE's name with .exr, in the current directory"));
  ASSERT_TRUE(fs::exists(dir / "lit.exr")) << r.output;
  EXPECT_TRUE(fs::exists(dir / "lit.png"));
  const ExrHeader h = read_header(dir / "lit.exr");
  ASSERT_TRUE(h.ok);
  EXPECT_EQ(std::to_string(h.ints.at("stokes:samplesPerPixel")), shown_default(help, "--spp"));
  EXPECT_EQ(std::to_string(h.width) + "x" + std::to_string(h.height), shown_default(help, "--res"));
  EXPECT_EQ(h.strings.at("stokes:maxDepth"), shown_default(help, "--max-depth"));
  EXPECT_EQ(h.strings.at("stokes:seed"), shown_default(help, "--seed"));
  EXPECT_EQ(h.strings.at("stokes:wavelengths"), shown_default(help, "--wavelengths"));
  EXPECT_EQ(h.strings.at("stokes:bands"), shown_default(help, "--bands"));
  EXPECT_EQ(h.strings.at("stokes:polarization").substr(0, 2), shown_default(help, "--polarization"));
  EXPECT_EQ(h.strings.at("stokes:fluorescence").substr(0, 2), shown_default(help, "--fluorescence"));
  EXPECT_EQ(h.channels.count("S1.555,000000nm"), 0u) << "--stokes is off by default";
  EXPECT_EQ(h.channels.at("R"), Imf::FLOAT) << "--half is off by default";
  EXPECT_FALSE(fs::exists(dir / "lit.dop.png")) << "--polvis is off by default";
}

TEST(CliHelp, PolariserIsASpellingOfPolarizer) {
  const TempDir dir;
  const std::string common = "render " + quote(kPolarizer) + " --res 12x8 --spp 1 --quiet --stokes ";
  const test::CommandResult a = stokes(common + "-o " + quote(dir / "a.exr") + " --filter polariser:90");
  const test::CommandResult b = stokes(common + "-o " + quote(dir / "b.exr") + " --filter polarizer:90");
  ASSERT_EQ(a.status, 0) << a.output;
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_EQ(read_pixels(dir / "a.exr"), read_pixels(dir / "b.exr"));
  EXPECT_TRUE(contains(stokes("render --help").output, "polariser:ANGLE"));
}

TEST(CliHelp, HalfWritesHalfFloatChannels) {
  const TempDir dir;
  const std::string common = "render " + quote(kLit) + " --res 16x12 --spp 2 --quiet ";
  ASSERT_EQ(stokes(common + "-o " + quote(dir / "f.exr")).status, 0);
  const test::CommandResult r = stokes(common + "-o " + quote(dir / "h.exr") + " --half");
  ASSERT_EQ(r.status, 0) << r.output;
  const ExrHeader h = read_header(dir / "h.exr");
  ASSERT_TRUE(h.ok);
  ASSERT_FALSE(h.channels.empty());
  for (const auto& [name, type] : h.channels) EXPECT_EQ(type, Imf::HALF) << name;
  const auto f = read_pixels(dir / "f.exr"), hv = read_pixels(dir / "h.exr");
  ASSERT_EQ(f.size(), hv.size());
  for (const auto& [name, v] : f)
    for (size_t i = 0; i < v.size(); ++i)
      ASSERT_NEAR(hv.at(name)[i], v[i], 1e-3 * std::fabs(v[i]) + 1e-7) << name << " pixel " << i;
}

TEST(CliHelp, ExposureAutoBringsThe99thPercentileOfYToWhite) {
  const TempDir dir;
  const test::CommandResult r =
      stokes("render " + quote(kLit) + " --res 20x16 --spp 2 -o " + quote(dir / "a.exr") + " --exposure auto");
  ASSERT_EQ(r.status, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("--exposure auto: ([-+0-9.]+) EV"))) << r.output;
  const double ev = std::stod(m[1]);
  // Y of every pixel from the EXR's linear sRGB (Rec. 709 luminance), nearest-rank 99th percentile
  const auto px = read_pixels(dir / "a.exr");
  std::vector<double> y;
  for (size_t i = 0; i < px.at("R").size(); ++i)
    y.push_back(0.2126 * px.at("R")[i] + 0.7152 * px.at("G")[i] + 0.0722 * px.at("B")[i]);
  std::sort(y.begin(), y.end());
  const double y99 = y[size_t(std::ceil(0.99 * y.size())) - 1];
  ASSERT_GT(y99, 0.0);
  EXPECT_NEAR(ev, std::log2(1.0 / y99), 0.01);
  EXPECT_FALSE(contains(r.output, "hint:")) << r.output;
  // --exposure is a number or auto
  EXPECT_EQ(stokes("render " + quote(kLit) + " -o " + quote(dir / "b.exr") + " --exposure bright").status, 2);
}

TEST(CliHelp, ANearlyBlackPreviewGetsAHint) {
  const TempDir dir;
  const test::CommandResult dark =
      stokes("render " + quote(kLit) + " --res 16x12 --spp 1 --quiet -o " + quote(dir / "d.exr") + " --exposure -12");
  ASSERT_EQ(dark.status, 0) << dark.output;
  EXPECT_TRUE(contains(dark.output, "hint: the preview is nearly black")) << dark.output;
  EXPECT_TRUE(contains(dark.output, "--exposure auto would use")) << dark.output;
  const test::CommandResult fine =
      stokes("render " + quote(kLit) + " --res 16x12 --spp 1 --quiet -o " + quote(dir / "f.exr"));
  EXPECT_FALSE(contains(fine.output, "hint:")) << fine.output;
}

TEST(CliHelp, ShippedDataCleaningIsOneLinePerMaterialUnlessVerbose) {
  const fs::path scene = fs::path(STOKES_SOURCE_DIR) / "scenes" / "fig4_blacklight.gltf";
  auto count = [](const std::string& s, const std::string& what) {
    size_t n = 0;
    for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
  };
  const test::CommandResult quiet = stokes("info " + quote(scene));
  ASSERT_EQ(quiet.status, 0) << quiet.output;
  EXPECT_EQ(count(quiet.output, "cleaned as loaded"), 1u) << quiet.output;
  EXPECT_EQ(count(quiet.output, "largest magnitude removed"), 0u) << quiet.output;
  EXPECT_TRUE(contains(quiet.output, "material 'cerise_floor'")) << quiet.output;
  EXPECT_TRUE(contains(quiet.output, "--verbose")) << quiet.output;
  const test::CommandResult verbose = stokes("info " + quote(scene) + " --verbose");
  EXPECT_EQ(count(verbose.output, "largest magnitude removed"), 2u) << verbose.output;
  EXPECT_EQ(count(verbose.output, "material 'cerise_floor'"), 2u) << verbose.output;
  // stokes reradiation says the same, as a warning too
  const TempDir dir;
  const test::CommandResult rr = stokes("reradiation bfc450:HERPICER --spectra " + quote(dir / "s.csv"));
  ASSERT_EQ(rr.status, 0) << rr.output;
  EXPECT_TRUE(contains(rr.output, "warning:")) << rr.output;
  EXPECT_FALSE(contains(rr.output, "note:")) << rr.output;
  EXPECT_EQ(count(rr.output, "cleaned as loaded"), 1u) << rr.output;
}

TEST(CliHelp, PolvisWithACameraPolariserSaysWhyTheViewsAreUniform) {
  const TempDir dir;
  const std::string common = "render " + quote(kPolarizer) + " --res 12x8 --spp 1 --quiet --polvis ";
  const test::CommandResult with = stokes(common + "-o " + quote(dir / "p.exr") + " --filter polarizer:90");
  ASSERT_EQ(with.status, 0) << with.output;
  EXPECT_TRUE(contains(with.output, "note: the camera's filters include a polariser")) << with.output;
  EXPECT_TRUE(contains(with.output, "--filter none")) << with.output;
  const test::CommandResult without = stokes(common + "-o " + quote(dir / "n.exr") + " --filter none");
  ASSERT_EQ(without.status, 0) << without.output;
  EXPECT_FALSE(contains(without.output, "include a polariser")) << without.output;
}

}  // namespace
}  // namespace stokes

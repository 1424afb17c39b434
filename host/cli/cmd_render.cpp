// `stokes render SCENE -o OUT.exr [...]`: the spectral path tracer from the command line.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "common/version.h"
#include "cli/args.h"
#include "cli/camera_filters.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "common/error.h"
#include "film/film.h"
#include "film/polarisation_views.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"

namespace stokes::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_interrupted{false};

extern "C" void on_sigint(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

void parse_resolution(const std::string& s, int* w, int* h) {
  long a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%ld%c%ld%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X'))
    throw UsageError("--res wants WIDTHxHEIGHT (e.g. 640x480), got '" + s + "'");
  if (a <= 0 || b <= 0 || a > 32768 || b > 32768)
    throw UsageError("--res: width and height must lie in [1, 32768], got '" + s + "'");
  *w = (int)a;
  *h = (int)b;
}

// Fails before any rendering when an output file could certainly not be written.
void check_output_location(const fs::path& file) {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError("cannot write " + file.string() + ": directory '" + dir.string() + "' does not exist");
  if (fs::is_directory(file, ec))
    throw InputError("cannot write " + file.string() + ": a directory of that name exists");
}

}  // namespace

const char* kRenderUsage =
    "usage: stokes render SCENE [-o OUT.exr] [--spp N] [--res WxH] [--max-depth D] [--seed S]\n"
    "                    [--device D] [--wavelengths 4|8|16] [--bands START:END:STEP]\n"
    "                    [--exposure EV] [--camera NAME] [--polarization on|off]\n"
    "                    [--fluorescence on|off] [--max-triangles N]\n"
    "                    [--filter SPEC]... [--stokes] [--polvis] [--quiet]\n"
    "  --stokes            write S0..S3 for every band (and S1.R .. S3.B) to the EXR\n"
    "  --polvis            also write OUT.dop.png, OUT.aolp.png, OUT.circular.png (implies --stokes)\n"
    "  --polarization off  the non-polarising renderer (unpolarised Fresnel, polarisers as 50 % grey)\n"
    "  --fluorescence off  fluorescent materials reflect their elastic part only (the matrix diagonal)\n"
    "  --filter SPEC       camera filter, repeatable, replaces the scene camera's:\n"
    "                      polarizer:ANGLE, nd:T, retarder:DEG:ANGLE, rotator:DEG, none\n"
    "  --max-triangles N   refuse scenes with more than N triangles after instancing (default 50000000)\n";

int cmd_render(const std::vector<std::string>& argv) {
  Args args(argv,
            {"-o", "--spp", "--res", "--max-depth", "--seed", "--device", "--wavelengths", "--bands", "--exposure",
             "--camera", "--local-size", "--polarization", "--fluorescence", "--filter", "--max-triangles"},
            {"--quiet", "--help", "--stokes", "--polvis"}, {"--filter"});
  if (args.flag("--help")) {
    std::fputs(kRenderUsage, stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError(std::string("stokes render needs one scene file\n") + kRenderUsage);
  const fs::path scene_path = args.positional()[0];
  const fs::path out = args.string_or("-o", scene_path.stem().string() + ".exr");
  if (out.extension() != ".exr") throw UsageError("-o: the output must be an .exr file, got '" + out.string() + "'");
  check_output_location(out);
  check_output_location(preview_path_for(out));

  RenderSettings rs;
  const long spp = args.integer_or("--spp", 16, 1, 1 << 24);
  rs.width = rs.height = 512;
  if (auto r = args.value("--res")) parse_resolution(*r, &rs.width, &rs.height);
  rs.max_depth = (uint32_t)args.integer_or("--max-depth", 8, 0, 1024);
  rs.seed = (uint32_t)args.integer_or("--seed", 0, 0, 0xffffffffL);
  rs.wavelengths = (int)args.integer_or("--wavelengths", 8, 1, 64);
  if (rs.wavelengths != 4 && rs.wavelengths != 8 && rs.wavelengths != 16)
    throw UsageError("--wavelengths must be 4, 8 or 16");
  if (auto b = args.value("--bands")) rs.bands = BandLayout::parse(*b);
  rs.local_size = (size_t)args.integer_or("--local-size", 0, 0, 1024);
  const double exposure = args.number_or("--exposure", 0.0);
  const std::string pol = args.string_or("--polarization", "on");
  if (pol != "on" && pol != "off") throw UsageError("--polarization must be on or off, got '" + pol + "'");
  rs.polarisation = pol == "on";
  const std::string fluo = args.string_or("--fluorescence", "on");
  if (fluo != "on" && fluo != "off") throw UsageError("--fluorescence must be on or off, got '" + fluo + "'");
  rs.fluorescence = fluo == "on";
  const bool polvis = args.flag("--polvis");
  rs.stokes = args.flag("--stokes") || polvis;
  const std::vector<std::string> filter_specs = args.values("--filter");
  (void)parse_filter_specs(filter_specs);  // usage errors before any loading
  const bool quiet = args.flag("--quiet");

  const auto t_start = std::chrono::steady_clock::now();
  LoadOptions lo;
  lo.camera_name = args.string_or("--camera", "");
  lo.default_aspect = (float)rs.width / rs.height;
  lo.max_triangles = uint64_t(args.integer_or("--max-triangles", long(LoadOptions::kDefaultMaxTriangles), 1, 1000000000L));
  Scene scene = load_gltf(scene_path, lo);
  apply_filter_specs(filter_specs, scene.camera);
  for (const auto& w : scene.warnings) std::fprintf(stderr, "stokes: warning: %s\n", w.c_str());

  const DeviceInfo info = select_device(args.string_or("--device", ""));
  ComputeDevice device(info);
  Renderer renderer(device, scene, rs);
  if (renderer.bvh_stats().degenerate_dropped)
    std::fprintf(stderr, "stokes: note: %zu degenerate triangles dropped\n", renderer.bvh_stats().degenerate_dropped);
  for (const auto& w : renderer.warnings()) std::fprintf(stderr, "stokes: warning: %s\n", w.c_str());
  if (renderer.scene_buffers().tables.lights.empty())
    std::fprintf(stderr, "stokes: warning: %s has no lights: the image will be black\n", scene_path.c_str());

  g_interrupted = false;
  auto previous = std::signal(SIGINT, on_sigint);
  Progress progress((uint64_t)spp, (uint64_t)rs.width * rs.height, quiet);
  const auto t_render = std::chrono::steady_clock::now();
  for (long s = 0; s < spp && !g_interrupted; ++s) {
    renderer.render_pass();
    progress.update(renderer.samples_per_pixel());
  }
  progress.finish();
  std::signal(SIGINT, previous == SIG_ERR ? SIG_DFL : previous);
  const double render_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_render).count();

  ExrLayers layers;
  FilmImage film = renderer.film(&layers);
  film.samples_requested = (uint64_t)spp;
  film.metadata["stokes:scene"] = scene_path.filename().string();
  film.metadata["stokes:device"] = info.name;
  film.metadata["stokes:version"] = std::string(STOKES_VERSION " (") + git_commit() + ")";
  film.metadata["stokes:wavelengths"] = std::to_string(rs.wavelengths);
  film.metadata["stokes:maxDepth"] = std::to_string(rs.max_depth);
  film.metadata["stokes:seed"] = std::to_string(rs.seed);
  film.metadata["stokes:pixelFilter"] = "box";
  film.metadata["stokes:polarization"] = renderer.polarised() ? "on" : (rs.polarisation ? "on (nothing polarises)" : "off");
  film.metadata["stokes:fluorescence"] =
      renderer.fluorescent() ? "on" : (rs.fluorescence ? "on (nothing fluoresces)" : "off");
  // the EXR and its previews are one result: if a preview fails, the EXR goes too
  write_exr(out, film, layers);
  const fs::path png = preview_path_for(out);
  try {
    write_png_preview(png, film, exposure);
    if (polvis) write_polarisation_views(out, rs.width, rs.height, renderer.stokes_xyz());
  } catch (...) {
    std::error_code ec;
    fs::remove(out, ec);
    throw;
  }

  const RenderCounters& c = renderer.counters();
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (g_interrupted)
    std::fprintf(stderr, "stokes: interrupted after %u of %ld samples per pixel; wrote what was done\n",
                 renderer.samples_per_pixel(), spp);
  // rendering only: the kernels were built and compiled for their launches before the clock
  std::printf("%s: %dx%d, %u spp, %.2f s rendering (%.2f s total, %.2f s building kernels), %.2f Msamples/s, "
              "%.2f Mrays/s -> %s, %s\n",
              scene_path.filename().c_str(), rs.width, rs.height, renderer.samples_per_pixel(), render_s, total_s,
              renderer.build_ms() * 1e-3,
              render_s > 0 ? c.samples / render_s * 1e-6 : 0.0, render_s > 0 ? c.rays() / render_s * 1e-6 : 0.0,
              out.c_str(), png.c_str());
  return g_interrupted ? 130 : 0;
}

}  // namespace stokes::cli

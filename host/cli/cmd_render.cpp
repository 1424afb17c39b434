// `stokes render SCENE -o OUT.exr [...]`: the spectral path tracer from the command line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/version.h"
#include "cli/args.h"
#include "cli/camera_filters.h"
#include "cli/commands.h"
#include "cli/help.h"
#include "cli/interrupt.h"
#include "cli/outputs.h"
#include "cli/progress.h"
#include "cli/sensor_outputs.h"
#include "cli/warnings.h"
#include "common/error.h"
#include "film/exr_metadata.h"
#include "film/film.h"
#include "film/polarisation_views.h"
#include "render/multi_device.h"
#include "scene/camera_image.h"
#include "scene/gltf_loader.h"

namespace stokes::cli {
namespace {

namespace fs = std::filesystem;

// A first SIGINT stopped the render (or came while it was written): 128 + SIGINT, the
// status a shell gives a command ended by Ctrl-C.
constexpr int kExitInterrupted = 130;

// A hint when the preview came out nearly black: the 99th percentile of Y, after the
// exposure, below 5 % of white (8-bit sRGB 63 of 255); "" otherwise.
constexpr double kDarkPreview = 0.05;
std::string dark_preview_hint(double y_high, double exposure_ev, bool auto_exposure) {
  char text[400];
  if (!(y_high > 0)) {
    std::snprintf(text, sizeof text,
                  "the image is black: almost no light reached the camera (99 %% of the pixels have Y = 0); check "
                  "the scene's lights and camera, or --max-depth");
    return text;
  }
  if (auto_exposure || y_high * std::exp2(exposure_ev) >= kDarkPreview) return "";
  std::snprintf(text, sizeof text,
                "the preview is nearly black (99 %% of its pixels below 5 %% of white at %+g EV); --exposure auto "
                "would use %+.1f EV (the EXR is not affected)",
                exposure_ev, std::log2(1.0 / y_high));
  return text;
}

}  // namespace

// What `stokes render` does when an option is not given (the help shows these, the
// command uses them).
constexpr long kDefaultSpp = 16;

std::vector<OptionDoc> render_options() {
  const RenderSettings d;
  return {
      {"-o", "OUT.exr", "SCENE's name with .exr, in the current directory",
       "the spectral OpenEXR to write; the sRGB preview OUT.png goes beside it"},
      {"--spp", "N", std::to_string(kDefaultSpp), "samples per pixel"},
      {"--res", "WxH", std::to_string(d.width) + "x" + std::to_string(d.height),
       "image size in pixels; without it, a camera with an aspect ratio (glTF aspectRatio, or xmag / ymag) renders "
       "at that aspect with the longer side " + std::to_string(kDefaultImageLongSide) +
           " (the default shown is for a camera without one); a --res of another aspect keeps the camera's vertical "
           "field (yfov or ymag), the horizontal one follows the image, with a warning"},
      {"--max-depth", "D", std::to_string(d.max_depth),
       "scattering events along a path at most; 0 shows emitters seen directly only"},
      {"--seed", "S", std::to_string(d.seed),
       "seed of the random sequences: the same seed, settings and device give the same image bit for bit"},
      {"--device", "D", "the first GPU, else the first CPU",
       "OpenCL device: an index from `stokes devices` or part of a device name; a list (0,2) or all: several "
       "devices render one image, each taking the next sample when it is free"},
      {"--shard", "I/N", "the whole image",
       "only the I-th (from 0) of N disjoint sample ranges of the --spp samples; stokes merge combines the "
       "shards (docs/scaling.md)"},
      {"--wavelengths", "4|8|16", std::to_string(d.wavelengths), "wavelengths each path carries"},
      {"--bands", "START:END:STEP", d.bands.spec(),
       "the EXR's spectral bands in nm (channels S0.<band centre>nm)"},
      {"--exposure", "EV|auto", "0",
       "exposure of the PNG preview in stops (the linear sRGB image times 2^EV; the EXR is never scaled); "
       "auto: the exposure that brings the 99th percentile of the pixels' luminance Y to 1"},
      {"--camera", "NAME", "the scene's first camera, else one framing the scene", "the glTF camera to render from"},
      {"--polarization", "on|off", "on",
       "off: the non-polarising renderer (unpolarised Fresnel, polarisers as 50 % grey filters)"},
      {"--fluorescence", "on|off", "on",
       "off: fluorescent materials reflect their elastic part only (the matrix diagonal)"},
      {"--filter", "SPEC", "the scene camera's filters",
       "an optical element in front of the camera, replacing the scene camera's: polarizer:ANGLE (or "
       "polariser:ANGLE, degrees from the image's horizontal), nd:T, retarder:DEG:ANGLE, rotator:DEG, or none "
       "(no filter at all)",
       true},
      {"--stokes", "", "off", "write S0..S3 for every band (and S1.R .. S3.B) to the EXR"},
      {"--polvis", "[sheet]", "off",
       "also write OUT.dop.png, OUT.aolp.png and OUT.circular.png, each with its legend (implies --stokes); "
       "--polvis sheet writes the three and the preview side by side in OUT.polvis.png instead"},
      {"--sensor", "TYPE", "the scene camera's sensor, else none",
       "polcam-mono or polcam-rgb: a polarisation camera's mosaic (EXR channel 'mosaic' and OUT.mosaic.png, "
       "16-bit; with --polvis the four angle images), or none; replaces the type of the scene camera's "
       "STOKES_camera sensor (docs/polarisation-imaging.md)"},
      {"--clamp", "X|off", "off",
       "limit each wavelength's spectral radiance in a sample to X W/(m^2 sr nm) where it reaches the film "
       "(its polarisation kept): removes fireflies (dispersive glass, caustics) at the price of a bias (energy "
       "lost where samples are clamped); recorded in the EXR header (stokes:clamp)"},
      {"--aov", "normal,depth", "off",
       "also write the first hit's shading normal (channels N.X N.Y N.Z, world space) and/or camera-space "
       "depth (Z, along the camera's axis), each the mean over the pixel's samples whose camera ray hit a "
       "surface (N 0, Z infinite where none did), and stokes.firstHits, the fraction that did"},
      {"--half", "", "off", "write the EXR's channels as 16-bit half floats (half the size; about 3 decimal digits)"},
      {"--max-triangles", "N", std::to_string(LoadOptions::kDefaultMaxTriangles),
       "refuse scenes with more than N triangles after instancing"},
      {"--kernels", "auto|path|wavefront", "auto",
       "how a pass runs on the device: path, one kernel that takes each path from its camera ray to its end "
       "(fastest on CPUs); wavefront, a kernel per stage over queues of paths (for GPUs); auto, path on CPU "
       "devices and wavefront elsewhere (docs/architecture.md); the image is the same"},
      {"--samples-per-run", "N", "8 on CPU devices, else 1",
       "samples of a pixel drawn together in one run of the path pool (1..64), added to the film one after "
       "another while the pixel's part of it is in the cache; not with --aov (1); the image is the same"},
      {"--local-size", "N", "64",
       "OpenCL work-group size of the launches (at most what the device allows for each kernel; the "
       "fluorescent kernels may use less)"},
      {"--verbose", "", "off", "print the details behind each warning (the cleaning of measured data)"},
      {"--quiet", "", "off", "no progress bar (warnings and the summary line are still printed)"},
  };
}

const char* kRenderSynopsis = "stokes render SCENE [options]";
const char* kRenderAbout =
    "Renders a glTF 2.0 scene (.gltf or .glb, with the STOKES_* extensions of docs/scene-format.md) to a "
    "spectral OpenEXR and an sRGB PNG preview.";

// After the options in --help (docs/rendering.md, "Interrupting a render and output files").
const char* kRenderOutputsHelp =
    "Output files are written to hidden temporaries (.NAME.stokes-tmp.PID) and renamed when\n"
    "complete; an output that is the same file as the scene is refused.\n"
    "Ctrl-C (SIGINT) while rendering: finishes the pass, writes what was rendered (marked\n"
    "  incomplete) and exits 130; during the writing, the writing completes (exit 130).\n"
    "A second Ctrl-C, SIGTERM or SIGHUP: removes the unfinished files and ends by that\n"
    "  signal (shell status 130, 143, 129). Exit status otherwise: 0 success, 1 bad input\n"
    "  or an output that cannot be written, 2 bad usage or no usable OpenCL device.\n";

std::string render_help() { return help_text(kRenderSynopsis, kRenderAbout, render_options(), kRenderOutputsHelp); }

int cmd_render(const std::vector<std::string>& argv_given) {
  // `--polvis` takes an optional word: `--polvis sheet` (or --polvis=sheet), else the views
  std::vector<std::string> argv;
  for (size_t i = 0; i < argv_given.size(); ++i) {
    if (argv_given[i] != "--polvis") {
      argv.push_back(argv_given[i]);
    } else if (i + 1 < argv_given.size() && (argv_given[i + 1] == "sheet" || argv_given[i + 1] == "views")) {
      argv.push_back("--polvis=" + argv_given[++i]);
    } else {
      argv.push_back("--polvis=views");
    }
  }
  const std::vector<OptionDoc> options = render_options();
  Args args(argv, value_option_names(options), flag_names(options), repeatable_names(options));
  if (args.flag("--help")) {
    std::fputs(render_help().c_str(), stdout);
    return 0;
  }
  if (args.positional().size() != 1)
    throw UsageError(std::string("stokes render needs one scene file (usage: ") + kRenderSynopsis +
                     "; stokes render --help lists the options)");
  const fs::path scene_path = args.positional()[0];
  const fs::path out = args.string_or("-o", scene_path.stem().string() + ".exr");
  if (out.extension() != ".exr") throw UsageError("-o: the output must be an .exr file, got '" + out.string() + "'");

  RenderSettings rs;
  const long spp = args.integer_or("--spp", kDefaultSpp, 1, 1 << 24);
  const bool res_given = args.value("--res").has_value();  // else: the camera's aspect, after loading
  if (auto r = args.value("--res")) parse_resolution(*r, &rs.width, &rs.height);
  rs.max_depth = (uint32_t)args.integer_or("--max-depth", rs.max_depth, 0, 1024);
  rs.seed = (uint32_t)args.integer_or("--seed", rs.seed, 0, 0xffffffffL);
  rs.wavelengths = (int)args.integer_or("--wavelengths", rs.wavelengths, 1, 64);
  if (rs.wavelengths != 4 && rs.wavelengths != 8 && rs.wavelengths != 16)
    throw UsageError("--wavelengths must be 4, 8 or 16");
  if (auto b = args.value("--bands")) rs.bands = BandLayout::parse(*b);
  rs.local_size = (size_t)args.integer_or("--local-size", 0, 0, 1024);
  rs.samples_per_run = (uint32_t)args.integer_or("--samples-per-run", 0, 1, 64);
  const std::string kernels = args.string_or("--kernels", "auto");
  if (kernels != "auto" && kernels != "path" && kernels != "wavefront")
    throw UsageError("--kernels must be auto, path or wavefront, got '" + kernels + "'");
  rs.fusion = kernels == "path" ? StageFusion::kFused : kernels == "wavefront" ? StageFusion::kSeparate : StageFusion::kAuto;
  const bool auto_exposure = args.string_or("--exposure", "") == "auto";
  double exposure = auto_exposure ? 0.0 : args.number_or("--exposure", 0.0);
  const std::string pol = args.string_or("--polarization", "on");
  if (pol != "on" && pol != "off") throw UsageError("--polarization must be on or off, got '" + pol + "'");
  rs.polarisation = pol == "on";
  const std::string fluo = args.string_or("--fluorescence", "on");
  if (fluo != "on" && fluo != "off") throw UsageError("--fluorescence must be on or off, got '" + fluo + "'");
  rs.fluorescence = fluo == "on";
  const std::string polvis_mode = args.string_or("--polvis", "");
  if (!polvis_mode.empty() && polvis_mode != "views" && polvis_mode != "sheet")
    throw UsageError("--polvis takes no value or 'sheet', got '" + polvis_mode + "'");
  const bool polvis = !polvis_mode.empty(), polvis_sheet = polvis_mode == "sheet";
  const bool half = args.flag("--half"), verbose = args.flag("--verbose");
  if (const auto aov = args.value("--aov")) {
    size_t pos = 0;
    while (pos <= aov->size()) {
      const size_t comma = std::min(aov->find(',', pos), aov->size());
      const std::string item = aov->substr(pos, comma - pos);
      if (item == "normal")
        rs.aov_normal = true;
      else if (item == "depth")
        rs.aov_depth = true;
      else
        throw UsageError("--aov takes normal, depth or normal,depth, got '" + *aov + "'");
      pos = comma + 1;
    }
  }
  if (const std::string c = args.string_or("--clamp", "off"); c != "off") {
    const double x = args.number_or("--clamp", 0.0);
    if (!(x > 0.0) || x > 3.4e38)
      throw UsageError("--clamp wants a positive radiance (W/(m^2 sr nm)) or off, got '" + c + "'");
    rs.clamp = (float)x;
  }
  rs.stokes = args.flag("--stokes") || polvis;
  const std::vector<std::string> filter_specs = args.values("--filter");
  (void)parse_filter_specs(filter_specs);  // usage errors before any loading
  const bool quiet = args.flag("--quiet");
  SampleRanges samples(0, (uint64_t)spp);  // the sample indices to render
  std::string shard;
  if (auto sh = args.value("--shard")) {
    const auto [index, count] = parse_shard(*sh);
    samples = shard_samples((uint64_t)spp, index, count);
    if (samples.empty())
      throw UsageError("--shard " + *sh + ": with --spp " + std::to_string(spp) + " this shard has no sample (N <= --spp)");
    shard = std::to_string(index) + "/" + std::to_string(count);
  }
  const uint32_t first_sample = (uint32_t)samples.ranges()[0].first, sample_count = (uint32_t)samples.count();
  const std::optional<SensorType> sensor_option = parse_sensor_option(args.value("--sensor"));

  // Every file this command writes, checked before anything is loaded or rendered.
  std::vector<fs::path> outputs = {out, preview_path_for(out)};
  if (polvis)
    for (const fs::path& p : polvis_sheet ? std::vector<fs::path>{polarisation_sheet_path(out)}
                                          : polarisation_view_paths(out))
      outputs.push_back(p);
  check_outputs({scene_path}, outputs);

  const auto t_start = std::chrono::steady_clock::now();
  LoadOptions lo;
  lo.camera_name = args.string_or("--camera", "");
  lo.default_aspect = (float)rs.width / rs.height;
  lo.max_triangles = uint64_t(args.integer_or("--max-triangles", long(LoadOptions::kDefaultMaxTriangles), 1, 1000000000L));
  Scene scene = load_gltf(scene_path, lo);
  if (!res_given) {  // a polarisation sensor's mosaic: whole 4x4 superpixels (2x2 cells for mono)
    const bool mosaic =
        sensor_option ? *sensor_option != SensorType::kNone : scene.camera.sensor.type != SensorType::kNone;
    const ImageSize size = default_image_size(scene.camera, mosaic ? 4 : 1);
    rs.width = size.width;
    rs.height = size.height;
  }
  // again with the files the scene names (a texture foo.png next to foo.gltf is not the
  // preview's to overwrite); the outputs were checked writable above
  check_outputs(scene.input_files, outputs);
  const SensorPlan sensor = plan_sensor(sensor_option, scene.camera, scene_path.string(), rs.width, rs.height,
                                        rs.stokes, polvis);
  if (sensor.needs_stokes()) rs.stokes = true;
  if (sensor.mosaic()) {  // the scene named the sensor: its files, checked now
    for (const fs::path& p : sensor_output_paths(sensor, out)) outputs.push_back(p);
    std::vector<fs::path> inputs = scene.input_files;
    inputs.push_back(scene_path);
    check_outputs(inputs, outputs);
  }
  apply_filter_specs(filter_specs, scene.camera);
  bool condensed = false;
  const std::vector<std::string> warnings = scene_warnings(scene, verbose, &condensed);
  print_warnings(warnings, condensed);
  if (const std::string w = res_given ? camera_aspect_warning(scene.camera, rs.width, rs.height) : "";
      !w.empty())
    print_warnings({scene_path.string() + ": " + w}, false);
  if (polvis && has_polariser(scene.camera))
    std::fprintf(stderr,
                 "stokes: note: the camera's filters include a polariser: every pixel reaches the sensor polarised "
                 "along it, so the polarisation views are uniform; --filter none shows the scene's own "
                 "polarisation\n");

  const std::string device_spec = args.string_or("--device", "");
  const std::vector<DeviceInfo> devices =
      device_spec.empty() ? std::vector<DeviceInfo>{select_device("")} : select_devices(device_spec);
  MultiDeviceRenderer devs(devices, scene, rs);
  for (const auto& w : devs.warnings()) std::fprintf(stderr, "stokes: warning: %s\n", w.c_str());
  const Renderer& renderer = devs.first();
  if (renderer.bvh_stats().degenerate_dropped)
    std::fprintf(stderr, "stokes: note: %zu degenerate triangles dropped\n", renderer.bvh_stats().degenerate_dropped);
  for (const auto& w : renderer.warnings()) std::fprintf(stderr, "stokes: warning: %s\n", w.c_str());
  if (renderer.scene_buffers().tables.lights.empty())
    std::fprintf(stderr, "stokes: warning: %s has no lights: the image will be black\n", scene_path.c_str());

  // From here to the end a first Ctrl-C stops after the current pass (at least one) and
  // the outputs are still written; see cli/interrupt.h for the other signals.
  KeepRenderOnSigint keep_render;
  Progress progress(sample_count, (uint64_t)rs.width * rs.height, quiet);
  const auto t_render = std::chrono::steady_clock::now();
  MultiDeviceRenderer::Hooks hooks;
  hooks.stop = [] { return sigint_requested(); };
  hooks.progress = [&](uint32_t done) { progress.update(done); };
  const size_t warned = devs.warnings().size();
  devs.render(first_sample, sample_count, hooks);
  progress.finish();
  for (size_t w = warned; w < devs.warnings().size(); ++w)
    std::fprintf(stderr, "stokes: warning: %s\n", devs.warnings()[w].c_str());
  const double render_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_render).count();

  ExrLayers layers;
  FilmImage film = devs.film(&layers);
  film.samples_requested = sample_count;
  film.metadata["stokes:scene"] = scene_path.filename().string();
  std::string device_names;
  for (const auto& d : devs.shares())
    if (!d.failed) device_names += (device_names.empty() ? "" : "; ") + d.name;
  film.metadata["stokes:device"] = device_names;
  {  // what stokes merge compares (film/exr_metadata.h)
    std::vector<fs::path> scene_files = {scene_path};
    scene_files.insert(scene_files.end(), scene.input_files.begin(), scene.input_files.end());
    film.metadata["stokes:sceneHash"] = content_hash(scene_files);
    film.metadata["stokes:camera"] = lo.camera_name.empty() ? "(default)" : lo.camera_name;
    std::string filters;
    for (const auto& f : filter_specs) filters += (filters.empty() ? "" : " ") + f;
    film.metadata["stokes:filters"] = filter_specs.empty() ? "(the scene's)" : filters;
    film.metadata[kSampleRangesAttribute] = devs.sample_ranges().spec();
    if (!shard.empty()) film.metadata["stokes:shard"] = shard;
    // pixels that dropped samples: how many each kept, so that a merge weights them right
    if (film.counters.nonfinite_samples > 0) {
      const std::vector<uint32_t> kept = devs.pixel_samples();
      layers.channels.emplace_back(kPixelSamplesChannel, std::vector<float>(kept.begin(), kept.end()));
    }
  }
  film.metadata["stokes:version"] = std::string(STOKES_VERSION " (") + git_commit() + ")";
  film.metadata["stokes:wavelengths"] = std::to_string(rs.wavelengths);
  film.metadata["stokes:maxDepth"] = std::to_string(rs.max_depth);
  film.metadata["stokes:seed"] = std::to_string(rs.seed);
  film.metadata["stokes:pixelFilter"] = "box";
  {
    char clamp[32] = "off";
    if (rs.clamp > 0.0f) std::snprintf(clamp, sizeof clamp, "%.9g", (double)rs.clamp);
    film.metadata["stokes:clamp"] = clamp;
  }
  film.metadata["stokes:polarization"] = renderer.polarised() ? "on" : (rs.polarisation ? "on (nothing polarises)" : "off");
  film.metadata["stokes:fluorescence"] =
      renderer.fluorescent() ? "on" : (rs.fluorescence ? "on (nothing fluoresces)" : "off");
  const std::vector<float> mosaic = add_sensor_layers(sensor, film, layers, exposure);
  // the EXR and its previews are one result: if a preview fails, those written go too
  write_exr(out, film, layers, half ? ExrPixels::kHalf : ExrPixels::kFloat);
  const fs::path png = preview_path_for(out);
  const double y_high = luminance_percentile(film, kAutoExposurePercentile);
  if (auto_exposure) exposure = auto_exposure_ev(film);
  bool png_written = false;
  try {
    write_sensor_preview(sensor, png, film, layers, exposure);
    png_written = true;
    if (polvis_sheet)
      write_polarisation_sheet(polarisation_sheet_path(out), film, exposure, devs.stokes_xyz());
    else if (polvis)
      write_polarisation_views(out, rs.width, rs.height, devs.stokes_xyz());
    write_sensor_files(sensor, out, film, mosaic, exposure);
  } catch (...) {
    std::error_code ec;
    fs::remove(out, ec);
    if (png_written) fs::remove(png, ec);
    throw;
  }

  const RenderCounters c = devs.counters();
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const bool interrupted = sigint_requested();
  if (interrupted && devs.samples_per_pixel() < sample_count)
    std::fprintf(stderr, "stokes: interrupted after %u of %u samples per pixel; wrote what was done\n",
                 devs.samples_per_pixel(), sample_count);
  else if (interrupted)
    std::fprintf(stderr, "stokes: interrupted while finishing; the complete render was written\n");
  // rendering only: the kernels were built and compiled for their launches before the clock
  std::printf("%s: %dx%d, %u spp, %.2f s rendering (%.2f s total, %.2f s building kernels), %.2f Msamples/s, "
              "%.2f Mrays/s%s -> %s, %s\n",
              scene_path.filename().c_str(), rs.width, rs.height, devs.samples_per_pixel(), render_s, total_s,
              devs.build_ms() * 1e-3,
              render_s > 0 ? c.samples / render_s * 1e-6 : 0.0, render_s > 0 ? c.rays() / render_s * 1e-6 : 0.0,
              film.counters.any() ? (", " + film.counters.summary()).c_str() : "", out.c_str(), png.c_str());
  if (film.counters.any()) std::fprintf(stderr, "stokes: warning: %s\n", film.counters.summary().c_str());
  if (devices.size() > 1 && !quiet)
    for (const auto& d : devs.shares())
      std::printf("  device %d %s: %u samples per pixel%s\n", d.index, d.name.c_str(), d.samples,
                  d.failed ? " (failed; its samples drawn on the others)" : "");
  if (auto_exposure)
    std::fprintf(stderr, "stokes: --exposure auto: %+.2f EV (the %gth percentile of Y is %g)\n", exposure,
                 kAutoExposurePercentile, y_high);
  const std::string dark = dark_preview_hint(y_high, exposure, auto_exposure);
  if (!dark.empty()) std::fprintf(stderr, "stokes: hint: %s\n", dark.c_str());
  return interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace stokes::cli

// `stokes info SCENE`: load a scene, build its BVH and describe both.
#include <algorithm>
#include <cstdio>

#include "bvh/bvh.h"
#include "cli/args.h"
#include "common/error.h"
#include "cli/commands.h"
#include "cli/help.h"
#include "cli/warnings.h"
#include "render/scene_tables.h"
#include "scene/camera_image.h"
#include "scene/environment_image.h"
#include "scene/gltf_loader.h"
#include "spectra/colour.h"

namespace stokes::cli {
namespace {

// The textures: each image's size and format, the device records made of it (one per
// material factor) and the texel table's memory.
std::string bytes_text(double b) {
  char buf[32];
  if (b < 1024) std::snprintf(buf, sizeof buf, "%.0f B", b);
  else if (b < 1024 * 1024) std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024);
  else std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024 * 1024));
  return buf;
}

void print_textures(const Scene& scene, const TextureTables& t) {
  if (scene.textures.empty()) return;
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    const Texture& x = scene.textures[i];
    std::string used;  // "base colour of 'a', 'b'; roughness of 'c'": each role and its materials
    std::vector<std::string> roles;
    for (const TextureTables::Use& u : t.uses)
      if (u.texture == int(i) && std::find(roles.begin(), roles.end(), u.role) == roles.end()) roles.push_back(u.role);
    for (const std::string& role : roles) {
      std::string names;
      for (const TextureTables::Use& u : t.uses)
        if (u.texture == int(i) && u.role == role) names += (names.empty() ? "'" : ", '") + u.material + "'";
      used += (used.empty() ? "" : "; ") + role + " of " + names;
    }
    double bytes = 0;  // its mip levels, down to 1 x 1, 16 bytes per texel
    for (int w = x.width, h = x.height;; w = std::max(1, w / 2), h = std::max(1, h / 2)) {
      bytes += double(w) * h * 4 * sizeof(float);
      if (w == 1 && h == 1) break;
    }
    if (used.empty())
      std::printf("  texture %zu '%s': %d x %d, %s; not rendered\n", i, x.name.c_str(), x.width, x.height,
                  x.format.c_str());
    else
      std::printf("  texture %zu '%s': %d x %d, %s; %s, %s on the device per material factor\n", i,
                  x.name.c_str(), x.width, x.height, x.format.c_str(), used.c_str(), bytes_text(bytes).c_str());
  }
  std::printf("  texel table: %zu texels in %zu records, %s on the device (uplifted in %.0f ms)\n",
              t.texels.size() / 4, t.records.size(), bytes_text(double(t.texel_bytes() + t.record_bytes())).c_str(),
              t.build_ms);
}

// Y of a spectral radiance, 1 for a constant spectral radiance 1 (as the film's).
double luminance_of(const Spectrum& s) { return spectrum_to_xyz(s)[1] / cie1931().y_integral; }

// The environment: a constant radiance, an image (its file, size, kind, how its colours
// were uplifted, its rotation) or the polarised sky (the sun's direction, the degree of
// polarisation and the radiances).
void print_environment(const Scene& scene) {
  constexpr double kDeg = 57.29577951308232;
  const EnvironmentImage* e = scene.environment_image.get();
  if (!e) {
    if (scene.environment) std::printf("  environment: constant, Y %.4g\n", luminance_of(*scene.environment));
    return;
  }
  if (e->sky) {
    const SkyModel& k = *e->sky;
    std::printf("  environment: polarised sky, sun toward (%.3f, %.3f, %.3f), DoLP max %g, radiance %g, "
                "sun radiance %g (disc of %.3g deg, %g K), sampled on %d x %d cells\n",
                k.sun_direction[0], k.sun_direction[1], k.sun_direction[2], k.dolp_max, k.radiance, k.sun_radiance,
                k.sun_angular_radius_rad * kDeg, k.sun_temperature, e->width, e->height);
    return;
  }
  std::printf("  environment: image %s, %d x %d, ", e->file.string().c_str(), e->width, e->height);
  if (e->spectral)
    std::printf("spectral (%d bands from %g nm, %g nm apart)", e->bands, e->band_start, e->band_step);
  else
    std::printf("RGB (%zu colour fits%s)", e->distinct_colours, e->interpolated ? ", interpolated from a grid" : "");
  std::printf(", rotated %g deg, radiance x %g, mean Y %.4g, loaded in %.0f ms\n", e->rotation_rad * kDeg, e->radiance,
              luminance_of(e->mean), e->load_ms);
}

}  // namespace

namespace {

// The camera's optics and the image it renders (the resolution stokes render takes without
// --res, or the one given), after the line naming it and its placement.
void print_camera_section(const Camera& c, const std::optional<std::string>& res) {
  ImageSize size = default_image_size(c);
  if (res) parse_resolution(*res, &size.width, &size.height);
  std::printf("    %s\n", describe_camera_optics(c, size.width, size.height).c_str());
  std::printf("    renders at %dx%d%s\n", size.width, size.height, res ? " (--res)" : " without --res");
  // STOKES_camera filters, from the scene toward the sensor; angles from the image's horizontal
  constexpr double kDeg = 57.29577951308232;
  for (size_t i = 0; i < c.filters.size(); ++i) {
    const CameraFilter& f = c.filters[i];
    std::printf("    filter %zu: %s", i, material_type_name(f.type));
    if (f.type == MaterialType::kPolarizer) {
      std::printf(", axis at %g deg, transmittance %g at 560 nm", f.angle_rad * kDeg, f.transmittance(560.0));
      if (f.extinction_ratio > 0) std::printf(", extinction ratio %g", f.extinction_ratio);
    } else if (f.type == MaterialType::kRetarder) {
      std::printf(", fast axis at %g deg, retardance %g deg", f.angle_rad * kDeg, f.retardance_rad * kDeg);
      if (f.retardance_wavelength > 0) std::printf(" at %g nm", f.retardance_wavelength);
    } else if (f.type == MaterialType::kRotator) {
      std::printf(", by %g deg", f.rotation_rad * kDeg);
    } else {
      std::printf(", transmittance %g at 560 nm", f.transmittance(560.0));
    }
    std::printf("\n");
  }
  if (c.sensor.type != SensorType::kNone) std::printf("    sensor %s\n", sensor_type_name(c.sensor.type));
  if (c.response) {
    std::string channels;
    for (const std::string& ch : c.response->channels) channels += (channels.empty() ? "" : ", ") + ch;
    std::printf("    spectral response: %s\n", channels.c_str());
  }
}

}  // namespace

int cmd_info(const std::vector<std::string>& argv) {
  const std::vector<OptionDoc> options = {
      {"--camera", "NAME", "the scene's first camera, else one framing the scene", "the glTF camera to describe"},
      {"--res", "WxH", "as stokes render: the camera's aspect, the longer side 512",
       "the image size to describe the camera for (and to warn about, as stokes render would)"},
      {"--max-triangles", "N", std::to_string(LoadOptions::kDefaultMaxTriangles),
       "refuse scenes with more than N triangles after instancing"},
      {"--verbose", "", "off", "print the details behind each warning (the cleaning of measured data)"},
  };
  Args args(argv, value_option_names(options), flag_names(options));
  const char* synopsis = "stokes info SCENE [options]";
  if (args.flag("--help")) {
    std::fputs(help_text(synopsis,
                         "Loads a glTF scene as stokes render would, builds its BVH and prints what it holds: counts, "
                         "bounds, the camera, each material's type (and a fluorescent material's re-radiation data) "
                         "and the BVH's statistics.",
                         options)
                   .c_str(),
               stdout);
    return 0;
  }
  if (args.positional().size() != 1)
    throw UsageError(std::string("stokes info needs one scene file (usage: ") + synopsis +
                     "; stokes info --help lists the options)");
  LoadOptions lo;
  lo.camera_name = args.string_or("--camera", "");
  const std::optional<std::string> res = args.value("--res");
  if (res) {
    int w = 0, h = 0;
    parse_resolution(*res, &w, &h);
    lo.default_aspect = float(w) / float(h);
  }
  lo.max_triangles = uint64_t(args.integer_or("--max-triangles", long(LoadOptions::kDefaultMaxTriangles), 1, 1000000000L));
  const Scene scene = load_gltf(args.positional()[0], lo);
  bool condensed = false;
  const std::vector<std::string> warnings = scene_warnings(scene, args.flag("--verbose"), &condensed);
  print_warnings(warnings, condensed);
  // what the device tables would leave out or change (as stokes render says it)
  const SceneTables tables = build_scene_tables(scene);
  print_warnings(tables.warnings, false);
  if (res) {  // the camera's aspect against the image's, as stokes render warns
    int w = 0, h = 0;
    parse_resolution(*res, &w, &h);
    if (const std::string cw = camera_aspect_warning(scene.camera, w, h); !cw.empty())
      print_warnings({scene.source + ": " + cw}, false);
  }
  std::printf("scene %s\n", scene.source.c_str());
  std::printf("  %zu triangles, %zu vertices, %zu materials, %zu textures, %zu punctual lights%s\n",
              scene.triangles.size(), scene.positions.size(), scene.materials.size(), scene.textures.size(),
              scene.lights.size(), scene.environment ? ", an environment" : "");
  const Bounds3 b = scene.bounds();
  if (!b.empty())
    std::printf("  bounds (%g, %g, %g) .. (%g, %g, %g)\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
  const Camera& c = scene.camera;
  std::printf("  camera '%s'%s at (%g, %g, %g) looking (%g, %g, %g)\n", c.name.c_str(),
              c.from_file ? "" : " (framing the scene)", c.position.x, c.position.y, c.position.z, c.forward.x,
              c.forward.y, c.forward.z);
  print_camera_section(c, res);
  if (scene.cameras_placed.size() > 1) {  // what --camera can pick
    std::printf("    cameras in the scene (--camera NAME):");
    for (size_t i = 0; i < scene.cameras_placed.size(); ++i)
      std::printf("%s %s", i ? ";" : "", scene.cameras_placed[i].c_str());
    std::printf("\n");
  }
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    std::printf("  material %zu '%s': %s%s\n", i, m.name.c_str(), material_type_name(m.type),
                m.emissive ? (m.two_sided ? ", emissive (two-sided)" : ", emissive") : "");
    if (m.reradiation) {
      const ReradiationMatrix& r = *m.reradiation;
      std::printf("    re-radiation %s: excitation %g-%g nm, emission %g-%g nm, step %g nm; "
                  "worst column energy %.3f at %g nm\n",
                  r.source.c_str(), r.excitation_nm.front(), r.excitation_nm.back(), r.emission_nm.front(),
                  r.emission_nm.back(), r.step_nm(), r.worst_column_energy, r.worst_column_nm);
    }
  }
  print_environment(scene);
  print_textures(scene, tables.textures);
  const Bvh bvh = build_bvh(scene.positions, scene.triangles);
  const BvhStats& s = bvh.stats;
  std::printf("  BVH: %.1f ms on %u threads, SAH cost %.2f, %zu wide nodes, %zu leaves, %zu packs (%.0f%% full), "
              "depth %d, %zu degenerate triangles dropped\n",
              s.build_ms, s.threads, s.sah_cost, s.wide_nodes, s.leaves, s.packs, 100.0 * s.pack_fill, s.wide_depth,
              s.degenerate_dropped);
  return 0;
}

}  // namespace stokes::cli

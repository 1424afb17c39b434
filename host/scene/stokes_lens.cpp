#include "scene/stokes_lens.h"

#include <cmath>
#include <sstream>

namespace stokes {

using nlohmann::json;

namespace {

constexpr double kMaxLength = 1e18;  // as world-space positions (docs/scene-format.md, "Numbers")

double length_value(const json& ext, const char* key, const JsonContext& ctx) {
  const std::string field = std::string("STOKES_camera.") + key;
  const json& v = ext[key];
  if (!v.is_number()) ctx.fail(field, std::string("expected a number (metres), got ") + v.type_name());
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < 0.0 || d > kMaxLength) {
    std::ostringstream ss;
    ss << "must lie in [0, 1e18] metres, got " << v.dump();
    ctx.fail(field, ss.str());
  }
  return d;
}

}  // namespace

CameraLens parse_stokes_lens(const json& ext, const JsonContext& ctx) {
  CameraLens lens;
  if (!ext.is_object()) return lens;  // parse_stokes_camera names the problem
  const bool has_aperture = ext.contains("aperture_radius"), has_focus = ext.contains("focus_distance");
  if (has_aperture) lens.aperture_radius = float(length_value(ext, "aperture_radius", ctx));
  if (has_focus) {
    const double f = length_value(ext, "focus_distance", ctx);
    if (!(f > 0.0)) ctx.fail("STOKES_camera.focus_distance", "must be greater than 0 metres, got 0");
    lens.focus_distance = float(f);
  }
  if (lens.aperture_radius > 0.0f && !has_focus)
    ctx.fail("STOKES_camera.focus_distance",
             "missing: a thin lens (aperture_radius > 0) needs the distance of the plane in focus");
  return lens;
}

}  // namespace stokes

#pragma once
// STOKES_camera "aperture_radius" and "focus_distance": a thin lens in front of a glTF
// camera (docs/scene-format.md, "STOKES_camera"). Internal to host/scene/; the loader
// calls it beside parse_stokes_camera (the filters) and parse_stokes_sensor.
#include <nlohmann/json.hpp>

#include "scene/stokes_material.h"

namespace stokes {

struct CameraLens {
  float aperture_radius = 0.0f;  // m; 0 = a pinhole
  float focus_distance = 0.0f;   // m along the viewing direction; 0 = not given
};

// The two keys of a STOKES_camera object (its other keys are left to the other parsers):
// aperture_radius >= 0, focus_distance > 0 (required when aperture_radius > 0), both at
// most 1e18 m. Throws InputError via ctx naming STOKES_camera.<field>.
CameraLens parse_stokes_lens(const nlohmann::json& ext, const JsonContext& ctx);

}  // namespace stokes

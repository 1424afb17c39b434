#pragma once
// The STOKES_* glTF extensions: STOKES_material (a material's physical description,
// overriding the core glTF material), STOKES_environment, STOKES_camera (optical filters in
// front of a camera), and the spectrum values they use. docs/scene-format.md is the
// user-facing description. Internal to host/scene/.
//
// Adding a material type: write one `void parse_<type>(const Params&, Material&)` in
// stokes_material.cpp and add one row (name, parameter keys, function) to its table.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace stokes {

// Where a JSON value came from, for error messages of the form
//   "<file>: <object>: <field>: <problem>"
// e.g. "box.gltf: material 'gold' (index 2): STOKES_material.roughness: must be in [0, 1] (got 1.5)".
struct JsonContext {
  std::string file;                // the scene file, as the user named it
  std::string object;              // "material 'gold' (index 2)"; may be empty
  std::filesystem::path base_dir;  // relative {"file": ...} spectra are looked up here
  // Where warn() puts its messages (Scene::warnings); nullptr: warnings are dropped.
  std::vector<std::string>* warnings = nullptr;
  // Where the files that {"file": ...} and "donaldson" name are recorded
  // (Scene::input_files); nullptr: not recorded.
  std::vector<std::filesystem::path>* files = nullptr;
  // Resolves a glTF textureInfo object (checked already: {"index": N, "texCoord": k,
  // "extensions": {"KHR_texture_transform": ...}}) given under `field`: its Scene::textures
  // index and how it is read, as the loader does for a core material's textures; throws
  // InputError naming `field` (a bad index, an image that does not load). Empty: none here.
  std::function<int(const nlohmann::json& info, const std::string& field, TextureSampling* sampling)> texture = nullptr;
  [[noreturn]] void fail(const std::string& field, const std::string& problem) const;
  // Appends "<file>: <object>: <field>: <what>" to *warnings (if set).
  void warn(const std::string& field, const std::string& what) const;
};

// Numeric limits of scene input (docs/scene-format.md, "Limits and hostile input").
// Every number must be finite in single precision; spectral values (emission, eta, k, any
// tabulated or file spectrum) and radiances times spectra at most kMaxSpectralValue, so that
// sums of many thousand samples of float32 stay finite; angles at most kMaxAngleDeg in
// magnitude (beyond that a float32 angle has no meaningful fraction of a turn left).
constexpr double kMaxFloat = 3.4028234663852886e38;
constexpr double kMaxSpectralValue = 1e30;
constexpr double kMaxAngleDeg = 1e6;
constexpr double kMaxWavelengthNm = 1e6;
// Indices of refraction (eta, ior, Sellmeier n) and extinction k: at most kMaxIor, so that the
// Fresnel terms' squares and products stay finite in float32.
constexpr double kMaxIor = 1e6;

// What a spectrum value stands for; decides the allowed range and how {"rgb": ...} uplifts.
enum class SpectrumRole {
  kReflectance,    // values in [0, 1]; rgb -> rgb_reflectance_spectrum
  kEmission,       // values >= 0;     rgb -> rgb_illuminant_spectrum
  kEta,            // values > 0;      rgb not allowed
  kExtinction,     // values >= 0;     rgb not allowed
  kTransmittance,  // values in [0, 1]; rgb -> rgb_reflectance_spectrum (sheets, camera filters)
};

// A spectrum value: a number, a name (named_spectrum), {"blackbody": K}, {"rgb": [r,g,b]},
// {"wavelengths": [...], "values": [...]} or {"file": "x.csv", "column": 1}.
Spectrum parse_spectrum_value(const nlohmann::json& value, SpectrumRole role, const JsonContext& ctx,
                              const std::string& field);

// Fills `material` (keeping its name, resetting everything else) from a STOKES_material
// object. Throws InputError (via ctx) on any problem, including unknown keys. Things read
// but repaired (a fluorescent matrix's cleaned entries) go to ctx.warnings.
void parse_stokes_material(const nlohmann::json& ext, const JsonContext& ctx, Material& material);

// The key a polarizer's or retarder's axis was given under in a STOKES_material object
// ("axis" or "fast_axis"), for the loader's sheet-normal check; nullptr for other types.
const char* stokes_material_axis_key(const nlohmann::json& ext);

// STOKES_camera {"filters": [...]} of a glTF camera: the filters in the listed order (from
// the scene toward the sensor). ctx.object names the camera. Throws InputError via ctx.
std::vector<CameraFilter> parse_stokes_camera(const nlohmann::json& ext, const JsonContext& ctx);

// STOKES_environment {"spectrum": ..., "radiance": 1}: returns spectrum × radiance.
Spectrum parse_stokes_environment(const nlohmann::json& ext, const JsonContext& ctx);

// The STOKES_material "type" names, in table order.
std::vector<std::string> stokes_material_type_names();

}  // namespace stokes

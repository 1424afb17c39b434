#pragma once
// The Scene: what a scene file becomes on the host, in world space, before anything is
// put on the device. Geometry is flattened (node transforms applied) into one indexed
// triangle mesh; materials keep their spectra as host Spectrum objects. The loader
// (gltf_loader.h) fills it; bvh/ and render/ read it. Nothing here knows about OpenCL.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <memory>

#include "spectra/reradiation.h"
#include "spectra/spectrum.h"

namespace stokes {

struct EnvironmentImage;  // scene/environment_image.h

// Material types of the STOKES_material extension (docs/scene-format.md). Core glTF
// materials are mapped onto these too (see MaterialType mapping in the loader).
enum class MaterialType : uint32_t {
  kDiffuse = 0,     // Lambertian, `reflectance`
  kConductor = 1,   // complex Fresnel, `eta` + i·`k`, GGX `roughness`
  kDielectric = 2,  // Fresnel reflection + refraction, `ior` model, GGX `roughness`
  kEmitter = 3,     // black surface emitting `emission` (W·m⁻²·sr⁻¹·nm⁻¹)
  // Thin two-sided sheets: a ray passes straight through, its light filtered.
  kPolarizer = 4,   // linear polariser: `axis`, `transmittance` (open axis), `extinction_ratio`
  kRetarder = 5,    // linear retarder: fast `axis`, `retardance_rad` at `retardance_wavelength`
  kRotator = 6,     // optical activity (circular retarder): `rotation_rad`
  kFilter = 7,      // non-polarising filter: `transmittance`
  // Lambertian in both lobes, with fluorescent re-radiation: `reradiation` (its diagonal,
  // the elastic reflectance, is also copied into `reflectance`).
  kFluorescent = 8,
  // A smooth or GGX-rough dielectric coating (`ior`, `roughness`) over a Lambertian base
  // (`reflectance`); `specular` scales the coating's reflection lobe (kernels/plastic.h).
  kPlastic = 9,
};
const char* material_type_name(MaterialType t);

enum class IorModel : uint32_t {
  kConstant = 0,   // `ior` at every wavelength
  kSellmeier = 1,  // `sellmeier` coefficients (a named glass or explicit)
};

// How a material samples one of its textures: glTF's textureInfo (texCoord), the texture's
// sampler (wrap modes, filters) and KHR_texture_transform (docs/scene-format.md, Textures).
enum class TextureWrap : uint32_t { kRepeat = 0, kClampToEdge = 1, kMirroredRepeat = 2 };
struct TextureSampling {
  int texcoord = 0;  // TEXCOORD_<n>, 0 or 1 (KHR_texture_transform.texCoord overrides textureInfo's)
  TextureWrap wrap_s = TextureWrap::kRepeat, wrap_t = TextureWrap::kRepeat;
  bool nearest = false;  // magFilter NEAREST; else LINEAR (bilinear)
  // uv' = (t[0] u + t[1] v + t[2], t[3] u + t[4] v + t[5]): KHR_texture_transform's
  // offset · rotation · scale
  std::array<float, 6> transform{{1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f}};
};

struct Material {
  std::string name;
  MaterialType type = MaterialType::kDiffuse;

  // diffuse (also the base colour of core glTF materials)
  Spectrum reflectance = Spectrum::constant(0.8);
  int base_color_texture = -1;  // index into Scene::textures, multiplies reflectance; -1: none
  TextureSampling base_color_sampling;              // how base_color_texture is read
  std::array<double, 4> base_color_factor{{1.0, 1.0, 1.0, 1.0}};  // linear RGBA; the texture's multiplier
  // STOKES_material reflectance_texture (diffuse, plastic, fluorescent): index into
  // Scene::textures; its texels' uplifted spectra multiply `reflectance` per wavelength (of a
  // fluorescent material only the elastic reflectance, not the re-radiation); -1: none
  int reflectance_texture = -1;
  TextureSampling reflectance_sampling;  // how reflectance_texture is read
  // glTF alphaMode MASK (and BLEND, rendered as MASK at 0.5): the surface is not there where
  // the base colour alpha (texture alpha × factor alpha) is below alpha_cutoff
  bool alpha_mask = false;
  double alpha_cutoff = 0.5;

  // conductor
  Spectrum eta = Spectrum::constant(1.0);
  Spectrum k = Spectrum::constant(0.0);

  // conductor and dielectric: GGX alpha (0 = smooth). glTF's perceptual roughness r maps to r².
  double roughness = 0.0;
  // A roughness texture (glTF metallicRoughnessTexture; STOKES_material roughness_texture of a
  // conductor, dielectric or plastic): index into Scene::textures, -1: none. Its texels' raw
  // (linear, not sRGB) G scales the GGX alpha per texel: alpha = roughness × G, or with
  // roughness_perceptual (glTF: roughness = roughnessFactor²) roughness × G².
  int roughness_texture = -1;
  TextureSampling roughness_sampling;
  bool roughness_perceptual = false;
  // glTF metallicRoughnessTexture on a conductor (metallicFactor >= 0.5): metallic =
  // metallic_factor × B per texel; where it is below 0.5 the surface is the diffuse base
  // (reflectance, base_color_texture) instead (kernels/material_textures.h).
  bool metallic_texture = false;
  double metallic_factor = 1.0;
  // glTF metal: eta and k are the artist-friendly mapping of the base colour, so a
  // base_color_texture gives them per texel (kernels/material_textures.h)
  bool metal_from_base_color = false;

  // dielectric: interior index of refraction (exterior is vacuum)
  IorModel ior_model = IorModel::kConstant;
  double ior = 1.5;
  Sellmeier sellmeier;

  // Emission, any type may have it (core glTF emissive); an `emitter` is a black surface
  // with emission. Spectral radiance in W·m⁻²·sr⁻¹·nm⁻¹, already multiplied by `radiance`.
  Spectrum emission = Spectrum::constant(0.0);
  bool emissive = false;   // true when emission is not identically zero
  int normal_texture = -1;  // glTF normalTexture (tangent space): index into Scene::textures; -1: none
  TextureSampling normal_sampling;
  double normal_scale = 1.0;  // normalTexture.scale: multiplies the map's x and y
  int emissive_texture = -1;  // glTF emissiveTexture: index into Scene::textures, multiplies emission; -1: none
  TextureSampling emissive_sampling;  // how emissive_texture is read
  bool two_sided = false;  // emit from both faces (default: front face, CCW winding)

  // sheets (polarizer, retarder, rotator, filter)
  glm::vec3 axis{1.0f, 0.0f, 0.0f};  // world space; projected onto the sheet, then onto the plane ⊥ the ray
  Spectrum transmittance = Spectrum::constant(1.0);
  double extinction_ratio = 0.0;     // polarizer: open/closed intensity ratio; 0 = ideal
  double retardance_rad = 0.0;       // retarder: retardance at retardance_wavelength
  double retardance_wavelength = 0.0;  // nm; 0 = the same retardance at every wavelength,
                                       // else δ(λ) = retardance_rad · retardance_wavelength / λ
  double rotation_rad = 0.0;         // rotator: counter-clockwise as seen toward the source

  // fluorescent: the re-radiation matrix, cleaned and energy-checked at load time
  // (spectra/reradiation.h); its warnings are copied into Scene::warnings
  std::shared_ptr<const ReradiationMatrix> reradiation;

  // plastic: `reflectance` is the base's, `ior` (constant) and `roughness` the coating's;
  // the coating's reflection lobe is scaled by `specular` in [0, 1]
  double specular = 1.0;
};

// An optical element in front of the camera (STOKES_camera.filters, or --filter).
// angle_rad: the element's axis from the image's horizontal axis, counter-clockwise as the
// viewer sees the image. Types: polarizer, retarder, rotator, filter (as the materials).
struct CameraFilter {
  MaterialType type = MaterialType::kFilter;
  double angle_rad = 0.0;
  Spectrum transmittance = Spectrum::constant(1.0);
  double extinction_ratio = 0.0;
  double retardance_rad = 0.0;
  double retardance_wavelength = 0.0;
  double rotation_rad = 0.0;
};

// A triangle: three indices into the vertex arrays and a material index.
struct Triangle {
  std::array<uint32_t, 3> v;
  uint32_t material;
};

struct Texture {
  std::string name;
  int width = 0, height = 0;
  std::vector<float> rgba;  // linear, row-major from the top row, 4 floats per texel
  std::string format;       // the file's: "PNG, 8-bit", "JPEG, 8-bit", "PNG, 16-bit", ...
};

// KHR_lights_punctual, converted to radiometric units.
enum class LightType : uint32_t { kPoint = 0, kSpot = 1, kDirectional = 2 };
struct PunctualLight {
  std::string name;
  LightType type = LightType::kPoint;
  glm::vec3 position{0.0f};            // world space (point, spot)
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // world space, direction light travels (spot, directional)
  // Spectral intensity (W·sr⁻¹·nm⁻¹) for point/spot, spectral irradiance (W·m⁻²·nm⁻¹) for
  // directional: the glTF photometric intensity (cd, or lux) × colour spectrum / (683 ∫ s ȳ dλ).
  Spectrum emission = Spectrum::constant(0.0);
  float range = 0.0f;  // 0: infinite
  float inner_cone = 0.0f, outer_cone = 0.785398163f;  // spot cone half-angles, radians
};

// A division-of-focal-plane polarisation sensor (STOKES_camera "sensor", or --sensor;
// host/film/sensor.h computes its mosaic, docs/polarisation-imaging.md). Each rendered
// pixel is one sub-pixel behind a partial linear polariser; a 2×2 cell holds four angles.
enum class SensorType : uint32_t {
  kNone = 0,        // the film as it is (no mosaic)
  kPolcamMono = 1,  // 2×2 polariser cells, one channel (IMX250MZR-like)
  kPolcamRgb = 2,   // 2×2 polariser cells, the cells under an RGGB colour filter array (IMX250MYR-like)
};
// "none", "polcam-mono", "polcam-rgb" (scenes and --sensor), and back: false for an unknown
// name (scene/stokes_sensor.cpp).
const char* sensor_type_name(SensorType type);
bool parse_sensor_type(const std::string& name, SensorType* type);

struct CameraSensor {
  SensorType type = SensorType::kNone;
  // angles_deg[row][column] of the 2×2 cell, row 0 at the top of the image: each sub-pixel's
  // polariser axis from the image's horizontal, counter-clockwise as the viewer sees the
  // image (y up). Default: the Sony layout, row 0: 90°, 45°; row 1: 135°, 0°.
  std::array<std::array<double, 2>, 2> angles_deg{{{90.0, 45.0}, {135.0, 0.0}}};
  double transmittance = 1.0;     // intensity transmittance along a polariser's axis
  double extinction_ratio = 0.0;  // along / across the axis, >= 1; 0 = ideal
};

// A camera's spectral response (STOKES_camera "response"): one spectrum per channel, so
// the colour channels are camera raw, ∫ L(λ) r_c(λ) dλ, instead of CIE XYZ -> sRGB.
struct CameraResponse {
  std::vector<std::string> channels;  // "R", "G", "B" or one "Y" (mono)
  std::vector<Spectrum> curves;       // one per channel, values >= 0
  // Gains applied to the raw channels of the PNG previews (not the EXR); empty: none.
  std::vector<double> white_balance;
};

// How a camera projects (kernels/shared/wavefront_params.h: CAMERA_PERSPECTIVE, ...).
enum class CameraProjection : uint32_t { kPerspective = 0, kOrthographic = 1 };

// A camera looking down -Z of its node, +Y up (glTF convention): perspective (a pinhole,
// or a thin lens with STOKES_camera aperture_radius) or orthographic.
struct Camera {
  std::string name;
  glm::vec3 position{0.0f, 0.0f, 0.0f};
  glm::vec3 forward{0.0f, 0.0f, -1.0f};  // unit
  glm::vec3 up{0.0f, 1.0f, 0.0f};        // unit, orthogonal to forward
  glm::vec3 right{1.0f, 0.0f, 0.0f};     // unit, forward × up
  float yfov = 0.6911f;        // vertical field of view, radians
  float aspect_ratio = 0.0f;   // from the file; 0 = use the image's
  float znear = 0.0f;
  CameraProjection projection = CameraProjection::kPerspective;
  float ymag = 0.0f;             // orthographic: half the image's height (m); aspect_ratio = xmag / ymag
  float aperture_radius = 0.0f;  // STOKES_camera thin lens (m); 0 = a pinhole
  float focus_distance = 0.0f;   // STOKES_camera: distance along forward to the plane in focus (m)
  bool from_file = false;      // false: made up to frame the scene's bounds
  std::vector<CameraFilter> filters;  // in order from the scene toward the sensor
  CameraSensor sensor;                // STOKES_camera "sensor"; type kNone: none
  std::optional<CameraResponse> response;  // STOKES_camera "response"; none: CIE 1931
};

struct Bounds3 {
  glm::vec3 lo{1e30f};
  glm::vec3 hi{-1e30f};
  void expand(const glm::vec3& p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
  bool empty() const { return lo.x > hi.x; }
};

struct Scene {
  std::string source;  // the file it came from
  // Every other file the scene names (buffers, images, spectrum and matrix files), as
  // opened: a command must not write over any of them.
  std::vector<std::filesystem::path> input_files;

  // Geometry, world space. normals/texcoords have one entry per position.
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;    // shading normals (face normals where the file has none)
  std::vector<glm::vec2> texcoords;  // (0,0) where the file has none
  std::vector<glm::vec2> texcoords1;  // TEXCOORD_1; empty when no primitive has it, else (0,0) where none
  std::vector<glm::vec4> tangents;  // TANGENT (xyz world space, w the bitangent's sign); empty when no
                                    // primitive has it and no material has a normal map, else w = 0 where none:
                                    // the loader generates those of normal-mapped triangles (scene/tangent_space.h)
  std::vector<glm::vec4> colors;  // COLOR_0 (linear RGBA); empty when no primitive has it, else white where none
  std::vector<Triangle> triangles;

  std::vector<Material> materials;  // the last one may be the default material
  std::vector<Texture> textures;
  std::vector<PunctualLight> lights;
  Camera camera;
  // Every camera the scene's nodes place, in node order, as --camera names them:
  // "'name' (node 'node')", with "perspective" or "orthographic" (stokes info lists them).
  std::vector<std::string> cameras_placed;

  // STOKES_environment at the scene root: constant radiance from every direction.
  std::optional<Spectrum> environment;
  // ... or an equirectangular image (scene/environment_image.h); `environment` is then its
  // solid-angle mean radiance (for reports and the light's power).
  std::shared_ptr<const EnvironmentImage> environment_image;

  // Things the loader read but ignored or repaired (unsupported primitive modes, textures,
  // extensions ...), one sentence each; the library never prints, the caller may.
  std::vector<std::string> warnings;

  Bounds3 bounds() const;
};

}  // namespace stokes

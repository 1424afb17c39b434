#include "scene/stokes_material.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "common/error.h"
#include "common/input_file.h"
#include "spectra/colour.h"
#include "spectra/reradiation.h"
#include "spectra/spectrum.h"

namespace stokes {

using nlohmann::json;

void JsonContext::fail(const std::string& field, const std::string& problem) const {
  std::string msg = file + ": ";
  if (!object.empty()) msg += object + ": ";
  if (!field.empty()) msg += field + ": ";
  throw InputError(msg + problem);
}

void JsonContext::warn(const std::string& field, const std::string& what) const {
  if (!warnings) return;
  std::string msg = file + ": ";
  if (!object.empty()) msg += object + ": ";
  if (!field.empty()) msg += field + ": ";
  warnings->push_back(msg + what);
}

namespace {

// Wavelength range over which Sellmeier coefficients must give a real, finite index.
constexpr double kSellmeierCheckLo = 300.0, kSellmeierCheckHi = 830.0;
// The d line (He, 587.56 nm): Material::ior of a Sellmeier glass is its n_d.
constexpr double kLambdaD = 587.5618;

std::string fmt(double v) {
  std::ostringstream ss;
  ss.precision(6);
  ss << v;
  return ss.str();
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

double finite_number(const json& v, const JsonContext& ctx, const std::string& field) {
  if (!v.is_number()) ctx.fail(field, std::string("expected a number, got ") + v.type_name());
  double d = v.get<double>();
  if (!std::isfinite(d)) ctx.fail(field, "must be finite");
  if (std::fabs(d) > kMaxFloat)
    ctx.fail(field, "must be finite in single precision (|x| <= 3.4e+38), got " + fmt(d));
  return d;
}

// An angle in degrees, |angle| <= kMaxAngleDeg.
double angle_deg(const json& v, const JsonContext& ctx, const std::string& field) {
  const double d = finite_number(v, ctx, field);
  if (std::fabs(d) > kMaxAngleDeg)
    ctx.fail(field, "an angle must lie in [-1e+06, 1e+06] degrees, got " + fmt(d));
  return d;
}

std::vector<double> number_array(const json& v, const JsonContext& ctx, const std::string& field) {
  if (!v.is_array()) ctx.fail(field, std::string("expected an array of numbers, got ") + v.type_name());
  std::vector<double> out;
  for (size_t i = 0; i < v.size(); ++i)
    out.push_back(finite_number(v[i], ctx, field + "[" + std::to_string(i) + "]"));
  return out;
}

const char* role_noun(SpectrumRole role) {
  switch (role) {
    case SpectrumRole::kReflectance: return "a reflectance";
    case SpectrumRole::kEmission: return "an emission spectrum";
    case SpectrumRole::kEta: return "eta";
    case SpectrumRole::kExtinction: return "k";
    case SpectrumRole::kTransmittance: return "a transmittance";
  }
  return "a spectrum";
}

// Range check of a finished spectrum against what its role allows.
void check_range(const Spectrum& s, SpectrumRole role, const JsonContext& ctx, const std::string& field) {
  const auto& wl = s.wavelengths();
  const auto& v = s.values();
  for (size_t i = 0; i < v.size(); ++i) {
    std::string where = wl.empty() ? std::string() : " at " + fmt(wl[i]) + " nm";
    if (!std::isfinite(v[i])) ctx.fail(field, "value" + where + " is not finite");
    if (std::fabs(v[i]) > kMaxSpectralValue)
      ctx.fail(field, "values must lie within +-" + fmt(kMaxSpectralValue) + ", got " + fmt(v[i]) + where);
    switch (role) {
      case SpectrumRole::kReflectance:
        if (v[i] < 0.0 || v[i] > 1.0)
          ctx.fail(field, "a reflectance must lie in [0, 1], got " + fmt(v[i]) + where);
        break;
      case SpectrumRole::kTransmittance:
        if (v[i] < 0.0 || v[i] > 1.0)
          ctx.fail(field, "a transmittance must lie in [0, 1], got " + fmt(v[i]) + where);
        break;
      case SpectrumRole::kEta:
        if (v[i] <= 0.0) ctx.fail(field, "eta must be > 0, got " + fmt(v[i]) + where);
        if (v[i] > kMaxIor) ctx.fail(field, "eta must be at most 1e+06, got " + fmt(v[i]) + where);
        break;
      case SpectrumRole::kExtinction:
        if (v[i] > kMaxIor) ctx.fail(field, "k must be at most 1e+06, got " + fmt(v[i]) + where);
        [[fallthrough]];
      case SpectrumRole::kEmission:
        if (v[i] < 0.0) ctx.fail(field, "must not be negative, got " + fmt(v[i]) + where);
        break;
    }
  }
}

Spectrum parse_spectrum_object(const json& v, SpectrumRole role, const JsonContext& ctx,
                               const std::string& field) {
  static const char* kKeys[] = {"blackbody", "rgb", "wavelengths", "values", "file", "column"};
  for (auto it = v.begin(); it != v.end(); ++it) {
    bool known = false;
    for (const char* k : kKeys) known |= it.key() == k;
    if (!known)
      ctx.fail(field + "." + printable_token(it.key()),
               "unknown key in a spectrum object (expected {\"blackbody\": K}, {\"rgb\": [r, g, b]}, "
               "{\"wavelengths\": [...], \"values\": [...]} or {\"file\": \"x.csv\"[, \"column\": n]})");
  }
  int forms = int(v.contains("blackbody")) + int(v.contains("rgb")) +
              int(v.contains("wavelengths") || v.contains("values")) + int(v.contains("file"));
  if (forms != 1)
    ctx.fail(field, forms == 0 ? "empty spectrum object (give blackbody, rgb, wavelengths+values or file)"
                               : "give only one of blackbody, rgb, wavelengths+values, file");
  if (v.contains("column") && !v.contains("file")) ctx.fail(field + ".column", "only allowed with \"file\"");

  if (v.contains("blackbody")) {
    double kelvin = finite_number(v["blackbody"], ctx, field + ".blackbody");
    if (kelvin <= 0.0) ctx.fail(field + ".blackbody", "temperature must be > 0 K, got " + fmt(kelvin));
    return blackbody_spectrum(kelvin);
  }
  if (v.contains("rgb")) {
    const std::string f = field + ".rgb";
    if (role == SpectrumRole::kEta || role == SpectrumRole::kExtinction)
      ctx.fail(f, "an RGB colour is not allowed for eta or k (give numbers, a table or a file)");
    std::vector<double> rgb = number_array(v["rgb"], ctx, f);
    if (rgb.size() != 3) ctx.fail(f, "expected 3 numbers, got " + std::to_string(rgb.size()));
    for (double c : rgb) {
      if (c < 0.0) ctx.fail(f, "components must not be negative, got " + fmt(c));
      if (role == SpectrumRole::kReflectance && c > 1.0)
        ctx.fail(f, "reflectance components must lie in [0, 1], got " + fmt(c));
      if (role == SpectrumRole::kTransmittance && c > 1.0)
        ctx.fail(f, "transmittance components must lie in [0, 1], got " + fmt(c));
    }
    Vec3d c{rgb[0], rgb[1], rgb[2]};
    return role == SpectrumRole::kEmission ? rgb_illuminant_spectrum(c) : rgb_reflectance_spectrum(c);
  }
  if (v.contains("file")) {
    const std::string f = field + ".file";
    if (!v["file"].is_string())
      ctx.fail(f, std::string("expected a file name, got ") + v["file"].type_name());
    int column = 1;
    if (v.contains("column")) {
      const json& c = v["column"];
      if (!c.is_number_integer() || c.get<long long>() < 1)
        ctx.fail(field + ".column", "expected an integer >= 1 (1 = first column after the wavelength)");
      column = int(c.get<long long>());
    }
    std::filesystem::path p = v["file"].get<std::string>();
    if (p.is_relative()) p = ctx.base_dir / p;
    if (ctx.files) ctx.files->push_back(p);
    try {
      return load_spectrum_csv(p, column, QuoteFileText::kNo);  // never quote what a scene points at
    } catch (const InputError& e) {
      ctx.fail(f, e.what());
    }
  }
  // wavelengths + values
  if (!v.contains("wavelengths"))
    ctx.fail(field + ".wavelengths", "missing (\"values\" needs \"wavelengths\")");
  if (!v.contains("values")) ctx.fail(field + ".values", "missing (\"wavelengths\" needs \"values\")");
  std::vector<double> wl = number_array(v["wavelengths"], ctx, field + ".wavelengths");
  std::vector<double> vals = number_array(v["values"], ctx, field + ".values");
  if (wl.size() != vals.size())
    ctx.fail(field,
             std::to_string(wl.size()) + " wavelengths but " + std::to_string(vals.size()) + " values");
  if (wl.size() < 2) ctx.fail(field + ".wavelengths", "a table needs at least 2 samples");
  for (size_t i = 0; i < wl.size(); ++i) {
    if (wl[i] <= 0.0 || wl[i] > kMaxWavelengthNm)
      ctx.fail(field + ".wavelengths", "wavelengths must be > 0 nm and at most 1e+06 nm, got " + fmt(wl[i]));
    if (i > 0 && !(wl[i] > wl[i - 1]))
      ctx.fail(field + ".wavelengths", "must be strictly increasing (" + fmt(wl[i - 1]) + " then " +
                                           fmt(wl[i]) + " at index " + std::to_string(i) + ")");
  }
  try {
    return Spectrum::tabulated(std::move(wl), std::move(vals));
  } catch (const InputError& e) {
    ctx.fail(field, e.what());
  }
}

// ---- the parameters of one STOKES_material object -------------------------------------------
class Params {
 public:
  Params(const json& obj, const JsonContext& ctx, std::string prefix)
      : obj_(obj), ctx_(ctx), prefix_(std::move(prefix)) {}

  std::string field(const std::string& key) const { return prefix_ + "." + key; }
  const std::string& prefix() const { return prefix_; }
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    ctx_.fail(field(key), problem);
  }
  void warn(const std::string& key, const std::string& what) const {
    ctx_.warn(key.empty() ? prefix_ : field(key), what);
  }
  bool has(const char* key) const { return obj_.contains(key); }
  const json& required(const char* key, const std::string& why = "") const {
    if (!has(key)) fail(key, "missing required parameter" + (why.empty() ? "" : " (" + why + ")"));
    return obj_[key];
  }
  double number(const char* key, double fallback) const {
    return has(key) ? finite_number(obj_[key], ctx_, field(key)) : fallback;
  }
  double required_number(const char* key, const std::string& why = "") const {
    return finite_number(required(key, why), ctx_, field(key));
  }
  double required_angle(const char* key, const std::string& why = "") const {
    return angle_deg(required(key, why), ctx_, field(key));
  }
  // A direction [x, y, z]: three finite numbers, not all zero; returned normalised.
  glm::vec3 direction(const char* key, const std::string& why = "") const {
    std::vector<double> v = number_array(required(key, why), ctx_, field(key));
    if (v.size() != 3) fail(key, "expected 3 numbers [x, y, z], got " + std::to_string(v.size()));
    const double len = std::hypot(v[0], std::hypot(v[1], v[2]));
    if (!(len > 0.0) || !std::isfinite(len)) fail(key, "must not be the zero vector");
    return glm::vec3(float(v[0] / len), float(v[1] / len), float(v[2] / len));
  }
  bool boolean(const char* key, bool fallback) const {
    if (!has(key)) return fallback;
    if (!obj_[key].is_boolean())
      fail(key, std::string("expected true or false, got ") + obj_[key].type_name());
    return obj_[key].get<bool>();
  }
  std::string string(const char* key) const {
    const json& v = required(key);
    if (!v.is_string()) fail(key, std::string("expected a string, got ") + v.type_name());
    return v.get<std::string>();
  }
  Spectrum spectrum(const char* key, SpectrumRole role, const std::string& why = "") const {
    return parse_spectrum_value(required(key, why), role, ctx_, field(key));
  }
  // GGX alpha in [0, 1], default 0.
  double roughness() const {
    double r = number("roughness", 0.0);
    if (r < 0.0 || r > 1.0) fail("roughness", "must lie in [0, 1] (GGX alpha), got " + fmt(r));
    return r;
  }
  // Calls f(); an InputError it throws (a named-data lookup) is re-thrown naming `key`.
  template <class F>
  auto lookup(const char* key, F f) const -> decltype(f()) {
    try {
      return f();
    } catch (const InputError& e) {
      fail(key, e.what());
    }
  }
  const JsonContext& ctx() const { return ctx_; }

 private:
  const json& obj_;
  const JsonContext& ctx_;
  std::string prefix_;
};

// A non-negative integer of a textureInfo object (an index, a texCoord).
int texture_integer(const json& v, const JsonContext& ctx, const std::string& field) {
  if (!v.is_number_integer()) ctx.fail(field, std::string("expected a non-negative integer, got ") + v.dump());
  if (!v.is_number_unsigned() && v.get<long long>() < 0) ctx.fail(field, "must not be negative, got " + v.dump());
  if (v.get<unsigned long long>() > 2147483647ull) ctx.fail(field, v.dump() + " is out of range");
  return int(v.get<long long>());
}

// A texture parameter `key` in glTF's textureInfo form, {"index": N, "texCoord": k,
// "extensions": {"KHR_texture_transform": {...}}}: checked here, resolved by the loader
// (JsonContext::texture) into *texture and *sampling; nothing when the key is absent.
void texture_param(const Params& p, const char* key, int* texture, TextureSampling* sampling) {
  if (!p.has(key)) return;
  const json& v = p.required(key);
  const JsonContext& ctx = p.ctx();
  const std::string f = p.field(key);
  if (!v.is_object())
    ctx.fail(f, std::string("expected a textureInfo object {\"index\": N[, \"texCoord\": k]}, got ") + v.type_name());
  for (auto it = v.begin(); it != v.end(); ++it)
    if (it.key() != "index" && it.key() != "texCoord" && it.key() != "extensions" && it.key() != "extras")
      ctx.fail(f + "." + printable_token(it.key()),
               "unknown key in a textureInfo object (known: index, texCoord, extensions, extras)");
  if (!v.contains("index")) ctx.fail(f + ".index", "missing (the index of a glTF texture)");
  texture_integer(v["index"], ctx, f + ".index");
  if (v.contains("texCoord")) texture_integer(v["texCoord"], ctx, f + ".texCoord");
  if (v.contains("extensions")) {
    const json& e = v["extensions"];
    if (!e.is_object()) ctx.fail(f + ".extensions", std::string("expected a JSON object, got ") + e.type_name());
    if (e.contains("KHR_texture_transform")) {
      const std::string tf = f + ".extensions.KHR_texture_transform";
      const json& t = e["KHR_texture_transform"];
      if (!t.is_object()) ctx.fail(tf, std::string("expected a JSON object, got ") + t.type_name());
      for (const char* k : {"offset", "scale"})
        if (t.contains(k) && number_array(t[k], ctx, tf + "." + k).size() != 2)
          ctx.fail(tf + "." + k, "expected 2 numbers");
      if (t.contains("rotation")) finite_number(t["rotation"], ctx, tf + ".rotation");
      if (t.contains("texCoord")) texture_integer(t["texCoord"], ctx, tf + ".texCoord");
    }
  }
  if (!ctx.texture) ctx.fail(f, "textures are not available here");
  *texture = ctx.texture(v, f, sampling);
}

// ---- one function per material type ---------------------------------------------------------
void parse_diffuse(const Params& p, Material& m) {
  m.type = MaterialType::kDiffuse;
  m.reflectance = p.spectrum("reflectance", SpectrumRole::kReflectance);
  texture_param(p, "reflectance_texture", &m.reflectance_texture, &m.reflectance_sampling);
}

void parse_conductor(const Params& p, Material& m) {
  m.type = MaterialType::kConductor;
  const bool metal = p.has("metal"), eta = p.has("eta"), k = p.has("k");
  if (metal && (eta || k)) p.fail(eta ? "eta" : "k", "give either \"metal\" or \"eta\" and \"k\", not both");
  if (metal) {
    const std::string name = p.string("metal");
    ComplexIor ior = p.lookup("metal", [&] { return named_metal(name); });
    m.eta = ior.eta;
    m.k = ior.k;
  } else if (eta || k) {
    m.eta = p.spectrum("eta", SpectrumRole::kEta, "\"eta\" and \"k\" go together");
    m.k = p.spectrum("k", SpectrumRole::kExtinction, "\"eta\" and \"k\" go together");
  } else {
    p.required("metal", "a conductor needs \"metal\", or \"eta\" and \"k\"");
  }
  m.roughness = p.roughness();
  texture_param(p, "roughness_texture", &m.roughness_texture, &m.roughness_sampling);
}

void parse_dielectric(const Params& p, Material& m) {
  m.type = MaterialType::kDielectric;
  const int given = int(p.has("ior")) + int(p.has("glass")) + int(p.has("sellmeier"));
  if (given > 1)
    p.fail(p.has("sellmeier") ? "sellmeier" : "glass", "give only one of \"ior\", \"glass\", \"sellmeier\"");
  if (given == 0) p.required("ior", "a dielectric needs \"ior\", \"glass\" or \"sellmeier\"");
  if (p.has("ior")) {
    m.ior_model = IorModel::kConstant;
    m.ior = p.number("ior", 1.5);
    if (m.ior <= 0.0) p.fail("ior", "must be > 0, got " + fmt(m.ior));
    if (m.ior > kMaxIor) p.fail("ior", "must be at most 1e+06, got " + fmt(m.ior));
  } else {
    m.ior_model = IorModel::kSellmeier;
    if (p.has("glass")) {
      const std::string name = p.string("glass");
      m.sellmeier = p.lookup("glass", [&] { return named_glass(name); });
    } else {
      std::vector<double> c = number_array(p.required("sellmeier"), p.ctx(), p.field("sellmeier"));
      if (c.size() != 6)
        p.fail("sellmeier", "expected 6 numbers [B1, C1, B2, C2, B3, C3], got " + std::to_string(c.size()));
      for (int i = 0; i < 3; ++i) {
        m.sellmeier.B[i] = c[2 * i];
        m.sellmeier.C[i] = c[2 * i + 1];
        if (m.sellmeier.C[i] < 0.0) p.fail("sellmeier", "C" + std::to_string(i + 1) + " must be >= 0 (µm²)");
      }
      for (int i = 0; i < 3; ++i) {
        double pole_nm = 1000.0 * std::sqrt(m.sellmeier.C[i]);
        if (m.sellmeier.B[i] != 0.0 && pole_nm >= kSellmeierCheckLo && pole_nm <= kSellmeierCheckHi)
          p.fail("sellmeier", "C" + std::to_string(i + 1) + " puts a resonance at " + fmt(pole_nm) +
                                  " nm, inside " + fmt(kSellmeierCheckLo) + "-" + fmt(kSellmeierCheckHi) +
                                  " nm");
      }
      for (double lambda = kSellmeierCheckLo; lambda <= kSellmeierCheckHi; lambda += 1.0) {
        double n = m.sellmeier.ior(lambda);
        if (!std::isfinite(n) || n <= 0.0)
          p.fail("sellmeier", "gives no real, positive index of refraction at " + fmt(lambda) + " nm");
        if (n > kMaxIor) p.fail("sellmeier", "gives an index of refraction above 1e+06 at " + fmt(lambda) + " nm");
      }
    }
    m.ior = m.sellmeier.ior(kLambdaD);
  }
  m.roughness = p.roughness();
  texture_param(p, "roughness_texture", &m.roughness_texture, &m.roughness_sampling);
}

void parse_emitter(const Params& p, Material& m) {
  m.type = MaterialType::kEmitter;
  m.reflectance = Spectrum::constant(0.0);
  Spectrum s = p.spectrum("spectrum", SpectrumRole::kEmission);
  double radiance = p.number("radiance", 1.0);
  if (radiance < 0.0) p.fail("radiance", "must not be negative, got " + fmt(radiance));
  if (radiance > kMaxSpectralValue)
    p.fail("radiance", "must be at most " + fmt(kMaxSpectralValue) + ", got " + fmt(radiance));
  if (s.max_value() * radiance > kMaxSpectralValue)
    p.fail("radiance", "radiance x spectrum reaches " + fmt(s.max_value() * radiance) + ", more than " +
                           fmt(kMaxSpectralValue));
  m.emission = s.scaled(radiance);
  m.emissive = m.emission.max_value() > 0.0;
  m.two_sided = p.boolean("two_sided", false);
}

// ---- shared by the sheets and the camera filters ------------------------------------------
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

// `transmittance`: a spectrum in [0, 1]; 1 when absent and not required.
Spectrum transmittance(const Params& p, bool required) {
  if (!required && !p.has("transmittance")) return Spectrum::constant(1.0);
  return p.spectrum("transmittance", SpectrumRole::kTransmittance);
}

// `extinction_ratio` >= 1 (open/closed intensities); absent: 0, an ideal polariser.
double extinction_ratio(const Params& p) {
  if (!p.has("extinction_ratio")) return 0.0;
  const double e = p.number("extinction_ratio", 0.0);
  if (e < 1.0)
    p.fail("extinction_ratio",
           "must be >= 1 (open/closed intensity ratio; omit it for an ideal polariser), got " + fmt(e));
  return e;
}

// `retardance_deg` [+ `wavelength`] or `waves` + `wavelength`: (radians, wavelength in nm or 0).
void retardance(const Params& p, double* rad, double* wavelength) {
  const bool deg = p.has("retardance_deg"), waves = p.has("waves");
  if (deg && waves)
    p.fail("waves", "give either \"retardance_deg\" or \"waves\" (with \"wavelength\"), not both");
  if (!deg && !waves)
    p.required("retardance_deg", "a retarder needs \"retardance_deg\", or \"waves\" and \"wavelength\"");
  *wavelength = 0.0;
  if (waves || p.has("wavelength")) {
    *wavelength = p.required_number("wavelength", "\"waves\" need the wavelength in nm they are counted at");
    if (*wavelength <= 0.0 || *wavelength > kMaxWavelengthNm)
      p.fail("wavelength", "must be > 0 nm and at most 1e+06 nm, got " + fmt(*wavelength));
  }
  const char* key = deg ? "retardance_deg" : "waves";
  const double given = p.required_number(key);
  *rad = deg ? given * kDegree : 2.0 * kPi * given;
  if (!std::isfinite(*rad) || std::fabs(*rad) > kMaxAngleDeg * kDegree)
    p.fail(key, "the retardance must lie within +-1e+06 degrees (2778 waves), got " + fmt(given) +
                    (deg ? " degrees" : " waves"));
}

// ---- sheets: thin two-sided materials a ray passes straight through -----------------------
void parse_polarizer(const Params& p, Material& m) {
  m.type = MaterialType::kPolarizer;
  m.axis = p.direction("axis", "the world-space transmission axis [x, y, z]");
  m.transmittance = transmittance(p, false);
  m.extinction_ratio = extinction_ratio(p);
}

void parse_retarder(const Params& p, Material& m) {
  m.type = MaterialType::kRetarder;
  if (p.has("fast_axis") && p.has("axis")) p.fail("axis", "give \"fast_axis\" or \"axis\", not both");
  m.axis =
      p.has("axis") ? p.direction("axis") : p.direction("fast_axis", "the world-space fast axis [x, y, z]");
  retardance(p, &m.retardance_rad, &m.retardance_wavelength);
}

void parse_rotator(const Params& p, Material& m) {
  m.type = MaterialType::kRotator;
  m.rotation_rad = p.required_angle("angle_deg", "the rotation in degrees") * kDegree;
}

void parse_filter(const Params& p, Material& m) {
  m.type = MaterialType::kFilter;
  m.transmittance = transmittance(p, true);
}

// ---- fluorescent: Lambertian reflection plus re-radiation (spectra/reradiation.h) -----------
// The parametric form's keys; "donaldson" excludes all of them.
const char* const kParametricKeys[] = {"excitation", "emission", "yield", "reflectance", "grid"};
// The most wavelengths a parametric grid may have (the matrix holds their square).
constexpr double kMaxGridPoints = 1001;

WavelengthGrid wavelength_grid(const Params& p) {
  WavelengthGrid g;
  if (!p.has("grid")) return g;
  std::vector<double> v = number_array(p.required("grid"), p.ctx(), p.field("grid"));
  if (v.size() != 3)
    p.fail("grid", "expected 3 numbers [lo_nm, hi_nm, step_nm], got " + std::to_string(v.size()));
  g.lo_nm = v[0];
  g.hi_nm = v[1];
  g.step_nm = v[2];
  if (!(g.lo_nm > 0.0)) p.fail("grid", "lo_nm must be > 0, got " + fmt(g.lo_nm));
  if (!(g.hi_nm > g.lo_nm))
    p.fail("grid", "hi_nm must be greater than lo_nm, got [" + fmt(g.lo_nm) + ", " + fmt(g.hi_nm) + "]");
  if (!(g.step_nm > 0.0)) p.fail("grid", "step_nm must be > 0, got " + fmt(g.step_nm));
  if ((g.hi_nm - g.lo_nm) / g.step_nm + 1.0 > kMaxGridPoints)
    p.fail("grid", "at most " + fmt(kMaxGridPoints) + " wavelengths allowed, [" + fmt(g.lo_nm) + ", " +
                       fmt(g.hi_nm) + ", " + fmt(g.step_nm) + "] gives " +
                       fmt(std::floor((g.hi_nm - g.lo_nm) / g.step_nm) + 1.0));
  return g;
}

// Fails naming `key` when spectrum `s` is nowhere positive at the grid's wavelengths.
void require_positive_on_grid(const Params& p, const char* key, const Spectrum& s, const WavelengthGrid& g) {
  for (int k = 0;; ++k) {
    const double l = g.lo_nm + k * g.step_nm;
    if (l > g.hi_nm + 1e-9) break;
    if (s(l) > 0.0) return;
  }
  p.fail(key, "is nowhere positive on the wavelength grid " + fmt(g.lo_nm) + "-" + fmt(g.hi_nm) +
                  " nm (step " + fmt(g.step_nm) + " nm)");
}

ReradiationMatrix donaldson_matrix(const Params& p) {
  const std::string src = p.string("donaldson");
  if (src.empty()) p.fail("donaldson", "must not be empty");
  const std::string named_prefix = "bfc450:";
  if (src.compare(0, named_prefix.size(), named_prefix) == 0)
    return p.lookup("donaldson", [&] { return named_reradiation(src); });
  std::filesystem::path path = src;
  if (path.is_relative()) path = p.ctx().base_dir / path;
  if (p.ctx().files) p.ctx().files->push_back(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    p.fail("donaldson", path.string() + ": " +
                            (std::filesystem::exists(path, ec) ? "not a regular file" : "file not found") +
                            " (give a Donaldson matrix file, .csv or raw .BFC, relative to the scene file, "
                            "or a shipped measured material: " +
                            join(named_reradiation_names()) + ")");
  return p.lookup("donaldson",
                  [&] { return load_reradiation_file(path, kReradiationEnergyTolerance, QuoteFileText::kNo); });
}

ReradiationMatrix parametric_matrix(const Params& p) {
  const std::string why = "the parametric form needs \"excitation\", \"emission\" and \"yield\"";
  const Spectrum excitation = p.spectrum("excitation", SpectrumRole::kEmission, why);
  const Spectrum emission = p.spectrum("emission", SpectrumRole::kEmission, why);
  const double yield = p.required_number("yield", why);
  if (yield < 0.0 || yield > 1.0)
    p.fail("yield",
           "the quantum yield (photons emitted per photon absorbed) must lie in [0, 1], got " + fmt(yield));
  const Spectrum reflectance =
      p.has("reflectance") ? p.spectrum("reflectance", SpectrumRole::kReflectance) : Spectrum::constant(0.0);
  const WavelengthGrid grid = wavelength_grid(p);
  require_positive_on_grid(p, "excitation", excitation, grid);
  require_positive_on_grid(p, "emission", emission, grid);
  try {
    return parametric_reradiation(reflectance, excitation, emission, yield, grid);
  } catch (const InputError& e) {
    p.ctx().fail(p.prefix(), e.what());
  }
}

void parse_fluorescent(const Params& p, Material& m) {
  m.type = MaterialType::kFluorescent;
  const char* parametric = nullptr;
  for (const char* k : kParametricKeys)
    if (!parametric && p.has(k)) parametric = k;
  if (p.has("donaldson") && parametric)
    p.fail(parametric,
           "give either \"donaldson\" or the parametric \"excitation\", \"emission\", \"yield\" "
           "(with optional \"reflectance\", \"grid\"), not both");
  if (!p.has("donaldson") && !parametric)
    p.required("donaldson",
               "a fluorescent material needs \"donaldson\" (a Donaldson matrix file, .csv or .BFC, or "
               "\"bfc450:<NAME>\"), or \"excitation\", \"emission\" and \"yield\"");
  ReradiationMatrix r = parametric ? parametric_matrix(p) : donaldson_matrix(p);
  for (const std::string& w : r.warnings) p.warn(parametric ? "" : "donaldson", w);
  m.reflectance = p.lookup(parametric ? "grid" : "donaldson", [&] { return r.reflectance(); });
  m.reradiation = std::make_shared<const ReradiationMatrix>(std::move(r));
  texture_param(p, "reflectance_texture", &m.reflectance_texture, &m.reflectance_sampling);
}

// ---- plastic: a dielectric coating over a Lambertian base (kernels/plastic.h) ----------------
void parse_plastic(const Params& p, Material& m) {
  m.type = MaterialType::kPlastic;
  m.reflectance = p.spectrum("reflectance", SpectrumRole::kReflectance, "the Lambertian base's reflectance");
  m.ior = p.number("ior", 1.5);
  if (m.ior < 1.0) p.fail("ior", "the coating's index must be >= 1 (the exterior is vacuum), got " + fmt(m.ior));
  if (m.ior > kMaxIor) p.fail("ior", "must be at most 1e+06, got " + fmt(m.ior));
  m.roughness = p.roughness();
  texture_param(p, "roughness_texture", &m.roughness_texture, &m.roughness_sampling);
  m.specular = p.number("specular", 1.0);
  if (m.specular < 0.0 || m.specular > 1.0)
    p.fail("specular", "must lie in [0, 1] (the scale of the coating's reflection), got " + fmt(m.specular));
  texture_param(p, "reflectance_texture", &m.reflectance_texture, &m.reflectance_sampling);
}

// Fails naming `prefix.key` for the first key of `obj` besides "type" that is not in `keys`.
void check_keys(const json& obj, const JsonContext& ctx, const std::string& prefix, const std::string& type,
                const std::vector<std::string>& keys) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (it.key() == "type") continue;
    bool known = false;
    for (const auto& k : keys) known |= it.key() == k;
    if (!known)
      ctx.fail(prefix + "." + printable_token(it.key()),
               "unknown parameter for type '" + printable_token(type) + "' (known: " + join(keys) + ")");
  }
}

struct TypeEntry {
  const char* name;
  std::vector<std::string> keys;  // parameters besides "type"
  void (*parse)(const Params&, Material&);
};

const std::vector<TypeEntry>& type_table() {
  static const std::vector<TypeEntry> table = {
      {"diffuse", {"reflectance", "reflectance_texture"}, parse_diffuse},
      {"conductor", {"metal", "eta", "k", "roughness", "roughness_texture"}, parse_conductor},
      {"dielectric", {"ior", "glass", "sellmeier", "roughness", "roughness_texture"}, parse_dielectric},
      {"emitter", {"spectrum", "radiance", "two_sided"}, parse_emitter},
      {"polarizer", {"axis", "transmittance", "extinction_ratio"}, parse_polarizer},
      {"retarder", {"fast_axis", "axis", "retardance_deg", "waves", "wavelength"}, parse_retarder},
      {"rotator", {"angle_deg"}, parse_rotator},
      {"filter", {"transmittance"}, parse_filter},
      {"fluorescent",
       {"donaldson", "excitation", "emission", "yield", "reflectance", "grid", "reflectance_texture"},
       parse_fluorescent},
      {"plastic", {"reflectance", "ior", "roughness", "specular", "reflectance_texture", "roughness_texture"},
       parse_plastic},
  };
  return table;
}

// ---- STOKES_camera filters: one function per element type -----------------------------------
// angle_deg: the element's axis from the image's horizontal axis, counter-clockwise as the
// viewer sees the image.
void parse_camera_polarizer(const Params& p, CameraFilter& f) {
  f.type = MaterialType::kPolarizer;
  f.angle_rad =
      p.required_angle("angle_deg", "the transmission axis, degrees from the image's horizontal") * kDegree;
  f.transmittance = transmittance(p, false);
  f.extinction_ratio = extinction_ratio(p);
}

void parse_camera_retarder(const Params& p, CameraFilter& f) {
  f.type = MaterialType::kRetarder;
  f.angle_rad =
      p.required_angle("angle_deg", "the fast axis, degrees from the image's horizontal") * kDegree;
  retardance(p, &f.retardance_rad, &f.retardance_wavelength);
}

void parse_camera_rotator(const Params& p, CameraFilter& f) {
  f.type = MaterialType::kRotator;
  f.rotation_rad = p.required_angle("angle_deg", "the rotation in degrees") * kDegree;
}

void parse_camera_filter(const Params& p, CameraFilter& f) {
  f.type = MaterialType::kFilter;
  f.transmittance = transmittance(p, true);
}

struct FilterEntry {
  const char* name;
  std::vector<std::string> keys;  // parameters besides "type"
  void (*parse)(const Params&, CameraFilter&);
};

const std::vector<FilterEntry>& filter_table() {
  static const std::vector<FilterEntry> table = {
      {"polarizer", {"angle_deg", "transmittance", "extinction_ratio"}, parse_camera_polarizer},
      {"retarder", {"retardance_deg", "waves", "wavelength", "angle_deg"}, parse_camera_retarder},
      {"rotator", {"angle_deg"}, parse_camera_rotator},
      {"filter", {"transmittance"}, parse_camera_filter},
  };
  return table;
}

}  // namespace

std::vector<std::string> stokes_material_type_names() {
  std::vector<std::string> names;
  for (const auto& t : type_table()) names.push_back(t.name);
  return names;
}

Spectrum parse_spectrum_value(const json& value, SpectrumRole role, const JsonContext& ctx,
                              const std::string& field) {
  Spectrum s;
  if (value.is_number()) {
    s = Spectrum::constant(finite_number(value, ctx, field));
  } else if (value.is_string()) {
    try {
      s = named_spectrum(value.get<std::string>());
    } catch (const InputError& e) {
      ctx.fail(field, e.what());
    }
  } else if (value.is_object()) {
    s = parse_spectrum_object(value, role, ctx, field);
  } else {
    ctx.fail(field,
             std::string("expected a spectrum for ") + role_noun(role) +
                 " (a number, a name, or an object with blackbody, rgb, wavelengths+values or file), got " +
                 value.type_name());
  }
  check_range(s, role, ctx, field);
  return s;
}

void parse_stokes_material(const json& ext, const JsonContext& ctx, Material& material) {
  const std::string prefix = "STOKES_material";
  if (!ext.is_object()) ctx.fail(prefix, std::string("expected a JSON object, got ") + ext.type_name());
  if (!ext.contains("type"))
    ctx.fail(prefix + ".type", "missing (one of: " + join(stokes_material_type_names()) + ")");
  if (!ext["type"].is_string())
    ctx.fail(prefix + ".type", std::string("expected a string, got ") + ext["type"].type_name());
  const std::string type = ext["type"].get<std::string>();
  const TypeEntry* entry = nullptr;
  for (const auto& t : type_table())
    if (type == t.name) entry = &t;
  if (!entry)
    ctx.fail(prefix + ".type",
             "unknown material type '" + printable_token(type) + "' (known: " + join(stokes_material_type_names()) + ")");
  if (ext.contains("reflectance_texture") &&
      std::find(entry->keys.begin(), entry->keys.end(), "reflectance_texture") == entry->keys.end())
    ctx.fail(prefix + ".reflectance_texture", "type '" + printable_token(type) +
                                                  "' takes no reflectance texture (reflectance_texture is a "
                                                  "parameter of diffuse, plastic and fluorescent)");
  check_keys(ext, ctx, prefix, type, entry->keys);
  Material m;
  m.name = material.name;
  entry->parse(Params(ext, ctx, prefix), m);
  material = std::move(m);
}

const char* stokes_material_axis_key(const json& ext) {
  if (!ext.is_object() || !ext.contains("type") || !ext["type"].is_string()) return nullptr;
  const std::string type = ext["type"].get<std::string>();
  if (type == "polarizer") return "axis";
  if (type == "retarder") return ext.contains("axis") ? "axis" : "fast_axis";
  return nullptr;
}

std::vector<CameraFilter> parse_stokes_camera(const json& ext, const JsonContext& ctx) {
  const std::string prefix = "STOKES_camera";
  if (!ext.is_object()) ctx.fail(prefix, std::string("expected a JSON object, got ") + ext.type_name());
  for (auto it = ext.begin(); it != ext.end(); ++it)
    if (it.key() != "filters") ctx.fail(prefix + "." + printable_token(it.key()), "unknown parameter (known: filters)");
  std::vector<CameraFilter> filters;
  if (!ext.contains("filters")) return filters;
  const json& list = ext["filters"];
  if (!list.is_array())
    ctx.fail(prefix + ".filters",
             std::string("expected an array of filters (from the scene toward the sensor), got ") +
                 list.type_name());
  std::vector<std::string> names;
  for (const auto& t : filter_table()) names.push_back(t.name);
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string at = prefix + ".filters[" + std::to_string(i) + "]";
    const json& el = list[i];
    if (!el.is_object()) ctx.fail(at, std::string("expected a JSON object, got ") + el.type_name());
    if (!el.contains("type")) ctx.fail(at + ".type", "missing (one of: " + join(names) + ")");
    if (!el["type"].is_string())
      ctx.fail(at + ".type", std::string("expected a string, got ") + el["type"].type_name());
    const std::string type = el["type"].get<std::string>();
    const FilterEntry* entry = nullptr;
    for (const auto& t : filter_table())
      if (type == t.name) entry = &t;
    if (!entry) ctx.fail(at + ".type", "unknown filter type '" + printable_token(type) + "' (known: " + join(names) + ")");
    check_keys(el, ctx, at, type, entry->keys);
    CameraFilter f;
    entry->parse(Params(el, ctx, at), f);
    filters.push_back(std::move(f));
  }
  return filters;
}

Spectrum parse_stokes_environment(const json& ext, const JsonContext& ctx) {
  const std::string prefix = "STOKES_environment";
  if (!ext.is_object()) ctx.fail(prefix, std::string("expected a JSON object, got ") + ext.type_name());
  for (auto it = ext.begin(); it != ext.end(); ++it)
    if (it.key() != "spectrum" && it.key() != "radiance")
      ctx.fail(prefix + "." + printable_token(it.key()), "unknown parameter (known: spectrum, radiance)");
  Params p(ext, ctx, prefix);
  Spectrum s = p.spectrum("spectrum", SpectrumRole::kEmission);
  double radiance = p.number("radiance", 1.0);
  if (radiance < 0.0) p.fail("radiance", "must not be negative, got " + fmt(radiance));
  if (radiance > kMaxSpectralValue)
    p.fail("radiance", "must be at most " + fmt(kMaxSpectralValue) + ", got " + fmt(radiance));
  if (s.max_value() * radiance > kMaxSpectralValue)
    p.fail("radiance", "radiance x spectrum reaches " + fmt(s.max_value() * radiance) + ", more than " +
                           fmt(kMaxSpectralValue));
  return s.scaled(radiance);
}

}  // namespace stokes

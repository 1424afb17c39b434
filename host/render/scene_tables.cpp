#include "render/scene_tables.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "render/environment_tables.h"
#include "render/fluorescence_tables.h"
#include "render/plastic_tables.h"
#include "spectra/colour.h"

namespace stokes {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A plastic with a roughness texture: its coating's albedo tables at this many alphas.
constexpr int kPlasticRoughnessLevels = 9;

int add_spectrum(std::vector<float>& table, const Spectrum& s) {
  const int row = (int)(table.size() / SPECTRUM_SAMPLES);
  for (int i = 0; i < SPECTRUM_SAMPLES; ++i) table.push_back((float)s(SPECTRUM_LAMBDA_MIN + i));
  return row;
}

// ∫ s dλ over the rendered range, the table's own piecewise-linear form.
double table_integral(const std::vector<float>& table, int row) {
  double sum = 0.0;
  const float* r = &table[(size_t)row * SPECTRUM_SAMPLES];
  for (int i = 0; i + 1 < SPECTRUM_SAMPLES; ++i) sum += 0.5 * (r[i] + r[i + 1]);
  return sum;
}

}  // namespace

SceneTables build_scene_tables(const Scene& scene) {
  static_assert(sizeof(DeviceMaterial) == 164, "DeviceMaterial must match the kernels' layout");
  static_assert(sizeof(DeviceLight) == 64, "DeviceLight must match the kernels' layout");
  SceneTables t;
  const CieObserver& cie = cie1931();
  add_spectrum(t.spectra, cie.x);
  add_spectrum(t.spectra, cie.y);
  add_spectrum(t.spectra, cie.z);

  t.textures = build_texture_tables(scene);  // render/texture_tables.h
  for (const Material& m : scene.materials) {
    DeviceMaterial d{};
    d.reflectance = d.eta = d.k = d.emission = SPECTRUM_NONE;
    d.base_texture = t.textures.material_texture[t.materials.size()];
    d.emission_texture = t.textures.material_emission[t.materials.size()];
    d.normal_texture = t.textures.material_normal[t.materials.size()];
    d.reflectance_texture = t.textures.material_reflectance[t.materials.size()];
    d.roughness_texture = t.textures.material_roughness[t.materials.size()];  // kernels/material_textures.h
    d.metal_twin = -1;
    d.alpha = (float)m.base_color_factor[3];
    d.alpha_cutoff = (float)m.alpha_cutoff;
    if (m.alpha_mask) {
      d.flags |= MATERIAL_FLAG_ALPHA_MASK;
      ++t.alpha_masked;
    }
    switch (m.type) {
      case MaterialType::kDiffuse:
        d.type = MATERIAL_DIFFUSE;
        d.reflectance = add_spectrum(t.spectra, m.reflectance);
        break;
      case MaterialType::kConductor:
        d.type = MATERIAL_CONDUCTOR;
        d.eta = add_spectrum(t.spectra, m.eta);
        d.k = add_spectrum(t.spectra, m.k);
        break;
      case MaterialType::kDielectric:
        d.type = MATERIAL_DIELECTRIC;
        d.ior = (float)m.ior;
        if (m.ior_model == IorModel::kSellmeier) {
          d.flags |= MATERIAL_FLAG_SELLMEIER;
          for (int i = 0; i < 3; ++i) {
            d.sellmeier_b[i] = (float)m.sellmeier.B[i];
            d.sellmeier_c[i] = (float)m.sellmeier.C[i];
          }
        }
        break;
      case MaterialType::kEmitter:
        d.type = MATERIAL_EMITTER;
        break;
      case MaterialType::kFluorescent:
        if (!m.reradiation)
          throw InputError(scene.source + ": fluorescent material '" + m.name + "' has no re-radiation matrix");
        d.type = MATERIAL_FLUORESCENT;
        d.reflectance = add_spectrum(t.spectra, m.reradiation->reflectance());
        t.has_fluorescent = true;
        break;
      case MaterialType::kPlastic: {
        d.type = MATERIAL_PLASTIC;
        d.reflectance = add_spectrum(t.spectra, m.reflectance);
        d.ior = (float)m.ior;
        d.plastic_specular = (float)m.specular;
        const PlasticCoating c = plastic_coating(m.ior, m.roughness, SPECTRUM_SAMPLES);
        d.plastic_fdr = (float)c.fdr;
        d.plastic_albedo = SPECTRUM_NONE;
        if (!c.albedo.empty()) {  // E(μ) as a table row, sample i at μ = i / (SPECTRUM_SAMPLES − 1)
          d.plastic_albedo = (int)(t.spectra.size() / SPECTRUM_SAMPLES);
          for (double e : c.albedo) t.spectra.push_back((float)e);
        }
        if (d.roughness_texture >= 0 && m.roughness >= kPlasticSmoothAlpha) {
          // a roughness texture: the albedo at kPlasticRoughnessLevels alphas, roughness × l /
          // (levels − 1) (level 0 smooth: its row unread), then a row of their Fdr (entry l)
          d.plastic_levels = kPlasticRoughnessLevels;
          d.plastic_albedo = (int)(t.spectra.size() / SPECTRUM_SAMPLES);
          std::vector<float> fdr(SPECTRUM_SAMPLES, 0.0f);
          for (int l = 0; l < kPlasticRoughnessLevels; ++l) {
            const double alpha = m.roughness * l / (kPlasticRoughnessLevels - 1);
            const PlasticCoating cl = plastic_coating(m.ior, alpha, SPECTRUM_SAMPLES);
            for (int i = 0; i < SPECTRUM_SAMPLES; ++i)
              t.spectra.push_back(cl.albedo.empty() ? 0.0f : (float)cl.albedo[i]);
            fdr[l] = (float)cl.fdr;
          }
          t.spectra.insert(t.spectra.end(), fdr.begin(), fdr.end());
        }
        t.has_polarising = true;
        break;
      }
      case MaterialType::kPolarizer:
      case MaterialType::kRetarder:
      case MaterialType::kRotator:
      case MaterialType::kFilter:
        d.type = MATERIAL_POLARIZER + ((uint32_t)m.type - (uint32_t)MaterialType::kPolarizer);
        d.reflectance = add_spectrum(t.spectra, m.transmittance);
        for (int i = 0; i < 3; ++i) d.axis[i] = m.axis[i];
        d.extinction = (float)m.extinction_ratio;
        d.retardance = (float)m.retardance_rad;
        d.retardance_lambda = (float)m.retardance_wavelength;
        d.rotation = (float)m.rotation_rad;
        t.has_polarising = t.has_polarising || m.type != MaterialType::kFilter;
        t.has_sheets = true;
        break;
    }
    if (m.type == MaterialType::kConductor || m.type == MaterialType::kDielectric) t.has_polarising = true;
    d.roughness = (float)m.roughness;
    if (d.roughness_texture >= 0 && m.roughness_perceptual) d.flags |= MATERIAL_FLAG_ROUGHNESS_PERCEPTUAL;
    if (m.type == MaterialType::kConductor && m.metal_from_base_color && d.base_texture >= 0)
      d.flags |= MATERIAL_FLAG_BASE_METAL;  // a glTF metal's colour (material_textures.h)
    d.metallic = (float)m.metallic_factor;
    if (m.emissive) d.emission = add_spectrum(t.spectra, m.emission);
    if (m.two_sided) d.flags |= MATERIAL_FLAG_TWO_SIDED;
    t.materials.push_back(d);
  }
  // glTF metals with a metallic texture: their diffuse variants, after the scene's materials,
  // where metallic × B < 0.5 (kernels/material_textures.h)
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    if (!m.metallic_texture || m.type != MaterialType::kConductor || t.materials[i].roughness_texture < 0) continue;
    DeviceMaterial d = t.materials[i];
    d.type = MATERIAL_DIFFUSE;
    d.flags &= ~MATERIAL_FLAG_BASE_METAL;
    d.reflectance = add_spectrum(t.spectra, m.reflectance);
    d.eta = d.k = SPECTRUM_NONE;
    t.materials[i].metal_twin = (int)t.materials.size();
    t.materials.push_back(d);
  }
  for (const CameraFilter& f : scene.camera.filters) {
    DeviceMaterial d{};
    d.reflectance = d.eta = d.k = d.emission = SPECTRUM_NONE;
    d.base_texture = -1;
    d.emission_texture = -1;
    d.normal_texture = -1;
    d.reflectance_texture = -1;
    d.roughness_texture = d.metal_twin = -1;
    d.type = MATERIAL_POLARIZER + ((uint32_t)f.type - (uint32_t)MaterialType::kPolarizer);
    d.reflectance = add_spectrum(t.spectra, f.transmittance);
    d.extinction = (float)f.extinction_ratio;
    d.retardance = (float)f.retardance_rad;
    d.retardance_lambda = (float)f.retardance_wavelength;
    d.rotation = (float)f.rotation_rad;
    d.filter_angle = (float)f.angle_rad;
    t.has_polarising = t.has_polarising || f.type != MaterialType::kFilter;
    t.camera_filters.push_back(d);
  }
  t.warnings.insert(t.warnings.end(), t.textures.warnings.begin(), t.textures.warnings.end());

  // scene bounding sphere (for directional and environment light power)
  const Bounds3 b = scene.bounds();
  if (!b.empty()) {
    const glm::vec3 c = 0.5f * (b.lo + b.hi);
    t.scene_sphere = glm::vec4(c, std::max(0.5f * glm::length(b.hi - b.lo), 1e-3f));
  }
  const double R = t.scene_sphere.w;

  std::vector<double> power;
  t.prim_light.assign(scene.triangles.size(), -1);
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& tri = scene.triangles[i];
    if (tri.material >= scene.materials.size())
      throw InputError(scene.source + ": triangle " + std::to_string(i) + " refers to material " +
                       std::to_string(tri.material) + " of " + std::to_string(scene.materials.size()));
    const Material& m = scene.materials[tri.material];
    if (!m.emissive) continue;
    const glm::vec3 &p0 = scene.positions[tri.v[0]], &p1 = scene.positions[tri.v[1]], &p2 = scene.positions[tri.v[2]];
    const double area = 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
    if (!(area > 0.0)) continue;  // degenerate: the BVH drops it too
    DeviceLight l{};
    l.type = LIGHT_TRIANGLE;
    l.spectrum = t.materials[tri.material].emission;
    l.prim = (int)i;
    l.flags = m.two_sided ? MATERIAL_FLAG_TWO_SIDED : 0u;
    l.area = (float)area;
    const glm::dvec3 n = glm::normalize(glm::cross(glm::dvec3(p1 - p0), glm::dvec3(p2 - p0)));
    for (int k = 0; k < 3; ++k) l.dir[k] = (float)n[k];
    l.texture = t.materials[tri.material].emission_texture;
    t.prim_light[i] = (int)t.lights.size();
    t.lights.push_back(l);
    power.push_back(kPi * area * table_integral(t.spectra, l.spectrum) * (m.two_sided ? 2.0 : 1.0) *
                    (l.texture >= 0 ? emission_texture_mean(scene, tri) : 1.0));
  }
  for (const PunctualLight& p : scene.lights) {
    DeviceLight l{};
    l.spectrum = add_spectrum(t.spectra, p.emission);
    for (int k = 0; k < 3; ++k) {
      l.pos[k] = p.position[k];
      l.dir[k] = p.direction[k];
    }
    const double integral = table_integral(t.spectra, l.spectrum);
    switch (p.type) {
      case LightType::kPoint:
        l.type = LIGHT_POINT;
        power.push_back(4.0 * kPi * integral);
        break;
      case LightType::kSpot:
        l.type = LIGHT_SPOT;
        l.cos_inner = std::cos(p.inner_cone);
        l.cos_outer = std::cos(p.outer_cone);
        power.push_back(2.0 * kPi * (1.0 - 0.5 * (l.cos_inner + l.cos_outer)) * integral);
        break;
      case LightType::kDirectional:
        l.type = LIGHT_DIRECTIONAL;
        power.push_back(kPi * R * R * integral);
        break;
    }
    t.lights.push_back(l);
  }
  if (scene.environment) {
    DeviceLight l{};
    l.type = LIGHT_ENVIRONMENT;
    l.spectrum = add_spectrum(t.spectra, *scene.environment);
    if (scene.environment_image && scene.environment_image->sky)  // render/environment_tables.h
      l = add_environment_sky(*scene.environment_image, add_spectrum(t.spectra, scene.environment_image->sky->sky_spectrum()),
                              l.spectrum, t.spectra);
    else if (scene.environment_image)  // *scene.environment is its mean
      l = add_environment_image(*scene.environment_image, add_spectrum(t.spectra, named_spectrum("D65")), l.spectrum,
                                t.spectra);
    t.environment_light = (int)t.lights.size();
    t.lights.push_back(l);
    power.push_back(4.0 * kPi * kPi * R * R * table_integral(t.spectra, l.spectrum));
    if (l.type == LIGHT_ENVIRONMENT_SKY) {
      const SkyModel& sky = *scene.environment_image->sky;
      if (sky.sun_radiance > 0.0) {  // the sun disc, a light of its own
        const DeviceLight sun = environment_sun_light(l, add_spectrum(t.spectra, sky.sun_spectrum()), (int)t.lights.size(),
                                                      sky.sun_angular_radius_rad, t.spectra);
        t.lights.push_back(sun);
        power.push_back(kPi * R * R * 2.0 * kPi * (double)sun.area * table_integral(t.spectra, sun.spectrum));
      }
      if (sky.dolp_max > 0.0) {
        // a polarised light: every camera path starts in the polarised state (an identity
        // filter in front of the sensor), so that the sky's Stokes vector reaches the rows
        DeviceMaterial id{};
        id.type = MATERIAL_FILTER;
        id.reflectance = add_spectrum(t.spectra, Spectrum::constant(1.0));
        id.eta = id.k = id.emission = SPECTRUM_NONE;
        id.roughness_texture = id.metal_twin = -1;
        t.camera_filters.push_back(id);
        t.has_polarising = true;
      }
    }
  }
  double total = 0.0;
  for (double p : power) total += p;

  // the fluorescent materials, now that the scene's light spectrum is known
  if (t.has_fluorescent) {
    CellSpectrum light_cells(SPECTRUM_SAMPLES - 1, 0.0);
    for (size_t i = 0; i < t.lights.size(); ++i) {
      const double integral = table_integral(t.spectra, t.lights[i].spectrum);
      if (!(integral > 0.0) || !(power[i] > 0.0)) continue;
      const float* row = &t.spectra[(size_t)t.lights[i].spectrum * SPECTRUM_SAMPLES];
      for (int k = 0; k + 1 < SPECTRUM_SAMPLES; ++k)
        light_cells[k] += power[i] / integral * 0.5 * (row[k] + row[k + 1]);
    }
    double peak = 0.0;
    for (double v : light_cells) peak = std::max(peak, v);
    for (double& v : light_cells) v = peak > 0.0 ? v / peak : 0.0;
    for (size_t i = 0; i < scene.materials.size(); ++i)
      if (scene.materials[i].type == MaterialType::kFluorescent)
        add_fluorescent_material(*scene.materials[i].reradiation, light_cells, t.materials[i], t.fluorescence,
                                 t.spectra);
  }
  t.total_power = total;
  double cdf = 0.0;
  for (size_t i = 0; i < t.lights.size(); ++i) {
    // power 0 lights are never chosen; with no power at all, choose uniformly
    const double pmf = total > 0.0 ? power[i] / total : 1.0 / t.lights.size();
    t.lights[i].pmf = (float)pmf;
    t.lights[i].cdf = (float)cdf;
    cdf += pmf;
  }
  return t;
}

}  // namespace stokes

#pragma once
// Small analytic test scenes built directly as Scene objects (no file): quads, boxes,
// flat-shaded spheres, and a helper that renders K passes and returns the per-pixel mean
// and standard error of the mean (each pass is an independent sample per pixel).
#include <cmath>
#include <vector>

#include "render/renderer.h"
#include "scene/scene.h"
#include "support/device_fixture.h"

namespace stokes::test {

inline uint32_t add_material(Scene& s, const Material& m) {
  s.materials.push_back(m);
  return (uint32_t)s.materials.size() - 1;
}

inline Material diffuse(double reflectance) {
  Material m;
  m.type = MaterialType::kDiffuse;
  m.reflectance = Spectrum::constant(reflectance);
  return m;
}

inline Material emitter(const Spectrum& radiance, bool two_sided = false) {
  Material m;
  m.type = MaterialType::kEmitter;
  m.emission = radiance;
  m.emissive = true;
  m.two_sided = two_sided;
  return m;
}

// Quad p0 p1 p2 p3 (counter-clockwise seen from the front), flat normals.
inline void add_quad(Scene& s, glm::vec3 p0, glm::vec3 p1, glm::vec3 p2, glm::vec3 p3, uint32_t material) {
  const uint32_t b = (uint32_t)s.positions.size();
  const glm::vec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
  for (const glm::vec3& p : {p0, p1, p2, p3}) {
    s.positions.push_back(p);
    s.normals.push_back(n);
    s.texcoords.push_back(glm::vec2(0.0f));
  }
  s.triangles.push_back({{b, b + 1, b + 2}, material});
  s.triangles.push_back({{b, b + 2, b + 3}, material});
}

// Axis-aligned box with outward-facing quads.
inline void add_box(Scene& s, glm::vec3 lo, glm::vec3 hi, uint32_t material) {
  const glm::vec3 a = lo, b = hi;
  add_quad(s, {a.x, a.y, b.z}, {b.x, a.y, b.z}, {b.x, b.y, b.z}, {a.x, b.y, b.z}, material);  // +z
  add_quad(s, {b.x, a.y, a.z}, {a.x, a.y, a.z}, {a.x, b.y, a.z}, {b.x, b.y, a.z}, material);  // -z
  add_quad(s, {b.x, a.y, b.z}, {b.x, a.y, a.z}, {b.x, b.y, a.z}, {b.x, b.y, b.z}, material);  // +x
  add_quad(s, {a.x, a.y, a.z}, {a.x, a.y, b.z}, {a.x, b.y, b.z}, {a.x, b.y, a.z}, material);  // -x
  add_quad(s, {a.x, b.y, b.z}, {b.x, b.y, b.z}, {b.x, b.y, a.z}, {a.x, b.y, a.z}, material);  // +y
  add_quad(s, {a.x, a.y, a.z}, {b.x, a.y, a.z}, {b.x, a.y, b.z}, {a.x, a.y, b.z}, material);  // -y
}

// UV sphere with flat facets (a convex polyhedron), outward winding.
inline void add_sphere(Scene& s, glm::vec3 c, float r, int nu, int nv, uint32_t material) {
  auto point = [&](int i, int j) {
    const float th = 3.14159265f * j / nv, ph = 2.0f * 3.14159265f * i / nu;
    return c + r * glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph));
  };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const glm::vec3 a = point(i, j), b = point(i, j + 1), cc = point(i + 1, j + 1), d = point(i + 1, j);
      const uint32_t base = (uint32_t)s.positions.size();
      for (const glm::vec3& p : {a, b, cc, d}) {
        s.positions.push_back(p);
        s.texcoords.push_back(glm::vec2(0.0f));
      }
      const glm::vec3 n = glm::normalize(0.25f * (a + b + cc + d) - c);
      for (int k = 0; k < 4; ++k) s.normals.push_back(n);
      if (j != 0) s.triangles.push_back({{base, base + 1, base + 3}, material});
      if (j != nv - 1) s.triangles.push_back({{base + 1, base + 2, base + 3}, material});
    }
}

inline Camera look_at(glm::vec3 eye, glm::vec3 target, float yfov) {
  Camera c;
  c.position = eye;
  c.forward = glm::normalize(target - eye);
  glm::vec3 up(0.0f, 1.0f, 0.0f);
  if (std::abs(glm::dot(up, c.forward)) > 0.99f) up = glm::vec3(0.0f, 0.0f, -1.0f);
  c.right = glm::normalize(glm::cross(c.forward, up));
  c.up = glm::cross(c.right, c.forward);
  c.yfov = yfov;
  c.from_file = true;
  return c;
}

// A unit emitter far behind a stack of thin sheets (the nearest to the camera first), seen
// head-on through a narrow view (seen obliquely, crossed sheets are not crossed in the plane
// ⊥ the ray: their projected axes meet at 90° + O(d_x d_y), a real leak this keeps below 1e-9).
inline Scene sheets_scene(const std::vector<Material>& sheets_near_camera_first) {
  Scene s;
  add_quad(s, {-40, -40, -10}, {40, -40, -10}, {40, 40, -10}, {-40, 40, -10}, add_material(s, emitter(Spectrum::constant(1.0))));
  float z = -1.0f;
  for (const Material& m : sheets_near_camera_first) {
    add_quad(s, {-10, -10, z}, {10, -10, z}, {10, 10, z}, {-10, 10, z}, add_material(s, m));
    z -= 1.0f;
  }
  s.camera = look_at({0, 0, 3}, {0, 0, 0}, 0.01f);
  return s;
}

// Per-pixel statistics over independent passes.
struct PassStats {
  int width = 0, height = 0, bands = 0, passes = 0;
  std::vector<double> band_mean, band_se;  // [pixel * bands + b]: the unbiased band estimate
  std::vector<double> xyz_mean, xyz_se;    // [pixel * 3 + c]
  FilmImage last;                          // the film after all passes
};

inline PassStats render_passes(const Scene& scene, RenderSettings rs, int passes) {
  Renderer pt(test_device(), scene, rs);
  PassStats st;
  st.width = rs.width;
  st.height = rs.height;
  st.bands = rs.bands.count();
  st.passes = passes;
  const size_t nb = (size_t)rs.width * rs.height * st.bands, nx = (size_t)rs.width * rs.height * 3;
  std::vector<double> sb1(nb), sb2(nb), sx1(nx), sx2(nx);
  std::vector<float> prev_b(nb, 0.0f), prev_x(nx, 0.0f);
  for (int p = 1; p <= passes; ++p) {
    pt.render_pass();
    FilmImage f = pt.film();  // running average over p passes: recover this pass's value
    for (size_t i = 0; i < nb; ++i) {
      // the bands' unbiased estimate (s0 × coverage, linear in the samples: the ratio
      // estimate of the bands is not; film/band_estimator.h)
      const float u = f.band_coverage.empty() ? f.s0[i] : f.s0[i] * f.band_coverage[i];
      const double v = (double)u * p - (double)prev_b[i] * (p - 1);
      sb1[i] += v;
      sb2[i] += v * v;
      prev_b[i] = u;
    }
    for (size_t i = 0; i < nx; ++i) {
      const double v = (double)f.xyz[i] * p - (double)prev_x[i] * (p - 1);
      sx1[i] += v;
      sx2[i] += v * v;
      prev_x[i] = f.xyz[i];
    }
    if (p == passes) st.last = f;
  }
  auto finish = [&](const std::vector<double>& s1, const std::vector<double>& s2, std::vector<double>& mean,
                    std::vector<double>& se) {
    mean.resize(s1.size());
    se.resize(s1.size());
    for (size_t i = 0; i < s1.size(); ++i) {
      mean[i] = s1[i] / passes;
      const double var = std::max(0.0, (s2[i] / passes - mean[i] * mean[i]) * passes / (passes - 1.0));
      se[i] = std::sqrt(var / passes);
    }
  };
  finish(sb1, sb2, st.band_mean, st.band_se);
  finish(sx1, sx2, st.xyz_mean, st.xyz_se);
  return st;
}

// Mean and standard error of the mean of a set of per-pixel estimates that share one
// expected value (independent pixels): the pixel-to-pixel scatter gives the error.
struct RegionEstimate {
  double mean = 0.0, se = 0.0;
  size_t n = 0;
};
inline RegionEstimate region_estimate(const std::vector<double>& values) {
  RegionEstimate r;
  r.n = values.size();
  if (r.n < 2) return r;
  double s1 = 0, s2 = 0;
  for (double v : values) {
    s1 += v;
    s2 += v * v;
  }
  r.mean = s1 / r.n;
  const double var = std::max(0.0, (s2 / r.n - r.mean * r.mean) * r.n / (r.n - 1.0));
  r.se = std::sqrt(var / r.n);
  return r;
}

}  // namespace stokes::test

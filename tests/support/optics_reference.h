#pragma once
// Closed-form references in double precision for the render and kernel tests, written
// from the textbook forms (not from the kernels): exact Fresnel reflectances of an
// interface with a complex relative index, the GGX (Trowbridge–Reitz) distribution with
// its Smith Λ, the form factor of a rectangle parallel to a plane, and the camera's
// pixel-centre ray.
#include <algorithm>
#include <cmath>
#include <complex>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace stokes::test {

constexpr double kRefPi = 3.14159265358979323846;

// Fresnel reflectances |r_s|², |r_p|² of light arriving at cos_i (>= 0) on an interface
// whose relative index is eta = n_t / n_i = n + ik (Born & Wolf; a dielectric is k = 0):
//   cos θt = sqrt(1 − sin²θi / η²)     (principal branch; imaginary under TIR, |r| = 1)
//   r_s = (cos θi − η cos θt) / (cos θi + η cos θt),  r_p = (η cos θi − cos θt) / (η cos θi + cos θt)
struct FresnelRsRp {
  double Rs = 0, Rp = 0;
  double unpolarised() const { return 0.5 * (Rs + Rp); }
  double dolp() const { return (Rs - Rp) / (Rs + Rp); }
};
inline FresnelRsRp fresnel_reference(double cos_i, std::complex<double> eta) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin2_i = 1.0 - cos_i * cos_i;
  const std::complex<double> cos_t = std::sqrt(1.0 - sin2_i / (eta * eta));
  const std::complex<double> rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const std::complex<double> rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return {std::norm(rs), std::norm(rp)};
}

// GGX in its textbook form (Walter et al. 2007, Heitz 2014), θ from the +z normal:
//   D(m) = 1 / (π α² cos⁴θm (1 + tan²θm / α²)²)     (m.z > 0)
//   Λ(w) = (−1 + sqrt(1 + α² tan²θ)) / 2,  G1 = 1 / (1 + Λ),  G2 = 1 / (1 + Λ(wo) + Λ(wi))
inline double ggx_D_reference(glm::dvec3 m, double alpha) {
  if (!(m.z > 0.0)) return 0.0;
  const double c2 = m.z * m.z, tan2 = (m.x * m.x + m.y * m.y) / c2;
  const double b = 1.0 + tan2 / (alpha * alpha);
  return 1.0 / (kRefPi * alpha * alpha * c2 * c2 * b * b);
}
inline double ggx_lambda_reference(glm::dvec3 w, double alpha) {
  const double tan2 = (w.x * w.x + w.y * w.y) / (w.z * w.z);
  return 0.5 * (-1.0 + std::sqrt(1.0 + alpha * alpha * tan2));
}
inline double ggx_G1_reference(glm::dvec3 w, double alpha) { return 1.0 / (1.0 + ggx_lambda_reference(w, alpha)); }
inline double ggx_G2_reference(glm::dvec3 wo, glm::dvec3 wi, double alpha) {
  return 1.0 / (1.0 + ggx_lambda_reference(wo, alpha) + ggx_lambda_reference(wi, alpha));
}

// Irradiance factor of a rectangle parallel to the plane, one corner straight above the
// point at height h, sides x and y (signed): E / (π L) = F(x/h, y/h).
inline double corner_form_factor(double x, double y, double h) {
  const double a = x / h, b = y / h;
  const double sa = std::sqrt(1 + a * a), sb = std::sqrt(1 + b * b);
  return (a / sa * std::atan(b / sa) + b / sb * std::atan(a / sb)) / (2 * kRefPi);
}
// The rectangle [x0, x1] × [z0, z1] (offsets from the point) at height h.
inline double rect_form_factor(double x0, double x1, double z0, double z1, double h) {
  return corner_form_factor(x1, z1, h) - corner_form_factor(x0, z1, h) - corner_form_factor(x1, z0, h) +
         corner_form_factor(x0, z0, h);
}

// Ray direction through image position (px, py) in pixels, (0, 0) the top-left corner, as
// kernels/camera.h maps it.
inline glm::dvec3 pixel_ray(const Camera& c, int w, int h, double px, double py) {
  const double t = std::tan(0.5 * (double)c.yfov);
  const double sx = 2.0 * px / w - 1.0, sy = 1.0 - 2.0 * py / h;
  return glm::normalize(glm::dvec3(c.forward) + sx * t * (double)w / h * glm::dvec3(c.right) +
                        sy * t * glm::dvec3(c.up));
}

}  // namespace stokes::test

#include "render/plastic_tables.h"

#include <algorithm>
#include <cmath>

namespace stokes {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Unpolarised Fresnel reflectance of a dielectric (kernels/fresnel.h, in double).
double fresnel(double cos_i, double eta) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0) return 1.0;
  const double cos_t = std::sqrt(1.0 - sin2_t);
  const double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

struct V3 {
  double x, y, z;
};
V3 normalized(V3 v) {
  const double l = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  return {v.x / l, v.y / l, v.z / l};
}

// Smith Λ of GGX (kernels/microfacet.h).
double lambda(V3 w, double a) {
  const double z = std::fabs(w.z), a2s2 = a * a * (w.x * w.x + w.y * w.y);
  const double r = std::sqrt(z * z + a2s2);
  return a2s2 / (2.0 * z * (z + r));
}

// E(μ): the reflection lobe's albedo, ∫ F(ωo·m) G2(ωo, ωi) / G1(ωo) over the visible normals
// m of ωo (ωi the mirror direction), by the midpoint rule over the unit square that
// kernels/microfacet.h's visible-normal sampling maps onto them.
double rough_albedo(double mu, double eta, double a) {
  mu = std::max(mu, 1e-4);
  const V3 wo{std::sqrt(1.0 - mu * mu), 0.0, mu};
  const V3 wh = normalized({a * wo.x, a * wo.y, wo.z});
  const double lo = lambda(wo, a);
  const int n1 = 96, n2 = 64;  // φ, and the cap's height
  double sum = 0.0;
  for (int j = 0; j < n2; ++j) {
    const double u2 = (j + 0.5) / n2;
    const double z = (1.0 - u2) * (1.0 + wh.z) - wh.z;
    const double st = std::sqrt(std::max(0.0, (1.0 - z) * (1.0 + z)));
    for (int i = 0; i < n1; ++i) {
      const double phi = 2.0 * kPi * (i + 0.5) / n1;
      const V3 h{st * std::cos(phi) + wh.x, st * std::sin(phi) + wh.y, z + wh.z};
      const V3 m = normalized({a * h.x, a * h.y, std::max(h.z, 0.0)});
      const double dm = wo.x * m.x + wo.y * m.y + wo.z * m.z;
      const V3 wi{2.0 * dm * m.x - wo.x, 2.0 * dm * m.y - wo.y, 2.0 * dm * m.z - wo.z};
      if (!(wi.z > 0.0) || !(dm > 0.0)) continue;
      sum += fresnel(dm, eta) * (1.0 + lo) / (1.0 + lo + lambda(wi, a));
    }
  }
  return sum / (n1 * n2);
}

}  // namespace

PlasticCoating plastic_coating(double ior, double alpha, int samples) {
  PlasticCoating c;
  double mean = 0.0;
  if (alpha < kPlasticSmoothAlpha) {
    const int n = 20000;  // the smooth coating's Fresnel reflectance, midpoint rule
    for (int i = 0; i < n; ++i) {
      const double mu = (i + 0.5) / n;
      mean += fresnel(mu, ior) * 2.0 * mu / n;
    }
  } else {
    c.albedo.resize(samples);
    for (int i = 0; i < samples; ++i) c.albedo[i] = rough_albedo((double)i / (samples - 1), ior, alpha);
    // ∫ E 2μ dμ with E linear on each cell: Simpson's rule is exact there
    const double h = 1.0 / (samples - 1);
    for (int i = 0; i + 1 < samples; ++i) {
      const double ma = i * h, mb = (i + 1) * h, ea = c.albedo[i], eb = c.albedo[i + 1];
      mean += h / 6.0 * (2.0 * ma * ea + 4.0 * (ma + mb) * 0.5 * (ea + eb) * 1.0 + 2.0 * mb * eb);
    }
  }
  c.mean_albedo = mean;
  c.fdr = 1.0 - (1.0 - mean) / (ior * ior);
  return c;
}

}  // namespace stokes

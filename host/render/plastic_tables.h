#pragma once
// What the kernels need of a plastic material's coating (kernels/plastic.h), computed once on
// the host: the coating's reflection albedo E(μ) (the fraction of the light arriving at
// cos θ = μ that its reflection lobe reflects) where the coating is rough, and its internal
// diffuse reflectance Fdr.
#include <vector>

namespace stokes {

// Roughness below this is a smooth coating (kernels/bsdf.h, SMOOTH_ALPHA): its albedo is
// the Fresnel reflectance, which the kernels compute themselves.
constexpr double kPlasticSmoothAlpha = 1e-3;

struct PlasticCoating {
  // E(μ_i) at μ_i = i / (samples − 1) for a rough coating (GGX α, visible-normal quadrature of
  // the kernels' reflection lobe: ∫ F(ωo·m) G2/G1 D_ωo(m) dm); empty for a smooth one.
  std::vector<double> albedo;
  double mean_albedo = 0.0;  // Ē = ∫ E(μ) 2μ dμ (E piecewise linear between its samples)
  double fdr = 0.0;          // internal diffuse reflectance 1 − (1 − Ē) / η²
};

// ior >= 1 (constant), alpha the GGX α in [0, 1]; `samples` >= 2 table entries.
PlasticCoating plastic_coating(double ior, double alpha, int samples);

}  // namespace stokes

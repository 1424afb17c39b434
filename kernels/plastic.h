/* The plastic BSDF (MATERIAL_PLASTIC): a dielectric coating of index η (constant) and GGX
 * roughness α over a Lambertian base of reflectance ρ, in the local shading frame (normal
 * +z, wo.z > 0). Two lobes:
 *
 *   specular  the coating's reflection, scaled by `specular` s ∈ [0, 1]: smooth, a delta
 *             mirror lobe of Fresnel reflectance F(μo); rough, the GGX microfacet BRDF of
 *             the conductor (height-correlated G2) with the dielectric's Fresnel term. Its
 *             albedo (without s) is E(μ): F(μ) when smooth, a host table when rough
 *             (host/render/plastic_tables.cpp, DeviceMaterial.plastic_albedo).
 *   diffuse   light enters through the coating, is scattered by the base and bounces
 *             between base and coating (the base reflects ρ, the coating reflects Fdr of the
 *             diffuse light back down) until it leaves through the coating:
 *               f_d = ρ t(μi) t(μo) / (π η² (1 − ρ Fdr)),   t(μ) = 1 − E(μ),
 *             Fdr = 1 − (1 − Ē) / η², Ē = ∫ E(μ) 2μ dμ (the coating's reflection of diffuse
 *             light from outside; the inside's follows by reciprocity). Then
 *             ∫ f_d cos θo dω = t(μi) ρ (1 − Fdr) / (1 − ρ Fdr), which is t(μi) for ρ = 1:
 *             with s = 1 a lossless base reflects E(μi) + t(μi) = 1 of the light at every
 *             angle and wavelength. Smooth, this is the exact answer of the layer (the
 *             base's Lambertian scattering makes the light inside diffuse before each exit);
 *             rough, t = 1 − E also counts as entering the light the single-scattering
 *             lobe loses to masking (the model's approximation, docs/rendering.md).
 *
 * Polarisation (kernels/plastic_polarised.h): the specular lobe is the Fresnel reflection
 * Mueller matrix at the microfacet normal; the diffuse lobe is the base's depolariser
 * between the Fresnel transmissions of entry and exit at the macro normal:
 *   M_d = ρ t(μi) t(μo) / (π η² (1 − ρ Fdr)) · (1, δ(μo), 0, 0)ᵀ (1, δ(μi), 0, 0),
 * each vector in the s/p frame of its own plane (the normal and that direction), with
 * δ(μ) = (T_s − T_p) / (T_s + T_p) ≤ 0 of the smooth interface: diffuse light leaves
 * polarised in the plane of exitance (Atkinson & Hancock 2006's degree of polarisation).
 *
 * Sampling: the specular lobe with probability P_s = s E(μo) / (s E(μo) + t(μo) ρ̄) (ρ̄ the
 * lanes' mean reflectance), else the cosine-weighted diffuse lobe; the pdf of a direction
 * is P_s p_spec + (1 − P_s) μi / π (the smooth mirror: a delta of probability P_s), so next-
 * event estimation's MIS sees the sampler's true density. */
#ifndef STOKES_PLASTIC_H
#define STOKES_PLASTIC_H

#include "bsdf.h"

/* What a plastic vertex knows of its lobes for the direction wo. */
typedef struct {
  float alpha, eta, specular, fdr;
  int rough;
  float mu_o, t_o, delta_o; /* cos θo, the coating's transmittance and exit δ there */
  float e_o;                /* the reflection lobe's albedo at μo (without `specular`) */
  float ps;                 /* probability of sampling the specular lobe */
  float kd[STOKES_NWL];     /* ρ / (π η² (1 − ρ Fdr)) per lane */
} PlasticLobes;

/* E(μ): the coating's reflection albedo. */
inline float plastic_albedo(global const float* spectra, const DeviceMaterial* m, float mu) {
  if (m->plastic_albedo < 0) return fresnel_dielectric(mu, m->ior);
  return spectrum_eval(spectra, m->plastic_albedo, SPECTRUM_LAMBDA_MIN + (float)(SPECTRUM_SAMPLES - 1) * clamp(mu, 0.0f, 1.0f));
}

/* δ(μ) = (T_s − T_p) / (T_s + T_p) of the smooth interface at cos θ = μ (outside): the
 * transmitted light's S1 / S0 in the s/p frame for unpolarised light (and the weight of S1
 * in the transmitted intensity); the same for either direction through it. */
inline float plastic_delta(float mu, float eta) {
  mu = clamp(mu, 0.0f, 1.0f);
  const float ct = refracted_cos(mu, eta);
  const float rs = (mu - eta * ct) / (mu + eta * ct), rp = (eta * mu - ct) / (eta * mu + ct);
  const float Rs = rs * rs, Rp = rp * rp;
  const float sum = 2.0f - Rs - Rp;
  return sum > 1e-12f ? (Rp - Rs) / sum : 0.0f;
}

/* The lobes at wo for the lanes' base reflectances rho. */
inline void plastic_lobes(global const float* spectra, const DeviceMaterial* m, float3 wo, const float* rho,
                          PlasticLobes* L) {
  L->alpha = m->roughness;
  L->eta = m->ior;
  L->specular = m->plastic_specular;
  L->fdr = m->plastic_fdr;
  L->rough = m->roughness >= SMOOTH_ALPHA;
  L->mu_o = wo.z;
  L->e_o = plastic_albedo(spectra, m, wo.z);
  L->t_o = 1.0f - L->e_o;
  L->delta_o = plastic_delta(wo.z, m->ior);
  const floatN r = vloadN(0, rho);
  vstoreN(r / (STOKES_PI * L->eta * L->eta * (1.0f - r * L->fdr)), 0, L->kd);
  const float se = L->specular * L->e_o, de = L->t_o * lanes_sum(r) * (1.0f / STOKES_NWL);
  L->ps = se + de > 0.0f ? se / (se + de) : 0.0f;
}

/* The Fresnel-free geometry of both lobes for a pair wo, wi (wo.z, wi.z > 0, else 0):
 *   *spec   s · D G2 / (4 μo μi) (rough; 0 smooth), to be multiplied by F(wo·wm) or by the
 *           reflection Mueller matrix at wm
 *   *diff   t(μo) t(μi), to be multiplied by kd per lane (and the δ vectors)
 *   *delta_i δ(μi);  *pdf the sampler's density of wi. */
inline void plastic_eval_geometry(global const float* spectra, const DeviceMaterial* m, const PlasticLobes* L,
                                  float3 wo, float3 wi, float* spec, float3* wm, float* diff, float* delta_i,
                                  float* pdf) {
  *spec = *diff = *pdf = 0.0f;
  *delta_i = 0.0f;
  *wm = (float3)(0.0f, 0.0f, 1.0f);
  if (!(wo.z > 0.0f) || !(wi.z > 0.0f)) return;
  float p_spec = 0.0f;
  if (L->rough) {
    float g;
    if (conductor_eval_geometry(wo, wi, L->alpha, &g, wm, &p_spec)) *spec = L->specular * g;
  }
  *diff = L->t_o * (1.0f - plastic_albedo(spectra, m, wi.z));
  *delta_i = plastic_delta(wi.z, L->eta);
  *pdf = L->ps * p_spec + (1.0f - L->ps) * cosine_hemisphere_pdf(wi.z);
}

/* The plain BSDF: f per lane (the Mueller matrices' first entry) and the pdf. */
inline void plastic_eval(global const float* spectra, const DeviceMaterial* m, const PlasticLobes* L, float3 wo,
                         float3 wi, float* f, float* pdf) {
  float spec, diff, delta_i;
  float3 wm;
  plastic_eval_geometry(spectra, m, L, wo, wi, &spec, &wm, &diff, &delta_i, pdf);
  const float fs = spec > 0.0f ? spec * fresnel_dielectric(dot(wo, wm), L->eta) : 0.0f;
  vstoreN(fs + diff * vloadN(0, L->kd), 0, f);
}

/* A sampled direction and its weights (f·cos θi / pdf), by lobe, Fresnel-free:
 *   spec    the specular lobe's (× F(wo·wm), or × the reflection Mueller matrix at wm)
 *   diff    the diffuse lobe's t(μo) t(μi) part (× kd per lane, or × the δ vectors) */
typedef struct {
  float3 wi, wm;
  float pdf; /* 0 for the smooth mirror (delta) */
  int delta;
  float spec, diff, delta_i;
} PlasticSample;

/* u1, u2 the direction, u3 the lobe. 0: no sample (the path ends). */
inline int plastic_sample(global const float* spectra, const DeviceMaterial* m, const PlasticLobes* L, float3 wo,
                          float u1, float u2, float u3, PlasticSample* s) {
  s->delta = 0;
  s->spec = s->diff = s->delta_i = 0.0f;
  if (!(L->ps > 0.0f) && !(lanes_max(vloadN(0, L->kd)) > 0.0f)) return 0;
  float3 wi;
  if (u3 < L->ps) {
    if (!L->rough) { /* the mirror: the delta lobe alone */
      s->wi = (float3)(-wo.x, -wo.y, wo.z);
      s->wm = (float3)(0.0f, 0.0f, 1.0f);
      s->pdf = 0.0f;
      s->delta = 1;
      s->spec = L->specular / L->ps;
      return 1;
    }
    const float3 wm = ggx_sample_visible_normal(wo, L->alpha, u1, u2);
    wi = reflect_local(wo, wm);
  } else {
    wi = sample_cosine_hemisphere((float3)(0.0f, 0.0f, 1.0f), u1, u2);
  }
  if (!(wi.z > 0.0f)) return 0;
  float spec, diff, delta_i, pdf;
  float3 wm;
  plastic_eval_geometry(spectra, m, L, wo, wi, &spec, &wm, &diff, &delta_i, &pdf);
  if (!(pdf > 0.0f)) return 0;
  s->wi = wi;
  s->wm = wm;
  s->pdf = pdf;
  s->spec = spec * wi.z / pdf;
  s->diff = diff * wi.z / pdf;
  s->delta_i = delta_i;
  return 1;
}

/* The plain weight per lane of a sample. */
inline void plastic_sample_weight(const PlasticLobes* L, const PlasticSample* s, float3 wo, float* weight) {
  const float fs = s->spec > 0.0f ? s->spec * fresnel_dielectric(dot(wo, s->wm), L->eta) : 0.0f;
  vstoreN(fs + s->diff * vloadN(0, L->kd), 0, weight);
}

/* The base reflectance per lane. */
inline void plastic_lanes(global const float* spectra, const DeviceMaterial* m, const float* lambda, float* rho) {
  vstoreN(spectrum_evalN(spectra, m->reflectance, vloadN(0, lambda)), 0, rho);
}

#endif

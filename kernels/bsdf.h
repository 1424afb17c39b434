/* BSDFs of the plain path state, per wavelength lane, in the local shading frame
 * (normal = +z, wo.z > 0 is the side the path arrived from).
 *
 *   diffuse     Lambertian: f = R/π, cosine-weighted sampling
 *   conductor   smooth: mirror with complex Fresnel; rough: GGX microfacet BRDF
 *               (height-correlated Smith G2), visible-normal sampling
 *   dielectric  smooth: Fresnel-weighted choice of mirror reflection or refraction;
 *               rough: GGX microfacet BSDF of Walter et al. 2007 with visible normals.
 *               Radiance transport: refraction scales radiance by 1/η².
 *
 * The reflect/refract choice uses P_R = mean Fresnel over the active lanes; each lane
 * is then weighted by F_k / P_R (or (1 − F_k)/(1 − P_R)), which keeps every lane
 * unbiased. A refraction whose direction depends on wavelength (Sellmeier dispersion)
 * keeps one lane chosen uniformly, weighted by N (pbrt-v4's TerminateSecondary, with
 * the kept lane random: the strata of the batch are not exchangeable). */
#ifndef STOKES_BSDF_H
#define STOKES_BSDF_H

#include "fresnel.h"
#include "microfacet.h"
#include "sampling.h"
#include "spectrum_table.h"

#include "config.h"

#define SMOOTH_ALPHA 1e-3f /* roughness below this is treated as a delta lobe */

/* fresnel_conductor (fresnel.h) for every lane of a batch (one angle), as vectors. */
STOKES_FRESNEL_CONDUCTOR(fresnel_conductorN, floatN)

typedef struct {
  float3 wi;  /* local frame */
  float3 wm;  /* the (micro)facet normal the sample reflected or refracted about, local */
  float pdf;  /* solid-angle pdf (0 for delta lobes) */
  int delta;
  int transmitted;
  int kept_lane; /* >= 0: dispersion kept only this lane (weighted by N already) */
  float weight[STOKES_NWL]; /* f·|cos θi| / pdf per lane */
  float scale[STOKES_NWL];  /* weight without its Fresnel factor: the polarised state
                               multiplies it by the Fresnel Mueller matrix at wm instead */
} BsdfSample;

inline float3 reflect_local(float3 w, float3 m) { return 2.0f * dot(w, m) * m - w; }

/* Refraction of w about m (same side as w) for eta = n_t / n_i; 0 on TIR. */
inline int refract_local(float3 w, float3 m, float eta, float3* wt) {
  const float c = dot(w, m);
  const float ct = refracted_cos(c, eta);
  if (ct <= 0.0f) return 0;
  *wt = -w / eta + (c / eta - ct) * m;
  *wt = normalize(*wt);
  return 1;
}

/* Per-lane BSDF parameters of a material at the batch's wavelengths:
 *   diffuse     pa = reflectance                      (pb = 0)
 *   conductor   pa = n, pb = k
 *   dielectric  pa = η = n_t / n_i for the side the path arrived from (pb = 0)
 * Returns 1 when the dielectric's index varies with wavelength (dispersion). */
STOKES_INLINE int material_lanes(const int family, const DeviceMaterial* m, global const float* spectra,
                          const float* lambda, int entering, float* pa, float* pb) {
  if (family == MATERIAL_DIFFUSE || family == MATERIAL_CONDUCTOR) {
    const floatN l = vloadN(0, lambda);
    vstoreN(spectrum_evalN(spectra, family == MATERIAL_DIFFUSE ? m->reflectance : m->eta, l), 0, pa);
    vstoreN(family == MATERIAL_DIFFUSE ? (floatN)(0.0f) : spectrum_evalN(spectra, m->k, l), 0, pb);
    return 0;
  }
  for (int k = 0; k < STOKES_NWL; ++k) {
    pb[k] = 0.0f;
    if (family == MATERIAL_DIFFUSE) {
      pa[k] = spectrum_eval(spectra, m->reflectance, lambda[k]);
    } else if (family == MATERIAL_CONDUCTOR) {
      pa[k] = spectrum_eval(spectra, m->eta, lambda[k]);
      pb[k] = spectrum_eval(spectra, m->k, lambda[k]);
    } else {
      const float n = (m->flags & MATERIAL_FLAG_SELLMEIER) ? sellmeier_ior(m->sellmeier_b, m->sellmeier_c, lambda[k]) : m->ior;
      pa[k] = entering ? n : 1.0f / n;
    }
  }
  return family == MATERIAL_DIELECTRIC && (m->flags & MATERIAL_FLAG_SELLMEIER) != 0;
}

/* ---- diffuse -------------------------------------------------------------------- */
/* Lambertian: f = R/π per lane on the side of the normal, cosine-weighted pdf. */
STOKES_INLINE void diffuse_eval(float3 wi, const float* reflectance, float* f, float* pdf) {
  const float p = wi.z > 0.0f ? cosine_hemisphere_pdf(wi.z) : 0.0f;
  vstoreN(wi.z > 0.0f ? vloadN(0, reflectance) * (1.0f / STOKES_PI) : (floatN)(0.0f), 0, f);
  vstoreN((floatN)(p), 0, pdf);
}
STOKES_INLINE int diffuse_sample(const float* reflectance, float u1, float u2, BsdfSample* s) {
  s->wi = sample_cosine_hemisphere_local(u1, u2);
  s->wm = (float3)(0.0f, 0.0f, 1.0f);
  s->pdf = cosine_hemisphere_pdf(s->wi.z);
  s->delta = 0;
  s->transmitted = 0;
  s->kept_lane = -1;
  const floatN r = vloadN(0, reflectance);
  vstoreN(r, 0, s->weight); /* f·cos/pdf = R */
  vstoreN(r, 0, s->scale);
  return s->wi.z > 0.0f;
}

/* ---- rough conductor ------------------------------------------------------------ */
/* The Fresnel-free part of the rough conductor BRDF, f = scale · F(wo·wm), with its
 * half vector and pdf; 0 when the pair cannot be connected. */
inline int conductor_eval_geometry(float3 wo, float3 wi, float alpha, float* scale, float3* wm, float* pdf) {
  *scale = 0.0f;
  *pdf = 0.0f;
  if (wo.z <= 0.0f || wi.z <= 0.0f || alpha < SMOOTH_ALPHA) return 0;
  *wm = normalize(wo + wi);
  const float dm = dot(wo, *wm);
  if (dm <= 0.0f) return 0;
  *scale = ggx_D(*wm, alpha) * ggx_G2(wo, wi, alpha) / (4.0f * wo.z * wi.z);
  *pdf = ggx_visible_normal_pdf(wo, *wm, alpha) / (4.0f * dm);
  return 1;
}

inline void conductor_eval(float3 wo, float3 wi, float alpha, const float* n, const float* k,
                           float* f, float* pdf) {
  float scale;
  float3 wm;
  const int ok = conductor_eval_geometry(wo, wi, alpha, &scale, &wm, pdf);
  const float dm = ok ? dot(wo, wm) : 1.0f;
  vstoreN(ok ? scale * fresnel_conductorN(dm, vloadN(0, n), vloadN(0, k)) : (floatN)(0.0f), 0, f);
}

/* want_weight 0: only the Fresnel-free scale (the polarised state, whose Fresnel factor is a
 * Mueller matrix), s->weight left unset. */
STOKES_INLINE int conductor_sample_lobe(float3 wo, float alpha, const float* n, const float* k, float u1,
                                        float u2, const int want_weight, BsdfSample* s) {
  s->kept_lane = -1;
  if (alpha < SMOOTH_ALPHA) {
    s->wi = (float3)(-wo.x, -wo.y, wo.z);
    s->wm = (float3)(0.0f, 0.0f, 1.0f);
    s->pdf = 0.0f;
    s->delta = 1;
    s->transmitted = 0;
    vstoreN((floatN)(1.0f), 0, s->scale);
    if (want_weight) vstoreN(fresnel_conductorN(wo.z, vloadN(0, n), vloadN(0, k)), 0, s->weight);
    return 1;
  }
  const float3 wm = ggx_sample_visible_normal(wo, alpha, u1, u2);
  const float3 wi = reflect_local(wo, wm);
  if (wi.z <= 0.0f) return 0;
  const float dm = dot(wo, wm);
  s->wi = wi;
  s->wm = wm;
  s->delta = 0;
  s->transmitted = 0;
  s->pdf = ggx_visible_normal_pdf(wo, wm, alpha) / (4.0f * dm);
  const float g = ggx_G2(wo, wi, alpha) / ggx_G1(wo, alpha);
  vstoreN((floatN)(g), 0, s->scale);
  if (want_weight) vstoreN(g * fresnel_conductorN(dm, vloadN(0, n), vloadN(0, k)), 0, s->weight);
  return 1;
}
inline int conductor_sample(float3 wo, float alpha, const float* n, const float* k, float u1,
                            float u2, BsdfSample* s) {
  return conductor_sample_lobe(wo, alpha, n, k, u1, u2, 1, s);
}

/* ---- dielectric ------------------------------------------------------------------- */
/* Lanes taking part in the reflect/refract choice: all, or only the kept one. */
/* fresnel_dielectric (fresnel.h) for every lane at one angle, as vectors: the same operations
 * lane by lane. */
inline floatN fresnel_dielectricN(float cos_i, floatN eta) {
  cos_i = clamp(cos_i, 0.0f, 1.0f);
  const floatN sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
  const floatN cos_t = sqrt(fmax(1.0f - sin2_t, 0.0f));
  const floatN rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const floatN rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return select(0.5f * (rs * rs + rp * rp), (floatN)(1.0f), sin2_t >= 1.0f);
}
/* The mean of the lanes' Fresnel terms F over the lanes taking part (summed in lane order). */
inline float mean_of_lanes(const float* F, int single_lane) {
  if (single_lane >= 0) return F[single_lane];
  float sum = 0.0f;
  for (int l = 0; l < STOKES_NWL; ++l) sum += F[l];
  return sum * (1.0f / STOKES_NWL);
}
inline float mean_fresnel(float c, const float* eta, int single_lane) {
  if (single_lane >= 0) return fresnel_dielectric(c, eta[single_lane]);
  float F[STOKES_NWL];
  vstoreN(fresnel_dielectricN(c, vloadN(0, eta)), 0, F);
  return mean_of_lanes(F, -1);
}

/* The Fresnel-free part of the rough dielectric BSDF per lane for a pair of directions
 * (NEE): f_l = scale_l · F_l (reflection) or scale_l · (1 − F_l) (transmission), the
 * Fresnel term taken at the lane's (micro)normal wm_l. Returns 1 for a transmission pair.
 * The pdf of each lane is that of the sampling strategy had that lane been the one kept. */
inline int dielectric_eval_geometry(float3 wo, float3 wi, float alpha, const float* eta, int single_lane,
                                    float* scale, float3* wm_lane, float* pdf_lane) {
  for (int l = 0; l < STOKES_NWL; ++l) {
    scale[l] = 0.0f;
    pdf_lane[l] = 0.0f;
    wm_lane[l] = (float3)(0.0f, 0.0f, 1.0f);
  }
  if (alpha < SMOOTH_ALPHA || wo.z <= 0.0f || wi.z == 0.0f) return wi.z < 0.0f;
  if (wi.z > 0.0f) { /* reflection: one half vector for every lane */
    const float3 wm = normalize(wo + wi);
    const float dm = dot(wo, wm);
    if (dm <= 0.0f) return 0;
    const float D = ggx_D(wm, alpha), G = ggx_G2(wo, wi, alpha);
    const float pr = mean_fresnel(dm, eta, single_lane);
    const float pdf = ggx_visible_normal_pdf(wo, wm, alpha) / (4.0f * dm) * pr;
    for (int l = 0; l < STOKES_NWL; ++l) {
      if (single_lane >= 0 && l != single_lane) continue;
      scale[l] = D * G / (4.0f * wo.z * wi.z);
      wm_lane[l] = wm;
      pdf_lane[l] = pdf;
    }
    return 0;
  }
  for (int l = 0; l < STOKES_NWL; ++l) { /* refraction: a half vector per lane */
    if (single_lane >= 0 && l != single_lane) continue;
    float3 wm = normalize(wo + eta[l] * wi);
    if (wm.z < 0.0f) wm = -wm;
    const float dwo = dot(wo, wm), dwi = dot(wi, wm);
    if (dwo <= 0.0f || dwi >= 0.0f) continue;
    const float denom = dwi + dwo / eta[l];
    const float jac = fabs(dwi) / (denom * denom);
    const float D = ggx_D(wm, alpha), G = ggx_G2(wo, -wi, alpha);
    scale[l] = D * G * fabs(dwo) * jac / (wo.z * fabs(wi.z)) / (eta[l] * eta[l]);
    wm_lane[l] = wm;
    const float pt = 1.0f - mean_fresnel(dwo, eta, single_lane);
    pdf_lane[l] = ggx_visible_normal_pdf(wo, wm, alpha) * jac * pt;
  }
  return 1;
}

inline void dielectric_eval(float3 wo, float3 wi, float alpha, const float* eta, int single_lane,
                            float* f, float* pdf_lane) {
  float3 wm[STOKES_NWL];
  const int transmitted = dielectric_eval_geometry(wo, wi, alpha, eta, single_lane, f, wm, pdf_lane);
  for (int l = 0; l < STOKES_NWL; ++l) {
    if (f[l] == 0.0f) continue;
    const float F = fresnel_dielectric(dot(wo, wm[l]), eta[l]);
    f[l] *= transmitted ? 1.0f - F : F;
  }
}

/* `dispersive`: eta differs between lanes. u3 picks reflection/refraction, u4 the kept lane. */
inline int dielectric_sample(float3 wo, float alpha, const float* eta, int single_lane,
                             int dispersive, float u1, float u2, float u3, float u4,
                             BsdfSample* s) {
  s->kept_lane = -1;
  const int rough = alpha >= SMOOTH_ALPHA;
  const float3 wm = rough ? ggx_sample_visible_normal(wo, alpha, u1, u2) : (float3)(0.0f, 0.0f, 1.0f);
  const float dm = dot(wo, wm);
  if (dm <= 0.0f) return 0;
  float F[STOKES_NWL]; /* every lane's Fresnel term at wm: the choice's mean and the weights */
  vstoreN(fresnel_dielectricN(dm, vloadN(0, eta)), 0, F);
  const float pr = mean_of_lanes(F, single_lane);
  if (u3 < pr) { /* reflection */
    const float3 wi = reflect_local(wo, wm);
    if (wi.z <= 0.0f) return 0;
    s->wi = wi;
    s->wm = wm;
    s->delta = !rough;
    s->transmitted = 0;
    s->pdf = rough ? ggx_visible_normal_pdf(wo, wm, alpha) / (4.0f * dm) * pr : 0.0f;
    const float gw = rough ? ggx_G2(wo, wi, alpha) / ggx_G1(wo, alpha) : 1.0f;
    for (int l = 0; l < STOKES_NWL; ++l) {
      s->scale[l] = (single_lane >= 0 && l != single_lane) ? 0.0f : gw / pr;
      s->weight[l] = s->scale[l] * F[l];
    }
    return 1;
  }
  /* refraction */
  int lane = single_lane;
  if (lane < 0 && dispersive) lane = min((int)(u4 * STOKES_NWL), STOKES_NWL - 1);
  const float e = eta[lane >= 0 ? lane : 0];
  float3 wi;
  if (!refract_local(wo, wm, e, &wi) || wi.z >= 0.0f) return 0;
  s->wi = wi;
  s->wm = wm;
  s->delta = !rough;
  s->transmitted = 1;
  const float pt = 1.0f - pr;
  if (rough) {
    const float dwi = dot(wi, wm);
    const float denom = dwi + dm / e;
    s->pdf = ggx_visible_normal_pdf(wo, wm, alpha) * fabs(dwi) / (denom * denom) * pt;
  } else {
    s->pdf = 0.0f;
  }
  const float gw = rough ? ggx_G2(wo, -wi, alpha) / ggx_G1(wo, alpha) : 1.0f;
  const float split = (lane >= 0 && single_lane < 0) ? (float)STOKES_NWL : 1.0f;
  for (int l = 0; l < STOKES_NWL; ++l) {
    if (lane >= 0 && l != lane) {
      s->weight[l] = s->scale[l] = 0.0f;
      continue;
    }
    s->scale[l] = split * gw / pt / (eta[l] * eta[l]);
    s->weight[l] = s->scale[l] * (1.0f - F[l]);
  }
  s->kept_lane = (single_lane < 0 && lane >= 0) ? lane : -1;
  return 1;
}

#endif

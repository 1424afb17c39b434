/* Test kernels for the BSDF samplers (bsdf.h) and light sampling (lights.h): they draw
 * samples from the real samplers with rng.h's counter-based numbers, evaluate the real
 * eval/pdf functions at the sampled directions, and evaluate the pdfs on quadrature grids.
 * All binning, quadrature sums and statistics are done by the host test
 * (tests/bsdf_sampling_test.cpp). */
#include "rng.h"
#include "sampling.h"
#include "microfacet.h"
#include "fresnel.h"
#include "bsdf.h"
#include "lights.h"

#define FAMILY_CONDUCTOR 0
#define FAMILY_DIELECTRIC 1

/* Material parameters per lane, read from params[0 .. 2 NWL): a = conductor n | dielectric
 * eta, b = conductor k. */
inline void load_params(global const float* params, float* a, float* b) {
  for (int l = 0; l < STOKES_NWL; ++l) {
    a[l] = params[l];
    b[l] = params[STOKES_NWL + l];
  }
}

/* The density over solid angle of the directions the sampler returns, from the eval
 * functions: the conductor's pdf; for the dielectric the pdf of the lane that is kept
 * (single_lane), else for reflection the common pdf and for refraction the mixture over
 * the lanes, each kept with probability 1/NWL (with constant eta all lanes agree). */
inline float bsdf_density(int family, float3 wo, float alpha, const float* a, const float* b,
                          int single_lane, float3 wi, float* f, float* pdf_lane) {
  if (family == FAMILY_CONDUCTOR) {
    float pdf;
    conductor_eval(wo, wi, alpha, a, b, f, &pdf);
    for (int l = 0; l < STOKES_NWL; ++l) pdf_lane[l] = pdf;
    return pdf;
  }
  dielectric_eval(wo, wi, alpha, a, single_lane, f, pdf_lane);
  if (single_lane >= 0) return pdf_lane[single_lane];
  if (wi.z > 0.0f) return pdf_lane[0];
  float s = 0.0f;
  for (int l = 0; l < STOKES_NWL; ++l) s += pdf_lane[l];
  return s * (1.0f / STOKES_NWL);
}

/* Quadrature cells of ∫ density dω over the upper (lower = 0) or lower (lower = 1)
 * hemisphere in (t, φ) ∈ [0,1]×[0,2π), θ from +z (resp. −z) graded by `power`:
 * θ = (π/2) t^p for power = p > 0 (fine towards the pole), θ = (π/2) (1 − (1 − t)^p) for
 * power = −p < 0 (fine towards the horizon). Midpoint rule:
 *   out[i·nphi + j] = Σ_pieces density(ω) sin θ · dθ/dt · Δt · (2π/nphi).
 * A cell is one piece, or is cut at the t_splits (ascending) inside it: circles θ = const
 * where the density jumps (the refraction cut-off of the visible normals at m.z = 0), so
 * that the integrand is smooth on every piece. */
inline float cell_piece(int family, float3 wo, float alpha, const float* a, const float* b, int single_lane,
                        int lower, float t, float dt, float phi, int power) {
  float f[STOKES_NWL], pdf_lane[STOKES_NWL];
  const int p = abs(power);
  const float u = power > 0 ? t : 1.0f - t;
  float up1 = 1.0f; /* u^(p−1) */
  for (int q = 1; q < p; ++q) up1 *= u;
  const float theta_hi = 0.5f * STOKES_PI;
  const float theta = power > 0 ? theta_hi * up1 * u : theta_hi * (1.0f - up1 * u);
  float ct, cp;
  const float st = sincos(theta, &ct);
  const float sp = sincos(phi, &cp);
  const float3 w = (float3)(st * cp, st * sp, lower ? -ct : ct);
  const float jac = st * theta_hi * (float)p * up1;
  return bsdf_density(family, wo, alpha, a, b, single_lane, w, f, pdf_lane) * jac * dt;
}

kernel void bsdf_pdf_cells(int family, float4 wo_alpha, int single_lane, global const float* params,
                           int lower, int nt, int nphi, int power, int n_splits, global const float* t_splits,
                           global float* out) {
  const int id = get_global_id(0);
  if (id >= nt * nphi) return;
  const int i = id / nphi, j = id % nphi;
  float a[STOKES_NWL], b[STOKES_NWL];
  load_params(params, a, b);
  const float phi = 2.0f * STOKES_PI * ((float)j + 0.5f) / (float)nphi;
  const float t0 = (float)i / (float)nt, t1 = (float)(i + 1) / (float)nt;
  float sum = 0.0f, lo = t0;
  for (int s = 0; s < n_splits; ++s) {
    const float ts = t_splits[s];
    if (!(ts > lo && ts < t1)) continue;
    sum += cell_piece(family, wo_alpha.xyz, wo_alpha.w, a, b, single_lane, lower, 0.5f * (lo + ts), ts - lo, phi, power);
    lo = ts;
  }
  sum += cell_piece(family, wo_alpha.xyz, wo_alpha.w, a, b, single_lane, lower, 0.5f * (lo + t1), t1 - lo, phi, power);
  out[id] = sum * (2.0f * STOKES_PI / (float)nphi);
}

/* Relative change of the eval results when wi moves by EPS_DIR (about four float ulps of a
 * unit vector) in four directions: the float conditioning of recomputing the half vector
 * from (wo, wi), which the sampler had exactly. cond[0]: of the pdf per lane, cond[1]: of
 * f·|cos|/pdf per lane (active lanes: weight > 0). */
#define EPS_DIR 0x1.0p-22f
inline void eval_conditioning(int family, float3 wo, float alpha, const float* a, const float* b, int single_lane,
                              float3 wi, const float* f, const float* pdf_lane, const float* weight, float* cond) {
  float3 t, bt;
  onb_from_normal(wi, &t, &bt);
  cond[0] = cond[1] = 0.0f;
  for (int k = 0; k < 4; ++k) {
    const float3 d = k == 0 ? t : k == 1 ? -t : k == 2 ? bt : -bt;
    const float3 w2 = normalize(wi + EPS_DIR * d);
    float f2[STOKES_NWL], p2[STOKES_NWL];
    bsdf_density(family, wo, alpha, a, b, single_lane, w2, f2, p2);
    for (int l = 0; l < STOKES_NWL; ++l) {
      if (!(weight[l] > 0.0f) || !(pdf_lane[l] > 0.0f)) continue;
      cond[0] = fmax(cond[0], fabs(p2[l] - pdf_lane[l]) / pdf_lane[l]);
      const float r = f[l] * fabs(wi.z) / pdf_lane[l];
      const float r2 = p2[l] > 0.0f ? f2[l] * fabs(w2.z) / p2[l] : 0.0f;
      cond[1] = fmax(cond[1], r > 0.0f ? fabs(r2 - r) / r : 0.0f);
    }
  }
}

/* count samples i = first .. first + count of conductor_sample / dielectric_sample with
 * u1..u4 = dimensions 0..3 of key(seed, i, 0). dirs[i − first] = (wi, s.pdf), or (0, 0, 0, −1)
 * when the sampler returned 0. For i − first < detail_count, a record of DETAIL floats at
 * detail[DETAIL (i − first)] (STOKES_NWL = 8):
 *   0 ok, 1 delta, 2 kept_lane, 3 s.pdf, 4..6 wi, 7 density(wi), 8..15 weight,
 *   16..23 f and 24..31 pdf_lane of the eval function at (wo, wi), 32, 33 the two
 *   conditioning numbers, 34 transmitted, 36..38 s.wm, 39..41 the half vector of the
 *   eval's geometry part for the lane the sample keeps (lane 0 when all), 44..51
 *   s.scale[l] times the Fresnel factor (F or 1 − F) at wo·s.wm. */
#define DETAIL 52
kernel void bsdf_samples(int family, float4 wo_alpha, int single_lane, int dispersive,
                         global const float* params, uint seed, int first, int count, int detail_count,
                         global float4* dirs, global float* detail) {
  const int g = get_global_id(0);
  if (g >= count) return;
  const int i = first + g;
  float a[STOKES_NWL], b[STOKES_NWL], f[STOKES_NWL], pdf_lane[STOKES_NWL];
  load_params(params, a, b);
  const uint key = rng_key(seed, (uint)i, 0u);
  const float u1 = rng_uniform(key, 0u), u2 = rng_uniform(key, 1u), u3 = rng_uniform(key, 2u),
              u4 = rng_uniform(key, 3u);
  const float3 wo = wo_alpha.xyz;
  const float alpha = wo_alpha.w;
  BsdfSample s;
  const int ok = family == FAMILY_CONDUCTOR
                     ? conductor_sample(wo, alpha, a, b, u1, u2, &s)
                     : dielectric_sample(wo, alpha, a, single_lane, dispersive, u1, u2, u3, u4, &s);
  dirs[g] = ok ? (float4)(s.wi, s.pdf) : (float4)(0.0f, 0.0f, 0.0f, -1.0f);
  if (g >= detail_count) return;
  global float* o = detail + DETAIL * (size_t)g;
  for (int q = 0; q < DETAIL; ++q) o[q] = 0.0f;
  o[0] = (float)ok;
  if (!ok) return;
  o[1] = (float)s.delta;
  o[2] = (float)s.kept_lane;
  o[3] = s.pdf;
  o[4] = s.wi.x;
  o[5] = s.wi.y;
  o[6] = s.wi.z;
  o[7] = bsdf_density(family, wo, alpha, a, b, single_lane, s.wi, f, pdf_lane);
  for (int l = 0; l < STOKES_NWL && l < 8; ++l) {
    o[8 + l] = s.weight[l];
    o[16 + l] = f[l];
    o[24 + l] = pdf_lane[l];
  }
  if (!s.delta) {
    float cond[2];
    eval_conditioning(family, wo, alpha, a, b, single_lane, s.wi, f, pdf_lane, s.weight, cond);
    o[32] = cond[0];
    o[33] = cond[1];
  }
  o[34] = (float)s.transmitted;
  o[36] = s.wm.x;
  o[37] = s.wm.y;
  o[38] = s.wm.z;
  float3 ewm = (float3)(0.0f, 0.0f, 0.0f);
  float scale[STOKES_NWL], spdf[STOKES_NWL];
  if (family == FAMILY_CONDUCTOR) {
    conductor_eval_geometry(wo, s.wi, alpha, scale, &ewm, spdf);
  } else {
    float3 wml[STOKES_NWL];
    dielectric_eval_geometry(wo, s.wi, alpha, a, single_lane, scale, wml, spdf);
    ewm = wml[single_lane >= 0 ? single_lane : s.kept_lane >= 0 ? s.kept_lane : 0];
  }
  o[39] = ewm.x;
  o[40] = ewm.y;
  o[41] = ewm.z;
  const float c = dot(wo, s.wm);
  for (int l = 0; l < STOKES_NWL && l < 8; ++l) {
    const float F = family == FAMILY_CONDUCTOR ? fresnel_conductor(c, a[l], b[l]) : fresnel_dielectric(c, a[l]);
    o[44 + l] = s.scale[l] * (s.transmitted ? 1.0f - F : F);
  }
}

/* Fresnel of the headers at cos_i per lane: out[0..8) = fresnel_conductor(c, a, b) or
 * fresnel_dielectric(c, a); out[8] = mean_fresnel(c, a, single_lane). */
kernel void fresnel_lanes(int family, float c, int single_lane, global const float* params, global float* out) {
  if (get_global_id(0) != 0) return;
  float a[STOKES_NWL], b[STOKES_NWL];
  load_params(params, a, b);
  for (int l = 0; l < STOKES_NWL; ++l)
    out[l] = family == FAMILY_CONDUCTOR ? fresnel_conductor(c, a[l], b[l]) : fresnel_dielectric(c, a[l]);
  out[STOKES_NWL] = mean_fresnel(c, a, single_lane);
}

/* ---- lights ---- */

/* The triangle `prim` parametrised by area, q(s, b) = p0 + √s (e1 + b (e2 − e1)), (s, b) ∈
 * [0,1]² (dA = area ds db), nt × nphi midpoint cells: out[i·nb + j] = light_pdf_triangle of
 * the direction from p to q at its distance, times the solid-angle-to-area Jacobian
 * |n·ω|/d², i.e. the density over area the pdf claims (pmf / area for uniform sampling). */
kernel void light_area_density(global const DeviceLight* lights, global const int* prim_light,
                               global const float4* positions, global const uint4* triangles, int prim, float4 p,
                               int ns, int nb, global float* out) {
  const int id = get_global_id(0);
  if (id >= ns * nb) return;
  const int i = id / nb, j = id % nb;
  const uint4 tri = triangles[prim];
  const float3 p0 = positions[tri.x].xyz, p1 = positions[tri.y].xyz, p2 = positions[tri.z].xyz;
  const float s = ((float)i + 0.5f) / (float)ns, bb = ((float)j + 0.5f) / (float)nb;
  const float3 q = p0 + sqrt(s) * ((p1 - p0) + bb * (p2 - p1));
  const float3 to = q - p.xyz;
  const float d = length(to);
  const float3 w = to / d;
  const float3 n = normalize(cross(p1 - p0, p2 - p0));
  out[id] = light_pdf_triangle(lights, prim_light, prim, w, d) * fabs(dot(n, w)) / (d * d);
}

/* light_choose at given u. */
kernel void light_choose_eval(global const DeviceLight* lights, uint count, int n, global const float* u,
                              global int* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  out[i] = light_choose(lights, count, u[i]);
}

/* n light samples from p with u0, u1, u2 = dimensions 0..2 of key(seed, i, 0). The BSDF at
 * p for the MIS check: a rough conductor in the frame (x, y, z) with wo and (n, k) from
 * params. out[16 i ..] = chosen light (light_choose(u0)), ok, delta, pdf, wi.xyz, dist,
 * point.xyz, the pdf of the direction as the emitter hit would compute it
 * (light_pdf_triangle at (wi, dist) for triangles, pmf · uniform_sphere_pdf for the
 * environment, 0 otherwise), the sum of the power heuristic weights of the light and the
 * BSDF strategies for wi, the BSDF pdf, Le[0], Le[NWL − 1]. */
kernel void light_samples(global const DeviceLight* lights, uint count, global const float* spectra,
                          global const float4* positions, global const uint4* triangles,
                          global const int* prim_light, float4 p, float4 wo_alpha, global const float* params,
                          global const float* lambda_in, uint seed, int n, global float* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  float lambda[STOKES_NWL], a[STOKES_NWL], b[STOKES_NWL], f[STOKES_NWL];
  for (int k = 0; k < STOKES_NWL; ++k) lambda[k] = lambda_in[k];
  load_params(params, a, b);
  const uint key = rng_key(seed, (uint)i, 0u);
  const float u0 = rng_uniform(key, 0u), u1 = rng_uniform(key, 1u), u2 = rng_uniform(key, 2u);
  global float* o = out + 16 * (size_t)i;
  for (int q = 0; q < 16; ++q) o[q] = 0.0f;
  const int chosen = light_choose(lights, count, u0);
  o[0] = (float)chosen;
  LightSample ls;
  const int ok = light_sample(lights, count, spectra, positions, triangles, p.xyz, lambda, u0, u1, u2, &ls, 0, 0, 0, 0);
  o[1] = (float)ok;
  if (!ok) return;
  o[2] = (float)ls.delta;
  o[3] = ls.pdf;
  o[4] = ls.wi.x;
  o[5] = ls.wi.y;
  o[6] = ls.wi.z;
  o[7] = ls.dist;
  if (!isinf(ls.dist)) {
    o[8] = ls.point.x;
    o[9] = ls.point.y;
    o[10] = ls.point.z;
  }
  const DeviceLight L = lights[chosen];
  float back = 0.0f;
  if (L.type == LIGHT_TRIANGLE) back = light_pdf_triangle(lights, prim_light, L.prim, ls.wi, ls.dist);
  else if (L.type == LIGHT_ENVIRONMENT) back = L.pmf * uniform_sphere_pdf();
  o[11] = back;
  float bsdf_pdf;
  conductor_eval(wo_alpha.xyz, ls.wi, wo_alpha.w, a, b, f, &bsdf_pdf);
  /* shade.cl weighs the light sample by power_heuristic(ls.pdf, bsdf pdf); sort.cl weighs
   * a BSDF-sampled ray reaching the same emitter by power_heuristic(bsdf pdf, light pdf) */
  if (!ls.delta) o[12] = power_heuristic(ls.pdf, bsdf_pdf) + power_heuristic(bsdf_pdf, back);
  o[13] = bsdf_pdf;
  o[14] = ls.Le.v[0];
  o[15] = ls.Le.v[STOKES_NWL - 1];
}

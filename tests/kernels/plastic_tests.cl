/* Test kernels for the plastic BSDF (kernels/plastic.h): samples from the real sampler with
 * rng.h's counter-based numbers, the real eval at the sampled directions, and the eval's pdf
 * at directions the host chooses (quadrature). Binning and statistics: tests/plastic_test.cpp.
 * The material comes from the host's own scene tables (build_scene_tables), so the rough
 * coating's albedo table is the renderer's. */
#include "rng.h"
#include "sampling.h"
#include "plastic.h"

#define PLASTIC_RECORD 12

/* out[PLASTIC_RECORD · i ..]: ok, delta, wi.xyz, sampled pdf, eval pdf, weight lane 0,
 * f lane 0 · cos θi / eval pdf, P_s, 0, 0 */
kernel void plastic_samples(global const DeviceMaterial* mats, global const float* spectra, float4 wo4,
                            global const float* rho_in, uint seed, int count, global float* out) {
  const int i = get_global_id(0);
  if (i >= count) return;
  const DeviceMaterial m = mats[0];
  float rho[STOKES_NWL];
  for (int k = 0; k < STOKES_NWL; ++k) rho[k] = rho_in[k];
  const float3 wo = wo4.xyz;
  PlasticLobes L;
  plastic_lobes(spectra, &m, wo, rho, &L);
  const uint key = rng_key(seed, (uint)i, 0u);
  const float u1 = rng_uniform(key, 0u), u2 = rng_uniform(key, 1u), u3 = rng_uniform(key, 2u);
  PlasticSample s;
  const int ok = plastic_sample(spectra, &m, &L, wo, u1, u2, u3, &s);
  global float* o = out + (size_t)PLASTIC_RECORD * i;
  for (int q = 0; q < PLASTIC_RECORD; ++q) o[q] = 0.0f;
  o[0] = (float)ok;
  o[10] = L.ps;
  if (!ok) return;
  o[1] = (float)s.delta;
  o[2] = s.wi.x;
  o[3] = s.wi.y;
  o[4] = s.wi.z;
  o[5] = s.pdf;
  float w[STOKES_NWL], f[STOKES_NWL], pdf;
  plastic_sample_weight(&L, &s, wo, w);
  o[7] = w[0];
  if (s.delta) return;
  plastic_eval(spectra, &m, &L, wo, s.wi, f, &pdf);
  o[6] = pdf;
  o[8] = pdf > 0.0f ? f[0] * s.wi.z / pdf : 0.0f;
}

/* out[i] = the eval pdf at dirs[i].xyz */
kernel void plastic_pdfs(global const DeviceMaterial* mats, global const float* spectra, float4 wo4,
                         global const float* rho_in, int count, global const float4* dirs, global float* out) {
  const int i = get_global_id(0);
  if (i >= count) return;
  const DeviceMaterial m = mats[0];
  float rho[STOKES_NWL];
  for (int k = 0; k < STOKES_NWL; ++k) rho[k] = rho_in[k];
  PlasticLobes L;
  plastic_lobes(spectra, &m, wo4.xyz, rho, &L);
  float f[STOKES_NWL], pdf;
  plastic_eval(spectra, &m, &L, wo4.xyz, dirs[i].xyz, f, &pdf);
  out[i] = pdf;
}

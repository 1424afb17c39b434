/* Test kernel for the rough BSDF eval functions (bsdf.h): the conductor's and the
 * dielectric's f and pdf for given pairs of directions, per lane, so that the host test
 * (tests/microfacet_eval_test.cpp) can compare them with its double-precision formulas. */
#include "sampling.h"
#include "microfacet.h"
#include "fresnel.h"
#include "bsdf.h"

/* Case i: wo_alpha[i] = (wo, α), wi[i] (unit, local frame), params[3 NWL i ..] = conductor
 * n per lane, conductor k per lane, dielectric η per lane. out[REC i ..]: 0..NWL-1
 * conductor f, NWL conductor pdf, NWL+1 .. 2NWL dielectric f, 2NWL+1 .. 3NWL dielectric
 * pdf per lane. */
#define REC (3 * STOKES_NWL + 1)
kernel void microfacet_eval(int n, global const float4* wo_alpha, global const float4* wi_in,
                            global const float* params, global float* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float3 wo = wo_alpha[i].xyz, wi = wi_in[i].xyz;
  const float alpha = wo_alpha[i].w;
  float cn[STOKES_NWL], ck[STOKES_NWL], eta[STOKES_NWL], f[STOKES_NWL], pdf_lane[STOKES_NWL];
  global const float* p = params + (size_t)3 * STOKES_NWL * i;
  for (int l = 0; l < STOKES_NWL; ++l) {
    cn[l] = p[l];
    ck[l] = p[STOKES_NWL + l];
    eta[l] = p[2 * STOKES_NWL + l];
  }
  global float* o = out + (size_t)REC * i;
  float pdf;
  conductor_eval(wo, wi, alpha, cn, ck, f, &pdf);
  for (int l = 0; l < STOKES_NWL; ++l) o[l] = f[l];
  o[STOKES_NWL] = pdf;
  dielectric_eval(wo, wi, alpha, eta, -1, f, pdf_lane);
  for (int l = 0; l < STOKES_NWL; ++l) {
    o[STOKES_NWL + 1 + l] = f[l];
    o[2 * STOKES_NWL + 1 + l] = pdf_lane[l];
  }
}

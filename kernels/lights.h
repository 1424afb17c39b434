/* Light sampling for next-event estimation and the light pdfs MIS needs at emitter hits.
 * Lights are chosen with probability proportional to their power (pmf/cdf in each
 * DeviceLight, computed on the host). Area lights are sampled uniformly by area and
 * converted to solid angle; the constant environment uniformly over the sphere, an image
 * environment from its image's distribution (environment.h). */
#ifndef STOKES_LIGHTS_H
#define STOKES_LIGHTS_H

#include "sampling.h"
#include "spectral.h"
#include "shared/path_state.h"
#include "spectrum_table.h"
#include "environment.h"
#include "texture.h"

#include "config.h"

typedef struct {
  float3 wi;    /* unit direction from the shading point to the light */
  float dist;   /* distance to the light sample (INFINITY for directional/environment) */
  float3 point; /* the sampled point on a finite light (area, point, spot) */
  float pdf;    /* solid-angle pdf including the choice of light; for delta lights the pmf */
  int delta;    /* 1 for point/spot/directional lights (no MIS) */
  SpectralLight Le; /* radiance (area, environment), or intensity/dist² resp. irradiance (delta) */
  int spectrum;     /* the light's spectrum row and the geometric factor of Le: */
  float scale;      /* Le(λ) = scale · spectrum(λ) at any wavelength (light_sample_at) */
  int env_row;      /* an image environment's block row (environment.h), or -1; */
  int texel;        /* then Le(λ) is pixel `texel`'s radiance */
  float dolp;       /* a polarised light (the sky): its degree of linear polarisation, */
  float3 evec;      /* and E-vector (⊥ wi); dolp 0 for every other light */
  int etex;         /* 1: an emissive texture's taps (texture.h: emission_taps) multiply Le */
  float4 etap[4];
} LightSample;

/* Index of the light chosen by u (binary search over the cdf). */
inline int light_choose(global const DeviceLight* lights, uint count, float u) {
  int lo = 0, hi = (int)count - 1;
  while (lo < hi) {
    const int mid = (lo + hi + 1) >> 1;
    if (lights[mid].cdf <= u) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/* An emissive triangle's unit normal (DeviceLight l, any address space), computed once on
 * the host (DeviceLight.dir). */
#define LIGHT_TRIANGLE_NORMAL(l) ((float3)((l).dir[0], (l).dir[1], (l).dir[2]))

/* Solid-angle pdf of reaching emissive triangle `prim` at distance `dist` along `wi`
 * (unit) from the shading point, as light sampling would have produced it. */
inline float light_pdf_triangle(global const DeviceLight* lights, global const int* prim_light, int prim,
                                float3 wi, float dist) {
  const int li = prim_light[prim];
  if (li < 0) return 0.0f;
  const float cos_l = fabs(dot(LIGHT_TRIANGLE_NORMAL(lights[li]), wi));
  if (cos_l <= 0.0f) return 0.0f;
  return lights[li].pmf * dist * dist / (cos_l * lights[li].area);
}

/* Samples a light as seen from p. Returns 0 when the sample carries nothing. */
inline int light_sample(global const DeviceLight* lights, uint count, global const float* spectra,
                        global const float4* positions, global const uint4* triangles, float3 p,
                        const float* lambda, float u0, float u1, float u2, LightSample* ls,
                        global const float2* texcoords, global const float2* texcoords1,
                        global const DeviceTexture* textures, global const float4* texels) {
  if (count == 0) return 0;
  const int li = light_choose(lights, count, u0);
  const DeviceLight L = lights[li];
  if (L.pmf <= 0.0f) return 0;
  float scale = 1.0f;
  ls->delta = 1;
  ls->env_row = -1;
  ls->texel = -1;
  ls->dolp = 0.0f;
  ls->evec = (float3)(0.0f);
  ls->etex = 0;
  switch (L.type) {
    case LIGHT_TRIANGLE: {
      const uint4 tri = triangles[L.prim];
      const float3 n = LIGHT_TRIANGLE_NORMAL(L);
      const float3 q = sample_triangle(positions[tri.x].xyz, positions[tri.y].xyz, positions[tri.z].xyz, u1, u2);
      const float3 to = q - p;
      const float d2 = dot(to, to);
      ls->point = q;
      if (!(d2 > 0.0f)) return 0;
      ls->dist = sqrt(d2);
      ls->wi = to / ls->dist;
      float cos_l = -dot(n, ls->wi);
      if (cos_l <= 0.0f) {
        if (!(L.flags & MATERIAL_FLAG_TWO_SIDED)) return 0;
        cos_l = -cos_l;
      }
      if (cos_l < 1e-7f) return 0;
      ls->pdf = L.pmf * d2 / (cos_l * L.area);
      ls->delta = 0;
      if (L.texture >= 0) { /* the barycentrics sample_triangle used */
        const DeviceTexture t = textures[L.texture];
        const float su = sqrt(u1);
        emission_taps(&t, triangles[L.prim], u2 * su, su - u2 * su, texcoords, texcoords1, texels, ls->etap);
        ls->etex = 1;
      }
      break;
    }
    case LIGHT_POINT:
    case LIGHT_SPOT: {
      ls->point = (float3)(L.pos[0], L.pos[1], L.pos[2]);
      const float3 to = ls->point - p;
      const float d2 = dot(to, to);
      if (!(d2 > 0.0f)) return 0;
      ls->dist = sqrt(d2);
      ls->wi = to / ls->dist;
      scale = 1.0f / d2;
      if (L.type == LIGHT_SPOT) {
        /* KHR_lights_punctual: smooth falloff between the outer and inner cone */
        const float c = dot(-ls->wi, (float3)(L.dir[0], L.dir[1], L.dir[2]));
        const float t = clamp((c - L.cos_outer) / fmax(L.cos_inner - L.cos_outer, 1e-6f), 0.0f, 1.0f);
        scale *= t * t;
        if (scale <= 0.0f) return 0;
      }
      ls->pdf = L.pmf;
      break;
    }
    case LIGHT_DIRECTIONAL:
      ls->wi = -(float3)(L.dir[0], L.dir[1], L.dir[2]);
      ls->dist = INFINITY;
      ls->pdf = L.pmf;
      break;
    case LIGHT_ENVIRONMENT_IMAGE: {
      global const float* e = env_block(spectra, L.prim);
      float pdf;
      if (!env_sample(e, u1, u2, &ls->wi, &ls->texel, &pdf)) return 0;
      ls->dist = INFINITY;
      ls->pdf = L.pmf * pdf;
      ls->delta = 0;
      ls->env_row = L.prim;
      ls->spectrum = SPECTRUM_NONE;
      ls->scale = 1.0f;
      vstoreN(env_radianceN(spectra, e, ls->texel, vloadN(0, lambda)), 0, ls->Le.v);
      return 1;
    }
    case LIGHT_ENVIRONMENT_SKY: { /* the tabulated distribution, the analytic sky */
      global const float* e = env_block(spectra, L.prim);
      float pdf;
      int texel;
      if (!env_sample(e, u1, u2, &ls->wi, &texel, &pdf)) return 0;
      scale = sky_value(e, ls->wi, &ls->dolp, &ls->evec);
      if (!(scale > 0.0f)) return 0;
      ls->dist = INFINITY;
      ls->pdf = L.pmf * pdf;
      ls->delta = 0;
      ls->spectrum = (int)e[7];
      ls->scale = scale;
      vstoreN(scale * spectrum_evalN(spectra, ls->spectrum, vloadN(0, lambda)), 0, ls->Le.v);
      return 1;
    }
    case LIGHT_SUN: { /* uniform in the cone of the disc; area = its 1 − cos(radius) */
      const float3 a = (float3)(L.dir[0], L.dir[1], L.dir[2]);
      const float cos_t = 1.0f - u1 * L.area;
      const float sin_t = sqrt(fmax(0.0f, 1.0f - cos_t * cos_t));
      const float3 t = normalize(fabs(a.x) > 0.5f ? cross(a, (float3)(0.0f, 1.0f, 0.0f)) : cross(a, (float3)(1.0f, 0.0f, 0.0f)));
      const float3 b = cross(a, t);
      const float phi = 2.0f * 3.14159265358979f * u2;
      ls->wi = normalize(cos_t * a + sin_t * (cos(phi) * t + sin(phi) * b));
      ls->dist = INFINITY;
      ls->pdf = L.pmf / (2.0f * 3.14159265358979f * L.area);
      ls->delta = 0;
      break;
    }
    default: /* LIGHT_ENVIRONMENT */
      ls->wi = sample_uniform_sphere(u1, u2);
      ls->dist = INFINITY;
      ls->pdf = L.pmf * uniform_sphere_pdf();
      ls->delta = 0;
      break;
  }
  ls->spectrum = L.spectrum;
  ls->scale = scale;
  floatN le = scale * spectrum_evalN(spectra, L.spectrum, vloadN(0, lambda));
  if (ls->etex) le *= emission_multiplier(ls->etap, vloadN(0, lambda));
  vstoreN(le, 0, ls->Le.v);
  return 1;
}

/* Le of a light sample at another wavelength (a fluorescent vertex's light-side batch). */
inline float light_sample_at(const LightSample* ls, global const float* spectra, float lambda) {
  if (ls->env_row >= 0) return env_radiance(spectra, env_block(spectra, ls->env_row), ls->texel, lambda);
  const float le = ls->scale * spectrum_eval(spectra, ls->spectrum, lambda);
  return ls->etex ? le * emission_multiplier_at(ls->etap, lambda) : le;
}

/* The light an escaping ray along d (unit) sees from the environment light `env`
 * (constant, image or sky) at the lanes' wavelengths, and the solid-angle pdf light
 * sampling gives that direction (the choice of the light included), for MIS. A sky also
 * sets its DoLP and E-vector there (sky_value); the others leave *dolp 0. */
inline floatN light_environment_le(global const DeviceLight* env, global const float* spectra, float3 d,
                                   floatN lambda, float* pdf, float* dolp, float3* evec) {
  *dolp = 0.0f;
  *evec = (float3)(0.0f);
  if (env->type == LIGHT_ENVIRONMENT_IMAGE || env->type == LIGHT_ENVIRONMENT_SKY) {
    global const float* e = env_block(spectra, env->prim);
    float p;
    const int texel = env_lookup(e, d, &p);
    *pdf = env->pmf * p;
    if (env->type == LIGHT_ENVIRONMENT_SKY) return sky_value(e, d, dolp, evec) * spectrum_evalN(spectra, (int)e[7], lambda);
    return env_radianceN(spectra, e, texel, lambda);
  }
  *pdf = env->pmf * uniform_sphere_pdf();
  return spectrum_evalN(spectra, env->spectrum, lambda);
}

/* A sky's sun disc seen along d (unit): its radiance (0 outside the disc or without a sun)
 * and the pdf light sampling gives that direction. */
inline floatN light_sun_le(global const DeviceLight* lights, global const DeviceLight* env, global const float* spectra,
                           float3 d, floatN lambda, float* pdf) {
  *pdf = 0.0f;
  if (env->type != LIGHT_ENVIRONMENT_SKY) return (floatN)(0.0f);
  const int si = (int)env_block(spectra, env->prim)[13];
  if (si < 0) return (floatN)(0.0f);
  global const DeviceLight* sun = lights + si;
  const float3 a = (float3)(sun->dir[0], sun->dir[1], sun->dir[2]);
  if (!(1.0f - dot(d, a) <= sun->area)) return (floatN)(0.0f);
  *pdf = sun->pmf / (2.0f * 3.14159265358979f * sun->area);
  return spectrum_evalN(spectra, sun->spectrum, lambda);
}

/* Queues the shadow ray of a light sample taken from p (geometric normal ng on the side
 * of the light when gcos > 0) and returns its slot in the shadow queue. The ray runs from
 * the offset origin to just short of the light point, so neither end can hit the surface
 * it lies on. */
/* The shadow ray itself: origin xyz (w = tmin 0) and direction xyz (w = tmax). */
inline void shadow_ray_make(const LightSample* ls, float3 p, float3 ng, float gcos, float4* o, float4* d) {
  const float3 origin = offset_ray_origin(p, gcos > 0.0f ? ng : -ng);
  float3 dir = ls->wi;
  float tmax = INFINITY;
  if (!isinf(ls->dist)) {
    const float3 to = ls->point - origin;
    tmax = length(to);
    dir = to / tmax;
    tmax *= 1.0f - 1e-4f;
  }
  *o = (float4)(origin, 0.0f);
  *d = (float4)(dir, tmax);
}

inline int shadow_ray_push(const LightSample* ls, float3 p, float3 ng, float gcos, int path,
                           global int* queue_counts, global float4* shadow_o, global float4* shadow_d,
                           global int* shadow_path) {
  float4 o, d;
  shadow_ray_make(ls, p, ng, gcos, &o, &d);
  const int s = atomic_inc(&queue_counts[QUEUE_SHADOW]);
  shadow_o[s] = o;
  shadow_d[s] = d;
  shadow_path[s] = path;
  return s;
}

#endif

/* An image environment (LIGHT_ENVIRONMENT_IMAGE) on the device: its block in the spectrum
 * table (host/render/environment_tables.h builds it), the lookup of a direction, the
 * radiance of a pixel per lane and the importance sampling of the image.
 *
 * The block starts at row `prim` of the spectrum table (DeviceLight.prim), as floats:
 *   [0..15]   header: width W, height H, bands (0: an RGB image), band start (nm), band
 *             step (nm), cos and sin of the rotation about +Y, the D65 row (RGB images)
 *   [16..]    the marginal CDF over the rows, H + 1 values (0 … 1)
 *             the conditional CDF of each row over its columns, H × (W + 1) values
 *             the pixels, row-major from the top row: RGB images float4 (c0, c1, c2, scale)
 *             per pixel (kernels/rgb_spectrum.h, times D65); spectral images `bands` values
 *             per pixel (linear between band centres, held beyond the ends)
 * The distribution picks a pixel with probability ∝ its luminance × its solid angle and
 * then a direction uniformly in solid angle inside it, so the pdf is piecewise constant in
 * solid angle, pixel by pixel, like the radiance (nearest pixel, no filtering).
 *
 * Orientation (docs/scene-format.md, host/scene/environment_image.h): image (u, v) looks
 * along R_y(rotation) (−sin θ sin φ, cos θ, sin θ cos φ), θ = π v, φ = 2π u. */
#ifndef STOKES_ENVIRONMENT_H
#define STOKES_ENVIRONMENT_H

#include "shared/scene_layout.h"
#include "spectrum_table.h"
#include "rgb_spectrum.h"
#include "lanes.h"

#define ENV_HEADER 16
#define ENV_PI 3.14159265358979323846f

inline global const float* env_block(global const float* spectra, int row) {
  return spectra + (size_t)row * SPECTRUM_SAMPLES;
}
inline int env_width(global const float* e) { return (int)e[0]; }
inline int env_height(global const float* e) { return (int)e[1]; }
inline global const float* env_marginal(global const float* e) { return e + ENV_HEADER; }
inline global const float* env_conditional(global const float* e, int y) {
  return e + ENV_HEADER + (env_height(e) + 1) + (size_t)y * (env_width(e) + 1);
}
inline global const float* env_pixels(global const float* e) {
  return e + ENV_HEADER + (env_height(e) + 1) + (size_t)env_height(e) * (env_width(e) + 1);
}

/* Solid angle of a pixel of row y. */
inline float env_pixel_omega(int w, int h, int y) {
  /* cos a − cos b = 2 sin((a + b)/2) sin((b − a)/2): no cancellation near the poles */
  const float dtheta2 = 0.5f * ENV_PI / (float)h;
  return 4.0f * ENV_PI / (float)w * sin(ENV_PI * ((float)y + 0.5f) / (float)h) * sin(dtheta2);
}

/* The index i of [0, n) with cdf[i] <= u < cdf[i + 1] (cdf[0] = 0, cdf[n] = 1). */
inline int env_cdf_find(global const float* cdf, int n, float u) {
  int lo = 0, hi = n - 1;
  while (lo < hi) {
    const int mid = (lo + hi + 1) >> 1;
    if (cdf[mid] <= u) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/* The pixel a world direction (unit) looks at, and the solid-angle pdf of sampling it
 * (without the choice of the light). */
inline int env_lookup(global const float* e, float3 d, float* pdf) {
  const int w = env_width(e), h = env_height(e);
  const float c = e[5], s = e[6];
  const float x = c * d.x - s * d.z, z = s * d.x + c * d.z; /* R_y(−rotation) d */
  float phi = atan2(-x, z);
  if (phi < 0.0f) phi += 2.0f * ENV_PI;
  const float v = acos(clamp(d.y, -1.0f, 1.0f)) / ENV_PI;
  const int col = clamp((int)(phi / (2.0f * ENV_PI) * (float)w), 0, w - 1);
  const int row = clamp((int)(v * (float)h), 0, h - 1);
  global const float* m = env_marginal(e);
  global const float* cc = env_conditional(e, row);
  *pdf = (m[row + 1] - m[row]) * (cc[col + 1] - cc[col]) / env_pixel_omega(w, h, row);
  return row * w + col;
}

/* Samples a direction from the image's distribution: its pixel and solid-angle pdf
 * (without the choice of the light); 0 when the image has no sampling density. */
inline int env_sample(global const float* e, float u1, float u2, float3* wi, int* texel, float* pdf) {
  const int w = env_width(e), h = env_height(e);
  global const float* m = env_marginal(e);
  const int row = env_cdf_find(m, h, u1);
  const float pr = m[row + 1] - m[row];
  if (!(pr > 0.0f)) return 0;
  global const float* cc = env_conditional(e, row);
  const int col = env_cdf_find(cc, w, u2);
  const float pc = cc[col + 1] - cc[col];
  if (!(pc > 0.0f)) return 0;
  const float fv = clamp((u1 - m[row]) / pr, 0.0f, 1.0f);
  const float fu = clamp((u2 - cc[col]) / pc, 0.0f, 1.0f);
  /* uniform in solid angle inside the pixel: cos θ uniform between the row's edges */
  const float c0 = cos(ENV_PI * (float)row / (float)h), c1 = cos(ENV_PI * (float)(row + 1) / (float)h);
  const float cos_t = mix(c0, c1, fv);
  const float sin_t = sqrt(fmax(0.0f, 1.0f - cos_t * cos_t));
  const float phi = 2.0f * ENV_PI * ((float)col + fu) / (float)w;
  const float x = -sin_t * sin(phi), z = sin_t * cos(phi);
  const float c = e[5], s = e[6];
  *wi = (float3)(c * x + s * z, cos_t, -s * x + c * z);
  *texel = row * w + col;
  *pdf = pr * pc / env_pixel_omega(w, h, row);
  return 1;
}

/* The radiance of pixel `texel` at the lanes' wavelengths. */
inline floatN env_radianceN(global const float* spectra, global const float* e, int texel, floatN lambda) {
  const int bands = (int)e[2];
  global const float* px = env_pixels(e);
  if (bands == 0) {
    const float4 c = vload4(texel, px);
    return rgb_sigmoid_lanes(c, lambda) * spectrum_evalN(spectra, (int)e[7], lambda);
  }
  global const float* v = px + (size_t)texel * bands;
  float l[STOKES_NWL], out[STOKES_NWL];
  vstoreN(lambda, 0, l);
  for (int k = 0; k < STOKES_NWL; ++k) {
    const float x = clamp((l[k] - e[3]) / e[4], 0.0f, (float)(bands - 1));
    const int i = min((int)x, max(bands - 2, 0));
    out[k] = bands == 1 ? v[0] : mix(v[i], v[i + 1], x - (float)i);
  }
  return vloadN(0, out);
}

/* The same at one wavelength. */
inline float env_radiance(global const float* spectra, global const float* e, int texel, float lambda) {
  const int bands = (int)e[2];
  global const float* px = env_pixels(e);
  if (bands == 0) {
    const float4 c = vload4(texel, px);
    const float x = clamp(mad(mad(c.x, lambda, c.y), lambda, c.z), -1e18f, 1e18f);
    return c.w * (0.5f + 0.5f * x * rsqrt(1.0f + x * x)) * spectrum_eval(spectra, (int)e[7], lambda);
  }
  global const float* v = px + (size_t)texel * bands;
  const float x = clamp((lambda - e[3]) / e[4], 0.0f, (float)(bands - 1));
  const int i = min((int)x, max(bands - 2, 0));
  return bands == 1 ? v[0] : mix(v[i], v[i + 1], x - (float)i);
}

/* The polarised sky (LIGHT_ENVIRONMENT_SKY, host/scene/environment_image.h SkyModel): its
 * block is an image's without pixels; header [7] the sky's spectrum row (its radiance at
 * γ = 0), [8..10] the direction toward the sun, [11] δ_max, [12] cos of the sun's angular
 * radius, [13] the sun's light index or -1. Returns (1 + cos²γ)/2 above the horizon (0
 * below) and sets the degree of linear polarisation δ_max sin²γ / (1 + cos²γ) and the
 * E-vector, ⊥ the plane of the sun, the observer and the sky point (0 where that plane is
 * not defined, at the sun and opposite it, where the DoLP is 0). */
inline float sky_value(global const float* e, float3 d, float* dolp, float3* evec) {
  *dolp = 0.0f;
  *evec = (float3)(0.0f);
  if (!(d.y > 0.0f)) return 0.0f;
  const float3 sun = (float3)(e[8], e[9], e[10]);
  const float c = clamp(dot(d, sun), -1.0f, 1.0f);
  const float c2 = c * c;
  const float3 n = cross(sun, d);
  const float len = length(n);
  if (len > 1e-6f) {
    *evec = n / len;
    *dolp = e[11] * (1.0f - c2) / (1.0f + c2);
  }
  return 0.5f * (1.0f + c2);
}

#endif

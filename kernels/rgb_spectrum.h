/* The RGB uplift of host/spectra/colour.h (the sigmoid-polynomial spectra of Jakob &
 * Hanika 2019) evaluated per lane on the device, for per-texel colours (textures,
 * environment images) that are too many to tabulate as spectra:
 *   s(λ) = ½ + x / (2 √(1 + x²)),  x = c0 λ² + c1 λ + c2,  λ in nm.
 * A texel stores float4 (c0, c1, c2, scale): s(λ)·scale. A reflectance has scale 1 (and so
 * stays in [0, 1] at every wavelength); an illuminant (rgb_illuminant_spectrum) has scale
 * 2·max(rgb) and is further multiplied by D65 from the spectrum table. The host fits the
 * coefficients (fit_sigmoid_polynomial) in double precision; as floats they change s by
 * less than 1e-5 over 360–830 nm. */
#ifndef STOKES_RGB_SPECTRUM_H
#define STOKES_RGB_SPECTRUM_H

#include "lanes.h"

inline floatN rgb_sigmoid_lanes(float4 c, floatN lambda) {
  /* |x| held below 1e18 so that x² stays finite in float (s is 0 or 1 to 1e-36 there) */
  const floatN x = clamp(mad(mad((floatN)(c.x), lambda, (floatN)(c.y)), lambda, (floatN)(c.z)),
                         -1e18f, 1e18f);
  return c.w * (0.5f + 0.5f * x * rsqrt(1.0f + x * x));
}

#endif

/* Spectrum lookup in the table of shared/scene_layout.h (1 nm grid, linear
 * interpolation, end values held outside the grid). */
#ifndef STOKES_SPECTRUM_TABLE_H
#define STOKES_SPECTRUM_TABLE_H

#include "shared/scene_layout.h"
#include "lanes.h"

inline float spectrum_eval(global const float* table, int row, float lambda) {
  if (row < 0) return 0.0f;
  const float x = clamp(lambda - SPECTRUM_LAMBDA_MIN, 0.0f, (float)(SPECTRUM_SAMPLES - 1));
  const int i = min((int)x, SPECTRUM_SAMPLES - 2);
  const float f = x - (float)i;
  global const float* r = table + (size_t)row * SPECTRUM_SAMPLES;
  return mix(r[i], r[i + 1], f);
}

/* The same at every lane of a batch: the arithmetic as vectors, the table reads per lane. */
inline floatN spectrum_evalN(global const float* table, int row, floatN lambda) {
  if (row < 0) return (floatN)(0.0f);
  const floatN x = clamp(lambda - SPECTRUM_LAMBDA_MIN, 0.0f, (float)(SPECTRUM_SAMPLES - 1));
  /* (intN)(...): min(intN, int) is valid OpenCL, but Oclgrind 21.10 returns garbage lanes
   * for the scalar-argument form of integer vector min (docs/testing.md) */
  const intN i = min(convert_intN(x), (intN)(SPECTRUM_SAMPLES - 2));
  const floatN f = x - convert_floatN(i);
  global const float* r = table + (size_t)row * SPECTRUM_SAMPLES;
  int idx[STOKES_NWL];
  float a[STOKES_NWL], b[STOKES_NWL];
  vstoreN(i, 0, idx);
  for (int k = 0; k < STOKES_NWL; ++k) {
    a[k] = r[idx[k]];
    b[k] = r[idx[k] + 1];
  }
  return mix(vloadN(0, a), vloadN(0, b), f);
}

#endif

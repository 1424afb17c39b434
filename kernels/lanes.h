/* The batch of STOKES_NWL wavelength lanes as one OpenCL vector, floatN = float4, float8
 * or float16. On a CPU device the batch is the natural SIMD axis (N = 8 fills an AVX
 * register, and PoCL vectorises explicit vector types reliably where it cannot vectorise
 * a work-item's divergent code across work-items); a GPU compiler splits the vector into
 * scalar lanes at no loss. A path's lanes are contiguous in the pool (path_args.h, LANE),
 * so vloadN(path, buffer) reads them all. */
#ifndef STOKES_LANES_H
#define STOKES_LANES_H

#include "config.h"

#define STOKES_CAT_(a, b) a##b
#define STOKES_CAT(a, b) STOKES_CAT_(a, b)
typedef STOKES_CAT(float, STOKES_NWL) floatN;
typedef STOKES_CAT(int, STOKES_NWL) intN;
#define vloadN STOKES_CAT(vload, STOKES_NWL)
#define vstoreN STOKES_CAT(vstore, STOKES_NWL)
#define convert_intN STOKES_CAT(convert_int, STOKES_NWL)
#define convert_floatN STOKES_CAT(convert_float, STOKES_NWL)

/* 0, 1, ..., N − 1 */
#if STOKES_NWL == 4
#define LANE_INDEX ((floatN)(0.0f, 1.0f, 2.0f, 3.0f))
#elif STOKES_NWL == 8
#define LANE_INDEX ((floatN)(0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f))
#else
#define LANE_INDEX \
  ((floatN)(0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f, 8.0f, 9.0f, 10.0f, 11.0f, 12.0f, 13.0f, 14.0f, 15.0f))
#endif

/* The four lanes that remain after folding the batch in halves with `op`. */
#if STOKES_NWL == 16
#define LANES_FOLD4_(v, op) op(op((v).lo, (v).hi).lo, op((v).lo, (v).hi).hi)
#elif STOKES_NWL == 8
#define LANES_FOLD4_(v, op) op((v).lo, (v).hi)
#else
#define LANES_FOLD4_(v, op) (v)
#endif
#define LANES_ADD_(a, b) ((a) + (b))

/* The largest lane (NaN lanes ignored, as fmax does). */
inline float lanes_max(floatN v) {
  const float4 f = LANES_FOLD4_(v, fmax);
  return fmax(fmax(f.x, f.y), fmax(f.z, f.w));
}
inline float lanes_sum(floatN v) {
  const float4 f = LANES_FOLD4_(v, LANES_ADD_);
  return (f.x + f.y) + (f.z + f.w);
}
/* 1 when some lane is > 0. */
inline int lanes_any_positive(floatN v) { return lanes_max(v) > 0.0f; }

/* The x, y and z of N consecutive float4s (a polarised path's sensor rows of one component,
 * path_row + COMP(c, 0, path)) as lane vectors: 16-float loads and swizzles instead of
 * N strided scalar reads. */
#define LANES_X_(a) (a).s048c
#define LANES_Y_(a) (a).s159d
#define LANES_Z_(a) (a).s26ae
inline void lanes_xyz(global const float4* v, floatN* x, floatN* y, floatN* z) {
  global const float* f = (global const float*)v;
#if STOKES_NWL == 4
  const float16 a = vload16(0, f);
  *x = LANES_X_(a);
  *y = LANES_Y_(a);
  *z = LANES_Z_(a);
#elif STOKES_NWL == 8
  const float16 a = vload16(0, f), b = vload16(1, f);
  *x = (float8)(LANES_X_(a), LANES_X_(b));
  *y = (float8)(LANES_Y_(a), LANES_Y_(b));
  *z = (float8)(LANES_Z_(a), LANES_Z_(b));
#else
  const float16 a = vload16(0, f), b = vload16(1, f), c = vload16(2, f), d = vload16(3, f);
  *x = (float16)(LANES_X_(a), LANES_X_(b), LANES_X_(c), LANES_X_(d));
  *y = (float16)(LANES_Y_(a), LANES_Y_(b), LANES_Y_(c), LANES_Y_(d));
  *z = (float16)(LANES_Z_(a), LANES_Z_(b), LANES_Z_(c), LANES_Z_(d));
#endif
}

#endif

/* The parameter lists every wavefront kernel shares, so kernels and the host agree on
 * one order (host/render/integrator.cpp sets them with set_pool_args / set_scene_args).
 * Buffer meanings: shared/path_state.h (pool) and shared/scene_layout.h (scene). */
#ifndef STOKES_PATH_ARGS_H
#define STOKES_PATH_ARGS_H

#include "shared/path_state.h"
#include "shared/scene_layout.h"

#define PATH_POOL_PARAMS                                                                  \
  uint pool, global float4 *ray_o, global float4 *ray_d, global float4 *hit,              \
      global uint *path_pixel, global uint *path_sample, global uint *path_depth,         \
      global uint *path_flags, global float *path_lambda, global float *path_beta,        \
      global float *path_radiance, global float *path_prev_pdf, global float4 *path_row,   \
      global float4 *path_frame

#define SCENE_PARAMS                                                                      \
  global const float4 *positions, global const float4 *normals,                           \
      global const uint4 *triangles, global const DeviceMaterial *materials,              \
      global const float *spectra, global const DeviceLight *lights, uint light_count,    \
      global const int *prim_light, int environment_light, float4 scene_sphere

/* The fluorescent state's pool buffers (shared/path_state.h), after PATH_POOL_PARAMS. */
#define FLUO_POOL_PARAMS                                                                  \
  global float *fluo_lambda, global float *fluo_column, global float *fluo_radiance,      \
      global float *crosstalk, global uint *fluo_material
#define CROSSTALK(i, j, p) (((size_t)(i) * STOKES_NWL + (j)) * pool + (p))

/* Index of wavelength k of path i in the per-wavelength pool buffers. */
#define LANE(k, i) ((size_t)(k) * pool + (i))

/* Stokes components the film records: 1 (intensity, S0) or 4 (S0..S3, --stokes); the
 * polarised state carries that many Mueller rows. */
#ifndef STOKES_ROWS
#define STOKES_ROWS 1
#endif
/* Component c (row c) of wavelength k of path i: c = 0 is LANE(k, i). */
#define COMP(c, k, i) (((size_t)(c) * STOKES_NWL + (k)) * pool + (i))

/* The path's throughput as seen by the sensor's intensity: beta for plain paths, the
 * first component of the Mueller row for polarised ones. */
#define SENSOR_FILTER_LANE(flags, k, i) \
  (((flags) & PATH_FLAG_POLARISED) ? path_row[LANE(k, i)].x : path_beta[LANE(k, i)])
/* ... and for Stokes component c: a plain path records unpolarised light in S0 only. */
#define SENSOR_FILTER_COMP(flags, c, k, i)                                   \
  (((flags) & PATH_FLAG_POLARISED) ? path_row[COMP(c, k, i)].x              \
                                   : ((c) == 0 ? path_beta[LANE(k, i)] : 0.0f))

/* RNG dimensions: generate uses 0..7, bounce d uses 8 + 16 d .. 8 + 16 d + 15. */
#define DIM_BOUNCE(depth, j) (8u + 16u * (depth) + (j))

#endif

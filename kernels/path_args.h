/* The one parameter list of every wavefront kernel, generated from the declarations of
 * shared/path_state.h (the pool and its queues), shared/scene_layout.h (the scene) and
 * shared/wavefront_params.h (the run's constants and the film), so that the kernels and
 * the host (host/render/wavefront_args.h binds them, once) cannot disagree on an order.
 *
 *   kernel void k(WAVEFRONT_PARAMS)         declares them all
 *   helper(..., WAVEFRONT_ARGS)             passes them all on to an inline helper
 *
 * A kernel reads what it needs and ignores the rest; per launch only the counter block
 * (queue_counts) changes. */
#ifndef STOKES_PATH_ARGS_H
#define STOKES_PATH_ARGS_H

#include "config.h"
#include "shared/path_state.h"
#include "shared/scene_layout.h"
#include "shared/wavefront_params.h"

#define STOKES_POOL_PARAM_(name, type, extent, state) , global type* name
#define STOKES_POOL_ARG_(name, type, extent, state) , name
#define STOKES_PARAM_(name, decl) , decl name
#define STOKES_ARG_(name, decl) , name

#define WAVEFRONT_PARAMS                                                        \
  uint pool STOKES_POOL_FIELDS(STOKES_POOL_PARAM_) STOKES_SCENE_FIELDS(STOKES_PARAM_) \
      STOKES_RUN_FIELDS(STOKES_PARAM_) STOKES_FILM_FIELDS(STOKES_PARAM_)
#define WAVEFRONT_ARGS                                                          \
  pool STOKES_POOL_FIELDS(STOKES_POOL_ARG_) STOKES_SCENE_FIELDS(STOKES_ARG_)    \
      STOKES_RUN_FIELDS(STOKES_ARG_) STOKES_FILM_FIELDS(STOKES_ARG_)

/* The current ray queue half and the one the shade kernels fill for the next bounce. */
#define RAY_QUEUE_IN (ray_queues + (size_t)queue_counts[QUEUE_PARITY] * pool)
#define RAY_QUEUE_OUT (ray_queues + (size_t)(1 - queue_counts[QUEUE_PARITY]) * pool)
/* The shade kernel `id`'s queue (STOKES_SHADE_QUEUES). */
#define SHADE_QUEUE(id) (shade_queues + (size_t)(id) * pool)

/* Layouts of the pool's per-lane buffers (shared/path_state.h): path-major, a path's lanes
 * contiguous (one vector load of STOKES_NWL floats, whatever order the queues visit the
 * paths in). `pool` is unused but kept so that the indexing reads the same everywhere. */
/* Index of wavelength k of path i in the PER_LANE buffers. */
#define LANE(k, i) ((size_t)(i) * STOKES_NWL + (k))
/* Component c (row c) of wavelength k of path i in the PER_COMPONENT buffers: c = 0 is
 * LANE(k, i). */
#define COMP(c, k, i) (((size_t)(i) * STOKES_ROWS + (c)) * STOKES_NWL + (k))
/* Entry (i, j) of path p's crosstalk (PER_CROSSTALK). */
#define CROSSTALK(i, j, p) (((size_t)(p) * STOKES_NWL + (i)) * STOKES_NWL + (j))

/* The path's throughput as seen by Stokes component c of the sensor: beta for a plain
 * path (which records unpolarised light in S0 only), the first entry of its Mueller row c
 * for a polarised one. */
#define SENSOR_FILTER_COMP(flags, c, k, i)                                   \
  (((flags) & PATH_FLAG_POLARISED) ? path_row[COMP(c, k, i)].x              \
                                   : ((c) == 0 ? path_beta[LANE(k, i)] : 0.0f))

/* A path that ended this bounce: queued for accumulate, which frees its slot. */
inline void path_finish(int path, global uint* path_flags, global int* finished_queue, global int* queue_counts) {
  path_flags[path] &= ~PATH_FLAG_ALIVE;
  finished_queue[atomic_inc(&queue_counts[QUEUE_FINISHED])] = path;
}
#define PATH_FINISH(path) path_finish((path), path_flags, finished_queue, queue_counts)
/* A path that goes on: queued for extension in the next bounce. */
#define PATH_CONTINUE(path) (RAY_QUEUE_OUT[atomic_inc(&queue_counts[QUEUE_NEXT])] = (path))

#endif

/* The path kernel (CPU devices): generate, extend, sort and shade in one work-item, bounce
 * after bounce, until the path ends. It runs the same per-path functions as the wavefront
 * stages (generate.h, extend.h, sort.h and the shade families' vertex functions of
 * STOKES_SHADE_QUEUES), in
 * the same order, so a path's image is the same bit for bit; what it saves is the
 * wavefront's traffic between stages: no queue pushes between extend, sort and shade, a
 * path's state stays in the core's caches from one bounce to the next, and one launch
 * covers every bounce. Shadow rays are traced in the vertex functions
 * (STOKES_PATH_KERNEL, shade_common.h).
 *
 * On a GPU the divergence of whole paths in one work-item costs more than the traffic,
 * so the host runs the wavefront stages there; on a CPU, where PoCL runs a work-group's
 * work-items one after another, divergence costs nothing.
 *
 * A vertex whose shade kernel this program does not hold (none, by construction: the
 * STOKES_VERTEX_* rules below are the host's "built when" rules of integrator.cpp) is queued
 * for that kernel as in the wavefront, and the host's loop takes it from there.
 *
 * Counters (queue_counts, for the host's statistics): QUEUE_TRACED_RAYS the extension rays
 * after the camera's, QUEUE_TRACED_SHADE + q the vertices of each shade family; each
 * work-group adds its work-items' tallies once, when all its paths have ended. */
#define STOKES_PATH_KERNEL 1 /* shadow rays traced in the vertex functions (shade_common.h) */
#include "path_args.h"
#include "generate.h"
#include "extend.h"
#include "sort.h"
#include "shade_plain.h"
#include "shade_polarised.h"
#if STOKES_FLUORESCENCE
#include "shade_fluorescent.h"
#endif

/* One vertex through its family's function, or VERTEX_NOT_HERE when this program does not
 * shade that family (the STOKES_SHADE_QUEUES "built when" column, as kernel options). */
#define VERTEX_NOT_HERE (-1)
#define STOKES_VERTEX_ALWAYS(vertex, family, path) vertex(family, path, WAVEFRONT_ARGS)
#define STOKES_VERTEX_SHEETS(vertex, family, path) vertex(family, path, WAVEFRONT_ARGS)
#if STOKES_POLARISATION
#define STOKES_VERTEX_PLAIN_FRESNEL(vertex, family, path) VERTEX_NOT_HERE
#define STOKES_VERTEX_POLARISED(vertex, family, path) vertex(family, path, WAVEFRONT_ARGS)
#if STOKES_ROWS == 4 || !STOKES_DEPOLARISED_RETURN
#define STOKES_VERTEX_POLARISED_DIFFUSE(vertex, family, path) vertex(family, path, WAVEFRONT_ARGS)
#else
#define STOKES_VERTEX_POLARISED_DIFFUSE(vertex, family, path) VERTEX_NOT_HERE
#endif
#else
#define STOKES_VERTEX_PLAIN_FRESNEL(vertex, family, path) vertex(family, path, WAVEFRONT_ARGS)
#define STOKES_VERTEX_POLARISED(vertex, family, path) VERTEX_NOT_HERE
#define STOKES_VERTEX_POLARISED_DIFFUSE(vertex, family, path) VERTEX_NOT_HERE
#endif
#if STOKES_FLUORESCENCE
#define STOKES_VERTEX_FLUORESCENT(vertex, family, path) vertex(family, path, WAVEFRONT_ARGS)
#else
#define STOKES_VERTEX_FLUORESCENT(vertex, family, path) VERTEX_NOT_HERE
#endif

#define STOKES_VERTEX_CASE_(id, kernel, file, when, vertex, family) \
  case id:                                                          \
    return STOKES_VERTEX_##when(vertex, family, path);

/* 1: the path goes on, 0: it ended, VERTEX_NOT_HERE: queue `queue` is not shaded here. */
inline int shade_here(int queue, int path, WAVEFRONT_PARAMS) {
  switch (queue) {
    STOKES_SHADE_QUEUES(STOKES_VERTEX_CASE_)
  }
  return VERTEX_NOT_HERE;
}

/* One path from ray-queue entry i to its end (or to a shade kernel this program lacks);
 * its tallies (the extension rays after the camera's, then the vertices of each shade
 * family) go to `tally`. */
STOKES_INLINE void trace_path(int i, local uint* tally, WAVEFRONT_PARAMS) {
  const int first_new = queue_counts[QUEUE_RAY] - queue_counts[QUEUE_GEN_COUNT];
  /* the ray queue: the paths that go on, then this bounce's new ones, which start here */
  const int path = i < first_new ? RAY_QUEUE_IN[i] : generate_path(i - first_new, WAVEFRONT_ARGS);
  uint rays = 0, vertices[QUEUE_SHADE_COUNT];
  for (int q = 0; q < QUEUE_SHADE_COUNT; ++q) vertices[q] = 0;
  int goes_on;
  for (;;) {
    const int queue = sort_queue(path, extend_path(path, WAVEFRONT_ARGS), WAVEFRONT_ARGS);
    if (queue == SORT_ENDED) {
      goes_on = 0;
      break;
    }
    const int r = shade_here(queue, path, WAVEFRONT_ARGS);
    if (r == VERTEX_NOT_HERE) { /* to its shade kernel, as in the wavefront */
      SHADE_QUEUE(queue)[atomic_inc(&queue_counts[QUEUE_SHADE + queue])] = path;
      goes_on = 1;
      break;
    }
    vertices[queue]++;
    if (!r) {
      goes_on = 0;
      break;
    }
    rays++;
  }
  tally[0] = rays;
  for (int q = 0; q < QUEUE_SHADE_COUNT; ++q) tally[1 + q] = vertices[q];
  if (goes_on) return;
  /* A run whose film is accumulated from the slots (QUEUE_ACCUMULATE_SLOTS: every path of
   * the run ends in this launch) reads no finished queue. */
  if (queue_counts[QUEUE_ACCUMULATE_SLOTS])
    path_flags[path] &= ~PATH_FLAG_ALIVE;
  else
    PATH_FINISH(path);
}

/* The statistics' tallies: each work-item writes its own row of a local array, and one
 * work-item adds the group's sums to the global counters. (One atomic per path on the
 * shared counters made the two cores fight over their cache line, and even an atomic on
 * local memory, a locked instruction that waits for the path's stores to drain, cost a
 * tenth of the kernel's own time on short-path scenes.) */
#define TRACE_TALLIES (1 + QUEUE_SHADE_COUNT)
kernel void trace_paths(WAVEFRONT_PARAMS) {
  local uint tallies[TRACE_GROUP_MAX * TRACE_TALLIES];
  const int i = get_global_id(0), lid = get_local_id(0);
  local uint* tally = tallies + lid * TRACE_TALLIES;
  if (i < queue_counts[QUEUE_RAY]) {
    trace_path(i, tally, WAVEFRONT_ARGS);
  } else {
    for (int t = 0; t < TRACE_TALLIES; ++t) tally[t] = 0;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  if (lid == 0) {
    const int n = get_local_size(0);
    for (int t = 0; t < TRACE_TALLIES; ++t) {
      uint sum = 0;
      for (int w = 0; w < n; ++w) sum += tallies[w * TRACE_TALLIES + t];
      if (sum) atomic_add(&queue_counts[t == 0 ? QUEUE_TRACED_RAYS : QUEUE_TRACED_SHADE + t - 1], (int)sum);
    }
  }
}

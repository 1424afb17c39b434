/* The path pool and its queues: declared once here, read by the host (C++, which
 * allocates and binds every buffer from these lists: host/render/path_pool.h) and by the
 * kernels (OpenCL C 1.2, whose parameter lists are generated from them: path_args.h).
 *
 * Every path in the pool carries a flags word. The "sticky" bits (docs/architecture.md,
 * "Path states") decide which shade kernels a path runs in: once set they stay set for
 * the rest of the path.
 */
#ifndef STOKES_PATH_STATE_H
#define STOKES_PATH_STATE_H

#define PATH_FLAG_POLARISED   1u /* throughput is Mueller rows (sticky) */
#define PATH_FLAG_FLUORESCENT 2u /* throughput has a crosstalk matrix (sticky) */
#define PATH_FLAG_ALIVE       4u /* the slot holds a live path */
#define PATH_FLAG_SPECULAR    8u /* the last bounce was a delta lobe (no MIS on emitter hits) */
#define PATH_FLAG_SINGLE_WAVELENGTH 16u /* dispersion kept one wavelength of the batch */
#define PATH_FLAG_DEPOLARISED 64u /* plain after a depolarising event: with 4 Stokes rows,
                                     only row 0 can become non-zero again */
#define PATH_FLAG_CROSSTALK 128u /* fluorescent: the crosstalk is stored as a full matrix (after a
                                    second fluorescent event), not as its light-side batch
                                    weights (fluo_weight) */
#define PATH_FLAG_THROUGH_SHEET 32u /* crossed a sheet since its last non-delta vertex: light
                                       found now could not have been found by NEE (shadow
                                       rays stop at sheets), so it gets MIS weight 1 */

#define HIT_NONE (-1) /* hit_prim of a ray that hit nothing */
#define HIT_INVALID (-2) /* hit_prim of a ray that was not traced: its origin or direction is
                            not finite, or the direction is zero (extend.h); the path ends */

/* ---- the path pool ---------------------------------------------------------------------
 * Structure of arrays, P slots (the scalar `pool` every kernel receives). One line per
 * buffer: X(name, element type, extent, state)
 *   extent  PER_PATH       1 element per slot, entry of slot i at i
 *           PER_LANE       STOKES_NWL elements, lane k of slot i at LANE(k, i) = i·N + k
 *           PER_COMPONENT  STOKES_ROWS · STOKES_NWL elements, component c of lane k at
 *                          COMP(c, k, i) = (i·ROWS + c)·N + k
 *           PER_CROSSTALK  STOKES_NWL² elements, CROSSTALK(i, j, p) = (p·N + i)·N + j
 *           (path-major: a path's lanes are contiguous, so a kernel that visits paths in
 *           queue order still reads each path's lanes with one vector load)
 *   state   ALWAYS | POLARISED | FLUORESCENT: the buffer is allocated only when that path
 *           state is built (otherwise a one-element token buffer is bound)
 * The name is also the kernels' parameter name.
 *
 *   ray_o     origin xyz, w = tmin;  ray_d  direction xyz (unit), w = tmax
 *   hit       x = t, y = u, z = v (barycentrics of v1, v2), w = triangle (int bits,
 *             HIT_NONE on a miss, HIT_INVALID for a ray that could not be traced)
 *   path_pixel    pixel index y · width + x
 *   path_sample   sample index within the pixel (with pixel and seed: the RNG stream)
 *   path_depth    bounces so far;   path_flags  PATH_FLAG_* bits
 *   path_lambda   the wavelengths of the batch (nm)
 *   path_beta     plain throughput
 *   path_radiance radiance gathered so far (not yet divided by the wavelength pdf:
 *                 accumulate does that), STOKES_ROWS Stokes components per lane
 *   path_prev_pdf solid-angle pdf of the last BSDF sample (MIS at emitter hits)
 *   path_eta_scale the product of η² over the path's refractions (roulette.h)
 *   path_row      polarised state: the sensor's Mueller rows per wavelength, STOKES_ROWS of
 *                 them (a path is polarised when PATH_FLAG_POLARISED is set; its beta is
 *                 then unused)
 *   path_frame    polarised state: xyz = the Stokes reference frame vector of light
 *                 arriving along the current ray (⊥ the ray; kernels/mueller.h)
 *
 * Fluorescent state (kernels/shade_fluorescent.cl). After a path's first fluorescent
 * event, lambda, beta/row, radiance and everything the other kernels see describe its
 * LIGHT side: a plain (or polarised) path at the new wavelengths λ'_j, which the other
 * kernels shade unchanged. What maps that light side onto the camera's wavelengths λ_i:
 *   fluo_lambda    the camera-side wavelengths λ_i
 *   fluo_column    the camera side's response to unpolarised light a_c,i (Stokes column:
 *                  the S0 entries of its rows)
 *   fluo_radiance  camera-side radiance gathered so far R_c,i
 *   fluo_weight    after one fluorescent event: the light-side batch weights k_j of C
 *   crosstalk      after a second one (PATH_FLAG_CROSSTALK): C_ij in full (light-side
 *                  lane j to camera lane i); not touched before
 *   fluo_material  the material of the (first) fluorescent event
 * The camera's radiance of the path is R_c,i + a_c,i Σ_j C_ij L_j, L = radiance (S0 of the
 * light side: re-emitted light is unpolarised); accumulate forms it once per path. After
 * one fluorescent event C_ij = F(λ'_j → λ_i) k_j is not stored but recomputed there from
 * the light-side wavelengths, the material and k_j (fluo_weight, N floats a path laid out
 * like path_beta, so the fold reads one short line of its own instead of the head of the
 * N² crosstalk block). After a second event the composed C is stored in full in crosstalk
 * (PATH_FLAG_CROSSTALK) and fluo_weight is no longer read.
 *
 * Shadow rays (one per path per bounce at most, P entries):
 *   shadow_o       origin xyz, w = tmin;   shadow_d  direction xyz, w = tmax
 *   shadow_path    the path the ray belongs to; ~path (< 0): its contribution is in the
 *                  camera's wavelengths and goes to fluo_radiance (fluorescent vertices)
 *   shadow_contrib its contribution if unoccluded, laid out like path_radiance
 *   shadow_visible 1 = unoccluded (connect_any_hit, the traversal-only stage)
 *
 * Queues (path indices, int):
 *   ray_queues     two halves of P: paths whose ray needs a closest hit, read from half
 *                  `parity` (QUEUE_PARITY) and written, for the next bounce, to the other
 *   shade_queues   QUEUE_SHADE_COUNT parts of P, one per shade kernel (STOKES_SHADE_QUEUES)
 *   finished_queue paths that ended this bounce, for accumulate; their slots are where
 *                  generate starts new paths next bounce
 *   fluo_queue     the fluorescent ones among them (accumulate_fluorescent)
 *   free_queue     a stack of the other slots without a path (the pool's at the start of
 *                  a pass, and finished slots generate did not take), for generate
 */
#define STOKES_POOL_FIELDS(X)                           \
  X(ray_o, float4, PER_PATH, ALWAYS)                    \
  X(ray_d, float4, PER_PATH, ALWAYS)                    \
  X(hit, float4, PER_PATH, ALWAYS)                      \
  X(path_pixel, uint, PER_PATH, ALWAYS)                 \
  X(path_sample, uint, PER_PATH, ALWAYS)                \
  X(path_depth, uint, PER_PATH, ALWAYS)                 \
  X(path_flags, uint, PER_PATH, ALWAYS)                 \
  X(path_lambda, float, PER_LANE, ALWAYS)               \
  X(path_beta, float, PER_LANE, ALWAYS)                 \
  X(path_radiance, float, PER_COMPONENT, ALWAYS)        \
  X(path_prev_pdf, float, PER_PATH, ALWAYS)             \
  X(path_eta_scale, float, PER_PATH, ALWAYS)            \
  X(path_row, float4, PER_COMPONENT, POLARISED)         \
  X(path_frame, float4, PER_PATH, POLARISED)            \
  X(fluo_lambda, float, PER_LANE, FLUORESCENT)          \
  X(fluo_column, float, PER_COMPONENT, FLUORESCENT)     \
  X(fluo_radiance, float, PER_COMPONENT, FLUORESCENT)   \
  X(fluo_weight, float, PER_LANE, FLUORESCENT)          \
  X(crosstalk, float, PER_CROSSTALK, FLUORESCENT)       \
  X(fluo_material, uint, PER_PATH, FLUORESCENT)         \
  X(shadow_o, float4, PER_PATH, ALWAYS)                 \
  X(shadow_d, float4, PER_PATH, ALWAYS)                 \
  X(shadow_path, int, PER_PATH, ALWAYS)                 \
  X(shadow_contrib, float, PER_COMPONENT, ALWAYS)       \
  X(shadow_visible, uint, PER_PATH, ALWAYS)             \
  X(ray_queues, int, PER_RAY_QUEUES, ALWAYS)            \
  X(shade_queues, int, PER_SHADE_QUEUES, ALWAYS)        \
  X(finished_queue, int, PER_PATH, ALWAYS)              \
  X(fluo_queue, int, PER_PATH, FLUORESCENT)             \
  X(free_queue, int, PER_PATH, ALWAYS)                  \
  X(queue_counts, int, COUNTERS, ALWAYS)

/* ---- the shade kernels -----------------------------------------------------------------
 * One queue and one kernel each:
 *   X(queue id, kernel name, source file, built when, vertex function, material family)
 *   when  PLAIN_FRESNEL  unless the polarised state runs (then the POL_ kernels shade
 *                        Fresnel surfaces)
 *         ALWAYS | SHEETS (the scene has sheets) | POLARISED (the polarised state runs)
 *         POLARISED_DIFFUSE (the polarised state runs and keeps rows at diffuse surfaces:
 *                        4 Stokes rows, or the depolarised return switched off)
 *         FLUORESCENT (the fluorescent state runs)
 *   vertex(family, path, WAVEFRONT_ARGS) shades one vertex and returns 1 when the path goes
 *   on: the kernel `kernel name` runs it over its queue (SHADE_QUEUE_KERNEL), the path
 *   kernel of trace.cl calls it in its loop (on CPU devices). */
#define STOKES_SHADE_QUEUES(X)                                                                                      \
  X(SHADE_DIFFUSE, shade_diffuse, "shade.cl", ALWAYS, shade_vertex, MATERIAL_DIFFUSE) /* plain paths */               \
  X(SHADE_CONDUCTOR, shade_conductor, "shade.cl", PLAIN_FRESNEL, shade_vertex, MATERIAL_CONDUCTOR) /* unpolarised */  \
  X(SHADE_DIELECTRIC, shade_dielectric, "shade.cl", PLAIN_FRESNEL, shade_vertex, MATERIAL_DIELECTRIC)                 \
  X(SHADE_SHEET, shade_sheet, "shade_polarised.cl", SHEETS, sheet_vertex, 0) /* either state */                      \
  X(SHADE_POL_CONDUCTOR, shade_pol_conductor, "shade_polarised.cl", POLARISED, shade_pol_vertex, MATERIAL_CONDUCTOR)   \
  X(SHADE_POL_DIELECTRIC, shade_pol_dielectric, "shade_polarised.cl", POLARISED, shade_pol_vertex,                   \
    MATERIAL_DIELECTRIC)                                                                                            \
  X(SHADE_POL_DIFFUSE, shade_pol_diffuse, "shade_polarised.cl", POLARISED_DIFFUSE, shade_pol_vertex,                 \
    MATERIAL_DIFFUSE)                                                                                               \
  X(SHADE_FLUORESCENT, shade_fluorescent, "shade_fluorescent.cl", FLUORESCENT, shade_fluorescent_vertex,              \
    MATERIAL_FLUORESCENT)                                                                                           \
  X(SHADE_PLASTIC, shade_plastic, "shade.cl", PLAIN_FRESNEL, plastic_vertex, MATERIAL_PLASTIC) /* unpolarised */      \
  X(SHADE_POL_PLASTIC, shade_pol_plastic, "shade_polarised.cl", POLARISED, plastic_pol_vertex, MATERIAL_PLASTIC)

#define STOKES_SHADE_QUEUE_ID(id, kernel, file, when, vertex, family) id,
enum { STOKES_SHADE_QUEUES(STOKES_SHADE_QUEUE_ID) QUEUE_SHADE_COUNT };

/* ---- the counter block (queue_counts, int) ---------------------------------------------
 * Written by the host once per bounce (the control entries and zeroed counters), read
 * back by it after sort (the shade counts) and at the end of the bounce. */
enum {
  QUEUE_RAY = 0,           /* paths in the current ray queue half (extend, sort) */
  QUEUE_PARITY,            /* which half of ray_queues is current (control) */
  QUEUE_NEXT,              /* paths queued for the next bounce (the other half) */
  QUEUE_SHADOW,            /* shadow rays (connect) */
  QUEUE_FINISHED,          /* paths that ended this bounce (accumulate) */
  QUEUE_FLUO,              /* fluorescent ones among them (accumulate_fluorescent) */
  QUEUE_FREE,              /* control: slots on the free stack before generate */
  QUEUE_RECYCLED,          /* control: the paths that ended last bounce, whose slots
                              (finished_queue[0 .. RECYCLED)) generate takes first */
  QUEUE_ACCUMULATE,        /* control: what accumulate adds to the film: the RECYCLED
                              paths, or (a run that fits the pool, at its end) the pixels
                              0 .. ACCUMULATE − 1 of the run, each from its GEN_SAMPLES
                              consecutive slots (p·GEN_SAMPLES + j), in slot order, which
                              is pixel order and then sample order */
  QUEUE_ACCUMULATE_SLOTS,  /* control: 1 = accumulate reads slots directly, 0 = the
                              finished queue */
  QUEUE_GEN_COUNT,         /* control: camera rays generate starts this bounce */
  QUEUE_GEN_PIXEL,         /* control: the pixel of the first of them */
  QUEUE_GEN_SAMPLE,        /* control: the sample index within the pixel of the first */
  QUEUE_GEN_SAMPLES,       /* control: samples per pixel started together: the g-th camera
                              ray is pixel GEN_PIXEL + g / GEN_SAMPLES, sample GEN_SAMPLE +
                              g % GEN_SAMPLES (1 with regeneration) */
  QUEUE_SHADE,             /* first of the shade counters, QUEUE_SHADE + SHADE_* */
  QUEUE_STATE = QUEUE_SHADE + QUEUE_SHADE_COUNT, /* path-state statistics (sort, with
                              -D STOKES_STATE_STATS=1): + (POLARISED ? 1 : 0) + (FLUORESCENT ? 2 : 0) */
  QUEUE_TRACED_RAYS = QUEUE_STATE + 4, /* the path kernel (trace.cl): extension rays after
                              the camera's */
  QUEUE_TRACED_SHADE,      /* the path kernel: vertices of each shade family, + SHADE_* */
  QUEUE_COUNT = QUEUE_TRACED_SHADE + QUEUE_SHADE_COUNT
};

/* The path kernel's work-groups have at most this many work-items (trace.cl sums its
 * statistics' tallies per group in a local array of this size; the host caps the launch). */
#define TRACE_GROUP_MAX 64

#endif

/* Path-state flags and queue layout, shared by host and kernels.
 *
 * Every path in the pool carries a flags word. The "sticky" bits (DESIGN.md, "the four
 * path states") decide which shade kernels a path runs in: once set they stay set for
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
                                    second fluorescent event), not as its light-side batch */
#define PATH_FLAG_THROUGH_SHEET 32u /* crossed a sheet since its last non-delta vertex: light
                                       found now could not have been found by NEE (shadow
                                       rays stop at sheets), so it gets MIS weight 1 */

/* Queue counters live in one small int buffer, one slot per queue. */
#define QUEUE_RAY     0 /* paths whose ray needs a closest hit (extend) */
#define QUEUE_SHADOW  1 /* shadow rays needing an any-hit test (connect) */
#define QUEUE_NEXT    2 /* paths that scattered and need extension next bounce */
#define QUEUE_SHADE   3 /* first of the shade queues, QUEUE_SHADE + SHADE_*: */
#define SHADE_DIFFUSE 0        /* plain paths (polarised ones are depolarised first) */
#define SHADE_CONDUCTOR 1      /* plain paths, unpolarised Fresnel (polarisation off) */
#define SHADE_DIELECTRIC 2     /* plain paths, unpolarised Fresnel (polarisation off) */
#define SHADE_SHEET 3          /* polarizers, retarders, rotators, filters, either state */
#define SHADE_POL_CONDUCTOR 4  /* Mueller rows, complex Fresnel */
#define SHADE_POL_DIELECTRIC 5 /* Mueller rows, complex Fresnel */
#define SHADE_POL_DIFFUSE 6    /* polarised paths at diffuse surfaces (4 Stokes rows, or
                                  with the depolarised return switched off) */
#define SHADE_FLUORESCENT 7     /* fluorescent surfaces, any state (kernels/shade_fluorescent.cl) */
#define QUEUE_SHADE_COUNT 8
/* Path-state statistics (sort counts the paths it sees in each state when built with
 * -D STOKES_STATE_STATS=1): QUEUE_STATE + (POLARISED ? 1 : 0) + (FLUORESCENT ? 2 : 0). */
#define QUEUE_STATE   (QUEUE_SHADE + QUEUE_SHADE_COUNT)
#define QUEUE_COUNT   (QUEUE_STATE + 4)

#define HIT_NONE (-1) /* hit_prim of a ray that hit nothing */

/* Buffers of the path pool (structure of arrays, one entry per path slot, P slots):
 *   ray_o    float4  origin xyz, w = tmin
 *   ray_d    float4  direction xyz (unit), w = tmax
 *   hit      float4  x = t, y = u, z = v (barycentrics of v1, v2), w = triangle (int bits,
 *                    HIT_NONE on a miss)
 *   pixel    uint    pixel index y * width + x
 *   sample   uint    sample index within the pixel (with pixel and seed: the RNG stream)
 *   depth    uint    bounces so far
 *   flags    uint    PATH_FLAG_* bits
 *   lambda   float   STOKES_NWL wavelengths per path, entry k of path i at k * P + i (nm)
 *   beta     float   plain throughput, same indexing as lambda
 *   radiance float   radiance gathered so far (not yet divided by the wavelength pdf:
 *                    accumulate does that), STOKES_ROWS Stokes components per lane,
 *                    component c of lane k at (c·N + k)·P + i
 *   prev_pdf float   solid-angle pdf of the last BSDF sample (MIS at emitter hits)
 *   row      float4  polarised state: the sensor's Mueller rows per wavelength, STOKES_ROWS
 *                    of them (1, or 4 for Stokes output), row c of lane k at (c·N + k)·P + i (a path is polarised when PATH_FLAG_POLARISED is
 *                    set; its beta is then unused). Allocated only when polarisation is on
 *                    and the scene has polarising parts.
 *   frame    float4  polarised state: xyz = the Stokes reference frame vector of light
 *                    arriving along the current ray (⊥ the ray; kernels/mueller.h)
 *
 * Fluorescent state (allocated only when fluorescence is on and the scene has fluorescent
 * materials; kernels/shade_fluorescent.cl). After a path's first fluorescent event, lambda,
 * beta/row, radiance and everything the other kernels see describe its LIGHT side: a plain
 * (or polarised) path at the new wavelengths λ'_j, which the other kernels shade unchanged.
 * What maps that light side onto the camera's wavelengths λ_i is kept here:
 *   fluo_lambda    float  the camera-side wavelengths λ_i, LANE(i, p)
 *   fluo_column    float  the camera side's response to unpolarised light a_c,i (Stokes
 *                         column: the S0 entries of its rows), COMP(c, i, p)
 *   fluo_radiance  float  camera-side radiance gathered so far R_c,i, COMP(c, i, p)
 *   fluo_material  uint   the material of the fluorescent event
 *   crosstalk      float  C_ij (light-side lane j to camera lane i), (i·N + j)·P + p
 * The camera's radiance of the path is R_c,i + a_c,i Σ_j C_ij L_j, L = radiance (S0 of the
 * light side: re-emitted light is unpolarised, so its other components stay 0); accumulate
 * forms it once per path. After one fluorescent event C_ij = F(λ'_j → λ_i) k_j is not
 * stored but recomputed there from the light-side wavelengths (lambda), the material and
 * k_j (kept in crosstalk's first row, (0·N + j)·P + p): N floats of traffic instead of N².
 * After a second event the composed C is stored in full (PATH_FLAG_CROSSTALK).
 *
 * Shadow queue entries (one per shadow ray):
 *   shadow_o float4  origin xyz, w = tmin;   shadow_d float4 direction xyz, w = tmax
 *   shadow_path int  the path the ray belongs to; ~path (< 0): its contribution is in the
 *                    camera's wavelengths and goes to fluo_radiance (fluorescent vertices)
 *   shadow_visible uint  1 = unoccluded
 *   shadow_contrib float  its contribution if unoccluded, laid out like radiance
 */

#endif

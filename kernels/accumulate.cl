/* Wavefront stage 6, accumulate: adds the radiance of finished paths to their pixels:
 * when a run of pixels fits in the pool, once at its end, a pixel per work-item over its
 * slots in order (the film is swept in memory order, a pixel's samples one after another);
 * otherwise every bounce, the paths that ended last bounce (finished_queue[0 .. RECYCLED)),
 * before generate reuses their slots. No two work-items touch one pixel (with regeneration
 * a pass starts one sample per pixel), each pixel receives its samples in sample order and
 * the sum is the same whatever the work-group size, the slots, the queue order or how many
 * samples a run draws per pixel.
 *
 * The batch estimator of ∫ g(λ) dλ is Σ_k g(λ_k) / (N p(λ_k)) (stratified importance
 * sampling, wavelength.h). XYZ receives ∫ L x̄ dλ / ∫ ȳ dλ (a constant spectral radiance 1
 * has Y = 1) that way.
 *
 * The bands are a ratio of two such sums over the same lanes: with w_k = 1 / (N p(λ_k)) and
 * [k ∈ b] the lanes that fell in band b of width Δ, band b of a pixel receives
 * Σ w_k L_k [k ∈ b] / Δ in film_bands and Σ w_k [k ∈ b] / Δ in film_band_weights (every
 * lane, whatever it carries: a path that brought nothing still tells how much of the band
 * was sampled), and its estimate is their quotient, formed on the host once the films are
 * combined (host/film/band_estimator.h). Over n samples the first sum divided by n is the
 * unbiased estimate of the band average (1/Δ)∫_b L dλ and the second converges to 1, so
 * the quotient converges to the band average; a spectrum flat over the band gives its
 * value exactly at any sample count, so a band carries the noise of the transport and not
 * that of the wavelength draw (docs/rendering.md, "Spectral bands"). The weights are
 * shared by the STOKES_ROWS components (S0..S3).
 *
 * --clamp (sample_clamp > 0): before any of that, each lane's spectral radiance S0 is
 * limited to sample_clamp and its S1..S3 scaled by the same factor (clamp_factor), so the
 * bands, ratios of lanes' values, never exceed it; 0: nothing is touched.
 *
 * A sample any of whose additions (any wavelength, any Stokes component) is NaN or
 * infinite is left out whole and counted (film_counters[FILM_NONFINITE_SAMPLES]): the film
 * only ever receives finite values.
 *
 * A fluorescent path's radiance is on its light side; its camera-side radiance is formed
 * here, once per path (shared/path_state.h): R_c,i + a_c,i Σ_j C_ij L_j at the camera's
 * wavelengths λ_i (N² work): in accumulate_film with the other samples of its pixel when a
 * run is read from its slots, else in its own kernel over those paths only. */
#include "path_args.h"
#include "spectrum_table.h"
#include "wavelength.h"
#if STOKES_FLUORESCENCE
#include "fluorescent_state.h"
#endif

/* What the film needs of a batch's wavelengths, computed once for every Stokes component:
 * the estimator's weight 1 / (N p(λ_k)), the band of each lane and the CIE observer. A lane
 * outside the bands keeps the nearest band's index (band, always a valid index when there
 * are bands) with in_band 0: it adds +0 there, which leaves any band as it was (a band is
 * never −0, the film starts at +0 and +0 + −0 = +0), so the film's loops over the lanes
 * need no branch per lane. */
typedef struct {
  floatN inv_np, x, y, z;
  intN in_band; /* −1: lane k falls in band band[k]; 0: outside the bands */
  int band[STOKES_NWL];
} FilmLanes;

/* (fills *f rather than returning the struct: inlined into the kernel's loop, a struct
 * return leaves llvm.experimental.noalias.scope.decl behind, which Oclgrind cannot run) */
STOKES_INLINE void film_lanes(const float* lambda, FilmLanes* f, WAVEFRONT_PARAMS) {
  const floatN lam = vloadN(0, lambda);
  f->inv_np = 1.0f / (STOKES_NWL * wavelength_pdfN(lam));
  const intN b = convert_intN(floor((lam - band_start) / band_step));
  f->in_band = b >= (intN)(0) && b < (intN)(band_count);
  /* (vector bounds: Oclgrind 21.10 mishandles the scalar-argument forms, spectrum_table.h) */
  vstoreN(max(min(b, (intN)(band_count - 1)), (intN)(0)), 0, f->band);
  f->x = spectrum_evalN(spectra, SPECTRUM_CIE_X, lam);
  f->y = spectrum_evalN(spectra, SPECTRUM_CIE_Y, lam);
  f->z = spectrum_evalN(spectra, SPECTRUM_CIE_Z, lam);
}

/* What component c of a path's radiance adds to its pixel: each lane's share of its band
 * and the XYZ sums. */
typedef struct {
  float band[STOKES_NWL]; /* lane k's addition to band fl->band[k] (+0 outside the bands, or
                             when the lane carries nothing) */
  float x, y, z;          /* Σ_k w_k x̄(λ_k), ... (before the 1 / ∫ ȳ dλ) */
  int live;               /* some lane carries something (else nothing is added) */
} FilmAdd;

/* The film's additions of component c of a path's radiance L_k at the batch's wavelengths;
 * 0 when any of them (any lane, or XYZ) is NaN or infinite: then the whole sample is left
 * out (accumulate's callers), whatever the other components hold. */
inline int film_weigh(const FilmLanes* fl, const float* L, FilmAdd* a, WAVEFRONT_PARAMS) {
  const floatN Ln = vloadN(0, L);
  const intN live = Ln != 0.0f; /* lanes that carry nothing add nothing (NaN != 0: live) */
  a->live = any(live);
  if (!a->live) return 1;
  const floatN w = select((floatN)(0.0f), Ln * fl->inv_np, live);
  const floatN band = w / band_step;
  vstoreN(select((floatN)(0.0f), band, fl->in_band), 0, a->band);
  /* (scaled by inv_y_integral where they are added, in one expression as always: the
   * compiler may fuse that product into the addition) */
  a->x = lanes_sum(w * fl->x);
  a->y = lanes_sum(w * fl->y);
  a->z = lanes_sum(w * fl->z);
  return all(isfinite(band)) && isfinite(a->x * inv_y_integral) && isfinite(a->y * inv_y_integral) &&
         isfinite(a->z * inv_y_integral);
}

/* Adds component c (weighed by film_weigh) to its pixel. */
inline void film_add(uint pixel, int c, const FilmLanes* fl, const FilmAdd* a, WAVEFRONT_PARAMS) {
  if (!a->live) return;
  global float* bands = film_bands + ((size_t)pixel * STOKES_ROWS + c) * band_count;
  if (band_count > 0)
    for (int k = 0; k < STOKES_NWL; ++k) bands[fl->band[k]] += a->band[k];
  const size_t o = ((size_t)pixel * STOKES_ROWS + c) * 3;
  film_xyz[o + 0] += a->x * inv_y_integral;
  film_xyz[o + 1] += a->y * inv_y_integral;
  film_xyz[o + 2] += a->z * inv_y_integral;
}

/* The wavelength weights w_k / Δ of a sample that was added, to the bands its lanes fell
 * in (once per sample, for every lane: the denominators of the band estimates). */
inline void film_add_weights(uint pixel, const FilmLanes* fl, WAVEFRONT_PARAMS) {
  if (band_count <= 0) return;
  global float* weights = film_band_weights + (size_t)pixel * band_count;
  float w[STOKES_NWL];
  vstoreN(select((floatN)(0.0f), fl->inv_np / band_step, fl->in_band & isfinite(fl->inv_np)), 0, w);
  for (int k = 0; k < STOKES_NWL; ++k) weights[fl->band[k]] += w[k];
}

/* --clamp (sample_clamp > 0): the factor of each lane that limits its S0 radiance to
 * sample_clamp, by which all its Stokes components are scaled (the lane's polarisation
 * kept); 1 where S0 is at most the clamp (NaN: 1, the sample is dropped as before). */
inline floatN clamp_factor(floatN L0, WAVEFRONT_PARAMS) {
  return select((floatN)(1.0f), sample_clamp / L0, L0 > sample_clamp);
}

/* A sample with a value that is not finite: not added (neither its radiance nor its count:
 * the pixel's mean is over the samples that were; host/render/device_film.cpp), counted. */
inline void sample_dropped(WAVEFRONT_PARAMS) { atomic_inc(&film_counters[FILM_NONFINITE_SAMPLES]); }

/* A finished path's pixel has one more sample. (Its slot, still in the finished queue, is
 * where generate starts a new path next bounce.) */
inline void sample_done(int i, WAVEFRONT_PARAMS) { film_samples[path_pixel[i]] += 1u; }

/* Path i's sample, weighed into add[0 .. STOKES_ROWS − 1]: added to its pixel when every row
 * was finite, else counted as dropped (and the pixel does not count it). */
inline void film_commit(int i, int finite, const FilmLanes* fl, const FilmAdd* add, WAVEFRONT_PARAMS) {
  if (!finite) {
    sample_dropped(WAVEFRONT_ARGS);
    return;
  }
  for (int c = 0; c < STOKES_ROWS; ++c) film_add(path_pixel[i], c, fl, &add[c], WAVEFRONT_ARGS);
  film_add_weights(path_pixel[i], fl, WAVEFRONT_ARGS);
  sample_done(i, WAVEFRONT_ARGS);
}

#if STOKES_FLUORESCENCE
/* Adds fluorescent path i to its pixel: its camera-side radiance
 * R_c,i + a_c,i Σ_j C_ij L_j at the camera wavelengths (the N² fold). */
inline void accumulate_fluorescent_path(int i, WAVEFRONT_PARAMS) {
  const uint flags = path_flags[i];
  float lambda[STOKES_NWL], lx[STOKES_NWL], Lx[STOKES_NWL], w[STOKES_NWL], row[STOKES_NWL], light_side[STOKES_NWL],
      L[STOKES_NWL];
  int lit = 0; /* some light-side lane gathered light (else every Σ_j C_ij L_j is 0: C is not formed) */
  for (int k = 0; k < STOKES_NWL; ++k) {
    lx[k] = path_lambda[LANE(k, i)];
    Lx[k] = path_radiance[COMP(0, k, i)];
    lit |= Lx[k] != 0.0f;
  }
  ExcitationCells cells; /* the light side's grid positions, once for all N rows */
  if (lit) {
    crosstalk_weights(pool, i, flags, fluo_weight, w);
    crosstalk_cells(i, flags, lx, fluorescence_table, materials, fluo_material, &cells);
  }
  for (int k = 0; k < STOKES_NWL; ++k) {
    lambda[k] = fluo_lambda[LANE(k, i)];
    float s = 0.0f;
    if (lit) {
      crosstalk_load_row(pool, i, flags, k, lx, &cells, w, fluorescence_table, materials, fluo_lambda, crosstalk,
                         fluo_material, row);
      for (int j = 0; j < STOKES_NWL; ++j) s += Lx[j] != 0.0f ? row[j] * Lx[j] : 0.0f; /* (no inf · 0) */
    }
    light_side[k] = s;
  }
  FilmLanes fl;
  film_lanes(lambda, &fl, WAVEFRONT_ARGS);
  FilmAdd add[STOKES_ROWS];
  int finite = 1;
  float f[STOKES_NWL]; /* --clamp: each lane's factor, from S0 (row 0, formed first) */
  for (int c = 0; c < STOKES_ROWS; ++c) {
    for (int k = 0; k < STOKES_NWL; ++k)
      L[k] = fluo_radiance[COMP(c, k, i)] + fluo_column[COMP(c, k, i)] * light_side[k];
    if (sample_clamp > 0.0f) {
      if (c == 0) vstoreN(clamp_factor(vloadN(0, L), WAVEFRONT_ARGS), 0, f);
      for (int k = 0; k < STOKES_NWL; ++k) L[k] *= f[k];
    }
    finite &= film_weigh(&fl, L, &add[c], WAVEFRONT_ARGS);
  }
  film_commit(i, finite, &fl, add, WAVEFRONT_ARGS);
}
#endif

/* Adds path i to its pixel. A fluorescent path (its radiance is on the light side) is folded
 * here too when the run's paths are read from their slots (a pixel's samples one after
 * another in one work-item, so the pixel receives them in sample order, as one per run);
 * from the finished queue it is queued for accumulate_fluorescent instead, so that the N²
 * fold runs in a launch over those paths only (a pixel has one sample in that queue). */
inline void accumulate_path(int i, int from_slots, WAVEFRONT_PARAMS) {
#if STOKES_FLUORESCENCE
  if (path_flags[i] & PATH_FLAG_FLUORESCENT) {
    if (from_slots)
      accumulate_fluorescent_path(i, WAVEFRONT_ARGS);
    else
      fluo_queue[atomic_inc(&queue_counts[QUEUE_FLUO])] = i;
    return;
  }
#endif
  float lambda[STOKES_NWL], L[STOKES_NWL];
  vstoreN(vloadN(i, path_lambda), 0, lambda);
  FilmLanes fl;
  film_lanes(lambda, &fl, WAVEFRONT_ARGS);
  FilmAdd add[STOKES_ROWS];
  int finite = 1;
  const int clamped = sample_clamp > 0.0f;
  const floatN f = clamped ? clamp_factor(vloadN((size_t)i * STOKES_ROWS, path_radiance), WAVEFRONT_ARGS) : (floatN)(1.0f);
  for (int c = 0; c < STOKES_ROWS; ++c) {
    const floatN Lc = vloadN((size_t)i * STOKES_ROWS + c, path_radiance);
    vstoreN(clamped ? Lc * f : Lc, 0, L);
    finite &= film_weigh(&fl, L, &add[c], WAVEFRONT_ARGS);
  }
  film_commit(i, finite, &fl, add, WAVEFRONT_ARGS);
}

/* A hint that the caches fetch what run q's work-item reads and writes (its slots'
 * wavelengths and radiance, its pixel's bands, weights and XYZ), issued one work-item ahead:
 * the film and the pool are far larger than the caches and each pixel's part is touched once
 * per run, so without it accumulate waits on those misses. With STOKES_PREFETCH only (the
 * host sets it for PoCL's CPU devices, where OpenCL's prefetch() is a no-op): elsewhere
 * nothing (Oclgrind 21.10, say, cannot run llvm.prefetch). Changes no value. */
inline void film_prefetch_run(int q, int per_pixel, WAVEFRONT_PARAMS) {
#if STOKES_PREFETCH
  const size_t slot = (size_t)q * per_pixel;
  const uint pixel = path_pixel[slot];
  for (int o = 0; o < per_pixel * STOKES_NWL; o += 16) __builtin_prefetch(path_lambda + slot * STOKES_NWL + o, 0, 3);
  for (int o = 0; o < per_pixel * STOKES_ROWS * STOKES_NWL; o += 16)
    __builtin_prefetch(path_radiance + slot * STOKES_ROWS * STOKES_NWL + o, 0, 3);
  for (int o = 0; o < STOKES_ROWS * band_count; o += 16)
    __builtin_prefetch(film_bands + (size_t)pixel * STOKES_ROWS * band_count + o, 1, 3);
  for (int o = 0; o < band_count; o += 16) __builtin_prefetch(film_band_weights + (size_t)pixel * band_count + o, 1, 3);
  __builtin_prefetch(film_xyz + (size_t)pixel * STOKES_ROWS * 3, 1, 3);
#endif
}

/* The paths that ended last bounce (the finished queue), or at the end of a run that fits
 * the pool its pixels, one work-item each: a pixel's GEN_SAMPLES paths lie in consecutive
 * slots and are added in sample order, so the pixel's part of the film stays in the core's
 * cache over its samples (the host draws several samples per pixel in a run on CPU devices;
 * a fluorescent sample is folded in its turn, accumulate_path). */
kernel void accumulate_film(WAVEFRONT_PARAMS) {
  const int q = get_global_id(0);
  if (q >= queue_counts[QUEUE_ACCUMULATE]) return;
  if (queue_counts[QUEUE_ACCUMULATE_SLOTS]) {
    const int per_pixel = queue_counts[QUEUE_GEN_SAMPLES];
    if (q + 1 < queue_counts[QUEUE_ACCUMULATE]) film_prefetch_run(q + 1, per_pixel, WAVEFRONT_ARGS);
    for (int j = 0; j < per_pixel; ++j) accumulate_path(q * per_pixel + j, 1, WAVEFRONT_ARGS);
  } else {
    accumulate_path(finished_queue[q], 0, WAVEFRONT_ARGS);
  }
}

#if STOKES_FLUORESCENCE
/* The fluorescent paths accumulate_film queued (a run accumulated from the finished queue). */
kernel void accumulate_fluorescent(WAVEFRONT_PARAMS) {
  const int q = get_global_id(0);
  if (q >= queue_counts[QUEUE_FLUO]) return;
  accumulate_fluorescent_path(fluo_queue[q], WAVEFRONT_ARGS);
}
#endif

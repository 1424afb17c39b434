/* A path vertex at a fluorescent surface (any path state), for shade_fluorescent.cl and
 * trace.cl; used only when fluorescence is on and the scene has fluorescent materials
 * (-D STOKES_FLUORESCENCE=1).
 * The re-radiation model and the light-side batch: fluorescence.h; the buffers of the
 * fluorescent state: shared/path_state.h.
 *
 * The path arrives with a filter whose response to unpolarised light is a_c,k (c the
 * Stokes component the sensor records, k the lane of its current wavelengths): β_k for a
 * plain path, the S0 entries of its Mueller rows for a polarised one. Both lobes are
 * Lambertian, hence depolarising, so that column is all the vertex needs.
 *
 *   next-event estimation: one light sample, both lobes evaluated (the elastic one at the
 *     current wavelengths, the fluorescent one through the crosstalk X from a new
 *     light-side batch), MIS-weighted against cosine sampling
 *   continuation: the elastic lobe with probability 1 − P_F (same wavelengths, weight
 *     r / (1 − P_F)), or the fluorescent lobe with probability P_F: the path continues at
 *     the light-side batch as a plain, unpolarised path, and C = X / P_F maps it back
 *     (the light side's throughput starts at β'_j = Σ_i |a_0,i| C_ij; of C / β' only the
 *     batch weights k_j and the material are stored, fluorescent_state.h). P_F follows the two lobes' expected contributions under the scene's light.
 *
 * A path that is fluorescent already (a second fluorescent event on its light side) folds
 * what its light side gathered so far into the camera's radiance and composes the
 * crosstalks: C ← C · diag(a) · X / P_F (N³, and rare). */
#ifndef STOKES_SHADE_FLUORESCENT_H
#define STOKES_SHADE_FLUORESCENT_H

#include "shade_common.h"
#include "sample_dims.h"
#include "sampling.h"
#include "spectral.h"
#include "spectrum_table.h"
#include "lights.h"
#include "vertex.h"
#include "fluorescence.h"
#include "fluorescent_state.h"
#include "mueller.h"
#include "roulette.h"

#define LOBE_MIN 0.1f /* each lobe that can contribute is chosen at least this often */

/* The vertex's light-side batch lx (densities px) and its crosstalk X to the current lanes,
 * drawn once (*drawn), from the vertex's own sample dimension. */
inline void light_side_batch(global const float* table, global const DeviceMaterial* m, SampleStream stream,
                             uint depth, const float* lambda, float* lx, float* px,
                             float X[STOKES_NWL][STOKES_NWL], int* drawn) {
  if (*drawn) return;
  excitation_sample_batch(table, m, sample_uniform(stream, DIM_VERTEX(depth, DIM_FLUO_BATCH)), lx, px);
  crosstalk_matrix(table, m, lambda, lx, px, X);
  *drawn = 1;
}

/* 1: the path goes on (its next ray is set); 0: it ended here. */
inline int shade_fluorescent_vertex(const int family /* MATERIAL_FLUORESCENT: one family */, int path,
                                    WAVEFRONT_PARAMS) {
  ShadePoint sp;
  shade_point(path, &sp, WAVEFRONT_ARGS);
  const uint depth = sp.depth;
  const uint flags = sp.flags;
  const uint4 tri = sp.tri;
  global const DeviceMaterial* m = materials + tri.w; /* (read in place: the fluorescence tables take a global pointer) */
  const Vertex v = sp.v;
  const int was_fluorescent = (flags & PATH_FLAG_FLUORESCENT) != 0;

  float lambda[STOKES_NWL], r[STOKES_NWL];
  float a[STOKES_ROWS][STOKES_NWL]; /* the filter's column for unpolarised light */
  int polarised_column = 0;         /* a_c,k != 0 for some c > 0 (Stokes output only) */
  float ew = 0.0f, fw = 0.0f;       /* the lobes' weights for the choice below, at the same lanes */
  for (int k = 0; k < STOKES_NWL; ++k) {
    lambda[k] = path_lambda[LANE(k, path)];
    r[k] = spectrum_eval(spectra, m->reflectance, lambda[k]);
    for (int c = 0; c < STOKES_ROWS; ++c) {
#if STOKES_POLARISATION
      a[c][k] = (flags & PATH_FLAG_POLARISED) ? path_row[COMP(c, k, path)].x
                                              : (c == 0 ? path_beta[LANE(k, path)] : 0.0f);
#else
      a[c][k] = c == 0 ? path_beta[LANE(k, path)] : 0.0f;
#endif
      polarised_column |= c > 0 && a[c][k] != 0.0f;
    }
    ew += fabs(a[0][k]) * spectrum_eval(spectra, m->fluo_lobe_elastic, lambda[k]);
    fw += fabs(a[0][k]) * spectrum_eval(spectra, m->fluo_lobe_fluorescent, lambda[k]);
  }
  /* a reflectance_texture scales the elastic reflectance (texture.h); the lobe choice below
   * stays the untextured one's, the elastic weight divides by it */
  if (m->reflectance_texture >= 0)
    texture_lanes(m->reflectance_texture, 1, tri, hit[path], depth, dot(sp.wo_w, v.ng), lambda, r, TEXTURE_ARGS,
                  TEXTURE_LOD_ARGS);
  const SampleStream stream = sp.stream;

  /* the light-side batch and the crosstalk X to the current lanes: drawn where first needed
   * (the light sample, the fluorescent continuation), not at a vertex that needs neither */
  float lx[STOKES_NWL], px[STOKES_NWL], X[STOKES_NWL][STOKES_NWL];
  int batch = 0;

  /* the choice of lobe, made first: it decides where this vertex's light sample goes
   * (ew and fw summed above, in the loop that evaluates r at the same wavelengths) */
  const float p_fluo = !(fw > 0.0f) ? 0.0f : !(ew > 0.0f) ? 1.0f : clamp(fw / (ew + fw), LOBE_MIN, 1.0f - LOBE_MIN);
  const int fluorescent = sample_uniform(stream, DIM_VERTEX(depth, DIM_FLUO_LOBE)) < p_fluo;
  /* a second event: the crosstalk the path has, to the camera from the current lanes, is
   * read (or recomputed) one row at a time */
  float kold[STOKES_NWL], Crow[STOKES_NWL];
  ExcitationCells cold; /* the current lanes' excitation cells in the crosstalk the path has */
  if (fluorescent && was_fluorescent) {
    crosstalk_weights(pool, path, flags, fluo_weight, kold);
    crosstalk_cells(path, flags, lambda, fluorescence_table, materials, fluo_material, &cold);
  }
  /* Light gathered from here on in the current lanes goes to path_radiance unless the
   * path now crosses into a new light side: then it is the camera's (first event) or must
   * be brought to the camera's lanes (a second event), and goes to fluo_radiance. */

  /* the continuation's direction, drawn first: whether the path goes on decides where this
   * vertex's light sample goes (a path that stops at its first event keeps its own lanes) */
  const float2 ub = shade_pair(&sp, DIM_BSDF_U);
  const float3 wi_c = sample_cosine_hemisphere((float3)(0.0f, 0.0f, 1.0f), ub.x, ub.y);
  const float3 wi_w = normalize(to_world(&v, wi_c));
  const float gcos_c = dot(wi_w, v.ng);
  const int continues = wi_c.z > 0.0f && gcos_c > 0.0f; /* not sent below the surface by the shading normal */
  const int crosses = fluorescent && (was_fluorescent || continues);
  if (crosses && !was_fluorescent) {
    /* the first event: the camera side is fixed here, before this vertex's light sample
     * adds to its radiance (traced at once or by connect): its wavelengths, column and
     * radiance so far */
    for (int i = 0; i < STOKES_NWL; ++i) {
      fluo_lambda[LANE(i, path)] = lambda[i];
      for (int c = 0; c < STOKES_ROWS; ++c) {
        fluo_column[COMP(c, i, path)] = a[c][i];
        fluo_radiance[COMP(c, i, path)] = path_radiance[COMP(c, i, path)];
      }
    }
  }

  /* ---- next-event estimation, both lobes ---- */
  if (light_count > 0) {
    LightSample ls;
    const float2 ul = shade_pair(&sp, DIM_LIGHT_U);
    if (light_sample(lights, light_count, spectra, positions, triangles, v.p, lambda,
                     sample_uniform(stream, DIM_VERTEX(depth, DIM_LIGHT_CHOICE)), ul.x, ul.y, &ls, TEXTURE_ARGS)) {
      const float3 wi = to_local(&v, ls.wi);
      const float gcos = dot(ls.wi, v.ng);
      if (wi.z > 0.0f && gcos > 0.0f) {
        const float w = ls.delta ? 1.0f : power_heuristic(ls.pdf, cosine_hemisphere_pdf(wi.z));
        const float common = wi.z * w / (STOKES_PI * ls.pdf);
        light_side_batch(fluorescence_table, m, stream, depth, lambda, lx, px, X, &batch);
        float Lx[STOKES_NWL];
        for (int j = 0; j < STOKES_NWL; ++j) Lx[j] = light_sample_at(&ls, spectra, lx[j]);
        float t[STOKES_NWL]; /* light per unit of the column, lane k */
        int any = 0;
        for (int k = 0; k < STOKES_NWL; ++k) {
          float s = r[k] * ls.Le.v[k];
          for (int j = 0; j < STOKES_NWL; ++j) s += X[k][j] * Lx[j];
          t[k] = s * common;
          any |= t[k] * a[0][k] > 0.0f;
        }
        if (any) {
          float contrib[STOKES_ROWS][STOKES_NWL];
          if (fluorescent && was_fluorescent) {
            /* to the camera's lanes: a_c,i Σ_k C_ik (a_0,k t_k) */
            for (int i = 0; i < STOKES_NWL; ++i) {
              crosstalk_load_row(pool, path, flags, i, lambda, &cold, kold, fluorescence_table, materials,
                                 fluo_lambda, crosstalk, fluo_material, Crow);
              float s = 0.0f;
              for (int k = 0; k < STOKES_NWL; ++k) s += Crow[k] * a[0][k] * t[k];
              for (int c = 0; c < STOKES_ROWS; ++c) contrib[c][i] = fluo_column[COMP(c, i, path)] * s;
            }
          } else {
            for (int c = 0; c < STOKES_ROWS; ++c)
              for (int k = 0; k < STOKES_NWL; ++k) contrib[c][k] = a[c][k] * t[k];
          }
          shadow_send(&ls, v.p, v.ng, gcos, crosses ? ~path : path, STOKES_ROWS, &contrib[0][0], WAVEFRONT_ARGS);
        }
      }
    }
  }

  /* ---- continuation: the lobe ---- */
  if (!continues) return 0;
  uint nflags = flags & ~(PATH_FLAG_SPECULAR | PATH_FLAG_THROUGH_SHEET);

  if (!fluorescent) {
    /* elastic: a depolarising Lambertian reflection at the same wavelengths */
    const float s = 1.0f / (1.0f - p_fluo);
    float maxa = 0.0f;
    for (int k = 0; k < STOKES_NWL; ++k) {
      for (int c = 0; c < STOKES_ROWS; ++c) a[c][k] *= r[k] * s;
      maxa = fmax(maxa, a[0][k]);
    }
    if (!(maxa > 0.0f)) return 0;
    const float rr = roulette_weight(depth, maxa, path_eta_scale[path], sample_uniform(stream, DIM_VERTEX(depth, DIM_ROULETTE)));
    if (rr == 0.0f) return 0;
#if STOKES_POLARISATION
    if (polarised_column) { /* Stokes output: the rows keep their S0 entries */
      for (int c = 0; c < STOKES_ROWS; ++c)
        for (int k = 0; k < STOKES_NWL; ++k) path_row[COMP(c, k, path)] = (float4)(a[c][k] * rr, 0.0f, 0.0f, 0.0f);
      path_frame[path] = (float4)(frame_any(wi_w), 0.0f);
      nflags |= PATH_FLAG_POLARISED;
    } else
#endif
    {
      for (int k = 0; k < STOKES_NWL; ++k) path_beta[LANE(k, path)] = a[0][k] * rr;
      nflags = (nflags & ~PATH_FLAG_POLARISED) | PATH_FLAG_DEPOLARISED;
    }
  } else {
    /* The crosstalk from the new light side to the camera, C = X / P_F, or composed with
     * the one the path has (after folding the light side so far into the camera's
     * radiance). Only the products β'_j C_ij matter; β'_j = Σ_i |A_0,i| C_ij (A the camera
     * column) makes β' measure how much each light-side lane can still bring to the
     * camera, so Russian roulette and dead lanes work on the light side as on any plain
     * path. After a first event C_ij / β'_j = F(λ'_j → λ_i) k_j with
     * k_j = 1 / (N p_x(λ'_j) Σ_i |a_i| X_ij): k (fluo_weight) and the material are stored,
     * C is recomputed where it is needed (fluorescent_state.h); the crosstalk buffer is
     * written only by a second event. */
    const float inv_p = 1.0f / p_fluo;
    float sj[STOKES_NWL];
    light_side_batch(fluorescence_table, m, stream, depth, lambda, lx, px, X, &batch);
    if (!was_fluorescent) {
      for (int j = 0; j < STOKES_NWL; ++j) {
        float x = 0.0f;
        for (int i = 0; i < STOKES_NWL; ++i) x += fabs(a[0][i]) * X[i][j];
        /* (x so small that k would overflow: the lane carries nothing to the camera) */
        fluo_weight[LANE(j, path)] = x > 1e-30f ? 1.0f / (STOKES_NWL * px[j] * x) : 0.0f;
        sj[j] = x * inv_p;
      }
      fluo_material[path] = tri.w;
    } else {
      /* fold the light side so far into the camera's radiance; the composed crosstalk is
       * stored in full */
      for (int j = 0; j < STOKES_NWL; ++j) sj[j] = 0.0f;
      for (int i = 0; i < STOKES_NWL; ++i) {
        /* row i of the old crosstalk is read before row i of the new one overwrites it */
        crosstalk_load_row(pool, path, flags, i, lambda, &cold, kold, fluorescence_table, materials, fluo_lambda,
                           crosstalk, fluo_material, Crow);
        float s = 0.0f;
        for (int k = 0; k < STOKES_NWL; ++k) s += Crow[k] * path_radiance[COMP(0, k, path)];
        const float Ai = fluo_column[COMP(0, i, path)];
        for (int c = 0; c < STOKES_ROWS; ++c) fluo_radiance[COMP(c, i, path)] += fluo_column[COMP(c, i, path)] * s;
        float ca[STOKES_NWL]; /* Crow[k] · a_0,k, the first product of each term below, once per k */
        for (int k = 0; k < STOKES_NWL; ++k) ca[k] = Crow[k] * a[0][k];
        for (int j = 0; j < STOKES_NWL; ++j) {
          float cij = 0.0f;
          for (int k = 0; k < STOKES_NWL; ++k) cij += ca[k] * X[k][j];
          cij *= inv_p;
          crosstalk[CROSSTALK(i, j, path)] = cij; /* normalised below */
          sj[j] += fabs(Ai) * cij;
        }
      }
      for (int j = 0; j < STOKES_NWL; ++j) {
        const float inv = sj[j] > 1e-30f ? 1.0f / sj[j] : 0.0f;
        for (int i = 0; i < STOKES_NWL; ++i) crosstalk[CROSSTALK(i, j, path)] *= inv;
      }
      nflags |= PATH_FLAG_CROSSTALK;
    }
    float maxb = 0.0f;
    for (int j = 0; j < STOKES_NWL; ++j) {
      path_lambda[LANE(j, path)] = lx[j];
      path_beta[LANE(j, path)] = sj[j];
      maxb = fmax(maxb, sj[j]);
      for (int c = 0; c < STOKES_ROWS; ++c) path_radiance[COMP(c, j, path)] = 0.0f;
    }
    if (!(maxb > 0.0f)) {
      path_flags[path] = nflags | PATH_FLAG_FLUORESCENT; /* nothing can reach the camera */
      return 0;
    }
    nflags = (nflags & ~(PATH_FLAG_POLARISED | PATH_FLAG_SINGLE_WAVELENGTH)) | PATH_FLAG_FLUORESCENT |
             PATH_FLAG_DEPOLARISED;
  }
  path_continue_from(path, &sp, wi_w, gcos_c, cosine_hemisphere_pdf(wi_c.z), nflags, WAVEFRONT_ARGS);
  return 1;
}

#endif

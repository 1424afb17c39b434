/* What happens to a path after extension (the sort stage, sort.cl, and the path kernel,
 * trace.cl):
 *   not traced    a ray extend could not trace (HIT_INVALID): end
 *   miss          add the environment's radiance (MIS-weighted against light sampling), end
 *   emitter hit   add the emitted radiance (front face unless two-sided; MIS-weighted)
 *   depth limit   end after the emission
 *   otherwise     the shade kernel of its material family and state (its queue id):
 *                 plain paths to the plain kernels; polarised ones to the matrix kernels
 *                 at Fresnel surfaces (or back to plain at diffuse ones); every path at a
 *                 fluorescent surface to shade_fluorescent. A fluorescent path's light side
 *                 is an ordinary plain or polarised path, so it is sorted like one. */
#ifndef STOKES_SORT_H
#define STOKES_SORT_H

#include "path_args.h"
#include "spectral.h"
#include "spectrum_table.h"
#include "lights.h"
#include "sampling.h"
#include "extend.h"
#include "aov.h"
#include "material_textures.h"

/* Unpolarised light `le` reaching the path (an emitter's or the environment's): through
 * its throughput — or, for a polarised path, the first column of each sensor row — into
 * its radiance. */
STOKES_INLINE void add_unpolarised(int path, uint flags, floatN le, WAVEFRONT_PARAMS) {
  if (!(flags & PATH_FLAG_POLARISED)) { /* unpolarised light through a plain path: S0 only */
    const size_t o = (size_t)path * STOKES_ROWS;
    vstoreN(vloadN(o, path_radiance) + vloadN(path, path_beta) * le, o, path_radiance);
    return;
  }
  for (int c = 0; c < STOKES_ROWS; ++c) {
    floatN m0, m1, m2;
    lanes_xyz(path_row + COMP(c, 0, path), &m0, &m1, &m2);
    const size_t o = (size_t)path * STOKES_ROWS + c;
    vstoreN(vloadN(o, path_radiance) + m0 * le, o, path_radiance);
  }
}

/* Emission of spectrum `row`, weighted by w, reaching the path. */
STOKES_INLINE void add_emission(int path, uint flags, int row, floatN w, WAVEFRONT_PARAMS) {
  add_unpolarised(path, flags, w * spectrum_evalN(spectra, row, vloadN(path, path_lambda)), WAVEFRONT_ARGS);
}

/* Partially linearly polarised light `le` (DoLP `dolp`, E-vector `evec` ⊥ d) and
 * unpolarised light `le_unpol` reaching the path along d (toward the light): a polarised
 * path takes each sensor row times the Stokes vector in its frame (x = path_frame made ⊥
 * d, y = (−d) × x: the observer looking toward the source, docs/conventions.md), a plain
 * one S0 only (its rows are β e0: every camera path starts polarised where the sky is
 * polarised, and a plain path is one a diffuse vertex depolarised). */
STOKES_INLINE void add_environment_polarised(int path, uint flags, float3 d, floatN le, float dolp, float3 evec,
                                             floatN le_unpol, WAVEFRONT_PARAMS) {
#if STOKES_POLARISATION
  if ((flags & PATH_FLAG_POLARISED) && dolp > 0.0f) {
    const float3 f = path_frame[path].xyz;
    const float3 x = normalize(f - dot(f, d) * d);
    const float3 y = cross(-d, x);
    const float psi = atan2(dot(evec, y), dot(evec, x));
    const float q = dolp * cos(2.0f * psi), u = dolp * sin(2.0f * psi);
    const floatN l0 = le + le_unpol;
    for (int c = 0; c < STOKES_ROWS; ++c) {
      floatN m0, m1, m2;
      lanes_xyz(path_row + COMP(c, 0, path), &m0, &m1, &m2);
      const size_t o = (size_t)path * STOKES_ROWS + c;
      vstoreN(vloadN(o, path_radiance) + (m0 * l0 + (m1 * q + m2 * u) * le), o, path_radiance);
    }
    return;
  }
#endif
  add_unpolarised(path, flags, le + le_unpol, WAVEFRONT_ARGS);
}

#define SORT_ENDED (-1) /* sort_queue: the path ended here */

/* Sorts one path whose hit (`h`, also in hit[path]) is known: adds what it sees emitted and
 * returns the shade queue (SHADE_*) of its vertex, or SORT_ENDED. */
STOKES_INLINE int sort_queue(int path, float4 h, WAVEFRONT_PARAMS) {
  const uint depth = path_depth[path];
  const uint flags = path_flags[path];
  const int unweighted = depth == 0 || (flags & (PATH_FLAG_SPECULAR | PATH_FLAG_THROUGH_SHEET));
  const int prim = as_int(h.w);
  const float3 d = ray_d[path].xyz;
#if STOKES_STATE_STATS
  atomic_inc(&queue_counts[QUEUE_STATE + ((flags & PATH_FLAG_POLARISED) ? 1 : 0) +
                           ((flags & PATH_FLAG_FLUORESCENT) ? 2 : 0)]);
#endif

  if (prim == HIT_INVALID) return SORT_ENDED; /* not traced (extend.h): the path ends with what it has */
  aov_first_hit(path, depth, h, WAVEFRONT_ARGS); /* --aov: a camera ray's first hit (aov.h) */
  if (prim < 0) {
    if (environment_light >= 0) {
      float env_pdf, sun_pdf, dolp;
      float3 evec;
      const floatN lambda = vloadN(path, path_lambda);
      global const DeviceLight* env = lights + environment_light;
      const floatN le = light_environment_le(env, spectra, d, lambda, &env_pdf, &dolp, &evec);
      const float w = unweighted ? 1.0f : power_heuristic(path_prev_pdf[path], env_pdf);
      if (env->type != LIGHT_ENVIRONMENT_SKY) {
        add_unpolarised(path, flags, w * le, WAVEFRONT_ARGS);
      } else { /* the sky (polarised) and its sun (unpolarised) */
        const floatN sun = light_sun_le(lights, env, spectra, d, lambda, &sun_pdf);
        const float ws = unweighted || !(sun_pdf > 0.0f) ? 1.0f : power_heuristic(path_prev_pdf[path], sun_pdf);
        add_environment_polarised(path, flags, d, w * le, dolp, evec, ws * sun, WAVEFRONT_ARGS);
      }
    }
    return SORT_ENDED;
  }
  const uint4 tri = triangles[prim];
  DeviceMaterial m = materials[tri.w];
  if (m.emission >= 0) {
    const float3 p0 = positions[tri.x].xyz, p1 = positions[tri.y].xyz, p2 = positions[tri.z].xyz;
    const float3 ng = cross(p1 - p0, p2 - p0);
    if (dot(ng, d) < 0.0f || (m.flags & MATERIAL_FLAG_TWO_SIDED)) {
      float w = 1.0f;
      if (!unweighted) {
        const float lp = light_pdf_triangle(lights, prim_light, prim, d, h.x);
        w = power_heuristic(path_prev_pdf[path], lp);
      }
      floatN we = (floatN)(w);
      if (m.emission_texture >= 0) { /* an emissive texture (texture.h), at level 0 */
        const DeviceTexture t = textures[m.emission_texture];
        float4 tap[4];
        emission_taps(&t, tri, h.y, h.z, texcoords, texcoords1, texels, tap);
        we *= emission_multiplier(tap, vloadN(path, path_lambda));
      }
      add_emission(path, flags, m.emission, we, WAVEFRONT_ARGS);
    }
  }
  if (depth >= max_depth || m.type == MATERIAL_EMITTER) return SORT_ENDED;
  material_at(&m, tri, h.y, h.z, MATERIAL_AT_ARGS); /* its textures' choice (material_textures.h), as shade_point's */
  int queue;
  if (MATERIAL_IS_SHEET(m.type)) {
    queue = SHADE_SHEET;
  } else if (STOKES_FLUORESCENCE && m.type == MATERIAL_FLUORESCENT) {
    queue = SHADE_FLUORESCENT;
  } else if (m.type == MATERIAL_DIFFUSE || m.type == MATERIAL_FLUORESCENT) {
    /* (with fluorescence off a fluorescent surface is diffuse: its elastic lobe only) */
    /* ideal diffuse reflection depolarises: a polarised path continues as a plain one
     * whose throughput is its row's first component */
    queue = SHADE_DIFFUSE;
    if (STOKES_POLARISATION && (flags & PATH_FLAG_POLARISED)) {
      if (STOKES_ROWS == 1 && STOKES_DEPOLARISED_RETURN) {
        for (int k = 0; k < STOKES_NWL; ++k) path_beta[LANE(k, path)] = path_row[COMP(0, k, path)].x;
        path_flags[path] = flags & ~PATH_FLAG_POLARISED;
      } else {
        queue = SHADE_POL_DIFFUSE; /* four rows cannot fold into one throughput */
      }
    }
  } else if (m.type == MATERIAL_PLASTIC) { /* polarising, like the dielectric */
    queue = STOKES_POLARISATION ? SHADE_POL_PLASTIC : SHADE_PLASTIC;
  } else if (STOKES_POLARISATION) {
    queue = m.type == MATERIAL_CONDUCTOR ? SHADE_POL_CONDUCTOR : SHADE_POL_DIELECTRIC;
  } else {
    queue = m.type == MATERIAL_CONDUCTOR ? SHADE_CONDUCTOR : SHADE_DIELECTRIC;
  }
  return queue;
}

/* The sort stage's work for one path: queued for its shade kernel, or finished. */
inline void sort_path(int path, float4 h, WAVEFRONT_PARAMS) {
  const int queue = sort_queue(path, h, WAVEFRONT_ARGS);
  if (queue == SORT_ENDED)
    PATH_FINISH(path);
  else
    SHADE_QUEUE(queue)[atomic_inc(&queue_counts[QUEUE_SHADE + queue])] = path;
}

#endif

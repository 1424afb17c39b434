/* The crosstalk of a fluorescent path, as stored in its pool buffers (shared/path_state.h):
 * in full after a second fluorescent event (PATH_FLAG_CROSSTALK, the crosstalk buffer),
 * otherwise as the light-side batch it came from (its weights in fluo_weight), recomputed
 * here. Used by shade_fluorescent (a second event) and accumulate_fluorescent (the fold). */
#ifndef STOKES_FLUORESCENT_STATE_H
#define STOKES_FLUORESCENT_STATE_H

#include "path_args.h"
#include "fluorescence.h"

/* The light-side batch weights k_j of a path whose crosstalk is not stored in full
 * (fluo_weight; all 0 when it is: then they are not used). */
inline void crosstalk_weights(uint pool, int p, uint flags, global const float* fluo_weight, float* k) {
  for (int j = 0; j < STOKES_NWL; ++j) k[j] = (flags & PATH_FLAG_CROSSTALK) ? 0.0f : fluo_weight[LANE(j, p)];
}

/* The excitation cells of path p's light-side wavelengths lx (fluorescence.h,
 * excitation_locate): they depend on the light side alone, so they are found once per
 * path for all the rows crosstalk_load_row reads (all 0 when the crosstalk is stored in
 * full: then they are not used). */
inline void crosstalk_cells(int p, uint flags, const float* lx, global const float* table,
                            global const DeviceMaterial* materials, global const uint* fluo_material,
                            ExcitationCells* cells) {
  if (flags & PATH_FLAG_CROSSTALK) {
    for (int j = 0; j < STOKES_NWL; ++j) {
      cells->x[j] = 0;
      cells->t[j] = 0.0f;
      cells->in[j] = 0;
    }
    return;
  }
  excitation_locate(table, materials + fluo_material[p], lx, cells);
}

/* Row i of C (camera lane i, light-side lanes j) of path p, whose light-side wavelengths
 * are lx (its path_lambda), with excitation cells `cells` (crosstalk_cells) and batch
 * weights k (crosstalk_weights). One row at a time keeps the private memory at N floats. */
inline void crosstalk_load_row(uint pool, int p, uint flags, int i, const float* lx, const ExcitationCells* cells,
                               const float* k, global const float* table, global const DeviceMaterial* materials,
                               global const float* fluo_lambda, global const float* crosstalk,
                               global const uint* fluo_material, float* row) {
  if (flags & PATH_FLAG_CROSSTALK) {
    for (int j = 0; j < STOKES_NWL; ++j) row[j] = crosstalk[CROSSTALK(i, j, p)];
    return;
  }
  crosstalk_row(table, materials + fluo_material[p], fluo_lambda[LANE(i, p)], lx, cells, k, row);
}

#endif

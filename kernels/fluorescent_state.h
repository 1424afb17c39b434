/* The crosstalk of a fluorescent path, as stored in its pool buffers (shared/path_state.h):
 * in full after a second fluorescent event (PATH_FLAG_CROSSTALK), otherwise as the
 * light-side batch it came from, recomputed here. Used by shade_fluorescent (a second
 * event) and accumulate_fluorescent (the fold). */
#ifndef STOKES_FLUORESCENT_STATE_H
#define STOKES_FLUORESCENT_STATE_H

#include "path_args.h"
#include "fluorescence.h"

/* C[i][j], camera lane i by light-side lane j, of path p whose light-side wavelengths are
 * lx (its path_lambda). */
inline void crosstalk_load(uint pool, int p, uint flags, const float* lx, global const float* table,
                           global const DeviceMaterial* materials, global const float* fluo_lambda,
                           global const float* crosstalk, global const uint* fluo_material,
                           float C[STOKES_NWL][STOKES_NWL]) {
  if (flags & PATH_FLAG_CROSSTALK) {
    for (int i = 0; i < STOKES_NWL; ++i)
      for (int j = 0; j < STOKES_NWL; ++j) C[i][j] = crosstalk[CROSSTALK(i, j, p)];
    return;
  }
  float k[STOKES_NWL];
  for (int j = 0; j < STOKES_NWL; ++j) k[j] = crosstalk[CROSSTALK(0, j, p)];
  global const DeviceMaterial* m = materials + fluo_material[p];
  for (int i = 0; i < STOKES_NWL; ++i) crosstalk_row(table, m, fluo_lambda[LANE(i, p)], lx, k, C[i]);
}

#endif

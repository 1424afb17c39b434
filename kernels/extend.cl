/* Wavefront stage 2, extend: closest hit for every path in the current ray queue. */
#include "extend.h"

kernel void extend_closest_hit(WAVEFRONT_PARAMS) {
  const int i = get_global_id(0);
  if (i >= queue_counts[QUEUE_RAY]) return;
  extend_path(RAY_QUEUE_IN[i], WAVEFRONT_ARGS);
}

/* Wavefront stage 4, shade (plain path state): one kernel per material family over its
 * queue from the sort stage, each path vertex through shade_plain.h, the path queued for
 * extension when it goes on. */
#include "shade_plain.h"

SHADE_QUEUE_KERNEL(shade_diffuse, shade_vertex, MATERIAL_DIFFUSE, SHADE_DIFFUSE)
SHADE_QUEUE_KERNEL(shade_conductor, shade_vertex, MATERIAL_CONDUCTOR, SHADE_CONDUCTOR)
SHADE_QUEUE_KERNEL(shade_dielectric, shade_vertex, MATERIAL_DIELECTRIC, SHADE_DIELECTRIC)
SHADE_QUEUE_KERNEL(shade_plastic, plastic_vertex, MATERIAL_PLASTIC, SHADE_PLASTIC)

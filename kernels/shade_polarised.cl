/* Wavefront stage 4, shade, for Fresnel surfaces in the polarised state (built only when
 * the scene has polarising parts and polarisation is on, -D STOKES_POLARISATION=1) and for
 * sheets (built either way): each vertex through shade_polarised.h. */
#include "shade_polarised.h"

#if STOKES_POLARISATION
SHADE_QUEUE_KERNEL(shade_pol_conductor, shade_pol_vertex, MATERIAL_CONDUCTOR, SHADE_POL_CONDUCTOR)
SHADE_QUEUE_KERNEL(shade_pol_dielectric, shade_pol_vertex, MATERIAL_DIELECTRIC, SHADE_POL_DIELECTRIC)
SHADE_QUEUE_KERNEL(shade_pol_diffuse, shade_pol_vertex, MATERIAL_DIFFUSE, SHADE_POL_DIFFUSE)
SHADE_QUEUE_KERNEL(shade_pol_plastic, plastic_pol_vertex, MATERIAL_PLASTIC, SHADE_POL_PLASTIC)
#endif

SHADE_QUEUE_KERNEL(shade_sheet, sheet_vertex, 0, SHADE_SHEET)

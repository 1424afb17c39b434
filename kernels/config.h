/* The kernel configuration: included first by every stage (and by every header that
 * depends on an option), it refuses to compile unless the host defined all the options of
 * shared/kernel_options.h. There are no silent defaults: a kernel built by hand must be
 * given every option (host/device/kernel_config.h builds the flags). */
#ifndef STOKES_CONFIG_H
#define STOKES_CONFIG_H

#include "shared/kernel_options.h"

/* For the helpers a vertex function calls with the whole parameter list (WAVEFRONT_ARGS)
 * and the small hot BSDF pieces: PoCL's inliner leaves them as calls, each passing some
 * sixty arguments through the stack. Forced inline: the Cornell box's path kernel about
 * 15 % faster (interleaved runs). The vertex functions stay calls, except the plain
 * one (shade_plain.h: shade_vertex, the hottest, inlined into each family's case for
 * 5-8 % more compile time): inlining them all into every family's case doubles the path
 * kernel's compile time. */
#define STOKES_INLINE inline __attribute__((always_inline))

#ifndef STOKES_NWL
#error "kernel option STOKES_NWL is not defined (wavelengths per path: 4, 8 or 16)"
#endif
#ifndef STOKES_ROWS
#error "kernel option STOKES_ROWS is not defined (Stokes components recorded: 1 or 4)"
#endif
#ifndef STOKES_POLARISATION
#error "kernel option STOKES_POLARISATION is not defined (0 or 1)"
#endif
#ifndef STOKES_FLUORESCENCE
#error "kernel option STOKES_FLUORESCENCE is not defined (0 or 1)"
#endif
#ifndef STOKES_DEPOLARISED_RETURN
#error "kernel option STOKES_DEPOLARISED_RETURN is not defined (0 or 1)"
#endif
#ifndef STOKES_STATE_STATS
#error "kernel option STOKES_STATE_STATS is not defined (0 or 1)"
#endif
#ifndef STOKES_LAMBDA_MIN
#error "kernel option STOKES_LAMBDA_MIN is not defined (nm)"
#endif
#ifndef STOKES_LAMBDA_MAX
#error "kernel option STOKES_LAMBDA_MAX is not defined (nm)"
#endif
#ifndef STOKES_WL_TA
#error "kernel option STOKES_WL_TA is not defined (wavelength density constant)"
#endif
#ifndef STOKES_WL_TB
#error "kernel option STOKES_WL_TB is not defined (wavelength density constant)"
#endif
#ifndef BVH_STACK_SIZE
#error "kernel option BVH_STACK_SIZE is not defined (traversal stack entries)"
#endif
#ifndef STOKES_PREFETCH
#error "kernel option STOKES_PREFETCH is not defined (0 or 1)"
#endif

#if STOKES_NWL != 4 && STOKES_NWL != 8 && STOKES_NWL != 16
#error "kernel option STOKES_NWL must be 4, 8 or 16"
#endif
#if STOKES_ROWS != 1 && STOKES_ROWS != 4
#error "kernel option STOKES_ROWS must be 1 or 4"
#endif

#endif

/* The options every kernel is built with, declared once: the host's record of them
 * (host/device/kernel_config.h) turns each into a -D flag and checks it set all of these;
 * config.h, included first by every stage, refuses to compile when one is missing.
 *   X(NAME, what it means) */
#ifndef STOKES_KERNEL_OPTIONS_H
#define STOKES_KERNEL_OPTIONS_H

#define STOKES_KERNEL_OPTIONS(X)                                                              \
  X(STOKES_NWL, "wavelengths per path: 4, 8 or 16")                                           \
  X(STOKES_ROWS, "Stokes components the film records: 1 (S0) or 4 (S0..S3)")                   \
  X(STOKES_POLARISATION, "1: the polarised path state is built")                             \
  X(STOKES_FLUORESCENCE, "1: the fluorescent path state is built")                           \
  X(STOKES_DEPOLARISED_RETURN, "1: a polarised path at a diffuse surface becomes plain")    \
  X(STOKES_STATE_STATS, "1: sort counts the paths of each state")                            \
  X(STOKES_LAMBDA_MIN, "the sensor's wavelength range, nm (float literal)")                 \
  X(STOKES_LAMBDA_MAX, "the sensor's wavelength range, nm (float literal)")                 \
  X(STOKES_WL_TA, "tanh(B (LAMBDA_MIN - C)) of kernels/wavelength.h (float literal)")        \
  X(STOKES_WL_TB, "tanh(B (LAMBDA_MAX - C)) of kernels/wavelength.h (float literal)")        \
  X(BVH_STACK_SIZE, "traversal stack entries per ray (the scene's BVH needs at most this)")  \
  X(STOKES_PREFETCH, "1: cache prefetch hints (__builtin_prefetch: PoCL's CPU devices)")

/* The sensor's default range and the constants of the wavelength density
 * p(λ) ∝ sech²(B (λ − C)) (kernels/wavelength.h); the host computes T(a), T(b) from these. */
#define STOKES_SENSOR_LAMBDA_MIN 360.0
#define STOKES_SENSOR_LAMBDA_MAX 830.0
#define STOKES_WL_B_PER_NM 0.0072
#define STOKES_WL_C_NM 538.0

#endif

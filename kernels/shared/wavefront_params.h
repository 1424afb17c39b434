/* The run's constants and the film as every wavefront kernel receives them (after the pool
 * and the scene: path_args.h), declared once for the host and the kernels.
 *   X(name, OpenCL C parameter declaration)
 * Run constants (host/render/wavefront_args.h: RunConstants):
 *   seed         the render's seed (with pixel and sample: every path's RNG stream)
 *   max_depth    scattering events along a path at most; 0 = emitters seen directly only
 *   width/height the image in pixels
 *   cam_*        the camera: origin, forward, right and up scaled by tan(fov/2) (and the
 *                aspect ratio for right), so pixel (x, y) looks along forward + sx right + sy up
 * Film (host/render/device_film.h), sums over the samples so far:
 *   film_bands     STOKES_ROWS × band_count floats per pixel, band b of component c of pixel
 *                  p at (p·ROWS + c)·band_count + b: band averages of radiance
 *   film_xyz       STOKES_ROWS × 3 floats per pixel: CIE XYZ, Y normalised to 1 for a
 *                  constant spectral radiance 1
 *   film_samples   samples accumulated per pixel (uint)
 *   band_start/band_step/band_count  the bands (nm)
 *   inv_y_integral 1 / ∫ ȳ dλ */
#ifndef STOKES_WAVEFRONT_PARAMS_H
#define STOKES_WAVEFRONT_PARAMS_H

#define STOKES_RUN_FIELDS(X) \
  X(seed, uint)              \
  X(max_depth, uint)         \
  X(width, uint)             \
  X(height, uint)            \
  X(cam_origin, float4)      \
  X(cam_forward, float4)     \
  X(cam_right, float4)       \
  X(cam_up, float4)

#define STOKES_FILM_FIELDS(X)      \
  X(film_bands, global float*)     \
  X(film_xyz, global float*)       \
  X(film_samples, global uint*)    \
  X(band_start, float)             \
  X(band_step, float)              \
  X(band_count, int)               \
  X(inv_y_integral, float)

#endif

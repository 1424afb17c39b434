/* The run's constants and the film as every wavefront kernel receives them (after the pool
 * and the scene: path_args.h), declared once for the host and the kernels.
 *   X(name, OpenCL C parameter declaration)
 * Run constants (host/render/wavefront_args.h: RunConstants):
 *   seed         the render's seed (with pixel and sample: every path's RNG stream)
 *   max_depth    scattering events along a path at most; 0 = emitters seen directly only
 *   width/height the image in pixels
 *   cam_*        the camera: origin, forward, right and up scaled by tan(fov/2) (and the
 *                aspect ratio for right), so pixel (x, y) looks along forward + sx right + sy up;
 *                orthographic: right and up scaled by the half-width and half-height (m), the
 *                ray of (sx, sy) starting at origin + sx right + sy up along forward
 *   cam_projection  CAMERA_PERSPECTIVE or CAMERA_ORTHOGRAPHIC (below)
 *   cam_aperture    the thin lens's aperture radius (m); 0 = a pinhole
 *   cam_focus       the distance along forward to the plane in focus (m; used when cam_aperture > 0)
 *   cam_near        glTF's znear: camera rays start where they cross the plane this far along
 *                   forward from the camera (m; 0 = from the camera); kernels/camera.h
 *   cam_up.w        1 for an orthographic camera, else 0 (texture.h's footprint: texture_lod)
 * Film (host/render/device_film.h), sums over the samples so far:
 *   film_bands     STOKES_ROWS × band_count floats per pixel, band b of component c of pixel
 *                  p at (p·ROWS + c)·band_count + b: Σ w_k L_k / band_step over the lanes k
 *                  that fell in band b, w_k = 1 / (N p(λ_k)) (kernels/accumulate.cl)
 *   film_band_weights  band_count floats per pixel, band b of pixel p at p·band_count + b:
 *                  Σ w_k / band_step over the same lanes, whatever they carried; the band's
 *                  estimate is film_bands / film_band_weights (host/film/band_estimator.h)
 *   film_xyz       STOKES_ROWS × 3 floats per pixel: CIE XYZ, Y normalised to 1 for a
 *                  constant spectral radiance 1
 *   film_samples   samples accumulated per pixel (uint): a sample dropped for a non-finite
 *                  value (film_counters) is not one of them
 *   film_counters  what the kernels refused over the whole render, STOKES_FILM_COUNTERS
 *                  (uint each, zeroed with the film; the host reads them once, at the end)
 *   band_start/band_step/band_count  the bands (nm)
 *   film_aov       --aov: AOV_FLOATS (kernels/aov.h) floats per pixel, the first hit's
 *                  summed normal, depth and hit count (1 float when off)
 *   aov_enabled    1: the sort adds the first hits to film_aov
 *   sample_clamp   --clamp: each lane's S0 radiance at most this where a sample reaches
 *                  the film (S1..S3 scaled with it); 0 = off (kernels/accumulate.cl)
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
  X(cam_up, float4)          \
  X(cam_projection, uint)    \
  X(cam_aperture, float)     \
  X(cam_focus, float)        \
  X(cam_near, float)

/* cam_projection (host: CameraProjection, host/scene/scene.h) */
enum { CAMERA_PERSPECTIVE = 0, CAMERA_ORTHOGRAPHIC = 1 };

#define STOKES_FILM_FIELDS(X)      \
  X(film_bands, global float*)     \
  X(film_band_weights, global float*) \
  X(film_xyz, global float*)       \
  X(film_samples, global uint*)    \
  X(film_counters, global uint*)   \
  X(band_start, float)             \
  X(band_step, float)              \
  X(band_count, int)               \
  X(sample_clamp, float)           \
  X(film_aov, global float*)       \
  X(aov_enabled, int)              \
  X(inv_y_integral, float)

/* The entries of film_counters: X(id, what it counts)
 *   FILM_NONFINITE_SAMPLES  samples left out of the film because a value they would add
 *                           (any wavelength, any Stokes component, bands or XYZ) was NaN or
 *                           infinite (accumulate.cl)
 *   FILM_INVALID_RAYS       rays not traced because their origin or direction was not finite
 *                           or the direction was zero: the path ended there (a camera or
 *                           continuation ray, extend.h) or the shadow ray added nothing */
#define STOKES_FILM_COUNTERS(X)                                      \
  X(FILM_NONFINITE_SAMPLES, "samples with a non-finite value, dropped") \
  X(FILM_INVALID_RAYS, "rays with a non-finite origin or direction, not traced")

#define STOKES_FILM_COUNTER_ID(id, what) id,
enum { STOKES_FILM_COUNTERS(STOKES_FILM_COUNTER_ID) FILM_COUNTER_COUNT };

#endif

/* Wavefront stage 1, generate (generate.cl; in the path kernel, trace.cl, the first step
 * of a path): camera rays into free path slots (regeneration: the pool
 * is refilled every bounce as paths finish). The new paths take first the slots of the
 * paths that finished last bounce (finished_queue[0 .. RECYCLED)), then slots from the top
 * of the free stack (free_queue[0 .. FREE), popped from FREE − 1 down); the g-th starts
 * pixel GEN_PIXEL + g / GEN_SAMPLES, sample GEN_SAMPLE + g % GEN_SAMPLES (the host's
 * control entries of the counter block: a pixel's samples take consecutive rays, and
 * GEN_SAMPLES is 1 with regeneration) and is appended to the current ray queue after the paths that go on. Each path gets a wavelength batch, stratified with one
 * random offset and importance-sampled over the sensor's range (wavelength.h), a unit
 * throughput and no radiance yet; the slot is queued for extension. */
#ifndef STOKES_GENERATE_H
#define STOKES_GENERATE_H

#include "path_args.h"
#include "rng.h"
#include "sample_dims.h"
#include "camera.h"
#include "wavelength.h"
#include "spectral.h"
#include "sheets.h"

/* The g-th new path of this bounce (g < queue_counts[QUEUE_GEN_COUNT]): its slot, returned,
 * and its entry in the ray queue. */
STOKES_INLINE int generate_path(int g, WAVEFRONT_PARAMS) {
  const int n = queue_counts[QUEUE_GEN_COUNT];
  const int recycled = queue_counts[QUEUE_RECYCLED];
  const int i = g < recycled ? finished_queue[g] : free_queue[queue_counts[QUEUE_FREE] - 1 - (g - recycled)];
  const uint per_pixel = (uint)queue_counts[QUEUE_GEN_SAMPLES];
  const uint pixel = (uint)queue_counts[QUEUE_GEN_PIXEL] + (uint)g / per_pixel;
  const uint sample = (uint)queue_counts[QUEUE_GEN_SAMPLE] + (uint)g % per_pixel;
  const SampleStream stream = sample_stream(seed, pixel, sample);
  const float2 jitter = sample_pair(stream, DIM_PIXEL_X / 2);
  const float sx = ((float)(pixel % width) + jitter.x) / (float)width;
  const float sy = ((float)(pixel / width) + jitter.y) / (float)height;
  /* the lens pair is drawn only by a thin lens: pinhole paths draw what they always drew */
  const float2 lens = cam_aperture > 0.0f ? sample_pair(stream, DIM_LENS_U / 2) : (float2)(0.0f, 0.0f);
  float3 o, d;
  float tnear;
  camera_ray(cam_origin, cam_forward, cam_right, cam_up, cam_projection, cam_aperture, cam_focus, cam_near, sx, sy,
             lens, &o, &d, &tnear);

  ray_o[i] = (float4)(o, tnear); /* w: tmin, the near plane (hits keep t from the camera) */
  ray_d[i] = (float4)(d, INFINITY);
  path_pixel[i] = pixel;
  path_sample[i] = sample;
  path_depth[i] = 0u;
  path_prev_pdf[i] = 0.0f;
  path_eta_scale[i] = 1.0f;
  floatN lambda_n, pdf_n;
  wavelength_sample_batchN(sample_uniform(stream, DIM_LAMBDA), &lambda_n, &pdf_n);
  vstoreN(lambda_n, i, path_lambda);
  float lambda[STOKES_NWL];
  vstoreN(lambda_n, 0, lambda);
  /* Camera filters, listed from the scene toward the sensor: the sensor's row is
   * e0 · M_last ⋯ M_first, each element rotated to its angle from the image's horizontal
   * (the ray's frame x is the camera's right vector made ⊥ to the ray). */
  SpectralFilter beta = filter_identity();
  uint flags = PATH_FLAG_ALIVE;
#if STOKES_POLARISATION
  /* the sensor's Stokes frame: the image's horizontal, made ⊥ to the ray (every camera
   * type: a perspective or thin-lens ray has a positive forward component, an orthographic
   * one is forward, so it is never along right); a plain path keeps it until its first
   * polarising interaction (its rows are β times the identity) */
  const float3 right = cam_right.xyz;
  const float3 x = normalize(right - dot(right, d) * d);
  path_frame[i] = (float4)(x, 0.0f);
#endif
  if (camera_filter_count > 0) {
#if STOKES_POLARISATION
    /* row c of lane k at rows[c · N + k]; each filter's matrix once per lane for all rows */
    float4 rows[STOKES_ROWS * STOKES_NWL];
    for (int c = 0; c < STOKES_ROWS; ++c) {
      const float4 e = c == 0 ? (float4)(1, 0, 0, 0) : c == 1 ? (float4)(0, 1, 0, 0) : c == 2 ? (float4)(0, 0, 1, 0) : (float4)(0, 0, 0, 1);
      for (int k = 0; k < STOKES_NWL; ++k) rows[c * STOKES_NWL + k] = e;
    }
    for (int f = (int)camera_filter_count - 1; f >= 0; --f) {
      /* the element at angle θ: row · R(−θ) · M · R(θ); the rotations once per filter */
      const DeviceMaterial fm = camera_filters[f];
      const MuellerMatrix to = mueller_rotate_frame(fm.filter_angle), back = mueller_rotate_frame(-fm.filter_angle);
      for (int k = 0; k < STOKES_NWL; ++k) {
        const MuellerMatrix M = sheet_mueller(&fm, spectra, lambda[k]);
        for (int c = 0; c < STOKES_ROWS; ++c) {
          const float4 r1 = row_times_matrix(rows[c * STOKES_NWL + k], &back);
          const float4 r2 = row_times_matrix(r1, &M);
          rows[c * STOKES_NWL + k] = row_times_matrix(r2, &to);
        }
      }
    }
    for (int c = 0; c < STOKES_ROWS; ++c)
      for (int k = 0; k < STOKES_NWL; ++k) path_row[COMP(c, k, i)] = rows[c * STOKES_NWL + k];
    flags |= PATH_FLAG_POLARISED;
#else
    for (uint f = 0; f < camera_filter_count; ++f) {
      const DeviceMaterial fm = camera_filters[f];
      for (int k = 0; k < STOKES_NWL; ++k) beta.v[k] *= sheet_unpolarised(&fm, spectra, lambda[k]);
    }
#endif
  }
  path_flags[i] = flags;
  filter_store(path_beta, i, &beta);
  for (int c = 0; c < STOKES_ROWS; ++c)
    for (int k = 0; k < STOKES_NWL; ++k) path_radiance[COMP(c, k, i)] = 0.0f;
  RAY_QUEUE_IN[queue_counts[QUEUE_RAY] - n + g] = i;
  return i;
}

#endif

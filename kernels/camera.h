/* Camera rays: perspective (a pinhole, or a thin lens) and orthographic. The host passes
 * the camera as four float4s, origin, forward (unit), right and up, the last two already
 * scaled by the half-extent of the image plane: at unit distance for a perspective camera
 * (tan(yfov/2)·aspect and tan(yfov/2)), in metres for an orthographic one (ymag·aspect and
 * ymag), aspect being the image's width / height; then the projection and the thin lens
 * (kernels/shared/wavefront_params.h). Pixel (0,0) is the top-left of the image; y grows
 * downwards. */
#ifndef STOKES_CAMERA_H
#define STOKES_CAMERA_H

#include "sampling.h"

/* The pinhole ray direction of (sx, sy) in [0,1)²: position inside the image, (0,0) top-left. */
inline float3 camera_direction(float4 forward, float4 right, float4 up, float sx, float sy) {
  const float ndc_x = 2.0f * sx - 1.0f;
  const float ndc_y = 1.0f - 2.0f * sy;
  return normalize(forward.xyz + ndc_x * right.xyz + ndc_y * up.xyz);
}

/* (u1, u2) in [0,1)² -> a point of the unit disk, uniformly (Shirley & Chiu's concentric map:
 * it keeps the sampler's stratification of the pair). */
inline float2 camera_concentric_disk(float u1, float u2) {
  const float a = 2.0f * u1 - 1.0f, b = 2.0f * u2 - 1.0f;
  if (a == 0.0f && b == 0.0f) return (float2)(0.0f, 0.0f);
  float r, phi;
  if (fabs(a) > fabs(b)) {
    r = a;
    phi = (0.25f * STOKES_PI) * (b / a);
  } else {
    r = b;
    phi = (0.5f * STOKES_PI) - (0.25f * STOKES_PI) * (a / b);
  }
  return (float2)(r * cos(phi), r * sin(phi));
}

/* The camera ray of (sx, sy), through the lens point `lens` in [0,1)² (used only when
 * aperture > 0): its origin *o, unit direction *d and the distance *tnear along it to the
 * near clipping plane (the ray's tmin).
 *   perspective:  from the origin along the pinhole direction;
 *   orthographic: from origin + ndc_x right + ndc_y up along forward;
 *   thin lens (aperture > 0, either projection): the ray starts on the aperture disk of
 *   radius `aperture` about that origin, in the plane ⊥ forward, and passes through the
 *   point where the pinhole ray meets the plane in focus, `focus` along forward from the
 *   camera; so that plane is sharp and a point at distance z is spread over a disk of
 *   radius aperture·|1/z − 1/focus| on the image plane at unit distance (perspective).
 * The near plane (glTF's znear, `znear` ≥ 0 along forward from the camera): every ray above
 * starts in the camera's plane ⊥ forward (the pinhole, the orthographic origin, the lens
 * disk) with a positive forward component, so it crosses z = znear at znear / (d · forward);
 * nothing nearer is seen, pinhole, orthographic or lens alike (a depth, not a distance along
 * the ray). Only camera rays are clipped. */
inline void camera_ray(float4 origin, float4 forward, float4 right, float4 up, uint projection, float aperture,
                       float focus, float znear, float sx, float sy, float2 lens, float3* o, float3* d,
                       float* tnear) {
  const float ndc_x = 2.0f * sx - 1.0f;
  const float ndc_y = 1.0f - 2.0f * sy;
  float3 ro, rd;
  if (projection == CAMERA_ORTHOGRAPHIC) {
    ro = origin.xyz + ndc_x * right.xyz + ndc_y * up.xyz;
    rd = forward.xyz;
  } else {
    ro = origin.xyz;
    rd = normalize(forward.xyz + ndc_x * right.xyz + ndc_y * up.xyz);
  }
  if (aperture > 0.0f) {
    const float3 in_focus = ro + rd * (focus / dot(rd, forward.xyz));
    const float2 disk = aperture * camera_concentric_disk(lens.x, lens.y);
    ro += disk.x * normalize(right.xyz) + disk.y * normalize(up.xyz);
    rd = normalize(in_focus - ro);
  }
  *o = ro;
  *d = rd;
  *tnear = znear > 0.0f ? znear / dot(rd, forward.xyz) : 0.0f;
}

#endif

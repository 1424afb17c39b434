#pragma once
// Binding the one parameter list of every wavefront kernel (kernels/path_args.h) from
// the same declarations the kernels use: the pool (STOKES_POOL_FIELDS), the scene
// (STOKES_SCENE_FIELDS), the run's constants and the film (shared/wavefront_params.h).
// Bound once when a stage is made; per launch only the device's counter block changes.
#include <CL/opencl.hpp>

#include "device/device.h"
#include "render/path_pool.h"
#include "render/scene_buffers.h"
#include "scene/scene.h"

namespace stokes {

class DeviceFilm;

// STOKES_RUN_FIELDS on the host: one member per line.
struct RunConstants {
  cl_uint seed = 0, max_depth = 8, width = 1, height = 1;
  cl_float4 cam_origin{}, cam_forward{}, cam_right{}, cam_up{};
  cl_uint cam_projection = 0;  // CAMERA_PERSPECTIVE, CAMERA_ORTHOGRAPHIC
  cl_float cam_aperture = 0.0f, cam_focus = 0.0f;
  cl_float cam_near = 0.0f;  // the camera's znear (m)
  // The camera's rays for a width × height image: right and up scaled by tan(yfov/2)
  // (orthographic: by ymag), right also by the image's aspect ratio width / height, so
  // the vertical field is the camera's and the horizontal one follows the image
  // (docs/scene-format.md, "Cameras").
  static RunConstants make(const Camera& camera, int width, int height, uint32_t seed, uint32_t max_depth);
};

// What a kernel is bound to. OpenCL does not retain a kernel's buffer arguments: every
// buffer here must outlive the kernels bound to it.
struct WavefrontBindings {
  const PathPool* pool = nullptr;
  const SceneBuffers* scene = nullptr;
  RunConstants run;
  const DeviceFilm* film = nullptr;  // required (a 1 × 1 film for traversal-only uses)
};

// Sets every argument of `kernel`; throws DeviceError naming the kernel and the argument
// when the device refuses one.
void bind_wavefront_args(cl::Kernel& kernel, const std::string& kernel_name,
                         const WavefrontBindings& b);

}  // namespace stokes

#include "render/wavefront_args.h"

#include <cmath>
#include <stdexcept>

#include "common/error.h"
#include "common/paths.h"
#include "kernels/shared/wavefront_params.h"
#include "render/device_film.h"

namespace stokes {

RunConstants RunConstants::make(const Camera& camera, int width, int height, uint32_t seed, uint32_t max_depth) {
  RunConstants r;
  r.seed = seed;
  r.max_depth = max_depth;
  r.width = (cl_uint)width;
  r.height = (cl_uint)height;
  const bool ortho = camera.projection == CameraProjection::kOrthographic;
  const float half_height = ortho ? camera.ymag : std::tan(0.5f * camera.yfov);
  const float aspect = (float)width / (float)height;
  const glm::vec3 rt = camera.right * (half_height * aspect), up = camera.up * half_height;
  r.cam_projection = ortho ? CAMERA_ORTHOGRAPHIC : CAMERA_PERSPECTIVE;
  r.cam_aperture = camera.aperture_radius;
  r.cam_focus = camera.focus_distance;
  r.cam_near = camera.znear;
  r.cam_origin = {{camera.position.x, camera.position.y, camera.position.z, 0.0f}};
  r.cam_forward = {{camera.forward.x, camera.forward.y, camera.forward.z, 0.0f}};
  r.cam_right = {{rt.x, rt.y, rt.z, 0.0f}};
  r.cam_up = {{up.x, up.y, up.z, ortho ? 1.0f : 0.0f}};  // w: orthographic (texture_lod's footprint)
  return r;
}


namespace {

// The arguments bind_wavefront_args sets: the pool size, then every field of the four lists.
constexpr cl_uint wavefront_arg_count() {
  cl_uint n = 1;
#define STOKES_COUNT_4_(name, type, extent, state) ++n;
#define STOKES_COUNT_2_(name, decl) ++n;
  STOKES_POOL_FIELDS(STOKES_COUNT_4_)
  STOKES_SCENE_FIELDS(STOKES_COUNT_2_)
  STOKES_RUN_FIELDS(STOKES_COUNT_2_)
  STOKES_FILM_FIELDS(STOKES_COUNT_2_)
#undef STOKES_COUNT_2_
#undef STOKES_COUNT_4_
  return n;
}

}  // namespace

void bind_wavefront_args(cl::Kernel& k, const std::string& kernel_name,
                         const WavefrontBindings& b) {
  // Kernels read at run time from another version of stokes (an old install, or STOKES_ROOT
  // pointing at other sources) have another parameter list: say so, rather than naming
  // whichever argument the device happens to refuse first.
  cl_uint takes = 0;
  try {
    takes = k.getInfo<CL_KERNEL_NUM_ARGS>();
  } catch (const cl::Error& e) {
    throw DeviceError("cannot query the arguments of kernel " + kernel_name + ": " + cl_error_name(e.err()));
  }
  if (takes != wavefront_arg_count())
    throw DeviceError("kernel " + kernel_name + " takes " + std::to_string(takes) +
                      (takes == 1 ? " argument" : " arguments") + " where this binary passes " +
                      std::to_string(wavefront_arg_count()) +
                      ": the kernels it read (" + kernel_dir().string() +
                      ") do not match this binary (another version of stokes, through STOKES_ROOT or an "
                      "old installation?)");
  cl_uint index = 0;
  const char* arg = "pool";
  auto set = [&](const char* name, const auto& value) {
    arg = name;
    k.setArg(index++, value);
  };
  try {
    const PathPool& pool = *b.pool;
    const SceneBuffers& scene = *b.scene;
    const RunConstants& run = b.run;
    set("pool", (cl_uint)pool.size);
#define STOKES_BIND_POOL_(name, type, extent, state) set(#name, pool.name);
    STOKES_POOL_FIELDS(STOKES_BIND_POOL_)
#undef STOKES_BIND_POOL_
#define STOKES_BIND_SCENE_(name, decl) set(#name, scene.name);
    STOKES_SCENE_FIELDS(STOKES_BIND_SCENE_)
#undef STOKES_BIND_SCENE_
#define STOKES_BIND_RUN_(name, decl) set(#name, run.name);
    STOKES_RUN_FIELDS(STOKES_BIND_RUN_)
#undef STOKES_BIND_RUN_
    if (!b.film) throw std::logic_error("bind_wavefront_args: no film");
    const DeviceFilm::Args& film = b.film->args();
#define STOKES_BIND_FILM_(name, decl) set(#name, film.name);
    STOKES_FILM_FIELDS(STOKES_BIND_FILM_)
#undef STOKES_BIND_FILM_
  } catch (const cl::Error& e) {
    throw DeviceError("cannot bind argument " + std::to_string(index - 1) + " (" + arg + ") of kernel " +
                      kernel_name + ": " + cl_error_name(e.err()));
  }
}

}  // namespace stokes

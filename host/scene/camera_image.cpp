#include "scene/camera_image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stokes {

namespace {

constexpr double kDegPerRad = 57.29577951308232;
constexpr int kMaxSide = 32768;  // as --res

double horizontal_fov(const Camera& c, double aspect) {
  return 2.0 * std::atan(std::tan(0.5 * double(c.yfov)) * aspect);
}

bool orthographic(const Camera& c) { return c.projection == CameraProjection::kOrthographic; }

}  // namespace

double camera_aspect(const Camera& camera) {
  return camera.aspect_ratio > 0.0f ? double(camera.aspect_ratio) : 0.0;
}

ImageSize default_image_size(const Camera& camera, int multiple) {
  const double a = camera_aspect(camera);
  const int m = std::max(1, multiple);
  auto side = [&](double exact) { return std::max(m, int(std::lround(exact / m)) * m); };
  ImageSize s{kDefaultImageLongSide, kDefaultImageLongSide};
  if (a > 1.0)
    s.height = side(kDefaultImageLongSide / a);
  else if (a > 0.0 && a < 1.0)
    s.width = side(kDefaultImageLongSide * a);
  return s;
}

bool image_keeps_camera_aspect(const Camera& camera, int width, int height) {
  const double a = camera_aspect(camera);
  if (!(a > 0.0)) return true;
  return std::fabs(width - height * a) <= 0.5 + 1e-9 * width || std::fabs(height - width / a) <= 0.5 + 1e-9 * height;
}

std::string camera_aspect_warning(const Camera& camera, int width, int height) {
  if (image_keeps_camera_aspect(camera, width, height)) return "";
  const double a = camera_aspect(camera), image = double(width) / double(height);
  // the --res that keeps the camera's framing: the width kept, else the height
  int w = width, h = int(std::lround(width / a));
  if (h < 1 || h > kMaxSide) {
    h = height;
    w = std::clamp(int(std::lround(height * a)), 1, kMaxSide);
  }
  h = std::clamp(h, 1, kMaxSide);
  char text[600];
  if (orthographic(camera)) {
    std::snprintf(text, sizeof text,
                  "camera '%s': its aspect ratio %.4g (xmag / ymag) is not the image's %dx%d (%.4g): the height is "
                  "kept (ymag %g m) and the width follows the image (xmag %.4g m instead of %.4g m); --res %dx%d "
                  "keeps the camera's framing",
                  camera.name.c_str(), a, width, height, image, camera.ymag, camera.ymag * image, camera.ymag * a, w,
                  h);
  } else {
    std::snprintf(text, sizeof text,
                  "camera '%s': its aspect ratio %.4g (aspectRatio) is not the image's %dx%d (%.4g): the vertical "
                  "field of view is kept (yfov %.1f deg) and the horizontal one follows the image (%.1f deg instead "
                  "of %.1f deg); --res %dx%d keeps the camera's framing",
                  camera.name.c_str(), a, width, height, image, camera.yfov * kDegPerRad,
                  horizontal_fov(camera, image) * kDegPerRad, horizontal_fov(camera, a) * kDegPerRad, w, h);
  }
  return text;
}

std::string describe_camera_optics(const Camera& camera, int width, int height) {
  const double a = camera_aspect(camera), image = double(width) / double(height);
  char aspect[120];
  if (a > 0.0)
    std::snprintf(aspect, sizeof aspect, "aspect %.4g", a);
  else
    std::snprintf(aspect, sizeof aspect, "aspect from the image");
  char field[200];
  if (orthographic(camera))
    std::snprintf(field, sizeof field, "orthographic, xmag %.4g m, ymag %.4g m", camera.ymag * (a > 0 ? a : image),
                  camera.ymag);
  else
    std::snprintf(field, sizeof field, "perspective, yfov %.2f deg (horizontal %.2f deg at %dx%d)",
                  camera.yfov * kDegPerRad, horizontal_fov(camera, image) * kDegPerRad, width, height);
  char lens[200];
  if (camera.aperture_radius > 0.0f)
    std::snprintf(lens, sizeof lens, "thin lens, aperture radius %g m, focus distance %g m", camera.aperture_radius,
                  camera.focus_distance);
  else
    std::snprintf(lens, sizeof lens, "pinhole");
  return std::string(field) + ", " + aspect + ", " + lens;
}

}  // namespace stokes

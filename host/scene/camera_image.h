#pragma once
// The image a camera renders: the resolution without --res (the camera's aspect ratio at
// a fixed longer side), whether a given resolution keeps the camera's aspect, and the
// warning when it does not (docs/scene-format.md, "Cameras").
#include <string>

#include "scene/scene.h"

namespace stokes {

// The longer side of the image rendered without --res.
constexpr int kDefaultImageLongSide = 512;

struct ImageSize {
  int width = 0, height = 0;
};

// The camera's own aspect ratio, width / height: the perspective camera's aspectRatio, an
// orthographic camera's xmag / ymag; 0 when the camera gives none (it takes the image's).
double camera_aspect(const Camera& camera);

// Without --res: the camera's aspect with the longer side kDefaultImageLongSide, the
// shorter one rounded to whole pixels (at least 1); square for a camera without an aspect.
// `multiple` > 1: the shorter side rounded to a multiple of it instead (a polarisation
// sensor's mosaic needs whole 2x2 cells or 4x4 superpixels).
ImageSize default_image_size(const Camera& camera, int multiple = 1);

// Whether width x height has the camera's aspect up to the rounding to whole pixels
// (|width − height·a| ≤ 0.5 or |height − width/a| ≤ 0.5); true for a camera without one.
bool image_keeps_camera_aspect(const Camera& camera, int width, int height);

// "" when the image keeps the camera's aspect, else one line naming the camera: the
// vertical field (yfov, or ymag) is kept and the horizontal one follows the image, with
// the horizontal field the camera asked for and the --res that would keep it.
std::string camera_aspect_warning(const Camera& camera, int width, int height);

// The camera in one line for `stokes info`: its type, field (yfov and the horizontal
// field, or xmag and ymag), aspect, lens (pinhole or thin lens) and filter count.
std::string describe_camera_optics(const Camera& camera, int width, int height);

}  // namespace stokes

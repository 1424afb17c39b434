#pragma once
// PNG views of a Stokes image, in the spirit of the standardised polarisation
// visualisation of Wilkie & Weidlich (SCCG 2010). From the luminance (Y) of each Stokes
// component; pixels with no light are black. Colour keys (docs/polarisation.md):
//   <out>.dop.png       degree of polarisation √(S1²+S2²+S3²)/S0, black 0 … white 1
//   <out>.aolp.png      angle of linear polarisation as hue (0° red, 45° yellow-green,
//                       90° cyan, 135° violet; the image's horizontal is 0°, counter-
//                       clockwise as the viewer sees the image), degree of linear
//                       polarisation as saturation (white = unpolarised)
//   <out>.circular.png  S3/S0 signed: blue for S3 > 0 (left-handed, kernels/mueller.h),
//                       yellow for S3 < 0, black for none
#include <filesystem>
#include <vector>

namespace stokes {

// The three files write_polarisation_views writes beside `exr_path` (dop, aolp, circular).
std::vector<std::filesystem::path> polarisation_view_paths(const std::filesystem::path& exr_path);

// stokes_xyz: 4 components × 3 (XYZ) floats per pixel. Returns the files written.
std::vector<std::filesystem::path> write_polarisation_views(const std::filesystem::path& exr_path, int width,
                                                             int height, const std::vector<float>& stokes_xyz);

// The same quantities per pixel, for tests: {DoP, DoLP, AoLP (radians, [0, π)), S3/S0}.
struct PolarisationView {
  float dop, dolp, aolp, circular;
};
PolarisationView polarisation_view(float s0, float s1, float s2, float s3);

}  // namespace stokes

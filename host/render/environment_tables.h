#pragma once
// The device form of an image environment (kernels/environment.h): the image's block of
// header, marginal and conditional CDFs and pixels, appended to the spectrum table as
// whole rows, and its DeviceLight (LIGHT_ENVIRONMENT_IMAGE).
#include <vector>

#include "kernels/shared/scene_layout.h"
#include "scene/environment_image.h"

namespace stokes {

// Appends the block to `spectra` (padded to whole rows of SPECTRUM_SAMPLES) and returns
// the light: type, prim (the block's first row) and spectrum (`mean_row`, the image's mean
// radiance, for the light's power). `d65_row`: the D65 row RGB pixels are multiplied by.
DeviceLight add_environment_image(const EnvironmentImage& image, int d65_row, int mean_row,
                                  std::vector<float>& spectra);

// A sky (image.sky set): the block holds the header and the CDFs of its tabulated
// distribution, no pixels; the header also the sky's spectrum row `sky_row`, the sun's
// direction, δ_max, the cosine of the sun's angular radius and (set by the caller with
// set_environment_sun) the sun's light index. LIGHT_ENVIRONMENT_SKY.
DeviceLight add_environment_sky(const EnvironmentImage& image, int sky_row, int mean_row, std::vector<float>& spectra);
// The sun disc of a sky (LIGHT_SUN), its spectrum row `sun_row`, `area` its solid angle's
// 1 − cos(radius); records its index in the sky's block.
DeviceLight environment_sun_light(const DeviceLight& sky, int sun_row, int sun_index, double sun_radius_rad,
                                  std::vector<float>& spectra);

// The sampling distribution the block holds, per pixel (row-major from the top): the
// probability of choosing the pixel (∝ luminance × its solid angle; uniform in solid angle
// where the image has no luminance anywhere). For tests and `stokes info`.
std::vector<double> environment_pixel_probabilities(const EnvironmentImage& image);

}  // namespace stokes

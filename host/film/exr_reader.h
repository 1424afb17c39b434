#pragma once
// Reads back what write_exr wrote (film/film.h): the spectral layout's S0..S3 channels by
// the stokes:bands attribute, R, G, B, further float channels, the sample counts, the
// counters and the stokes:* string attributes, so that stokes merge can combine images
// and tests can compare them.
#include <filesystem>
#include <string>

#include "film/film.h"

namespace stokes {

struct ExrImage {
  // s0 and the band layout, band_coverage from the channels stokes.coverage.<λ>nm (empty
  // when the file has none); xyz from the file's linear sRGB (R, G, B), or 0 when they are
  // not sRGB (the attribute stokes:rgb says what they are: camera raw colour, whose XYZ
  // the file does not hold); samples_per_pixel,
  // samples_requested and counters from their attributes; metadata: every other
  // "stokes:*" string attribute (stokes:sampleRanges included).
  FilmImage image;
  // S1..S3 per band (when the file has them), every further float channel (S1.R, ...),
  // the polarisation handedness; rgb: the R, G, B when they are not sRGB (stokes:rgb), so
  // that writing the image again writes them as they are (film/film.h).
  ExrLayers layers;
  // R, G, B as read (3 floats per pixel), for comparisons without the conversion
  std::vector<float> rgb;
};

// Throws InputError "cannot read <path>: <reason>" for a file that is missing, not an
// OpenEXR image, or not one stokes wrote (no stokes:bands, a missing S0 band channel or
// R/G/B, a channel that is not 32-bit float, a partial Stokes layer, ...).
ExrImage read_exr(const std::filesystem::path& path);

}  // namespace stokes

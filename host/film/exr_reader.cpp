#include "film/exr_reader.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfStringAttribute.h>

#include <climits>
#include <set>

#include "common/error.h"
#include "film/band_estimator.h"
#include "film/exr_metadata.h"
#include "spectra/colour.h"

namespace stokes {

namespace {

[[noreturn]] void bad(const std::filesystem::path& path, const std::string& why) {
  throw InputError("cannot read " + path.string() + ": " + why);
}

uint64_t count_attribute(const Imf::Header& h, const char* name, const std::filesystem::path& path, bool required) {
  if (const auto* i = h.findTypedAttribute<Imf::IntAttribute>(name)) {
    if (i->value() < 0) bad(path, std::string("attribute ") + name + " is negative");
    return uint64_t(i->value());
  }
  if (const auto* s = h.findTypedAttribute<Imf::StringAttribute>(name)) {
    const std::string& v = s->value();
    if (v.empty() || v.size() > 19 || v.find_first_not_of("0123456789") != std::string::npos)
      bad(path, std::string("attribute ") + name + " '" + v + "' is not a count");
    return std::stoull(v);
  }
  if (required) bad(path, std::string("attribute ") + name + " is missing (not an image stokes wrote)");
  return 0;
}

}  // namespace

ExrImage read_exr(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) bad(path, "no such regular file");
  ExrImage out;
  FilmImage& img = out.image;
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& h = file.header();
    const Imath::Box2i dw = h.dataWindow();
    const long w = long(dw.max.x) - dw.min.x + 1, ht = long(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || ht <= 0 || w > 32768 || ht > 32768)
      bad(path, "the image is " + std::to_string(w) + "x" + std::to_string(ht) + " pixels (1..32768 each allowed)");
    img.width = int(w);
    img.height = int(ht);
    const auto* bands = h.findTypedAttribute<Imf::StringAttribute>("stokes:bands");
    if (!bands) bad(path, "attribute stokes:bands is missing (not an image stokes wrote)");
    try {
      img.bands = BandLayout::parse(bands->value());
    } catch (const Error& e) {
      bad(path, "attribute stokes:bands: " + std::string(e.what()));
    }
    img.samples_per_pixel = count_attribute(h, "stokes:samplesPerPixel", path, true);
    img.samples_requested = count_attribute(h, "stokes:samplesRequested", path, true);
    img.counters.nonfinite_samples = count_attribute(h, "stokes:nonFiniteSamples", path, false);
    img.counters.invalid_rays = count_attribute(h, "stokes:invalidRays", path, false);
    if (const auto* ph = h.findTypedAttribute<Imf::StringAttribute>("polarisationHandedness"))
      out.layers.polarisation_handedness = ph->value();
    static const std::set<std::string> kWriterSets = {"stokes:samplesPerPixel", "stokes:samplesRequested",
                                                      "stokes:nonFiniteSamples", "stokes:invalidRays",
                                                      "stokes:complete", "stokes:bands"};
    for (auto it = h.begin(); it != h.end(); ++it) {
      const std::string name = it.name();
      if (name.rfind("stokes:", 0) != 0 || kWriterSets.count(name)) continue;
      const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute());
      if (!s) bad(path, "attribute " + name + " is not a string");
      img.metadata[name] = s->value();
    }

    const int nb = img.bands.count();
    const size_t npix = img.pixel_count();
    std::set<std::string> wanted;
    auto check_channel = [&](const std::string& name, bool required) {
      const Imf::Channel* c = h.channels().findChannel(name);
      if (!c) {
        if (required) bad(path, "channel " + name + " is missing");
        return false;
      }
      if (c->type != Imf::FLOAT)
        bad(path, "channel " + name + " is not 32-bit float (stokes merge and compare read 32-bit images, not --half ones)");
      if (c->xSampling != 1 || c->ySampling != 1) bad(path, "channel " + name + " is subsampled");
      wanted.insert(name);
      return true;
    };
    Imf::FrameBuffer frame;
    // slices address the data window's origin: base - (min.x + min.y * width) pixels
    const ptrdiff_t origin = ptrdiff_t(dw.min.x) + ptrdiff_t(dw.min.y) * ptrdiff_t(w);
    auto add_slice = [&](const std::string& name, float* data, size_t stride) {
      frame.insert(name, Imf::Slice(Imf::FLOAT, (char*)(data - origin * ptrdiff_t(stride)), sizeof(float) * stride,
                                    sizeof(float) * stride * size_t(w)));
    };
    img.s0.assign(npix * size_t(nb), 0.0f);
    for (int b = 0; b < nb; ++b) {
      const std::string name = spectral_channel_name(0, img.bands.centre(b));
      check_channel(name, true);
      add_slice(name, img.s0.data() + b, size_t(nb));
    }
    for (int s = 1; s <= 3; ++s) {
      const bool first = check_channel(spectral_channel_name(s, img.bands.centre(0)), false);
      if (!first) continue;
      std::vector<float>& comp = out.layers.stokes[size_t(s - 1)];
      comp.assign(npix * size_t(nb), 0.0f);
      for (int b = 0; b < nb; ++b) {
        const std::string name = spectral_channel_name(s, img.bands.centre(b));
        check_channel(name, true);
        add_slice(name, comp.data() + b, size_t(nb));
      }
    }
    // the bands' coverage (film/band_estimator.h): all bands or none
    if (check_channel(coverage_channel_name(img.bands.centre(0)), false)) {
      img.band_coverage.assign(npix * size_t(nb), 0.0f);
      for (int b = 0; b < nb; ++b) {
        const std::string name = coverage_channel_name(img.bands.centre(b));
        check_channel(name, true);
        add_slice(name, img.band_coverage.data() + b, size_t(nb));
      }
    }
    out.rgb.assign(npix * 3, 0.0f);
    const char* rgb_names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
      check_channel(rgb_names[c], true);
      add_slice(rgb_names[c], out.rgb.data() + c, 3);
    }
    std::vector<std::string> extra;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it)
      if (!wanted.count(it.name())) extra.push_back(it.name());
    out.layers.channels.reserve(extra.size());
    for (const std::string& name : extra) {
      check_channel(name, true);
      out.layers.channels.emplace_back(name, std::vector<float>(npix, 0.0f));
      add_slice(name, out.layers.channels.back().second.data(), 1);
    }
    file.setFrameBuffer(frame);
    file.readPixels(dw.min.y, dw.max.y);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    bad(path, e.what());
  }
  const size_t npix = img.pixel_count();
  img.xyz.assign(npix * 3, 0.0f);
  // R, G, B that are not sRGB (camera raw: cli/sensor_outputs.h) are kept as they are; the
  // file holds no XYZ of them
  if (img.metadata.count(kRgbAttribute)) {
    out.layers.rgb = out.rgb;
    return out;
  }
  // the writer's R, G, B are linear sRGB of XYZ: back to XYZ (float rounding apart)
  for (size_t p = 0; p < npix; ++p) {
    const Vec3d x = linear_srgb_to_xyz({out.rgb[3 * p], out.rgb[3 * p + 1], out.rgb[3 * p + 2]});
    for (int c = 0; c < 3; ++c) img.xyz[3 * p + size_t(c)] = float(x[size_t(c)]);
  }
  return out;
}

}  // namespace stokes

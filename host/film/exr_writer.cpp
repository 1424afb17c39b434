// The OpenEXR writer: the spectral layout of Fichet, Pacanowski & Wilkie (JCGT 2021).
//
// Every channel is a strided view into the caller's buffers (no copies of the spectral
// data): S0 and S1..S3 are pixel-major with bands.count() floats per pixel, so band b is
// the slice starting at data + b with an x stride of bands.count() floats.
//
// The file goes through AtomicFile via an Imf::OStream. OpenEXR writes the scan-line
// offset table in OutputFile's destructor and swallows errors there, so write failures
// are remembered by the stream and checked after the OutputFile is gone.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <Iex.h>
#include <half.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"
#include "film/atomic_file.h"
#include "film/band_estimator.h"
#include "film/exr_metadata.h"
#include "film/film.h"

namespace stokes {

namespace {

using film_detail::AtomicFile;

// A channel of the file: a float view with a stride (in floats) between pixels.
struct ChannelView {
  std::string name;
  const float* base;
  size_t stride;
};

// Imf::OStream onto an AtomicFile.
class AtomicOStream : public Imf::OStream {
 public:
  explicit AtomicOStream(AtomicFile& file)
      : Imf::OStream(file.target().c_str()), file_(file) {}
  void write(const char c[], int n) override {
    if (n < 0 || !file_.write(c, size_t(n))) throw Iex::IoExc(file_.error());
  }
  uint64_t tellp() override { return file_.position(); }
  void seekp(uint64_t pos) override {
    if (!file_.seek(pos)) throw Iex::IoExc(file_.error());
  }

 private:
  AtomicFile& file_;
};

// Inconsistent arguments from the caller (not the user's fault, but named clearly).
[[noreturn]] void bad_image(const std::filesystem::path& path, const std::string& why) {
  throw Error("cannot write " + path.string() + ": " + why, kExitInputError);
}

// Attributes with a non-string type in the OpenEXR standard (or structural ones): a
// string attribute of that name would mislead readers.
bool reserved_attribute(const std::string& name) {
  static const std::set<std::string> kReserved = {
      "channels", "compression", "dataWindow", "displayWindow", "lineOrder",
      "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth", "tiles", "type",
      "name", "version", "chunkCount", "maxSamplesPerPixel", "view", "multiView",
      "chromaticities", "whiteLuminance", "adoptedNeutral", "xDensity", "utcOffset",
      "longitude", "latitude", "altitude", "focus", "expTime", "aperture", "isoSpeed",
      "envmap", "keyCode", "timeCode", "framesPerSecond", "worldToCamera", "worldToNDC",
      "deepImageState", "originalDataWindow", "dwaCompressionLevel", "idManifest",
      "spectralLayoutVersion", "emissiveUnits", "polarisationHandedness",
      "stokes:samplesPerPixel", "stokes:samplesRequested", "stokes:complete",
      "stokes:bands", "stokes:nonFiniteSamples", "stokes:invalidRays"};
  return kReserved.count(name) != 0;
}

void insert_count(Imf::Header& header, const char* name, uint64_t value) {
  if (value <= uint64_t(INT_MAX))
    header.insert(name, Imf::IntAttribute(int(value)));
  else
    header.insert(name, Imf::StringAttribute(std::to_string(value)));
}

// ZIP compression dominates the writing time (a 1920×1080 image of 40 noisy bands is
// ~350 MB of floats, ~20 s through zlib on one core), and OpenEXR compresses in parallel
// only with a global thread pool, which is empty unless the program sets one up.
void ensure_exr_threads() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (Imf::globalThreadCount() == 0)
      Imf::setGlobalThreadCount(int(std::clamp(std::thread::hardware_concurrency(), 1u, 16u)));
  });
}

bool is_polarisation_channel(const std::string& name) {
  return name.size() > 3 && name[0] == 'S' && (name[1] >= '1' && name[1] <= '3') &&
         name[2] == '.';
}

}  // namespace

std::string spectral_channel_name(int component, double lambda_nm) {
  if (component < 0 || component > 3)
    throw Error("Stokes component " + std::to_string(component) + " is not 0..3",
                kExitInputError);
  if (!std::isfinite(lambda_nm) || lambda_nm < 0 || lambda_nm > 1e9)
    throw Error("wavelength " + std::to_string(lambda_nm) + " nm cannot name a channel",
                kExitInputError);
  // Fixed point with six decimals from integers: independent of the C locale.
  const long long micro = std::llround(lambda_nm * 1e6);
  std::string frac = std::to_string(micro % 1000000);
  frac.insert(0, 6 - frac.size(), '0');
  return "S" + std::to_string(component) + "." + std::to_string(micro / 1000000) + "," +
         frac + "nm";
}

void write_exr(const std::filesystem::path& path, const FilmImage& image,
               const ExrLayers& layers, ExrPixels pixel_type) {
  // ---- check the arguments before touching the file system --------------------------
  if (image.width <= 0 || image.height <= 0)
    bad_image(path, "the image is empty (" + std::to_string(image.width) + "×" +
                        std::to_string(image.height) + " pixels)");
  const int nb = image.bands.count();
  if (nb < 1 || nb > BandLayout::kMaxBands)
    bad_image(path, "the band layout " + image.bands.spec() + " has " + std::to_string(nb) +
                        " bands (1.." + std::to_string(BandLayout::kMaxBands) + " allowed)");
  const size_t pixels = image.pixel_count();
  const size_t spectral_size = pixels * size_t(nb);
  if (image.s0.size() != spectral_size)
    bad_image(path, "S0 holds " + std::to_string(image.s0.size()) + " floats, " +
                        std::to_string(spectral_size) + " expected (" +
                        std::to_string(image.width) + "×" + std::to_string(image.height) +
                        " pixels × " + std::to_string(nb) + " bands)");
  if (image.xyz.size() != pixels * 3)
    bad_image(path, "XYZ holds " + std::to_string(image.xyz.size()) + " floats, " +
                        std::to_string(pixels * 3) + " expected");

  // the bands' coverage, for stokes merge (film/band_estimator.h); a --half image has it
  // too (every channel as a half), though the merge reads 32-bit images only
  const bool coverage = !image.band_coverage.empty();
  if (!image.band_coverage.empty() && image.band_coverage.size() != spectral_size)
    bad_image(path, "the band coverage holds " + std::to_string(image.band_coverage.size()) + " floats, " +
                        std::to_string(spectral_size) + " expected");

  bool polarised = false;
  for (int s = 0; s < 3; ++s) {
    const auto& v = layers.stokes[size_t(s)];
    if (v.empty()) continue;
    polarised = true;
    if (v.size() != spectral_size)
      bad_image(path, "S" + std::to_string(s + 1) + " holds " + std::to_string(v.size()) +
                          " floats, " + std::to_string(spectral_size) + " expected");
  }
  for (const auto& [name, data] : layers.channels) {
    if (name.empty()) bad_image(path, "an extra channel has an empty name");
    if (data.size() != pixels)
      bad_image(path, "channel '" + name + "' holds " + std::to_string(data.size()) +
                          " floats, " + std::to_string(pixels) + " expected");
    if (is_polarisation_channel(name)) polarised = true;
  }
  const std::string& handedness = layers.polarisation_handedness;
  if (!handedness.empty() && handedness != "left" && handedness != "right")
    bad_image(path, "polarisation handedness '" + handedness + "' is not \"left\" or \"right\"");
  if (polarised && handedness.empty())
    bad_image(path, "the image has Stokes components beyond S0 but no polarisation handedness");

  // ---- the channels ---------------------------------------------------------------------
  if (!layers.rgb.empty() && layers.rgb.size() != pixels * 3)
    bad_image(path, "the camera raw RGB holds " + std::to_string(layers.rgb.size()) + " floats, " +
                        std::to_string(pixels * 3) + " expected");
  const std::vector<float> rgb = layers.rgb.empty() ? image.linear_srgb() : layers.rgb;
  std::vector<ChannelView> views;
  views.reserve(size_t(nb) * 5 + 3 + layers.channels.size());
  for (int b = 0; b < nb; ++b)
    views.push_back({spectral_channel_name(0, image.bands.centre(b)), image.s0.data() + b,
                     size_t(nb)});
  for (int s = 0; s < 3; ++s) {
    const auto& v = layers.stokes[size_t(s)];
    if (v.empty()) continue;
    for (int b = 0; b < nb; ++b)
      views.push_back({spectral_channel_name(s + 1, image.bands.centre(b)), v.data() + b,
                       size_t(nb)});
  }
  if (coverage)
    for (int b = 0; b < nb; ++b)
      views.push_back({coverage_channel_name(image.bands.centre(b)), image.band_coverage.data() + b, size_t(nb)});
  views.push_back({"R", rgb.data() + 0, 3});
  views.push_back({"G", rgb.data() + 1, 3});
  views.push_back({"B", rgb.data() + 2, 3});
  for (const auto& [name, data] : layers.channels) views.push_back({name, data.data(), 1});

  std::set<std::string> names;
  for (const ChannelView& v : views)
    if (!names.insert(v.name).second)
      bad_image(path, "two channels are named '" + v.name +
                          "' (band centres too close, or an extra channel clashes)");

  // ---- the header -----------------------------------------------------------------------
  Imf::Header header(image.width, image.height);  // data = display window, y down
  header.compression() = Imf::ZIP_COMPRESSION;
  header.lineOrder() = Imf::INCREASING_Y;
  Imf::FrameBuffer frame;
  const size_t row_floats = size_t(image.width);
  // half: each channel converted into a buffer of its own (the writer does not convert)
  std::vector<std::vector<Imath::half>> halves(pixel_type == ExrPixels::kHalf ? views.size() : 0);
  for (size_t c = 0; c < views.size(); ++c) {
    const ChannelView& v = views[c];
    if (pixel_type == ExrPixels::kHalf) {
      std::vector<Imath::half>& h = halves[c];
      h.resize(image.pixel_count());
      for (size_t i = 0; i < h.size(); ++i) h[i] = Imath::half(v.base[i * v.stride]);
      header.channels().insert(v.name, Imf::Channel(Imf::HALF));
      frame.insert(v.name, Imf::Slice(Imf::HALF, (char*)h.data(), sizeof(Imath::half),
                                      sizeof(Imath::half) * row_floats));
      continue;
    }
    header.channels().insert(v.name, Imf::Channel(Imf::FLOAT));
    frame.insert(v.name, Imf::Slice(Imf::FLOAT, (char*)v.base, sizeof(float) * v.stride,
                                    sizeof(float) * v.stride * row_floats));
  }
  header.insert("spectralLayoutVersion", Imf::StringAttribute("1.0"));
  header.insert("emissiveUnits", Imf::StringAttribute("W.m^-2.sr^-1"));
  if (polarised) header.insert("polarisationHandedness", Imf::StringAttribute(handedness));
  if (layers.rgb.empty()) Imf::addChromaticities(header, Imf::Chromaticities());  // Rec. 709 primaries, D65 white
  insert_count(header, "stokes:samplesPerPixel", image.samples_per_pixel);
  insert_count(header, "stokes:samplesRequested", image.samples_requested);
  insert_count(header, "stokes:nonFiniteSamples", image.counters.nonfinite_samples);
  insert_count(header, "stokes:invalidRays", image.counters.invalid_rays);
  header.insert("stokes:complete", Imf::StringAttribute(image.complete() ? "true" : "false"));
  header.insert("stokes:bands", Imf::StringAttribute(image.bands.spec()));
  for (const auto& [key, value] : image.metadata) {
    if (key.empty()) bad_image(path, "a metadata attribute has an empty name");
    if (reserved_attribute(key) || header.find(key) != header.end())
      bad_image(path, "metadata attribute '" + key + "' clashes with an attribute the writer sets");
    header.insert(key, Imf::StringAttribute(value));
  }
  add_sample_metadata(header, image, path);  // film/exr_metadata.h: stokes:sampleRanges

  // ---- the file -------------------------------------------------------------------------
  ensure_exr_threads();
  AtomicFile file(path);
  try {
    AtomicOStream stream(file);
    Imf::OutputFile out(stream, header);
    out.setFrameBuffer(frame);
    out.writePixels(image.height);
  } catch (const std::exception& e) {
    file.fail(e.what());  // keeps the stream's own (first) error when there is one
  }
  file.commit();  // throws with the recorded failure, removing the temporary
}

}  // namespace stokes

// `stokes merge A.exr B.exr ... -o OUT.exr`: images of disjoint samples of one render
// (stokes render --shard I/N, or any renders of one scene and settings with different
// sample ranges) combined, weighted by their samples (docs/scaling.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/outputs.h"
#include "common/error.h"
#include "film/camera_response.h"
#include "film/exr_metadata.h"
#include "film/exr_reader.h"
#include "film/film.h"
#include "film/film_merge.h"

namespace stokes::cli {
namespace {

namespace fs = std::filesystem;

const char* kMergeUsage =
    "usage: stokes merge A.exr B.exr ... -o OUT.exr [--exposure EV] [--quiet]\n"
    "  Combines spectral EXRs of one render that hold disjoint samples (stokes render\n"
    "  --shard I/N), weighted by their sample counts; an interrupted part counts with the\n"
    "  samples it has. Refuses images of another scene, settings, seed, bands or size, and\n"
    "  images that hold the same samples. Writes OUT.exr and its preview OUT.png.\n";

std::string attribute_or_absent(const FilmImage& im, const std::string& key) {
  auto it = im.metadata.find(key);
  return it == im.metadata.end() ? "(absent)" : "'" + it->second + "'";
}

// Why `b` cannot be merged with `a` ("" when it can), naming the setting.
std::string mismatch(const fs::path& pa, const ExrImage& a, const fs::path& pb, const ExrImage& b) {
  const FilmImage &x = a.image, &y = b.image;
  auto differ = [&](const std::string& what, const std::string& va, const std::string& vb) {
    return what + " differs: " + pa.string() + " has " + va + ", " + pb.string() + " has " + vb;
  };
  if (x.width != y.width || x.height != y.height)
    return differ("the resolution", std::to_string(x.width) + "x" + std::to_string(x.height),
                  std::to_string(y.width) + "x" + std::to_string(y.height));
  if (x.bands.spec() != y.bands.spec()) return differ("stokes:bands", x.bands.spec(), y.bands.spec());
  for (const std::string& key : merge_identity_keys()) {
    const std::string va = attribute_or_absent(x, key), vb = attribute_or_absent(y, key);
    if (va != vb) return differ(key, va, vb);
  }
  if (x.band_coverage.empty() != y.band_coverage.empty())
    return differ("the bands' coverage (channels stokes.coverage.<λ>nm, written since the ratio band estimator)",
                  x.band_coverage.empty() ? "none" : "them", y.band_coverage.empty() ? "none" : "them");
  for (int s = 0; s < 3; ++s)
    if (a.layers.stokes[size_t(s)].empty() != b.layers.stokes[size_t(s)].empty())
      return differ("the Stokes output (--stokes)", a.layers.stokes[size_t(s)].empty() ? "S0 only" : "S0..S3",
                    b.layers.stokes[size_t(s)].empty() ? "S0 only" : "S0..S3");
  std::set<std::string> ca, cb;
  for (const auto& c : a.layers.channels) ca.insert(c.first);
  for (const auto& c : b.layers.channels) cb.insert(c.first);
  if (ca != cb)
    return differ("the set of extra channels", std::to_string(ca.size()) + " extra", std::to_string(cb.size()) + " extra");
  if (a.layers.polarisation_handedness != b.layers.polarisation_handedness)
    return differ("polarisationHandedness", a.layers.polarisation_handedness, b.layers.polarisation_handedness);
  return "";
}

SampleRanges ranges_of(const fs::path& p, const FilmImage& im) {
  auto it = im.metadata.find(kSampleRangesAttribute);
  // an image from before sample ranges were recorded holds the first samples
  if (it == im.metadata.end()) return SampleRanges(0, im.samples_per_pixel);
  SampleRanges r = SampleRanges::parse(it->second, p.string() + ": attribute " + kSampleRangesAttribute);
  if (r.count() != im.samples_per_pixel)
    throw InputError(p.string() + ": attribute " + std::string(kSampleRangesAttribute) + " '" + it->second +
                     "' holds " + std::to_string(r.count()) + " samples but stokes:samplesPerPixel is " +
                     std::to_string(im.samples_per_pixel));
  return r;
}

// The samples each pixel kept, out of the image's channels (kPixelSamplesChannel); empty
// when the image has no such channel (every pixel kept stokes:samplesPerPixel).
std::vector<uint32_t> take_pixel_samples(const fs::path& p, ExrImage& im) {
  auto& ch = im.layers.channels;
  auto it = std::find_if(ch.begin(), ch.end(), [](const auto& c) { return c.first == kPixelSamplesChannel; });
  if (it == ch.end()) return {};
  std::vector<uint32_t> n(it->second.size());
  for (size_t i = 0; i < n.size(); ++i) {
    const float v = it->second[i];
    if (!(v >= 0.0f) || v > float(im.image.samples_per_pixel) || v != std::floor(v))
      throw InputError(p.string() + ": channel " + kPixelSamplesChannel + " at pixel " + std::to_string(i) +
                       " is not a sample count of 0.." + std::to_string(im.image.samples_per_pixel));
    n[i] = uint32_t(v);
  }
  ch.erase(it);
  return n;
}

// The gains of a camera raw image's preview (its attribute stokes:previewWhiteBalance, as
// the render wrote it; none: 1).
std::vector<double> preview_white_balance(const fs::path& p, const FilmImage& im) {
  std::vector<double> gains;
  auto it = im.metadata.find(kPreviewWhiteBalanceAttribute);
  if (it == im.metadata.end()) return gains;
  std::istringstream in(it->second);
  std::string word;
  while (in >> word) {
    size_t used = 0;
    double g = 0.0;
    try {
      g = std::stod(word, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != word.size() || !(g > 0.0 && g <= 1e6) || gains.size() == 3)
      throw InputError(p.string() + ": attribute " + kPreviewWhiteBalanceAttribute + " '" + it->second +
                       "' is not 1 or 3 gains in (0, 1e+06]");
    gains.push_back(g);
  }
  if (gains.size() != 1 && gains.size() != 3)
    throw InputError(p.string() + ": attribute " + kPreviewWhiteBalanceAttribute + " '" + it->second +
                     "' is not 1 or 3 gains in (0, 1e+06]");
  return gains;
}

// The extra channels in the first image's order (reordered to it).
void order_channels_like(const ExrLayers& first, ExrLayers& l) {
  std::vector<std::pair<std::string, std::vector<float>>> sorted;
  for (const auto& c : first.channels)
    for (auto& d : l.channels)
      if (d.first == c.first) sorted.push_back(std::move(d));
  l.channels = std::move(sorted);
}

}  // namespace

int cmd_merge(const std::vector<std::string>& argv) {
  Args args(argv, {"-o", "--exposure"}, {"--quiet", "--help"});
  if (args.flag("--help")) {
    std::fputs(kMergeUsage, stdout);
    return 0;
  }
  if (args.positional().empty()) throw UsageError(std::string("stokes merge needs the images to merge\n") + kMergeUsage);
  const auto o = args.value("-o");
  if (!o) throw UsageError(std::string("stokes merge needs -o OUT.exr\n") + kMergeUsage);
  const fs::path out = *o;
  if (out.extension() != ".exr") throw UsageError("-o: the output must be an .exr file, got '" + out.string() + "'");
  const double exposure = args.number_or("--exposure", 0.0);
  std::vector<fs::path> inputs(args.positional().begin(), args.positional().end());
  for (size_t i = 0; i < inputs.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (fs::weakly_canonical(inputs[i]) == fs::weakly_canonical(inputs[j]))
        throw UsageError("stokes merge: " + inputs[i].string() + " is given twice");
  const fs::path png = preview_path_for(out);
  check_outputs(inputs, {out, png});

  // one input at a time: the first's header and the sums stay, each other input is read,
  // checked against the first and added
  ExrImage first;
  FilmAccumulator acc;
  SampleRanges all;
  std::string merged, devices;
  std::set<std::string> device_set;
  bool any_kept = false;  // an input has per-pixel sample counts
  for (size_t i = 0; i < inputs.size(); ++i) {
    ExrImage im = read_exr(inputs[i]);
    const std::vector<uint32_t> kept = take_pixel_samples(inputs[i], im);
    any_kept = any_kept || !kept.empty();
    if (i > 0) {
      const std::string why = mismatch(inputs[0], first, inputs[i], im);
      if (!why.empty()) throw InputError("cannot merge: " + why);
      order_channels_like(first.layers, im.layers);
    }
    const SampleRanges r = ranges_of(inputs[i], im.image);
    if (r.empty()) throw InputError("cannot merge: " + inputs[i].string() + " holds no sample");
    if (const std::string both = all.overlap(r); !both.empty())
      throw InputError("cannot merge: " + inputs[i].string() + " holds samples " + both +
                       " that an image before it holds too (stokes:sampleRanges " + r.spec() + ")");
    all.add(r);
    merged += (merged.empty() ? "" : ", ") + inputs[i].filename().string() + " [" + r.spec() + "]" +
              (im.image.complete() ? "" : " (incomplete)");
    auto dev = im.image.metadata.find("stokes:device");
    if (dev != im.image.metadata.end() && device_set.insert(dev->second).second)
      devices += (devices.empty() ? "" : "; ") + dev->second;
    acc.add(im.image, im.layers, kept);
    if (i == 0) {
      first = std::move(im);
      // only the header and the channel names are kept of it
      first.image.s0.clear();
      first.image.band_coverage.assign(first.image.band_coverage.empty() ? 0 : 1, 0.0f);
      first.image.xyz.clear();
      first.rgb.clear();
      first.layers.rgb.clear();
      for (auto& s : first.layers.stokes) s.assign(s.empty() ? 0 : 1, 0.0f);
      for (auto& c : first.layers.channels) c.second.clear();
    }
  }

  ExrLayers layers;
  FilmImage film = acc.result(&layers);
  if (any_kept) layers.channels.emplace_back(kPixelSamplesChannel, acc.pixel_samples());
  const size_t count = inputs.size();
  film.metadata[kSampleRangesAttribute] = all.spec();
  film.metadata["stokes:merged"] = merged;
  film.metadata.erase("stokes:shard");
  if (!devices.empty()) film.metadata["stokes:device"] = devices;
  // camera raw R, G, B (layers.rgb) are written as they are, and previewed as the render
  // previews them (cli/sensor_outputs.h)
  const std::vector<double> gains = layers.rgb.empty() ? std::vector<double>{} : preview_white_balance(inputs[0], film);
  write_exr(out, film, layers);
  try {
    if (layers.rgb.empty())
      write_png_preview(png, film, exposure);
    else
      write_camera_raw_preview(png, film.width, film.height, layers.rgb, exposure, gains);
  } catch (...) {
    std::error_code ec;
    fs::remove(out, ec);
    throw;
  }
  if (!args.flag("--quiet"))
    std::printf("merged %zu images: %llu spp (samples %s)%s -> %s, %s\n", count,
                (unsigned long long)film.samples_per_pixel, all.spec().c_str(),
                film.complete() ? "" : ", incomplete", out.c_str(), png.c_str());
  return kExitOk;
}

// `stokes compare A.exr B.exr [--tolerance R]`: whether two images of one render's samples
// agree within float rounding (a merge of shards against the single render, ...).
int cmd_compare(const std::vector<std::string>& argv) {
  Args args(argv, {"--tolerance"}, {"--help"});
  const char* usage =
      "usage: stokes compare A.exr B.exr [--tolerance R]\n"
      "  The largest difference of any channel value, relative to the pixel's scale (its\n"
      "  largest S0 band or |R|, |G|, |B| in B.exr). Exit status 0 when it is at most R\n"
      "  (default 1e-5: float rounding of the same samples summed in another order), 1 when\n"
      "  larger, when the images differ in size, bands or channels, or cannot be read.\n";
  if (args.flag("--help")) {
    std::fputs(usage, stdout);
    return 0;
  }
  if (args.positional().size() != 2) throw UsageError(std::string("stokes compare needs two images\n") + usage);
  const double tol = args.number_or("--tolerance", kFloatRounding);
  if (tol < 0) throw UsageError("--tolerance must not be negative");
  const fs::path a = args.positional()[0], b = args.positional()[1];
  const ImageDifference d = compare_images(read_exr(a), read_exr(b));
  if (!d.same_layout) throw InputError("cannot compare " + a.string() + " and " + b.string() + ": " + d.layout);
  std::printf("%s and %s: largest difference %.3g of the pixel's scale%s%s\n", a.c_str(), b.c_str(), d.worst,
              d.where.empty() ? "" : ", ", d.where.c_str());
  if (d.worst <= tol) return kExitOk;
  std::fprintf(stderr, "stokes: the images differ by more than %g\n", tol);
  return kExitInputError;
}

}  // namespace stokes::cli

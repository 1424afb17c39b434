// compare_renders: are two stokes EXR images the same estimate? For every channel the
// files share (every spectral band S0..S3, the RGB/XYZ previews, S1.R .. S3.B), the mean of
// each image, the mean of the difference image A − B and its standard error from the
// pixel-to-pixel scatter of the difference, SE = sd(A − B) / sqrt(npix) (the pixels are
// independent estimates; under "same estimator" every pixel's difference has expected
// value 0, whatever the image looks like). A channel is flagged when |mean diff| > K SE
// (K = 3 unless --sigma), when only one file has it, or when it holds non-finite values.
//
//   compare_renders A.exr B.exr [--json] [--sigma K]
//
// Exit status: 0 nothing flagged, 1 some channel flagged, 2 bad usage or unreadable file.
// With many channels some |z| > 3 happen by chance (two-sided p = 0.0027 per channel;
// neighbouring bands are correlated): the summary gives the expected count and the
// Bonferroni bound of a 5 % family-wise level for judging the worst channel.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStringAttribute.h>
#include <ImfIntAttribute.h>
#include <Iex.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace {

using json = nlohmann::json;

struct Image {
  std::string path;
  int width = 0, height = 0;
  std::vector<std::string> channels;  // in the file's (sorted) order
  std::map<std::string, std::string> attributes;  // the string and int attributes
  std::map<std::string, std::vector<float>> data;
};

Image read_exr(const std::string& path) {
  Image img;
  img.path = path;
  Imf::InputFile file(path.c_str());
  const Imf::Header& h = file.header();
  const Imath::Box2i dw = h.dataWindow();
  img.width = dw.max.x - dw.min.x + 1;
  img.height = dw.max.y - dw.min.y + 1;
  for (auto it = h.begin(); it != h.end(); ++it) {
    if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
      img.attributes[it.name()] = s->value();
    else if (const auto* i = dynamic_cast<const Imf::IntAttribute*>(&it.attribute()))
      img.attributes[it.name()] = std::to_string(i->value());
  }
  const size_t npix = (size_t)img.width * img.height;
  Imf::FrameBuffer fb;
  for (auto c = h.channels().begin(); c != h.channels().end(); ++c) {
    img.channels.push_back(c.name());
    std::vector<float>& v = img.data[c.name()];
    v.assign(npix, 0.0f);
    // base pointer for the data window's origin (OpenEXR's convention)
    char* base = (char*)(v.data() - (ptrdiff_t)dw.min.x - (ptrdiff_t)dw.min.y * img.width);
    fb.insert(c.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * img.width));
  }
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return img;
}

struct ChannelResult {
  std::string name;
  double mean_a = 0, mean_b = 0, diff = 0, se = 0, z = 0;
  size_t nonfinite_a = 0, nonfinite_b = 0, pixels = 0;
  bool identical = false;  // the same bits in every pixel
  bool flagged = false;
  std::string why;
};

ChannelResult compare_channel(const std::string& name, const std::vector<float>& a, const std::vector<float>& b,
                              double sigma) {
  ChannelResult r;
  r.name = name;
  r.identical = a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
  // two passes (the means, then the scatter) in double: bands of ~1e4 pixels are fine
  double sa = 0, sb = 0, sd = 0;
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const bool fa = std::isfinite(a[i]), fb = std::isfinite(b[i]);
    r.nonfinite_a += !fa;
    r.nonfinite_b += !fb;
    if (!fa || !fb) continue;
    sa += a[i];
    sb += b[i];
    sd += (double)a[i] - (double)b[i];
    ++n;
  }
  r.pixels = n;
  if (n == 0) {
    r.flagged = true;
    r.why = "no finite pixels";
    return r;
  }
  r.mean_a = sa / n;
  r.mean_b = sb / n;
  r.diff = sd / n;
  double ss = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i])) continue;
    const double d = (double)a[i] - (double)b[i] - r.diff;
    ss += d * d;
  }
  r.se = n > 1 ? std::sqrt(ss / (n - 1) / n) : 0.0;
  if (r.se > 0)
    r.z = r.diff / r.se;
  else
    r.z = r.diff == 0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), r.diff);
  if (std::abs(r.z) > sigma) {
    r.flagged = true;
    r.why = "|mean diff| > " + std::to_string(sigma).substr(0, 4) + " SE";
  }
  if (r.nonfinite_a || r.nonfinite_b) {
    r.flagged = true;
    r.why += std::string(r.why.empty() ? "" : "; ") + "non-finite values (" + std::to_string(r.nonfinite_a) + " in A, " +
             std::to_string(r.nonfinite_b) + " in B)";
  }
  return r;
}

// z such that the two-sided normal tail 2 Q(z) = p (bisection on erfc).
double two_sided_z(double p) {
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (std::erfc(mid / std::sqrt(2.0)) > p)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

int usage(const char* why) {
  if (why) std::fprintf(stderr, "compare_renders: %s\n", why);
  std::fprintf(stderr, "usage: compare_renders A.exr B.exr [--json] [--sigma K]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  bool as_json = false;
  double sigma = 3.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      as_json = true;
    } else if (a == "--sigma") {
      if (++i >= argc) return usage("--sigma needs a value");
      char* end = nullptr;
      sigma = std::strtod(argv[i], &end);
      if (!end || *end || !(sigma > 0)) return usage("--sigma wants a positive number");
    } else if (a == "--help" || a == "-h") {
      usage(nullptr);
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      return usage(("unknown option " + a).c_str());
    } else {
      files.push_back(a);
    }
  }
  if (files.size() != 2) return usage("two EXR files are needed");

  Image A, B;
  try {
    A = read_exr(files[0]);
    B = read_exr(files[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compare_renders: cannot read %s\n", e.what());
    return 2;
  }
  if (A.width != B.width || A.height != B.height) {
    std::fprintf(stderr, "compare_renders: %s is %dx%d, %s is %dx%d\n", A.path.c_str(), A.width, A.height,
                 B.path.c_str(), B.width, B.height);
    return 2;
  }

  std::vector<ChannelResult> results;
  std::vector<std::string> only_a, only_b;
  for (const std::string& c : A.channels) {
    if (!B.data.count(c)) {
      only_a.push_back(c);
      continue;
    }
    results.push_back(compare_channel(c, A.data[c], B.data[c], sigma));
  }
  for (const std::string& c : B.channels)
    if (!A.data.count(c)) only_b.push_back(c);

  size_t flagged = only_a.size() + only_b.size(), identical = 0;
  const ChannelResult* worst = nullptr;
  for (const ChannelResult& r : results) {
    flagged += r.flagged;
    identical += r.identical;
    if (!worst || std::abs(r.z) > std::abs(worst->z)) worst = &r;
  }
  const size_t n = results.size();
  const double p_one = std::erfc(sigma / std::sqrt(2.0));
  const double bonferroni_z = n ? two_sided_z(0.05 / n) : 0.0;

  auto attr = [](const Image& img, const char* k) {
    auto it = img.attributes.find(k);
    return it == img.attributes.end() ? std::string() : it->second;
  };
  if (as_json) {
    json j;
    for (const Image* img : {&A, &B}) {
      json f;
      f["path"] = img->path;
      f["width"] = img->width;
      f["height"] = img->height;
      f["channels"] = img->channels.size();
      for (const char* k : {"stokes:version", "stokes:samplesPerPixel", "stokes:seed", "stokes:scene"})
        if (!attr(*img, k).empty()) f[k] = attr(*img, k);
      j[img == &A ? "a" : "b"] = f;
    }
    j["sigma"] = sigma;
    j["compared"] = n;
    j["flagged"] = flagged;
    j["identical"] = identical;
    j["expected_flags_by_chance"] = p_one * n;
    j["bonferroni_z_5pc"] = bonferroni_z;
    j["only_in_a"] = only_a;
    j["only_in_b"] = only_b;
    if (worst) j["worst"] = {{"channel", worst->name}, {"z", std::isfinite(worst->z) ? json(worst->z) : json("inf")}};
    json rows = json::array();
    for (const ChannelResult& r : results) {
      json row = {{"channel", r.name}, {"mean_a", r.mean_a}, {"mean_b", r.mean_b}, {"diff", r.diff},
                  {"se", r.se},        {"flagged", r.flagged}, {"identical", r.identical},
                  {"pixels", r.pixels}};
      row["z"] = std::isfinite(r.z) ? json(r.z) : json(r.z > 0 ? "inf" : "-inf");
      if (r.nonfinite_a || r.nonfinite_b) row["nonfinite"] = {r.nonfinite_a, r.nonfinite_b};
      if (!r.why.empty()) row["why"] = r.why;
      rows.push_back(row);
    }
    j["channels"] = rows;
    std::printf("%s\n", j.dump(1).c_str());
  } else {
    std::printf("A: %s (%dx%d, %zu channels%s%s)\n", A.path.c_str(), A.width, A.height, A.channels.size(),
                attr(A, "stokes:version").empty() ? "" : ", ", attr(A, "stokes:version").c_str());
    std::printf("B: %s (%dx%d, %zu channels%s%s)\n", B.path.c_str(), B.width, B.height, B.channels.size(),
                attr(B, "stokes:version").empty() ? "" : ", ", attr(B, "stokes:version").c_str());
    std::printf("%-18s %13s %13s %13s %11s %8s\n", "channel", "mean A", "mean B", "mean A-B", "SE", "z");
    for (const ChannelResult& r : results)
      std::printf("%-18s %13.6g %13.6g %13.5g %11.4g %8.2f%s%s\n", r.name.c_str(), r.mean_a, r.mean_b, r.diff, r.se,
                  r.z, r.flagged ? "  FLAGGED: " : (r.identical ? "  identical" : ""), r.why.c_str());
    for (const std::string& c : only_a) std::printf("%-18s only in A  FLAGGED\n", c.c_str());
    for (const std::string& c : only_b) std::printf("%-18s only in B  FLAGGED\n", c.c_str());
    std::printf("%zu channels compared, %zu bit-identical, %zu flagged at %.3g SE (%.2f expected by chance); ", n,
                identical, flagged, sigma, p_one * n);
    if (identical == n)
      std::printf("the images are identical\n");
    else
      std::printf("worst %s at %.2f SE; Bonferroni 5 %% bound for %zu channels: %.2f SE\n",
                  worst ? worst->name.c_str() : "-", worst ? std::abs(worst->z) : 0.0, n, bonferroni_z);
  }
  return flagged ? 1 : 0;
}

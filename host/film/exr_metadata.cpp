#include "film/exr_metadata.h"

#include <ImfStringAttribute.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "common/error.h"

namespace stokes {

SampleRanges::SampleRanges(uint64_t first, uint64_t end) {
  if (end > first) ranges_.emplace_back(first, end);
}

std::string SampleRanges::spec() const {
  std::string s;
  for (const auto& [a, b] : ranges_) s += (s.empty() ? "" : ",") + std::to_string(a) + ":" + std::to_string(b);
  return s;
}

namespace {

bool parse_u64(const std::string& t, uint64_t* out) {
  if (t.empty() || t.size() > 19 || t.find_first_not_of("0123456789") != std::string::npos) return false;
  *out = std::strtoull(t.c_str(), nullptr, 10);
  return true;
}

}  // namespace

SampleRanges SampleRanges::parse(const std::string& text, const std::string& what) {
  SampleRanges r;
  if (text.empty()) return r;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t comma = text.find(',', pos);
    if (comma == std::string::npos) comma = text.size();
    const std::string item = text.substr(pos, comma - pos);
    const size_t colon = item.find(':');
    uint64_t a = 0, b = 0;
    if (colon == std::string::npos || !parse_u64(item.substr(0, colon), &a) || !parse_u64(item.substr(colon + 1), &b) ||
        b <= a)
      throw InputError(what + ": '" + text + "' is not a list of sample ranges FIRST:END (FIRST < END)");
    if (!r.ranges_.empty() && a <= r.ranges_.back().second)
      throw InputError(what + ": the sample ranges '" + text + "' are not sorted and disjoint");
    r.ranges_.emplace_back(a, b);
    pos = comma + 1;
  }
  return r;
}

uint64_t SampleRanges::count() const {
  uint64_t n = 0;
  for (const auto& [a, b] : ranges_) n += b - a;
  return n;
}

std::string SampleRanges::overlap(const SampleRanges& o) const {
  for (const auto& [a, b] : ranges_)
    for (const auto& [c, d] : o.ranges_) {
      const uint64_t lo = std::max(a, c), hi = std::min(b, d);
      if (lo < hi) return std::to_string(lo) + ":" + std::to_string(hi);
    }
  return "";
}

void SampleRanges::add(const SampleRanges& o) {
  std::vector<std::pair<uint64_t, uint64_t>> all = ranges_;
  all.insert(all.end(), o.ranges_.begin(), o.ranges_.end());
  std::sort(all.begin(), all.end());
  ranges_.clear();
  for (const auto& r : all) {
    if (!ranges_.empty() && r.first <= ranges_.back().second)
      ranges_.back().second = std::max(ranges_.back().second, r.second);
    else
      ranges_.push_back(r);
  }
}

SampleRanges shard_samples(uint64_t spp, uint32_t index, uint32_t count) {
  if (count == 0 || index >= count) throw std::logic_error("shard_samples: index out of range");
  return SampleRanges(spp * index / count, spp * (index + uint64_t(1)) / count);
}

std::pair<uint32_t, uint32_t> parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  uint64_t i = 0, n = 0;
  if (slash == std::string::npos || !parse_u64(text.substr(0, slash), &i) || !parse_u64(text.substr(slash + 1), &n))
    throw UsageError("--shard wants I/N (shard I of N, 0 <= I < N), got '" + text + "'");
  if (n < 1 || n > 65536) throw UsageError("--shard " + text + ": N must lie in [1, 65536]");
  if (i >= n) throw UsageError("--shard " + text + ": I counts from 0 and must be below N");
  return {uint32_t(i), uint32_t(n)};
}

const std::vector<std::string>& merge_identity_keys() {
  static const std::vector<std::string> keys = {
      "stokes:scene",        "stokes:sceneHash",    "stokes:version", "stokes:seed",
      "stokes:wavelengths",  "stokes:maxDepth",     "stokes:polarization", "stokes:fluorescence",
      "stokes:camera",       "stokes:filters",      "stokes:pixelFilter", "stokes:clamp",
      kRgbAttribute};
  return keys;
}

std::string content_hash(const std::vector<std::filesystem::path>& files) {
  uint64_t h = 14695981039346656037ull;
  std::vector<char> buf(1 << 16);
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) throw InputError("cannot read " + f.string() + " to record its hash");
    while (in) {
      in.read(buf.data(), std::streamsize(buf.size()));
      const std::streamsize n = in.gcount();
      for (std::streamsize i = 0; i < n; ++i) {
        h ^= (unsigned char)buf[size_t(i)];
        h *= 1099511628211ull;
      }
    }
    if (in.bad()) throw InputError("cannot read " + f.string() + " to record its hash");
    // the boundary between files counts
    h ^= 0xff;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016" PRIx64, h);
  return hex;
}

void add_sample_metadata(Imf::Header& header, const FilmImage& image, const std::filesystem::path& path) {
  const auto it = image.metadata.find(kSampleRangesAttribute);
  if (it == image.metadata.end()) {
    header.insert(kSampleRangesAttribute, Imf::StringAttribute(SampleRanges(0, image.samples_per_pixel).spec()));
    return;
  }
  SampleRanges r;
  try {
    r = SampleRanges::parse(it->second, kSampleRangesAttribute);
  } catch (const InputError& e) {
    throw Error("cannot write " + path.string() + ": " + e.what(), kExitInputError);
  }
  if (r.count() != image.samples_per_pixel)
    throw Error("cannot write " + path.string() + ": " + kSampleRangesAttribute + " '" + it->second + "' holds " +
                    std::to_string(r.count()) + " samples but the image has " +
                    std::to_string(image.samples_per_pixel) + " per pixel",
                kExitInputError);
}

}  // namespace stokes

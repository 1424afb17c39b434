#pragma once
// What an EXR of stokes records about how it was made, so that images rendered apart
// (shards of one render, devices of one machine, nodes of a cluster) can be checked to
// belong together and merged exactly (stokes merge, docs/scaling.md):
//
//   stokes:sampleRanges  the sample indices the image holds, "FIRST:END[,FIRST:END...]"
//                        (half-open, sorted, disjoint): sample s of pixel p is the same
//                        random path wherever it is drawn, so images with disjoint ranges
//                        of one render are parts of it;
//   stokes:scene, stokes:sceneHash, stokes:version, stokes:seed, stokes:wavelengths,
//   stokes:maxDepth, stokes:polarization, stokes:fluorescence, stokes:camera,
//   stokes:filters, stokes:pixelFilter, stokes:clamp, stokes:rgb (and the writer's stokes:bands and the image's
//   size and channels): what must agree for a merge (merge_identity_keys);
//   stokes:shard "I/N", stokes:merged (what a merge combined), stokes:device.
#include <ImfHeader.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "film/film.h"

namespace stokes {

inline constexpr const char* kSampleRangesAttribute = "stokes:sampleRanges";
// What the R, G, B channels are when they are not linear sRGB of the image's XYZ (camera
// raw colour: "camera raw: ..."; the file then has no chromaticities); absent for sRGB.
inline constexpr const char* kRgbAttribute = "stokes:rgb";
// The gains of a camera raw preview (its white balance), "G1 G2 G3" or "G".
inline constexpr const char* kPreviewWhiteBalanceAttribute = "stokes:previewWhiteBalance";
// A channel written only when some pixel dropped samples for a non-finite value
// (FilmCounters): the samples each pixel kept, what its means are over; stokes merge
// weights each pixel by it (without it, every pixel by stokes:samplesPerPixel).
inline constexpr const char* kPixelSamplesChannel = "stokes.samples";

// Sample indices as sorted, disjoint, non-adjacent half-open ranges [first, end).
class SampleRanges {
 public:
  SampleRanges() = default;
  SampleRanges(uint64_t first, uint64_t end);  // [first, end); empty when end <= first

  // "0:16", "0:4,8:12"; "" for no sample.
  std::string spec() const;
  // Parses spec(); throws InputError naming `what` (the file and attribute) when malformed,
  // unsorted or overlapping.
  static SampleRanges parse(const std::string& text, const std::string& what);

  uint64_t count() const;
  bool empty() const { return ranges_.empty(); }
  // The first range both hold ("" when none), e.g. "4:8".
  std::string overlap(const SampleRanges& other) const;
  // The union (adjacent ranges joined).
  void add(const SampleRanges& other);
  const std::vector<std::pair<uint64_t, uint64_t>>& ranges() const { return ranges_; }

 private:
  std::vector<std::pair<uint64_t, uint64_t>> ranges_;
};

// The I-th (0-based) of N equal disjoint parts of samples [0, spp): [I*spp/N, (I+1)*spp/N).
SampleRanges shard_samples(uint64_t spp, uint32_t index, uint32_t count);

// Parses --shard "I/N" (0 <= I < N <= 65536); throws UsageError naming --shard.
std::pair<uint32_t, uint32_t> parse_shard(const std::string& text);

// The attributes (besides the image's size, bands and channels) that must be equal in
// images that are merged, in the order they are compared.
const std::vector<std::string>& merge_identity_keys();

// A 64-bit FNV-1a hash of the files' contents, in order, as 16 hex digits: the scene file
// and the files it names (Scene::input_files), so shards of edited scenes are told apart.
// Throws InputError naming a file that cannot be read.
std::string content_hash(const std::vector<std::filesystem::path>& files);

// The writer's hook (write_exr): checks the image's stokes:sampleRanges against its sample
// count, or records [0, samples_per_pixel) when the image's metadata has none. Throws
// Error naming `path` when they disagree.
void add_sample_metadata(Imf::Header& header, const FilmImage& image, const std::filesystem::path& path);

}  // namespace stokes

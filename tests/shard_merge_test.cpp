// stokes render --shard I/N and stokes merge (docs/scaling.md): the shards of a render
// merged equal the unsharded render within float rounding, in any order; images that do
// not belong together are refused naming the differing setting; an interrupted shard
// counts with the samples it has.
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "film/band_estimator.h"
#include "film/exr_metadata.h"
#include "film/exr_reader.h"
#include "film/film.h"
#include "film/film_merge.h"
#include "spectra/colour.h"
#include "support/run_command.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / (name + "-" + std::to_string(getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path operator/(const std::string& f) const { return path / f; }
};

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

test::CommandResult stokes(const std::string& args) { return test::run_command(quote(test::stokes_cli()) + " " + args); }

const fs::path kLit = fs::path(STOKES_TEST_DATA_DIR) / "cli" / "lit.gltf";
const fs::path kPolarizer = fs::path(STOKES_SOURCE_DIR) / "docs" / "examples" / "polarizer.gltf";
// the configuration of cli_test's --polvis render (its kernels are in the cache)
const std::string kStokesArgs = " --res 24x16 --stokes --filter polarizer:90 --filter nd:0.5 --quiet";

void expect_same_image(const fs::path& a, const fs::path& b) {
  const ExrImage x = read_exr(a), y = read_exr(b);
  const ImageDifference d = compare_images(x, y);
  ASSERT_TRUE(d.same_layout) << d.layout;
  EXPECT_LE(d.worst, kFloatRounding) << a << " and " << b << " differ beyond float rounding: " << d.where;
}

std::string attribute(const fs::path& exr, const std::string& key) {
  const ExrImage x = read_exr(exr);
  const auto it = x.image.metadata.find(key);
  return it == x.image.metadata.end() ? "(absent)" : it->second;
}

TEST(ShardMerge, ShardsMergedInAnyOrderEqualTheUnshardedRender) {
  TempDir dir("stokes-shards");
  auto r = stokes("render " + quote(kPolarizer) + " -o " + quote(dir / "full.exr") + " --spp 7" + kStokesArgs);
  ASSERT_EQ(r.status, 0) << r.output;
  for (int i = 0; i < 3; ++i) {
    const std::string name = "s" + std::to_string(i) + ".exr";
    r = stokes("render " + quote(kPolarizer) + " -o " + quote(dir / name) + " --spp 7 --shard " + std::to_string(i) +
               "/3" + kStokesArgs);
    ASSERT_EQ(r.status, 0) << r.output;
  }
  // 7 samples in 3 shards: [0,2), [2,4), [4,7)
  EXPECT_EQ(attribute(dir / "s0.exr", "stokes:sampleRanges"), "0:2");
  EXPECT_EQ(attribute(dir / "s2.exr", "stokes:sampleRanges"), "4:7");
  EXPECT_EQ(attribute(dir / "s2.exr", "stokes:shard"), "2/3");
  EXPECT_EQ(read_exr(dir / "s2.exr").image.samples_per_pixel, 3u);
  r = stokes("merge " + quote(dir / "s2.exr") + " " + quote(dir / "s0.exr") + " " + quote(dir / "s1.exr") + " -o " +
             quote(dir / "merged.exr"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "merged.png"));
  expect_same_image(dir / "merged.exr", dir / "full.exr");
  const ExrImage m = read_exr(dir / "merged.exr");
  EXPECT_EQ(m.image.samples_per_pixel, 7u);
  EXPECT_EQ(m.image.samples_requested, 7u);
  EXPECT_TRUE(m.image.complete());
  EXPECT_EQ(m.image.metadata.at("stokes:sampleRanges"), "0:7");
  EXPECT_EQ(m.image.metadata.at("stokes:merged"), "s2.exr [4:7], s0.exr [0:2], s1.exr [2:4]");
  EXPECT_EQ(m.image.metadata.count("stokes:shard"), 0u);
  EXPECT_EQ(m.layers.polarisation_handedness, "left");

  // progressive: a merge of two shards is merged with the third
  r = stokes("merge " + quote(dir / "s0.exr") + " " + quote(dir / "s2.exr") + " -o " + quote(dir / "part.exr"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(attribute(dir / "part.exr", "stokes:sampleRanges"), "0:2,4:7");
  // without the third, the image is another estimate: far outside float rounding
  const ImageDifference apart = compare_images(read_exr(dir / "part.exr"), read_exr(dir / "full.exr"));
  EXPECT_GT(apart.worst, 1000 * kFloatRounding) << "the comparison cannot tell 5 samples from 7";
  // the same from the command line
  r = stokes("compare " + quote(dir / "part.exr") + " " + quote(dir / "full.exr"));
  EXPECT_EQ(r.status, 1) << r.output;
  r = stokes("compare " + quote(dir / "merged.exr") + " " + quote(dir / "full.exr"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("largest difference"), std::string::npos) << r.output;
  r = stokes("merge " + quote(dir / "part.exr") + " " + quote(dir / "s1.exr") + " -o " + quote(dir / "again.exr"));
  ASSERT_EQ(r.status, 0) << r.output;
  expect_same_image(dir / "again.exr", dir / "full.exr");
}

// Renders lit.gltf (8x8, `spp`) with `extra` arguments to dir/name.
void render_lit(const TempDir& dir, const std::string& name, const std::string& extra, const fs::path& scene = kLit,
                long spp = 4) {
  const auto r = stokes("render " + quote(scene) + " -o " + quote(dir / name) + " --res 8x8 --spp " +
                        std::to_string(spp) + " --quiet " + extra);
  ASSERT_EQ(r.status, 0) << r.output;
}

void expect_refused(const TempDir& dir, const std::string& a, const std::string& b, const std::string& mention) {
  const auto r = stokes("merge " + quote(dir / a) + " " + quote(dir / b) + " -o " + quote(dir / "refused.exr"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(mention), std::string::npos) << "merging " << a << " and " << b << " should name '"
                                                       << mention << "': " << r.output;
  EXPECT_FALSE(fs::exists(dir / "refused.exr"));
}

TEST(ShardMerge, ImagesThatDoNotBelongTogetherAreRefusedNamingTheSetting) {
  TempDir dir("stokes-shard-mismatch");
  render_lit(dir, "a.exr", "--shard 0/2");
  render_lit(dir, "seed.exr", "--shard 1/2 --seed 5");
  render_lit(dir, "depth.exr", "--shard 1/2 --max-depth 3");
  render_lit(dir, "bands.exr", "--shard 1/2 --bands 400:700:20");
  render_lit(dir, "filter.exr", "--shard 1/2 --filter nd:0.5");
  // the same scene file name with other contents
  fs::create_directories(dir.path / "edited");
  {
    std::ifstream in(kLit);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text += "\n";
    std::ofstream(dir.path / "edited" / "lit.gltf") << text;
  }
  render_lit(dir, "edited.exr", "--shard 1/2", dir.path / "edited" / "lit.gltf");
  {
    const auto r = stokes("render " + quote(kLit) + " -o " + quote(dir / "res.exr") + " --res 8x6 --spp 4 --quiet --shard 1/2");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  expect_refused(dir, "a.exr", "seed.exr", "stokes:seed");
  expect_refused(dir, "a.exr", "depth.exr", "stokes:maxDepth");
  expect_refused(dir, "a.exr", "bands.exr", "stokes:bands");
  expect_refused(dir, "a.exr", "filter.exr", "stokes:filters");
  expect_refused(dir, "a.exr", "edited.exr", "stokes:sceneHash");
  expect_refused(dir, "a.exr", "res.exr", "resolution");
  // the same samples twice: a copy of a shard
  fs::copy_file(dir / "a.exr", dir / "copy.exr");
  expect_refused(dir, "a.exr", "copy.exr", "holds samples 0:2");
  // an image that is not one stokes wrote
  std::ofstream(dir / "text.exr") << "not an image";
  expect_refused(dir, "a.exr", "text.exr", "text.exr");
  // usage
  auto r = stokes("render --help");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("\n  --shard I/N "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stokes merge combines"), std::string::npos) << r.output;
  r = stokes("merge " + quote(dir / "a.exr"));
  EXPECT_EQ(r.status, 2) << r.output;
  r = stokes("render " + quote(kLit) + " -o " + quote(dir / "x.exr") + " --spp 2 --shard 2/2");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--shard 2/2"), std::string::npos) << r.output;
  r = stokes("render " + quote(kLit) + " -o " + quote(dir / "x.exr") + " --spp 2 --shard 0/3");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no sample"), std::string::npos) << r.output;
}

long samples_of(const fs::path& exr) { return (long)read_exr(exr).image.samples_per_pixel; }

TEST(ShardMerge, AnInterruptedShardMergesWithItsOwnSampleCount) {
  TempDir dir("stokes-shard-partial");
  // a render of samples [0, 10^6) stopped by Ctrl-C after k passes holds [0, k). A Ctrl-C
  // that comes before the render has started ends the process without output, by design;
  // on a loaded machine that can happen 1 s in, so the render is tried again with a longer
  // wait. k must stay small (a few thousand), or the float sums of the merge and of the
  // reference render of 2k samples drift apart by more than rounding: 32x32 pixels, one
  // sample per pixel in each run of the pool.
  const std::string res = " --res 32x32 ";
  const std::string render = quote(test::stokes_cli()) + " render " + quote(kLit) + " -o " + quote(dir / "cut.exr") +
                             res + "--samples-per-run 1 --spp 1000000 --quiet";
  const std::string line = "for t in 1 2 4 8; do " + render + " & pid=$!; sleep $t; kill -INT $pid; wait $pid; s=$?; " +
                           "if [ -f " + quote(dir / "cut.exr") + " ]; then exit $s; fi; done; exit 99";
  const auto cut = test::run_command(line);
  ASSERT_EQ(cut.status, 130) << cut.output;
  const long k = samples_of(dir / "cut.exr");
  ASSERT_GE(k, 1);
  const ExrImage c = read_exr(dir / "cut.exr");
  EXPECT_FALSE(c.image.complete());
  EXPECT_EQ(c.image.metadata.at("stokes:sampleRanges"), "0:" + std::to_string(k));
  // [k, 2k): the second of two shards of 2k samples
  auto r = stokes("render " + quote(kLit) + " -o " + quote(dir / "rest.exr") + res + "--quiet --shard 1/2 --spp " +
                  std::to_string(2 * k));
  ASSERT_EQ(r.status, 0) << r.output;
  r = stokes("merge " + quote(dir / "rest.exr") + " " + quote(dir / "cut.exr") + " -o " + quote(dir / "m.exr"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("incomplete"), std::string::npos) << r.output;
  const ExrImage m = read_exr(dir / "m.exr");
  EXPECT_EQ((long)m.image.samples_per_pixel, 2 * k);
  EXPECT_EQ((long)m.image.samples_requested, 1000000 + k);
  EXPECT_FALSE(m.image.complete());
  EXPECT_NE(m.image.metadata.at("stokes:merged").find("cut.exr [0:" + std::to_string(k) + "] (incomplete)"),
            std::string::npos)
      << m.image.metadata.at("stokes:merged");
  // = the render of samples [0, 2k)
  r = stokes("render " + quote(kLit) + " -o " + quote(dir / "ref.exr") + res + "--quiet --spp " +
             std::to_string(2 * k));
  ASSERT_EQ(r.status, 0) << r.output;
  expect_same_image(dir / "m.exr", dir / "ref.exr");
}

// Every setting merge_identity_keys() lists refuses a merge when it differs, by name:
// images written directly (no render), the settings of the first image changed one by one.
TEST(ShardMerge, EveryRecordedSettingThatDiffersIsNamed) {
  TempDir dir("stokes-shard-keys");
  auto write = [&](const std::string& name, const std::string& key, const std::string& value, uint64_t first) {
    FilmImage img;
    img.width = 2;
    img.height = 2;
    img.bands = BandLayout::parse("400:700:100");
    img.s0.assign(4 * 3, 1.0f);
    img.xyz.assign(4 * 3, 1.0f);
    img.samples_per_pixel = img.samples_requested = 2;
    for (const std::string& k : merge_identity_keys()) img.metadata[k] = "value of " + k;
    if (!key.empty()) img.metadata[key] = value;
    img.metadata[kSampleRangesAttribute] = SampleRanges(first, first + 2).spec();
    write_exr(dir / name, img);
  };
  write("base.exr", "", "", 0);
  write("same.exr", "", "", 2);
  auto r = stokes("merge " + quote(dir / "base.exr") + " " + quote(dir / "same.exr") + " -o " + quote(dir / "m.exr"));
  EXPECT_EQ(r.status, 0) << r.output;
  ASSERT_GE(merge_identity_keys().size(), 10u);
  for (const std::string& key : merge_identity_keys()) {
    write("other.exr", key, "another value", 2);
    r = stokes("merge " + quote(dir / "base.exr") + " " + quote(dir / "other.exr") + " -o " + quote(dir / "m.exr"));
    EXPECT_EQ(r.status, 1) << key << ": " << r.output;
    EXPECT_NE(r.output.find(key + " differs"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("'another value'"), std::string::npos) << r.output;
  }
  for (const char* key : {"stokes:wavelengths", "stokes:polarization", "stokes:fluorescence", "stokes:seed",
                          "stokes:sceneHash", "stokes:version", "stokes:camera", "stokes:filters", "stokes:clamp"})
    EXPECT_NE(std::find(merge_identity_keys().begin(), merge_identity_keys().end(), key), merge_identity_keys().end())
        << key << " is not compared";
}

// A shard whose pixels dropped samples (a NaN or infinite value: FilmCounters) records
// how many each pixel kept (channel stokes.samples), and the merge weights each pixel by
// those: the mean over the samples the pixels kept, as the unsharded film divides by them.
TEST(ShardMerge, PixelsThatDroppedSamplesAreWeightedByTheSamplesTheyKept) {
  TempDir dir("stokes-shard-dropped");
  auto shard = [&](const std::string& name, float value, uint64_t first, float pixel0_kept, uint64_t dropped) {
    FilmImage img;
    img.width = 2;
    img.height = 1;
    img.bands = BandLayout::parse("400:700:100");
    img.s0.assign(2 * 3, value);
    img.xyz.assign(2 * 3, value);
    img.samples_per_pixel = img.samples_requested = 2;
    img.counters.nonfinite_samples = dropped;
    img.metadata[kSampleRangesAttribute] = SampleRanges(first, first + 2).spec();
    ExrLayers layers;
    if (dropped) layers.channels.emplace_back(kPixelSamplesChannel, std::vector<float>{pixel0_kept, 2.0f});
    write_exr(dir / name, img, layers);
  };
  shard("a.exr", 4.0f, 0, 1.0f, 1);  // pixel 0 kept 1 of its 2 samples
  shard("b.exr", 1.0f, 2, 2.0f, 0);
  const auto r = stokes("merge " + quote(dir / "a.exr") + " " + quote(dir / "b.exr") + " -o " + quote(dir / "m.exr"));
  ASSERT_EQ(r.status, 0) << r.output;
  const ExrImage m = read_exr(dir / "m.exr");
  // pixel 0: (1·4 + 2·1) / 3 = 2; pixel 1: (2·4 + 2·1) / 4 = 2.5
  EXPECT_FLOAT_EQ(m.image.s0[0], 2.0f);
  EXPECT_FLOAT_EQ(m.image.s0[3], 2.5f);
  EXPECT_EQ(m.image.samples_per_pixel, 4u);
  EXPECT_EQ(m.image.counters.nonfinite_samples, 1u);
  // the merged image says what its pixels kept, for the next merge
  ASSERT_EQ(m.layers.channels.size(), 1u);
  EXPECT_EQ(m.layers.channels[0].first, kPixelSamplesChannel);
  EXPECT_EQ(m.layers.channels[0].second, (std::vector<float>{3.0f, 4.0f}));
}

// --aov's first hits (film/band_estimator.h) are counted where a camera ray first hits
// (kernels/aov.h), before the sample's radiance is known: a sample dropped later for a
// non-finite value still counts. stokes.firstHits is the fraction of the samples drawn
// (stokes:samplesPerPixel) whose camera ray hit, and N, Z the means over those hits, so a
// merge weights stokes.firstHits by the samples drawn and N, Z by the hits (samples drawn
// × firstHits), not by the samples the pixel kept (stokes.samples). Written directly:
// pixel 0 of a.exr drew 2 samples, 1 hit (N.X 1) and one sample (another) was dropped;
// b.exr's drew 2, both hit (N.X 0), none dropped; pixel 1 of a.exr dropped both samples
// (both hit, N.X 0.5), b.exr's drew 2 that missed.
TEST(ShardMerge, FirstHitsMergeOverTheSamplesDrawnNotTheSamplesKept) {
  TempDir dir("stokes-shard-first-hits");
  auto shard = [&](const std::string& name, uint64_t first, std::vector<float> kept, std::vector<float> hits,
                   std::vector<float> nx, uint64_t dropped) {
    FilmImage img;
    img.width = 2;
    img.height = 1;
    img.bands = BandLayout::parse("400:700:100");
    img.s0.assign(2 * 3, 1.0f);
    img.xyz.assign(2 * 3, 1.0f);
    img.samples_per_pixel = img.samples_requested = 2;
    img.counters.nonfinite_samples = dropped;
    img.metadata[kSampleRangesAttribute] = SampleRanges(first, first + 2).spec();
    ExrLayers layers;
    layers.channels.emplace_back("N.X", nx);
    layers.channels.emplace_back(kAovHitsChannel, hits);
    if (dropped) layers.channels.emplace_back(kPixelSamplesChannel, kept);
    write_exr(dir / name, img, layers);
  };
  shard("a.exr", 0, {1.0f, 0.0f}, {0.5f, 1.0f}, {1.0f, 0.5f}, 3);
  shard("b.exr", 2, {2.0f, 2.0f}, {1.0f, 0.0f}, {0.0f, 0.0f}, 0);
  const auto r = stokes("merge " + quote(dir / "a.exr") + " " + quote(dir / "b.exr") + " -o " + quote(dir / "m.exr"));
  ASSERT_EQ(r.status, 0) << r.output;
  const ExrImage m = read_exr(dir / "m.exr");
  std::map<std::string, std::vector<float>> c;
  for (const auto& [name, v] : m.layers.channels) c[name] = v;
  ASSERT_EQ(c.count(kAovHitsChannel) + c.count("N.X"), 2u);
  // pixel 0: 3 of the 4 samples drawn hit, N.X (1 + 0 + 0) / 3; pixel 1: 2 of 4, N.X 0.5
  EXPECT_FLOAT_EQ(c[kAovHitsChannel][0], 0.75f);
  EXPECT_FLOAT_EQ(c["N.X"][0], 1.0f / 3.0f);
  EXPECT_FLOAT_EQ(c[kAovHitsChannel][1], 0.5f);
  EXPECT_FLOAT_EQ(c["N.X"][1], 0.5f);
  // the radiance stays the mean over the samples kept
  EXPECT_EQ(c[kPixelSamplesChannel], (std::vector<float>{3.0f, 2.0f}));
}

// The bands are a ratio estimate (film/band_estimator.h): a merge combines each image's
// unbiased estimate s0 × coverage and its coverage (channels stokes.coverage.<λ>nm) and
// resolves the ratio from the totals. Written directly: pixel 0's band 0 is 2 at coverage
// 0.5 in one image and 4 at coverage 1.5 in the other, 2 samples each: the ratio of all
// four samples is (2·0.5 + 4·1.5) / (0.5 + 1.5) = 3.5, not the mean 3 of the two ratios;
// pixel 1's band 0 was not sampled in the first image (coverage 0, its value 9 borrowed
// from elsewhere): the second image's value alone.
TEST(ShardMerge, RatioBandsMergeByTheirCoverage) {
  TempDir dir("stokes-shard-ratio");
  auto part = [&](const std::string& name, std::vector<float> s0, std::vector<float> coverage, uint64_t first) {
    FilmImage img;
    img.width = 2;
    img.height = 1;
    img.bands = BandLayout::parse("400:700:100");
    img.s0 = std::move(s0);
    img.band_coverage = std::move(coverage);
    img.xyz.assign(2 * 3, 1.0f);
    img.samples_per_pixel = img.samples_requested = 2;
    img.metadata[kSampleRangesAttribute] = SampleRanges(first, first + 2).spec();
    write_exr(dir / name, img);
  };
  part("a.exr", {2, 1, 1, 9, 1, 1}, {0.5f, 1, 1, 0, 1, 1}, 0);
  part("b.exr", {4, 1, 1, 5, 1, 1}, {1.5f, 1, 1, 1, 1, 1}, 2);
  ASSERT_EQ(read_exr(dir / "a.exr").image.band_coverage, (std::vector<float>{0.5f, 1, 1, 0, 1, 1}));
  const auto r = stokes("merge " + quote(dir / "a.exr") + " " + quote(dir / "b.exr") + " -o " + quote(dir / "m.exr"));
  ASSERT_EQ(r.status, 0) << r.output;
  const ExrImage m = read_exr(dir / "m.exr");
  EXPECT_FLOAT_EQ(m.image.s0[0], 3.5f);
  EXPECT_FLOAT_EQ(m.image.s0[3], 5.0f);
  EXPECT_FLOAT_EQ(m.image.s0[1], 1.0f);
  // the merged coverage: the mean over the samples, for the next merge
  EXPECT_FLOAT_EQ(m.image.band_coverage[0], 1.0f);
  EXPECT_FLOAT_EQ(m.image.band_coverage[3], 0.5f);
  // an image without coverage (written before the ratio estimator) does not merge with one
  FilmImage old = read_exr(dir / "b.exr").image;
  old.band_coverage.clear();
  old.metadata[kSampleRangesAttribute] = SampleRanges(4, 6).spec();
  write_exr(dir / "old.exr", old);
  const auto refused = stokes("merge " + quote(dir / "a.exr") + " " + quote(dir / "old.exr") + " -o " +
                              quote(dir / "refused.exr"));
  EXPECT_EQ(refused.status, 1) << refused.output;
  EXPECT_NE(refused.output.find("coverage"), std::string::npos) << refused.output;
}

// Shards of one sample each, 80 bands of 5 nm and 8 wavelengths a path: most bands of a
// shard's pixel got no lane and were borrowed from neighbours or interpolated, and the
// unsharded render borrows for fewer; the merge resolves the ratio from the shards' sums,
// as the unsharded film does, so they are the same image (S0..S3 and the coverage).
TEST(ShardMerge, ShardsWithBorrowedBandsMergeIntoTheUnshardedRender) {
  TempDir dir("stokes-shard-borrowed");
  const std::string args = " --spp 3 --bands 380:780:5" + kStokesArgs;
  auto r = stokes("render " + quote(kPolarizer) + " -o " + quote(dir / "full.exr") + args);
  ASSERT_EQ(r.status, 0) << r.output;
  std::string merge = "merge";
  for (int i = 0; i < 3; ++i) {
    const std::string name = "s" + std::to_string(i) + ".exr";
    r = stokes("render " + quote(kPolarizer) + " -o " + quote(dir / name) + args + " --shard " + std::to_string(i) +
               "/3");
    ASSERT_EQ(r.status, 0) << r.output;
    merge += " " + quote(dir / name);
  }
  const ExrImage s0 = read_exr(dir / "s0.exr"), full = read_exr(dir / "full.exr");
  size_t borrowed = 0, lit = 0;
  for (size_t i = 0; i < s0.image.band_coverage.size(); ++i) {
    if (!(full.image.s0[i] > 0.0f)) continue;
    ++lit;
    borrowed += s0.image.band_coverage[i] == 0.0f && s0.image.s0[i] > 0.0f;
  }
  ASSERT_GT(lit, 0u);
  EXPECT_GT(borrowed, lit / 2) << "a shard of 1 sample borrows most of its lit bands";
  r = stokes(merge + " -o " + quote(dir / "merged.exr"));
  ASSERT_EQ(r.status, 0) << r.output;
  expect_same_image(dir / "merged.exr", dir / "full.exr");
  const ExrImage m = read_exr(dir / "merged.exr");
  ASSERT_EQ(m.image.band_coverage.size(), full.image.band_coverage.size());
  for (size_t i = 0; i < m.image.band_coverage.size(); ++i)
    ASSERT_NEAR(m.image.band_coverage[i], full.image.band_coverage[i], 1e-5) << "coverage value " << i;
}

// Camera raw colour (a STOKES_camera "response": film/camera_response.h): the R, G, B of
// the shards are the camera's raw channels (stokes:rgb says so, no chromaticities), not
// linear sRGB. The merge keeps them so: the merged file is camera raw like the unsharded
// render (its R, G, B equal within float rounding, no chromaticities, the same stokes:rgb)
// and its preview is the camera raw preview under the response's white balance, as the
// render's is. A shard whose R, G, B mean something else is refused, naming both files.
bool has_chromaticities(const fs::path& exr) {
  Imf::InputFile file(exr.c_str());
  return file.header().find("chromaticities") != file.header().end();
}

std::vector<unsigned char> png_pixels(const fs::path& png, int* w, int* h) {
  int n = 0;
  unsigned char* px = stbi_load(png.c_str(), w, h, &n, 3);
  if (!px) return {};
  std::vector<unsigned char> v(px, px + size_t(*w) * size_t(*h) * 3);
  stbi_image_free(px);
  return v;
}

TEST(ShardMerge, CameraRawShardsMergeAsCameraRaw) {
  TempDir dir("stokes-shard-raw");
  // box_response.gltf (R 500-600, G 400-500, B 600-700 nm over a unit emitter: about 100
  // each) with a white balance, so that its preview differs from an sRGB one
  std::string text;
  {
    std::ifstream in(fs::path(STOKES_TEST_DATA_DIR) / "polcam" / "box_response.gltf");
    text.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  const std::string key = "\"response\": {";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  text.insert(at + key.size(), "\"white_balance\": [1.5, 1, 0.5], ");
  const fs::path scene = dir / "raw.gltf";
  std::ofstream(scene) << text;
  const std::string args = " --res 8x8 --spp 4 --exposure -8 --quiet";
  auto r = stokes("render " + quote(scene) + " -o " + quote(dir / "full.exr") + args);
  ASSERT_EQ(r.status, 0) << r.output;
  for (int i = 0; i < 2; ++i) {
    r = stokes("render " + quote(scene) + " -o " + quote(dir / ("s" + std::to_string(i) + ".exr")) + args +
               " --shard " + std::to_string(i) + "/2");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  ASSERT_FALSE(has_chromaticities(dir / "full.exr"));
  r = stokes("merge " + quote(dir / "s1.exr") + " " + quote(dir / "s0.exr") + " -o " + quote(dir / "m.exr") +
             " --exposure -8 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  expect_same_image(dir / "m.exr", dir / "full.exr");
  EXPECT_FALSE(has_chromaticities(dir / "m.exr")) << "the merged R, G, B are camera raw, not sRGB";
  const ExrImage full = read_exr(dir / "full.exr"), m = read_exr(dir / "m.exr");
  EXPECT_EQ(m.image.metadata.at("stokes:rgb"), full.image.metadata.at("stokes:rgb"));
  EXPECT_EQ(m.image.metadata.at("stokes:rgb").substr(0, 11), "camera raw:");
  EXPECT_EQ(m.image.metadata.at("stokes:previewWhiteBalance"), full.image.metadata.at("stokes:previewWhiteBalance"));
  // the previews: white balanced alike (float rounding apart: one level at most)
  int w = 0, h = 0, w2 = 0, h2 = 0;
  const std::vector<unsigned char> a = png_pixels(dir / "full.png", &w, &h), b = png_pixels(dir / "m.png", &w2, &h2);
  ASSERT_EQ(a.size(), 8u * 8u * 3u);
  ASSERT_EQ(b.size(), a.size());
  int worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(int(a[i]) - int(b[i])));
  EXPECT_LE(worst, 1) << "the merged preview is not the camera raw preview of the render";
  EXPECT_GT(int(a[0]) - int(a[2]), 40) << "the white balance (R 1.5, B 0.5) shows in the preview";

  // a shard whose R, G, B are linear sRGB (no stokes:rgb, XYZ from them) does not merge with
  // a camera raw one: named with both files
  ExrImage srgb = read_exr(dir / "s1.exr");
  srgb.image.metadata.erase("stokes:rgb");
  srgb.image.metadata.erase("stokes:previewWhiteBalance");
  srgb.layers.rgb.clear();
  for (size_t p = 0; p < srgb.image.pixel_count(); ++p) {
    const Vec3d x = linear_srgb_to_xyz({srgb.rgb[3 * p], srgb.rgb[3 * p + 1], srgb.rgb[3 * p + 2]});
    for (size_t c = 0; c < 3; ++c) srgb.image.xyz[3 * p + c] = float(x[c]);
  }
  write_exr(dir / "srgb.exr", srgb.image, srgb.layers);
  ASSERT_TRUE(has_chromaticities(dir / "srgb.exr"));
  r = stokes("merge " + quote(dir / "s0.exr") + " " + quote(dir / "srgb.exr") + " -o " + quote(dir / "bad.exr"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("stokes:rgb"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("s0.exr"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("srgb.exr"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad.exr"));
}

}  // namespace
}  // namespace stokes

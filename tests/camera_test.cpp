// Cameras, through real renders (PoCL): glTF perspective cameras with their aspectRatio
// (the image without --res takes it; a --res of another aspect keeps yfov and warns),
// orthographic cameras (xmag, ymag), the STOKES_camera thin lens (aperture_radius,
// focus_distance) against the circle of confusion it predicts, the camera filters' Stokes
// frame behind an orthographic thin lens, the framing camera of a scene without one, and
// what `stokes info` says of the camera.
//
// Markers are small emissive squares ⊥ the viewing direction at known camera-space
// positions (x right, y up, depth along the view); each lands where the camera's
// projection puts it: perspective px = (x / (depth tan(yfov/2) a) + 1) W / 2, py =
// (1 − y / (depth tan(yfov/2))) H / 2, with a = W / H the image's aspect; orthographic
// the same with depth tan(yfov/2) replaced by ymag. Renders are at depth 0 (emitters seen
// directly), a few samples per pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include "common/error.h"
#include "film/exr_reader.h"
#include "render/renderer.h"
#include "scene/camera_image.h"
#include "scene/gltf_loader.h"
#include "support/camera_support.h"
#include "support/device_fixture.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::LuminanceImage;

constexpr double kPi = 3.14159265358979323846;

// One directory for the test's files, removed when the process ends.
struct TempDirectory {
  fs::path path = fs::temp_directory_path() / ("stokes_camera_test_" + std::to_string(::getpid()));
  TempDirectory() { fs::create_directories(path); }
  ~TempDirectory() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
fs::path temp_dir() {
  static TempDirectory d;
  return d.path;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// The camera's node: at `eye`, turned by `yaw` about +Y (so it looks along
// (−sin yaw, 0, −cos yaw)).
struct CameraPose {
  glm::dvec3 eye{1.0, 2.0, 5.0};
  double yaw = 20.0 * kPi / 180.0;
  glm::dvec3 right() const { return {std::cos(yaw), 0.0, -std::sin(yaw)}; }
  glm::dvec3 up() const { return {0.0, 1.0, 0.0}; }
  glm::dvec3 forward() const { return {-std::sin(yaw), 0.0, -std::cos(yaw)}; }
  glm::dvec3 world(double x, double y, double depth) const { return eye + x * right() + y * up() + depth * forward(); }
  json node(int camera) const {
    return {{"name", "camera node"},
            {"camera", camera},
            {"translation", {eye.x, eye.y, eye.z}},
            {"rotation", {0.0, std::sin(0.5 * yaw), 0.0, std::cos(0.5 * yaw)}}};
  }
};

struct Marker {
  double x, y, depth;  // camera space
};

// Emissive squares of half-size `half` (m) ⊥ the view at each marker, the camera added.
json marker_scene(const CameraPose& pose, const std::vector<Marker>& markers, double half, const json& camera) {
  std::vector<test::TestQuad> quads;
  for (const Marker& m : markers) {
    const glm::dvec3 c = pose.world(m.x, m.y, m.depth), r = half * pose.right(), u = half * pose.up();
    quads.push_back({{glm::vec3(c - r - u), glm::vec3(c + r - u), glm::vec3(c + r + u), glm::vec3(c - r + u)}, 0});
  }
  json doc = test::quads_gltf(quads, json::array({test::emitter_material("marker")}));
  doc["cameras"] = json::array({camera});
  doc["nodes"].push_back(pose.node(0));
  doc["scenes"][0]["nodes"] = {0, 1};
  return doc;
}

// Where each marker must land, in pixels from the image's top-left corner: `half_height`
// is tan(yfov/2) (perspective: at unit depth) or ymag (orthographic).
glm::dvec2 expected_pixel(const Marker& m, bool ortho, double half_height, int w, int h) {
  const double a = double(w) / h, scale = ortho ? half_height : m.depth * half_height;
  return {(m.x / (scale * a) + 1.0) * 0.5 * w, (1.0 - m.y / scale) * 0.5 * h};
}

// Each marker's centroid within a quarter pixel of where it must land, and (almost) all
// the light in the windows around them.
void expect_markers(const LuminanceImage& img, const std::vector<Marker>& markers, bool ortho, double half_height,
                    const std::string& what) {
  ASSERT_GT(img.width, 0) << what;
  double inside = 0, total = 0;
  for (double v : img.y) total += v;
  constexpr int kWindow = 24;
  for (const Marker& m : markers) {
    const glm::dvec2 want = expected_pixel(m, ortho, half_height, img.width, img.height);
    double sum = 0;
    const glm::dvec2 got = test::centroid(img, int(want.x) - kWindow, int(want.y) - kWindow, int(want.x) + kWindow,
                                          int(want.y) + kWindow, &sum);
    inside += sum;
    EXPECT_GT(sum, 0.0) << what << ": nothing near (" << want.x << ", " << want.y << ")";
    EXPECT_NEAR(got.x, want.x, 0.25) << what << ": marker at (" << m.x << ", " << m.y << ", " << m.depth << ")";
    EXPECT_NEAR(got.y, want.y, 0.25) << what << ": marker at (" << m.x << ", " << m.y << ", " << m.depth << ")";
  }
  EXPECT_GT(total, 0.0) << what;
  EXPECT_NEAR(inside, total, 1e-6 * total) << what << ": light outside the markers' windows";
}

json perspective_camera(double yfov, double aspect) {
  json p = {{"yfov", yfov}, {"znear", 0.01}};
  if (aspect > 0) p["aspectRatio"] = aspect;
  return {{"name", "eye"}, {"type", "perspective"}, {"perspective", p}};
}

constexpr double kYfov = 0.8;
const std::vector<Marker> kWideMarkers = {{0, 0, 4}, {2.4, 0.9, 5}, {-4.0, -1.2, 6}};   // ndc up to ±0.79 at 2:1
const std::vector<Marker> kSquareMarkers = {{0, 0, 4}, {1.2, 0.9, 5}, {-2.0, -1.2, 6}};  // the same at 1:1

TEST(CameraAspect, TwoToOnePerspectiveRendersAtItsAspectWithoutRes) {
  const fs::path dir = temp_dir();
  const fs::path scene = test::write_json(dir / "wide.gltf",
                                          marker_scene(CameraPose{}, kWideMarkers, 0.08, perspective_camera(kYfov, 2.0)));
  std::string log;
  const LuminanceImage img = test::render_cli(scene, dir / "wide.exr", "--spp 8 --max-depth 0", &log);
  ASSERT_EQ(img.width, 512) << log;
  ASSERT_EQ(img.height, 256) << log;
  EXPECT_FALSE(contains(log, "aspect ratio")) << log;
  expect_markers(img, kWideMarkers, false, std::tan(0.5 * kYfov), "2:1 at the default resolution");
}

TEST(CameraAspect, SquarePerspectiveRendersSquare) {
  const fs::path dir = temp_dir();
  const fs::path scene = test::write_json(
      dir / "square.gltf", marker_scene(CameraPose{}, kSquareMarkers, 0.08, perspective_camera(kYfov, 1.0)));
  std::string log;
  const LuminanceImage img = test::render_cli(scene, dir / "square.exr", "--spp 8 --max-depth 0 --res 256x256", &log);
  ASSERT_EQ(img.width, 256) << log;
  EXPECT_FALSE(contains(log, "aspect ratio")) << log;
  expect_markers(img, kSquareMarkers, false, std::tan(0.5 * kYfov), "1:1 at 256x256");
}

// Without --res a polarisation sensor gets whole superpixels: a 3:2 camera renders at
// 512x340 (not 512x341, which a mosaic of 2x2 cells cannot tile), with no aspect warning.
TEST(CameraAspect, SensorMosaicGetsWholeSuperpixelsWithoutRes) {
  const fs::path dir = temp_dir();
  const fs::path scene = test::write_json(
      dir / "three_two.gltf", marker_scene(CameraPose{}, kSquareMarkers, 0.08, perspective_camera(kYfov, 1.5)));
  const test::CommandResult r = test::run_command(test::stokes_cli() + " render '" + scene.string() + "' -o '" +
                                                  (dir / "three_two.exr").string() +
                                                  "' --quiet --spp 1 --max-depth 0 --sensor polcam-mono");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "512x340")) << r.output;
  EXPECT_FALSE(contains(r.output, "aspect ratio")) << r.output;
}

// A --res of another aspect: yfov is kept, the horizontal field follows the image (the 2:1
// camera at 1:1 sees what a 1:1 camera of its yfov sees), with a warning that says so.
TEST(CameraAspect, OtherAspectKeepsYfovAndWarns) {
  const fs::path dir = temp_dir();
  const fs::path scene = test::write_json(
      dir / "mismatch.gltf", marker_scene(CameraPose{}, kSquareMarkers, 0.08, perspective_camera(kYfov, 2.0)));
  std::string log;
  const LuminanceImage img = test::render_cli(scene, dir / "mismatch.exr", "--spp 8 --max-depth 0 --res 256x256", &log);
  ASSERT_EQ(img.width, 256) << log;
  for (const char* part : {"warning", "mismatch.gltf", "camera 'eye'", "aspect ratio 2 (aspectRatio)", "256x256",
                           "yfov 45.8 deg", "--res 256x128"})
    EXPECT_TRUE(contains(log, part)) << "no '" << part << "' in\n" << log;
  expect_markers(img, kSquareMarkers, false, std::tan(0.5 * kYfov), "2:1 camera at 256x256");
}

TEST(CameraOrthographic, XmagYmagPlaceTheMarkers) {
  const fs::path dir = temp_dir();
  const std::vector<Marker> markers = {{0, 0, 3}, {1.2, 0.5, 5}, {-1.6, -0.7, 2}};
  const json camera = {{"name", "ortho"},
                       {"type", "orthographic"},
                       {"orthographic", {{"xmag", 2.0}, {"ymag", 1.0}, {"znear", 0.0}, {"zfar", 100.0}}}};
  const fs::path scene = test::write_json(dir / "ortho.gltf", marker_scene(CameraPose{}, markers, 0.04, camera));
  std::string log;
  const LuminanceImage img = test::render_cli(scene, dir / "ortho.exr", "--spp 8 --max-depth 0", &log);
  ASSERT_EQ(img.width, 512) << log;  // xmag / ymag = 2: 512x256 without --res
  ASSERT_EQ(img.height, 256) << log;
  expect_markers(img, markers, true, 1.0, "orthographic 2:1");
  // the same size of marker at every depth: an orthographic projection
  double s_near = 0, s_far = 0;
  const glm::dvec2 p_near = expected_pixel(markers[2], true, 1.0, 512, 256),
                   p_far = expected_pixel(markers[1], true, 1.0, 512, 256);
  test::centroid(img, int(p_near.x) - 20, int(p_near.y) - 20, int(p_near.x) + 20, int(p_near.y) + 20, &s_near);
  test::centroid(img, int(p_far.x) - 20, int(p_far.y) - 20, int(p_far.x) + 20, int(p_far.y) + 20, &s_far);
  EXPECT_NEAR(s_near / s_far, 1.0, 0.02) << "marker areas " << s_near << " (depth 2), " << s_far << " (depth 5)";
}

// ---- the thin lens ------------------------------------------------------------------------
// A camera at the origin looking down −Z, tan(yfov/2) = 1/2 at 64x64 pixels (64 pixels per
// unit on the image plane at unit distance), aperture radius A = 0.2 m, focus distance
// F = 2 m, sees an emissive half-plane x < 0 at depth z. A point at depth z spreads over a
// disk of radius c = A |1/z − 1/F| · 64 pixels, so the edge's profile across the columns is
// the step convolved with that disk and with the pixel's box: pixel column centre u (pixels
// right of the edge) gets P[u + j + c ξ < 0], j uniform in [−½, ½], ξ the x of a uniform
// point of the unit disk.
constexpr int kLensSize = 64;
constexpr double kAperture = 0.2, kFocus = 2.0;

double disk_cdf(double s) {  // P[ξ < s]
  if (s <= -1) return 0;
  if (s >= 1) return 1;
  return 0.5 + (s * std::sqrt(1 - s * s) + std::asin(s)) / kPi;
}

double predicted_edge(double u, double c) {
  constexpr int n = 400;
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const double j = -0.5 + (k + 0.5) / n, t = -u - j;
    sum += c > 0 ? disk_cdf(t / c) : (t > 0 ? 1.0 : 0.0);
  }
  return sum / n;
}

// The 10 %-90 % width of a falling profile (values by column centre), linearly interpolated.
double edge_width(const std::vector<double>& profile) {
  auto crossing = [&](double level) {
    for (size_t i = 0; i + 1 < profile.size(); ++i)
      if (profile[i] >= level && profile[i + 1] < level)
        return i + (profile[i] - level) / (profile[i] - profile[i + 1]);
    return -1.0;
  };
  return crossing(0.1) - crossing(0.9);
}

json lens_camera(const json& stokes_camera) {
  return {{"name", "lens"},
          {"type", "perspective"},
          {"perspective", {{"yfov", 2.0 * std::atan(0.5)}, {"aspectRatio", 1.0}, {"znear", 0.01}}},
          {"extensions", {{"STOKES_camera", stokes_camera}}}};
}

// The half-plane x < 0 at depth z, seen by the lens camera at the origin.
json half_plane_scene(double z, const json& camera) {
  const float zz = float(-z);
  json doc = test::quads_gltf({{{{-40, -40, zz}, {0, -40, zz}, {0, 40, zz}, {-40, 40, zz}}, 0}},
                              json::array({test::emitter_material("half plane")}));
  doc["cameras"] = json::array({camera});
  doc["nodes"].push_back({{"name", "lens node"}, {"camera", 0}});
  doc["scenes"][0]["nodes"] = {0, 1};
  return doc;
}

// The mean of each column over the rows, and its standard error from the rows' scatter.
void column_profile(const FilmImage& f, std::vector<double>* mean, std::vector<double>* se) {
  const LuminanceImage img = test::luminance(f);
  mean->assign(img.width, 0.0);
  se->assign(img.width, 0.0);
  for (int x = 0; x < img.width; ++x) {
    double s1 = 0, s2 = 0;
    for (int y = 0; y < img.height; ++y) {
      s1 += img.at(x, y);
      s2 += img.at(x, y) * img.at(x, y);
    }
    const double m = s1 / img.height;
    (*mean)[x] = m;
    (*se)[x] = std::sqrt(std::max(0.0, s2 / img.height - m * m) / (img.height - 1));
  }
}

TEST(CameraThinLens, FocusesAtFocusDistanceAndBlursByTheCircleOfConfusion) {
  const fs::path dir = temp_dir();
  const json camera = lens_camera({{"aperture_radius", kAperture}, {"focus_distance", kFocus}});
  for (double z : {kFocus, 1.0, 4.0}) {
    const Scene scene = load_gltf(test::write_json(dir / ("lens_" + std::to_string(z) + ".gltf"),
                                                   half_plane_scene(z, camera)));
    ASSERT_FLOAT_EQ(scene.camera.aperture_radius, float(kAperture));
    ASSERT_FLOAT_EQ(scene.camera.focus_distance, float(kFocus));
    RenderSettings rs;
    rs.width = rs.height = kLensSize;
    rs.max_depth = 0;
    Renderer r(test::test_device(), scene, rs);
    for (int p = 0; p < 64; ++p) r.render_pass();
    std::vector<double> mean, se;
    column_profile(r.film(), &mean, &se);
    const double c = kAperture * std::fabs(1.0 / z - 1.0 / kFocus) * kLensSize;  // pixels
    std::vector<double> want(kLensSize);
    double worst = 0, worst_se = 0;
    for (int x = 0; x < kLensSize; ++x) {
      want[x] = predicted_edge(x + 0.5 - kLensSize / 2, c);
      if (std::fabs(mean[x] - want[x]) > worst) worst = std::fabs(mean[x] - want[x]), worst_se = se[x];
    }
    // each column: the prediction within 4 standard errors of its mean over the rows, and
    // never more than 0.02 off (an error of 5 % in c moves the profile by about 0.01)
    for (int x = 0; x < kLensSize; ++x)
      EXPECT_NEAR(mean[x], want[x], std::min(0.02, 4 * se[x] + 0.003))
          << "depth " << z << " m, circle of confusion " << c << " px, column " << x;
    const double w = edge_width(mean), w_want = edge_width(want);
    EXPECT_NEAR(w, w_want, 0.05 * w_want + 0.05) << "depth " << z << " m: 10-90 % edge width " << w
                                                  << " px, predicted " << w_want << " px (c = " << c << " px)";
    RecordProperty("edge_width_depth_" + std::to_string(int(z * 10)), std::to_string(w) + " px (predicted " +
                                                                           std::to_string(w_want) + ")");
    std::printf("depth %.1f m: circle of confusion %.2f px, 10-90 %% edge width %.3f px (predicted %.3f); "
                "worst column off by %.4f (se %.4f)\n",
                z, c, w, w_want, worst, worst_se);
    if (z == kFocus) EXPECT_LT(w, 1.0) << "the plane in focus is sharp (the pixel's box alone: 0.8 px)";
  }
}

// The lens's rays are the same paths whichever way a pass runs: the wavefront stages
// (generate.cl) and the path kernel (trace.cl) give the same image bit for bit.
TEST(CameraThinLens, StagesAndPathKernelGiveTheSameImage) {
  const fs::path dir = temp_dir();
  const Scene scene = load_gltf(test::write_json(
      dir / "lens_schedules.gltf",
      half_plane_scene(1.0, lens_camera({{"aperture_radius", kAperture}, {"focus_distance", kFocus}}))));
  std::vector<FilmImage> films;
  for (StageFusion fusion : {StageFusion::kSeparate, StageFusion::kFused}) {
    RenderSettings rs;
    rs.width = rs.height = 24;
    rs.max_depth = 0;
    rs.fusion = fusion;
    Renderer r(test::test_device(), scene, rs);
    for (int p = 0; p < 4; ++p) r.render_pass();
    films.push_back(r.film());
  }
  ASSERT_EQ(films[0].xyz.size(), films[1].xyz.size());
  for (size_t i = 0; i < films[0].xyz.size(); ++i) ASSERT_EQ(films[0].xyz[i], films[1].xyz[i]) << "value " << i;
}

// The camera filters behind an orthographic thin lens: a polariser at 30° from the image's
// horizontal passes half of unpolarised light, polarised at 30° in the frame of every pixel
// (S1/S0 = cos 60°, S2/S0 = sin 60°), the lens's oblique rays included.
TEST(CameraThinLens, StokesFrameOfAnOrthographicLensCamera) {
  const fs::path dir = temp_dir();
  const json camera = {{"name", "ortho lens"},
                       {"type", "orthographic"},
                       {"orthographic", {{"xmag", 1.0}, {"ymag", 1.0}, {"znear", 0.0}, {"zfar", 100.0}}},
                       {"extensions",
                        {{"STOKES_camera",
                          {{"aperture_radius", 0.5},
                           {"focus_distance", 1.0},
                           {"filters", {{{"type", "polarizer"}, {"angle_deg", 30}}}}}}}}};
  // the whole view: a plane wider than the view and the lens's spread
  json doc = test::quads_gltf({{{{-40, -40, -3}, {40, -40, -3}, {40, 40, -3}, {-40, 40, -3}}, 0}},
                         json::array({test::emitter_material("plane")}));
  doc["cameras"] = json::array({camera});
  doc["nodes"].push_back({{"name", "lens node"}, {"camera", 0}, {"rotation", {0.0, 0.0, std::sin(0.2), std::cos(0.2)}}});
  doc["scenes"][0]["nodes"] = {0, 1};
  const Scene scene = load_gltf(test::write_json(dir / "ortho_lens.gltf", doc));
  ASSERT_EQ(scene.camera.projection, CameraProjection::kOrthographic);
  RenderSettings rs;
  rs.width = rs.height = 16;
  rs.max_depth = 0;
  rs.stokes = true;
  Renderer r(test::test_device(), scene, rs);
  for (int p = 0; p < 4; ++p) r.render_pass();
  ExrLayers layers;
  const FilmImage f = r.film(&layers);
  const int nb = f.bands.count();
  ASSERT_EQ(layers.stokes[0].size(), f.s0.size());
  size_t bands_seen = 0;
  for (size_t i = 0; i < f.s0.size(); ++i) {
    if (!(f.s0[i] > 0)) continue;  // a band no wavelength of the pixel's samples fell in
    ++bands_seen;
    ASSERT_NEAR(layers.stokes[0][i] / f.s0[i], 0.5, 1e-4) << "S1/S0, pixel " << i / nb << " band " << i % nb;
    ASSERT_NEAR(layers.stokes[1][i] / f.s0[i], std::sqrt(0.75), 1e-4) << "S2/S0, pixel " << i / nb;
    ASSERT_NEAR(layers.stokes[2][i] / f.s0[i], 0.0, 1e-4) << "S3/S0, pixel " << i / nb;
  }
  EXPECT_GT(bands_seen, f.s0.size() / 2);
  // half the light: Y = 1/2 of the unit emitter's, over the image
  double y = 0;
  for (size_t p = 0; p < f.pixel_count(); ++p) y += f.xyz[p * 3 + 1];
  y /= double(f.pixel_count());
  std::printf("orthographic thin lens behind a polariser: mean Y %.5f\n", y);
  EXPECT_NEAR(y, 0.5, 0.005);
}

// ---- znear: the near clipping plane ---------------------------------------------------------
// A camera at the origin looking down −Z, 16x16 pixels, sees a horizontal band (an emitter of
// radiance 1, depth 2, |y| ≤ 0.3, wider than the view) in front of a wall (radiance 4, depth
// 4, filling the view). glTF's znear clips at the plane z = znear of camera space: with znear
// 1.9 every pixel of the band's two middle rows sees the band; with znear 2.1 every one sees
// the wall, the view's edges too, where the band is 2 / cos θ ≈ 2.4 m away along the ray
// (a clip by distance along the ray would keep it there).
json znear_scene(const json& camera) {
  json doc = test::quads_gltf({{{{-3, -0.3f, -2}, {3, -0.3f, -2}, {3, 0.3f, -2}, {-3, 0.3f, -2}}, 0},
                               {{{-10, -10, -4}, {10, -10, -4}, {10, 10, -4}, {-10, 10, -4}}, 1}},
                              json::array({test::emitter_material("band", 1.0), test::emitter_material("wall", 4.0)}));
  doc["cameras"] = json::array({camera});
  doc["nodes"].push_back({{"name", "camera node"}, {"camera", 0}});
  doc["scenes"][0]["nodes"] = {0, 1};
  return doc;
}

// Rows 7 and 8 (the band's, |ndc y| ≤ 1/8) and row 0 (the wall's) of the 16x16 render: in
// each, how many pixels are nearer the band's radiance (1) than the wall's (4).
struct ZnearRows {
  int band_rows_on_band = 0, top_row_on_band = 0;
};
ZnearRows render_znear(const std::string& name, const json& camera) {
  const Scene scene = load_gltf(test::write_json(temp_dir() / (name + ".gltf"), znear_scene(camera)));
  RenderSettings rs;
  rs.width = rs.height = 16;
  rs.max_depth = 0;
  Renderer r(test::test_device(), scene, rs);
  for (int p = 0; p < 4; ++p) r.render_pass();
  const LuminanceImage img = test::luminance(r.film());
  ZnearRows z;
  for (int x = 0; x < 16; ++x) {
    z.band_rows_on_band += (img.at(x, 7) < 2.5) + (img.at(x, 8) < 2.5);
    z.top_row_on_band += img.at(x, 0) < 2.5;
  }
  return z;
}

TEST(CameraZnear, PerspectiveAndThinLensClipAtThePlaneZnear) {
  const double yfov = 1.4;  // ±35° across the square image
  for (const double aperture : {0.0, 0.05}) {
    for (const double znear : {1.9, 2.1}) {
      json p = {{"yfov", yfov}, {"aspectRatio", 1.0}, {"znear", znear}};
      json camera = {{"name", "eye"}, {"type", "perspective"}, {"perspective", p}};
      if (aperture > 0)
        camera["extensions"] = {{"STOKES_camera", {{"aperture_radius", aperture}, {"focus_distance", 3.0}}}};
      const ZnearRows z = render_znear("znear_persp", camera);
      const std::string what = "znear " + std::to_string(znear) + ", aperture " + std::to_string(aperture);
      EXPECT_EQ(z.band_rows_on_band, znear < 2.0 ? 32 : 0) << what;
      EXPECT_EQ(z.top_row_on_band, 0) << what;
    }
  }
}

TEST(CameraZnear, OrthographicClipsAtThePlaneZnear) {
  for (const double znear : {0.0, 1.9, 2.1}) {
    const json camera = {{"name", "ortho"},
                         {"type", "orthographic"},
                         {"orthographic", {{"xmag", 1.0}, {"ymag", 1.0}, {"znear", znear}, {"zfar", 100.0}}}};
    const ZnearRows z = render_znear("znear_ortho", camera);
    EXPECT_EQ(z.band_rows_on_band, znear < 2.0 ? 32 : 0) << "znear " << znear;
    EXPECT_EQ(z.top_row_on_band, 0) << "znear " << znear;
  }
}

// ---- the framing camera -------------------------------------------------------------------
// A box 2 × 1 × 1 whose front face (z = +0.5) emits: from +Z, looking down −Z with a 40°
// vertical field, the front face spans 90 % of the image's limiting side.
TEST(CameraFraming, FramesTheBoundingBoxTightlyFromTheFront) {
  const fs::path dir = temp_dir();
  std::vector<test::TestQuad> quads = {{{{-1, -0.5f, 0.5f}, {1, -0.5f, 0.5f}, {1, 0.5f, 0.5f}, {-1, 0.5f, 0.5f}}, 0},
                                       {{{-1, -0.5f, -0.5f}, {-1, 0.5f, -0.5f}, {1, 0.5f, -0.5f}, {1, -0.5f, -0.5f}}, 1}};
  json dark = {{"name", "back"}, {"extensions", {{"STOKES_material", {{"type", "diffuse"}, {"reflectance", 0}}}}}};
  const json doc = test::quads_gltf(quads, json::array({test::emitter_material("front"), dark}));
  const fs::path scene = test::write_json(dir / "no_camera.gltf", doc);
  for (const auto& [res, w, h] : {std::tuple<std::string, int, int>{"", 512, 512}, {"--res 200x40", 200, 40}}) {
    std::string log;
    const LuminanceImage img =
        test::render_cli(scene, dir / "no_camera.exr", "--spp 4 --max-depth 0 " + res, &log);
    ASSERT_EQ(img.width, w) << log;
    ASSERT_EQ(img.height, h) << log;
    double row = 0, column = 0;  // the face's extent through the image's centre
    for (int x = 0; x < w; ++x) row += 0.5 * (img.at(x, h / 2 - 1) + img.at(x, h / 2));
    for (int y = 0; y < h; ++y) column += 0.5 * (img.at(w / 2 - 1, y) + img.at(w / 2, y));
    // 512²: the width limits (2 of 1 m): 0.9 W; 200x40 (aspect 5): the height limits: 0.9 H
    const double want_row = res.empty() ? 0.9 * w : 0.9 * h * 2.0, want_column = res.empty() ? 0.45 * h : 0.9 * h;
    EXPECT_NEAR(row, want_row, 0.3) << res << "\n" << log;
    EXPECT_NEAR(column, want_column, 0.3) << res << "\n" << log;
  }
}

// ---- stokes info ----------------------------------------------------------------------------
TEST(CameraInfo, PrintsTypeFieldAspectLensAndResolution) {
  const fs::path dir = temp_dir();
  const fs::path wide = test::write_json(dir / "info_wide.gltf",
                                         marker_scene(CameraPose{}, kWideMarkers, 0.08, perspective_camera(kYfov, 2.0)));
  test::CommandResult r = test::run_command(test::stokes_cli() + " info '" + wide.string() + "'");
  EXPECT_EQ(r.status, 0) << r.output;
  for (const char* part : {"camera 'eye'", "perspective, yfov 45.84 deg", "aspect 2", "pinhole",
                           "renders at 512x256 without --res"})
    EXPECT_TRUE(contains(r.output, part)) << "no '" << part << "' in\n" << r.output;
  r = test::run_command(test::stokes_cli() + " info '" + wide.string() + "' --res 300x300");
  for (const char* part : {"warning", "aspect ratio 2 (aspectRatio)", "renders at 300x300 (--res)"})
    EXPECT_TRUE(contains(r.output, part)) << "no '" << part << "' in\n" << r.output;

  const fs::path lens = test::write_json(
      dir / "info_lens.gltf",
      half_plane_scene(2.0, lens_camera({{"aperture_radius", 0.01}, {"focus_distance", 2.5}})));
  r = test::run_command(test::stokes_cli() + " info '" + lens.string() + "'");
  for (const char* part : {"thin lens, aperture radius 0.01 m, focus distance 2.5 m", "renders at 512x512"})
    EXPECT_TRUE(contains(r.output, part)) << "no '" << part << "' in\n" << r.output;

  json ortho = marker_scene(CameraPose{}, kWideMarkers, 0.08,
                            {{"name", "top"},
                             {"type", "orthographic"},
                             {"orthographic", {{"xmag", 3.0}, {"ymag", 1.5}, {"znear", 0.0}, {"zfar", 50.0}}}});
  r = test::run_command(test::stokes_cli() + " info '" + test::write_json(dir / "info_ortho.gltf", ortho).string() + "'");
  for (const char* part : {"orthographic, xmag 3 m, ymag 1.5 m", "renders at 512x256"})
    EXPECT_TRUE(contains(r.output, part)) << "no '" << part << "' in\n" << r.output;

  // the camera's filters, in order from the scene toward the sensor
  const fs::path filters = fs::path(STOKES_SOURCE_DIR) / "docs" / "examples" / "camera_filters.gltf";
  r = test::run_command(test::stokes_cli() + " info '" + filters.string() + "' --camera circular");
  const size_t retarder = r.output.find("filter 0: retarder, fast axis at 45 deg, retardance 90 deg at 550 nm"),
               polarizer = r.output.find("filter 1: polarizer, axis at 0 deg");
  EXPECT_NE(retarder, std::string::npos) << r.output;
  EXPECT_NE(polarizer, std::string::npos) << r.output;
  EXPECT_LT(retarder, polarizer) << r.output;
  // and the cameras --camera can pick
  EXPECT_TRUE(contains(r.output, "cameras in the scene (--camera NAME): 'horizontal' (node 'camera horizontal'), "
                                 "perspective; 'vertical'"))
      << r.output;
}

// ---- bad input --------------------------------------------------------------------------------
TEST(CameraInput, LensAndOrthographicErrorsNameTheCameraAndField) {
  const fs::path dir = temp_dir();
  auto message = [&](const std::string& name, const json& camera) {
    const fs::path p = test::write_json(dir / name, marker_scene(CameraPose{}, kWideMarkers, 0.08, camera));
    try {
      load_gltf(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(loaded)");
  };
  std::string m = message("no_focus.gltf", lens_camera({{"aperture_radius", 0.1}}));
  EXPECT_TRUE(contains(m, "no_focus.gltf") && contains(m, "camera 'lens'") && contains(m, "STOKES_camera.focus_distance"))
      << m;
  m = message("neg_aperture.gltf", lens_camera({{"aperture_radius", -1}, {"focus_distance", 1}}));
  EXPECT_TRUE(contains(m, "STOKES_camera.aperture_radius") && contains(m, "[0, 1e18]")) << m;
  m = message("zero_focus.gltf", lens_camera({{"aperture_radius", 0.1}, {"focus_distance", 0}}));
  EXPECT_TRUE(contains(m, "STOKES_camera.focus_distance")) << m;
  m = message("lens_typo.gltf", lens_camera({{"aperture", 0.1}}));
  EXPECT_TRUE(contains(m, "STOKES_camera.aperture") && contains(m, "aperture_radius, focus_distance")) << m;
  m = message("ortho_zero.gltf", {{"name", "flat"},
                                  {"type", "orthographic"},
                                  {"orthographic", {{"xmag", 0.0}, {"ymag", 1.0}, {"znear", 0.0}, {"zfar", 10.0}}}});
  EXPECT_TRUE(contains(m, "camera 'flat'") && contains(m, "orthographic.xmag")) << m;
}

// ---- the documented examples (tests/data/cameras/, make_cameras.py) ------------------------
TEST(CameraExamples, LoadAndRenderWithoutWarnings) {
  const fs::path data = fs::path(STOKES_TEST_DATA_DIR) / "cameras", dir = temp_dir();
  const Scene wide = load_gltf(data / "wide.gltf");
  EXPECT_EQ(default_image_size(wide.camera).height, 288);
  const Scene ortho = load_gltf(data / "orthographic.gltf");
  EXPECT_EQ(ortho.camera.projection, CameraProjection::kOrthographic);
  const Scene lens = load_gltf(data / "thin_lens.gltf");
  EXPECT_FLOAT_EQ(lens.camera.aperture_radius, 0.05f);
  // focused on the middle box, at (0, 0.3, -2), which the camera looks at
  EXPECT_NEAR(lens.camera.focus_distance, glm::length(glm::vec3(0, 0.3f, -2) - lens.camera.position), 1e-3);
  for (const char* name : {"wide.gltf", "orthographic.gltf", "thin_lens.gltf"}) {
    const test::CommandResult r = test::run_command(test::stokes_cli() + " render '" + (data / name).string() +
                                                    "' -o '" + (dir / name).replace_extension(".exr").string() +
                                                    "' --quiet --res 64x36 --spp 2");
    EXPECT_EQ(r.status, 0) << name << "\n" << r.output;
    EXPECT_FALSE(contains(r.output, "warning")) << name << "\n" << r.output;
  }
}

// ---- the default resolution, host side ------------------------------------------------------
TEST(CameraImage, DefaultSizeAndAspectCheck) {
  Camera c;
  EXPECT_EQ(default_image_size(c).width, 512);
  EXPECT_EQ(default_image_size(c).height, 512);
  c.aspect_ratio = 16.0f / 9.0f;
  EXPECT_EQ(default_image_size(c).width, 512);
  EXPECT_EQ(default_image_size(c).height, 288);
  EXPECT_TRUE(image_keeps_camera_aspect(c, 1920, 1080));
  EXPECT_TRUE(image_keeps_camera_aspect(c, 1366, 768));
  EXPECT_FALSE(image_keeps_camera_aspect(c, 640, 480));
  EXPECT_EQ(camera_aspect_warning(c, 1280, 720), "");
  c.aspect_ratio = 0.5f;
  EXPECT_EQ(default_image_size(c).width, 256);
  EXPECT_EQ(default_image_size(c).height, 512);
  c.aspect_ratio = 1.5f;  // for a polarisation sensor's mosaic: whole 4x4 superpixels
  EXPECT_EQ(default_image_size(c).height, 341);
  EXPECT_EQ(default_image_size(c, 4).height, 340);
  EXPECT_EQ(default_image_size(c, 4).width, 512);
  c.aspect_ratio = 1.3333f;  // four digits, as exporters write it
  EXPECT_TRUE(image_keeps_camera_aspect(c, 640, 480));
  EXPECT_TRUE(image_keeps_camera_aspect(c, 1024, 768));
}

}  // namespace
}  // namespace stokes

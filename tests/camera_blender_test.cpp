// Scenes exported by Blender (tests/data/blender/, written by scripts/blender/export_scenes.sh
// with Debian's Blender 3.4 and committed, so this test needs no Blender): a textured plane,
// a metallic sphere with smooth normals, a camera and a point light, as .gltf + .bin + PNG
// and as .glb. blender_reference.json beside them says where Blender's camera sees the
// objects at the export resolution (192 x 108): reference points as
// bpy_extras.object_utils.world_to_camera_view projects them, and per object the pixels
// whose centre ray from Blender's camera hits it first.
//
// Checked here: both exports load alike (the camera's 16:9 aspect, rendered at 512 x 288
// without --res; the sphere's normals smooth, not faceted); the loaded camera projects the
// reference points where Blender does; rendered with each object in turn made an emitter,
// the objects cover the pixels Blender's camera sees them in (centroid, area, bounding
// box); and the two exports render the same image, bit for bit. (Whether the plane's
// texture shows in the render is not checked here.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/renderer.h"
#include "scene/camera_image.h"
#include "scene/gltf_loader.h"
#include "support/camera_support.h"
#include "support/device_fixture.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kData = fs::path(STOKES_TEST_DATA_DIR) / "blender";

json reference() {
  std::ifstream f(kData / "blender_reference.json");
  return json::parse(f);
}

// Blender's Z-up world to glTF's Y-up one, as the exporter converts (+Y up: x, z, −y).
glm::dvec3 from_blender(double x, double y, double z) { return {x, z, -y}; }

// Where the loaded camera puts a world point, in pixels from the top-left corner of a
// width x height image (the vertical field kept, the horizontal one from the image).
glm::dvec2 project(const Camera& c, const glm::dvec3& p, int width, int height) {
  const glm::dvec3 v = p - glm::dvec3(c.position);
  const double x = glm::dot(v, glm::dvec3(c.right)), y = glm::dot(v, glm::dvec3(c.up)),
               z = glm::dot(v, glm::dvec3(c.forward));
  const double t = std::tan(0.5 * double(c.yfov)), a = double(width) / height;
  return {(x / (z * t * a) + 1.0) * 0.5 * width, (1.0 - y / (z * t)) * 0.5 * height};
}

int material_named(const Scene& s, const std::string& name) {
  for (size_t i = 0; i < s.materials.size(); ++i)
    if (s.materials[i].name == name) return int(i);
  return -1;
}

// The scene with `lit` made a unit emitter (Y = 1 where it is seen), everything else black,
// no lights: the coverage of the pixels by that object, as seen from the camera.
Scene coverage_scene(Scene s, const std::string& lit) {
  for (Material& m : s.materials) {
    const std::string name = m.name;
    Material replacement;
    if (name == lit) {
      replacement.type = MaterialType::kEmitter;
      replacement.emission = Spectrum::constant(1.0);
      replacement.emissive = true;
      replacement.two_sided = true;
    } else {
      replacement.type = MaterialType::kDiffuse;
      replacement.reflectance = Spectrum::constant(0.0);
    }
    replacement.name = name;
    m = replacement;
  }
  s.lights.clear();
  s.environment.reset();
  return s;
}

test::LuminanceImage render_coverage(const Scene& scene, const std::string& lit, int width, int height) {
  RenderSettings rs;
  rs.width = width;
  rs.height = height;
  rs.max_depth = 0;
  Renderer r(test::test_device(), coverage_scene(scene, lit), rs);
  for (int p = 0; p < 16; ++p) r.render_pass();
  return test::luminance(r.film());
}

TEST(BlenderExport, BothFormatsLoadWithTheCameraAndSmoothNormals) {
  for (const char* file : {"blender_scene.gltf", "blender_scene.glb"}) {
    const Scene s = load_gltf(kData / file);
    EXPECT_TRUE(s.camera.from_file) << file;
    EXPECT_EQ(s.camera.name, "blender camera") << file;
    EXPECT_NEAR(s.camera.aspect_ratio, 16.0 / 9.0, 1e-6) << file;
    const ImageSize size = default_image_size(s.camera);  // stokes render without --res
    EXPECT_EQ(size.width, 512) << file;
    EXPECT_EQ(size.height, 288) << file;
    ASSERT_EQ(s.lights.size(), 1u) << file;
    const int sphere = material_named(s, "gold sphere");
    ASSERT_GE(sphere, 0) << file;
    EXPECT_EQ(s.materials[size_t(sphere)].type, MaterialType::kConductor) << file;  // metallicFactor 1
    // Smooth: each vertex's normal is the sphere's radial direction there, up to the
    // precision Blender exports normals with (a few 1e-3); a faceted sphere's would be its
    // face's normal, a tenth of a radian off at the corners at 32 x 16 segments.
    const glm::dvec3 centre = from_blender(0.4, -0.3, 0.6);
    size_t checked = 0;
    double worst = 0, faceted = 0;
    for (const Triangle& t : s.triangles) {
      if (int(t.material) != sphere) continue;
      const glm::dvec3 p0(s.positions[t.v[0]]), p1(s.positions[t.v[1]]), p2(s.positions[t.v[2]]);
      const glm::dvec3 face = glm::normalize(glm::cross(p1 - p0, p2 - p0));
      for (uint32_t v : t.v) {
        const glm::dvec3 radial = glm::normalize(glm::dvec3(s.positions[v]) - centre);
        worst = std::max(worst, glm::length(glm::dvec3(s.normals[v]) - radial));
        faceted = std::max(faceted, glm::length(face - radial));
        ++checked;
      }
    }
    EXPECT_GT(checked, 1000u) << file;
    EXPECT_LT(worst, 0.01) << file << ": a vertex normal off the radial direction by " << worst;
    EXPECT_GT(faceted, 0.05) << file << ": the face normals would be off by " << faceted;
  }
}

TEST(BlenderExport, CameraProjectsTheReferencePointsAsBlenderDoes) {
  const json ref = reference();
  const int w = ref["resolution"][0], h = ref["resolution"][1];
  const std::vector<std::pair<std::string, glm::dvec3>> points = {
      {"sphere centre", from_blender(0.4, -0.3, 0.6)},
      {"plane corner (-x, -y)", from_blender(-2, -2, 0)},
      {"plane corner (+x, -y)", from_blender(2, -2, 0)},
      {"plane corner (+x, +y)", from_blender(2, 2, 0)},
      {"plane corner (-x, +y)", from_blender(-2, 2, 0)}};
  for (const char* file : {"blender_scene.gltf", "blender_scene.glb"}) {
    const Scene s = load_gltf(kData / file);
    for (const auto& [name, p] : points) {
      const glm::dvec2 got = project(s.camera, p, w, h);
      EXPECT_NEAR(got.x, ref["points"][name][0].get<double>(), 0.02) << file << ": " << name;
      EXPECT_NEAR(got.y, ref["points"][name][1].get<double>(), 0.02) << file << ": " << name;
    }
  }
}

// Rendered at the export resolution, each object covers the pixels Blender's camera sees it
// in: the centroid within a quarter pixel, the area (coverage, against Blender's count of
// pixel centres) within 1 % and 3 pixels, the bounding box of the pixels more than half
// covered within a pixel.
TEST(BlenderExport, ObjectsLandWhereBlendersCameraSeesThem) {
  const json ref = reference();
  const int w = ref["resolution"][0], h = ref["resolution"][1];
  const Scene s = load_gltf(kData / "blender_scene.gltf");
  for (const auto& [object, material] : {std::pair<std::string, std::string>{"sphere", "gold sphere"},
                                         {"plane", "checker plane"}}) {
    const json& mask = ref["masks"][object];
    const test::LuminanceImage img = render_coverage(s, material, w, h);
    double area = 0;
    const glm::dvec2 c = test::centroid(img, 0, 0, w, h, &area);
    EXPECT_NEAR(c.x, mask["centroid"][0].get<double>(), 0.25) << object;
    EXPECT_NEAR(c.y, mask["centroid"][1].get<double>(), 0.25) << object;
    const double want_area = mask["pixels"].get<double>();
    EXPECT_NEAR(area, want_area, 0.01 * want_area + 3) << object;
    int x0 = w, y0 = h, x1 = -1, y1 = -1;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (img.at(x, y) > 0.5) x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
    const json& box = mask["bbox"];
    EXPECT_NEAR(x0, box[0].get<int>(), 1) << object;
    EXPECT_NEAR(y0, box[1].get<int>(), 1) << object;
    EXPECT_NEAR(x1 + 1, box[2].get<int>(), 1) << object;
    EXPECT_NEAR(y1 + 1, box[3].get<int>(), 1) << object;
    std::printf("%s: centroid (%.3f, %.3f), Blender (%.3f, %.3f); area %.1f px, Blender %d pixel centres\n",
                object.c_str(), c.x, c.y, mask["centroid"][0].get<double>(), mask["centroid"][1].get<double>(), area,
                mask["pixels"].get<int>());
  }
}

TEST(BlenderExport, GltfAndGlbRenderTheSameImage) {
  RenderSettings rs;
  rs.width = 96;
  rs.height = 54;
  rs.max_depth = 3;
  std::vector<FilmImage> films;
  for (const char* file : {"blender_scene.gltf", "blender_scene.glb"}) {
    Renderer r(test::test_device(), load_gltf(kData / file), rs);
    for (int p = 0; p < 4; ++p) r.render_pass();
    films.push_back(r.film());
  }
  ASSERT_EQ(films[0].s0.size(), films[1].s0.size());
  double lit = 0;
  for (size_t i = 0; i < films[0].s0.size(); ++i) {
    ASSERT_EQ(films[0].s0[i], films[1].s0[i]) << "value " << i;
    lit += films[0].s0[i];
  }
  EXPECT_GT(lit, 0.0) << "the point light lights the scene";
}

}  // namespace
}  // namespace stokes

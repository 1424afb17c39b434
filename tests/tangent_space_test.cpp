// Tangents for normal maps without TANGENT (scene/tangent_space.h: MikkTSpace's frame): the
// host function on small meshes (a quad, a cube with standard UVs, the corner-angle weights,
// welding, degenerate texture coordinates, a mirrored UV island and its split vertices), and
// through the renderer on the device: a plane whose two halves' UVs are mirrored in u,
// under a constant-tilt normal map, shades each half as its geometry implies (the mirrored
// half's tilt mirrored in world space), and a mesh whose TANGENT is the generated frame
// written into the file renders as the same mesh without it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <tuple>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/texture_tables.h"
#include "scene/gltf_loader.h"
#include "scene/tangent_space.h"
#include "support/gltf_writer.h"
#include "support/scene_builder.h"
#include "support/texture_files.h"

namespace stokes {
namespace {

using namespace test;
using json = nlohmann::json;
namespace fs = std::filesystem;
using Tris = std::vector<std::array<uint32_t, 3>>;

constexpr double kPi = 3.14159265358979323846;

// An indexed mesh: per-vertex positions, normals, TEXCOORD_0 (glTF: v down), TANGENT if any.
struct Mesh {
  std::vector<glm::vec3> p, n;
  std::vector<glm::vec2> uv;
  std::vector<glm::vec4> tangent;
  Tris tris;
  bool mapped = true;  // the normal-mapped material, else a plain one
};

GeneratedTangents generate(const Mesh& m) { return generate_tangents(m.p.data(), m.n.data(), m.uv.data(), m.p.size(), m.tris); }

void expect_vec(const glm::vec4& t, glm::dvec3 xyz, double w, const std::string& what, double tol = 1e-6) {
  xyz = glm::normalize(xyz);
  EXPECT_NEAR(t.x, xyz.x, tol) << what;
  EXPECT_NEAR(t.y, xyz.y, tol) << what;
  EXPECT_NEAR(t.z, xyz.z, tol) << what;
  EXPECT_EQ(t.w, w) << what;
}

// Unit length, orthogonal to the normal, w ±1, finite.
void expect_frame(const glm::vec4& t, const glm::vec3& n, const std::string& what) {
  ASSERT_TRUE(std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z)) << what;
  EXPECT_NEAR(glm::length(glm::vec3(t)), 1.0, 1e-6) << what;
  EXPECT_NEAR(glm::dot(glm::vec3(t), n), 0.0, 1e-6) << what;
  EXPECT_TRUE(t.w == 1.0f || t.w == -1.0f) << what;
}

// The rectangle [xl, xr] × [yb, yt] of the plane z = 0, facing +z, as 4 vertices (bottom-left
// counter-clockwise) and 2 triangles, u from 0 at xl to 1 at xr, v from 0 at the top to 1.
Mesh plane(float xl, float xr, float yb, float yt) {
  Mesh m;
  m.p = {{xl, yb, 0}, {xr, yb, 0}, {xr, yt, 0}, {xl, yt, 0}};
  m.n.assign(4, glm::vec3(0, 0, 1));
  m.uv = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  m.tris = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

// The plane [xl, xr] × [-1, 1] of two halves that share the seam's two vertices at xs: u runs
// 0 -> 1 from xl to the seam and back 1 -> 0 from the seam to xr (mirrored in u); v 0 at the top.
Mesh mirrored_plane(float xl, float xs, float xr) {
  Mesh m;
  m.p = {{xl, -1, 0}, {xs, -1, 0}, {xr, -1, 0}, {xr, 1, 0}, {xs, 1, 0}, {xl, 1, 0}};
  m.n.assign(6, glm::vec3(0, 0, 1));
  m.uv = {{0, 1}, {1, 1}, {0, 1}, {0, 0}, {1, 0}, {0, 0}};
  m.tris = {{0, 1, 4}, {0, 4, 5}, {1, 2, 3}, {1, 3, 4}};
  return m;
}

TEST(TangentSpace, AQuadsTangentIsDpDuWithW1) {
  Mesh m = plane(-1, 1, -1, 1);
  GeneratedTangents g = generate(m);
  EXPECT_TRUE(g.copies.empty());
  EXPECT_EQ(g.triangles, m.tris);
  ASSERT_EQ(g.tangents.size(), 4u);
  for (size_t v = 0; v < 4; ++v) expect_vec(g.tangents[v], {1, 0, 0}, 1.0, "vertex " + std::to_string(v));
  // u along +y (the texture turned a quarter): T = +y, still w = 1 (not mirrored)
  m.uv = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  g = generate(m);
  for (size_t v = 0; v < 4; ++v) expect_vec(g.tangents[v], {0, 1, 0}, 1.0, "turned, vertex " + std::to_string(v));
  // v mirrored (v up): T = +x, w = -1
  m.uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  g = generate(m);
  for (size_t v = 0; v < 4; ++v) expect_vec(g.tangents[v], {1, 0, 0}, -1.0, "v mirrored, vertex " + std::to_string(v));
  // a tilted normal: the tangent is dp/du made orthogonal to it
  m.uv = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  m.n.assign(4, glm::normalize(glm::vec3(0.6f, 0.0f, 0.8f)));
  g = generate(m);
  for (size_t v = 0; v < 4; ++v) expect_vec(g.tangents[v], {0.8, 0, -0.6}, 1.0, "tilted normal, vertex " + std::to_string(v));
}

// A cube of 24 vertices (4 per face, the face's normal), each face's UVs the whole texture
// (bottom-left (0, 1) ... top-left (0, 0)): every tangent is its face's edge p1 - p0, w 1;
// the same cube without indices (36 vertices) gives the same tangents.
TEST(TangentSpace, ACubeWithStandardUvsHasEachFacesEdgeAsTangent) {
  Mesh m;
  const glm::vec3 a(-1), b(1);
  const glm::vec3 faces[6][4] = {
      {{a.x, a.y, b.z}, {b.x, a.y, b.z}, {b.x, b.y, b.z}, {a.x, b.y, b.z}}, {{b.x, a.y, a.z}, {a.x, a.y, a.z}, {a.x, b.y, a.z}, {b.x, b.y, a.z}},
      {{b.x, a.y, b.z}, {b.x, a.y, a.z}, {b.x, b.y, a.z}, {b.x, b.y, b.z}}, {{a.x, a.y, a.z}, {a.x, a.y, b.z}, {a.x, b.y, b.z}, {a.x, b.y, a.z}},
      {{a.x, b.y, b.z}, {b.x, b.y, b.z}, {b.x, b.y, a.z}, {a.x, b.y, a.z}}, {{a.x, a.y, a.z}, {b.x, a.y, a.z}, {b.x, a.y, b.z}, {a.x, a.y, b.z}}};
  for (const auto& f : faces) {
    const uint32_t base = uint32_t(m.p.size());
    const glm::vec3 n = glm::normalize(glm::cross(f[1] - f[0], f[2] - f[0]));
    const glm::vec2 uv[4] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    for (int k = 0; k < 4; ++k) m.p.push_back(f[k]), m.n.push_back(n), m.uv.push_back(uv[k]);
    m.tris.push_back({base, base + 1, base + 2});
    m.tris.push_back({base, base + 2, base + 3});
  }
  const GeneratedTangents g = generate(m);
  EXPECT_TRUE(g.copies.empty());
  ASSERT_EQ(g.tangents.size(), 24u);
  for (size_t v = 0; v < 24; ++v) {
    const glm::vec3* f = faces[v / 4];
    expect_vec(g.tangents[v], glm::dvec3(f[1] - f[0]), 1.0, "face " + std::to_string(v / 4) + ", corner " + std::to_string(v % 4));
    expect_frame(g.tangents[v], m.n[v], "vertex " + std::to_string(v));
  }
  Mesh flat;
  for (const auto& t : m.tris) {
    const uint32_t c = uint32_t(flat.p.size());
    for (uint32_t v : t) flat.p.push_back(m.p[v]), flat.n.push_back(m.n[v]), flat.uv.push_back(m.uv[v]);
    flat.tris.push_back({c, c + 1, c + 2});
  }
  const GeneratedTangents gf = generate(flat);
  ASSERT_EQ(gf.tangents.size(), 36u);
  for (size_t c = 0; c < 36; ++c) EXPECT_EQ(gf.tangents[c], g.tangents[m.tris[c / 3][c % 3]]) << "corner " << c;
}

// A vertex shared by a triangle whose corner there is 90° with tangent +x and one whose corner
// is 45° with tangent +y: the tangent is their angle-weighted mean, (π/2 x + π/4 y) normalised.
// The same two triangles as separate, identical-valued vertices weld into the same vertex.
TEST(TangentSpace, CornersAreWeightedByTheirAnglesAndIdenticalVerticesWeld) {
  Mesh m;
  m.p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  m.n.assign(5, glm::vec3(0, 0, 1));
  // first triangle: u = x, v = -y (T +x); second: u = y, v = x (T +y, B = -x = N × T: w 1)
  m.uv = {{0, 0}, {1, 0}, {0, -1}, {0, -1}, {-1, -1}};
  m.tris = {{0, 1, 2}, {0, 3, 4}};
  GeneratedTangents g = generate(m);
  EXPECT_TRUE(g.copies.empty());
  expect_vec(g.tangents[0], {kPi / 2, kPi / 4, 0}, 1.0, "the shared vertex", 1e-5);
  expect_vec(g.tangents[1], {1, 0, 0}, 1.0, "first triangle");
  expect_vec(g.tangents[3], {0, 1, 0}, 1.0, "second triangle");
  // unshared, the origin given twice with the same values
  m.p.push_back(m.p[0]), m.n.push_back(m.n[0]), m.uv.push_back(m.uv[0]);
  m.tris[1][0] = 5;
  g = generate(m);
  EXPECT_EQ(g.tangents[5], g.tangents[0]);
  expect_vec(g.tangents[5], {kPi / 2, kPi / 4, 0}, 1.0, "welded", 1e-5);
  // a different normal there: no longer welded, each keeps its own triangle's tangent
  m.n[5] = glm::normalize(glm::vec3(1e-3f, 0, 1));
  g = generate(m);
  expect_vec(g.tangents[0], {1, 0, 0}, 1.0, "not welded: first");
  expect_vec(g.tangents[5], {0, 1, 0}, 1.0, "not welded: second");
}

// Triangles of zero texture area (all UVs equal, collinear UVs, non-finite UVs) and of zero
// area in space: no NaN, a unit tangent orthogonal to the normal, w ±1; a degenerate triangle
// beside a mirrored one takes its orientation (no split) and adds nothing to the tangents
// they share.
TEST(TangentSpace, DegenerateTrianglesGiveAUnitTangentOrthogonalToTheNormalAndNoNan) {
  const glm::vec3 nz = glm::normalize(glm::vec3(0.2f, -0.3f, 1.0f));
  for (int c = 0; c < 4; ++c) {
    Mesh m;
    m.p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    if (c == 3) m.p[2] = m.p[1];  // zero area in space (UVs fine)
    m.tris = {{0, 1, 2}};
    m.n.assign(3, nz);
    m.uv = c == 0 ? std::vector<glm::vec2>(3, glm::vec2(0.5f))
           : c == 1 ? std::vector<glm::vec2>{{0, 0}, {0.5f, 0.5f}, {1, 1}}
           : c == 2 ? std::vector<glm::vec2>{{0, 0}, {NAN, 0}, {0, INFINITY}}
                    : std::vector<glm::vec2>{{0, 1}, {1, 1}, {0, 0}};
    const GeneratedTangents g = generate(m);
    EXPECT_TRUE(g.copies.empty());
    for (size_t v = 0; v < 3; ++v) expect_frame(g.tangents[v], nz, "case " + std::to_string(c) + ", vertex " + std::to_string(v));
  }
  // the mirrored quad (u = -x: T = -x, w -1) with a degenerate triangle on its top edge
  Mesh m = plane(-1, 1, -1, 1);
  m.uv = {{1, 1}, {0, 1}, {0, 0}, {1, 0}};
  m.p.push_back({0, 2, 0}), m.n.push_back({0, 0, 1}), m.uv.push_back({0.5f, 0});  // on the line v = 0
  m.tris.push_back({3, 2, 4});
  const GeneratedTangents g = generate(m);
  EXPECT_TRUE(g.copies.empty());
  for (size_t v = 0; v < 4; ++v) expect_vec(g.tangents[v], {-1, 0, 0}, -1.0, "vertex " + std::to_string(v));
  expect_frame(g.tangents[4], m.n[4], "the degenerate triangle's own vertex");
  EXPECT_EQ(g.tangents[4].w, -1.0f);
}

// The mirrored plane: the left half's tangent +x (w 1), the right half's -x (w -1); the two
// seam vertices the halves share are split, the right half's corners moved to the copies.
TEST(TangentSpace, AMirroredUvIslandGetsItsOwnTangentsAndSplitVertices) {
  const Mesh m = mirrored_plane(-1, 0, 1);
  const GeneratedTangents g = generate(m);
  ASSERT_EQ(g.copies, (std::vector<uint32_t>{1, 4}));
  ASSERT_EQ(g.tangents.size(), 8u);
  EXPECT_EQ(g.triangles, (Tris{{0, 1, 4}, {0, 4, 5}, {6, 2, 3}, {6, 3, 7}}));
  for (uint32_t v : {0u, 1u, 4u, 5u}) expect_vec(g.tangents[v], {1, 0, 0}, 1.0, "left, vertex " + std::to_string(v));
  for (uint32_t v : {2u, 3u, 6u, 7u}) expect_vec(g.tangents[v], {-1, 0, 0}, -1.0, "right, vertex " + std::to_string(v));
  // every triangle's corners agree on w (the device takes the first's)
  for (const auto& t : g.triangles) EXPECT_TRUE(g.tangents[t[0]].w == g.tangents[t[1]].w && g.tangents[t[0]].w == g.tangents[t[2]].w);
}

// add_generated_tangents on a scene: the copies join every per-vertex array, given tangents
// stay, triangles of materials without a normal map are left alone.
TEST(TangentSpace, TheSceneSplitKeepsEveryVertexArrayConsistent) {
  Scene s;
  s.textures.resize(1);
  Material mapped = diffuse(0.5);
  mapped.normal_texture = 0;
  s.materials = {mapped, diffuse(0.5)};
  const Mesh m = mirrored_plane(-1, 0, 1);
  for (int copy = 0; copy < 3; ++copy) {  // twice mapped (the second with TANGENT), once plain
    const uint32_t base = uint32_t(s.positions.size());
    for (size_t v = 0; v < m.p.size(); ++v) {
      s.positions.push_back(m.p[v] + glm::vec3(0, 0, float(copy)));
      s.normals.push_back(m.n[v]);
      s.texcoords.push_back(m.uv[v]);
      s.texcoords1.push_back(glm::vec2(m.p[v].x + 2.0f, m.uv[v].y));  // not mirrored
      s.colors.push_back(glm::vec4(float(v) / 8, 0.5f, 0.25f, 1));
      s.tangents.push_back(copy == 1 ? glm::vec4(0, 1, 0, 1) : glm::vec4(0.0f));
    }
    for (const auto& t : m.tris) s.triangles.push_back({{base + t[0], base + t[1], base + t[2]}, copy == 2 ? 1u : 0u});
  }
  const Scene before = s;
  const TangentStats st = add_generated_tangents(s);
  EXPECT_EQ(st.triangles, 4u);
  EXPECT_EQ(st.copies, 2u);
  ASSERT_EQ(s.positions.size(), 20u);
  EXPECT_EQ(s.normals.size(), 20u);
  EXPECT_EQ(s.texcoords.size(), 20u);
  EXPECT_EQ(s.texcoords1.size(), 20u);
  EXPECT_EQ(s.colors.size(), 20u);
  EXPECT_EQ(s.tangents.size(), 20u);
  for (size_t k = 0; k < 2; ++k) {
    const uint32_t from = std::array<uint32_t, 2>{1, 4}[k], to = uint32_t(18 + k);
    EXPECT_EQ(s.positions[to], s.positions[from]);
    EXPECT_EQ(s.normals[to], s.normals[from]);
    EXPECT_EQ(s.texcoords[to], s.texcoords[from]);
    EXPECT_EQ(s.texcoords1[to], s.texcoords1[from]);
    EXPECT_EQ(s.colors[to], s.colors[from]);
    expect_vec(s.tangents[to], {-1, 0, 0}, -1.0, "copy " + std::to_string(k));
    expect_vec(s.tangents[from], {1, 0, 0}, 1.0, "seam vertex " + std::to_string(from));
  }
  EXPECT_EQ(s.triangles[2].v, (std::array<uint32_t, 3>{18, 2, 3}));
  EXPECT_EQ(s.triangles[3].v, (std::array<uint32_t, 3>{18, 3, 19}));
  for (size_t i = 4; i < 12; ++i) EXPECT_EQ(s.triangles[i].v, before.triangles[i].v) << "triangle " << i;
  for (size_t v = 6; v < 12; ++v) EXPECT_EQ(s.tangents[v], glm::vec4(0, 1, 0, 1)) << "given, vertex " << v;
  for (size_t v = 12; v < 18; ++v) EXPECT_EQ(s.tangents[v], glm::vec4(0.0f)) << "plain, vertex " << v;
  // TEXCOORD_1 where the map asks for it: not mirrored, so nothing is split
  s = before;
  s.materials[0].normal_sampling.texcoord = 1;
  add_generated_tangents(s);
  EXPECT_EQ(s.positions.size(), 18u);
  expect_vec(s.tangents[2], {1, 0, 0}, 1.0, "TEXCOORD_1");
}

// A scene that did not come through the loader (no split): build_texture_tables generates
// its tangents, a shared seam vertex keeping its unmirrored corners' tangent.
TEST(TangentSpace, TheTablesGenerateTangentsForAScenePastTheLoader) {
  Scene s;
  Texture flat;
  flat.width = flat.height = 1;
  flat.rgba = {0.5f, 0.5f, 1.0f, 1.0f};
  s.textures.push_back(flat);
  Material mapped = diffuse(0.5);
  mapped.normal_texture = 0;
  s.materials = {mapped};
  const Mesh m = mirrored_plane(-1, 0, 1);
  s.positions = m.p, s.normals = m.n, s.texcoords = m.uv;
  for (const auto& t : m.tris) s.triangles.push_back({t, 0u});
  const std::vector<float> tg = build_texture_tables(s).tangents;
  ASSERT_EQ(tg.size(), 24u);
  for (size_t v = 0; v < 6; ++v) {
    const glm::vec4 t(tg[v * 4], tg[v * 4 + 1], tg[v * 4 + 2], tg[v * 4 + 3]);
    if (v == 2 || v == 3)
      expect_vec(t, {-1, 0, 0}, -1.0, "right edge, vertex " + std::to_string(v));
    else
      expect_vec(t, {1, 0, 0}, 1.0, "left edge or seam, vertex " + std::to_string(v));
  }
}

// ---- through the renderer ------------------------------------------------------------------

fs::path temp_dir() { return scratch_dir("stokes_tangent_space_test"); }

// The tilt: one texel, the tangent-space normal (0.3, 0.4, 0.866) in 8 bits, scale 0.8.
const unsigned char kTilt[3] = {(unsigned char)std::lround((0.3 * 0.5 + 0.5) * 255), (unsigned char)std::lround((0.4 * 0.5 + 0.5) * 255),
                                (unsigned char)std::lround((0.866 * 0.5 + 0.5) * 255)};
constexpr double kScale = 0.8;
const glm::dvec3 kToLight = glm::normalize(glm::dvec3(0.5, 0.3, 0.81));
constexpr float kDistance = 5.0f;
const float kYfov = 2.0f * std::atan(1.1f / 5.0f);
constexpr int kW = 96, kH = 32;

// The tilt's normal in the frame (T, B, N).
glm::dvec3 tilt_normal(const glm::dvec3& T, const glm::dvec3& B, const glm::dvec3& N) {
  const double x = (2.0 * kTilt[0] / 255 - 1) * kScale, y = (2.0 * kTilt[1] / 255 - 1) * kScale, z = 2.0 * kTilt[2] / 255 - 1;
  return glm::normalize(x * T + y * B + z * N);
}

// scene.gltf (+ scene.bin, tilt.png) in dir: the meshes (the mapped ones with the tilt's
// normalTexture, NEAREST), a camera at (0, 0, kDistance) looking down -z, no environment and
// a directional light shining along -kToLight; `mesh_node` joins each mesh's node (a transform).
fs::path write_scene(const fs::path& dir, const std::vector<Mesh>& meshes, const json& mesh_node = json::object()) {
  fs::create_directories(dir);
  write_png(dir / "tilt.png", 1, 1, 3, kTilt);
  GltfWriter g;
  for (const Mesh& m : meshes) {
    json attrs;
    attrs["POSITION"] = g.add(m.p.data(), m.p.size() * 12, m.p.size(), "VEC3", 5126);
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : m.p) lo = glm::min(lo, p), hi = glm::max(hi, p);
    g.accessors.back()["min"] = {lo.x, lo.y, lo.z};
    g.accessors.back()["max"] = {hi.x, hi.y, hi.z};
    attrs["NORMAL"] = g.add(m.n.data(), m.n.size() * 12, m.n.size(), "VEC3", 5126);
    attrs["TEXCOORD_0"] = g.add(m.uv.data(), m.uv.size() * 8, m.uv.size(), "VEC2", 5126);
    if (!m.tangent.empty()) attrs["TANGENT"] = g.add(m.tangent.data(), m.tangent.size() * 16, m.tangent.size(), "VEC4", 5126);
    const int ind = g.add(m.tris.data(), m.tris.size() * 12, m.tris.size() * 3, "SCALAR", 5125);
    g.meshes.push_back({{"primitives", json::array({{{"attributes", attrs}, {"indices", ind}, {"material", m.mapped ? 0 : 1}}})}});
    json node = {{"mesh", g.meshes.size() - 1}};
    node.update(mesh_node);
    g.add_root(node);
  }
  g.add_root({{"camera", 0}, {"translation", {0, 0, kDistance}}});
  // the light's node turned so that it shines along -kToLight: the rotation of +z onto it
  const glm::dvec3 axis = glm::normalize(glm::cross(glm::dvec3(0, 0, 1), kToLight));
  const double half = 0.5 * std::acos(kToLight.z);
  g.add_root({{"rotation", {axis.x * std::sin(half), axis.y * std::sin(half), axis.z * std::sin(half), std::cos(half)}},
              {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  const json grey = {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}, {"metallicFactor", 0.0}};
  json doc;
  doc["asset"] = {{"version", "2.0"}};
  doc["extensionsUsed"] = json::array({"KHR_lights_punctual", "STOKES_environment"});
  doc["extensions"] = {{"STOKES_environment", {{"spectrum", 1.0}, {"radiance", 0.0}}},
                       {"KHR_lights_punctual", {{"lights", json::array({{{"type", "directional"}, {"intensity", 500.0}}})}}}};
  doc["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", kYfov}, {"aspectRatio", double(kW) / kH}, {"znear", 0.01}}}}});
  doc["materials"] = json::array({{{"pbrMetallicRoughness", grey}, {"normalTexture", {{"index", 0}, {"scale", kScale}}}},
                                  {{"pbrMetallicRoughness", grey}}});
  doc["images"] = json::array({{{"uri", "tilt.png"}}});
  doc["samplers"] = json::array({{{"magFilter", 9728}, {"minFilter", 9728}}});
  doc["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
  return g.write(dir, doc);
}

RenderSettings settings() {
  RenderSettings rs;
  rs.width = kW;
  rs.height = kH;
  rs.max_depth = 1;
  rs.seed = 7;
  return rs;
}

// The ray through the image point (px, py) (pixels from the top-left) meets z = 0 here.
glm::vec2 plane_point(double px, double py) {
  const double t = std::tan(0.5 * kYfov);
  return glm::vec2(float(kDistance * (2.0 * px / kW - 1.0) * t * kW / kH), float(kDistance * (1.0 - 2.0 * py / kH) * t));
}

// A region of the plane z = 0: [xl, xr] × [yb, yt].
struct Region {
  float xl, xr, yb, yt;
};

// Per pass (rs.seed, one sample per pixel each), the mean luminance Y of the pixels whose
// footprint on z = 0 lies inside each region: [region][pass]. The passes are independent;
// pixels of one pass are not quite (their wavelengths are drawn alike), so the errors come
// from the pass-to-pass scatter.
std::vector<std::vector<double>> region_means_per_pass(const Scene& scene, const RenderSettings& rs, int passes,
                                                       const std::vector<Region>& regions) {
  std::vector<std::vector<size_t>> pixels(regions.size());
  for (int py = 0; py < kH; ++py)
    for (int px = 0; px < kW; ++px) {
      const glm::vec2 a = plane_point(px, py), b = plane_point(px + 1, py + 1);
      const glm::vec2 lo = glm::min(a, b), hi = glm::max(a, b);
      for (size_t r = 0; r < regions.size(); ++r)
        if (lo.x > regions[r].xl && hi.x < regions[r].xr && lo.y > regions[r].yb && hi.y < regions[r].yt)
          pixels[r].push_back(size_t(py * kW + px));
    }
  Renderer pt(test_device(), scene, rs);
  std::vector<std::vector<double>> out(regions.size());
  std::vector<float> prev(size_t(kW) * kH * 3, 0.0f);
  for (int p = 1; p <= passes; ++p) {
    pt.render_pass();
    const FilmImage f = pt.film();  // the running average over p passes: this pass's value
    for (size_t r = 0; r < regions.size(); ++r) {
      double sum = 0.0;
      for (size_t i : pixels[r]) sum += double(f.xyz[i * 3 + 1]) * p - double(prev[i * 3 + 1]) * (p - 1);
      out[r].push_back(pixels[r].empty() ? 0.0 : sum / double(pixels[r].size()));
    }
    prev = f.xyz;
  }
  return out;
}

// The mirrored plane (x in [-3.3, 1.1], the seam at -1.1) under the tilt, and an unmapped
// plane beside it (x in [1.3, 3.3]): the left half reflects the unmapped plane's radiance
// times n · L / (z · L) with n the tilt in the frame (+x, +y, +z), the right half with n in
// (-x, +y, +z), the tilt mirrored in x as the UVs are: per pass, half - ratio × unmapped has
// mean 0 within 3 standard errors (of 16 passes).
TEST(TangentSpaceRender, AMirroredUvIslandShadesAsTheGeometryImplies) {
  Mesh plain = plane(1.3f, 3.3f, -1, 1);
  plain.mapped = false;
  const Scene scene = load_gltf(write_scene(temp_dir() / "mirrored", {mirrored_plane(-3.3f, -1.1f, 1.1f), plain}));
  for (const std::string& w : scene.warnings) ADD_FAILURE() << w;
  const int passes = 16;
  const std::vector<std::vector<double>> y = region_means_per_pass(
      scene, settings(), passes, {{1.35f, 3.25f, -0.95f, 0.95f}, {-3.25f, -1.15f, -0.95f, 0.95f}, {-1.05f, 1.05f, -0.95f, 0.95f}});
  const glm::dvec3 z(0, 0, 1);
  const double k_left = glm::dot(tilt_normal({1, 0, 0}, {0, 1, 0}, z), kToLight) / kToLight.z;
  const double k_right = glm::dot(tilt_normal({-1, 0, 0}, {0, 1, 0}, z), kToLight) / kToLight.z;
  ASSERT_GT(std::fabs(k_left - k_right), 0.1);  // (the test tells them apart)
  ASSERT_GT(region_estimate(y[0]).mean, 0.0);
  for (int h = 0; h < 2; ++h) {
    const double k = h == 0 ? k_left : k_right;
    std::vector<double> d;
    for (int p = 0; p < passes; ++p) d.push_back(y[size_t(1 + h)][size_t(p)] - k * y[0][size_t(p)]);
    const RegionEstimate e = region_estimate(d), half = region_estimate(y[size_t(1 + h)]);
    EXPECT_NEAR(e.mean, 0.0, 3 * e.se) << (h == 0 ? "left (unmirrored)" : "right (mirrored)") << " half: " << half.mean
                                       << " against " << k << " × " << region_estimate(y[0]).mean;
  }
}

// A curved sheet (z = 0.3 cos(x) sin(y / 2)), a grid of 8 × 4 quads mirrored in u at x = 0,
// its normals the surface's: written once without TANGENT and once with the tangents generated
// for it (on the split mesh) as TANGENT. The loaded scenes have the same vertices, triangles
// and tangents, and render the same image.
TEST(TangentSpaceRender, SuppliedTangentsFromTheGeneratedFrameRenderAsGeneratedOnes) {
  Mesh m;
  const int nx = 8, ny = 4;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const float x = -3.0f + 6.0f * i / nx, y = -1.0f + 2.0f * j / ny;
      m.p.push_back({x, y, 0.3f * std::cos(x) * std::sin(0.5f * y)});
      const glm::vec3 dx(1, 0, -0.3f * std::sin(x) * std::sin(0.5f * y)), dy(0, 1, 0.15f * std::cos(x) * std::cos(0.5f * y));
      m.n.push_back(glm::normalize(glm::cross(dx, dy)));
      m.uv.push_back({std::fabs(x) / 3.0f, 0.5f * (1.0f - y) + 0.05f * x * y});
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const uint32_t a = uint32_t(j * (nx + 1) + i), b = a + 1, c = a + nx + 2, d = a + nx + 1;
      m.tris.push_back({a, b, c});
      m.tris.push_back({a, c, d});
    }
  const Scene generated = load_gltf(write_scene(temp_dir() / "generated", {m}));
  // the tangents of the mesh as loaded (its first vertices; the split's copies follow them)
  const size_t nv = m.p.size();
  ASSERT_GE(generated.positions.size(), nv);
  const GeneratedTangents g =
      generate_tangents(generated.positions.data(), generated.normals.data(), generated.texcoords.data(), nv, m.tris);
  ASSERT_EQ(g.copies.size(), size_t(ny + 1));  // the seam column
  Mesh split;
  split.p.assign(generated.positions.begin(), generated.positions.begin() + std::ptrdiff_t(nv));
  split.n.assign(generated.normals.begin(), generated.normals.begin() + std::ptrdiff_t(nv));
  split.uv.assign(generated.texcoords.begin(), generated.texcoords.begin() + std::ptrdiff_t(nv));
  for (uint32_t v : g.copies) split.p.push_back(split.p[v]), split.n.push_back(split.n[v]), split.uv.push_back(split.uv[v]);
  split.tris = g.triangles;
  split.tangent = g.tangents;
  const Scene supplied = load_gltf(write_scene(temp_dir() / "supplied", {split}));
  for (const Scene* s : {&generated, &supplied})
    for (const std::string& w : s->warnings) ADD_FAILURE() << w;
  ASSERT_EQ(generated.positions, supplied.positions);
  ASSERT_EQ(generated.normals, supplied.normals);
  ASSERT_EQ(generated.texcoords, supplied.texcoords);
  ASSERT_EQ(generated.triangles.size(), supplied.triangles.size());
  for (size_t i = 0; i < generated.triangles.size(); ++i) ASSERT_EQ(generated.triangles[i].v, supplied.triangles[i].v) << i;
  const std::vector<float> tg = build_texture_tables(generated).tangents, ts = build_texture_tables(supplied).tangents;
  ASSERT_EQ(tg.size(), ts.size());
  for (const Triangle& t : generated.triangles)  // (normal_map takes the first corner's w)
    EXPECT_TRUE(tg[t.v[0] * 4 + 3] == tg[t.v[1] * 4 + 3] && tg[t.v[0] * 4 + 3] == tg[t.v[2] * 4 + 3]);
  for (size_t i = 0; i < tg.size(); ++i) EXPECT_NEAR(tg[i], ts[i], 1e-7) << "vertex " << i / 4 << ", component " << i % 4;
  const PassStats a = render_passes(generated, settings(), 2), b = render_passes(supplied, settings(), 2);
  ASSERT_EQ(a.xyz_mean.size(), b.xyz_mean.size());
  double peak = 0.0, diff = 0.0;
  for (size_t i = 0; i < a.xyz_mean.size(); ++i)
    peak = std::max(peak, a.xyz_mean[i]), diff = std::max(diff, std::fabs(a.xyz_mean[i] - b.xyz_mean[i]));
  ASSERT_GT(peak, 0.0);
  EXPECT_LE(diff, 1e-6 * peak) << "the largest difference of a pixel's XYZ, relative to the brightest";
}

// The same mesh under a node that turns, mirrors (det < 0) and scales it uniformly: the
// tangents generated in world space are the file's object-space ones (generated on the mesh
// as written, given as TANGENT) carried into world space, w flipped by the mirror. The UVs
// fold inside a column of triangles (u = 0.7 |x + 0.25|), which makes half of them
// degenerate: where their corners alone meet a vertex's orientation, they take the
// direction of its other one, which turns with the mesh (not an arbitrary one, which does not).
TEST(TangentSpace, WorldSpaceTangentsUnderATurnedMirroredScaledNodeAreTheObjectSpaceOnes) {
  Mesh m;
  const int nx = 6, ny = 3;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const float x = -1.5f + 3.0f * i / nx, y = -1.0f + 2.0f * j / ny;
      m.p.push_back({x, y, 0.4f * std::sin(x) * std::cos(y)});
      const glm::vec3 dx(1, 0, 0.4f * std::cos(x) * std::cos(y)), dy(0, 1, -0.4f * std::sin(x) * std::sin(y));
      m.n.push_back(glm::normalize(glm::cross(dx, dy)));
      m.uv.push_back({std::fabs(x + 0.25f) * 0.7f, 0.5f * (1.0f - y) + 0.1f * x * x});
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const uint32_t a = uint32_t(j * (nx + 1) + i), b = a + 1, c = a + nx + 2, d = a + nx + 1;
      m.tris.push_back({a, b, c});
      m.tris.push_back({a, c, d});
    }
  const GeneratedTangents g = generate(m);
  ASSERT_FALSE(g.copies.empty());
  Mesh split = m;
  for (uint32_t v : g.copies) split.p.push_back(m.p[v]), split.n.push_back(m.n[v]), split.uv.push_back(m.uv[v]);
  split.tris = g.triangles;
  split.tangent = g.tangents;
  const double c = std::cos(0.6), sn = std::sin(0.6);  // 0.6 rad about z, then x mirrored, times 1.7
  const json node = {{"matrix", {-1.7 * c, 1.7 * sn, 0, 0, 1.7 * sn, 1.7 * c, 0, 0, 0, 0, 1.7, 0, 0.3, -0.2, 0.1, 1}}};
  Mesh bare = split;
  bare.tangent.clear();
  const Scene given = load_gltf(write_scene(temp_dir() / "node_given", {split}, node));
  const Scene generated = load_gltf(write_scene(temp_dir() / "node_generated", {bare}, node));
  ASSERT_EQ(given.positions.size(), split.p.size());
  ASSERT_EQ(generated.positions.size(), split.p.size());  // (already split: nothing more to split)
  for (size_t v = 0; v < split.p.size(); ++v) {
    const glm::vec4 a = given.tangents[v], b = generated.tangents[v];
    EXPECT_EQ(a.w, -split.tangent[v].w) << "vertex " << v;
    EXPECT_EQ(b.w, a.w) << "vertex " << v;
    EXPECT_NEAR(glm::length(glm::vec3(a) - glm::vec3(b)), 0.0, 1e-5) << "vertex " << v;
  }
}

}  // namespace
}  // namespace stokes

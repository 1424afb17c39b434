#pragma once
// Tangents for normal maps where a mesh has no TANGENT: MikkTSpace's frame, as glTF 2.0
// specifies (docs/scene-format.md, "Normal maps"), implemented here from the algorithm's
// description.
//
// Per triangle, the tangent is dp/ds of its texture parameterisation (s = u, t = -v: glTF's
// v points down, MikkTSpace's up) and its orientation the sign of the signed texture area;
// a triangle of zero texture area (or a non-finite one) is degenerate and takes the
// orientation its neighbours have at its corners. Per corner, the triangle's tangent is
// projected onto the plane ⊥ the corner's normal, normalised, and summed with the weight of
// the corner's angle over the corners that share the vertex (welded: vertices with the same
// position, normal and texture coordinates are one) AND the orientation; the sum, made
// orthogonal to the normal again and normalised, is the tangent of every such corner, w its
// orientation (+1, or -1 on a mirrored UV island: B = w N × T). Degenerate corners add
// nothing; where they alone meet at a vertex, they take the direction of the vertex's other
// orientation, and where it has none, any one orthogonal to its normal.
//
// One tangent per vertex is what the device stores, so a vertex that triangles of both
// orientations share is split: the corners of the mirrored ones (w = -1) get a copy of it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace stokes {

struct GeneratedTangents {
  // per vertex (the mesh's, then the copies): xyz the unit tangent (orthogonal to the
  // vertex normal), w = ±1; (0, 0, 0, 0) for a vertex no triangle uses
  std::vector<glm::vec4> tangents;
  // vertex (vertex_count + k) is a copy of vertex copies[k], made for the mirrored corners
  std::vector<uint32_t> copies;
  // the triangles, their mirrored corners at the copies
  std::vector<std::array<uint32_t, 3>> triangles;
};

// The tangents of `triangles` (indices < vertex_count; others are left out) over the
// per-vertex positions, unit normals and texture coordinates (glTF's: v down).
GeneratedTangents generate_tangents(const glm::vec3* positions, const glm::vec3* normals, const glm::vec2* texcoords,
                                    size_t vertex_count, const std::vector<std::array<uint32_t, 3>>& triangles);

// The scene's triangles that need generated tangents: those of materials with a normal
// texture that have a vertex without a given tangent (Scene::tangents' w = 0, or none). The
// texture coordinates are those of the material's normal-map set (TEXCOORD_1 where it asks
// for it and the scene has it).
struct SceneTangentInput {
  std::vector<uint32_t> triangles;  // indices into Scene::triangles
  std::vector<glm::vec2> texcoords;  // per vertex, where the triangles mix the sets; else empty
  const std::vector<glm::vec2>* set = nullptr;  // the set all triangles use (or texcoords)
};
SceneTangentInput scene_tangent_input(const Scene& scene);

// What add_generated_tangents did, for reports.
struct TangentStats {
  size_t triangles = 0;  // triangles whose tangents were generated
  size_t copies = 0;     // vertices split (copied for mirrored corners)
};

// Generates the tangents of scene_tangent_input(scene) into Scene::tangents (sized to the
// vertices, w = 0 where none is needed), the vertices it splits appended to every
// per-vertex array (positions, normals, texcoords, texcoords1, colors, tangents) and the
// mirrored triangles' indices moved to them. Vertices with a given tangent keep it. Throws
// InputError (naming scene.source) when the copies would pass 2^32 vertices.
TangentStats add_generated_tangents(Scene& scene);

}  // namespace stokes

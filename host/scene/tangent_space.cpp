#include "scene/tangent_space.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>

#include "common/error.h"

namespace stokes {
namespace {

// A float's bits for exact comparison, -0 as +0 (they compare equal as numbers).
uint32_t key_bits(float f) {
  if (f == 0.0f) return 0u;
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

// A unit vector orthogonal to the unit vector n.
glm::dvec3 any_orthogonal(const glm::dvec3& n) {
  const glm::dvec3 a = std::fabs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(a - n * glm::dot(n, a));
}

bool usable(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// v made orthogonal to the unit vector n and normalised; false when nothing is left.
bool project_normalise(const glm::dvec3& n, glm::dvec3* v) {
  const glm::dvec3 t = *v - n * glm::dot(n, *v);
  const double l = glm::length(t);
  if (!(l > 1e-12 * std::max(1.0, glm::length(*v))) || !std::isfinite(l)) return false;
  *v = t / l;
  return true;
}

}  // namespace

GeneratedTangents generate_tangents(const glm::vec3* positions, const glm::vec3* normals, const glm::vec2* texcoords,
                                    size_t vertex_count, const std::vector<std::array<uint32_t, 3>>& triangles) {
  GeneratedTangents out;
  out.triangles.reserve(triangles.size());
  for (const auto& t : triangles)
    if (t[0] < vertex_count && t[1] < vertex_count && t[2] < vertex_count) out.triangles.push_back(t);
  const std::vector<std::array<uint32_t, 3>>& tris = out.triangles;
  const size_t nt = tris.size();

  // The vertex normal as a unit vector (the face normal where it is not one).
  auto vertex_normal = [&](uint32_t v, const glm::dvec3& face) {
    const glm::dvec3 n(normals[v]);
    const double l = glm::length(n);
    return l > 1e-12 && std::isfinite(l) ? n / l : face;
  };

  // ---- welding: the used vertices sorted by (position, normal, texture coordinates); equal
  // runs are one vertex (weld id)
  constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> weld(vertex_count, kNone);
  std::vector<uint32_t> order;
  for (const auto& t : tris)
    for (uint32_t v : t)
      if (weld[v] == kNone) weld[v] = 0, order.push_back(v);
  // (component by component, stopping at the first that differs: most differ in x)
  auto component = [&](uint32_t v, int c) {
    return key_bits(c < 3 ? positions[v][c] : c < 6 ? normals[v][c - 3] : texcoords[v][c - 6]);
  };
  auto compare = [&](uint32_t a, uint32_t b) {
    for (int c = 0; c < 8; ++c) {
      const uint32_t ka = component(a, c), kb = component(b, c);
      if (ka != kb) return ka < kb ? -1 : 1;
    }
    return 0;
  };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const int c = compare(a, b);
    return c != 0 ? c < 0 : a < b;
  });
  uint32_t welds = 0;
  std::vector<uint32_t> representative;  // per weld: a vertex of it
  for (size_t i = 0; i < order.size(); ++i) {
    if (i == 0 || compare(order[i], order[i - 1]) != 0) representative.push_back(order[i]), ++welds;
    weld[order[i]] = welds - 1;
  }
  {  // renumbered in the order the triangles first use them, for locality of what follows
    std::vector<uint32_t> renumber(welds, kNone), rep(welds);
    uint32_t next = 0;
    for (const auto& t : tris)
      for (uint32_t v : t)
        if (renumber[weld[v]] == kNone) rep[next] = representative[weld[v]], renumber[weld[v]] = next++;
    for (uint32_t v : order) weld[v] = renumber[weld[v]];
    representative.swap(rep);
  }
  std::vector<uint32_t>().swap(order);

  // ---- per triangle: its face normal, tangent dp/ds (s = u, t = -v) and orientation
  struct Frame {
    glm::dvec3 face, tangent;
    int orientation;  // +1, -1; 0: degenerate in texture space
  };
  auto frame = [&](const std::array<uint32_t, 3>& t) {
    Frame f;
    const glm::dvec3 p0(positions[t[0]]), e1 = glm::dvec3(positions[t[1]]) - p0, e2 = glm::dvec3(positions[t[2]]) - p0;
    const glm::dvec3 c = glm::cross(e1, e2);
    const double cl = glm::length(c);
    f.face = cl > 0.0 && std::isfinite(cl) ? c / cl : glm::dvec3(0.0, 0.0, 1.0);
    const glm::dvec2 q0(texcoords[t[0]].x, -double(texcoords[t[0]].y));
    const glm::dvec2 d1 = glm::dvec2(texcoords[t[1]].x, -double(texcoords[t[1]].y)) - q0;
    const glm::dvec2 d2 = glm::dvec2(texcoords[t[2]].x, -double(texcoords[t[2]].y)) - q0;
    const double area = d1.x * d2.y - d2.x * d1.y;  // twice the signed texture area
    f.tangent = (e1 * d2.y - e2 * d1.y) / area;
    f.orientation = area != 0.0 && std::isfinite(area) && usable(f.tangent) && glm::length(f.tangent) > 0.0
                        ? (area > 0.0 ? 1 : -1)
                        : 0;
    return f;
  };

  // ---- orientations: the non-degenerate triangles' at each weld, then the degenerate ones
  // take the one their corners' welds have most (+1 on a tie or where they have none)
  std::vector<int8_t> orientation(nt);
  std::vector<uint8_t> present(welds, 0);  // bit 0: +1, bit 1: -1
  for (size_t i = 0; i < nt; ++i) {
    orientation[i] = int8_t(frame(tris[i]).orientation);
    if (orientation[i] != 0)
      for (uint32_t v : tris[i]) present[weld[v]] |= orientation[i] > 0 ? 1 : 2;
  }
  std::vector<bool> degenerate(nt, false);
  for (size_t i = 0; i < nt; ++i) {
    if (orientation[i] != 0) continue;
    degenerate[i] = true;
    int score = 0;
    for (uint32_t v : tris[i]) score += (present[weld[v]] & 1) - ((present[weld[v]] >> 1) & 1);
    orientation[i] = int8_t(score >= 0 ? 1 : -1);
  }
  std::vector<uint8_t>().swap(present);

  // ---- accumulation per (weld, orientation): the corners' projected unit tangents weighted
  // by the corners' angles (with a floor, so that a lone sliver corner still counts)
  std::vector<glm::dvec3> sum(size_t(welds) * 2, glm::dvec3(0.0));
  for (size_t i = 0; i < nt; ++i) {
    if (degenerate[i]) continue;
    const Frame f = frame(tris[i]);
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = tris[i][size_t(k)];
      const glm::dvec3 n = vertex_normal(v, f.face);
      glm::dvec3 t = f.tangent;
      if (!project_normalise(n, &t)) continue;
      glm::dvec3 a = glm::dvec3(positions[tris[i][size_t((k + 1) % 3)]]) - glm::dvec3(positions[v]);
      glm::dvec3 b = glm::dvec3(positions[tris[i][size_t((k + 2) % 3)]]) - glm::dvec3(positions[v]);
      a -= n * glm::dot(n, a);
      b -= n * glm::dot(n, b);
      double angle = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
      if (!std::isfinite(angle)) angle = 0.0;
      sum[size_t(weld[v]) * 2 + (orientation[i] < 0 ? 1 : 0)] += (angle + 1e-7) * t;
    }
  }

  // ---- the split: a vertex that corners of both orientations share gets a copy for the
  // mirrored (-1) ones
  std::vector<uint8_t> used(vertex_count, 0);  // bit 0: +1, bit 1: -1
  for (size_t i = 0; i < nt; ++i)
    for (uint32_t v : tris[i]) used[v] |= orientation[i] > 0 ? 1 : 2;
  std::vector<uint32_t> copy_of(vertex_count, kNone);
  for (size_t v = 0; v < vertex_count; ++v)
    if (used[v] == 3) copy_of[v] = uint32_t(vertex_count + out.copies.size()), out.copies.push_back(uint32_t(v));
  for (size_t i = 0; i < nt; ++i)
    if (orientation[i] < 0)
      for (uint32_t& v : out.triangles[i])
        if (copy_of[v] != kNone) v = copy_of[v];

  // ---- the tangents: each group's sum, orthogonal to the normal, normalised; a group that
  // has none (degenerate corners alone) takes the other orientation's at the vertex, and
  // else any direction orthogonal to the normal
  auto group_tangent = [&](uint32_t w, int o) {
    const uint32_t r = representative[w];
    glm::dvec3 n(normals[r]);
    const double l = glm::length(n);
    n = l > 1e-12 && std::isfinite(l) ? n / l : glm::dvec3(0.0, 0.0, 1.0);
    glm::dvec3 t = sum[size_t(w) * 2 + (o < 0 ? 1 : 0)];
    if (!project_normalise(n, &t)) {
      t = sum[size_t(w) * 2 + (o < 0 ? 0 : 1)];
      if (!project_normalise(n, &t)) t = any_orthogonal(n);
    }
    return glm::vec4(glm::vec3(t), float(o));
  };
  out.tangents.assign(vertex_count + out.copies.size(), glm::vec4(0.0f));
  for (size_t v = 0; v < vertex_count; ++v) {
    if (used[v] == 0) continue;
    out.tangents[v] = group_tangent(weld[v], used[v] & 1 ? 1 : -1);
    if (copy_of[v] != kNone) out.tangents[copy_of[v]] = group_tangent(weld[v], -1);
  }
  return out;
}

SceneTangentInput scene_tangent_input(const Scene& scene) {
  SceneTangentInput in;
  const size_t nv = scene.positions.size();
  if (scene.normals.size() < nv || scene.texcoords.size() < nv) return in;
  const bool have1 = scene.texcoords1.size() >= nv;
  auto given = [&](uint32_t v) { return v < scene.tangents.size() && scene.tangents[v].w != 0.0f; };
  bool set0 = false, set1 = false;
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& tr = scene.triangles[i];
    if (tr.material >= scene.materials.size()) continue;
    const Material& m = scene.materials[tr.material];
    if (m.normal_texture < 0 || size_t(m.normal_texture) >= scene.textures.size()) continue;
    if (given(tr.v[0]) && given(tr.v[1]) && given(tr.v[2])) continue;
    in.triangles.push_back(uint32_t(i));
    (m.normal_sampling.texcoord == 1 && have1 ? set1 : set0) = true;
  }
  in.set = set1 ? &scene.texcoords1 : &scene.texcoords;
  if (set0 && set1) {  // (a vertex in triangles of both sets takes its first triangle's)
    in.texcoords.assign(nv, glm::vec2(0.0f));
    std::vector<bool> done(nv, false);
    for (uint32_t i : in.triangles) {
      const Triangle& tr = scene.triangles[i];
      const std::vector<glm::vec2>& tc =
          scene.materials[tr.material].normal_sampling.texcoord == 1 ? scene.texcoords1 : scene.texcoords;
      for (uint32_t v : tr.v)
        if (!done[v]) in.texcoords[v] = tc[v], done[v] = true;
    }
    in.set = &in.texcoords;
  }
  return in;
}

TangentStats add_generated_tangents(Scene& scene) {
  TangentStats st;
  SceneTangentInput in = scene_tangent_input(scene);
  if (in.triangles.empty()) return st;
  const size_t nv = scene.positions.size();
  std::vector<std::array<uint32_t, 3>> tris;
  tris.reserve(in.triangles.size());
  for (uint32_t i : in.triangles) tris.push_back(scene.triangles[i].v);
  GeneratedTangents g = generate_tangents(scene.positions.data(), scene.normals.data(), in.set->data(), nv, tris);
  std::vector<std::array<uint32_t, 3>>().swap(tris);
  std::vector<glm::vec2>().swap(in.texcoords);
  if (g.triangles.size() != in.triangles.size())  // (indices out of range: the loader refuses those)
    throw InputError(scene.source + ": a normal-mapped triangle has a vertex index out of range");
  if (nv + g.copies.size() > size_t(std::numeric_limits<uint32_t>::max()))
    throw InputError(scene.source + ": the scene has more than 2^32 vertices once the vertices that mirrored UV "
                     "islands share are split for their tangents");
  // the copies, in every per-vertex array that has its vertices
  auto append = [&](auto& a) {
    if (a.size() < nv) return;
    a.reserve(nv + g.copies.size());
    for (uint32_t v : g.copies) a.push_back(a[v]);
  };
  append(scene.positions);
  append(scene.normals);
  append(scene.texcoords);
  append(scene.texcoords1);
  append(scene.colors);
  if (scene.tangents.size() < nv) scene.tangents.resize(nv, glm::vec4(0.0f));
  append(scene.tangents);
  for (size_t k = 0; k < in.triangles.size(); ++k) {
    Triangle& tr = scene.triangles[in.triangles[k]];
    tr.v = g.triangles[k];
    for (uint32_t v : tr.v)
      if (scene.tangents[v].w == 0.0f) scene.tangents[v] = g.tangents[v];
  }
  st.triangles = in.triangles.size();
  st.copies = g.copies.size();
  return st;
}

}  // namespace stokes

#pragma once
// Bounding volume hierarchy for the kernels: a binned-SAH binary tree built on the host
// (subtrees in parallel), collapsed into the 8-wide node layout and the 4-triangle packs
// documented in kernels/shared/bvh_layout.h. The kernels read `nodes` and `packs` as is.
#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace stokes {

struct BvhBuildOptions {
  int bins = 16;                   // SAH bins per axis
  int max_leaf_triangles = 8;      // a leaf holds at most this many (<= 4 packs of 4)
  float traversal_cost = 1.0f;     // SAH cost of visiting a node, relative to
  float pack_cost = 1.0f;          //   intersecting one 4-triangle pack
  unsigned threads = 0;            // 0: all hardware threads
};

struct BvhStats {
  size_t input_triangles = 0;
  size_t degenerate_dropped = 0;  // zero-area or non-finite triangles left out
  size_t binary_nodes = 0;
  size_t wide_nodes = 0;
  size_t leaves = 0;
  size_t packs = 0;
  double pack_fill = 0.0;  // used lanes / all lanes
  int binary_depth = 0;    // levels of the binary tree below its root on the longest path
                           // (at most 48 + log2(triangles): bvh_build.cpp, kMaxSahDepth)
  int wide_depth = 0;      // levels of wide nodes on the longest path
  int stack_size = 0;      // traversal stack entries the kernels need for this tree
  double sah_cost = 0.0;   // SAH cost of the wide tree (root area = 1)
  double build_ms = 0.0;
  unsigned threads = 1;
};

struct Bvh {
  std::vector<float> nodes;  // BVH_NODE_FLOATS per node, root first
  std::vector<float> packs;  // BVH_PACK_FLOATS per pack
  BvhStats stats;
};

// The most triangles a BVH holds: a leaf reference stores its first pack in 29 bits.
constexpr size_t kMaxBvhTriangles = size_t(1) << 29;  // packs <= triangles

// Triangles with a non-finite vertex, zero area or so thin that their normal is noise are
// left out (BvhStats::degenerate_dropped); nothing the positions hold (NaN, ±inf, values
// near ±FLT_MAX, centroids closer than the binning can divide) makes the build fail or the
// tree deeper than BvhStats::binary_depth says. Throws InputError when a triangle refers
// to a vertex beyond `positions` or there are more than kMaxBvhTriangles.
Bvh build_bvh(const std::vector<glm::vec3>& positions, const std::vector<Triangle>& triangles,
              const BvhBuildOptions& options = {});

}  // namespace stokes

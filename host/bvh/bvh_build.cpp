#include "bvh/bvh.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <future>
#include <limits>
#include <thread>

#include "common/error.h"
#include "kernels/shared/bvh_layout.h"

namespace stokes {
namespace {

struct Box {
  glm::vec3 lo{std::numeric_limits<float>::infinity()};
  glm::vec3 hi{-std::numeric_limits<float>::infinity()};
  void grow(const glm::vec3& p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
  void grow(const Box& b) { lo = glm::min(lo, b.lo); hi = glm::max(hi, b.hi); }
  bool empty() const { return lo.x > hi.x; }
  float area() const {
    if (empty()) return 0.0f;
    glm::vec3 e = hi - lo;
    return 2.0f * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
};

struct Ref {  // one triangle during the build
  Box box;
  glm::vec3 centroid;
  uint32_t prim;
};

struct BinaryNode {
  Box box;
  int left = -1, right = -1;  // children (interior), -1 for a leaf
  uint32_t first = 0, count = 0;  // leaf range in the ref array
};

int packs_for(uint32_t n) { return (int)((n + BVH_PACK_WIDTH - 1) / BVH_PACK_WIDTH); }

// The binning of one axis of a node's centroid bounds [lo, hi]: bin = (m·c − m·lo)·scale,
// one function for the split search and the partition (bin_index). m is 1 unless hi − lo
// overflows (coordinates near ±FLT_MAX), then ½, so that the extent is finite; an extent so
// small that nb / extent overflows (centroids closer than ~1e-37) cannot be divided into
// bins: the axis is not usable, like an axis of equal centroids.
struct AxisBins {
  float m = 1.0f, lo = 0.0f, scale = 0.0f;
  bool usable = false;
};

AxisBins axis_bins(float lo, float hi, int nb) {
  AxisBins a;
  if (!(hi > lo)) return a;  // equal centroids (or NaN): nothing to split along this axis
  float extent = hi - lo;
  if (!std::isfinite(extent)) {
    a.m = 0.5f;
    extent = 0.5f * hi - 0.5f * lo;
  }
  const float scale = (float)nb / extent;
  if (!std::isfinite(scale) || !(extent > 0.0f)) return a;
  a.lo = a.m * lo;
  a.scale = scale;
  a.usable = true;
  return a;
}

// The bin of centroid coordinate c, clamped to 0 .. nb − 1 whatever c is (a NaN goes to bin
// 0: the comparisons are false, and no float is converted to int outside its range).
int bin_index(float c, const AxisBins& a, int nb) {
  const float x = (a.m * c - a.lo) * a.scale;
  if (!(x > 0.0f)) return 0;
  if (!(x < (float)(nb - 1))) return nb - 1;
  return (int)x;
}

// Binary levels split by the SAH at most; deeper, a node is split at the median of its
// centroids along their widest axis, which halves it, so that a tree is at most
// kMaxSahDepth + log2(triangles) levels deep whatever the input (the traversal stack and
// the recursion of the build grow with the depth). Real scenes stay far below it (the
// committed ones at most 22 levels), and their trees are what the SAH alone builds.
constexpr int kMaxSahDepth = 48;

class BinaryBuilder {
 public:
  BinaryBuilder(std::vector<Ref>& refs, const BvhBuildOptions& o, unsigned threads)
      : refs_(refs), opt_(o), threads_(threads) {}

  // Builds the subtree over refs_[first, first+count) into `out`; returns its index.
  int build(uint32_t first, uint32_t count, std::vector<BinaryNode>& out, int depth) {
    BinaryNode node;
    Box centroids;
    for (uint32_t i = first; i < first + count; ++i) {
      node.box.grow(refs_[i].box);
      centroids.grow(refs_[i].centroid);
    }
    node.first = first;
    node.count = count;
    const int index = (int)out.size();
    out.push_back(node);
    if (count <= 1) return index;

    const bool must_split = (int)count > opt_.max_leaf_triangles;
    uint32_t mid = 0;
    if (depth >= kMaxSahDepth) {
      if (!must_split) return index;
      mid = median_split(first, count, centroids);
    } else {
      const float leaf_cost = opt_.pack_cost * packs_for(count) * node.box.area();
      float split_cost = std::numeric_limits<float>::infinity();
      find_split(first, count, centroids, node.box.area(), &mid, &split_cost);
      if (!std::isfinite(split_cost) || (!must_split && leaf_cost <= split_cost)) {
        if (!must_split) return index;
        mid = first + count / 2;  // all centroids equal (or no valid split): split the list in half
        std::nth_element(refs_.begin() + first, refs_.begin() + mid, refs_.begin() + first + count,
                         [](const Ref& a, const Ref& b) { return a.prim < b.prim; });
      }
    }

    const uint32_t nl = mid - first, nr = count - nl;
    int left, right;
    if (count > 32768 && active_.fetch_add(1) + 1 <= (int)threads_) {
      std::vector<BinaryNode> left_nodes;
      auto future = std::async(std::launch::async, [&] { return build(first, nl, left_nodes, depth + 1); });
      std::vector<BinaryNode> right_nodes;
      int r = build(mid, nr, right_nodes, depth + 1);
      int l = future.get();
      active_.fetch_sub(1);
      left = append(out, left_nodes, l);
      right = append(out, right_nodes, r);
    } else {
      if (count > 32768) active_.fetch_sub(1);
      left = build(first, nl, out, depth + 1);
      right = build(mid, nr, out, depth + 1);
    }
    out[index].left = left;
    out[index].right = right;
    for (int d = max_depth_.load(); d < depth + 1 && !max_depth_.compare_exchange_weak(d, depth + 1);) {
    }
    return index;
  }

  int max_depth() const { return max_depth_.load(); }

 private:
  static int append(std::vector<BinaryNode>& out, const std::vector<BinaryNode>& sub, int root) {
    const int offset = (int)out.size();
    for (BinaryNode n : sub) {
      if (n.left >= 0) {
        n.left += offset;
        n.right += offset;
      }
      out.push_back(n);
    }
    return root + offset;
  }

  // Best binned-SAH split over all three axes; partitions refs_ accordingly.
  void find_split(uint32_t first, uint32_t count, const Box& centroids, float parent_area,
                  uint32_t* mid_out, float* cost_out) {
    const int nb = opt_.bins;
    float best_cost = std::numeric_limits<float>::infinity();
    int best_axis = -1, best_bin = -1;
    std::vector<Box> bin_box(nb);
    std::vector<uint32_t> bin_count(nb);
    std::vector<float> right_area(nb);
    std::vector<uint32_t> right_count(nb);
    for (int axis = 0; axis < 3; ++axis) {
      const AxisBins bins = axis_bins(centroids.lo[axis], centroids.hi[axis], nb);
      if (!bins.usable) continue;
      std::fill(bin_box.begin(), bin_box.end(), Box());
      std::fill(bin_count.begin(), bin_count.end(), 0u);
      for (uint32_t i = first; i < first + count; ++i) {
        const int b = bin_index(refs_[i].centroid[axis], bins, nb);
        bin_box[b].grow(refs_[i].box);
        bin_count[b]++;
      }
      Box acc;
      uint32_t n = 0;
      for (int b = nb - 1; b > 0; --b) {
        acc.grow(bin_box[b]);
        n += bin_count[b];
        right_area[b] = acc.area();
        right_count[b] = n;
      }
      acc = Box();
      n = 0;
      for (int b = 0; b < nb - 1; ++b) {
        acc.grow(bin_box[b]);
        n += bin_count[b];
        const uint32_t nr = right_count[b + 1];
        if (n == 0 || nr == 0) continue;
        const float cost = opt_.traversal_cost * parent_area +
                           opt_.pack_cost * (acc.area() * packs_for(n) + right_area[b + 1] * packs_for(nr));
        if (cost < best_cost) {
          best_cost = cost;
          best_axis = axis;
          best_bin = b;
        }
      }
    }
    *cost_out = best_cost;
    if (best_axis < 0) return;
    const AxisBins bins = axis_bins(centroids.lo[best_axis], centroids.hi[best_axis], nb);
    auto it = std::partition(refs_.begin() + first, refs_.begin() + first + count, [&](const Ref& r) {
      return bin_index(r.centroid[best_axis], bins, nb) <= best_bin;
    });
    *mid_out = (uint32_t)(it - refs_.begin());
  }

  // Splits refs_[first, first+count) at its median along the widest axis of the centroid
  // bounds, ties broken by triangle index (the split does not depend on the order the refs
  // are in); returns the start of the right half.
  uint32_t median_split(uint32_t first, uint32_t count, const Box& centroids) {
    const glm::vec3 e = 0.5f * centroids.hi - 0.5f * centroids.lo;  // (halves: finite)
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : e.y >= e.z ? 1 : 2;
    const uint32_t mid = first + count / 2;
    std::nth_element(refs_.begin() + first, refs_.begin() + mid, refs_.begin() + first + count,
                     [axis](const Ref& a, const Ref& b) {
                       const float ca = a.centroid[axis], cb = b.centroid[axis];
                       return ca < cb || (ca == cb && a.prim < b.prim);
                     });
    return mid;
  }

  std::vector<Ref>& refs_;
  const BvhBuildOptions& opt_;
  unsigned threads_;
  std::atomic<int> active_{1};
  std::atomic<int> max_depth_{0};
};

// Collapses the binary tree into 8-wide nodes and 4-triangle packs.
class WideWriter {
 public:
  WideWriter(const std::vector<BinaryNode>& bin, const std::vector<Ref>& refs,
             const std::vector<glm::vec3>& positions, const std::vector<Triangle>& triangles, Bvh& out,
             const BvhBuildOptions& opt)
      : bin_(bin), refs_(refs), pos_(positions), tris_(triangles), out_(out), opt_(opt) {}

  void write_root() {
    root_area_ = std::max(bin_[0].box.area(), 1e-30f);
    int depth = 0;
    write_node({0}, 1, &depth);
    out_.stats.wide_depth = depth;
  }

 private:
  // Writes one wide node whose children are the given binary subtrees (after expanding
  // them toward 8 children) and returns its index.
  int write_node(std::vector<int> children, int level, int* max_depth) {
    *max_depth = std::max(*max_depth, level);
    // open the largest interior child until there are 8 or only leaves remain
    while (children.size() < BVH_WIDTH) {
      int best = -1;
      float best_area = -1.0f;
      for (size_t i = 0; i < children.size(); ++i) {
        const BinaryNode& n = bin_[children[i]];
        if (n.left >= 0 && n.box.area() > best_area) {
          best_area = n.box.area();
          best = (int)i;
        }
      }
      if (best < 0) break;
      const BinaryNode& n = bin_[children[best]];
      children[best] = n.left;
      children.push_back(n.right);
    }
    const int index = (int)(out_.nodes.size() / BVH_NODE_FLOATS);
    out_.nodes.resize(out_.nodes.size() + BVH_NODE_FLOATS, 0.0f);
    out_.stats.wide_nodes++;
    Box node_box;
    for (int c : children) node_box.grow(bin_[c].box);
    out_.stats.sah_cost += opt_.traversal_cost * node_box.area() / root_area_;

    const float inf = std::numeric_limits<float>::infinity();
    for (int k = 0; k < BVH_WIDTH; ++k) {
      set(index, BVH_OFF_LO_X + k, inf);
      set(index, BVH_OFF_LO_Y + k, inf);
      set(index, BVH_OFF_LO_Z + k, inf);
      set(index, BVH_OFF_HI_X + k, -inf);
      set(index, BVH_OFF_HI_Y + k, -inf);
      set(index, BVH_OFF_HI_Z + k, -inf);
      set_int(index, BVH_OFF_CHILD + k, 0);
    }
    for (size_t k = 0; k < children.size(); ++k) {
      const BinaryNode& n = bin_[children[k]];
      if (n.count == 0) continue;  // an empty scene's root
      set(index, BVH_OFF_LO_X + k, n.box.lo.x);
      set(index, BVH_OFF_LO_Y + k, n.box.lo.y);
      set(index, BVH_OFF_LO_Z + k, n.box.lo.z);
      set(index, BVH_OFF_HI_X + k, n.box.hi.x);
      set(index, BVH_OFF_HI_Y + k, n.box.hi.y);
      set(index, BVH_OFF_HI_Z + k, n.box.hi.z);
      int ref;
      if (n.left >= 0) {
        ref = write_node({children[k]}, level + 1, max_depth);
      } else {
        ref = ~write_leaf(n);
      }
      set_int(index, BVH_OFF_CHILD + k, ref);
    }
    return index;
  }

  // Writes the packs of a binary leaf; returns the encoded leaf (before ~).
  int write_leaf(const BinaryNode& n) {
    const int first_pack = (int)(out_.packs.size() / BVH_PACK_FLOATS);
    const int count = packs_for(n.count);
    out_.stats.leaves++;
    out_.stats.sah_cost += opt_.pack_cost * count * n.box.area() / root_area_;
    for (int p = 0; p < count; ++p) {
      const size_t base = out_.packs.size();
      out_.packs.resize(base + BVH_PACK_FLOATS, 0.0f);
      out_.stats.packs++;
      for (int lane = 0; lane < BVH_PACK_WIDTH; ++lane) {
        const uint32_t r = n.first + p * BVH_PACK_WIDTH + lane;
        int32_t prim = -1;
        glm::vec3 v0(0.0f), e1(0.0f), e2(0.0f);
        if (r < n.first + n.count) {
          prim = (int32_t)refs_[r].prim;
          const Triangle& t = tris_[prim];
          v0 = pos_[t.v[0]];
          e1 = pos_[t.v[1]] - v0;
          e2 = pos_[t.v[2]] - v0;
          used_lanes_++;
        }
        float* f = &out_.packs[base];
        for (int a = 0; a < 3; ++a) {
          f[BVH_PACK_OFF_V0 + a * BVH_PACK_WIDTH + lane] = v0[a];
          f[BVH_PACK_OFF_E1 + a * BVH_PACK_WIDTH + lane] = e1[a];
          f[BVH_PACK_OFF_E2 + a * BVH_PACK_WIDTH + lane] = e2[a];
        }
        std::memcpy(&f[BVH_PACK_OFF_PRIM + lane], &prim, sizeof prim);
      }
    }
    return (first_pack << BVH_LEAF_COUNT_BITS) | (count - 1);
  }

  void set(int node, int off, float v) { out_.nodes[(size_t)node * BVH_NODE_FLOATS + off] = v; }
  void set_int(int node, int off, int32_t v) {
    std::memcpy(&out_.nodes[(size_t)node * BVH_NODE_FLOATS + off], &v, sizeof v);
  }

 public:
  size_t used_lanes_ = 0;

 private:
  const std::vector<BinaryNode>& bin_;
  const std::vector<Ref>& refs_;
  const std::vector<glm::vec3>& pos_;
  const std::vector<Triangle>& tris_;
  Bvh& out_;
  const BvhBuildOptions& opt_;
  float root_area_ = 1.0f;
};

bool degenerate(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  for (const glm::vec3& p : {a, b, c})
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return true;
  const glm::vec3 n = glm::cross(b - a, c - a);
  const float area2 = glm::dot(n, n);
  const float scale = std::max({glm::dot(b - a, b - a), glm::dot(c - a, c - a), glm::dot(c - b, c - b)});
  // zero area, or so thin that the normal is numerical noise
  return !(area2 > 1e-14f * scale * scale) || !std::isfinite(area2);
}

}  // namespace

Bvh build_bvh(const std::vector<glm::vec3>& positions, const std::vector<Triangle>& triangles,
              const BvhBuildOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  BvhBuildOptions opt = options;
  opt.max_leaf_triangles = std::clamp(opt.max_leaf_triangles, 1, BVH_PACK_WIDTH * BVH_LEAF_MAX_PACKS);
  opt.bins = std::clamp(opt.bins, 2, 256);
  unsigned threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());

  Bvh bvh;
  bvh.stats.input_triangles = triangles.size();
  bvh.stats.threads = threads;
  // a leaf reference holds its first pack in 29 bits (bvh_layout.h), a pack lane the
  // triangle as an int32
  if (triangles.size() > kMaxBvhTriangles)
    throw InputError("the scene has " + std::to_string(triangles.size()) + " triangles; the BVH holds at most " +
                     std::to_string(kMaxBvhTriangles));
  std::vector<Ref> refs;
  refs.reserve(triangles.size());
  for (uint32_t i = 0; i < triangles.size(); ++i) {
    const Triangle& t = triangles[i];
    for (uint32_t v : t.v)
      if (v >= positions.size())
        throw InputError("triangle " + std::to_string(i) + " refers to vertex " + std::to_string(v) +
                         " but there are only " + std::to_string(positions.size()) + " vertices");
    const glm::vec3 &a = positions[t.v[0]], &b = positions[t.v[1]], &c = positions[t.v[2]];
    if (degenerate(a, b, c)) {
      bvh.stats.degenerate_dropped++;
      continue;
    }
    Ref r;
    r.box.grow(a);
    r.box.grow(b);
    r.box.grow(c);
    r.centroid = 0.5f * r.box.lo + 0.5f * r.box.hi;  // = (lo + hi) / 2, which could overflow
    r.prim = i;
    refs.push_back(r);
  }

  std::vector<BinaryNode> binary;
  binary.reserve(refs.size() / 2 + 1);
  if (refs.empty()) {
    binary.push_back(BinaryNode());  // empty leaf: the root gets 8 empty slots
  } else {
    BinaryBuilder builder(refs, opt, threads);
    builder.build(0, (uint32_t)refs.size(), binary, 0);
    bvh.stats.binary_depth = builder.max_depth();
  }
  bvh.stats.binary_nodes = binary.size();

  WideWriter writer(binary, refs, positions, triangles, bvh, opt);
  writer.write_root();
  bvh.stats.pack_fill = bvh.stats.packs ? (double)writer.used_lanes_ / (bvh.stats.packs * BVH_PACK_WIDTH) : 0.0;
  // closest hit: each level pushes at most 8 entries and pops one
  bvh.stats.stack_size = std::max(BVH_MIN_STACK_SIZE, (BVH_WIDTH - 1) * bvh.stats.wide_depth + 2);
  bvh.stats.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return bvh;
}

}  // namespace stokes

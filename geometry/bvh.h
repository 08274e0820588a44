// Bounding volume hierarchy over boxes: binned-SAH build, flat 32-byte nodes, and iterative
// near-child-first traversal with a fixed stack. Used for top-level objects, mesh faces and the
// operands of large CSG nodes. Items are indices into the caller's own arrays.
#pragma once

#include "geometry/math.h"

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace solidray {

// What the builder may do; the defaults suit scenes of analytic objects and meshes alike.
struct BvhSettings {
  int bins = 12;             // SAH buckets along the widest centroid axis
  int max_leaf_items = 4;    // a node with this many items or fewer may become a leaf
  double node_cost = 1.0;    // relative cost of visiting a node (SAH traversal term)
  double item_cost = 1.0;    // relative cost of testing one item (SAH intersection term)
};

// One node, 32 bytes: float bounds rounded outwards; count == 0 marks an inner node whose left
// child follows it and whose right child is `index`; a leaf holds items[index .. index+count).
struct BvhNode {
  float lo[3];
  float hi[3];
  uint32_t index;
  uint16_t count;
  uint16_t axis;  // split axis of an inner node (its near child depends on the ray's sign there)
};
static_assert(sizeof(BvhNode) == 32);

// A built hierarchy. Empty when built from no boxes.
struct Bvh {
  std::vector<BvhNode> nodes;
  std::vector<int> items;
};

// Builds a hierarchy over finite boxes (item i has box boxes[i]); deterministic for equal input.
Bvh make_bvh(std::vector<Aabb> boxes, const BvhSettings& settings = {});

// A ray prepared for box tests: reciprocal direction and per-axis direction sign.
struct BvhRay {
  Vec3 origin{0.0};
  Vec3 inv_dir{0.0};
  int negative[3] = {0, 0, 0};
  int zero_axes = 0;  // bit a set: dir[a] == 0, the slab is all or nothing
};

// Prepares a ray for repeated box tests.
BvhRay make_bvh_ray(const Ray& ray);

// Conservative slab test: the parameter interval of the ray inside the box, clipped to [t0, t1].
// Padded by kSlabPad so that rounding never makes a ray miss a box it touches.
bool hit_box(const BvhRay& ray, const Aabb& box, double t0, double t1, double* t_enter = nullptr);

// The maximum stack depth of a traversal; trees are far shallower for any real input.
constexpr int kBvhStackSize = 64;

// Visits the leaves' items whose boxes the ray meets within [t_min, t_max], near child first.
// `visit(item, t_max)` may lower t_max (closest-hit) and returns true to stop (any-hit).
// Returns true when a visit asked to stop. `node_tests`, when given, counts the node boxes tested.
template <class Visit>
bool traverse_bvh(const Bvh& bvh, const BvhRay& ray, double t_min, double& t_max, Visit&& visit,
                  uint64_t* node_tests = nullptr);

// ---- implementation of the template ----

namespace detail {
// Slab test of a float node box; kept inline because it is the inner loop of every traversal.
inline bool hit_node(const BvhRay& r, const BvhNode& n, double t0, double t1) {
  // Doubles on purpose: the node's float bounds are exact in double, so the only rounding is that
  // of the slab arithmetic itself, which the padding covers even for far-away ray origins.
  constexpr double pad = 4.0 * std::numeric_limits<double>::epsilon();
  if (r.zero_axes == 0) {
    // The common case, without branches: the ray's signs pick each slab's near and far plane.
    for (int a = 0; a < 3; a++) {
      const bool neg = r.negative[a] != 0;
      double tn = (double(neg ? n.hi[a] : n.lo[a]) - r.origin[a]) * r.inv_dir[a];
      double tf = (double(neg ? n.lo[a] : n.hi[a]) - r.origin[a]) * r.inv_dir[a];
      tn -= std::abs(tn) * pad;
      tf += std::abs(tf) * pad;
      t0 = tn > t0 ? tn : t0;
      t1 = tf < t1 ? tf : t1;
    }
    return t0 <= t1;
  }
  for (int a = 0; a < 3; a++) {
    if (r.zero_axes & (1 << a)) {
      // Parallel to the slab: 0 * inf would give NaN exactly on a face, so decide directly.
      if (r.origin[a] < n.lo[a] || r.origin[a] > n.hi[a]) return false;
      continue;
    }
    double tn = (double(n.lo[a]) - r.origin[a]) * r.inv_dir[a];
    double tf = (double(n.hi[a]) - r.origin[a]) * r.inv_dir[a];
    if (tn > tf) std::swap(tn, tf);
    tn -= std::abs(tn) * pad;
    tf += std::abs(tf) * pad;
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return false;
  }
  return true;
}
}  // namespace detail

template <class Visit>
bool traverse_bvh(const Bvh& bvh, const BvhRay& ray, double t_min, double& t_max, Visit&& visit,
                  uint64_t* node_tests) {
  if (bvh.nodes.empty()) return false;
  uint32_t stack[kBvhStackSize];
  int top = 0;
  uint32_t node = 0;
  while (true) {
    const BvhNode& n = bvh.nodes[node];
    if (node_tests) ++*node_tests;
    if (detail::hit_node(ray, n, t_min, t_max)) {
      if (n.count > 0) {
        for (uint32_t i = n.index; i < n.index + n.count; i++)
          if (visit(bvh.items[i], t_max)) return true;
      } else {
        // Near child first: the left child holds the lower half along the split axis.
        const uint32_t left = node + 1, right = n.index;
        if (ray.negative[n.axis]) {
          stack[top++] = left;
          node = right;
        } else {
          stack[top++] = right;
          node = left;
        }
        continue;
      }
    }
    if (top == 0) return false;
    node = stack[--top];
  }
}

}  // namespace solidray

// Bounding volume hierarchy over boxes: binned-SAH build, 64-byte nodes that hold both children's
// boxes, and iterative nearest-child-first traversal with a fixed stack. Used for top-level
// objects, mesh faces and the operands of large CSG nodes. Items are indices into the caller's
// own arrays.
#pragma once

#include "geometry/math.h"

#include <cmath>
#include <cstdint>
#include <functional>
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

// A reference to a subtree: an inner node (count == 0, nodes[index]) or a leaf holding
// items[index .. index + count).
struct BvhChild {
  uint32_t index = 0;
  uint32_t count = 0;
};

// One inner node, 64 bytes (one cache line): the boxes of its two children, float bounds rounded
// outwards, and the children themselves. A traversal step reads one node and tests both boxes,
// so a child whose box the ray misses is never read.
struct BvhNode {
  float lo[2][3];
  float hi[2][3];
  BvhChild child[2];
};
static_assert(sizeof(BvhNode) == 64);

// A built hierarchy: the root's box and the root, which is a leaf when there are few items.
// Empty when built from no boxes.
struct Bvh {
  std::vector<BvhNode> nodes;
  std::vector<int> items;
  float lo[3] = {0.f, 0.f, 0.f};
  float hi[3] = {-1.f, -1.f, -1.f};
  BvhChild root;
};

// Builds a hierarchy over `count` finite boxes, item i's box being box_of(i) (asked once per item);
// deterministic for equal input.
Bvh make_bvh(int count, const std::function<Aabb(int)>& box_of, const BvhSettings& settings = {});
// The same over boxes[i].
Bvh make_bvh(const std::vector<Aabb>& boxes, const BvhSettings& settings = {});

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

// Visits the items of every leaf whose box holds point p (so every item whose box holds p).
template <class Visit>
void visit_bvh_point(const Bvh& bvh, const Vec3& p, Visit&& visit);

// ---- implementation of the template ----

namespace detail {
// Slab test of a float box: the entry parameter `t_enter` when the ray meets it within [t0, t1].
// Kept inline because it is the inner loop of every traversal.
inline bool hit_float_box(const BvhRay& r, const float lo[3], const float hi[3], double t0, double t1,
                          double& t_enter) {
  // Doubles on purpose: the float bounds are exact in double, so the only rounding is that of the
  // slab arithmetic itself, which the padding covers even for far-away ray origins.
  constexpr double pad = 4.0 * std::numeric_limits<double>::epsilon();
  if (r.zero_axes == 0) {
    // The common case, without branches: the ray's signs pick each slab's near and far plane.
    // The padding grows with |t| and so keeps the order of t: padding the latest entry and the
    // earliest exit gives what padding each slab's would.
    double near = -kInfinity, far = kInfinity;
    for (int a = 0; a < 3; a++) {
      const bool neg = r.negative[a] != 0;
      const double tn = (double(neg ? hi[a] : lo[a]) - r.origin[a]) * r.inv_dir[a];
      const double tf = (double(neg ? lo[a] : hi[a]) - r.origin[a]) * r.inv_dir[a];
      near = tn > near ? tn : near;
      far = tf < far ? tf : far;
    }
    near -= std::abs(near) * pad;
    far += std::abs(far) * pad;
    t0 = near > t0 ? near : t0;
    t1 = far < t1 ? far : t1;
    t_enter = t0;
    return t0 <= t1;
  }
  for (int a = 0; a < 3; a++) {
    if (r.zero_axes & (1 << a)) {
      // Parallel to the slab: 0 * inf would give NaN exactly on a face, so decide directly.
      if (r.origin[a] < lo[a] || r.origin[a] > hi[a]) return false;
      continue;
    }
    double tn = (double(lo[a]) - r.origin[a]) * r.inv_dir[a];
    double tf = (double(hi[a]) - r.origin[a]) * r.inv_dir[a];
    if (tn > tf) std::swap(tn, tf);
    tn -= std::abs(tn) * pad;
    tf += std::abs(tf) * pad;
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return false;
  }
  t_enter = t0;
  return true;
}
}  // namespace detail

template <class Visit>
bool traverse_bvh(const Bvh& bvh, const BvhRay& ray, double t_min, double& t_max, Visit&& visit,
                  uint64_t* node_tests) {
  if (bvh.items.empty()) return false;
  // Subtrees still to visit, with where the ray enters their boxes: one that starts beyond the
  // nearest hit found meanwhile is dropped without reading its node.
  struct Pending {
    BvhChild child;
    double t;
  };
  Pending stack[kBvhStackSize];
  int top = 0;
  if (node_tests) ++*node_tests;
  Pending current{bvh.root, 0.0};
  if (!detail::hit_float_box(ray, bvh.lo, bvh.hi, t_min, t_max, current.t)) return false;
  while (true) {
    if (current.child.count > 0) {
      const uint32_t end = current.child.index + current.child.count;
      for (uint32_t i = current.child.index; i < end; i++)
        if (visit(bvh.items[i], t_max)) return true;
    } else {
      const BvhNode& n = bvh.nodes[current.child.index];
      if (node_tests) *node_tests += 2;
      double t0 = 0.0, t1 = 0.0;
      const bool hit0 = detail::hit_float_box(ray, n.lo[0], n.hi[0], t_min, t_max, t0);
      const bool hit1 = detail::hit_float_box(ray, n.lo[1], n.hi[1], t_min, t_max, t1);
      if (hit0 && hit1) {
        // Nearest child first; the other waits on the stack.
        const bool second_first = t1 < t0;
        stack[top++] = second_first ? Pending{n.child[0], t0} : Pending{n.child[1], t1};
        current = second_first ? Pending{n.child[1], t1} : Pending{n.child[0], t0};
        continue;
      }
      if (hit0 || hit1) {
        current = hit0 ? Pending{n.child[0], t0} : Pending{n.child[1], t1};
        continue;
      }
    }
    do {
      if (top == 0) return false;
      current = stack[--top];
    } while (current.t > t_max);
  }
}

template <class Visit>
void visit_bvh_point(const Bvh& bvh, const Vec3& p, Visit&& visit) {
  auto holds = [&](const float lo[3], const float hi[3]) {
    return p.x >= lo[0] && p.x <= hi[0] && p.y >= lo[1] && p.y <= hi[1] && p.z >= lo[2] && p.z <= hi[2];
  };
  if (bvh.items.empty() || !holds(bvh.lo, bvh.hi)) return;
  BvhChild stack[kBvhStackSize];  // each level adds at most one entry
  int top = 0;
  BvhChild current = bvh.root;
  while (true) {
    if (current.count > 0) {
      for (uint32_t i = current.index; i < current.index + current.count; i++) visit(bvh.items[i]);
    } else {
      const BvhNode& n = bvh.nodes[current.index];
      for (int c = 1; c >= 0; c--)
        if (holds(n.lo[c], n.hi[c])) stack[top++] = n.child[c];
    }
    if (top == 0) return;
    current = stack[--top];
  }
}

}  // namespace solidray

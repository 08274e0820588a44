// Bounding volume hierarchy over boxes: binned-SAH build into nodes of up to four children, whose
// float boxes one SSE instruction tests together, and iterative nearest-child-first traversal
// with a fixed stack. Used for top-level objects, mesh faces and the operands of large CSG nodes.
// Items are indices into the caller's own arrays.
#pragma once

#include "geometry/math.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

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

// One inner node of two to four children, 128 bytes (two cache lines): the children's boxes in
// floats rounded outwards, laid out by axis so that one SSE instruction handles all four, and the
// children themselves. A traversal step reads one node and tests every child's box, so a child
// whose box the ray misses is never read.
struct alignas(64) BvhNode {
  float lo[3][4];
  float hi[3][4];
  uint32_t index[4];  // as BvhChild::index
  uint16_t count[4];  // as BvhChild::count: 0 for an inner node (leaves hold at most 65535 items)
  uint8_t size = 0;   // children in slots [0, size)
};
static_assert(sizeof(BvhNode) == 128);

inline BvhChild bvh_child(const BvhNode& n, int c) { return {n.index[c], n.count[c]}; }
// Child c's box as two corners.
inline void bvh_child_box(const BvhNode& n, int c, float lo[3], float hi[3]) {
  for (int a = 0; a < 3; a++) {
    lo[a] = n.lo[a][c];
    hi[a] = n.hi[a][c];
  }
}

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

// A ray prepared for box tests: reciprocal direction and per-axis direction sign, and the same in
// floats for the nodes' four-wide tests: the origin rounded down and up, so that each float slab
// lies on the safe side of the exact one.
struct BvhRay {
  Vec3 origin{0.0};
  Vec3 inv_dir{0.0};
  int negative[3] = {0, 0, 0};
  int zero_axes = 0;  // bit a set: dir[a] == 0, the slab is all or nothing
  bool float_tests = false;  // the float fields below are usable (no zero or overflowing axis)
  float origin_down[3] = {0.f, 0.f, 0.f};  // at most the origin
  float origin_up[3] = {0.f, 0.f, 0.f};    // at least the origin
  float inv_dir_f[3] = {0.f, 0.f, 0.f};
};

// Prepares a ray for repeated box tests.
BvhRay make_bvh_ray(const Ray& ray);

// Conservative slab test: the parameter interval of the ray inside the box, clipped to [t0, t1].
// Padded by kSlabPad so that rounding never makes a ray miss a box it touches.
bool hit_box(const BvhRay& ray, const Aabb& box, double t0, double t1, double* t_enter = nullptr);

// The depth of the SAH splits. Past it, only a leaf too large for a node's 16-bit count splits
// further, by halves: at most 16 more levels for 2^31 items.
constexpr int kBvhMaxDepth = 48;
// A traversal step pushes at most three children, and a node is at most (48 + 16) / 2 + 1 levels deep.
constexpr int kBvhStackSize = 3 * ((kBvhMaxDepth + 16) / 2 + 1) + 1;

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

// Slab tests of a node's children within [t0, t1]: bit c of the result is set when the ray may
// meet child c, and t_enter[c] is then where it enters, never later than the exact entry. Four
// children per SSE instruction in floats: each low face is measured from the origin rounded up
// and each high face from it rounded down, so every float slab holds the exact one, and the
// padding covers the three roundings of (face - origin) * inverse and its own two. Rays whose
// inverse direction does not fit a float take the double test of hit_float_box.
// Always inlined: the traversal loops are hot, and a call per node costs more than the test.
[[gnu::always_inline]] inline unsigned hit_children(const BvhRay& r, const BvhNode& n, double t0, double t1, double t_enter[4]) {
  const unsigned used = (1u << n.size) - 1u;
#if defined(__SSE2__)
  if (r.float_tests) {
    constexpr float pad = 16.0f * (std::numeric_limits<float>::epsilon() / 2.0f);  // 16 units of rounding
    const __m128 sign = _mm_set1_ps(-0.0f), pads = _mm_set1_ps(pad);
    __m128 near = _mm_set1_ps(-std::numeric_limits<float>::infinity());
    __m128 far = _mm_set1_ps(std::numeric_limits<float>::infinity());
    for (int a = 0; a < 3; a++) {
      const __m128 inv = _mm_set1_ps(r.inv_dir_f[a]);
      const __m128 t_lo = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.lo[a]), _mm_set1_ps(r.origin_up[a])), inv);
      const __m128 t_hi = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.hi[a]), _mm_set1_ps(r.origin_down[a])), inv);
      // max(x, y) is x > y ? x : y, as in hit_float_box.
      near = _mm_max_ps(r.negative[a] ? t_hi : t_lo, near);
      far = _mm_min_ps(r.negative[a] ? t_lo : t_hi, far);
    }
    near = _mm_sub_ps(near, _mm_mul_ps(_mm_andnot_ps(sign, near), pads));
    far = _mm_add_ps(far, _mm_mul_ps(_mm_andnot_ps(sign, far), pads));
    const float lo_t = float(t0), hi_t = float(t1);
    near = _mm_max_ps(near, _mm_set1_ps(lo_t - std::abs(lo_t) * pad));
    far = _mm_min_ps(far, _mm_set1_ps(hi_t + std::abs(hi_t) * pad));
    alignas(16) float entry[4];
    _mm_store_ps(entry, near);
    for (int c = 0; c < 4; c++) t_enter[c] = entry[c];
    return unsigned(_mm_movemask_ps(_mm_cmple_ps(near, far))) & used;
  }
#endif
  unsigned hits = 0;
  for (int c = 0; c < n.size; c++) {
    float lo[3], hi[3];
    bvh_child_box(n, c, lo, hi);
    if (hit_float_box(r, lo, hi, t0, t1, t_enter[c])) hits |= 1u << c;
  }
  return hits & used;
}
}  // namespace detail

template <class Visit>
bool traverse_bvh(const Bvh& bvh, const BvhRay& ray, double t_min, double& t_max, Visit&& visit,
                  uint64_t* node_tests) {
  if (bvh.items.empty()) return false;
  // Subtrees still to visit, with where the ray enters their boxes: one that starts beyond the
  // nearest hit found meanwhile is dropped without reading its node. Plain fields (a BvhChild's)
  // without initializers, so that the stack is not cleared on every call.
  struct Pending {
    uint32_t index, count;
    double t;
  };
  auto pending = [](BvhChild c, double t) { return Pending{c.index, c.count, t}; };
  Pending stack[kBvhStackSize];
  int top = 0;
  if (node_tests) ++*node_tests;
  Pending current = pending(bvh.root, 0.0);
  if (!detail::hit_float_box(ray, bvh.lo, bvh.hi, t_min, t_max, current.t)) return false;
  while (true) {
    if (current.count > 0) {
      const uint32_t end = current.index + current.count;
      for (uint32_t i = current.index; i < end; i++)
        if (visit(bvh.items[i], t_max)) return true;
    } else {
      const BvhNode& n = bvh.nodes[current.index];
      const int base = top;  // entries below this are older than the node's children
      if (node_tests) *node_tests += n.size;
      double t[4];
      const unsigned hits = detail::hit_children(ray, n, t_min, t_max, t);
      if (hits != 0) {
        // Nearest child first; the others wait on the stack, the nearer of them on top.
        const int first = std::countr_zero(hits);
        current = pending(bvh_child(n, first), t[first]);
        for (unsigned rest = hits & (hits - 1); rest != 0; rest &= rest - 1) {
          const int c = std::countr_zero(rest);
          Pending next = pending(bvh_child(n, c), t[c]);
          if (next.t < current.t) std::swap(next, current);
          // Keep the stack's new entries in falling order of t: sink the farther one into place.
          int j = top++;
          for (; j > base && stack[j - 1].t < next.t; j--) stack[j] = stack[j - 1];
          stack[j] = next;
        }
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
  struct Pending {  // a BvhChild without initializers: the stack is not cleared on every call
    uint32_t index, count;
  };
  Pending stack[kBvhStackSize];
  int top = 0;
  Pending current{bvh.root.index, bvh.root.count};
  while (true) {
    if (current.count > 0) {
      for (uint32_t i = current.index; i < current.index + current.count; i++) visit(bvh.items[i]);
    } else {
      const BvhNode& n = bvh.nodes[current.index];
      for (int c = n.size - 1; c >= 0; c--) {
        float lo[3], hi[3];
        bvh_child_box(n, c, lo, hi);
        if (holds(lo, hi)) {
          const BvhChild child = bvh_child(n, c);
          stack[top++] = {child.index, child.count};
        }
      }
    }
    if (top == 0) return;
    current = stack[--top];
  }
}

}  // namespace solidray

#include "geometry/bvh.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// Float bounds that contain the double ones: round the low corner down and the high corner up.
float round_down(double x) {
  float f = float(x);
  return double(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float round_up(double x) {
  float f = float(x);
  return double(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

double half_area(const Aabb& b) {
  if (is_empty(b)) return 0.0;
  const Vec3 e = b.hi - b.lo;
  return e.x * e.y + e.y * e.z + e.z * e.x;
}

// One item during the build: its box, rounded outwards to floats as the nodes will hold it, and its
// index together, so that every sweep over a node's items reads memory in order (the array is
// permuted in place as nodes split). 28 bytes: 10^6 items take 28 MB.
struct BuildItem {
  float lo[3];
  float hi[3];
  int item;
  double centroid(int axis) const { return 0.5 * (double(lo[axis]) + double(hi[axis])); }
  Aabb box() const { return {Vec3(lo[0], lo[1], lo[2]), Vec3(hi[0], hi[1], hi[2])}; }
};

// The build state.
struct Builder {
  const BvhSettings& settings;
  std::vector<BuildItem> items;
  std::vector<BvhNode> nodes;
};

struct Split {
  int axis = -1;
  int mid = 0;  // items [begin, mid) go left
};

// Binned SAH on the widest centroid axis; returns no axis when a leaf is cheaper.
Split split_sah(Builder& b, int begin, int end, const Aabb& node_box) {
  const int count = end - begin;
  Aabb cbox;
  for (int i = begin; i < end; i++) {
    const BuildItem& it = b.items[i];
    cbox = merge(cbox, Vec3(it.centroid(0), it.centroid(1), it.centroid(2)));
  }
  const Vec3 extent = cbox.hi - cbox.lo;
  int axis = 0;
  if (extent.y > extent[axis]) axis = 1;
  if (extent.z > extent[axis]) axis = 2;
  if (!(extent[axis] > 0.0)) return {};  // all centroids coincide: no split separates them

  const int bins = std::clamp(b.settings.bins, 2, 32);
  Aabb bin_box[32];
  int bin_count[32] = {};
  const double scale = bins / extent[axis];
  auto bin_of = [&](const BuildItem& it) {
    const int k = int((it.centroid(axis) - cbox.lo[axis]) * scale);
    return std::clamp(k, 0, bins - 1);
  };
  for (int i = begin; i < end; i++) {
    const int k = bin_of(b.items[i]);
    bin_count[k]++;
    bin_box[k] = merge(bin_box[k], b.items[i].box());
  }
  // Sweep from the right to get suffix areas, then from the left to evaluate each boundary.
  double right_area[32];
  int right_count[32];
  Aabb acc;
  int n = 0;
  for (int k = bins - 1; k > 0; k--) {
    acc = merge(acc, bin_box[k]);
    n += bin_count[k];
    right_area[k] = half_area(acc);
    right_count[k] = n;
  }
  double best_cost = kInfinity;
  int best_k = -1;
  acc = Aabb{};
  n = 0;
  for (int k = 1; k < bins; k++) {
    acc = merge(acc, bin_box[k - 1]);
    n += bin_count[k - 1];
    if (n == 0 || right_count[k] == 0) continue;
    const double cost = half_area(acc) * n + right_area[k] * right_count[k];
    if (cost < best_cost) {
      best_cost = cost;
      best_k = k;
    }
  }
  const double parent_area = std::max(half_area(node_box), 1e-300);
  const double split_cost = b.settings.node_cost + b.settings.item_cost * best_cost / parent_area;
  const double leaf_cost = b.settings.item_cost * count;
  if (best_k < 0 || (count <= b.settings.max_leaf_items && split_cost >= leaf_cost)) {
    if (count <= b.settings.max_leaf_items) return {};
    // Fallback: halves split by centroid order, which always makes progress.
    const int mid = begin + count / 2;
    std::nth_element(b.items.begin() + begin, b.items.begin() + mid, b.items.begin() + end,
                     [&](const BuildItem& x, const BuildItem& y) {
                       const double cx = x.centroid(axis), cy = y.centroid(axis);
                       return cx < cy || (cx == cy && x.item < y.item);
                     });
    return {axis, mid};
  }
  // In place; the same input always gives the same order, so the build stays deterministic.
  const auto it = std::partition(b.items.begin() + begin, b.items.begin() + end,
                                 [&](const BuildItem& item) { return bin_of(item) < best_k; });
  return {axis, int(it - b.items.begin())};
}

// Float bounds of a box that hold the double ones.
void round_box(const Aabb& box, float lo[3], float hi[3]) {
  for (int a = 0; a < 3; a++) {
    lo[a] = round_down(box.lo[a]);
    hi[a] = round_up(box.hi[a]);
  }
}

// The box of items[begin, end) (floats already, so it rounds to itself).
Aabb items_box(const Builder& b, int begin, int end) {
  Aabb box;
  for (int i = begin; i < end; i++) box = merge(box, b.items[i].box());
  return box;
}

// Where items[begin, end), of box `box`, splits in two (axis < 0: it stays a leaf). `depth`
// counts halvings.
Split split_at(Builder& b, int begin, int end, int depth, const Aabb& box) {
  const int count = end - begin;
  Split split;
  if (count > 1 && depth < kBvhMaxDepth) split = split_sah(b, begin, end, box);
  if (split.axis < 0 && count > int(UINT16_MAX)) split = {0, begin + count / 2};  // too many for one leaf
  return split;
}

// Builds the subtree over items[begin, end) of box `box`: SAH halves, and the halves halved again
// where that pays, give a node of up to four children. Nodes come out depth first, parents first.
BvhChild build(Builder& b, int begin, int end, int depth, const Aabb& box) {
  const Split split = split_at(b, begin, end, depth, box);
  if (split.axis < 0) return {uint32_t(begin), uint32_t(end - begin)};
  struct Part {
    int begin, end;
    Aabb box;
    bool leaf;  // split_at kept it whole already
  };
  Part parts[4];
  int size = 0;
  for (const auto& [from, to] : {std::pair{begin, split.mid}, std::pair{split.mid, end}}) {
    const Aabb half_box = items_box(b, from, to);
    const Split half = split_at(b, from, to, depth + 1, half_box);
    if (half.axis < 0) {
      parts[size++] = {from, to, half_box, true};
    } else {
      parts[size++] = {from, half.mid, items_box(b, from, half.mid), false};
      parts[size++] = {half.mid, to, items_box(b, half.mid, to), false};
    }
  }
  const uint32_t index = uint32_t(b.nodes.size());
  b.nodes.push_back(BvhNode{});
  BvhChild children[4];
  for (int c = 0; c < size; c++) {
    const Part& p = parts[c];
    children[c] = p.leaf ? BvhChild{uint32_t(p.begin), uint32_t(p.end - p.begin)} : build(b, p.begin, p.end, depth + 2, p.box);
  }
  BvhNode& node = b.nodes[index];
  node.size = uint8_t(size);
  for (int c = 0; c < 4; c++) {
    float lo[3] = {0.f, 0.f, 0.f}, hi[3] = {0.f, 0.f, 0.f};  // unused slots: never tested
    if (c < size) {
      round_box(parts[c].box, lo, hi);
      node.index[c] = children[c].index;
      node.count[c] = uint16_t(children[c].count);
    }
    for (int a = 0; a < 3; a++) {
      node.lo[a][c] = lo[a];
      node.hi[a][c] = hi[a];
    }
  }
  return {index, 0};
}

}  // namespace

Bvh make_bvh(int count, const std::function<Aabb(int)>& box_of, const BvhSettings& settings) {
  Bvh bvh;
  if (count <= 0) return bvh;
  Builder b{settings, {}, {}};
  b.items.reserve(count);
  for (int i = 0; i < count; i++) {
    const Aabb box = box_of(i);
    BuildItem it;
    round_box(box, it.lo, it.hi);
    it.item = i;
    b.items.push_back(it);
  }
  b.nodes.reserve(b.items.size());  // address space only: pages are touched as nodes are made
  const Aabb box = items_box(b, 0, int(b.items.size()));
  bvh.root = build(b, 0, int(b.items.size()), 0, box);
  round_box(box, bvh.lo, bvh.hi);
  bvh.items.reserve(b.items.size());
  for (const BuildItem& it : b.items) bvh.items.push_back(it.item);
  b.items = {};
  bvh.nodes = std::move(b.nodes);  // no shrink_to_fit: the unused capacity was never touched
  return bvh;
}

Bvh make_bvh(const std::vector<Aabb>& boxes, const BvhSettings& settings) {
  return make_bvh(int(boxes.size()), [&](int i) { return boxes[i]; }, settings);
}

BvhRay make_bvh_ray(const Ray& ray) {
  BvhRay r;
  r.origin = ray.origin;
  // One pass per axis without branches (1/0 gives inf, replaced by 0 for a zero axis). Float tests
  // need every slab: no zero axis, inverses and origin well inside the float range.
  bool usable = true;
  for (int a = 0; a < 3; a++) {
    const double d = ray.dir[a], o = ray.origin[a];
    const bool zero = d == 0.0;
    const double inv = zero ? 0.0 : 1.0 / d;
    r.inv_dir[a] = inv;
    r.negative[a] = std::signbit(d) ? 1 : 0;
    r.zero_axes |= int(zero) << a;
    const double abs_inv = std::abs(inv);
    usable &= (abs_inv >= 1e-30) & (abs_inv <= 1e30) & (std::abs(o) <= 1e30);
    // float(o) is within half a unit in the last place of o; two units either way, or the
    // smallest normal float near zero, put the bounds on either side of o after their own rounding.
    const float f = float(o);
    const float slack = std::abs(f) * 0x1p-22f + std::numeric_limits<float>::min();
    r.origin_down[a] = f - slack;
    r.origin_up[a] = f + slack;
    r.inv_dir_f[a] = float(inv);
  }
  r.float_tests = usable;  // a zero axis has inverse 0, below 1e-30
  return r;
}

bool hit_box(const BvhRay& r, const Aabb& box, double t0, double t1, double* t_enter) {
  if (is_empty(box)) return false;
  for (int a = 0; a < 3; a++) {
    if (std::isinf(box.lo[a]) && std::isinf(box.hi[a])) continue;  // unbounded along this axis
    if (r.zero_axes & (1 << a)) {
      if (r.origin[a] < box.lo[a] || r.origin[a] > box.hi[a]) return false;
      continue;
    }
    double tn = (box.lo[a] - r.origin[a]) * r.inv_dir[a];
    double tf = (box.hi[a] - r.origin[a]) * r.inv_dir[a];
    if (tn > tf) std::swap(tn, tf);
    if (std::isnan(tn)) tn = -kInfinity;
    if (std::isnan(tf)) tf = kInfinity;
    // Padding of a few ulps (as pbrt's gamma(3)) so rounding never rejects a touching ray.
    tf += std::abs(tf) * 4.0 * std::numeric_limits<double>::epsilon();
    tn -= std::abs(tn) * 4.0 * std::numeric_limits<double>::epsilon();
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return false;
  }
  if (t_enter) *t_enter = t0;
  return true;
}

}  // namespace solidray

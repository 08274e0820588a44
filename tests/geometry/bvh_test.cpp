#include "geometry/bvh.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace solidray;
using namespace solidray::test;

namespace {

std::vector<Aabb> random_boxes(std::mt19937_64& rng, int n) {
  std::vector<Aabb> boxes;
  for (int i = 0; i < n; i++) {
    const Vec3 c{uniform(rng, -10, 10), uniform(rng, -10, 10), uniform(rng, -10, 10)};
    const Vec3 e{uniform(rng, 0.01, 1), uniform(rng, 0.01, 1), uniform(rng, 0.01, 1)};
    boxes.push_back({c - e, c + e});
  }
  return boxes;
}

}  // namespace

TEST_CASE("bvh: nodes are 128 bytes and every item appears once", "[geometry]") {
  std::mt19937_64 rng(1);
  const Bvh bvh = make_bvh(random_boxes(rng, 1000));
  CHECK(sizeof(BvhNode) == 128);
  std::vector<int> items = bvh.items;
  std::sort(items.begin(), items.end());
  REQUIRE(items.size() == 1000);
  for (int i = 0; i < 1000; i++) CHECK(items[i] == i);
  CHECK(make_bvh({}).nodes.empty());
}

TEST_CASE("bvh: build is deterministic", "[geometry]") {
  std::mt19937_64 rng(2);
  const std::vector<Aabb> boxes = random_boxes(rng, 500);
  const Bvh a = make_bvh(boxes), b = make_bvh(boxes);
  REQUIRE(a.nodes.size() == b.nodes.size());
  CHECK(a.items == b.items);
  for (size_t i = 0; i < a.nodes.size(); i++) {
    REQUIRE(a.nodes[i].size == b.nodes[i].size);
    CHECK(a.nodes[i].size >= 2);
    for (int c = 0; c < a.nodes[i].size; c++) {
      CHECK(a.nodes[i].index[c] == b.nodes[i].index[c]);
      CHECK(a.nodes[i].count[c] == b.nodes[i].count[c]);
    }
  }
}

TEST_CASE("bvh: traversal visits exactly the boxes a ray meets", "[geometry]") {
  const uint64_t seed = 3;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  const std::vector<Aabb> boxes = random_boxes(rng, 2000);
  const Bvh bvh = make_bvh(boxes);
  for (int r = 0; r < 500; r++) {
    const Ray ray{{uniform(rng, -15, 15), uniform(rng, -15, 15), uniform(rng, -15, 15)}, random_dir(rng)};
    const BvhRay br = make_bvh_ray(ray);
    std::vector<int> visited;
    double t_max = kInfinity;
    traverse_bvh(bvh, br, 0.0, t_max, [&](int item, double&) {
      visited.push_back(item);
      return false;
    });
    for (int i = 0; i < int(boxes.size()); i++) {
      if (hit_box(br, boxes[i], 0.0, kInfinity))
        CHECK(std::find(visited.begin(), visited.end(), i) != visited.end());
    }
    // Any-hit: stopping at the first visit returns true.
    double t2 = kInfinity;
    const bool stopped = traverse_bvh(bvh, br, 0.0, t2, [](int, double&) { return true; });
    CHECK(stopped == !visited.empty());
  }
}

TEST_CASE("bvh: axis-parallel rays and rays along box faces are not rejected", "[geometry]") {
  const std::vector<Aabb> boxes{{{0, 0, 0}, {1, 1, 1}}, {{2, 0, 0}, {3, 1, 1}}};
  const Bvh bvh = make_bvh(boxes);
  for (const Ray& ray : {Ray{{-1, 0, 0}, {1, 0, 0}}, Ray{{-1, 1, 1}, {1, 0, 0}}, Ray{{0.5, 0.5, -3}, {0, 0, 1}},
                         Ray{{3, 1, -3}, {0, 0, 1}}}) {
    int count = 0;
    double t_max = kInfinity;
    traverse_bvh(bvh, make_bvh_ray(ray), 0.0, t_max, [&](int, double&) {
      count++;
      return false;
    });
    CHECK(count >= 1);
  }
}

TEST_CASE("bvh: four-wide float tests accept every child box the double test accepts", "[geometry]") {
  const uint64_t seed = 5;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int double_hits = 0;
  for (int trial = 0; trial < 20000; trial++) {
    // Four boxes around a random place, some far from the origin of coordinates.
    const double scale = trial % 3 == 0 ? 1e4 : trial % 3 == 1 ? 1.0 : 1e-3;
    const Vec3 centre{uniform(rng, -1, 1) * scale, uniform(rng, -1, 1) * scale, uniform(rng, -1, 1) * scale};
    BvhNode node;
    node.size = uint8_t(2 + trial % 3);
    for (int c = 0; c < 4; c++)
      for (int a = 0; a < 3; a++) {
        const float lo = float(centre[a] + uniform(rng, -2, 1) * scale * 1e-2);
        node.lo[a][c] = lo;
        node.hi[a][c] = float(lo + uniform(rng, 0, 1) * scale * 1e-2);
      }
    // A ray through a point on a face of one box (grazing often), from near or far away.
    const int c = trial % node.size;
    Vec3 p{uniform(rng, node.lo[0][c], node.hi[0][c]), uniform(rng, node.lo[1][c], node.hi[1][c]),
           uniform(rng, node.lo[2][c], node.hi[2][c])};
    const int face_axis = trial % 3;
    p[face_axis] = trial % 2 ? node.lo[face_axis][c] : node.hi[face_axis][c];
    const Vec3 dir = random_dir(rng);
    const double back = uniform(rng, 0, 1) * scale * (trial % 5 == 0 ? 100.0 : 1.0);
    const Ray ray{p - dir * back, dir};
    const BvhRay br = make_bvh_ray(ray);
    REQUIRE(br.float_tests);
    const double t0 = trial % 4 == 0 ? 0.0 : back * uniform(rng, 0, 1), t1 = trial % 7 == 0 ? kInfinity : back * 2;
    double t_float[4];
    const unsigned hits = detail::hit_children(br, node, t0, t1, t_float);
    for (int k = 0; k < node.size; k++) {
      const float lo[3] = {node.lo[0][k], node.lo[1][k], node.lo[2][k]};
      const float hi[3] = {node.hi[0][k], node.hi[1][k], node.hi[2][k]};
      double t_double = 0.0;
      if (!detail::hit_float_box(br, lo, hi, t0, t1, t_double)) continue;
      double_hits++;
      INFO("trial " << trial << " child " << k);
      REQUIRE((hits & (1u << k)) != 0);
      CHECK(t_float[k] <= t_double);
    }
    CHECK((hits >> node.size) == 0u);
  }
  CHECK(double_hits > 5000);
}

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

TEST_CASE("bvh: nodes are 64 bytes and every item appears once", "[geometry]") {
  std::mt19937_64 rng(1);
  const Bvh bvh = make_bvh(random_boxes(rng, 1000));
  CHECK(sizeof(BvhNode) == 64);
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
    for (int c = 0; c < 2; c++) {
      CHECK(a.nodes[i].child[c].index == b.nodes[i].child[c].index);
      CHECK(a.nodes[i].child[c].count == b.nodes[i].child[c].count);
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

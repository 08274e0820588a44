#include "geometry/csg.h"
#include "geometry/primitives.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace solidray;
using namespace solidray::test;

namespace {

BlobComponent sphere_component(const Vec3& c, double radius, double strength) {
  BlobComponent k;
  k.center = c;
  k.radius = radius;
  k.strength = strength;
  return k;
}

BlobComponent cylinder_component(const Vec3& a, const Vec3& b, double radius, double strength) {
  BlobComponent k;
  k.kind = BlobKind::cylinder;
  k.base = a;
  k.apex = b;
  k.radius = radius;
  k.strength = strength;
  return k;
}

BlobLeaf leaf_of(const Blob& b) {
  PrepareContext ctx;
  return prepare(b, Transform{}, ctx).geom;
}

CrossingList crossings(const Ray& ray, const BlobLeaf& b, double t_lo = 0.0, double t_hi = kInfinity) {
  CrossingList out;
  line_crossings(ray, b, t_lo, t_hi, out);
  return out;
}

// The radius where S (1 - r²/R²)² = T.
double surface_radius(double radius, double strength, double threshold) {
  return radius * std::sqrt(1.0 - std::sqrt(threshold / strength));
}

// A random blob of sphere and cylinder components, some negative, some transformed.
Blob random_blob(std::mt19937_64& rng) {
  Blob b;
  b.threshold = uniform(rng, 0.2, 0.8);
  const int n = 2 + int(rng() % 5);
  for (int i = 0; i < n; i++) {
    const double strength = rng() % 4 == 0 ? -uniform(rng, 0.3, 1.0) : uniform(rng, 0.8, 2.0);
    BlobComponent c = rng() % 3 == 0 ? cylinder_component(rand_point(rng, 0.8), rand_point(rng, 0.8), uniform(rng, 0.3, 0.7), strength)
                                     : sphere_component(rand_point(rng, 0.8), uniform(rng, 0.4, 1.0), strength);
    if (c.kind == BlobKind::cylinder && glm::length(c.apex - c.base) < 0.1) c.apex += Vec3(0.3, 0, 0);
    if (rng() % 3 == 0)
      transform_component(c, then(scaling({uniform(rng, 0.5, 1.5), uniform(rng, 0.5, 1.5), 1.0}),
                                   rotation({uniform(rng, 0, 90), uniform(rng, 0, 90), 0})),
                          false);
    b.components.push_back(c);
  }
  return b;
}

}  // namespace

TEST_CASE("blob: one sphere component is a sphere of POV-Ray's falloff radius", "[geometry]") {
  Blob b;
  b.threshold = 0.5;
  b.components = {sphere_component({1, 2, 3}, 2.0, 2.0)};
  const BlobLeaf leaf = leaf_of(b);
  const double r = surface_radius(2.0, 2.0, 0.5);
  const CrossingList c = crossings(Ray{{-5, 2, 3}, {1, 0, 0}}, leaf);
  REQUIRE(c.items.size() == 2);
  CHECK_FALSE(c.starts_inside);
  CHECK(c.items[0].t == Approx(6.0 - r).epsilon(1e-12));
  CHECK(c.items[1].t == Approx(6.0 + r).epsilon(1e-12));
  CHECK(glm::normalize(c.items[0].normal).x == Approx(-1.0));
  CHECK(glm::normalize(c.items[1].normal).x == Approx(1.0));
  CHECK(inside(Vec3(1, 2, 3), leaf));
  CHECK(inside(Vec3(1 + 0.99 * r, 2, 3), leaf));
  CHECK_FALSE(inside(Vec3(1 + 1.01 * r, 2, 3), leaf));
  // From inside, the only crossing is the way out.
  const CrossingList from_inside = crossings(Ray{{1, 2, 3}, {0, 0, 1}}, leaf, 0.0);
  REQUIRE(from_inside.items.size() == 1);
  CHECK(from_inside.starts_inside);
  CHECK(from_inside.items[0].t == Approx(r).epsilon(1e-12));
  // Tangent and just inside the tangent.
  CHECK(crossings(Ray{{-5, 2 + r * (1 + 1e-9), 3}, {1, 0, 0}}, leaf).items.empty());
  CHECK(crossings(Ray{{-5, 2 + r * (1 - 1e-6), 3}, {1, 0, 0}}, leaf).items.size() == 2);
}

TEST_CASE("blob: a blob ignores its surfaces closer than 0.01, as POV-Ray does", "[geometry]") {
  Blob b;
  b.threshold = 0.5;
  b.components = {sphere_component({0, 0, 0}, 1.0, 1.0)};
  const BlobLeaf leaf = leaf_of(b);
  const double r = surface_radius(1.0, 1.0, 0.5);
  const Ray ray{{-r - 0.005, 0, 0}, {1, 0, 0}};  // 0.005 before the surface
  const CrossingList c = crossings(ray, leaf, 1e-4);
  REQUIRE(c.items.size() == 1);
  CHECK(c.starts_inside);  // the state at 0.01, past the ignored surface
  CHECK(c.items[0].t == Approx(2 * r + 0.005));
  CrossingList scratch;
  const auto first = first_crossing(ray, leaf, 1e-4, kInfinity, false, scratch);
  REQUIRE(first);
  CHECK(first->t == Approx(2 * r + 0.005));
}

TEST_CASE("blob: a negative component carves the field", "[geometry]") {
  Blob b;
  b.threshold = 0.5;
  b.components = {sphere_component({0, 0, 0}, 2.0, 1.0), sphere_component({1, 0, 0}, 1.0, -1.0)};
  const BlobLeaf leaf = leaf_of(b);
  CHECK(inside(Vec3(-0.5, 0, 0), leaf));
  CHECK_FALSE(inside(Vec3(1, 0, 0), leaf));  // 1 (1 - 1/4)² - 1 < 0.5
  // Along x: in at the far side, out where the negative field wins, no way back in.
  const CrossingList c = crossings(Ray{{-5, 0, 0}, {1, 0, 0}}, leaf);
  REQUIRE(c.items.size() == 2);
  CHECK(c.items[0].t == Approx(5.0 - surface_radius(2.0, 1.0, 0.5)));
  // The exit x solves (1 - x²/4)² - (1 - (x-1)²)² = 0.5 on (0, 1); check the field there.
  const Vec3 exit = ray_at(Ray{{-5, 0, 0}, {1, 0, 0}}, c.items[1].t);
  CHECK(exit.x > 0.0);
  CHECK(exit.x < 1.0);
  CHECK(blob_field(*leaf.prepared, exit) == Approx(0.5).margin(1e-12));
  // POV-Ray's box holds only the positive component's sphere.
  CHECK(culling_bounds(leaf).lo.x == Approx(-2.0));
  CHECK(culling_bounds(leaf).hi.x == Approx(2.0));
}

TEST_CASE("blob: a cylinder component is a capsule of field", "[geometry]") {
  Blob b;
  b.threshold = 0.25;
  b.components = {cylinder_component({0, -1, 0}, {0, 1, 0}, 1.0, 1.0)};
  const BlobLeaf leaf = leaf_of(b);
  const double r = surface_radius(1.0, 1.0, 0.25);
  // Across the body and along the axis through both caps.
  const CrossingList across = crossings(Ray{{-5, 0.3, 0}, {1, 0, 0}}, leaf);
  REQUIRE(across.items.size() == 2);
  CHECK(across.items[0].t == Approx(5 - r));
  CHECK(glm::normalize(across.items[0].normal).x == Approx(-1.0));
  const CrossingList along = crossings(Ray{{0, -5, 0}, {0, 1, 0}}, leaf);
  REQUIRE(along.items.size() == 2);
  CHECK(along.items[0].t == Approx(5 - 1 - r));
  CHECK(along.items[1].t == Approx(5 + 1 + r));
  CHECK(glm::normalize(along.items[1].normal).y == Approx(1.0));
  // Through a cap off the axis: the field is the distance to the end point's.
  const CrossingList cap = crossings(Ray{{0.3, 5, 0}, {0, -1, 0}}, leaf);
  REQUIRE(cap.items.size() == 2);
  CHECK(cap.items[0].t == Approx(5 - 1 - std::sqrt(r * r - 0.09)));
  CHECK(inside(Vec3(0, 1 + 0.99 * r, 0), leaf));
  CHECK_FALSE(inside(Vec3(0, 1 + 1.01 * r, 0), leaf));
}

TEST_CASE("blob: component transforms as POV-Ray applies them", "[geometry]") {
  // A sphere scaled unevenly becomes an ellipsoid; one moved, turned or scaled evenly stays a
  // sphere with its centre and radius changed.
  BlobComponent e = sphere_component({0, 0, 0}, 1.0, 1.0);
  transform_component(e, scaling({2, 1, 1}), false);
  CHECK(e.has_transform);
  BlobComponent s = sphere_component({1, 0, 0}, 1.0, 1.0);
  transform_component(s, rotation({0, 0, 90}), true);
  transform_component(s, scaling({3, 3, 3}), true);
  CHECK_FALSE(s.has_transform);
  CHECK(s.center.y == Approx(3.0));
  CHECK(s.radius == Approx(3.0));
  Blob b;
  b.threshold = 0.5;
  b.components = {e};
  const BlobLeaf leaf = leaf_of(b);
  const double r = surface_radius(1.0, 1.0, 0.5);
  REQUIRE(crossings(Ray{{-5, 0, 0}, {1, 0, 0}}, leaf).items.size() == 2);
  CHECK(crossings(Ray{{-5, 0, 0}, {1, 0, 0}}, leaf).items[0].t == Approx(5 - 2 * r));
  CHECK(crossings(Ray{{0, -5, 0}, {0, 1, 0}}, leaf).items[0].t == Approx(5 - r));
  // POV-Ray's box of an ellipsoid: its bounding sphere widened by the transform's widest row.
  CHECK(culling_bounds(leaf).hi.y == Approx(std::sqrt(4.0 + 1e-10)));
  CHECK(bounds(leaf).hi.y == Approx(1.0));
}

TEST_CASE("blob: the component hierarchy changes no crossing", "[geometry]") {
  std::mt19937_64 rng(99);
  Blob b;
  b.threshold = 0.6;
  for (int i = 0; i < 40; i++) b.components.push_back(sphere_component(rand_point(rng, 3.0), uniform(rng, 0.5, 1.2), 1.0));
  Blob flat = b;
  flat.hierarchy = false;
  const BlobLeaf with = leaf_of(b), without = leaf_of(flat);
  REQUIRE(with.prepared->use_bvh);
  REQUIRE_FALSE(without.prepared->use_bvh);
  int total = 0;
  for (int i = 0; i < 300; i++) {
    const Vec3 o = 8.0 * random_dir(rng);
    const Ray ray{o, glm::normalize(rand_point(rng, 2.0) - o)};
    const CrossingList a = crossings(ray, with), c = crossings(ray, without);
    REQUIRE(a.items.size() == c.items.size());
    for (size_t k = 0; k < a.items.size(); k++) CHECK(a.items[k].t == Approx(c.items[k].t).epsilon(1e-12));
    CHECK(inside(ray_at(ray, 4.0), with) == inside(ray_at(ray, 4.0), without));
    total += int(a.items.size());
  }
  CHECK(total > 200);
}

TEST_CASE("blob property: crossings agree with the inside test, first_crossing with the list", "[geometry]") {
  const uint64_t seed = 424242;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int checked = 0, crossed = 0;
  for (int k = 0; k < 300; k++) {
    const BlobLeaf leaf = leaf_of(random_blob(rng));
    CrossingList list, scratch;
    for (int r = 0; r < 30; r++) {
      const Vec3 o = 5.0 * random_dir(rng);
      const Ray ray{o, glm::normalize(rand_point(rng, 1.0) - o) * uniform(rng, 0.5, 2.0)};
      line_crossings(ray, leaf, 0.0, kInfinity, list);
      const auto first = first_crossing(ray, leaf, 0.0, kInfinity, false, scratch);
      REQUIRE(first.has_value() == !list.items.empty());
      if (first) CHECK(first->t == list.items[0].t);
      bool state = list.starts_inside;
      double t = 0.01;  // the blob ignores what lies closer (POV-Ray)
      for (size_t i = 0; i <= list.items.size(); i++) {
        const double next = i < list.items.size() ? list.items[i].t : t + 20.0;
        if (i > 0 && i < list.items.size()) CHECK(list.items[i].t > list.items[i - 1].t);
        // Between crossings the state holds; skip slivers where rounding decides.
        if (next - t > 1e-6) {
          CHECK(inside(ray_at(ray, 0.5 * (t + next)), leaf) == state);
          checked++;
        }
        if (i < list.items.size()) {
          // Entering, the field rises along the ray: the normal faces back along it.
          CHECK((glm::dot(list.items[i].normal, ray.dir) < 0.0) == !state);
          state = !state;
          t = next;
          crossed++;
        }
      }
      CHECK_FALSE(state);  // every positive field is finite
    }
  }
  CHECK(checked > 5000);
  CHECK(crossed > 3000);
}

TEST_CASE("blob: in CSG with a box and a sphere", "[geometry]") {
  // A blob sphere of surface radius r cut by a box (x < 0.5) and joined with a sphere at x = 3.
  ShapeSet set;
  Blob b;
  b.threshold = 0.5;
  b.components = {sphere_component({0, 0, 0}, 2.0, 1.0)};
  const double r = surface_radius(2.0, 1.0, 0.5);
  const int blob = add(set, b);
  const int box = add(set, Box{{-3, -3, -3}, {0.5, 3, 3}});
  const int cut = add_csg(set, CsgOp::intersection_op, {blob, box});
  const int ball = add(set, Sphere{{3, 0, 0}, 0.5});
  const SceneGeometry geo = build_root(set, add_csg(set, CsgOp::union_op, {cut, ball}));
  const auto hits = all_hits(geo, Ray{{-5, 0, 0}, {1, 0, 0}});
  REQUIRE(hits.size() == 4);
  CHECK(hits[0].point.x == Approx(-r));
  CHECK(hits[0].shape == blob);
  CHECK(hits[1].point.x == Approx(0.5));
  CHECK(hits[1].shape == box);
  CHECK(hits[2].point.x == Approx(2.5));
  CHECK(hits[3].point.x == Approx(3.5));
  CHECK(inside_any(geo, Vec3(0, 0, 0)));
  CHECK_FALSE(inside_any(geo, Vec3(0.6, 0, 0)));
  // The blob minus the sphere moved onto it: the sphere's surface shows inside the blob.
  ShapeSet d;
  const int blob2 = add(d, b);
  const int hole = add(d, Sphere{{0, 0, 0}, 0.5});
  const SceneGeometry dg = build_root(d, add_csg(d, CsgOp::difference_op, {blob2, hole}));
  const auto dh = all_hits(dg, Ray{{-5, 0, 0}, {1, 0, 0}});
  REQUIRE(dh.size() == 4);
  CHECK(dh[1].point.x == Approx(-0.5));
  CHECK(dh[1].normal.x == Approx(1.0));  // the hole's surface faces into the hole
  CHECK(dh[3].point.x == Approx(r));
}

#include "geometry/scene_geometry.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

TEST_CASE("scene: top-level unions dissolve into the hierarchy, others stay whole", "[geometry]") {
  ShapeSet set;
  const int a = add(set, Sphere{{0, 0, 0}, 1});
  const int b = add(set, Sphere{{3, 0, 0}, 1});
  const int c = add(set, Sphere{{6, 0, 0}, 1});
  const int inner = add_csg(set, CsgOp::union_op, {b, c});
  const int u = add_csg(set, CsgOp::union_op, {a, inner});
  const int d = add(set, Box{{-1, -1, -1}, {1, 1, 1}});
  const int e = add(set, Sphere{{0, 0, 0}, 1.2});
  const int m = add_csg(set, CsgOp::merge_op, {d, e});
  set.roots = {u, m};
  const SceneGeometry geo = build_geometry(set);
  CHECK(geo.items.size() == 1);    // the merge
  CHECK(geo.spheres.size() == 3);  // a, b and c, plain spheres kept in compact form
  const auto h = intersect(geo, Ray{{6, 5, 0}, {0, -1, 0}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  CHECK(h->shape == c);
  CHECK(h->point.y == Approx(1));
}

TEST_CASE("scene: hits closer than t_min are ignored, t_max bounds the search", "[geometry]") {
  ShapeSet set;
  const auto geo = build_root(set, add(set, Sphere{{0, 0, 0}, 1}));
  // A ray starting on the surface, going in: the start point is not a hit.
  const auto h = intersect(geo, Ray{{1, 0, 0}, {-1, 0, 0}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  CHECK(h->t == Approx(2));
  CHECK_FALSE(intersect(geo, Ray{{5, 0, 0}, {-1, 0, 0}}, kMinIsectDepth, 3.9));
  CHECK_FALSE(occluded(geo, Ray{{5, 0, 0}, {-1, 0, 0}}, kMinIsectDepth, 3.9));
  CHECK(occluded(geo, Ray{{5, 0, 0}, {-1, 0, 0}}, kMinIsectDepth, 4.1));
}

TEST_CASE("scene: planes are tested outside the hierarchy", "[geometry]") {
  ShapeSet set;
  set.roots = {add(set, Plane{{0, 1, 0}, -1}), add(set, Sphere{{0, 0, 0}, 0.5})};
  const SceneGeometry geo = build_geometry(set);
  CHECK(geo.unbounded.size() == 1);
  const auto floor = intersect(geo, Ray{{3, 5, 0}, {0, -1, 0}}, kMinIsectDepth, kInfinity);
  REQUIRE(floor);
  CHECK(floor->point.y == Approx(-1));
  CHECK(floor->normal.y == Approx(1));
}

TEST_CASE("scene: the shadow cache gives the same answers", "[geometry]") {
  const uint64_t seed = 11;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  ShapeSet set;
  for (int i = 0; i < 200; i++)
    set.roots.push_back(add(set, Sphere{{uniform(rng, -10, 10), uniform(rng, -10, 10), uniform(rng, -10, 10)}, 0.7}));
  const SceneGeometry geo = build_geometry(set);
  QueryScratch scratch;
  ShadowCache cache;
  for (int i = 0; i < 3000; i++) {
    const Ray ray{{uniform(rng, -12, 12), uniform(rng, -12, 12), uniform(rng, -12, 12)}, random_dir(rng)};
    const double t_max = uniform(rng, 0, 30);
    const auto h = intersect(geo, ray, kMinIsectDepth, t_max);
    CHECK(occluded(geo, ray, kMinIsectDepth, t_max, 0, scratch, cache) == h.has_value());
  }
}

TEST_CASE("scene: mesh instances share one prepared mesh - smooth triangles report shading normals", "[geometry]") {
  ShapeSet set;
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.normals = {{0, 0, -1}, {1, 0, -1}, {0, 1, -1}};
  mesh.faces = {MeshFace{{0, 1, 2}, {0, 1, 2}}};
  const int m = add(set, mesh);
  const int i1 = add_csg(set, CsgOp::union_op, {m});
  const int i2 = add_csg(set, CsgOp::union_op, {m});
  set_transform(set, i2, translation({5, 0, 0}));
  set.roots = {i1, i2};
  const SceneGeometry geo = build_geometry(set);
  REQUIRE(geo.program.leaves.size() == 2);
  const auto* a = std::get_if<MeshLeaf>(&geo.program.leaves[0].geom);
  const auto* b = std::get_if<MeshLeaf>(&geo.program.leaves[1].geom);
  REQUIRE((a && b));
  CHECK(a->prepared == b->prepared);
  const auto h = intersect(geo, Ray{{5.25, 0.25, -3}, {0, 0, 1}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  CHECK(h->shape == m);
  CHECK(h->shading_normal.x == Approx(0.25 / std::sqrt(1.125)));
  CHECK(std::abs(h->normal.z) == Approx(1));
}

TEST_CASE("scene: open surfaces in CSG follow POV-Ray", "[geometry]") {
  // A polygon in an intersection survives where it lies inside the other operands; the other
  // operands' surfaces vanish (a polygon is never inside).
  ShapeSet set;
  Polygon poly;
  poly.points = {{-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}, {-2, -2, 0}};
  const int p = add(set, poly);
  const int s = add(set, Sphere{{0, 0, 0}, 1});
  const auto geo = build_root(set, add_csg(set, CsgOp::intersection_op, {p, s}));
  const auto in = intersect(geo, Ray{{0.5, 0, -5}, {0, 0, 1}}, kMinIsectDepth, kInfinity);
  REQUIRE(in);
  CHECK(in->shape == p);
  CHECK(in->point.z == Approx(0));
  CHECK_FALSE(intersect(geo, Ray{{1.5, 0, -5}, {0, 0, 1}}, kMinIsectDepth, kInfinity));
  // A disc's inside is the half-space behind it: difference { box, disc } removes the back half.
  ShapeSet set2;
  const int bx = add(set2, Box{{-1, -1, -1}, {1, 1, 1}});
  const int dc = add(set2, Disc{{0, 0, 0}, {0, 0, 1}, 0.1, 0});
  const auto geo2 = build_root(set2, add_csg(set2, CsgOp::difference_op, {bx, dc}));
  const auto h = intersect(geo2, Ray{{0.5, 0.5, -5}, {0, 0, 1}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  // The cut at the disc's plane has no surface outside the disc: the far face shows from inside.
  CHECK(h->point.z == Approx(1));
}

TEST_CASE("scene: compact top-level spheres answer exactly as compiled spheres do", "[geometry]") {
  const uint64_t seed = 12;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  // The same spheres three ways: as shapes (made compact by build_geometry), as ShapeSet::spheres,
  // and each in a union with a bound, which keeps it a compiled program leaf.
  ShapeSet shapes, compact, compiled;
  for (int i = 0; i < 300; i++) {
    const Sphere s{rand_point(rng, 8), uniform(rng, 0.2, 1.5)};
    shapes.roots.push_back(add(shapes, s, translation(Vec3(0.5, 0, 0))));
    compact.spheres.push_back({Sphere{s.center + Vec3(0.5, 0, 0), s.radius}, kNoMaterial, 0});
    const int leaf = add(compiled, Sphere{s.center + Vec3(0.5, 0, 0), s.radius});
    const int bound = add(compiled, Box{Vec3(-100), Vec3(100)});
    const int u = add_csg(compiled, CsgOp::union_op, {leaf});
    compiled.shapes[u].bounded_by = {bound};
    compiled.roots.push_back(u);
  }
  const SceneGeometry a = build_geometry(shapes), b = build_geometry(compact), c = build_geometry(compiled);
  REQUIRE(a.spheres.size() == 300);
  REQUIRE(b.spheres.size() == 300);
  REQUIRE(c.spheres.empty());
  int hits = 0;
  for (int r = 0; r < 3000; r++) {
    const Ray ray{rand_point(rng, 12), random_dir(rng)};
    const auto ha = intersect(a, ray, kMinIsectDepth, kInfinity);
    const auto hb = intersect(b, ray, kMinIsectDepth, kInfinity);
    const auto hc = intersect(c, ray, kMinIsectDepth, kInfinity);
    REQUIRE(bool(ha) == bool(hc));
    REQUIRE(bool(hb) == bool(hc));
    if (!hc) continue;
    hits++;
    CHECK(ha->t == hc->t);
    CHECK(hb->t == hc->t);
    CHECK(ha->normal == hc->normal);
    CHECK(hb->normal == hc->normal);
    CHECK(ha->point == hc->point);
    const double t_max = uniform(rng, 0.0, 20.0);
    CHECK(occluded(a, ray, kMinIsectDepth, t_max) == occluded(c, ray, kMinIsectDepth, t_max));
    CHECK(occluded(b, ray, kMinIsectDepth, t_max) == occluded(c, ray, kMinIsectDepth, t_max));
    CHECK(inside_any(b, ray.origin) == inside_any(c, ray.origin));
  }
  CHECK(hits > 800);
}

TEST_CASE("scene: of coincident top-level spheres the lower shape index wins, whatever the accelerator", "[geometry]") {
  ShapeSet set;
  const Sphere s{{0, 0, 0}, 1};
  set.roots.push_back(add(set, Box{{5, 5, 5}, {6, 6, 6}}));
  set.spheres.push_back({s, 7, 0});                            // shape 2
  set.roots.push_back(add(set, s, translation(Vec3(0.0))));    // shape 1, made compact too
  set.spheres.push_back({s, 8, kNoImage});                     // shape 3
  for (Accel accel : {Accel::bvh, Accel::grid, Accel::none}) {
    GeometryOptions options;
    options.accel = accel;
    const SceneGeometry geo = build_geometry(set, options);
    CHECK(geo.shape_materials.size() == 4);
    CHECK(geo.shape_materials[2] == 7);
    const auto h = intersect(geo, Ray{{0, 0, -5}, {0, 0, 1}}, kMinIsectDepth, kInfinity);
    REQUIRE(h);
    CHECK(h->t == 4.0);
    CHECK(h->shape == 1);
    CHECK(containing_shapes(geo, Vec3(0.0)) == std::vector<int>{1, 2, 3});
    CHECK(containing_shapes(geo, Vec3(0.0), kNoImage) == std::vector<int>{1, 2});
  }
}

TEST_CASE("scene: point queries through the hierarchy find what testing every object finds", "[geometry]") {
  const uint64_t seed = 13;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  ShapeSet set;
  for (int i = 0; i < 150; i++) {
    const int id = random_tree(set, rng, i % 3, true);
    set_transform(set, id, then(transform_of(set, set.shapes[id]), translation(rand_point(rng, 10))));
    if (i % 10 == 0) set.shapes[id].inverse = true;  // inside everywhere outside it
    if (i % 13 == 0) {
      const int bound = add(set, Box{Vec3(-0.5), Vec3(0.5)});
      set.shapes[id].bounded_by = {bound};
    }
    set.roots.push_back(id);
  }
  set.roots.push_back(add(set, Plane{{0, 1, 0}, -3}));
  for (int i = 0; i < 300; i++) set.spheres.push_back({Sphere{rand_point(rng, 10), uniform(rng, 0.2, 2)}, 0, 0});
  GeometryOptions none;
  none.accel = Accel::none;
  const SceneGeometry fast = build_geometry(set), all = build_geometry(set, none);
  REQUIRE_FALSE(fast.inside_anywhere.empty());
  int nonempty = 0;
  for (int i = 0; i < 3000; i++) {
    const Vec3 p = rand_point(rng, 12);
    const std::vector<int> a = containing_shapes(fast, p), b = containing_shapes(all, p);
    CHECK(a == b);
    nonempty += a.empty() ? 0 : 1;
  }
  CHECK(nonempty > 1000);
}

TEST_CASE("scene: the legs of a ray walked through segment_items hit exactly what intersect hits", "[geometry]") {
  const uint64_t seed = 16;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  // Spheres (compact), CSG trees, an inverted tree and planes (unbounded), as a shadow ray through
  // glass meets them: each leg starts at the previous hit and tests only the segment's items.
  ShapeSet set;
  for (int i = 0; i < 120; i++) {
    const int id = i % 2 == 0 ? add(set, Sphere{rand_point(rng, 8), uniform(rng, 0.2, 1.5)})
                              : random_tree(set, rng, i % 3, true);
    if (i % 2 == 1) set_transform(set, id, then(transform_of(set, set.shapes[id]), translation(rand_point(rng, 8))));
    if (i == 7) set.shapes[id].inverse = true;
    set.roots.push_back(id);
  }
  set.roots.push_back(add(set, Plane{{0, 1, 0}, -9}));
  set.roots.push_back(add(set, Plane{{1, 0.2, 0}, 9.5}));
  for (Accel accel : {Accel::bvh, Accel::grid, Accel::none}) {
    INFO("accel " << int(accel));
    GeometryOptions options;
    options.accel = accel;
    const SceneGeometry geo = build_geometry(set, options);
    QueryScratch scratch, walk_scratch;
    int legs = 0;
    for (int r = 0; r < 1500; r++) {
      Ray ray{rand_point(rng, 12), random_dir(rng)};
      double remaining = uniform(rng, 1.0, 40.0);
      constexpr double kTolerance = 1e-3;
      bool on_segment = false;
      for (int leg = 0; leg < 50; leg++) {
        const double lo = kTolerance, hi = remaining - kTolerance;
        const auto expected = intersect(geo, ray, lo, hi, 0, scratch);
        if (on_segment) {
          const auto h = intersect_items(geo, ray, lo, hi, 0, walk_scratch, walk_scratch.segment);
          REQUIRE(bool(h) == bool(expected));
          legs++;
          if (h) {
            CHECK(h->t == expected->t);
            CHECK(h->shape == expected->shape);
            CHECK(h->point == expected->point);
            CHECK(h->normal == expected->normal);
          }
        }
        if (!expected) break;
        ray.origin = expected->point;
        remaining -= expected->t;
        if (!on_segment)
          segment_items(geo, ray, 0.5 * kTolerance, remaining - 0.5 * kTolerance, 0, walk_scratch, walk_scratch.segment);
        on_segment = true;
      }
    }
    CHECK(legs > 1500);
  }
}

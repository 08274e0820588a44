#include "geometry/csg.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

namespace {

// Two unit spheres overlapping along x: A at x=0, B at x=1. A ray along +x from x=-5 crosses
// A at -1 and 1, B at 0 and 2.
struct TwoSpheres {
  ShapeSet set;
  int a, b;
  TwoSpheres() {
    a = add(set, Sphere{{0, 0, 0}, 1});
    b = add(set, Sphere{{1, 0, 0}, 1});
  }
};

std::vector<double> hit_xs(const SceneGeometry& geo, const Ray& ray) {
  std::vector<double> xs;
  for (const Hit& h : all_hits(geo, ray)) xs.push_back(h.point.x);
  return xs;
}

const Ray kAlongX{{-5, 0, 0}, {1, 0, 0}};

}  // namespace

TEST_CASE("csg: union keeps interior surfaces, merge removes them", "[geometry]") {
  TwoSpheres u;
  const auto un = hit_xs(build_root(u.set, add_csg(u.set, CsgOp::union_op, {u.a, u.b})), kAlongX);
  REQUIRE(un.size() == 4);
  CHECK(un[0] == Approx(-1));
  CHECK(un[1] == Approx(0));
  CHECK(un[2] == Approx(1));
  CHECK(un[3] == Approx(2));
  TwoSpheres m;
  const auto me = hit_xs(build_root(m.set, add_csg(m.set, CsgOp::merge_op, {m.a, m.b})), kAlongX);
  REQUIRE(me.size() == 2);
  CHECK(me[0] == Approx(-1));
  CHECK(me[1] == Approx(2));
}

TEST_CASE("csg: intersection keeps surfaces inside all other operands", "[geometry]") {
  TwoSpheres s;
  const auto geo = build_root(s.set, add_csg(s.set, CsgOp::intersection_op, {s.a, s.b}));
  const auto hits = all_hits(geo, kAlongX);
  REQUIRE(hits.size() == 2);
  CHECK(hits[0].point.x == Approx(0));
  CHECK(hits[0].shape == s.b);
  CHECK(hits[0].normal.x == Approx(-1));
  CHECK(hits[1].point.x == Approx(1));
  CHECK(hits[1].shape == s.a);
}

TEST_CASE("csg: difference cuts later operands out with reversed normals", "[geometry]") {
  TwoSpheres s;
  const auto geo = build_root(s.set, add_csg(s.set, CsgOp::difference_op, {s.a, s.b}));
  const auto hits = all_hits(geo, kAlongX);
  REQUIRE(hits.size() == 2);
  CHECK(hits[0].point.x == Approx(-1));
  CHECK(hits[0].shape == s.a);
  CHECK(hits[1].point.x == Approx(0));
  CHECK(hits[1].shape == s.b);
  // B's surface bounds the result from the inside of B: outward is towards -x.
  CHECK(hits[1].normal.x == Approx(1));
  // A ray into the bite sees the cut surface facing it.
  const auto bite = intersect(geo, Ray{{0.6, 0, 5}, {0, 0, -1}}, kMinIsectDepth, kInfinity);
  CHECK_FALSE(bite);  // x = 0.6 lies inside B wherever A is: nothing left
}

TEST_CASE("csg: n-ary difference subtracts every later operand", "[geometry]") {
  ShapeSet set;
  const int plate = add(set, Box{{-5, -1, -5}, {5, 1, 5}});
  std::vector<int> ops{plate};
  for (int i = -4; i <= 4; i += 2) ops.push_back(add(set, Cylinder{{double(i), -2, 0}, {double(i), 2, 0}, 0.5}));
  const auto geo = build_root(set, add_csg(set, CsgOp::difference_op, ops));
  // Down through a hole: nothing. Down next to it: the plate top.
  CHECK_FALSE(intersect(geo, Ray{{2, 5, 0}, {0, -1, 0}}, kMinIsectDepth, kInfinity));
  const auto top = intersect(geo, Ray{{1, 5, 0}, {0, -1, 0}}, kMinIsectDepth, kInfinity);
  REQUIRE(top);
  CHECK(top->point.y == Approx(1));
  // Along the plate through all holes: enters the plate, then alternates hole walls.
  const auto hits = all_hits(geo, Ray{{-10, 0, 0}, {1, 0, 0}});
  CHECK(hits.size() == 12);
}

TEST_CASE("csg: inverse complements a primitive and a whole CSG", "[geometry]") {
  // intersection { box, inverse sphere } == difference { box, sphere }
  ShapeSet set;
  const int box = add(set, Box{{-2, -2, -2}, {2, 2, 2}});
  const int sph = add(set, Sphere{{0, 0, 0}, 1});
  set.shapes[sph].inverse = true;
  const auto geo = build_root(set, add_csg(set, CsgOp::intersection_op, {box, sph}));
  const auto xs = hit_xs(geo, kAlongX);
  REQUIRE(xs.size() == 4);
  CHECK(xs[0] == Approx(-2));
  CHECK(xs[1] == Approx(-1));
  CHECK(xs[2] == Approx(1));
  CHECK(xs[3] == Approx(2));

  // inverse union = intersection of complements: it filters like a merge (no interior surfaces).
  TwoSpheres s;
  const int u = add_csg(s.set, CsgOp::union_op, {s.a, s.b});
  s.set.shapes[u].inverse = true;
  const auto geo2 = build_root(s.set, u);
  const auto xs2 = hit_xs(geo2, kAlongX);
  REQUIRE(xs2.size() == 2);
  CHECK(xs2[0] == Approx(-1));
  CHECK(xs2[1] == Approx(2));
  // Outside both spheres is now inside.
  CHECK(inside_any(geo2, Vec3(5, 0, 0)));
  CHECK_FALSE(inside_any(geo2, Vec3(0.5, 0, 0)));
}

TEST_CASE("csg: clipped_by keeps the surface inside the clip objects and leaves it open", "[geometry]") {
  ShapeSet set;
  const int sph = add(set, Sphere{{0, 0, 0}, 1});
  const int clip = add(set, Box{{-2, -2, -2}, {2, 2, 0}});  // lower half z < 0
  set.shapes[sph].clipped_by = {clip};
  const auto geo = build_root(set, sph);
  // From +z the top half is gone: the ray sees the inside of the bottom half.
  const auto h = intersect(geo, Ray{{0, 0, 5}, {0, 0, -1}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  CHECK(h->point.z == Approx(-1));
  // From -z the bottom half is seen normally.
  const auto h2 = intersect(geo, Ray{{0, 0, -5}, {0, 0, 1}}, kMinIsectDepth, kInfinity);
  REQUIRE(h2);
  CHECK(h2->point.z == Approx(-1));
  // Inside tests include the clip (POV-Ray's Inside_Object).
  CHECK(inside_any(geo, {0, 0, -0.5}));
  CHECK_FALSE(inside_any(geo, {0, 0, 0.5}));
}

TEST_CASE("csg: clipped object in an intersection is a solid cut by the clip", "[geometry]") {
  // intersection { sphere clipped_by {z<0 box}, big box }: the cut at z=0 shows no surface, so a
  // ray from +z passes through to the bottom.
  ShapeSet set;
  const int sph = add(set, Sphere{{0, 0, 0}, 1});
  const int clip = add(set, Box{{-2, -2, -2}, {2, 2, 0}});
  set.shapes[sph].clipped_by = {clip};
  const int big = add(set, Box{{-3, -3, -3}, {3, 3, 3}});
  const auto geo = build_root(set, add_csg(set, CsgOp::intersection_op, {sph, big}));
  const auto h = intersect(geo, Ray{{0, 0, 5}, {0, 0, -1}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  CHECK(h->point.z == Approx(-1));
}

TEST_CASE("csg: bounded_by skips a CSG object for rays that miss the bound", "[geometry]") {
  ShapeSet set;
  const int sph = add(set, Sphere{{0, 0, 0}, 1});
  const int u = add_csg(set, CsgOp::merge_op, {sph, add(set, Sphere{{0, 0, 0}, 0.5})});
  const int bound = add(set, Box{{-1, -1, -1}, {1, 0.5, 1}});  // too small on purpose
  set.shapes[u].bounded_by = {bound};
  const auto geo = build_root(set, u);
  // A ray meeting the sphere only above the bound is skipped; one through the bound is not.
  CHECK_FALSE(intersect(geo, Ray{{-5, 0.8, 0}, {1, 0, 0}}, kMinIsectDepth, kInfinity));
  CHECK(intersect(geo, Ray{{-5, 0.2, 0}, {1, 0, 0}}, kMinIsectDepth, kInfinity));
  // A ray starting inside the bound is never skipped.
  CHECK(intersect(geo, Ray{{0, 0, 0}, {0, 1, 0}}, kMinIsectDepth, kInfinity));
}

TEST_CASE("csg: bounded_by on a primitive is removed, as POV-Ray's Remove_Bounds does", "[geometry]") {
  ShapeSet set;
  const int sph = add(set, Sphere{{0, 0, 0}, 1});
  set.shapes[sph].bounded_by = {add(set, Box{{-1, -1, -1}, {1, 0.5, 1}})};
  set.roots = {sph};
  const Ray above{{-5, 0.8, 0}, {1, 0, 0}};
  CHECK(intersect(build_geometry(set), above, kMinIsectDepth, kInfinity));
  CHECK_FALSE(intersect(build_geometry(set, GeometryOptions{false}), above, kMinIsectDepth, kInfinity));
}

TEST_CASE("csg: a plane's normal is normalised and its distance kept", "[geometry]") {
  ShapeSet set;
  const auto geo = build_root(set, add(set, Plane{{0, 2, 0}, 1}));
  const auto h = intersect(geo, Ray{{0, 5, 0}, {0, -1, 0}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  CHECK(h->point.y == Approx(1));
}

TEST_CASE("csg: transforms compose parent then child", "[geometry]") {
  ShapeSet set;
  const int sph = add(set, Sphere{{0, 0, 0}, 1}, translation({1, 0, 0}));
  const int u = add_csg(set, CsgOp::intersection_op, {sph, add(set, Box{{-5, -5, -5}, {5, 5, 5}})});
  set_transform(set, u, translation({0, 3, 0}));
  const auto h = intersect(build_root(set, u), Ray{{1, 3, 5}, {0, 0, -1}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  CHECK(h->point.z == Approx(1));
  CHECK(h->shape == sph);
}

TEST_CASE("csg: flags on a CSG node apply to its children", "[geometry]") {
  ShapeSet set;
  const int a = add(set, Sphere{{0, 0, 0}, 1});
  const int b = add(set, Sphere{{5, 0, 0}, 1});
  const int u = add_csg(set, CsgOp::merge_op, {a, b});
  set.shapes[u].flags = kNoShadow;
  const auto geo = build_root(set, u);
  const Ray r{{0, 0, 5}, {0, 0, -1}};
  CHECK(intersect(geo, r, kMinIsectDepth, kInfinity));
  CHECK_FALSE(intersect(geo, r, kMinIsectDepth, kInfinity, kNoShadow));
  CHECK_FALSE(occluded(geo, r, kMinIsectDepth, kInfinity, kNoShadow));
}

// ----- coincident surfaces -----

TEST_CASE("csg: difference flush with a face has no speckles", "[geometry]") {
  // difference { box{0,1} box{<0.5,0,0>,<1,1,1>} }: POV-Ray's box surfaces count as inside, so
  // the second box's faces flush with the first box's survive (POV-Ray renders the whole cube,
  // the x > 0.5 part with the cutter's surface). Every ray must get that answer.
  ShapeSet set;
  const int a = add(set, Box{{0, 0, 0}, {1, 1, 1}});
  const int b = add(set, Box{{0.5, 0, 0}, {1, 1, 1}});
  const auto geo = build_root(set, add_csg(set, CsgOp::difference_op, {a, b}));
  ShapeSet ref_set;
  const auto ref = build_root(ref_set, add(ref_set, Box{{0, 0, 0}, {1, 1, 1}}));
  const uint64_t seed = 20261213;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int hits = 0, mismatches = 0, cutter = 0;
  for (int i = 0; i < 20000; i++) {
    // Aim at random points on and around the shared face x = 1 and the cut x = 0.5.
    const Vec3 target{i % 2 ? 1.0 : 0.5, uniform(rng, -0.2, 1.2), uniform(rng, -0.2, 1.2)};
    const Vec3 origin = target + 4.0 * random_dir(rng);
    const Ray ray{origin, glm::normalize(target - origin)};
    const auto h = intersect(geo, ray, kMinIsectDepth, kInfinity);
    const auto r = intersect(ref, ray, kMinIsectDepth, kInfinity);
    if (h) hits++;
    if (bool(h) != bool(r) || (h && std::abs(h->t - r->t) > 1e-9)) {
      mismatches++;
      continue;
    }
    if (!h || std::abs(h->point.x - 0.5) < 1e-9) continue;
    const int expected = h->point.x > 0.5 ? b : a;
    if (h->shape != expected) mismatches++;
    if (h->shape == b) {
      cutter++;
      // The cutter's surface bounds the result from inside the cutter: its normal points into it.
      const Vec3 out = r->normal;
      if (glm::dot(h->normal, out) > -0.999) mismatches++;
    }
  }
  CHECK(hits > 1000);
  CHECK(cutter > 1000);
  CHECK(mismatches == 0);
}

TEST_CASE("csg: a subtrahend flush with a plane and a sphere-sphere coincidence are deterministic", "[geometry]") {
  // difference { plane{y,0} box{<-1,-1,-1>,<1,0,1>} }: the box top lies in the plane; both
  // surfaces count as inside: the plane's surface is inside the box, so not in its complement,
  // and is dropped; the box's top is inside the plane and kept (as POV-Ray shows it).
  ShapeSet set;
  const int pl = add(set, Plane{{0, 1, 0}, 0});
  const int bx = add(set, Box{{-1, -1, -1}, {1, 0, 1}});
  const auto geo = build_root(set, add_csg(set, CsgOp::difference_op, {pl, bx}));
  ShapeSet set2;
  const int s1 = add(set2, Sphere{{0, 0, 0}, 1}, rotation({10, 20, 30}));
  const int s2 = add(set2, Sphere{{0, 0, 0}, 1});
  const auto spheres = build_root(set2, add_csg(set2, CsgOp::intersection_op, {s1, s2}));
  const uint64_t seed = 5150;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 3000; i++) {
    const Vec3 o{uniform(rng, -0.9, 0.9), 3.0, uniform(rng, -0.9, 0.9)};
    const Ray down{o, glm::normalize(Vec3(uniform(rng, -0.1, 0.1), -1.0, uniform(rng, -0.1, 0.1)))};
    const auto h = intersect(geo, down, kMinIsectDepth, kInfinity);
    REQUIRE(h);
    const bool over_box = std::abs(h->point.x) < 1.0 - 1e-9 && std::abs(h->point.z) < 1.0 - 1e-9;
    const bool beside = std::abs(h->point.x) > 1.0 + 1e-9 || std::abs(h->point.z) > 1.0 + 1e-9;
    if (over_box) CHECK(h->shape == bx);
    if (beside) CHECK(h->shape == pl);
    CHECK(std::abs(h->point.y) < 1e-9);
    // Identical spheres: both surfaces count as outside the other, so POV-Ray's noise-free
    // answer is "no surface"; it must be that for every ray.
    const Ray in{6.0 * random_dir(rng), Vec3(0.0)};
    CHECK_FALSE(intersect(spheres, Ray{in.origin, glm::normalize(-in.origin)}, kMinIsectDepth, kInfinity));
  }
}

TEST_CASE("csg: boxes sharing a face merge without an inner face, union keeps it", "[geometry]") {
  ShapeSet set;
  const int a = add(set, Box{{0, 0, 0}, {1, 1, 1}});
  const int b = add(set, Box{{1, 0, 0}, {2, 1, 1}});
  ShapeSet set2 = set;
  const auto merged = build_root(set, add_csg(set, CsgOp::merge_op, {a, b}));
  const auto unioned = build_root(set2, add_csg(set2, CsgOp::union_op, {a, b}));
  const uint64_t seed = 77;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int crossings = 0;
  for (int i = 0; i < 5000; i++) {
    // From inside A towards the shared face: the merge shows the far end of B, every time.
    const Vec3 o{uniform(rng, 0.1, 0.9), uniform(rng, 0.05, 0.95), uniform(rng, 0.05, 0.95)};
    Vec3 d = random_dir(rng);
    d.x = std::abs(d.x) + 0.5;
    const Ray ray{o, glm::normalize(d)};
    const auto m = intersect(merged, ray, kMinIsectDepth, kInfinity);
    const auto u = intersect(unioned, ray, kMinIsectDepth, kInfinity);
    REQUIRE(m);
    REQUIRE(u);
    // The merge never stops at the shared face x = 1; the union does whenever it gets there,
    // always on A's side of the tie.
    const bool at_face = std::abs(u->point.x - 1.0) < 1e-9;
    CHECK_FALSE(std::abs(m->point.x - 1.0) < 1e-9);
    if (at_face) {
      crossings++;
      CHECK(u->shape == a);
      CHECK(m->point.x > 1.0);
    }
  }
  CHECK(crossings > 500);
}

TEST_CASE("csg: identical coincident boxes show the first operand, or nothing in a merge", "[geometry]") {
  ShapeSet set;
  const int a = add(set, Box{{0, 0, 0}, {1, 1, 1}}, rotation({10, 20, 30}));
  const int b = add(set, Box{{0, 0, 0}, {1, 1, 1}}, rotation({10, 20, 30}));
  ShapeSet set2 = set, set3 = set;
  const auto geo_u = build_root(set, add_csg(set, CsgOp::union_op, {a, b}));
  const auto geo_i = build_root(set2, add_csg(set2, CsgOp::intersection_op, {a, b}));
  const auto geo_m = build_root(set3, add_csg(set3, CsgOp::merge_op, {b, a}));
  const uint64_t seed = 4242;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int hits = 0;
  for (int i = 0; i < 5000; i++) {
    const Ray ray{6.0 * random_dir(rng), Vec3(0.0)};
    const Ray r{ray.origin, glm::normalize(Vec3(uniform(rng, 0, 1), uniform(rng, 0, 1), uniform(rng, 0, 1)) - ray.origin)};
    const auto u = intersect(geo_u, r, kMinIsectDepth, kInfinity);
    const auto in = intersect(geo_i, r, kMinIsectDepth, kInfinity);
    const auto m = intersect(geo_m, r, kMinIsectDepth, kInfinity);
    REQUIRE(bool(u) == bool(in));
    // Each box's surface is inside the other (box surfaces count as inside): a merge drops both,
    // as POV-Ray does.
    CHECK_FALSE(m);
    if (!u) continue;
    hits++;
    CHECK(u->shape == a);
    CHECK(in->shape == a);
  }
  CHECK(hits > 1000);
}

TEST_CASE("csg: plate minus a union of holes equals the n-ary difference", "[geometry]") {
  auto plate = [](bool as_union) {
    ShapeSet set;
    std::vector<int> holes;
    const int p = add(set, Box{{-5, -0.5, -5}, {5, 0.5, 5}});
    for (int i = 0; i < 20; i++)
      for (int j = 0; j < 20; j++) {
        const double x = -4.75 + 0.5 * i, z = -4.75 + 0.5 * j;
        holes.push_back(add(set, Cylinder{{x, -1, z}, {x, 1, z}, 0.15, false}));
      }
    std::vector<int> ops{p};
    if (as_union) ops.push_back(add_csg(set, CsgOp::union_op, holes));
    else ops.insert(ops.end(), holes.begin(), holes.end());
    return build_root(set, add_csg(set, CsgOp::difference_op, ops));
  };
  const SceneGeometry a = plate(false), b = plate(true);
  const uint64_t seed = 606;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int hits = 0;
  for (int i = 0; i < 5000; i++) {
    const Vec3 o = 8.0 * random_dir(rng);
    const Ray ray{o, glm::normalize(Vec3(uniform(rng, -5, 5), uniform(rng, -0.5, 0.5), uniform(rng, -5, 5)) - o)};
    const auto ha = intersect(a, ray, kMinIsectDepth, kInfinity), hb = intersect(b, ray, kMinIsectDepth, kInfinity);
    REQUIRE(bool(ha) == bool(hb));
    if (!ha) continue;
    hits++;
    CHECK(ha->t == Approx(hb->t).epsilon(1e-12));
    CHECK(ha->shape == hb->shape);
    CHECK(glm::dot(ha->normal, hb->normal) == Approx(1.0));
  }
  CHECK(hits > 2000);
}

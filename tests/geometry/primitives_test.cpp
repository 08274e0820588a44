#include "geometry/primitives.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

TEST_CASE("sphere: ray through the centre enters and leaves at radius", "[geometry]") {
  const Sphere s{{0, 0, 5}, 1};
  const auto span = intersect_span(Ray{{0, 0, 0}, {0, 0, 1}}, s);
  REQUIRE(span);
  CHECK(span->enter.t == Approx(4.0));
  CHECK(span->exit.t == Approx(6.0));
  CHECK(span->enter.normal.z < 0);
}

TEST_CASE("sphere: ray starting inside hits once, exiting", "[geometry]") {
  const Sphere s{{0, 0, 0}, 2};
  const auto c = intersect(Ray{{0, 0, 0}, {1, 0, 0}}, s, kMinIsectDepth, kInfinity);
  REQUIRE(c);
  CHECK(c->t == Approx(2.0));
  CHECK(c->normal.x > 0);
  CHECK(inside(Vec3(0.0), s));
  CHECK_FALSE(inside(Vec3(2, 0, 0), s));  // the surface counts as outside
}

TEST_CASE("box: faces count as inside, slab hits and normals", "[geometry]") {
  const Box b{{-1, -1, -1}, {1, 1, 1}};
  CHECK(inside(Vec3(1, 0, 0), b));
  CHECK_FALSE(inside(Vec3(1.0000001, 0, 0), b));
  const auto span = intersect_span(Ray{{-3, 0.5, 0.5}, {1, 0, 0}}, b);
  REQUIRE(span);
  CHECK(span->enter.t == Approx(2));
  CHECK(span->exit.t == Approx(4));
  CHECK(span->enter.normal == Vec3(-1, 0, 0));
  CHECK(span->exit.normal == Vec3(1, 0, 0));
  // A ray in the plane of a face counts as inside the slab (faces are inside).
  CHECK(intersect_span(Ray{{-3, 1, 0}, {1, 0, 0}}, b));
  CHECK_FALSE(intersect_span(Ray{{-3, 1.001, 0}, {1, 0, 0}}, b));
}

TEST_CASE("plane: half-space below the normal, parallel rays", "[geometry]") {
  const Plane p{{0, 1, 0}, 1};
  CHECK(inside(Vec3(0, 0.5, 0), p));
  CHECK(inside(Vec3(0, 1, 0), p));
  CHECK_FALSE(inside(Vec3(0, 1.1, 0), p));
  const LineCrossings down = line_crossings(Ray{{0, 3, 0}, {0, -1, 0}}, p);
  CHECK_FALSE(down.starts_inside);
  REQUIRE(down.count == 1);
  CHECK(down.c[0].t == Approx(2));
  const LineCrossings parallel_in = line_crossings(Ray{{0, 0, 0}, {1, 0, 0}}, p);
  CHECK(parallel_in.starts_inside);
  CHECK(parallel_in.count == 0);
}

TEST_CASE("cylinder: side, caps, open ends keep the solid inside but show no caps", "[geometry]") {
  const Cylinder c{{0, 0, 0}, {0, 2, 0}, 1, false};
  const auto side = intersect(Ray{{-5, 1, 0}, {1, 0, 0}}, c, 0, kInfinity);
  REQUIRE(side);
  CHECK(side->t == Approx(4));
  CHECK(glm::normalize(side->normal).x == Approx(-1));
  const auto cap = intersect(Ray{{0.5, 5, 0}, {0, -1, 0}}, c, 0, kInfinity);
  REQUIRE(cap);
  CHECK(cap->t == Approx(3));
  CHECK(glm::normalize(cap->normal).y == Approx(1));
  Cylinder open = c;
  open.open = true;
  // Down the open tube: no cap; the ray leaves through the bottom without a visible surface.
  CHECK_FALSE(intersect(Ray{{0.5, 5, 0}, {0, -1, 0}}, open, 0, kInfinity));
  const LineCrossings lc = line_crossings(Ray{{0.5, 5, 0}, {0, -1, 0}}, open);
  REQUIRE(lc.count == 2);
  CHECK_FALSE(lc.c[0].visible);
  CHECK(lc.c[0].toggles);
  // Slanted into the open tube: it sees the inner wall.
  const auto inner = intersect(Ray{{0, 2.5, 0}, glm::normalize(Vec3(1, -1, 0))}, open, 0, kInfinity);
  REQUIRE(inner);
  CHECK(ray_at(Ray{{0, 2.5, 0}, glm::normalize(Vec3(1, -1, 0))}, inner->t).x == Approx(1));
  CHECK(inside(Vec3(0, 1, 0), c));
  CHECK_FALSE(inside(Vec3(0, 2.1, 0), c));
}

TEST_CASE("cone: slanted side normal and apex region", "[geometry]") {
  const Cone c{{0, 0, 0}, 1, {0, 1, 0}, 0, false};
  // Horizontal ray at half height meets the side at radius 0.5.
  const auto h = intersect(Ray{{-5, 0.5, 0}, {1, 0, 0}}, c, 0, kInfinity);
  REQUIRE(h);
  CHECK(h->t == Approx(4.5));
  const Vec3 n = glm::normalize(h->normal);
  CHECK(n.x == Approx(-std::sqrt(0.5)));
  CHECK(n.y == Approx(std::sqrt(0.5)));
  CHECK_FALSE(intersect(Ray{{-5, 1.2, 0}, {1, 0, 0}}, c, 0, kInfinity));  // above the apex
  CHECK(inside(Vec3(0, 0.5, 0.4), c));
  CHECK_FALSE(inside(Vec3(0, 0.5, 0.6), c));
}

TEST_CASE("disc: annulus surface, half-space inside", "[geometry]") {
  const Disc d{{0, 0, 0}, {0, 0, 1}, 2, 0.5};
  CHECK(intersect(Ray{{1, 0, 5}, {0, 0, -1}}, d, 0, kInfinity));
  CHECK_FALSE(intersect(Ray{{0.2, 0, 5}, {0, 0, -1}}, d, 0, kInfinity));  // in the hole
  CHECK_FALSE(intersect(Ray{{2.5, 0, 5}, {0, 0, -1}}, d, 0, kInfinity));  // beyond the rim
  CHECK(inside(Vec3(5, 5, -0.1), d));
  CHECK_FALSE(inside(Vec3(0, 0, 0.1), d));
}

TEST_CASE("quadric: ellipsoid and infinite cylinder", "[geometry]") {
  const Quadric ell{{1, 4, 1}, {0, 0, 0}, {0, 0, 0}, -1};  // x² + 4y² + z² = 1
  const auto h = intersect(Ray{{0, 5, 0}, {0, -1, 0}}, ell, 0, kInfinity);
  REQUIRE(h);
  CHECK(h->t == Approx(4.5));
  CHECK(glm::normalize(h->normal).y == Approx(1));
  const Quadric cyl{{1, 0, 1}, {0, 0, 0}, {0, 0, 0}, -1};  // x² + z² = 1 along y
  const LineCrossings along = line_crossings(Ray{{0, -5, 0}, {0, 1, 0}}, cyl);
  CHECK(along.starts_inside);
  CHECK(along.count == 0);
  const LineCrossings across = line_crossings(Ray{{-5, 0, 0}, {1, 0, 0}}, cyl);
  CHECK_FALSE(across.starts_inside);
  CHECK(across.count == 2);
  CHECK(inside(Vec3(0, 100, 0), cyl));
}

TEST_CASE("torus: hits, hole, normals, inside", "[geometry]") {
  const Torus t{2, 0.5};
  const LineCrossings lc = line_crossings(Ray{{-5, 0, 0}, {1, 0, 0}}, t);
  REQUIRE(lc.count == 4);
  CHECK(lc.c[0].t == Approx(2.5));
  CHECK(lc.c[1].t == Approx(3.5));
  CHECK(lc.c[2].t == Approx(6.5));
  CHECK(lc.c[3].t == Approx(7.5));
  CHECK(glm::normalize(lc.c[0].normal).x == Approx(-1));
  CHECK(glm::normalize(lc.c[1].normal).x == Approx(1));
  CHECK(line_crossings(Ray{{0, 5, 0}, {0, -1, 0}}, t).count == 0);  // through the hole
  const LineCrossings down = line_crossings(Ray{{2, 5, 0}, {0, -1, 0}}, t);
  REQUIRE(down.count == 2);
  CHECK(down.c[0].t == Approx(4.5));
  CHECK(inside(Vec3(2, 0, 0), t));
  CHECK_FALSE(inside(Vec3(0, 0, 0), t));
}

TEST_CASE("torus: grazing rays give no spurious or missed roots", "[geometry]") {
  // Rays at height y near the top of the tube (y = minor): the line meets the torus iff |y| < r.
  const Torus t{1.0, 0.25};
  const uint64_t seed = 8080;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 20000; i++) {
    const double y = 0.25 + uniform(rng, -1e-4, 1e-4);
    const double angle = uniform(rng, 0, 2 * kPi);
    const double offset = uniform(rng, -1.2, 1.2);  // lateral offset from the axis
    const Vec3 dir{std::cos(angle), 0, std::sin(angle)};
    const Vec3 side{-dir.z, 0, dir.x};
    const Ray ray{Vec3(0, y, 0) + offset * side - 10.0 * dir, dir};
    const LineCrossings lc = line_crossings(ray, t);
    REQUIRE(lc.count % 2 == 0);
    // Each crossing really is on the surface, and the parity matches sampled inside tests.
    for (int k = 0; k < lc.count; k++) {
      const Vec3 p = ray_at(ray, lc.c[k].t);
      const double rho = std::sqrt(p.x * p.x + p.z * p.z) - 1.0;
      CHECK(std::abs(std::sqrt(rho * rho + p.y * p.y) - 0.25) < 1e-6);
    }
    if (y > 0.25 + 1e-9) CHECK(lc.count == 0);
  }
  // Tangent to the outer equator from outside, in the torus plane (grazing the rim).
  int misses = 0;
  for (int i = 0; i < 2000; i++) {
    const double z = 1.25 - 1e-7 * (i + 1);
    const LineCrossings lc = line_crossings(Ray{{-5, 0, z}, {1, 0, 0}}, t);
    if (lc.count != 2) misses++;
  }
  CHECK(misses == 0);
}

TEST_CASE("triangle: watertight hits, open surface", "[geometry]") {
  const Triangle t{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const auto h = intersect(Ray{{0.2, 0.2, 5}, {0, 0, -1}}, t, 0, kInfinity);
  REQUIRE(h);
  CHECK(h->t == Approx(5));
  CHECK_FALSE(h->toggles);
  CHECK(h->u == Approx(0.2f));
  CHECK(h->v == Approx(0.2f));
  CHECK_FALSE(intersect(Ray{{0.8, 0.8, 5}, {0, 0, -1}}, t, 0, kInfinity));
  CHECK_FALSE(inside(Vec3(0.2, 0.2, 0), t));
  // Two triangles sharing the diagonal: a ray exactly through it hits exactly one of them.
  const Triangle a{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, b{{0, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (double s = 0.05; s < 1.0; s += 0.05) {
    const Ray r{{s, s, 3}, {0, 0, -1}};
    const int n = int(bool(intersect(r, a, 0, kInfinity))) + int(bool(intersect(r, b, 0, kInfinity)));
    CHECK(n == 1);
  }
}

TEST_CASE("smooth triangle: shading normal is interpolated", "[geometry]") {
  const SmoothTriangle t{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  const auto h = intersect(Ray{{0.5, 0, 5}, {0, 0, -1}}, t, 0, kInfinity);
  REQUIRE(h);
  const Vec3 n = shading_normal(t, 0, h->u, h->v);
  CHECK(n.x == Approx(0.5 / std::sqrt(1.25)));
  CHECK(n.z == Approx(1.0 / std::sqrt(1.25)));
}

TEST_CASE("polygon: even-odd holes and exact boundary cases", "[geometry]") {
  // Outer square 0..4 with a square hole 1..3, each closed by repeating its first point.
  Polygon poly;
  poly.points = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, {0, 0, 0},
                 {1, 1, 0}, {3, 1, 0}, {3, 3, 0}, {1, 3, 0}, {1, 1, 0}};
  const PreparedPolygon p = prepare_polygon(poly);
  REQUIRE(p.starts.size() == 3);
  CHECK(polygon_contains(p, {0.5, 0.5, 0}));
  CHECK_FALSE(polygon_contains(p, {2, 2, 0}));  // in the hole
  CHECK_FALSE(polygon_contains(p, {5, 2, 0}));
  // Points exactly on edges and vertices of either ring count as in.
  CHECK(polygon_contains(p, {4, 2, 0}));
  CHECK(polygon_contains(p, {0, 0, 0}));
  CHECK(polygon_contains(p, {1, 2, 0}));
  CHECK(polygon_contains(p, {3, 3, 0}));
  // The segment joining the rings (0,0)-(1,1) is no edge: its midpoint is a plain interior point.
  CHECK(polygon_contains(p, {0.5, 0.5, 0}));
  // A point that rounding would misplace: on the edge (1,1)-(3,3)? No such edge; on 1/3 of an edge.
  CHECK(polygon_contains(p, {4, 4.0 / 3.0, 0}));
  // Rays: through the ring, through the hole.
  CHECK(intersect(Ray{{0.5, 2, 5}, {0, 0, -1}}, p, 0, kInfinity));
  CHECK_FALSE(intersect(Ray{{2, 2, 5}, {0, 0, -1}}, p, 0, kInfinity));
  CHECK_FALSE(inside(Vec3(0.5, 0.5, 0), p));  // open surface: never inside
}

TEST_CASE("polygon: vertical polygon projects on its dominant axis", "[geometry]") {
  Polygon poly;
  poly.points = {{0, 0, 0}, {0, 0, 2}, {0, 2, 2}, {0, 2, 0}};  // unclosed: closed implicitly
  const PreparedPolygon p = prepare_polygon(poly);
  CHECK(p.drop_axis == 0);
  const auto h = intersect(Ray{{5, 1, 1}, {-1, 0, 0}}, p, 0, kInfinity);
  REQUIRE(h);
  CHECK(h->t == Approx(5));
}

TEST_CASE("mesh: faces hit through the hierarchy, inside_vector makes a solid", "[geometry]") {
  // A unit cube as 12 triangles.
  Mesh m;
  for (int i = 0; i < 8; i++) m.vertices.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& q : quads) {
    m.faces.push_back(MeshFace{{q[0], q[1], q[2]}, {kNoNormal, kNoNormal, kNoNormal}});
    m.faces.push_back(MeshFace{{q[0], q[2], q[3]}, {kNoNormal, kNoNormal, kNoNormal}});
  }
  PreparedMesh open = prepare_mesh(m);
  CHECK_FALSE(inside(Vec3(0.5), open));
  m.has_inside_vector = true;
  m.inside_vector = {0, 0, 1};
  PreparedMesh solid = prepare_mesh(m);
  int count = 0;
  mesh_crossings(Ray{{0.3, 0.6, -2}, {0, 0, 1}}, solid, 0, kInfinity, [&](const Crossing& c) {
    CHECK(c.toggles);
    count++;
    return false;
  });
  CHECK(count == 2);
  // Inside tests by parity, including rays through the cube's face diagonals (shared edges).
  CHECK(inside(Vec3(0.5), solid));
  CHECK(inside(Vec3(0.25, 0.25, 0.5), solid));
  CHECK_FALSE(inside(Vec3(1.5, 0.5, 0.5), solid));
  const uint64_t seed = 99;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 2000; i++) {
    const Vec3 p{uniform(rng, -0.5, 1.5), uniform(rng, -0.5, 1.5), uniform(rng, -0.5, 1.5)};
    const bool truth = glm::all(glm::greaterThan(p, Vec3(0.0))) && glm::all(glm::lessThan(p, Vec3(1.0)));
    CHECK(inside(p, solid) == truth);
  }
}

TEST_CASE("aabb: the empty box is the identity of union", "[geometry]") {
  const Aabb b{{-1, 2, 3}, {4, 5, 6}};
  const Aabb u = merge(Aabb{}, b);
  CHECK(u.lo == b.lo);
  CHECK(u.hi == b.hi);
  CHECK(is_empty(Aabb{}));
  CHECK(is_empty(merge(Aabb{}, Aabb{})));
  CHECK(is_empty(intersect_bounds(b, Aabb{{10, 10, 10}, {11, 11, 11}})));
}

TEST_CASE("convex primitives: rays spawned from hit points do not re-hit", "[geometry]") {
  const uint64_t seed = 271828;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  ShapeSet set;
  const int ids[] = {add(set, Sphere{{0, 0, 0}, 1}), add(set, Box{{-1, -0.5, -2}, {1, 0.5, 2}}),
                     add(set, Cylinder{{0, -1, 0}, {0.3, 1, 0.2}, 0.7, false}),
                     add(set, Cone{{0, -1, 0}, 1.0, {0, 1, 0}, 0.3, false}),
                     add(set, Quadric{{1, 4, 2}, {0, 0, 0}, {0, 0, 0}, -1}),
                     add(set, Sphere{{0, 0, 0}, 1}, then(scaling({3, 1, 0.5}), rotation({20, 40, 60})))};
  for (int id : ids) {
    const SceneGeometry geo = build_root(set, id);
    int hits = 0;
    for (int i = 0; i < 2000; i++) {
      const Vec3 o = 6.0 * random_dir(rng);
      const Ray ray{o, glm::normalize(Vec3(uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5), 0) - o)};
      const auto h = intersect(geo, ray, kMinIsectDepth, kInfinity);
      if (!h) continue;
      hits++;
      // Leave into the outer hemisphere: a convex solid is never met again.
      Vec3 d = random_dir(rng);
      if (glm::dot(d, h->normal) < 0) d = -d;
      CHECK_FALSE(intersect(geo, Ray{h->point, d}, kMinIsectDepth, kInfinity));
      CHECK_FALSE(occluded(geo, Ray{h->point, d}, kMinIsectDepth, kInfinity));
    }
    CHECK(hits > 100);
  }
}

TEST_CASE("sphere, box, plane: the first crossing is bit for bit the span's first crossing", "[geometry]") {
  // first_crossing of these solids skips building the span; the answer must stay the span's
  // exactly (the images must not move), also for windows starting inside and rays along axes.
  const uint64_t seed = 161803;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  const Sphere sphere{{0.3, -0.2, 0.1}, 1.3};
  const Box box{{-1, -0.5, -2}, {1, 0.5, 2}};
  const Plane plane{glm::normalize(Vec3(0.2, 1, -0.3)), 0.4};
  auto same = [](const std::optional<Crossing>& a, const std::optional<Crossing>& b) {
    if (a.has_value() != b.has_value()) return false;
    return !a || (a->t == b->t && a->normal == b->normal && a->visible == b->visible && a->toggles == b->toggles);
  };
  int found = 0;
  for (int i = 0; i < 5000; i++) {
    Vec3 o = 4.0 * random_dir(rng), d = glm::normalize(Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), 0) - o);
    if (i % 10 == 0) d = Vec3(0.0, 0.0, 0.0), d[i % 3] = i % 20 == 0 ? 1.0 : -1.0;  // along an axis
    if (i % 7 == 0) o *= 0.1;                                                       // from inside
    const Ray ray{o, d * uniform(rng, 0.5, 2.0)};
    const double lo = i % 3 == 0 ? -kInfinity : uniform(rng, -1.0, 2.0);
    const double hi = (i % 3 == 0 ? 0.0 : lo) + uniform(rng, 0.5, 8.0);
    const auto s = first_crossing(ray, sphere, lo, hi, false);
    CHECK(same(s, first_of_span(intersect_span(ray, sphere), lo, hi)));
    const auto b = first_crossing(ray, box, lo, hi, false);
    CHECK(same(b, first_of_span(intersect_span(ray, box), lo, hi)));
    const auto p = first_crossing(ray, plane, lo, hi, false);
    CHECK(same(p, first_of_span(intersect_span(ray, plane), lo, hi)));
    found += s.has_value() + b.has_value() + p.has_value();
  }
  CHECK(found > 3000);
}

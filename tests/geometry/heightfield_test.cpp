// Height fields: hits on flat and sloped grids from above and below, the open sides, water_level,
// POV-Ray's inside test (unbounded below), smooth normals, and the seeded crossings-against-inside
// checks alone, transformed and in CSG with a box and a sphere.
#include "geometry/primitives.h"

#include "tests/geometry/solid_checks.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

namespace {

// A width × depth grid with heights f(x, z) (raw, 0..65535).
template <class F>
HeightField grid(int width, int depth, F f) {
  HeightField h;
  h.width = width;
  h.depth = depth;
  auto heights = std::make_shared<std::vector<uint16_t>>(size_t(width) * depth);
  for (int z = 0; z < depth; z++)
    for (int x = 0; x < width; x++) (*heights)[size_t(z) * width + x] = uint16_t(f(x, z));
  h.heights = heights;
  return h;
}

PreparedHeightField prepared(const HeightField& h) {
  PrepareContext ctx;
  return prepare(h, Transform{}, ctx).geom;
}

std::vector<Crossing> crossings(const PreparedHeightField& h, const Ray& ray) {
  CrossingList out;
  line_crossings(ray, h, -kInfinity, kInfinity, out);
  return out.items;
}

// A bumpy grid for the property checks.
HeightField bumpy() {
  return grid(9, 7, [](int x, int z) { return 20000 + 15000 * std::sin(x * 1.3) * std::cos(z * 0.9) + 2000 * x; });
}


TEST_CASE("height_field: a flat grid is hit once from above at its height", "[geometry]") {
  const PreparedHeightField h = prepared(grid(3, 3, [](int, int) { return 32768; }));
  const auto first = first_crossing(Ray{{0.3, 2.0, 0.4}, {0, -1, 0}}, h, 1e-6, kInfinity, false);
  REQUIRE(first);
  CHECK(first->t == Approx(1.5));
  CHECK(glm::normalize(first->normal).y == Approx(1.0));
  const auto all = crossings(h, Ray{{0.3, 2.0, 0.4}, {0, -1, 0}});
  REQUIRE(all.size() == 1);  // straight down: into the unbounded inside, never out
  CHECK(all[0].visible);
}

TEST_CASE("height_field: the inside is under the surface, over the square, unbounded below", "[geometry]") {
  const PreparedHeightField h = prepared(grid(3, 3, [](int, int) { return 32768; }));
  CHECK(inside(Vec3(0.5, 0.2, 0.5), h));
  CHECK_FALSE(inside(Vec3(0.5, 0.7, 0.5), h));
  CHECK(inside(Vec3(0.5, -50.0, 0.5), h));
  CHECK_FALSE(inside(Vec3(1.5, 0.2, 0.5), h));
  CHECK_FALSE(inside(Vec3(0.5, 0.2, -0.1), h));
  // The far sides are open: x = 1 and z = 1 are outside, as in POV-Ray.
  CHECK_FALSE(inside(Vec3(1.0, 0.2, 0.5), h));
}

TEST_CASE("height_field: a ray through the sides crosses no surface but changes the inside", "[geometry]") {
  const PreparedHeightField h = prepared(grid(3, 3, [](int, int) { return 32768; }));
  const auto all = crossings(h, Ray{{-1.0, 0.25, 0.5}, {1, 0, 0}});
  REQUIRE(all.size() == 2);
  CHECK(all[0].t == Approx(1.0));
  CHECK(all[1].t == Approx(2.0));
  CHECK_FALSE(all[0].visible);
  CHECK_FALSE(all[1].visible);
  CHECK_FALSE(first_crossing(Ray{{-1.0, 0.25, 0.5}, {1, 0, 0}}, h, 1e-6, kInfinity, false));
}

TEST_CASE("height_field: a slope along x is hit where the ray meets the plane", "[geometry]") {
  // Heights 0 at x = 0 up to 65535 at x = 1: y = x * 65535 / 65536.
  const PreparedHeightField h = prepared(grid(2, 2, [](int x, int) { return x * 65535; }));
  const double k = 65535.0 / 65536.0;
  // Along +x at y = 0.5: enters under the slope... from the left the ray is above it until x = 0.5 / k.
  const auto all = crossings(h, Ray{{-1.0, 0.5, 0.5}, {1, 0, 0}});
  REQUIRE(all.size() == 2);
  CHECK(all[0].visible);
  CHECK(all[0].t == Approx(1.0 + 0.5 / k));
  CHECK_FALSE(all[1].visible);  // leaving by the open side x = 1
  CHECK(all[1].t == Approx(2.0));
  const Vec3 n = glm::normalize(all[0].normal);
  CHECK(n.x < 0.0);
  CHECK(n.y > 0.0);
}

TEST_CASE("height_field: below water_level the surface is cut off and the floor is inside", "[geometry]") {
  // A valley: heights 0 in the middle column, high at the sides.
  HeightField hf = grid(3, 2, [](int x, int) { return x == 1 ? 0 : 60000; });
  hf.water_level = 0.25;
  const PreparedHeightField h = prepared(hf);
  CHECK(bounds(h).lo.y == Approx(0.25 - 0.001 / 65536.0));
  // Straight down at the valley's bottom: no surface above the water, the inside begins at it.
  const auto all = crossings(h, Ray{{0.5, 2.0, 0.5}, {0, -1, 0}});
  REQUIRE(all.size() == 1);
  CHECK_FALSE(all[0].visible);
  CHECK(all[0].t == Approx(2.0 - 0.25).epsilon(1e-6));
  CHECK(inside(Vec3(0.5, 0.2, 0.5), h));
  CHECK_FALSE(inside(Vec3(0.5, 0.3, 0.5), h));
}

TEST_CASE("height_field: smooth normals are POV-Ray's blend of its quantized vertex normals", "[geometry]") {
  // Flat: every vertex normal is straight up.
  HeightField flat_hf = grid(3, 3, [](int, int) { return 30000; });
  flat_hf.smooth = true;
  const PreparedHeightField flat = prepared(flat_hf);
  const auto up = first_crossing(Ray{{0.3, 2.0, 0.6}, {0, -1, 0}}, flat, 1e-6, kInfinity, false);
  REQUIRE(up);
  const Vec3 n_up = glm::normalize(shading_normal(flat, up->face, up->u, up->v));
  CHECK(n_up.y == Approx(1.0));
  // A slope of 20000 raw units per cell: the raw vertex normal (-20000, 1, 0) is stored in shorts,
  // so its tiny y part becomes 1/32767, and that, scaled to object space, is the normal.
  HeightField slope_hf = grid(3, 3, [](int x, int) { return x * 20000; });
  slope_hf.smooth = true;
  const PreparedHeightField slope = prepared(slope_hf);
  const auto hit = first_crossing(Ray{{0.25, 2.0, 0.25}, {0, -1, 0}}, slope, 1e-6, kInfinity, false);
  REQUIRE(hit);
  const Vec3 raw = glm::normalize(Vec3(-20000.0, 1.0, 0.0));
  const Vec3 stored(double(short(32767 * raw.x)) / 32767.0, double(short(32767 * raw.y)) / 32767.0, 0.0);
  const Vec3 expected = glm::normalize(stored * Vec3(2.0, 65536.0, 2.0));
  const Vec3 smooth = glm::normalize(shading_normal(slope, hit->face, hit->u, hit->v));
  CHECK(smooth.x == Approx(expected.x));
  CHECK(smooth.y == Approx(expected.y));
  CHECK(std::abs(smooth.z) < 1e-9);
}

// The crossings-against-inside and nearest-surface checks of solid_checks.h, with the rays aimed
// at `target`: a height field's inside reaches down without end, so a union's box is all space.
void check_csg(const HeightField& hf, uint64_t seed, int rays) {
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int checked = 0, hits = 0;
  for (const CsgOp op : {CsgOp::union_op, CsgOp::merge_op, CsgOp::intersection_op, CsgOp::difference_op}) {
    INFO("operation " << int(op));
    ShapeSet set;
    const int a = add(set, hf, random_transform(rng));
    const Aabb b = shape_bounds(set, a);
    const Vec3 c = 0.5 * (b.lo + b.hi), e = 0.5 * (b.hi - b.lo);
    const int box = add(set, Box{c - e * Vec3(0.9, 0.3, 0.7), c + e * Vec3(0.2, 0.8, 0.4)});
    const int sphere = add(set, Sphere{c + e * Vec3(0.3, -0.2, 0.1), 0.5 * glm::length(e)});
    const int root = add_csg(set, op, {a, box, sphere});
    CsgProgram prog;
    const int node = compile_shape(set, root, CompileParent{}, false, prog);
    int bad_spans = 0, bad_nearest = 0;
    CsgScratch sc;
    for (int r = 0; r < rays; r++) {
      const Ray ray = random_ray_at(rng, b);
      bad_spans += span_mismatches(prog, node, ray, 1e-6, checked);
      std::vector<std::pair<double, int>> cands;
      pov_candidates(prog, node, ray, cands);
      std::optional<std::pair<double, int>> pov;
      for (auto& cand : cands)
        if (cand.first > kMinIsectDepth && (!pov || cand.first < pov->first)) pov = cand;
      const auto ours = nearest_surface(prog, node, make_csg_ray(ray), kMinIsectDepth, kInfinity, 0, sc);
      if (ours) hits++;
      const bool same = bool(pov) == bool(ours) &&
                        (!ours || (std::abs(pov->first - ours->t) < 1e-7 && pov->second == ours->leaf_node));
      bad_nearest += !same;
    }
    CHECK(bad_spans == 0);
    CHECK(bad_nearest == 0);
  }
  CHECK(checked > rays * 10);
  CHECK(hits > rays / 2);
}

}  // namespace

TEST_CASE("height_field: crossings agree with the inside test, alone and transformed", "[geometry]") {
  for (const uint64_t seed : {20261218u, 4242u}) {
    INFO("seed " << seed);
    std::mt19937_64 rng(seed);
    HeightField hf = bumpy();
    if (seed == 4242u) hf.water_level = 0.35;
    int checked = 0;
    for (int k = 0; k < 4; k++) {
      ShapeSet set;
      const int id = k == 0 ? add(set, hf) : add(set, hf, random_transform(rng));
      CsgProgram prog;
      const int node = compile_shape(set, id, CompileParent{}, false, prog);
      const Aabb box = shape_bounds(set, id);
      int bad = 0;
      for (int r = 0; r < 300; r++) bad += span_mismatches(prog, node, random_ray_at(rng, box), 1e-6, checked);
      CHECK(bad == 0);
    }
    CHECK(checked > 3000);
  }
}

TEST_CASE("height_field: crossings agree in CSG with a box and a sphere", "[geometry]") {
  check_csg(bumpy(), 20261218, 200);
  HeightField water = bumpy();
  water.water_level = 0.35;
  check_csg(water, 4242, 200);
}

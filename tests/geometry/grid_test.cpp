#include "geometry/grid.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

#include <sstream>

using namespace solidray;
using namespace solidray::test;

namespace {

SceneGeometry build_with(const ShapeSet& set, Accel accel) {
  GeometryOptions options;
  options.accel = accel;
  return build_geometry(set, options);
}

std::string describe(const Ray& ray) {
  std::ostringstream s;
  s.precision(17);
  s << "ray o=(" << ray.origin.x << ", " << ray.origin.y << ", " << ray.origin.z << ") d=(" << ray.dir.x
    << ", " << ray.dir.y << ", " << ray.dir.z << ")";
  return s.str();
}

// Rays of every kind the grid must handle: from inside the scene and from far outside, aimed at
// it or not, and parallel to an axis (with origins on cell-aligned coordinates now and then).
Ray random_ray(std::mt19937_64& rng, double size) {
  const int kind = int(rng() % 5);
  const Vec3 target = rand_point(rng, size);
  switch (kind) {
    case 0:
      return {rand_point(rng, size * 1.2), random_dir(rng)};
    case 1: {
      const Vec3 o = 3.0 * size * random_dir(rng);
      return {o, glm::normalize(target - o)};
    }
    case 2:
      return {3.0 * size * random_dir(rng), random_dir(rng)};
    default: {
      Vec3 d{0.0};
      d[rng() % 3] = rng() % 2 ? 1.0 : -1.0;
      Vec3 o = kind == 3 ? target : target - 3.0 * size * d;
      if (rng() % 3 == 0) o = glm::round(o);  // on whole coordinates: faces and cell boundaries
      return {o, d};
    }
  }
}

// Compares BVH and grid with testing every item on every ray (Accel::none) on `rays` random rays;
// returns the number of rays that hit something.
int check_same(const ShapeSet& set, std::mt19937_64& rng, double size, int rays,
               Ray (*make_ray)(std::mt19937_64&, double) = random_ray) {
  const SceneGeometry bvh = build_with(set, Accel::bvh);
  const SceneGeometry grid = build_with(set, Accel::grid);
  const SceneGeometry none = build_with(set, Accel::none);
  REQUIRE(grid.grid.item_count == int(grid.items.size() + grid.spheres.size()));
  QueryScratch scratch_bvh, scratch_grid, scratch_none;
  ShadowCache cache_bvh, cache_grid;
  int hits = 0;
  for (int r = 0; r < rays; r++) {
    const Ray ray = make_ray(rng, size);
    INFO(describe(ray));
    const auto a = intersect(bvh, ray, kMinIsectDepth, kInfinity, 0, scratch_bvh);
    const auto b = intersect(grid, ray, kMinIsectDepth, kInfinity, 0, scratch_grid);
    const auto brute = intersect(none, ray, kMinIsectDepth, kInfinity, 0, scratch_none);
    REQUIRE(a.has_value() == b.has_value());
    REQUIRE(brute.has_value() == a.has_value());
    if (a) {
      hits++;
      REQUIRE(a->t == b->t);
      REQUIRE(a->shape == b->shape);
      REQUIRE(a->face == b->face);
      REQUIRE(a->normal == b->normal);
      REQUIRE(a->shading_normal == b->shading_normal);
      REQUIRE(a->point == b->point);
      REQUIRE(brute->t == a->t);
      REQUIRE(brute->shape == a->shape);
      REQUIRE(brute->normal == a->normal);
    }
    // A window ending early (shadow rays through transparent objects are closest-hit queries).
    const double t_end = uniform(rng, 0.0, 2.5 * size);
    const auto a_end = intersect(bvh, ray, kMinIsectDepth, t_end, 0, scratch_bvh);
    const auto b_end = intersect(grid, ray, kMinIsectDepth, t_end, 0, scratch_grid);
    REQUIRE(a_end.has_value() == b_end.has_value());
    if (a_end) {
      REQUIRE(a_end->t == b_end->t);
      REQUIRE(a_end->shape == b_end->shape);
      REQUIRE(a_end->normal == b_end->normal);
    }
    // Shadow rays: to a random distance, and with the per-light caches both sides keep. (Where
    // no culling box is smaller than its surface, occluded agrees with intersect; csg_property_test
    // checks that.)
    const double t_max = uniform(rng, 0.0, 2.5 * size);
    const bool blocked = occluded(bvh, ray, kMinIsectDepth, t_max, 0, scratch_bvh);
    REQUIRE(occluded(grid, ray, kMinIsectDepth, t_max, 0, scratch_grid) == blocked);
    REQUIRE(occluded(grid, ray, kMinIsectDepth, t_max, 0, scratch_grid, cache_grid) ==
            occluded(bvh, ray, kMinIsectDepth, t_max, 0, scratch_bvh, cache_bvh));
  }
  return hits;
}

int cells(const Grid& g) { return g.res[0] * g.res[1] * g.res[2]; }

}  // namespace

TEST_CASE("grid: resolution follows the item count and the extents, flat layers get one cell", "[geometry][grid]") {
  std::vector<Aabb> boxes;
  for (int i = 0; i < 1000; i++) {
    const double x = i % 40, y = i / 40;
    boxes.push_back({{x, y, 0}, {x + 0.5, y + 0.5, 0}});  // a 40 x 25 layer, zero extent in z
  }
  const Grid g = make_grid(boxes);
  CHECK(g.res[2] == 1);
  CHECK(g.res[0] > g.res[1]);
  CHECK(cells(g) >= 1000);
  CHECK(cells(g) <= 8000);
  // Every item is listed, each cell's list is sorted.
  std::vector<int> seen(boxes.size(), 0);
  for (int c = 0; c < cells(g); c++)
    for (uint32_t i = g.cell_start[c]; i < g.cell_start[c + 1]; i++) {
      seen[g.items[i]] = 1;
      if (i > g.cell_start[c]) CHECK(g.items[i - 1] < g.items[i]);
    }
  CHECK(std::count(seen.begin(), seen.end(), 1) == 1000);

  GridSettings capped;
  capped.max_cells = 300;
  CHECK(cells(make_grid(boxes, capped)) <= 300);
  CHECK(make_grid({}).cell_start.empty());
  CHECK(make_grid({Aabb{}}).cell_start.empty());  // the empty box is left out
  const Grid one = make_grid({Aabb{{-1, -1, -1}, {1, 1, 1}}});
  CHECK(one.items.size() >= 1);
  // Large overlapping boxes make a coarser grid rather than huge cell lists.
  std::vector<Aabb> big;
  for (int i = 0; i < 2000; i++) big.push_back({{-100.0 + i * 1e-3, -100, -100}, {100, 100, 100}});
  big.push_back({{-101, -101, -101}, {-100.5, -100.5, -100.5}});
  const Grid coarse = make_grid(big);
  CHECK(coarse.items.size() <= 32 * big.size());
}

TEST_CASE("grid: traversal visits each item once and reaches every box the ray meets", "[geometry][grid]") {
  const uint64_t seed = 404;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  std::vector<Aabb> boxes;
  for (int i = 0; i < 3000; i++) {
    const Vec3 c = rand_point(rng, 10);
    const Vec3 e{uniform(rng, 0.01, 1), uniform(rng, 0.01, 1), uniform(rng, 0.01, 1)};
    boxes.push_back({c - e, c + e});
  }
  const Grid g = make_grid(boxes);
  REQUIRE(cells(g) > 1000);
  GridMailbox mailbox;
  for (int r = 0; r < 500; r++) {
    const Ray ray = random_ray(rng, 10);
    INFO(describe(ray));
    std::vector<int> visits(boxes.size(), 0);
    double t_max = kInfinity;
    traverse_grid(g, ray, 0.0, t_max, mailbox, [&](int item, double&) {
      visits[item]++;
      return false;
    });
    const BvhRay br = make_bvh_ray(ray);
    for (int i = 0; i < int(boxes.size()); i++) {
      CHECK(visits[i] <= 1);
      if (hit_box(br, boxes[i], 0.0, kInfinity)) CHECK(visits[i] == 1);
    }
  }
}

TEST_CASE("grid: random spheres and boxes give the BVH's hits exactly", "[geometry][grid]") {
  const uint64_t seed = 4001;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  ShapeSet set;
  for (int i = 0; i < 600; i++) {
    const Vec3 c = rand_point(rng, 20);
    const double r = uniform(rng, 0.1, 1.5);
    if (i % 2)
      set.roots.push_back(add(set, Sphere{c, r}));
    else
      set.roots.push_back(add(set, Box{c - Vec3(r, 0.5 * r, r), c + Vec3(0.7 * r, r, 0.3 * r)}));
  }
  // One long object across many cells.
  set.roots.push_back(add(set, Box{{-20, -0.2, -0.2}, {20, 0.2, 0.2}}));
  // Compact spheres of the set, some coinciding with sphere shapes (ties decided by shape index).
  for (int i = 0; i < 300; i++) {
    const Shape& twin = set.shapes[set.roots[2 * i + 1]];
    const Sphere s = i % 3 == 0 ? std::get<Sphere>(twin.geom) : Sphere{rand_point(rng, 20), uniform(rng, 0.1, 1.5)};
    set.spheres.push_back({s, kNoMaterial, i % 7 == 0 ? uint32_t(kNoShadow) : 0u});
  }
  CHECK(check_same(set, rng, 20, 4000) > 1000);
}

TEST_CASE("grid: CSG objects give the BVH's hits exactly", "[geometry][grid]") {
  const uint64_t seed = 4002;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  ShapeSet set;
  for (int i = 0; i < 150; i++) {
    const int id = random_tree(set, rng, 1 + i % 3, true);
    set_transform(set, id, then(transform_of(set, set.shapes[id]), translation(rand_point(rng, 10))));
    set.roots.push_back(id);
  }
  CHECK(check_same(set, rng, 12, 3000) > 500);
}

TEST_CASE("grid: a plane and meshes beside spheres give the BVH's hits exactly", "[geometry][grid]") {
  const uint64_t seed = 4003;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  ShapeSet set;
  set.roots.push_back(add(set, Plane{{0, 1, 0}, -8}));
  // A mesh of many faces (a bumpy sheet) and solid octahedra.
  Mesh sheet;
  const int n = 40;
  for (int j = 0; j <= n; j++)
    for (int i = 0; i <= n; i++)
      sheet.vertices.push_back(
          {-10 + 20.0 * i / n, 2 * std::sin(i * 0.5) * std::cos(j * 0.3), -10 + 20.0 * j / n});
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      const int v = j * (n + 1) + i;
      sheet.faces.push_back(MeshFace{{v, v + 1, v + n + 1}, {kNoNormal, kNoNormal, kNoNormal}});
      sheet.faces.push_back(MeshFace{{v + 1, v + n + 2, v + n + 1}, {kNoNormal, kNoNormal, kNoNormal}});
    }
  set.roots.push_back(add(set, sheet));
  for (int i = 0; i < 60; i++)
    set.roots.push_back(add(set, octahedron(rand_point(rng, 9), uniform(rng, 0.3, 1.2))));
  for (int i = 0; i < 200; i++)
    set.roots.push_back(add(set, Sphere{rand_point(rng, 10), uniform(rng, 0.1, 0.6)}));
  const SceneGeometry grid = build_with(set, Accel::grid);
  CHECK(grid.unbounded.size() == 1);
  CHECK(check_same(set, rng, 10, 4000) > 2000);
}

TEST_CASE("grid: a single object gives the BVH's hits exactly", "[geometry][grid]") {
  const uint64_t seed = 4004;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  ShapeSet set;
  set.roots.push_back(add(set, Sphere{{0.5, -0.25, 0}, 1.5}));
  CHECK(check_same(set, rng, 2, 2000) > 300);
}

TEST_CASE("grid: a flat layer of objects (no extent along one axis) gives the BVH's hits exactly", "[geometry][grid]") {
  const uint64_t seed = 4005;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  ShapeSet set;
  for (int i = 0; i < 400; i++) {
    const Vec3 c{uniform(rng, -10, 10), uniform(rng, -10, 10), 0.0};
    if (i % 2) {
      set.roots.push_back(
          add(set, Triangle{c, c + Vec3(uniform(rng, 0.2, 1), 0, 0), c + Vec3(0, uniform(rng, 0.2, 1), 0)}));
    } else {
      Polygon p;
      p.points = {c, c + Vec3(1, 0, 0), c + Vec3(1, 1, 0), c + Vec3(0, 1, 0), c};
      set.roots.push_back(add(set, p));
    }
  }
  const SceneGeometry grid = build_with(set, Accel::grid);
  CHECK(grid.grid.res[2] == 1);
  CHECK(check_same(set, rng, 10, 3000) > 200);
  // Rays in the layer's own plane, parallel to it, and straight through it along z.
  auto in_plane = [](std::mt19937_64& g, double size) {
    Vec3 d = random_dir(g);
    d.z = 0.0;
    if (g() % 2) d = g() % 2 ? Vec3(1, 0, 0) : Vec3(0, -1, 0);
    const Vec3 o{uniform(g, -size, size), uniform(g, -size, size), g() % 2 ? 0.0 : 1e-12};
    return Ray{o, glm::normalize(d)};
  };
  check_same(set, rng, 10, 1000, in_plane);
  auto along_z = [](std::mt19937_64& g, double size) {
    return Ray{{uniform(g, -size, size), uniform(g, -size, size), g() % 2 ? -5.0 : 5.0},
               {0, 0, g() % 2 ? 1.0 : -1.0}};
  };
  CHECK(check_same(set, rng, 10, 2000, along_z) > 200);
}

TEST_CASE("grid: top-level objects hit at exactly the same t resolve to the one written first", "[geometry][grid]") {
  // Boxes stacked flush and identical copies: the BVH and the grid visit them in different orders.
  ShapeSet set;
  for (int i = 0; i < 8; i++)
    for (int j = 0; j < 8; j++) {
      const Vec3 c{double(i), 0.0, double(j)};
      set.roots.push_back(add(set, Box{c, c + Vec3(1, 1, 1)}));
      set.roots.push_back(add(set, Box{c, c + Vec3(1, 1, 1)}));  // the same box again
      set.roots.push_back(add(set, Box{c + Vec3(0, 1, 0), c + Vec3(1, 2, 1)}));
    }
  std::mt19937_64 rng(4006);
  auto grazing = [](std::mt19937_64& g, double size) {
    const Vec3 target{uniform(g, 0, size), uniform(g, 0, 2), uniform(g, 0, size)};
    const Vec3 o = target - 20.0 * random_dir(g);
    return Ray{o, glm::normalize(target - o)};
  };
  CHECK(check_same(set, rng, 8, 3000, grazing) > 1000);
  const SceneGeometry grid = build_with(set, Accel::grid);
  // Along the shared face y = 1: the box, its copy and the box above all start at x = 0.
  const auto h = intersect(grid, Ray{{-5, 1, 0.5}, {1, 0, 0}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  CHECK(h->shape == 0);
  const auto side = intersect(grid, Ray{{-5, 0.5, 0.5}, {1, 0, 0}}, kMinIsectDepth, kInfinity);
  REQUIRE(side);
  CHECK(side->shape == 0);
}

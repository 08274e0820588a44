// Seeded property tests of span CSG against POV-Ray's own algorithm run literally: gather every
// primitive crossing, keep those passing the point-inside filters of all ancestors.
#include "geometry/csg.h"
#include "geometry/primitives.h"

#include "tests/geometry/pov_filter.h"
#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace solidray;
using namespace solidray::test;

namespace {

Ray random_ray(std::mt19937_64& rng) {
  const Vec3 o = 5.0 * random_dir(rng);
  return Ray{o, glm::normalize(rand_point(rng, 1.2) - o)};
}

}  // namespace

TEST_CASE("csg property: spans agree with point inside tests along the ray", "[geometry]") {
  const uint64_t seed = 1234567;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int checked = 0;
  for (int scene = 0; scene < 600; scene++) {
    ShapeSet set;
    const int root = random_tree(set, rng, 3, true);
    CsgProgram prog;
    const int node = compile_shape(set, root, CompileParent{}, false, prog);
    CsgScratch sc;
    for (int r = 0; r < 60; r++) {
      const Ray ray = random_ray(rng);
      const CsgRay cr = make_csg_ray(ray);
      const CsgSpans s = evaluate(prog, node, cr, 0.0, kInfinity, 0, sc);
      std::vector<CsgEvent> ev(sc.events.begin() + s.begin, sc.events.begin() + s.end);
      sc.events.resize(s.begin);
      INFO("scene " << scene << " ray " << r);
      for (size_t i = 1; i < ev.size(); i++) REQUIRE(ev[i - 1].t <= ev[i].t);  // sorted
      bool state = s.starts_inside;
      double prev = 0.0;
      for (size_t i = 0; i <= ev.size(); i++) {
        const double next = i < ev.size() ? ev[i].t : prev + 3.0;
        if (next - prev > 1e-6) {
          const double tm = 0.5 * (prev + next);
          CHECK(inside(prog, node, ray_at(ray, tm)) == state);
          checked++;
        }
        if (i < ev.size()) {
          state = ev[i].inside_after;
          prev = ev[i].t;
        }
      }
    }
  }
  CHECK(checked > 10000);
}

TEST_CASE("csg property: nearest surface equals POV-Ray's gather-and-filter", "[geometry]") {
  const uint64_t seed = 987654321;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int hits = 0, total = 0, mismatches = 0;
  for (int scene = 0; scene < 600; scene++) {
    ShapeSet set;
    const int root = random_tree(set, rng, 3, true);
    CsgProgram prog;
    const int node = compile_shape(set, root, CompileParent{}, false, prog);
    CsgScratch sc;
    for (int r = 0; r < 60; r++) {
      const Ray ray = random_ray(rng);
      std::vector<std::pair<double, int>> cands;
      pov_candidates(prog, node, ray, cands);
      std::optional<std::pair<double, int>> pov;
      for (auto& c : cands)
        if (c.first > kMinIsectDepth && (!pov || c.first < pov->first)) pov = c;
      const auto ours = nearest_surface(prog, node, make_csg_ray(ray), kMinIsectDepth, kInfinity, 0, sc);
      total++;
      if (ours) hits++;
      const bool same = bool(pov) == bool(ours) &&
                        (!ours || (std::abs(pov->first - ours->t) < 1e-7 && pov->second == ours->leaf_node));
      if (!same) {
        mismatches++;
        UNSCOPED_INFO("scene " << scene << " ray " << r << " pov " << (pov ? pov->first : -1) << " ours "
                               << (ours ? ours->t : -1));
      }
    }
  }
  CHECK(hits > total / 5);
  CHECK(mismatches == 0);
}

TEST_CASE("scene property: BVH closest hit equals a brute-force loop, occluded agrees", "[geometry]") {
  const uint64_t seed = 55555;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  for (int scene = 0; scene < 10; scene++) {
    ShapeSet set;
    for (int i = 0; i < 120; i++) {
      const int id = random_tree(set, rng, i % 3, true);
      set_transform(set, id, then(transform_of(set, set.shapes[id]), translation(rand_point(rng, 10))));
      set.roots.push_back(id);
    }
    const SceneGeometry geo = build_geometry(set);
    CsgScratch sc;
    int hits = 0;
    for (int r = 0; r < 400; r++) {
      const Vec3 o = rand_point(rng, 14);
      const Ray ray{o, random_dir(rng)};
      const CsgRay cr = make_csg_ray(ray);
      std::optional<CsgEvent> brute;
      int brute_shape = kNoShape;
      for (int item : geo.items) {
        auto e = nearest_surface(geo.program, item, cr, kMinIsectDepth, brute ? brute->t : kInfinity, 0, sc);
        if (e) {
          brute = e;
          brute_shape = geo.program.nodes[e->leaf_node].shape;
        }
      }
      for (const SphereItem& s : geo.spheres) {  // the top-level spheres kept in compact form
        const LineCrossings lc = line_crossings(ray, s.sphere);
        for (int i = 0; i < lc.count; i++) {
          if (lc.c[i].t > kMinIsectDepth && (!brute || lc.c[i].t < brute->t)) {
            brute = CsgEvent{lc.c[i].t};
            brute_shape = s.shape;
            break;
          }
        }
      }
      const auto h = intersect(geo, ray, kMinIsectDepth, kInfinity);
      REQUIRE(bool(h) == bool(brute));
      if (h) {
        hits++;
        CHECK(h->t == brute->t);
        CHECK(h->shape == brute_shape);
        CHECK(std::abs(glm::length(h->normal) - 1.0) < 1e-9);
      }
      const double t_max = uniform(rng, 0.0, 20.0);
      CHECK(occluded(geo, ray, kMinIsectDepth, t_max) == (h && h->t < t_max));
    }
    CHECK(hits > 50);
  }
}

TEST_CASE("scene property: every hit lies in its object's bounds", "[geometry]") {
  const uint64_t seed = 31337;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  for (int scene = 0; scene < 100; scene++) {
    ShapeSet set;
    const int root = random_tree(set, rng, 2, true);
    // The exact bounds of the root (POV-Ray's culling box may be smaller: a ray through it can
    // meet a surface outside it, e.g. a disc's half-space in an intersection).
    const Aabb b = shape_bounds(set, root);
    const SceneGeometry geo = build_root(set, root);
    for (int r = 0; r < 50; r++) {
      const Ray ray = random_ray(rng);
      const auto h = intersect(geo, ray, kMinIsectDepth, kInfinity);
      if (!h) continue;
      CHECK((is_unbounded(b) || (glm::all(glm::greaterThanEqual(h->point, b.lo - Vec3(1e-9))) &&
                                 glm::all(glm::lessThanEqual(h->point, b.hi + Vec3(1e-9))))));
    }
  }
}

// Test helpers for single solids: the seeded property checks every solid gets (its crossings
// against its inside test along random rays, alone, under random transforms and in CSG with a box
// and a sphere, and the nearest surface against POV-Ray's gather-and-filter).
#pragma once

#include "tests/geometry/pov_filter.h"
#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

namespace solidray::test {

// A random rotation, non-uniform scale and translation.
inline Transform random_transform(std::mt19937_64& rng) {
  return then(then(scaling({uniform(rng, 0.5, 1.5), uniform(rng, 0.5, 1.5), uniform(rng, 0.5, 1.5)}),
                   rotation({uniform(rng, 0, 360), uniform(rng, 0, 360), uniform(rng, 0, 360)})),
              translation(rand_point(rng, 0.5)));
}

// A ray towards a random point of the box, from outside or (one in four) from within it.
inline Ray random_ray_at(std::mt19937_64& rng, const Aabb& box) {
  const Vec3 c = 0.5 * (box.lo + box.hi), e = 0.5 * (box.hi - box.lo);
  const double size = glm::length(e);
  const Vec3 target = c + Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)) * e;
  const Vec3 origin = rng() % 4 == 0 ? c + 0.5 * Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)) * e
                                     : c + 3.0 * size * random_dir(rng);
  return Ray{origin, glm::normalize(target - origin) * uniform(rng, 0.5, 2.0)};
}

// Compiles the shape alone and counts span/inside disagreements over random rays.
inline int mismatches_over_rays(const ShapeSet& set, int root, std::mt19937_64& rng, int rays, int& checked) {
  CsgProgram prog;
  const int node = compile_shape(set, root, CompileParent{}, false, prog);
  const Aabb box = prog.nodes[node].box;
  int bad = 0;
  for (int r = 0; r < rays; r++) bad += span_mismatches(prog, node, random_ray_at(rng, box), 1e-6, checked);
  return bad;
}

// The nearest surface by spans against POV-Ray's gather-and-filter, over random rays.
inline int nearest_mismatches(const ShapeSet& set, int root, std::mt19937_64& rng, int rays, int& hits) {
  CsgProgram prog;
  const int node = compile_shape(set, root, CompileParent{}, false, prog);
  const Aabb box = prog.nodes[node].box;
  CsgScratch sc;
  int bad = 0;
  for (int r = 0; r < rays; r++) {
    const Ray ray = random_ray_at(rng, box);
    std::vector<std::pair<double, int>> cands;
    pov_candidates(prog, node, ray, cands);
    std::optional<std::pair<double, int>> pov;
    for (auto& c : cands)
      if (c.first > kMinIsectDepth && (!pov || c.first < pov->first)) pov = c;
    const auto ours = nearest_surface(prog, node, make_csg_ray(ray), kMinIsectDepth, kInfinity, 0, sc);
    if (ours) hits++;
    const bool same =
        bool(pov) == bool(ours) && (!ours || (std::abs(pov->first - ours->t) < 1e-7 && pov->second == ours->leaf_node));
    if (!same) bad++;
  }
  return bad;
}

// The solid alone, transformed, and in CSG with a box and a sphere (each operation).
inline void check_solid_everywhere(const ShapeGeom& solid, uint64_t seed, int rays) {
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  int checked = 0, hits = 0;
  {
    ShapeSet set;
    const int id = add(set, solid);
    CHECK(mismatches_over_rays(set, id, rng, rays, checked) == 0);
  }
  for (int k = 0; k < 3; k++) {
    ShapeSet set;
    const int id = add(set, solid, random_transform(rng));
    CHECK(mismatches_over_rays(set, id, rng, rays, checked) == 0);
  }
  for (const CsgOp op : {CsgOp::union_op, CsgOp::merge_op, CsgOp::intersection_op, CsgOp::difference_op}) {
    ShapeSet set;
    const int a = add(set, solid, random_transform(rng));
    const Aabb b = shape_bounds(set, a);
    const Vec3 c = 0.5 * (b.lo + b.hi), e = 0.5 * (b.hi - b.lo);
    const int box = add(set, Box{c - e * Vec3(0.9, 0.3, 0.7), c + e * Vec3(0.2, 0.8, 0.4)});
    const int sphere = add(set, Sphere{c + e * Vec3(0.3, -0.2, 0.1), 0.5 * glm::length(e)});
    const int root = add_csg(set, op, {a, box, sphere});
    INFO("operation " << int(op));
    CHECK(mismatches_over_rays(set, root, rng, rays, checked) == 0);
    CHECK(nearest_mismatches(set, root, rng, rays, hits) == 0);
  }
  CHECK(checked > rays * 10);
  CHECK(hits > rays / 2);
}

}  // namespace solidray::test

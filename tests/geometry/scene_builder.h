// Test helper: builds ShapeSets in a few lines.
#pragma once

#include "geometry/scene_geometry.h"

#include <random>
#include <vector>

namespace solidray::test {

// Adds a shape and returns its index.
inline int add(ShapeSet& set, ShapeGeom geom, Transform t = {}) {
  Shape s;
  s.geom = std::move(geom);
  s.world_from_object = t;
  set.shapes.push_back(std::move(s));
  return int(set.shapes.size()) - 1;
}

// Adds a CSG node over existing shapes.
inline int add_csg(ShapeSet& set, CsgOp op, std::vector<int> children) {
  return add(set, Csg{op, std::move(children)});
}

// A set with one root.
inline SceneGeometry build_root(ShapeSet set, int root) {
  set.roots = {root};
  return build_geometry(std::move(set));
}

// Every surface the ray meets, in order, by repeated closest-hit queries.
inline std::vector<Hit> all_hits(const SceneGeometry& geo, const Ray& ray, uint32_t skip = 0) {
  std::vector<Hit> hits;
  double t = kMinIsectDepth;
  while (auto h = intersect(geo, ray, t, kInfinity, skip)) {
    hits.push_back(*h);
    t = h->t + 1e-7;
    if (hits.size() > 64) break;
  }
  return hits;
}

// A random direction on the unit sphere.
inline Vec3 random_dir(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Vec3 d{g(rng), g(rng), g(rng)};
  return glm::normalize(d);
}

inline double uniform(std::mt19937_64& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}

}  // namespace solidray::test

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
  set.shapes.push_back(std::move(s));
  set_transform(set, int(set.shapes.size()) - 1, t);
  return int(set.shapes.size()) - 1;
}

// Adds a CSG node over existing shapes.
inline int add_csg(ShapeSet& set, CsgOp op, std::vector<int> children) {
  return add(set, Csg{op, std::move(children)});
}

// A set with one root. The set is taken by reference and copied here, so that a call like
// build_root(set, add(set, ...)) sees the shape `add` appends whatever order the compiler
// evaluates the arguments in (clang copies a by-value argument before the next one runs).
inline SceneGeometry build_root(const ShapeSet& shapes, int root) {
  ShapeSet set = shapes;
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

// ---- random CSG scenes for property tests ----

inline Mesh octahedron(const Vec3& c, double r) {
  Mesh m;
  m.vertices = {c + Vec3(r, 0, 0), c + Vec3(-r, 0, 0), c + Vec3(0, r, 0),
                c + Vec3(0, -r, 0), c + Vec3(0, 0, r),  c + Vec3(0, 0, -r)};
  const int f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (auto& tri : f) m.faces.push_back(MeshFace{{tri[0], tri[1], tri[2]}, {kNoNormal, kNoNormal, kNoNormal}});
  m.has_inside_vector = true;
  m.inside_vector = Vec3(0.3, 0.5, 0.7);
  return m;
}

inline Vec3 rand_point(std::mt19937_64& rng, double s) { return {uniform(rng, -s, s), uniform(rng, -s, s), uniform(rng, -s, s)}; }

inline int random_primitive(ShapeSet& set, std::mt19937_64& rng, bool allow_open) {
  const int kinds = allow_open ? 13 : 8;
  const int k = int(rng() % kinds);
  const Vec3 c = rand_point(rng, 0.8);
  const double r = uniform(rng, 0.3, 0.9);
  ShapeGeom g;
  switch (k) {
    case 0: g = Sphere{c, r}; break;
    case 1: g = Box{c - Vec3(r * 0.7, r, r * 0.5), c + Vec3(r, r * 0.6, r * 0.8)}; break;
    case 2: g = Cylinder{c - Vec3(0, r, 0.2), c + Vec3(0.3, r, 0), r * 0.6, false}; break;
    case 3: g = Cone{c - Vec3(0.2, r, 0), r * 0.8, c + Vec3(0, r, 0.3), r * 0.2, false}; break;
    case 4: g = Torus{r, r * 0.35}; break;
    case 5: g = Quadric{{1 / (r * r), 4, 2}, {0, 0, 0}, {0, 0, 0}, -1}; break;
    case 6: g = octahedron(c, r); break;
    case 7: g = Plane{random_dir(rng), uniform(rng, -0.5, 0.5)}; break;
    case 8: g = Cylinder{c - Vec3(0, r, 0), c + Vec3(0, r, 0.2), r * 0.5, true}; break;
    case 9: g = Disc{c, random_dir(rng), r, r * 0.3}; break;
    case 10: g = Triangle{rand_point(rng, 1), rand_point(rng, 1), rand_point(rng, 1)}; break;
    case 11: {
      // A square ring (outer and hole sub-polygons) in a random plane through c.
      const Vec3 n = random_dir(rng);
      const Vec3 u = glm::normalize(glm::cross(n, std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
      const Vec3 v = glm::cross(n, u);
      Polygon p;
      for (double s : {r, r * 0.4}) {
        const Vec3 q[4] = {c - s * u - s * v, c + s * u - s * v, c + s * u + s * v, c - s * u + s * v};
        for (int k = 0; k < 5; k++) p.points.push_back(q[k % 4]);
      }
      g = p;
      break;
    }
    default:
      g = SmoothTriangle{rand_point(rng, 1), rand_point(rng, 1), rand_point(rng, 1),
                         random_dir(rng), random_dir(rng), random_dir(rng)};
      break;
  }
  Transform t;
  if (k == 4 || rng() % 4 == 0) {
    t = then(scaling({uniform(rng, 0.6, 1.3), uniform(rng, 0.6, 1.3), uniform(rng, 0.6, 1.3)}),
             rotation({uniform(rng, 0, 360), uniform(rng, 0, 360), uniform(rng, 0, 360)}));
    t = then(t, translation(k == 4 ? c : Vec3(0.0)));
  }
  const int id = add(set, g, t);
  if (rng() % 6 == 0) set.shapes[id].inverse = true;
  if (rng() % 10 == 0) set.shapes[id].clipped_by = {add(set, Sphere{rand_point(rng, 0.5), uniform(rng, 0.6, 1.2)})};
  return id;
}

inline int random_tree(ShapeSet& set, std::mt19937_64& rng, int depth, bool allow_open) {
  if (depth == 0 || rng() % 4 == 0) return random_primitive(set, rng, allow_open);
  const CsgOp op = CsgOp(rng() % 4);
  const int n = 2 + int(rng() % 3);
  std::vector<int> ops;
  for (int i = 0; i < n; i++) ops.push_back(random_tree(set, rng, depth - 1, allow_open));
  const int id = add_csg(set, op, ops);
  if (rng() % 6 == 0) set.shapes[id].inverse = true;
  if (rng() % 5 == 0) set_transform(set, id, rotation({uniform(rng, 0, 90), uniform(rng, 0, 90), 0}));
  return id;
}

}  // namespace solidray::test

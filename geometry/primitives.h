// Analytic primitives as ray crossings: where along the whole ray line a primitive's surface is
// met, and whether its solid's inside changes there. All functions work in the primitive's own
// space; callers transform the ray. Every primitive has line_crossings, bounds, inside, and the
// closest-hit / any-hit pair `intersect` / `occluded` built on them.
#pragma once

#include "geometry/bvh.h"
#include "geometry/shapes.h"

#include <optional>

namespace solidray {

// Most crossings one primitive has along a line (a torus has four); meshes use a callback instead.
constexpr int kMaxCrossings = 4;

// One surface crossing along a ray.
struct Crossing {
  double t = 0.0;
  Vec3 normal{0.0};      // outward normal of the solid there (object space, unnormalised)
  bool toggles = true;   // the primitive's inside changes here (false for open surfaces)
  bool visible = true;   // a surface is there (false where only the inside changes: open caps)
  int face = 0;          // mesh face index
  float u = 0.f, v = 0.f;  // barycentric coordinates of p1 and p2 on triangles
};

// Crossings over the whole line t in (-inf, +inf), sorted by t, and the inside state at t = -inf.
struct LineCrossings {
  bool starts_inside = false;
  int count = 0;
  Crossing c[kMaxCrossings];
};

// The interval of the ray line inside a convex solid; enter.t may be -inf and exit.t +inf.
struct Span {
  Crossing enter;
  Crossing exit;
};

// A polygon prepared for ray tests: its plane, and its points projected on the plane's dominant
// axis, with the sub-polygon ranges (each without its repeated closing point).
struct PreparedPolygon {
  Vec3 normal{0.0, 0.0, 1.0};
  double distance = 0.0;  // plane: normal·p = distance
  int drop_axis = 2;      // the coordinate dropped by the projection
  std::vector<Vec2> points;
  std::vector<int> starts;  // sub-polygon k is points[starts[k] .. starts[k+1])
  Aabb box;
};

// A mesh with its face hierarchy.
struct PreparedMesh {
  Mesh mesh;
  Bvh bvh;
  Aabb box;
};

// Span of a sphere, computed from the point of the line closest to the centre for stability.
std::optional<Span> intersect_span(const Ray& ray, const Sphere& sphere);
// Span of a box by the slab method (faces count as inside, as in POV-Ray).
std::optional<Span> intersect_span(const Ray& ray, const Box& box);
// Span of a plane's half-space n·p < d; a ray parallel to the plane is inside everywhere or nowhere.
std::optional<Span> intersect_span(const Ray& ray, const Plane& plane);
// Span of a closed truncated cone (a cylinder is the equal-radii case); caps marked invisible if open.
std::optional<Span> intersect_span(const Ray& ray, const Cone& cone);

// The same cone as a cylinder description.
Cone as_cone(const Cylinder& cylinder);
// Prepares a polygon (projection, sub-polygon split); a polygon with fewer than 3 points is empty.
PreparedPolygon prepare_polygon(const Polygon& polygon);
// Prepares a mesh (builds its face hierarchy).
PreparedMesh prepare_mesh(Mesh mesh);

// All crossings of the ray line with each primitive.
LineCrossings line_crossings(const Ray& ray, const Sphere& s);
LineCrossings line_crossings(const Ray& ray, const Box& b);
LineCrossings line_crossings(const Ray& ray, const Plane& p);
LineCrossings line_crossings(const Ray& ray, const Cylinder& c);
LineCrossings line_crossings(const Ray& ray, const Cone& c);
LineCrossings line_crossings(const Ray& ray, const Disc& d);
LineCrossings line_crossings(const Ray& ray, const Torus& t);
LineCrossings line_crossings(const Ray& ray, const Quadric& q);
LineCrossings line_crossings(const Ray& ray, const Polynomial& p);
LineCrossings line_crossings(const Ray& ray, const Triangle& t);
LineCrossings line_crossings(const Ray& ray, const SmoothTriangle& t);
LineCrossings line_crossings(const Ray& ray, const PreparedPolygon& p);

// Calls visit(const Crossing&) for every face crossing of the mesh with t in (t0, t1), unordered.
// Crossings toggle the inside only for meshes with an inside_vector. visit returns true to stop.
template <class Visit>
void mesh_crossings(const Ray& ray, const PreparedMesh& m, double t0, double t1, Visit&& visit);

// Object-space bounds of each primitive (infinite for planes, quadrics and polynomials).
Aabb bounds(const Sphere& s);
Aabb bounds(const Box& b);
Aabb bounds(const Plane& p);
Aabb bounds(const Cylinder& c);
Aabb bounds(const Cone& c);
Aabb bounds(const Disc& d);
Aabb bounds(const Torus& t);
Aabb bounds(const Quadric& q);
Aabb bounds(const Polynomial& p);
Aabb bounds(const Triangle& t);
Aabb bounds(const SmoothTriangle& t);
Aabb bounds(const PreparedPolygon& p);
Aabb bounds(const PreparedMesh& m);

// POV-Ray's point inside tests (see POVRAY_FACTS §1.1 for which surfaces count as inside).
bool inside(const Vec3& p, const Sphere& s);
bool inside(const Vec3& p, const Box& b);
bool inside(const Vec3& p, const Plane& pl);
bool inside(const Vec3& p, const Cylinder& c);
bool inside(const Vec3& p, const Cone& c);
bool inside(const Vec3& p, const Disc& d);
bool inside(const Vec3& p, const Torus& t);
bool inside(const Vec3& p, const Quadric& q);
bool inside(const Vec3& p, const Polynomial& poly);
bool inside(const Vec3& p, const Triangle& t);
bool inside(const Vec3& p, const SmoothTriangle& t);
bool inside(const Vec3& p, const PreparedPolygon& p2);
bool inside(const Vec3& p, const PreparedMesh& m);

// True when a point of the polygon's plane lies in the polygon: even-odd over the sub-polygons,
// a point on any edge or vertex counts as in (decided by exact predicates).
bool polygon_contains(const PreparedPolygon& poly, const Vec3& plane_point);

// Interpolated shading normal of a smooth triangle at barycentrics (u, v) (object space).
Vec3 shading_normal(const SmoothTriangle& t, double u, double v);
// Shading normal of a mesh face at barycentrics (u, v); the face normal for flat faces.
Vec3 shading_normal(const PreparedMesh& m, int face, double u, double v);

// Nearest visible crossing with t in (t_min, t_max).
template <class Prim>
std::optional<Crossing> intersect(const Ray& ray, const Prim& prim, double t_min, double t_max) {
  const LineCrossings lc = line_crossings(ray, prim);
  for (int i = 0; i < lc.count; i++)
    if (lc.c[i].visible && lc.c[i].t > t_min && lc.c[i].t < t_max) return lc.c[i];
  return std::nullopt;
}
// True when a visible crossing has t in (t_min, t_max); agrees with intersect.
template <class Prim>
bool occluded(const Ray& ray, const Prim& prim, double t_min, double t_max) {
  return intersect(ray, prim, t_min, t_max).has_value();
}

// ---- implementation of the mesh template ----

// Watertight ray/triangle test (Woop, Benthin, Wald 2013): the crossing when the line meets the
// triangle with t in (t0, t1). Edges shared by two triangles are hit by exactly one of them.
std::optional<Crossing> triangle_crossing(const Ray& ray, const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                          double t0, double t1);

template <class Visit>
void mesh_crossings(const Ray& ray, const PreparedMesh& m, double t0, double t1, Visit&& visit) {
  const BvhRay br = make_bvh_ray(ray);
  double t_far = t1;
  traverse_bvh(m.bvh, br, t0, t_far, [&](int face, double&) {
    const MeshFace& f = m.mesh.faces[face];
    std::optional<Crossing> c =
        triangle_crossing(ray, m.mesh.vertices[f.v[0]], m.mesh.vertices[f.v[1]], m.mesh.vertices[f.v[2]], t0, t1);
    if (!c) return false;
    c->face = face;
    c->toggles = m.mesh.has_inside_vector;
    return visit(*c);
  });
}

}  // namespace solidray

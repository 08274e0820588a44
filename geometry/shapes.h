// Scene geometry as described by the parser: primitives and CSG nodes in one flat vector,
// linked by index. `build_geometry` (scene_geometry.h) turns a ShapeSet into a query structure.
#pragma once

#include "geometry/math.h"

#include <cstdint>
#include <optional>
#include <variant>
#include <vector>

namespace solidray {

constexpr int kNoShape = -1;
constexpr int kNoMaterial = -1;
constexpr int kNoNormal = -1;  // a mesh face without per-vertex normals
constexpr int kIdentityTransform = -1;  // no transform (an index into ShapeSet::transforms otherwise)

// sphere { center, radius }
struct Sphere {
  Vec3 center{0.0};
  double radius = 1.0;
};

// box { corner1, corner2 }; the corners may come in any order (geometry sorts them per axis).
struct Box {
  Vec3 lo{-1.0};
  Vec3 hi{1.0};
};

// plane { normal, distance }: the half-space n·p < distance with n normalised and the distance
// not rescaled (POV-Ray); geometry normalises the normal itself, so pass it as written.
struct Plane {
  Vec3 normal{0.0, 1.0, 0.0};
  double distance = 0.0;
};

// cylinder { base, cap, radius [open] }; `open` removes the end caps (the surface, not the solid).
struct Cylinder {
  Vec3 base{0.0};
  Vec3 cap{0.0, 1.0, 0.0};
  double radius = 1.0;
  bool open = false;
};

// cone { base, base_radius, cap, cap_radius [open] }.
struct Cone {
  Vec3 base{0.0};
  double base_radius = 1.0;
  Vec3 cap{0.0, 1.0, 0.0};
  double cap_radius = 0.0;
  bool open = false;
};

// disc { center, normal, radius [, hole_radius] }: an open surface; its inside is the half-space
// behind the normal, (p - center)·normal < 0 (POV-Ray).
struct Disc {
  Vec3 center{0.0};
  Vec3 normal{0.0, 0.0, 1.0};
  double radius = 1.0;
  double hole_radius = 0.0;
};

// torus { major, minor }: in the XZ plane around the y axis (radii taken by absolute value).
struct Torus {
  double major = 1.0;
  double minor = 0.25;
};

// quadric { <A,B,C>, <D,E,F>, <G,H,I>, J }:
// A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J = 0, inside where negative.
struct Quadric {
  Vec3 squares{1.0, 1.0, 1.0};  // A B C
  Vec3 mixed{0.0};              // D E F (xy, xz, yz)
  Vec3 linear{0.0};             // G H I
  double constant = -1.0;       // J
};

// poly { order, <coefficients> }, cubic { <20 coefficients> }, quartic { <35 coefficients> }: the
// solid where the polynomial in x, y, z is below POV-Ray's inside tolerance. The coefficients run
// over the terms x^i y^j z^k with i + j + k <= order by descending i, then j, then k (POV-Ray's
// order: x^4, x^3 y, x^3 z, x^3, x^2 y^2, ...). Orders 2 to 4 (kMaxPolynomialOrder).
constexpr int kMaxPolynomialOrder = 4;
struct Polynomial {
  int order = 4;
  std::vector<double> coeffs;  // (order+1)(order+2)(order+3)/6 of them
};
// The number of coefficients of a polynomial of the order.
constexpr int polynomial_terms(int order) { return (order + 1) * (order + 2) * (order + 3) / 6; }
// The index of term x^i y^j z^k among the coefficients, or -1 when it is beyond the order.
int polynomial_term_index(int order, int i, int j, int k);

// triangle { p0, p1, p2 }: an open surface (never inside).
struct Triangle {
  Vec3 p0{0.0}, p1{1.0, 0.0, 0.0}, p2{0.0, 1.0, 0.0};
};

// smooth_triangle { p0, n0, p1, n1, p2, n2 }: shading normals interpolated across the face.
struct SmoothTriangle {
  Vec3 p0{0.0}, p1{1.0, 0.0, 0.0}, p2{0.0, 1.0, 0.0};
  Vec3 n0{0.0, 0.0, 1.0}, n1{0.0, 0.0, 1.0}, n2{0.0, 0.0, 1.0};
};

// polygon { N, points }: coplanar points (2-D points are given with z = 0); a sub-polygon is closed
// by repeating its first point, and the sub-polygons combine by the even-odd rule. Open surface.
struct Polygon {
  std::vector<Vec3> points;
};

// One mesh face: vertex indices and, for smooth faces, normal indices (kNoNormal when flat).
struct MeshFace {
  int v[3] = {0, 0, 0};
  int n[3] = {kNoNormal, kNoNormal, kNoNormal};
};

// mesh / mesh2: shared vertices and normals, faces indexing them. With `inside_vector` the mesh is
// a closed solid whose inside is decided by crossing parity; without it, an open surface.
struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<Vec3> normals;
  std::vector<MeshFace> faces;
  bool has_inside_vector = false;
  Vec3 inside_vector{0.0, 0.0, 1.0};
};

enum class CsgOp : uint8_t { union_op, merge_op, intersection_op, difference_op };

// union / merge / intersection / difference of child shapes (indices into ShapeSet::shapes).
struct Csg {
  CsgOp op = CsgOp::union_op;
  std::vector<int> children;
};

using ShapeGeom = std::variant<Sphere, Box, Plane, Cylinder, Cone, Disc, Torus, Quadric, Polynomial, Triangle,
                               SmoothTriangle, Polygon, Mesh, Csg>;

// Object flags from the scene language; a ray kind skips the objects carrying its flag.
enum ShapeFlags : uint32_t {
  kNoShadow = 1u << 0,
  kNoImage = 1u << 1,
  kNoReflection = 1u << 2,
  kHollow = 1u << 3,
};

// One node: its geometry, its own transform and what the renderer attaches to it.
// Frames: `world_from_object` of a CSG child, clipped_by shape or bounded_by shape is relative to its
// owner's object space (world = owner's world ∘ own), so transforms written after the children or
// the clip only change the owner. Flags and `inverse` of a CSG node apply to all of its children.
struct Shape {
  ShapeGeom geom;
  int transform = kIdentityTransform;  // world_from_object, in ShapeSet::transforms (see transform_of)
  bool inverse = false;
  int material = kNoMaterial;  // opaque to geometry: an index the renderer understands
  uint32_t flags = 0;
  std::vector<int> clipped_by;  // shapes whose inside keeps this surface
  std::vector<int> bounded_by;  // shapes whose outside the ray may skip (ignored on primitives by
                                // default, as POV-Ray's Remove_Bounds; see GeometryOptions)
};

// A top-level sphere in compact form: no CSG, clip, bound or inverse, its transform folded into
// centre and radius (a scene of 10^6 spheres holds 40 bytes per sphere instead of a Shape).
struct SphereObject {
  Sphere sphere;
  int material = kNoMaterial;
  uint32_t flags = 0;
};

// All nodes of a scene, the top-level objects among them, and the transforms that are not the
// identity (kept apart: most shapes of a big scene have none). Top-level spheres may instead be
// kept in `spheres`; sphere k there has shape index shapes.size() + k (Hit::shape).
struct ShapeSet {
  std::vector<Shape> shapes;
  std::vector<int> roots;
  std::vector<Transform> transforms;
  std::vector<SphereObject> spheres;
};

// A shape's world_from_object.
const Transform& transform_of(const ShapeSet& set, const Shape& shape);
// Sets shape `index`'s world_from_object.
void set_transform(ShapeSet& set, int index, const Transform& t);
// The sphere under a transform that keeps it a sphere (rotation, uniform scale, translation),
// or nothing for any other transform.
std::optional<Sphere> folded_sphere(const Sphere& sphere, const Transform& world);
// A top-level shape as a compact sphere: a plain sphere (no inverse, clipped_by or bounded_by)
// whose world transform folds; `flags` are its ancestors' flags. Nothing otherwise.
std::optional<SphereObject> compact_sphere(const Shape& shape, const Transform& world, uint32_t flags);

}  // namespace solidray

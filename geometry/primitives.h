// The primitive solids, each in one place: its description (what the parser fills in), how it is
// prepared for ray queries (with the transform folded in where it stays the same solid), POV-Ray's
// rules for its inside and surface, its bounds, its inside test and its crossings with a ray line.
// `SolidList` names every solid once; the scene's shape variant, the compiled leaf variant and
// every dispatch over solids (geometry/leaf.h) derive from it, and `static_assert(LeafSolid<P>)`
// there names any part a new solid lacks. All functions work in the solid's own space.
//
// Adding a solid: its description struct, `prepare`, `solid_rules`, `bounds`, `inside` and one
// form of `line_crossings` here (definitions in primitives.cpp or a family .cpp of their own), its
// entry in SolidList, and its parameter parser in lang/primitives.cpp (docs/ARCHITECTURE.md).
#pragma once

#include "geometry/bvh.h"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace solidray {

constexpr int kNoNormal = -1;  // a mesh face without per-vertex normals

// Most crossings a solid with fixed crossings has along a line (a torus has four); solids with
// more (meshes) list them in a CrossingList instead.
constexpr int kMaxCrossings = 4;

// One surface crossing along a ray.
struct Crossing {
  double t = 0.0;
  Vec3 normal{0.0};        // outward normal of the solid there (object space, unnormalised)
  bool toggles = true;     // the primitive's inside changes here (false for open surfaces)
  bool visible = true;     // a surface is there (false where only the inside changes: open caps)
  int face = 0;            // mesh face index
  float u = 0.f, v = 0.f;  // barycentric coordinates of p1 and p2 on triangles
  bool boundary_flip = false;  // POV-Ray's inside test answers the opposite of SolidRules::surface_inside
                               // at this crossing (a prism's top, the walls of an outline facing -x)
};

// Crossings over the whole line t in (-inf, +inf), sorted by t, and the inside state at t = -inf.
struct LineCrossings {
  bool starts_inside = false;
  int count = 0;
  Crossing c[kMaxCrossings];
};

// The same for solids with any number of crossings, in memory the caller reuses from ray to ray.
struct CrossingList {
  bool starts_inside = false;
  std::vector<Crossing> items;
  // Working memory such a solid may reuse from ray to ray (a blob keeps its intervals here).
  std::vector<double> values;
  std::vector<int> order;
};

// The interval of the ray line inside a convex solid; enter.t may be -inf and exit.t +inf.
struct Span {
  Crossing enter;
  Crossing exit;
};

// What CSG needs to know of a solid beyond its crossings: POV-Ray's rules, each checked against
// renders of the real binary (tests/geometry/pov_compare_test.cpp, POVRAY_FACTS §1.1).
struct SolidRules {
  bool has_inside = true;           // false: never inside, inverted or not (triangles, polygons)
  bool surface_inside = false;      // POV-Ray's inside test answers "inside" on the surface itself
  bool inverts_as_plane = false;    // inverse negates the solid, so its surface stays inside
  bool inside_beyond_box = false;   // the inside reaches past the surface's box (a disc's half-space)
  bool keeps_bounded_by = false;    // bounded_by survives POV-Ray's Remove_Bounds (polynomials)
  bool patch = false;               // a surface patch: POV-Ray's inside() refuses objects holding one
};

// What preparation may consult: whether only bounds are wanted, and the meshes prepared so far
// (instances of one mesh shape share one hierarchy).
struct PrepareContext {
  bool bounds_only = false;  // no hierarchies: the result answers bounds and rules only
  int shape = -1;            // the ShapeSet shape being prepared
  std::vector<std::pair<int, std::shared_ptr<const struct PreparedMesh>>> meshes;  // by shape
};

// A prepared solid and whether the world transform was folded into it (then the leaf needs no
// transform of its own).
template <class P>
struct Prepared {
  P geom;
  bool folded = false;
};

// The first visible crossing of a convex solid's span with t in (t_lo, t_hi), as line_crossings
// would list it (the fast closest hit of spheres, boxes, planes, cones and cylinders).
std::optional<Crossing> first_of_span(const std::optional<Span>& span, double t_lo, double t_hi);

// ---- sphere { center, radius } ----------------------------------------------------------------
struct Sphere {
  Vec3 center{0.0};
  double radius = 1.0;
};
Prepared<Sphere> prepare(const Sphere& s, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Sphere& s);
Aabb bounds(const Sphere& s);
bool inside(const Vec3& p, const Sphere& s);
LineCrossings line_crossings(const Ray& ray, const Sphere& s);
std::optional<Crossing> first_crossing(const Ray& ray, const Sphere& s, double t_lo, double t_hi, bool any_hit);
// Span computed from the point of the line closest to the centre, for stability.
std::optional<Span> intersect_span(const Ray& ray, const Sphere& sphere);
// The sphere under a transform that keeps it a sphere (rotation, uniform scale, translation),
// or nothing for any other transform.
std::optional<Sphere> folded_sphere(const Sphere& sphere, const Transform& world);

// ---- box { corner1, corner2 } (corners in any order; prepare sorts them) -----------------------
struct Box {
  Vec3 lo{-1.0};
  Vec3 hi{1.0};
};
Prepared<Box> prepare(const Box& b, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Box& b);
Aabb bounds(const Box& b);
bool inside(const Vec3& p, const Box& b);
LineCrossings line_crossings(const Ray& ray, const Box& b);
std::optional<Crossing> first_crossing(const Ray& ray, const Box& b, double t_lo, double t_hi, bool any_hit);
// Span by the slab method (faces count as inside, as in POV-Ray).
std::optional<Span> intersect_span(const Ray& ray, const Box& box);

// ---- plane { normal, distance }: the half-space n·p < distance, n normalised and the distance
// not rescaled (POV-Ray); pass the normal as written, prepare normalises it. --------------------
struct Plane {
  Vec3 normal{0.0, 1.0, 0.0};
  double distance = 0.0;
};
Prepared<Plane> prepare(const Plane& p, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Plane& p);
Aabb bounds(const Plane& p);
bool inside(const Vec3& p, const Plane& pl);
LineCrossings line_crossings(const Ray& ray, const Plane& p);
std::optional<Crossing> first_crossing(const Ray& ray, const Plane& p, double t_lo, double t_hi, bool any_hit);
// Span of the half-space; a ray parallel to the plane is inside everywhere or nowhere.
std::optional<Span> intersect_span(const Ray& ray, const Plane& plane);

// ---- cone { base, base_radius, cap, cap_radius [open] } ----------------------------------------
// `open` removes the end caps (the surface, not the solid: inside tests still see the caps).
struct Cone {
  Vec3 base{0.0};
  double base_radius = 1.0;
  Vec3 cap{0.0, 1.0, 0.0};
  double cap_radius = 0.0;
  bool open = false;
};
Prepared<Cone> prepare(const Cone& c, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Cone& c);
Aabb bounds(const Cone& c);
bool inside(const Vec3& p, const Cone& c);
LineCrossings line_crossings(const Ray& ray, const Cone& c);
std::optional<Crossing> first_crossing(const Ray& ray, const Cone& c, double t_lo, double t_hi, bool any_hit);
// Span of a closed truncated cone; caps marked invisible if open.
std::optional<Span> intersect_span(const Ray& ray, const Cone& cone);

// ---- cylinder { base, cap, radius [open] }: the cone of equal radii ------------------------------
struct Cylinder {
  Vec3 base{0.0};
  Vec3 cap{0.0, 1.0, 0.0};
  double radius = 1.0;
  bool open = false;
};
// The same cylinder as a cone description.
Cone as_cone(const Cylinder& cylinder);
Prepared<Cylinder> prepare(const Cylinder& c, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Cylinder& c);
Aabb bounds(const Cylinder& c);
bool inside(const Vec3& p, const Cylinder& c);
LineCrossings line_crossings(const Ray& ray, const Cylinder& c);
std::optional<Crossing> first_crossing(const Ray& ray, const Cylinder& c, double t_lo, double t_hi, bool any_hit);

// ---- disc { center, normal, radius [, hole_radius] }: an open surface whose inside is the
// half-space behind the normal, (p - center)·normal < 0 (POV-Ray). ------------------------------
struct Disc {
  Vec3 center{0.0};
  Vec3 normal{0.0, 0.0, 1.0};
  double radius = 1.0;
  double hole_radius = 0.0;
};
Prepared<Disc> prepare(const Disc& d, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Disc& d);
Aabb bounds(const Disc& d);
// POV-Ray's box of a disc: a square of side 2r in its plane (top-level rays are culled by it).
Aabb culling_bounds(const Disc& d);
bool inside(const Vec3& p, const Disc& d);
LineCrossings line_crossings(const Ray& ray, const Disc& d);

// ---- torus { major, minor }: in the XZ plane around the y axis (radii taken by absolute value) --
struct Torus {
  double major = 1.0;
  double minor = 0.25;
};
Prepared<Torus> prepare(const Torus& t, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Torus& t);
Aabb bounds(const Torus& t);
bool inside(const Vec3& p, const Torus& t);
LineCrossings line_crossings(const Ray& ray, const Torus& t);

// ---- quadric { <A,B,C>, <D,E,F>, <G,H,I>, J }:
// A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J = 0, inside where negative. -------
struct Quadric {
  Vec3 squares{1.0, 1.0, 1.0};  // A B C
  Vec3 mixed{0.0};              // D E F (xy, xz, yz)
  Vec3 linear{0.0};             // G H I
  double constant = -1.0;       // J
};
Prepared<Quadric> prepare(const Quadric& q, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Quadric& q);
Aabb bounds(const Quadric& q);
// The box POV-Ray gives a quadric (finite along the axes where the solid is confined).
Aabb culling_bounds(const Quadric& q);
bool inside(const Vec3& p, const Quadric& q);
LineCrossings line_crossings(const Ray& ray, const Quadric& q);

// ---- poly { order, <coefficients> }, cubic { <20> }, quartic { <35> }, polynomial { xyz(i,j,k): c }:
// the solid where the polynomial in x, y, z is below POV-Ray's inside tolerance. The coefficients
// run over the terms x^i y^j z^k with i + j + k <= order by descending i, then j, then k
// (POV-Ray's order: x^4, x^3 y, x^3 z, x^3, x^2 y^2, ...). Orders 2 to kMaxPolynomialOrder; more
// than 4 crossings per line, so they are listed. Definitions in geometry/polynomial.cpp. ---------
constexpr int kMaxPolynomialOrder = 15;
struct Polynomial {
  int order = 4;
  std::vector<double> coeffs;  // polynomial_terms(order) of them
};
// The number of coefficients of a polynomial of the order.
constexpr int polynomial_terms(int order) { return (order + 1) * (order + 2) * (order + 3) / 6; }
// The index of term x^i y^j z^k among the coefficients, or -1 when it is beyond the order.
int polynomial_term_index(int order, int i, int j, int k);
// A polynomial ready for ray tests. POV-Ray's coefficient order is the order of a nested Horner
// scheme (in x, then y, then z), so the coefficients are kept as they are, with the highest
// non-zero power of z of every column (i, j) (-1 for an empty one) to skip the zero terms.
struct PreparedPolynomial {
  int order = 4;
  std::vector<double> coeffs;
  std::vector<int> column_top;  // per (i, j) in POV-Ray's order
};
PreparedPolynomial prepare_polynomial(const Polynomial& p);
Prepared<PreparedPolynomial> prepare(const Polynomial& p, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PreparedPolynomial& p);
Aabb bounds(const PreparedPolynomial& p);
bool inside(const Vec3& p, const PreparedPolynomial& poly);
// The value at a point, and the gradient there when asked for.
double polynomial_value(const PreparedPolynomial& poly, const Vec3& p, Vec3* gradient = nullptr);
// The crossings with t in (t_lo, t_hi), sorted, and the inside state just after t_lo (the state
// there is all CSG needs, so no crossing before t_lo is listed).
void line_crossings(const Ray& ray, const PreparedPolynomial& p, double t_lo, double t_hi, CrossingList& out);

// ---- triangle { p0, p1, p2 }: an open surface (never inside) ------------------------------------
struct Triangle {
  Vec3 p0{0.0}, p1{1.0, 0.0, 0.0}, p2{0.0, 1.0, 0.0};
};
Prepared<Triangle> prepare(const Triangle& t, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Triangle& t);
Aabb bounds(const Triangle& t);
bool inside(const Vec3& p, const Triangle& t);
LineCrossings line_crossings(const Ray& ray, const Triangle& t);

// ---- smooth_triangle { p0, n0, p1, n1, p2, n2 }: shading normals interpolated across the face ---
struct SmoothTriangle {
  Vec3 p0{0.0}, p1{1.0, 0.0, 0.0}, p2{0.0, 1.0, 0.0};
  Vec3 n0{0.0, 0.0, 1.0}, n1{0.0, 0.0, 1.0}, n2{0.0, 0.0, 1.0};
};
Prepared<SmoothTriangle> prepare(const SmoothTriangle& t, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const SmoothTriangle& t);
Aabb bounds(const SmoothTriangle& t);
bool inside(const Vec3& p, const SmoothTriangle& t);
LineCrossings line_crossings(const Ray& ray, const SmoothTriangle& t);
// Interpolated shading normal at barycentrics (u, v) (object space, unit).
Vec3 shading_normal(const SmoothTriangle& t, int face, double u, double v);

// ---- polygon { N, points }: coplanar points (2-D points are given with z = 0); a sub-polygon is
// closed by repeating its first point, and the sub-polygons combine by the even-odd rule. Open. ---
struct Polygon {
  std::vector<Vec3> points;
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
// Prepares a polygon (projection, sub-polygon split); a polygon with fewer than 3 points is empty.
PreparedPolygon prepare_polygon(const Polygon& polygon);
// Always folds the transform: an affine map keeps a polygon planar and its even-odd regions.
Prepared<PreparedPolygon> prepare(const Polygon& p, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PreparedPolygon& p);
Aabb bounds(const PreparedPolygon& p);
bool inside(const Vec3& p, const PreparedPolygon& poly);
LineCrossings line_crossings(const Ray& ray, const PreparedPolygon& p);
// True when a point of the polygon's plane lies in the polygon: even-odd over the sub-polygons,
// a point on any edge or vertex counts as in (decided by exact predicates).
bool polygon_contains(const PreparedPolygon& poly, const Vec3& plane_point);

// ---- mesh / mesh2: shared vertices and normals, faces indexing them. With `inside_vector` the
// mesh is a closed solid whose inside is decided by crossing parity; without, an open surface. ----
// One mesh face: vertex indices and, for smooth faces, normal indices (kNoNormal when flat).
struct MeshFace {
  int v[3] = {0, 0, 0};
  int n[3] = {kNoNormal, kNoNormal, kNoNormal};
};
struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<Vec3> normals;
  std::vector<MeshFace> faces;
  std::vector<Vec2> uvs;                     // uv_vectors: POV-Ray's uv of the corners
  std::vector<std::array<int, 3>> uv_faces;  // per face, its corners' uvs; empty: uv <0, 0> everywhere
  // Per face, indices into the object's texture list: {t, -1, -1} one texture, {t1, t2, t3} one
  // per corner (blended by the barycentrics), {-1, -1, -1} the mesh's own; empty: none anywhere.
  std::vector<std::array<int, 3>> face_textures;
  bool has_inside_vector = false;
  Vec3 inside_vector{0.0, 0.0, 1.0};
};
// A mesh with its face hierarchy.
struct PreparedMesh {
  Mesh mesh;
  Bvh bvh;
  Aabb box;
};
// A compiled mesh leaf: instances of one mesh shape share the prepared mesh.
struct MeshLeaf {
  std::shared_ptr<const PreparedMesh> prepared;
};
// Prepares a mesh (builds its face hierarchy).
PreparedMesh prepare_mesh(Mesh mesh);
Prepared<MeshLeaf> prepare(const Mesh& m, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const MeshLeaf& m);
Aabb bounds(const PreparedMesh& m);
Aabb bounds(const MeshLeaf& m);
bool inside(const Vec3& p, const PreparedMesh& m);
bool inside(const Vec3& p, const MeshLeaf& m);
// The face crossings with t < t_hi, sorted by (t, face); below t_lo only for solid meshes (whose
// parity needs them).
void line_crossings(const Ray& ray, const MeshLeaf& m, double t_lo, double t_hi, CrossingList& out);
// The nearest face crossing in (t_lo, t_hi) through the hierarchy (with `any_hit`, some crossing).
std::optional<Crossing> first_crossing(const Ray& ray, const MeshLeaf& m, double t_lo, double t_hi, bool any_hit);
// Shading normal of a mesh face at barycentrics (u, v); the face normal for flat faces.
Vec3 shading_normal(const PreparedMesh& m, int face, double u, double v);
Vec3 shading_normal(const MeshLeaf& m, int face, double u, double v);
// Calls visit(const Crossing&) for every face crossing of the mesh with t in (t0, t1), unordered.
// Crossings toggle the inside only for meshes with an inside_vector. visit returns true to stop.
template <class Visit>
void mesh_crossings(const Ray& ray, const PreparedMesh& m, double t0, double t1, Visit&& visit);

// ---- extruded outlines: prism { } and the glyphs of text { } (geometry/extrusions.cpp) ---------
// A closed 2-D outline in (u, v) swept along a third axis w between two planes, either straight
// (linear sweep) or scaled by w from the origin (conic sweep: the outline at w is w times the
// outline). Closed curves combine by the even-odd rule.

// One piece of an outline: p(s) = ((a s + b) s + c) s + d for s in [0, 1] from d to `end` (kept
// exactly, so that joined pieces meet in the same point), and its exact box.
struct OutlinePiece {
  Vec2 a{0.0}, b{0.0}, c{0.0}, d{0.0};
  Vec2 end{0.0};
  Vec2 lo{0.0}, hi{0.0};
  int prev = -1;  // the piece ending where this one starts (make_outline), or -1
};
// A part of a piece along which v is monotone (what the inside test walks).
struct OutlineRun {
  int piece = 0;
  double s0 = 0.0, s1 = 1.0;      // the part of the piece
  double v0 = 0.0, v1 = 0.0;      // v at its ends
  double v_lo = 0.0, v_hi = 0.0;  // the same, ordered
  double u_lo = 0.0, u_hi = 0.0;  // the part's extent in u
};
// The pieces of an outline with what its queries need.
struct Outline {
  std::vector<OutlinePiece> pieces;
  std::vector<OutlineRun> runs;
  Vec2 lo{kInfinity}, hi{-kInfinity};  // box of the pieces
};
// The outline of these pieces (boxes and monotone runs computed); degenerate pieces are dropped.
Outline make_outline(const std::vector<OutlinePiece>& pieces);
// The piece of a straight segment, of a quadratic Bézier (p0, control p1, p2), of a cubic Bézier.
OutlinePiece line_piece(const Vec2& p0, const Vec2& p1);
OutlinePiece quadratic_bezier_piece(const Vec2& p0, const Vec2& p1, const Vec2& p2);
OutlinePiece cubic_bezier_piece(const Vec2& p0, const Vec2& p1, const Vec2& p2, const Vec2& p3);
// True when the point lies inside the outline: an odd number of crossings towards +u, each
// monotone run counted on (v_lo, v_hi] so that joints count once.
bool outline_contains(const Outline& outline, const Vec2& p);

// prism { [linear_sweep | conic_sweep] [linear_spline | quadratic_spline | cubic_spline |
// bezier_spline] height1, height2, n, <u, v> ... [open] [sturm] }: the outline lies in the XZ
// plane (u = x, v = z) and is swept along y from height1 to height2 (heights sorted).
enum class PrismSweep : uint8_t { linear, conic };
enum class PrismSpline : uint8_t { linear, quadratic, cubic, bezier };
struct Prism {
  PrismSweep sweep = PrismSweep::linear;
  PrismSpline spline = PrismSpline::linear;
  double height1 = 0.0, height2 = 1.0;
  std::vector<Vec2> points;
  bool open = false;  // no caps: the surface only (the inside still ends at the heights)
};
// The curve pieces POV-Ray makes of a prism's points (a sub-prism ends where its first point comes
// again), whether every sub-prism is closed (a Bézier prism's segments must join up) and POV-Ray's
// rectangle of the outline (control points for Bézier splines, the curves' extent otherwise).
struct PrismCurves {
  std::vector<OutlinePiece> pieces;
  bool closed = true;
  bool too_few_points = false;  // a spline ran past the last point (POV-Ray: "Too few points")
  Vec2 restart{0.0};            // the first point of the last sub-prism (closes a linear one)
  Vec2 lo{kInfinity}, hi{-kInfinity};
};
PrismCurves prism_curves(const Prism& prism);
// A prism prepared for ray queries: its outline and POV-Ray's box (which it culls rays by).
struct PreparedPrism {
  std::shared_ptr<const Outline> outline;
  PrismSweep sweep = PrismSweep::linear;
  double height1 = 0.0, height2 = 1.0;
  bool open = false;
  bool ignored = false;  // not closed: POV-Ray shows no surface (its inside test still answers)
  Aabb box;
};
Prepared<PreparedPrism> prepare(const Prism& p, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PreparedPrism& p);
Aabb bounds(const PreparedPrism& p);
// POV-Ray's inside: height1 <= y < height2 and the point (scaled by 1/y for a conic sweep) in the outline.
bool inside(const Vec3& p, const PreparedPrism& prism);
// Every crossing with t < t_hi, sorted (caps, then the swept curves).
void line_crossings(const Ray& ray, const PreparedPrism& p, double t_lo, double t_hi, CrossingList& out);

// One glyph of a text { } object: its outline in em units (1 unit per em, the baseline at v = 0)
// swept along z from 0 to `depth`, and POV-Ray's box of it (the glyph's extent in font units).
struct GlyphShape {
  Outline outline;
  Vec2 lo{0.0}, hi{0.0};
};
struct Glyph {
  std::shared_ptr<const GlyphShape> shape;
  double depth = 1.0;
};
Prepared<Glyph> prepare(const Glyph& g, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Glyph& g);
Aabb bounds(const Glyph& g);
// POV-Ray's box of a glyph: its extent with z from -1e-6 to depth + 1e-6.
Aabb culling_bounds(const Glyph& g);
// POV-Ray's inside: 0 <= z <= depth and (x, y) in the outline (never for a negative depth).
bool inside(const Vec3& p, const Glyph& g);
// Every crossing with t < t_hi, sorted. A negative depth leaves only the two faces, as in POV-Ray.
void line_crossings(const Ray& ray, const Glyph& g, double t_lo, double t_hi, CrossingList& out);
// ---- lathe { [linear_spline | quadratic_spline | cubic_spline | bezier_spline] N, <x, y>... } -----
// The surface of revolution about the y axis of a 2-D spline (geometry/revolution.cpp). POV-Ray's
// segments: linear from point to point, quadratic and cubic (Catmull-Rom) through points 1 to
// N-2 (the first and last steer the ends), Bézier four points per segment. Its inside is
// POV-Ray's parity test: a point is inside when the spline crosses its height an odd number of
// times at an x >= its distance from the axis (flat segments do not count), within the bounding
// cylinder. `sturm` changes nothing: the roots are always isolated robustly.
enum class LatheSpline { linear, quadratic, cubic, bezier };
struct Lathe {
  LatheSpline spline = LatheSpline::linear;
  std::vector<Vec2> points;  // <x, y>: x the radius, y the height, as written
};
// One spline segment: x(w) and y(w), cubics in w over [0, 1] (coefficients of w^0 .. w^3).
struct LatheSegment {
  double x[4] = {0, 0, 0, 0};
  double y[4] = {0, 0, 0, 0};
  bool flat = false;              // y is constant: an annulus, not counted by POV-Ray's inside test
  Vec2 start{0.0}, end{0.0};      // the end points as written (exact, so that neighbours agree)
  double r_hi = 0, y_lo = 0, y_hi = 0;  // largest radius |x| and the heights the segment spans
};
// A flat segment's annulus: the radii it spans and POV-Ray's normal there (+y or -y, by the way
// the profile runs).
struct LatheFlat {
  double r_lo = 0.0, r_hi = 0.0;
  double normal_y = 1.0;
};
// A plane y = height where a ray changes POV-Ray's inside or meets flat segments.
struct LatheLevel {
  double height = 0.0;
  std::vector<double> end_x;     // x of the non-flat segment ends at this height (parity steps)
  std::vector<LatheFlat> flats;  // the flat segments at this height
};
struct PreparedLathe {
  std::vector<LatheSegment> segments;
  std::vector<LatheLevel> levels;
  std::vector<double> end_heights;  // the heights of all non-flat segment ends, sorted
  double radius_lo = 0, radius_hi = 0, height_lo = 0, height_hi = 0;  // POV-Ray's bounding cylinder
};
// The segments, levels and POV-Ray's bounding cylinder of a lathe.
PreparedLathe prepare_lathe(const Lathe& l);
Prepared<PreparedLathe> prepare(const Lathe& l, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PreparedLathe& l);
Aabb bounds(const PreparedLathe& l);
bool inside(const Vec3& p, const PreparedLathe& l);
// Every crossing of the line, sorted: the spline's surface (toggling where x > 0), the flat
// segments and the invisible planes and cylinder where POV-Ray's parity test changes.
void line_crossings(const Ray& ray, const PreparedLathe& l, double t_lo, double t_hi, CrossingList& out);

// ---- sor { N, <x, y>... [open] }: POV-Ray's surface of revolution: on each of its N-3 segments
// between points 1 and N-2 (heights strictly rising) x² is a cubic in y through the points with
// slopes from their neighbours; caps close it at the lowest and highest point unless `open`,
// which keeps POV-Ray's inside (the caps then only bound it, unseen). -------------------------------
struct Sor {
  std::vector<Vec2> points;
  bool open = false;
};
// The first point that POV-Ray rejects ("Incorrect point in surface of revolution"), or -1.
int sor_bad_point(const Sor& s);
// One segment: x² as a cubic in s = (y - y0) / (y1 - y0).
struct SorSegment {
  double y0 = 0.0, y1 = 1.0;
  double c[4] = {0, 0, 0, 0};
  double r2_start = 0.0, r2_end = 0.0;  // x² of its end points, exactly
  double r2_max = 0.0;                  // the largest x² on the segment
};
struct PreparedSor {
  std::vector<SorSegment> segments;
  double radius_hi = 0.0, height_lo = 0.0, height_hi = 0.0;  // POV-Ray's bounding cylinder
  double base_r2 = 0.0, cap_r2 = 0.0;                         // squared radii of the caps
  bool open = false;
};
PreparedSor prepare_sor(const Sor& s);
Prepared<PreparedSor> prepare(const Sor& s, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PreparedSor& s);
Aabb bounds(const PreparedSor& s);
bool inside(const Vec3& p, const PreparedSor& s);
void line_crossings(const Ray& ray, const PreparedSor& s, double t_lo, double t_hi, CrossingList& out);

// ---- ovus { bottom_radius, top_radius }: POV-Ray 3.7's egg: a sphere of the bottom radius at the
// origin and one of the top radius at <0, bottom_radius, 0>, joined by a band of a spindle torus
// tangent to both (geometry/revolution.cpp). POV-Ray makes it a sphere when top_radius >=
// 2 bottom_radius, and so does the parser. Convex: at most two crossings. --------------------------
struct Ovus {
  double bottom_radius = 1.0;
  double top_radius = 0.5;
};
// The ovus with its band: the torus circle (x + horizontal)² + (y - vertical)² = connecting² in the
// half-plane x >= 0, used where band_lo < y < band_hi.
struct PreparedOvus {
  double bottom = 1.0, top = 0.5;
  double connecting = 1.0, horizontal = 0.0, vertical = 0.0;
  double band_lo = 0.0, band_hi = 0.0;
};
PreparedOvus prepare_ovus(const Ovus& o);
Prepared<PreparedOvus> prepare(const Ovus& o, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PreparedOvus& o);
Aabb bounds(const PreparedOvus& o);
bool inside(const Vec3& p, const PreparedOvus& o);
LineCrossings line_crossings(const Ray& ray, const PreparedOvus& o);

// ---- superellipsoid { <e, n> }: (|x|^(2/e) + |y|^(2/e))^(e/n) + |z|^(2/n) <= 1 (geometry/
// superellipsoid.cpp), with POV-Ray's inside tolerance (its surface counts as inside). Shapes
// with e or n above 2 are not convex and cross a line up to a dozen times. --------------------------
struct Superellipsoid {
  double e = 1.0;
  double n = 1.0;
};
Prepared<Superellipsoid> prepare(const Superellipsoid& s, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const Superellipsoid& s);
Aabb bounds(const Superellipsoid& s);
bool inside(const Vec3& p, const Superellipsoid& s);
void line_crossings(const Ray& ray, const Superellipsoid& s, double t_lo, double t_hi, CrossingList& out);
// The nearest crossing in (t_lo, t_hi), searching no further than it; with `any_hit` some crossing
// there, whose t is only known to lie in the window (for shadow rays).
std::optional<Crossing> first_crossing(const Ray& ray, const Superellipsoid& s, double t_lo, double t_hi, bool any_hit);

// ---- sphere_sweep { linear_spline | b_spline | cubic_spline N, <centre>, radius, ... [tolerance F] }:
// the union of the spheres whose centre and radius follow the spline (geometry/sweeps.cpp);
// cubic_spline is Catmull-Rom through spheres 1 to N-2. Its inside is POV-Ray's test: inside a
// segment when some sphere of it has the point on its surface, which leaves out points inside
// every sphere of a short, fat segment. Crossings closer than the tolerance are not seen. --------------
enum class SweepSpline { linear, b_spline, cubic };
struct SphereSweep {
  SweepSpline spline = SweepSpline::linear;
  std::vector<Vec3> centers;
  std::vector<double> radii;
  double tolerance = 1e-6;  // POV-Ray's default depth tolerance
};
// One segment: centre c(u) and radius r(u), cubics in u over [0, 1] (coefficients of u^0 .. u^3).
struct SweepSegment {
  Vec3 c[4] = {Vec3(0.0), Vec3(0.0), Vec3(0.0), Vec3(0.0)};
  double r[4] = {0, 0, 0, 0};
  int degree = 1;
  Aabb box;                   // holds every sphere of the segment
  bool hole = false;          // its end spheres overlap: POV-Ray's inside test may leave a hole
};
struct PreparedSweep {
  std::vector<SweepSegment> segments;
  Aabb pov_box;  // POV-Ray's box: the written spheres, twice their radius for Catmull-Rom
  Aabb box;      // the union of the segments' boxes
  double tolerance = 1e-6;
};
PreparedSweep prepare_sweep(const SphereSweep& s);
// Folds rotations, uniform scales and translations into the spheres, as POV-Ray does.
Prepared<PreparedSweep> prepare(const SphereSweep& s, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PreparedSweep& s);
Aabb bounds(const PreparedSweep& s);
Aabb culling_bounds(const PreparedSweep& s);
bool inside(const Vec3& p, const PreparedSweep& s);
// The surface of the union of spheres (visible, toggling) and the invisible ends of POV-Ray's holes.
void line_crossings(const Ray& ray, const PreparedSweep& s, double t_lo, double t_hi, CrossingList& out);
// ---- blob { threshold T, components [sturm] [hierarchy] }: the solid where the summed field of
// the components exceeds the threshold (POV-Ray). A component of strength S and radius R adds
// S (1 - d²/R²)² where d < R, d being the distance to its centre (sphere) or to its segment
// (cylinder: a capsule of field), measured in the component's own space; negative strengths
// subtract. Definitions in geometry/blob.cpp. ------------------------------------------------------
enum class BlobKind : uint8_t { sphere, cylinder };
struct BlobComponent {
  BlobKind kind = BlobKind::sphere;
  double strength = 1.0;
  double radius = 1.0;
  Vec3 center{0.0};                    // sphere
  Vec3 base{0.0}, apex{0.0, 0.0, 1.0};  // cylinder
  bool has_transform = false;  // the component has a transform of its own (POV-Ray's ellipsoid form)
  Transform transform;         // component space to blob space, after centre, base and apex
};
struct Blob {
  double threshold = 1.0;
  std::vector<BlobComponent> components;
  bool hierarchy = true;  // a hierarchy over the components (`hierarchy off` drops it; speed only)
};
// Applies a component modifier as POV-Ray does: a sphere without a transform of its own keeps
// it so when translated, rotated or uniformly scaled (`keeps_sphere`), moving its centre and
// radius; anything else (and anything on a cylinder) composes into the component's transform.
void transform_component(BlobComponent& c, const Transform& t, bool keeps_sphere);
// One piece of the field: a sphere component, or a cylinder's body or one of its end caps.
// Piece space is p_local = linear p + offset; there the sphere and caps are centred at `centre`
// and the body runs along z from 0 to `length`.
enum class BlobPieceKind : uint8_t { sphere, body, base_cap, apex_cap };
struct BlobPiece {
  BlobPieceKind kind = BlobPieceKind::sphere;
  int component = 0;  // its index in Blob::components (whose texture it carries)
  glm::dmat3 linear{1.0};
  Vec3 offset{0.0};
  Vec3 centre{0.0};
  double length = 0.0;
  double radius2 = 1.0;
  double c[3] = {0.0, 0.0, 0.0};  // field c0 r⁴ + c1 r² + c2 where r² < radius2
  Aabb box;                       // blob space
};
// A blob ready for ray tests: its pieces, a hierarchy over them when there are many, its box and
// POV-Ray's (from its components' bounding spheres), shared by the leaves of one blob.
struct PreparedBlob {
  double threshold = 1.0;
  std::vector<BlobPiece> pieces;
  Bvh bvh;
  bool use_bvh = false;
  Vec3 centre{0.0};  // of the box: rays are solved around it
  Aabb box;
  Aabb pov_box;
};
struct BlobLeaf {
  std::shared_ptr<const PreparedBlob> prepared;
};
PreparedBlob prepare_blob(const Blob& b);
Prepared<BlobLeaf> prepare(const Blob& b, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const BlobLeaf& b);
Aabb bounds(const BlobLeaf& b);
// POV-Ray's box of a blob: the boxes of its positive components' bounding spheres.
Aabb culling_bounds(const BlobLeaf& b);
// One piece's field at a point (blob space).
double blob_piece_field(const BlobPiece& piece, const Vec3& p);
// The field at a point (blob space), and its gradient when asked for.
double blob_field(const PreparedBlob& b, const Vec3& p, Vec3* gradient = nullptr);
// POV-Ray's inside test: the field exceeds the threshold less 1e-6.
bool inside(const Vec3& p, const BlobLeaf& b);
// The crossings with t in (t_lo, t_hi), sorted, and the inside state just after t_lo; like
// POV-Ray, a blob ignores its own surfaces closer than 0.01 to the ray origin.
void line_crossings(const Ray& ray, const BlobLeaf& b, double t_lo, double t_hi, CrossingList& out);
// The nearest crossing in (t_lo, t_hi), stopping the sweep there.
std::optional<Crossing> first_crossing(const Ray& ray, const BlobLeaf& b, double t_lo, double t_hi, bool any_hit,
                                       CrossingList& scratch);

// ---- julia_fractal { <4-D parameter> [quaternion | hypercomplex] [function] [max_iteration N]
// [precision F] [slice <4-D normal>, distance] }: the 3-D slice of a 4-D Julia set, traced as
// POV-Ray does (marching by its distance estimate, then bisection). Definitions in
// geometry/fractal.cpp. ----------------------------------------------------------------------------
enum class FractalAlgebra : uint8_t { quaternion, hypercomplex };
// The iterated function z -> f(z) + c; quaternions take sqr and cube only.
enum class FractalFunction : uint8_t {
  sqr, cube, reciprocal, exp, ln, sin, asin, cos, acos, tan, atan, sinh, asinh, cosh, acosh, tanh, atanh, pwr,
  count
};
struct JuliaFractal {
  Vec4 julia{1.0, 0.0, 0.0, 0.0};
  FractalAlgebra algebra = FractalAlgebra::quaternion;
  FractalFunction function = FractalFunction::sqr;
  Vec2 exponent{0.0};  // pwr(x, y)
  int max_iteration = 20;
  double precision = 1.0 / 20.0;  // the smallest marching step (POV-Ray keeps 1 / precision)
  Vec4 slice{0.0, 0.0, 0.0, 1.0};  // unit normal of the slicing hyperplane (its w part not 0)
  double slice_distance = 0.0;
};
// A fractal ready for ray tests: with its bounding sphere's radius and the escape value.
struct PreparedFractal {
  JuliaFractal f;
  double radius = 2.0;
  double exit_value = 4.0;
  bool transformed = false;  // the leaf has a transform (rays then have their direction normalised)
};
Prepared<PreparedFractal> prepare(const JuliaFractal& f, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PreparedFractal& f);
Aabb bounds(const PreparedFractal& f);
// POV-Ray's inside test: the orbit of the point stays bounded for max_iteration steps.
bool inside(const Vec3& p, const PreparedFractal& f);
// The crossings POV-Ray's marcher finds from the ray origin (or the bounding sphere) within
// (t_lo, t_hi), and the inside state just after t_lo.
void line_crossings(const Ray& ray, const PreparedFractal& f, double t_lo, double t_hi, CrossingList& out);
// The first crossing the marcher finds, if within (t_lo, t_hi): like POV-Ray outside CSG, it
// marches no further (a crossing too near to count hides the ones beyond).
std::optional<Crossing> first_crossing(const Ray& ray, const PreparedFractal& f, double t_lo, double t_hi,
                                       bool any_hit, CrossingList& scratch);

// ---- bicubic_patch { type 0|1 [flatness F] [u_steps N] [v_steps N] 16 control points }: a Bezier
// patch, subdivided as POV-Ray does (until flat within F or N levels deep in each direction) into
// pairs of triangles with the patch's own normals at their corners. An open surface. Both types
// give the same triangles (type 0 finds them per ray, type 1 ahead), so both are tessellated
// ahead, in world space (the flatness is measured there). Definitions in geometry/patches.cpp. -----
struct BicubicPatch {
  int type = 0;
  double flatness = 0.0;
  int u_steps = 0, v_steps = 0;
  Vec3 points[4][4];  // points[u][v]
  Vec2 uv_corners[4] = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}};  // uv_vectors
};
// A tessellated patch: its triangles as a mesh with normals, and POV-Ray's box (the control points').
struct PatchLeaf {
  std::shared_ptr<const PreparedMesh> mesh;  // its uvs: the patch parameters <u, v> of the corners
  Aabb pov_box;
  Vec2 uv_corners[4] = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}};  // the patch's uv_vectors
};
// The triangles of a patch (control points in the space of the result).
Mesh tessellate_patch(const BicubicPatch& patch);
// Always folds the transform: POV-Ray transforms the control points before subdividing.
Prepared<PatchLeaf> prepare(const BicubicPatch& p, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PatchLeaf& p);
Aabb bounds(const PatchLeaf& p);
Aabb culling_bounds(const PatchLeaf& p);
bool inside(const Vec3& p, const PatchLeaf& patch);
void line_crossings(const Ray& ray, const PatchLeaf& p, double t_lo, double t_hi, CrossingList& out);
std::optional<Crossing> first_crossing(const Ray& ray, const PatchLeaf& p, double t_lo, double t_hi, bool any_hit);
Vec3 shading_normal(const PatchLeaf& p, int face, double u, double v);

// ---- isosurface { function { ... } [contained_by { box { lo, hi } | sphere { c, r } }]
// [threshold F] [accuracy F] [max_gradient F] [evaluate P0, P1, P2] [open] [max_trace N |
// all_intersections] }: the surface f(p) = threshold inside its container, found along each ray
// as POV-Ray 3.7 finds it (bisection guided by the maximum gradient). Inside: in the container
// and f(p) <= threshold. Definitions in geometry/isosurface.cpp. -------------------------------
struct CompiledFunction;  // func/function.h
struct Isosurface {
  std::shared_ptr<const CompiledFunction> function;  // f(x, y, z)
  bool sphere_container = false;
  Vec3 box_lo{-1.0}, box_hi{1.0};          // contained_by box (the default: <-1,-1,-1>, <1,1,1>)
  Vec3 sphere_center{0.0};                 // contained_by sphere
  double sphere_radius = 1.0;
  double threshold = 0.0;
  double accuracy = 0.001;
  double max_gradient = 1.1;
  bool evaluate = false;                   // evaluate P0, P1, P2: max_gradient adapts as rays find more
  double eval[3] = {0.0, 0.0, 0.0};
  bool open = false;                       // the container's walls are no surface
  int max_trace = 1;                       // surfaces found per ray (all_intersections: 10)
};
constexpr int kIsosurfaceMaxTrace = 10;    // POV-Ray's ISOSURFACE_MAXTRACE
// What the rays learn as they go (shared by all threads; lock-free): the largest gradient seen,
// for POV-Ray's warning, and the adapted max_gradient of `evaluate`.
struct IsosurfaceStats;
struct IsosurfaceLeaf {
  Isosurface iso;
  std::shared_ptr<IsosurfaceStats> stats;
};
Prepared<IsosurfaceLeaf> prepare(const Isosurface& iso, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const IsosurfaceLeaf& iso);
// The container's box.
Aabb bounds(const IsosurfaceLeaf& iso);
// POV-Ray's inside test: in the container and f(p) - threshold <= 0.
bool inside(const Vec3& p, const IsosurfaceLeaf& iso);
// The surfaces POV-Ray's solver finds from the ray origin on (the first max_trace of them
// visible, later sign changes up to kIsosurfaceMaxTrace as invisible state changes), and the
// container's walls where the state changes there; t along the ray, origin state first.
void line_crossings(const Ray& ray, const IsosurfaceLeaf& iso, double t_lo, double t_hi, CrossingList& out);
// The first surface POV-Ray's solver lists in (t_lo, t_hi).
std::optional<Crossing> first_crossing(const Ray& ray, const IsosurfaceLeaf& iso, double t_lo, double t_hi,
                                       bool any_hit, CrossingList& scratch);
// The largest gradient the rays found so far and the max_gradient in use (adapted by evaluate).
double isosurface_found_gradient(const IsosurfaceLeaf& iso);
// POV-Ray's warning about max_gradient after a render (empty when there is none to give).
std::string isosurface_gradient_warning(const IsosurfaceLeaf& iso);

// ---- parametric { function { x(u,v) }, function { y(u,v) }, function { z(u,v) } <u1,v1>,
// <u2,v2> [contained_by { box | sphere }] [accuracy F] [max_gradient F] [precompute D x,y,z] }:
// the surface (x(u,v), y(u,v), z(u,v)) over the uv rectangle, found as POV-Ray 3.7 finds it (the
// uv rectangle halved until the ranges the functions can reach, by max_gradient, pin the ray's
// t within accuracy). It has no inside (POV-Ray's Inside is always false) and POV-Ray reports
// one hit per ray: the first along the line inside the container, which may lie behind the
// origin. Definitions in geometry/parametric.cpp. -----------------------------------------------
struct Parametric {
  std::shared_ptr<const CompiledFunction> functions[3];  // x, y, z of (u, v): parameters 0 and 1
  double u_lo = 0.0, u_hi = 1.0, v_lo = 0.0, v_hi = 1.0;
  bool sphere_container = false;
  Vec3 box_lo{-1.0}, box_hi{1.0};  // contained_by box (the default: <-1,-1,-1>, <1,1,1>)
  Vec3 sphere_center{0.0};         // contained_by sphere
  double sphere_radius = 1.0;
  double accuracy = 0.001;
  double max_gradient = 1.0;
  int precompute_depth = 0;                    // precompute D: 1..20 (0: none)
  bool precompute[3] = {false, false, false};  // which of x, y, z are precomputed
};
// Each function's range over the uv rectangles of POV-Ray's precompute tree (node 1 the whole
// rectangle, nodes 2n and 2n+1 its halves), for the functions flagged; empty for the others.
struct ParametricTables {
  std::vector<double> lo[3], hi[3];
};
struct ParametricLeaf {
  Parametric par;
  std::shared_ptr<const ParametricTables> tables;  // null without precompute
};
Prepared<ParametricLeaf> prepare(const Parametric& par, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const ParametricLeaf& par);
// The container's box.
Aabb bounds(const ParametricLeaf& par);
// Never inside, as in POV-Ray.
bool inside(const Vec3& p, const ParametricLeaf& par);
// POV-Ray's one hit (visible, no change of inside), its normal from the uv derivatives and u, v.
void line_crossings(const Ray& ray, const ParametricLeaf& par, double t_lo, double t_hi, CrossingList& out);

// ---- height_field { image [smooth] [water_level F] [hierarchy B] }: POV-Ray's grid of heights
// over the unit square of the x-z plane, one vertex per image pixel (the image's bottom row at
// z = 0), heights 0..65535 mapped to y in [0, 1) by 1/65536; each cell is two triangles split
// along its (x+1, z)-(x, z+1) diagonal. The inside is everything below the surface (or below the
// water level) over the square, unbounded downwards; the sides are open (no surface), as are the
// parts below water_level. Definitions in geometry/heightfield.cpp. ---------------------------------
struct HeightField {
  int width = 0;  // vertices along x (image columns), at least 2
  int depth = 0;  // vertices along z (image rows), at least 2
  std::shared_ptr<const std::vector<uint16_t>> heights;  // [z * width + x], POV-Ray's HF_VAL
  double water_level = 0.0;  // in [0, 1]: the part below is cut off
  bool smooth = false;       // shading normals blended from POV-Ray's vertex normals
  bool hierarchy = true;     // POV-Ray's block hierarchy (speed only here)
};
// The grid shared by a height field's leaves: heights in raw units, each cell's height range,
// the box's floor and ceiling (POV-Ray's bounding corners) and the quantized vertex normals.
struct HeightFieldGrid {
  int width = 0, depth = 0;
  std::vector<double> heights;
  std::vector<float> cell_lo, cell_hi;  // per cell: lowest and highest corner, floor included
  double floor = 0.0;    // max(lowest height, 65536 water_level) - 0.001
  double ceiling = 0.0;  // highest height + 0.001
  std::vector<Vec3> normals;  // smooth: per vertex, as POV-Ray stores them (short / 32767)
  bool smooth = false;
};
struct PreparedHeightField {
  std::shared_ptr<const HeightFieldGrid> grid;
  glm::dmat3 normal_to_world{1.0};    // raw grid normals to world normals (smooth shading)
  glm::dmat3 world_to_object_n{1.0};  // world normals back to object normals (the leaf maps them out)
};
Prepared<PreparedHeightField> prepare(const HeightField& h, const Transform& world, PrepareContext& ctx);
SolidRules solid_rules(const PreparedHeightField& h);
// POV-Ray's box: the unit square from the floor to the ceiling (heights / 65536).
Aabb bounds(const PreparedHeightField& h);
// POV-Ray's inside test: over the square, below the ceiling, and below the floor or the surface
// (heights raised to the floor).
bool inside(const Vec3& p, const PreparedHeightField& h);
// Every crossing with t < t_hi, sorted: the surface (visible), and where the inside begins or ends
// without a surface (the open sides, the floor under cells below the water level).
void line_crossings(const Ray& ray, const PreparedHeightField& h, double t_lo, double t_hi, CrossingList& out);
// The nearest surface crossing in (t_lo, t_hi), walking the cells along the ray.
std::optional<Crossing> first_crossing(const Ray& ray, const PreparedHeightField& h, double t_lo, double t_hi,
                                       bool any_hit);
// The cell's triangle normal, or with `smooth` POV-Ray's blend of its corners' normals (face: the
// cell, u and v: the position in it).
Vec3 shading_normal(const PreparedHeightField& h, int face, double u, double v);

// ---- the list of solids ------------------------------------------------------------------------

// A list of types, to derive variants from.
template <class... Ts>
struct TypeList {
  static constexpr size_t size = sizeof...(Ts);
  // std::variant of the types and `More`.
  template <class... More>
  using variant_with = std::variant<Ts..., More...>;
  // std::variant of F<T>::type for every type.
  template <template <class> class F>
  using variant_of = std::variant<typename F<Ts>::type...>;
};

// Every primitive solid, by its description type. The order is the variants' order.
using SolidList = TypeList<Sphere, Box, Plane, Cylinder, Cone, Disc, Torus, Quadric, Polynomial, Triangle,
                           SmoothTriangle, Polygon, Mesh, Prism, Glyph, Lathe, Sor, Ovus, Superellipsoid,
                           SphereSweep, Blob, JuliaFractal, BicubicPatch, Isosurface, HeightField, Parametric>;

// The prepared (leaf) type of a solid's description, as its `prepare` returns it.
template <class D>
struct LeafOf {
  using type = decltype(prepare(std::declval<const D&>(), std::declval<const Transform&>(),
                                std::declval<PrepareContext&>()).geom);
};

// ---- generic queries built on the crossings ----------------------------------------------------

// Nearest visible crossing with t in (t_min, t_max) of a solid with fixed crossings.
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

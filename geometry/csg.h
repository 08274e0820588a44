// CSG by ray spans (Roth): every node answers a ray with its inside state at the start of a ray
// window and the sorted events where that state changes or a visible surface lies. Parents combine
// their operands' events by a sweep, with POV-Ray 3.7's surface rules (see csg.cpp for the rule
// on coincident surfaces). A ShapeSet is first compiled into a flat program of nodes: transforms
// composed, differences turned into intersections with complemented operands, bounds computed.
//
// POV-Ray behaviours reproduced (each checked against renders of the real binary, see
// tests/geometry/pov_compare_test.cpp): union keeps interior surfaces, merge drops them; any
// inversion above a union makes it filter like a merge; triangles, polygons and meshes without
// inside_vector are never inside, inverted or not; a plane's surface stays inside when inverted;
// inversion is not pushed into clip objects; open cylinders/cones are solid for inside tests;
// a disc's inside is the half-space behind it; bounded_by on primitives is dropped (Remove_Bounds);
// a top-level object is culled by POV-Ray's own box (meet of an intersection's non-inverted
// operands, which for a disc is its flat box).
#pragma once

#include "geometry/bvh.h"
#include "geometry/leaf.h"
#include "geometry/shapes.h"

#include <variant>

namespace solidray {

constexpr int kNoNode = -1;

// Crossings closer than this (relative to the ray's scale, see ray_length_scale) are one event: it decides
// coincident surfaces deterministically, far above rounding noise and far below any real feature.
constexpr double kCoincidentRel = 1e-9;
// An operation with at least this many operands gets a hierarchy over their boxes.
constexpr int kCsgBvhMinOperands = 6;

// A prepared primitive and its composed world transform: an index into CsgProgram::transforms,
// or kIdentityTransform when there is none or it was folded into the geometry.
struct CsgLeaf {
  LeafGeom geom;
  int transform = kIdentityTransform;
};

// The operands of a big operation: a hierarchy over the finite ones, the rest always tested.
struct OperandIndex {
  Bvh bvh;
  std::vector<int> unbounded;  // operand positions with infinite boxes
};

// One compiled node. Differences are intersections whose later operands are complemented, and a
// complemented union filters like a merge (POV-Ray's De Morgan rewrite), so op is never difference.
struct CsgNode {
  bool is_leaf = true;
  CsgOp op = CsgOp::union_op;
  bool complement = false;   // the inside is complemented (inverse, or a difference's operand)
  bool flip_normal = false;  // leaf: odd number of complements from the root, so normals reverse
  bool outer = false;        // inside state of every point outside `box`
  bool at_boundary = false;  // leaf: POV-Ray's inside answer on its own surface (after complement)
  bool clip_flip = false;    // complement the clipped result (see compile_shape on clipped_by)
  uint32_t flags = 0;        // own flags and all ancestors'
  int shape = kNoShape;      // the ShapeSet shape this node came from (a leaf's is Hit::shape)
  int leaf = -1;             // index into CsgProgram::leaves
  int first = 0, count = 0;  // operands: links[first .. first + count)
  int clip_first = 0, clip_count = 0;
  int bound_first = 0, bound_count = 0;
  int operand_index = -1;    // index into CsgProgram::operand_indices, or -1
  int outer_count = 0;       // number of operands whose `outer` is true
  bool unbounded = false;    // `box` is all of space (no box test needed)
  bool box_holds_parent = false;  // operand: `box` holds its operation's, so a ray meeting that meets this
  Aabb box;                  // holds every surface and every point whose inside is not `outer`
  Aabb surface_box;          // holds every visible surface
  Aabb pov_box;              // POV-Ray's bounding box of the object, which it culls top-level rays by
};

// A compiled scene: nodes linked by index.
struct CsgProgram {
  std::vector<CsgNode> nodes;
  std::vector<CsgLeaf> leaves;
  std::vector<Transform> transforms;  // the leaves' world_from_object that did not fold
  std::vector<int> links;
  std::vector<OperandIndex> operand_indices;
  PrepareContext prepare;        // bounds_only: compile for bounds (meshes get no hierarchy)
  bool remove_primitive_bounds = true;  // POV-Ray's Remove_Bounds: ignore bounded_by on primitives
};

// A leaf's world_from_object, or null when it is the identity.
inline const Transform* leaf_transform(const CsgProgram& program, const CsgLeaf& leaf) {
  return leaf.transform == kIdentityTransform ? nullptr : &program.transforms[leaf.transform];
}

// One event along a ray: where a node's inside state may change and/or a surface lies.
struct CsgEvent {
  double t = 0.0;
  Vec3 normal{0.0};          // object-space normal of the leaf's primitive (not yet flipped)
  int leaf_node = kNoNode;   // the leaf node whose surface lies here; kNoNode when none is visible
  int face = 0;              // mesh face
  float u = 0.f, v = 0.f;    // triangle barycentrics
  bool inside_after = false; // the node's inside state just after t
  bool inside_at = false;    // POV-Ray's inside test of the node at this very point (boundary rule)
};

// A ray with what span evaluation precomputes once.
struct CsgRay {
  Ray ray;
  BvhRay box_ray;
  mutable double scale = -1.0;  // ray_length_scale(ray), worked out on first use (see length_scale)
};

namespace detail {
struct OrderKey {
  double t;
  int input;
  int event;
};
struct InputState {
  int begin, end;
  int stamp;
  bool state, at;
};
}  // namespace detail

// Working memory of span evaluation, reused from ray to ray so the hot path does not allocate.
struct CsgScratch {
  std::vector<CsgEvent> events;
  std::vector<detail::OrderKey> order;
  std::vector<detail::InputState> inputs;
  std::vector<int> active;
  CrossingList crossings;  // crossings of a leaf whose solid lists them (meshes)
  std::optional<LineCrossings> fixed;  // those of a leaf with fixed crossings (kept here: a fresh one is cleared per leaf)
  int stamp = 0;
};

// The result of evaluating a node over (t_lo, t_hi): its inside state just after t_lo and its
// events, sorted by t, in scratch.events[begin, end).
struct CsgSpans {
  bool starts_inside = false;
  int begin = 0, end = 0;
};

// What a node inherits from its ancestors when compiled.
struct CompileParent {
  Transform world;            // the parent's world_from_object
  uint32_t flags = 0;         // the flags of all ancestors
  bool parity = false;        // odd number of complements above (normals reverse)
  bool complemented = false;  // some complement above: POV-Ray's Invert has turned unions into merges
};

// Compiles shape `index` of the set and its subtree; `complement` adds a complement (a
// difference's later operand). Returns the node index.
int compile_shape(const ShapeSet& set, int index, const CompileParent& parent, bool complement, CsgProgram& program);
// Prepares a ray for evaluation.
CsgRay make_csg_ray(const Ray& ray);
// The ray's length scale in parameter units: the coincidence tolerance at t is
// kCoincidentRel * (scale + |t|), relative to the size of the numbers involved (the origin's
// coordinates, t·|dir|).
double ray_length_scale(const Ray& ray);
// ray_length_scale of the ray, computed once per CsgRay (most rays of a big scene never need it).
inline double length_scale(const CsgRay& cr) {
  if (cr.scale < 0.0) cr.scale = ray_length_scale(cr.ray);
  return cr.scale;
}
// Evaluates a node's spans; surfaces of leaves with flags in skip_flags are invisible (their
// inside still counts). The result stays in scratch until the caller truncates it.
CsgSpans evaluate(const CsgProgram& program, int node, const CsgRay& ray, double t_lo, double t_hi,
                  uint32_t skip_flags, CsgScratch& scratch);
// The nearest visible surface of a node in (t_lo, t_hi), leaving scratch as it was; with
// `any_hit` some visible surface there, not necessarily the nearest (for shadow rays). On a hit,
// `box_entry` (if given) gets where the ray enters the node's surface box, from t_lo on.
std::optional<CsgEvent> nearest_surface(const CsgProgram& program, int node, const CsgRay& ray, double t_lo,
                                        double t_hi, uint32_t skip_flags, CsgScratch& scratch,
                                        bool any_hit = false, double* box_entry = nullptr);
// POV-Ray's Inside_Object for a compiled node: the point test, clipped_by included.
bool inside(const CsgProgram& program, int node, const Vec3& world_point);
// Unit outward world normal of an event's surface, and its shading normal (smooth triangles).
void event_normals(const CsgProgram& program, const CsgEvent& e, Vec3& normal, Vec3& shading);

}  // namespace solidray

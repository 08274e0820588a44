// The built, queryable geometry of a scene: closest-hit and any-hit ray queries.
#pragma once

#include "geometry/bvh.h"
#include "geometry/csg.h"
#include "geometry/grid.h"
#include "geometry/shapes.h"

#include <optional>

namespace solidray {

// POV-Ray's MIN_ISECT_DEPTH: hits closer than this to the ray origin are ignored.
constexpr double kMinIsectDepth = 1e-4;

// A surface hit in world space; `normal` is the unit outward normal, not yet flipped to the ray.
struct Hit {
  double t = kInfinity;
  Vec3 point{0.0};
  Vec3 normal{0.0, 1.0, 0.0};
  Vec3 shading_normal{0.0, 1.0, 0.0};  // interpolated for smooth triangles/meshes, else == normal
  int shape = kNoShape;                // the primitive whose surface was hit
  int face = 0;                        // the face of a mesh
  // Where the surface came from, for its uv (geometry/uv.h): the leaf node of `program`, or the
  // compact sphere (index into `spheres`); and the barycentrics on a mesh face.
  int leaf_node = -1;
  int sphere_item = -1;
  float bary_u = 0.f, bary_v = 0.f;
};

// The accelerator over the top-level objects with finite bounds (meshes and large CSG operands
// keep their own hierarchies either way); `none` tests every object on every ray (for checking).
enum class Accel { bvh, grid, none };

// A compact top-level sphere as the queries hold it (ShapeSet::spheres and plain top-level
// spheres of the shape set end up here): 40 bytes, tested without a compiled program node.
struct SphereItem {
  Sphere sphere;
  int shape = kNoShape;  // Hit::shape of its surface
  uint32_t flags = 0;
};

// Geometry prepared for ray queries. Built once, then read-only and shared by all threads.
// The shape set itself is not kept: only what the renderer asks of a hit shape.
struct SceneGeometry {
  std::vector<int> shape_materials;  // Shape::material of every shape, by Hit::shape
  CsgProgram program;                // the compiled shapes
  // The top-level objects (top-level unions dissolved), numbered as items: item i < items.size()
  // is program node items[i], item items.size() + k is spheres[k].
  std::vector<int> items;
  std::vector<SphereItem> spheres;
  Accel accel = Accel::bvh;        // which of bvh and grid is built and queried
  Bvh bvh;                         // over the items with finite bounds
  Grid grid;                       // the same items in a regular grid
  std::vector<int> unbounded;      // items with infinite bounds (planes, quadrics), tested always;
                                   // with Accel::none every item
  // With the BVH: the items whose inside may reach beyond their box in it (inverse objects,
  // bounded_by, infinite or empty boxes), which every point query tests.
  std::vector<int> inside_anywhere;
};

// A surface of a top-level object met before the ray enters the object's culling box (POV-Ray's
// box can be smaller than the surface, see add_items); kept aside until the nearest hit is known.
struct EarlyHit {
  double entry = 0.0;  // where the ray enters the culling box
  int item = 0;
  CsgEvent event;
};

// Per-thread working memory of the queries; passing one avoids the thread-local default.
struct QueryScratch {
  CsgScratch csg;
  uint64_t box_tests = 0;     // top-level hierarchy nodes tested (BVH only), for statistics
  uint64_t object_tests = 0;  // top-level objects tested, for statistics
  GridMailbox mailbox;
  std::vector<EarlyHit> early;
  std::vector<int> segment;  // a shadow ray's segment_items, kept over its legs
};

// The last occluder found for one light (POV-Ray's shadow cache), tested first on the next ray.
struct ShadowCache {
  int item = -1;
};

// Build choices: the first mirrors a POV-Ray option, the second picks the accelerator.
struct GeometryOptions {
  bool remove_bounds = true;  // Remove_Bounds (+UR, on by default): bounded_by on primitives is ignored
  Accel accel = Accel::bvh;   // top-level accelerator; every choice gives the same answers
};

// Prepares a shape set for queries (freeing the set once it is compiled, before the hierarchy is built).
SceneGeometry build_geometry(ShapeSet set);
// The same with explicit options.
SceneGeometry build_geometry(ShapeSet set, const GeometryOptions& options);
// Nearest hit with t in (t_min, t_max), skipping shapes whose flags intersect skip_flags. The
// answer does not depend on the accelerator: of two top-level objects hit at exactly the same t
// the one with the lower shape index wins (for a parsed scene the one written first, except that
// compact spheres come after all other shapes), and a surface lying before its object's culling
// box counts only when the ray enters that box before the nearest other hit.
std::optional<Hit> intersect(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                             uint32_t skip_flags = 0);
// The same with explicit scratch memory.
std::optional<Hit> intersect(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                             uint32_t skip_flags, QueryScratch& scratch);
// The items whose surfaces a segment [t_min, t_max] of the ray may meet (their surface boxes, or
// for compact spheres their spans, meet it), skipping shapes with skip_flags: a ray along a part
// of the segment, shorter by a tolerance at each end, meets no others.
void segment_items(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags,
                   QueryScratch& scratch, std::vector<int>& items);
// intersect's answer testing only `items`, which segment_items gave for a segment holding this ray's
// (t_min, t_max): the same hit without walking the accelerator again (a shadow ray's later legs).
std::optional<Hit> intersect_items(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                                   uint32_t skip_flags, QueryScratch& scratch, const std::vector<int>& items);
// True when any surface lies on the ray in (t_min, t_max), skipping shapes with skip_flags.
bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags = 0);
// The same with explicit scratch memory.
bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags,
              QueryScratch& scratch);
// The same, testing the cached occluder first and remembering the one found (one cache per light
// and thread).
bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags,
              QueryScratch& scratch, ShadowCache& cache);
// True when a world point is inside a top-level object (POV-Ray's Inside_Object over the roots).
bool inside_any(const SceneGeometry& geo, const Vec3& point);
// The shapes (Hit::shape of the top-level objects) whose inside holds a world point, skipping
// objects with skip_flags, by increasing shape index.
std::vector<int> containing_shapes(const SceneGeometry& geo, const Vec3& point, uint32_t skip_flags = 0);
// The same into `found` (cleared first), which keeps its memory from call to call.
void containing_shapes(const SceneGeometry& geo, const Vec3& point, uint32_t skip_flags, std::vector<int>& found);
// World bounds of one shape under its own transform (empty for an empty shape, infinite for unbounded ones).
Aabb shape_bounds(const ShapeSet& set, int shape);
// POV-Ray's bounding box of one shape under its own transform, as min_extent and max_extent
// report it: a primitive's box in its own space through its transform (exact where POV-Ray folds
// the transform into the primitive: spheres under similarities, boxes under axis scales,
// triangles), a CSG's box from its operands' boxes in its own space, then through its transform.
Aabb pov_bounds(const ShapeSet& set, int shape);

}  // namespace solidray

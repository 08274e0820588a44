// Scene geometry as described by the parser: primitives and CSG nodes in one flat vector,
// linked by index. `build_geometry` (scene_geometry.h) turns a ShapeSet into a query structure.
#pragma once

#include "geometry/primitives.h"

#include <cstdint>
#include <optional>
#include <variant>
#include <vector>

namespace solidray {

constexpr int kNoShape = -1;
constexpr int kNoMaterial = -1;
constexpr int kIdentityTransform = -1;  // no transform (an index into ShapeSet::transforms otherwise)

enum class CsgOp : uint8_t { union_op, merge_op, intersection_op, difference_op };

// union / merge / intersection / difference of child shapes (indices into ShapeSet::shapes).
struct Csg {
  CsgOp op = CsgOp::union_op;
  std::vector<int> children;
};

// A shape's geometry: one of the solids (geometry/primitives.h) or a CSG operation.
using ShapeGeom = SolidList::variant_with<Csg>;

// Object flags from the scene language; a ray kind skips the objects carrying its flag.
enum ShapeFlags : uint32_t {
  kNoShadow = 1u << 0,
  kNoImage = 1u << 1,
  kNoReflection = 1u << 2,
  kHollow = 1u << 3,
  kNoRadiosity = 1u << 4,  // invisible to radiosity sample rays
  kDoubleIlluminate = 1u << 5,  // lit from both sides (kept in the Material, not used by queries)
  // photons { ... } of an object (render/photons.cpp reads them; queries do not).
  kPhotonTarget = 1u << 6,
  kPhotonRefractOn = 1u << 7,
  kPhotonRefractOff = 1u << 8,
  kPhotonReflectOn = 1u << 9,
  kPhotonReflectOff = 1u << 10,
  kPhotonPassThrough = 1u << 11,
  kPhotonIgnore = 1u << 12,  // collect off
  kLightGroup = 1u << 13,       // a light_group (a union whose lights light only its objects)
  kGlobalLights = 1u << 14,     // a light_group with global_lights on
  kUvMapped = 1u << 15,  // its texture is evaluated at the surface's uv (geometry/uv.h), which
                         // needs the solid's own frame: a sphere keeps its transform unfolded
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
// A top-level shape as a compact sphere: a plain sphere (no inverse, clipped_by or bounded_by)
// whose world transform folds; `flags` are its ancestors' flags. Nothing otherwise.
std::optional<SphereObject> compact_sphere(const Shape& shape, const Transform& world, uint32_t flags);

}  // namespace solidray

// Scene geometry as described by the parser: primitives and CSG nodes in one flat vector,
// linked by index. `build_geometry` (scene_geometry.h) turns a ShapeSet into a query structure.
#pragma once

#include "geometry/math.h"

#include <cstdint>
#include <variant>
#include <vector>

namespace solidray {

constexpr int kNoShape = -1;
constexpr int kNoMaterial = -1;

// sphere { center, radius }
struct Sphere {
  Vec3 center{0.0};
  double radius = 1.0;
};

// box { corner1, corner2 }, corners sorted per axis.
struct Box {
  Vec3 lo{-1.0};
  Vec3 hi{1.0};
};

// plane { normal, distance }: the half-space n·p < distance, n normalised, distance not rescaled.
struct Plane {
  Vec3 normal{0.0, 1.0, 0.0};
  double distance = 0.0;
};

enum class CsgOp : uint8_t { union_op, merge_op, intersection_op, difference_op };

// union / merge / intersection / difference of child shapes (indices into ShapeSet::shapes).
struct Csg {
  CsgOp op = CsgOp::union_op;
  std::vector<int> children;
};

using ShapeGeom = std::variant<Sphere, Box, Plane, Csg>;

// Object flags from the scene language; a ray kind skips the objects carrying its flag.
enum ShapeFlags : uint32_t {
  kNoShadow = 1u << 0,
  kNoImage = 1u << 1,
  kNoReflection = 1u << 2,
  kHollow = 1u << 3,
};

// One node: its geometry, its object-to-world transform and what the renderer attaches to it.
struct Shape {
  ShapeGeom geom;
  Transform world_from_object;
  bool inverse = false;
  int material = kNoMaterial;  // opaque to geometry: an index the renderer understands
  uint32_t flags = 0;
  std::vector<int> clipped_by;  // shapes whose inside keeps this surface
  std::vector<int> bounded_by;  // shapes whose outside the ray may skip
};

// All nodes of a scene and the top-level objects among them.
struct ShapeSet {
  std::vector<Shape> shapes;
  std::vector<int> roots;
};

}  // namespace solidray

// A parsed object compiled on its own, outside the scene, for the queries that some features make
// of it while rendering: the object pattern's inside test, a light's projected_through ray test.
#pragma once

#include "geometry/csg.h"
#include "geometry/math.h"

#include <memory>
#include <optional>

namespace solidray {

struct ObjectNode;  // lang/values.h

// The object's CSG program and root node; read-only once built, shared by all threads.
struct CompiledObject {
  CsgProgram program;
  int node = kNoNode;  // kNoNode: an empty object (inside nowhere, never hit)
};

// Compiles a parsed object (its shapes, transforms, CSG, inverse and clipped_by) as the scene would.
std::shared_ptr<const CompiledObject> compile_object(const ObjectNode& object);
// POV-Ray's Inside_Object for the compiled object at a world point.
bool compiled_inside(const CompiledObject& object, const Vec3& point);
// Distance along a ray (unit direction) to the object's nearest surface beyond t_min, or none.
std::optional<double> compiled_hit(const CompiledObject& object, const Ray& ray, double t_min, CsgScratch& scratch);

}  // namespace solidray

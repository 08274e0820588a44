// Objects compiled on their own for the object pattern and projected_through (lang/compiled_object.h).
#include "lang/compiled_object.h"

#include "geometry/scene_geometry.h"
#include "lang/solids.h"

namespace solidray {

std::shared_ptr<const CompiledObject> compile_object(const ObjectNode& object) {
  auto compiled = std::make_shared<CompiledObject>();
  const auto [set, root] = shapes_of_object(object);
  if (root != kNoShape) compiled->node = compile_shape(set, root, CompileParent{}, false, compiled->program);
  return compiled;
}

bool compiled_inside(const CompiledObject& object, const Vec3& point) {
  return object.node != kNoNode && inside(object.program, object.node, point);
}

std::optional<double> compiled_hit(const CompiledObject& object, const Ray& ray, double t_min, CsgScratch& scratch) {
  if (object.node == kNoNode) return std::nullopt;
  const std::optional<CsgEvent> hit =
      nearest_surface(object.program, object.node, make_csg_ray(ray), t_min, kInfinity, 0, scratch);
  if (!hit || hit->leaf_node == kNoNode) return std::nullopt;
  return hit->t;
}

}  // namespace solidray

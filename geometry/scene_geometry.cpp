#include "geometry/scene_geometry.h"

#include "geometry/primitives.h"

namespace solidray {
namespace {

// Object-space bounds of a primitive or CSG node.
Aabb object_bounds(const ShapeSet& set, const Shape& shape) {
  return std::visit(
      [&](const auto& g) -> Aabb {
        using T = std::decay_t<decltype(g)>;
        if constexpr (std::is_same_v<T, Csg>) {
          Aabb b;
          for (int child : g.children) b = merge(b, shape_bounds(set, child));
          return b;
        } else {
          return bounds(g);
        }
      },
      shape.geom);
}

// Nearest crossing of one shape in (t_min, best->t); updates best and returns true when found.
bool nearest(const ShapeSet& set, int index, const Ray& ray, double t_min, Hit& best, uint32_t skip) {
  const Shape& shape = set.shapes[index];
  if (shape.flags & skip) return false;
  if (const Csg* csg = std::get_if<Csg>(&shape.geom)) {
    // Only unions so far: every child surface is kept.
    bool found = false;
    for (int child : csg->children) found |= nearest(set, child, ray, t_min, best, skip);
    return found;
  }
  const Ray local{apply_point(shape.world_from_object.inv, ray.origin),
                  apply_vector(shape.world_from_object.inv, ray.dir)};
  const std::optional<Span> span =
      std::visit([&](const auto& g) -> std::optional<Span> {
        if constexpr (std::is_same_v<std::decay_t<decltype(g)>, Csg>) return std::nullopt;
        else return intersect_span(local, g);
      }, shape.geom);
  if (!span) return false;
  for (const Crossing& c : {span->enter, span->exit}) {
    if (c.t > t_min && c.t < best.t && std::isfinite(c.t)) {
      best.t = c.t;
      best.shape = index;
      best.normal = glm::normalize(apply_normal(shape.world_from_object, c.normal));
      if (shape.inverse) best.normal = -best.normal;
      return true;
    }
  }
  return false;
}

}  // namespace

Aabb shape_bounds(const ShapeSet& set, int index) {
  const Shape& shape = set.shapes[index];
  return transform_bounds(shape.world_from_object, object_bounds(set, shape));
}

SceneGeometry build_geometry(ShapeSet set) {
  SceneGeometry geo;
  geo.world_bounds.reserve(set.shapes.size());
  for (int i = 0; i < int(set.shapes.size()); i++) geo.world_bounds.push_back(shape_bounds(set, i));
  geo.set = std::move(set);
  return geo;
}

std::optional<Hit> intersect(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                             uint32_t skip_flags) {
  Hit best;
  best.t = t_max;
  bool found = false;
  for (int root : geo.set.roots) found |= nearest(geo.set, root, ray, t_min, best, skip_flags);
  if (!found) return std::nullopt;
  best.point = ray_at(ray, best.t);
  return best;
}

bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags) {
  return intersect(geo, ray, t_min, t_max, skip_flags).has_value();
}

}  // namespace solidray

#include "geometry/shapes.h"

namespace solidray {

const Transform& transform_of(const ShapeSet& set, const Shape& shape) {
  static const Transform identity{};
  return shape.transform == kIdentityTransform ? identity : set.transforms[shape.transform];
}

void set_transform(ShapeSet& set, int index, const Transform& t) {
  Shape& shape = set.shapes[index];
  if (shape.transform != kIdentityTransform) {
    set.transforms[shape.transform] = t;  // a shape owns its entry
  } else if (!is_identity(t)) {
    set.transforms.push_back(t);
    shape.transform = int(set.transforms.size()) - 1;
  }
}

std::optional<SphereObject> compact_sphere(const Shape& shape, const Transform& world, uint32_t flags) {
  const Sphere* sphere = std::get_if<Sphere>(&shape.geom);
  if (!sphere || shape.inverse || (shape.flags & kUvMapped) || !shape.clipped_by.empty() || !shape.bounded_by.empty()) return std::nullopt;
  const auto folded = folded_sphere(*sphere, world);
  if (!folded) return std::nullopt;
  return SphereObject{*folded, shape.material, flags | shape.flags};
}

}  // namespace solidray

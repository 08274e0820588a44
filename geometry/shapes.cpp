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

}  // namespace solidray

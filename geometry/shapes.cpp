#include "geometry/shapes.h"

namespace solidray {

const Transform& transform_of(const ShapeSet& set, const Shape& shape) {
  static const Transform identity{};
  return shape.transform == kIdentityTransform ? identity : set.transforms[shape.transform];
}

int polynomial_term_index(int order, int xi, int yj, int zk) {
  int n = 0;
  for (int i = order; i >= 0; i--)
    for (int j = order - i; j >= 0; j--)
      for (int k = order - i - j; k >= 0; k--, n++)
        if (i == xi && j == yj && k == zk) return n;
  return -1;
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

#include "geometry/math.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace solidray {

Transform make_transform(const Mat4& m) { return {m, glm::inverse(m)}; }

Transform translation(const Vec3& v) {
  return {glm::translate(Mat4(1.0), v), glm::translate(Mat4(1.0), -v)};
}

Transform scaling(const Vec3& v) { return {glm::scale(Mat4(1.0), v), glm::scale(Mat4(1.0), 1.0 / v)}; }

Transform rotation(const Vec3& degrees) {
  // POV-Ray's rotation matrices about each axis are the ordinary right-handed ones in column form;
  // in its left-handed frame that reads as the left-hand rule. X first, then Y, then Z.
  Mat4 m(1.0);
  const Vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; i++) {
    if (degrees[i] != 0.0) m = glm::rotate(Mat4(1.0), glm::radians(degrees[i]), axes[i]) * m;
  }
  // A rotation's inverse is its transpose; this keeps the pair exact to rounding.
  return {m, glm::transpose(m)};
}

Transform pov_matrix(const double v[12]) {
  // POV's rows become glm's columns: row i of POV = column i of the column-vector matrix.
  Mat4 m(1.0);
  for (int col = 0; col < 4; col++)
    for (int row = 0; row < 3; row++) m[col][row] = v[col * 3 + row];
  return make_transform(m);
}

Transform then(const Transform& first, const Transform& second) {
  return {second.m * first.m, first.inv * second.inv};
}

bool is_identity(const Transform& t) { return t.m == Mat4(1.0); }

Aabb transform_bounds(const Transform& t, const Aabb& b) {
  if (is_empty(b)) return b;
  if (is_unbounded(b)) {
    // A box infinite along some axis keeps its finite sides only under a transform that maps
    // axes to axes (translation and per-axis scale); anything else may turn an infinite extent
    // into any direction, so the box becomes the whole space.
    const Mat4& m = t.m;
    for (int col = 0; col < 3; col++)
      for (int row = 0; row < 3; row++)
        if (col != row && m[col][row] != 0.0) return {Vec3(-kInfinity), Vec3(kInfinity)};
    Aabb out;
    for (int i = 0; i < 3; i++) {
      const double s = m[i][i], shift = m[3][i];
      if (s == 0.0) return {Vec3(-kInfinity), Vec3(kInfinity)};
      const double a = s * b.lo[i] + shift, c = s * b.hi[i] + shift;
      out.lo[i] = std::min(a, c);
      out.hi[i] = std::max(a, c);
    }
    return out;
  }
  Aabb out;
  for (int i = 0; i < 8; i++) {
    Vec3 corner{(i & 1) ? b.hi.x : b.lo.x, (i & 2) ? b.hi.y : b.lo.y, (i & 4) ? b.hi.z : b.lo.z};
    out = merge(out, apply_point(t.m, corner));
  }
  return out;
}

double similarity_scale(const Transform& t) {
  constexpr double kFoldTolerance = 1e-12;
  const Vec3 c0(t.m[0]), c1(t.m[1]), c2(t.m[2]);
  const double l0 = glm::dot(c0, c0), l1 = glm::dot(c1, c1), l2 = glm::dot(c2, c2);
  const double tol = kFoldTolerance * l0;
  if (std::abs(l0 - l1) > tol || std::abs(l0 - l2) > tol) return 0.0;
  if (std::abs(glm::dot(c0, c1)) > tol || std::abs(glm::dot(c0, c2)) > tol || std::abs(glm::dot(c1, c2)) > tol)
    return 0.0;
  return std::sqrt(l0);
}

}  // namespace solidray

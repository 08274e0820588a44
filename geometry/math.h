// Basic value types shared by every module: vectors, rays, boxes and affine transforms.
#pragma once

#include <glm/glm.hpp>

#include <limits>

namespace solidray {

using Vec2 = glm::dvec2;
using Vec3 = glm::dvec3;
using Vec4 = glm::dvec4;
using Mat4 = glm::dmat4;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

// A ray origin + t * dir; dir is normalised for camera and secondary rays so t is a distance.
struct Ray {
  Vec3 origin{0.0};
  Vec3 dir{0.0, 0.0, 1.0};
};

// Point on the ray at parameter t.
inline Vec3 ray_at(const Ray& ray, double t) { return ray.origin + t * ray.dir; }

// Axis-aligned box; the default value is the empty box (union with it changes nothing).
struct Aabb {
  Vec3 lo{kInfinity};
  Vec3 hi{-kInfinity};
};

// True when the box contains no point.
inline bool is_empty(const Aabb& b) { return b.lo.x > b.hi.x || b.lo.y > b.hi.y || b.lo.z > b.hi.z; }
// Smallest box holding both boxes.
inline Aabb merge(const Aabb& a, const Aabb& b) { return {glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)}; }
// Smallest box holding the box and the point.
inline Aabb merge(const Aabb& a, const Vec3& p) { return {glm::min(a.lo, p), glm::max(a.hi, p)}; }
// The common part of two boxes (possibly empty).
inline Aabb intersect_bounds(const Aabb& a, const Aabb& b) { return {glm::max(a.lo, b.lo), glm::min(a.hi, b.hi)}; }
// True when any coordinate is infinite (planes and other unbounded solids).
inline bool is_unbounded(const Aabb& b) {
  return !is_empty(b) && (glm::any(glm::isinf(b.lo)) || glm::any(glm::isinf(b.hi)));
}

// An affine map with its inverse; `m` maps object space to world space (column vectors).
struct Transform {
  Mat4 m{1.0};
  Mat4 inv{1.0};
};

// Transform built from a matrix (its inverse is computed).
Transform make_transform(const Mat4& m);
// Translation by v.
Transform translation(const Vec3& v);
// Scale by v per axis.
Transform scaling(const Vec3& v);
// POV-Ray rotation: degrees about x, then y, then z.
Transform rotation(const Vec3& degrees);
// POV-Ray `matrix <12 values>` (row-vector layout: x' = m00 x + m10 y + m20 z + m30).
Transform pov_matrix(const double values[12]);
// The transform that applies `first`, then `second`.
Transform then(const Transform& first, const Transform& second);
// True when the transform is exactly the identity.
bool is_identity(const Transform& t);
// The scale s when the upper 3x3 is s·R (a rotation times a uniform scale, within a relative
// 1e-12), else 0: such a transform can be folded into a sphere's or cone's parameters.
double similarity_scale(const Transform& t);

// Point, direction and normal mapping (normals use the inverse transpose).
inline Vec3 apply_point(const Mat4& m, const Vec3& p) { return Vec3(m * Vec4(p, 1.0)); }
inline Vec3 apply_vector(const Mat4& m, const Vec3& v) { return Vec3(m * Vec4(v, 0.0)); }
inline Vec3 apply_normal(const Transform& t, const Vec3& n) {
  return Vec3(glm::transpose(t.inv) * Vec4(n, 0.0));
}
// The unit vector along n, or +y for the zero vector.
inline Vec3 unit_or_up(const Vec3& n) {
  const double len = glm::length(n);
  return len > 0.0 ? n / len : Vec3(0.0, 1.0, 0.0);
}
// World box of an object-space box under the transform.
Aabb transform_bounds(const Transform& t, const Aabb& b);

}  // namespace solidray

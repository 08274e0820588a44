// Analytic primitives as ray spans: where along the whole ray line a solid is entered and left.
#pragma once

#include "geometry/shapes.h"

#include <optional>

namespace solidray {

// One surface crossing: ray parameter and the outward normal there (object space, unnormalised).
struct Crossing {
  double t = 0.0;
  Vec3 normal{0.0};
};

// The interval of the ray line inside a convex solid; enter.t may be -inf and exit.t +inf.
struct Span {
  Crossing enter;
  Crossing exit;
};

// Span of a sphere, computed from the point of the line closest to the centre for stability.
std::optional<Span> intersect_span(const Ray& ray, const Sphere& sphere);
// Span of a box by the slab method.
std::optional<Span> intersect_span(const Ray& ray, const Box& box);
// Span of a plane's half-space n·p < d; a ray parallel to the plane is inside everywhere or nowhere.
std::optional<Span> intersect_span(const Ray& ray, const Plane& plane);

// Object-space bounds of each primitive.
Aabb bounds(const Sphere& sphere);
Aabb bounds(const Box& box);
Aabb bounds(const Plane& plane);

// POV-Ray's inside tests (sphere surface counts as outside, box and plane surfaces as inside).
bool inside(const Vec3& p, const Sphere& sphere);
bool inside(const Vec3& p, const Box& box);
bool inside(const Vec3& p, const Plane& plane);

}  // namespace solidray

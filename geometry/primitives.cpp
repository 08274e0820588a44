#include "geometry/primitives.h"

#include <cmath>

namespace solidray {

std::optional<Span> intersect_span(const Ray& ray, const Sphere& s) {
  // Solve |o + t d - c|² = r² from the closest point on the line: t_c = (c-o)·d / d·d. The
  // discriminant is r² - |q - c|² with q that closest point, which loses no precision when the
  // sphere is small and far away (the textbook b² - 4ac form cancels catastrophically there).
  const double a = glm::dot(ray.dir, ray.dir);
  const Vec3 oc = s.center - ray.origin;
  const double tc = glm::dot(oc, ray.dir) / a;
  const Vec3 q = ray.origin + tc * ray.dir - s.center;
  const double h2 = s.radius * s.radius - glm::dot(q, q);
  if (h2 < 0.0) return std::nullopt;
  const double h = std::sqrt(h2 / a);
  Span span;
  span.enter.t = tc - h;
  span.exit.t = tc + h;
  span.enter.normal = ray_at(ray, span.enter.t) - s.center;
  span.exit.normal = ray_at(ray, span.exit.t) - s.center;
  return span;
}

std::optional<Span> intersect_span(const Ray& ray, const Box& b) {
  Span span;
  span.enter.t = -kInfinity;
  span.exit.t = kInfinity;
  int enter_axis = -1, exit_axis = -1;
  double enter_sign = 0.0, exit_sign = 0.0;
  for (int axis = 0; axis < 3; axis++) {
    const double o = ray.origin[axis], d = ray.dir[axis];
    if (d == 0.0) {
      // Parallel to this slab: inside it everywhere or nowhere (the surface counts as inside).
      if (o < b.lo[axis] || o > b.hi[axis]) return std::nullopt;
      continue;
    }
    double t0 = (b.lo[axis] - o) / d, t1 = (b.hi[axis] - o) / d;
    double s0 = -1.0, s1 = 1.0;  // outward normal sign at t0 (lo face) and t1 (hi face)
    if (t0 > t1) {
      std::swap(t0, t1);
      std::swap(s0, s1);
    }
    if (t0 > span.enter.t) {
      span.enter.t = t0;
      enter_axis = axis;
      enter_sign = s0;
    }
    if (t1 < span.exit.t) {
      span.exit.t = t1;
      exit_axis = axis;
      exit_sign = s1;
    }
    if (span.enter.t > span.exit.t) return std::nullopt;
  }
  if (enter_axis >= 0) span.enter.normal[enter_axis] = enter_sign;
  if (exit_axis >= 0) span.exit.normal[exit_axis] = exit_sign;
  return span;
}

std::optional<Span> intersect_span(const Ray& ray, const Plane& p) {
  const double dn = glm::dot(p.normal, ray.dir);
  const double side = glm::dot(p.normal, ray.origin) - p.distance;
  Span span;
  if (dn == 0.0) {
    if (side >= 0.0) return std::nullopt;
    span.enter.t = -kInfinity;
    span.exit.t = kInfinity;
    return span;
  }
  const double t = -side / dn;
  if (dn > 0.0) {  // heading out of the half-space: inside before t
    span.enter.t = -kInfinity;
    span.exit = {t, p.normal};
  } else {
    span.enter = {t, p.normal};
    span.exit.t = kInfinity;
  }
  return span;
}

Aabb bounds(const Sphere& s) { return {s.center - Vec3(s.radius), s.center + Vec3(s.radius)}; }
Aabb bounds(const Box& b) { return {b.lo, b.hi}; }
Aabb bounds(const Plane&) { return {Vec3(-kInfinity), Vec3(kInfinity)}; }

bool inside(const Vec3& p, const Sphere& s) {
  const Vec3 d = p - s.center;
  return glm::dot(d, d) < s.radius * s.radius;
}
bool inside(const Vec3& p, const Box& b) { return glm::all(glm::greaterThanEqual(p, b.lo)) && glm::all(glm::lessThanEqual(p, b.hi)); }
// POV-Ray's EPSILON (1e-10) tolerance for the plane's inside test.
bool inside(const Vec3& p, const Plane& pl) { return glm::dot(pl.normal, p) - pl.distance < 1e-10; }

}  // namespace solidray

#include "geometry/primitives.h"

#include "geometry/polynomial.h"
#include "geometry/predicates.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// POV-Ray's EPSILON: the tolerance of its plane inside test and of near-zero denominators.
constexpr double kPovEpsilon = 1e-10;
// Padding of the torus root search interval beyond its bounding sphere, relative to its radius,
// so that the quartic is surely positive at both ends of the interval.
constexpr double kTorusSearchPad = 1e-6;
// Relative tolerance when deciding whether a transform is axis-aligned, so that it can be folded
// into a box's corners.
constexpr double kFoldTolerance = 1e-12;

// True when the upper 3x3 is diagonal (scales along the axes only).
bool axis_aligned(const Transform& t) {
  const double scale = std::abs(t.m[0][0]) + std::abs(t.m[1][1]) + std::abs(t.m[2][2]);
  for (int c = 0; c < 3; c++)
    for (int r = 0; r < 3; r++)
      if (c != r && std::abs(t.m[c][r]) > kFoldTolerance * scale) return false;
  return true;
}

// A solid kept as it is: the leaf applies the transform to every ray.
template <class P>
Prepared<P> kept(const P& geom) {
  return {geom, false};
}
// A solid with the transform folded into its parameters.
template <class P>
Prepared<P> folded(const P& geom) {
  return {geom, true};
}

Aabb everything() { return {Vec3(-kInfinity), Vec3(kInfinity)}; }

// Crossings of a convex span (infinite ends become the starting state or are dropped).
LineCrossings from_span(const std::optional<Span>& span) {
  LineCrossings lc;
  if (!span) return lc;
  if (std::isinf(span->enter.t)) lc.starts_inside = true;
  else lc.c[lc.count++] = span->enter;
  if (!std::isinf(span->exit.t)) lc.c[lc.count++] = span->exit;
  return lc;
}

// Quadratic part of a quadric along a line: f(o + t d) = a t² + b t + c.
double quadric_value(const Quadric& q, const Vec3& p) {
  return q.squares.x * p.x * p.x + q.squares.y * p.y * p.y + q.squares.z * p.z * p.z + q.mixed.x * p.x * p.y +
         q.mixed.y * p.x * p.z + q.mixed.z * p.y * p.z + glm::dot(q.linear, p) + q.constant;
}
Vec3 quadric_gradient(const Quadric& q, const Vec3& p) {
  return {2 * q.squares.x * p.x + q.mixed.x * p.y + q.mixed.y * p.z + q.linear.x,
          2 * q.squares.y * p.y + q.mixed.x * p.x + q.mixed.z * p.z + q.linear.y,
          2 * q.squares.z * p.z + q.mixed.y * p.x + q.mixed.z * p.y + q.linear.z};
}

Vec3 torus_normal(const Torus& tor, const Vec3& p) {
  const double rho = std::sqrt(p.x * p.x + p.z * p.z);
  if (rho == 0.0) return p;
  return p - tor.major * Vec3(p.x / rho, 0.0, p.z / rho);
}

// Side normal of a cone (axis unit a, radius r(h) = r0 + k h) at a point p.
Vec3 cone_side_normal(const Cone& c, const Vec3& a, double k, const Vec3& p) {
  const Vec3 w = p - c.base;
  const double h = glm::dot(w, a);
  return (w - h * a) - (c.base_radius + k * h) * k * a;
}

}  // namespace

namespace {

// Where the line meets the sphere, tc ± h (false: it misses). Solves |o + t d - c|² = r² from the
// closest point on the line: t_c = (c-o)·d / d·d. The discriminant is r² - |q - c|² with q that
// closest point, which loses no precision when the sphere is small and far away (the textbook
// b² - 4ac form cancels catastrophically there).
inline bool sphere_line_roots(const Ray& ray, const Sphere& s, double& tc, double& h) {
  const double a = glm::dot(ray.dir, ray.dir);
  const Vec3 oc = s.center - ray.origin;
  tc = glm::dot(oc, ray.dir) / a;
  const Vec3 q = ray.origin + tc * ray.dir - s.center;
  const double h2 = s.radius * s.radius - glm::dot(q, q);
  if (h2 < 0.0) return false;
  h = std::sqrt(h2 / a);
  return true;
}

}  // namespace

std::optional<Span> intersect_span(const Ray& ray, const Sphere& s) {
  double tc, h;
  if (!sphere_line_roots(ray, s, tc, h)) return std::nullopt;
  Span span;
  span.enter.t = tc - h;
  span.exit.t = tc + h;
  span.enter.normal = ray_at(ray, span.enter.t) - s.center;
  span.exit.normal = ray_at(ray, span.exit.t) - s.center;
  return span;
}

namespace {

// The ray's parameter interval in a box by slabs, with the axis and outward sign of the faces it
// enters and leaves by (axis -1: an infinite end); false when the line misses the box.
struct BoxInterval {
  double enter = -kInfinity, exit = kInfinity;
  int enter_axis = -1, exit_axis = -1;
  double enter_sign = 0.0, exit_sign = 0.0;
};

bool box_interval(const Ray& ray, const Box& b, BoxInterval& r) {
  for (int axis = 0; axis < 3; axis++) {
    const double o = ray.origin[axis], d = ray.dir[axis];
    if (d == 0.0) {
      // Parallel to this slab: inside it everywhere or nowhere (the surface counts as inside).
      if (o < b.lo[axis] || o > b.hi[axis]) return false;
      continue;
    }
    double t0 = (b.lo[axis] - o) / d, t1 = (b.hi[axis] - o) / d;
    double s0 = -1.0, s1 = 1.0;  // outward normal sign at t0 (lo face) and t1 (hi face)
    if (t0 > t1) {
      std::swap(t0, t1);
      std::swap(s0, s1);
    }
    if (t0 > r.enter) {
      r.enter = t0;
      r.enter_axis = axis;
      r.enter_sign = s0;
    }
    if (t1 < r.exit) {
      r.exit = t1;
      r.exit_axis = axis;
      r.exit_sign = s1;
    }
    if (r.enter > r.exit) return false;
  }
  return true;
}

// The crossing at a box face (axis -1: none, the normal stays zero).
Crossing box_face(double t, int axis, double sign) {
  Crossing c;
  c.t = t;
  if (axis >= 0) c.normal[axis] = sign;
  return c;
}

}  // namespace

std::optional<Span> intersect_span(const Ray& ray, const Box& b) {
  BoxInterval r;
  if (!box_interval(ray, b, r)) return std::nullopt;
  return Span{box_face(r.enter, r.enter_axis, r.enter_sign), box_face(r.exit, r.exit_axis, r.exit_sign)};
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
    span.exit = Crossing{t, p.normal};
  } else {
    span.enter = Crossing{t, p.normal};
    span.exit.t = kInfinity;
  }
  return span;
}

std::optional<Span> intersect_span(const Ray& ray, const Cone& c) {
  const Vec3 axis = c.cap - c.base;
  const double len = glm::length(axis);
  if (!(len > 0.0)) return std::nullopt;
  const Vec3 a = axis / len;
  const double k = (c.cap_radius - c.base_radius) / len;
  const Vec3 w0 = ray.origin - c.base;
  const double h0 = glm::dot(w0, a), hd = glm::dot(ray.dir, a);

  // The slab between the end planes, 0 <= h <= len.
  double ts0 = -kInfinity, ts1 = kInfinity;
  Vec3 n0{0.0}, n1{0.0};
  if (hd == 0.0) {
    if (h0 < 0.0 || h0 > len) return std::nullopt;
  } else {
    ts0 = -h0 / hd;
    ts1 = (len - h0) / hd;
    n0 = -a;
    n1 = a;
    if (ts0 > ts1) {
      std::swap(ts0, ts1);
      std::swap(n0, n1);
    }
  }
  // The side: f(t) = |w_perp|² - r(h)² <= 0 inside. Within the slab r(h) >= 0, so f <= 0 there is
  // one nappe of the cone, which is convex: its intersection with the slab is a single interval.
  const Vec3 wp0 = w0 - h0 * a, dp = ray.dir - hd * a;
  const double r0 = c.base_radius + k * h0, rd = k * hd;
  const double qa = glm::dot(dp, dp) - rd * rd;
  const double qb = 2.0 * (glm::dot(wp0, dp) - r0 * rd);
  const double qc = glm::dot(wp0, wp0) - r0 * r0;
  double roots[2];
  const int nr = solve_quadratic(qa, qb, qc, roots);
  // Breakpoints of the slab interval and the side roots inside it; each piece between two of
  // them is wholly in or out, decided at an interior sample point.
  double bp[4];
  int kind[4];  // 0: slab start, 1: slab end, 2: side root
  int n = 0;
  bp[n] = ts0, kind[n++] = 0;
  for (int i = 0; i < nr; i++)
    if (roots[i] > ts0 && roots[i] < ts1) bp[n] = roots[i], kind[n++] = 2;
  bp[n] = ts1, kind[n++] = 1;
  int first = -1, last = -1;
  for (int i = 0; i + 1 < n; i++) {
    double m;
    if (std::isinf(bp[i]) && std::isinf(bp[i + 1])) m = 0.0;
    else if (std::isinf(bp[i])) m = bp[i + 1] - 1.0;
    else if (std::isinf(bp[i + 1])) m = bp[i] + 1.0;
    else m = 0.5 * (bp[i] + bp[i + 1]);
    if (qc + m * (qb + m * qa) <= 0.0) {
      if (first < 0) first = i;
      last = i + 1;
    }
  }
  if (first < 0) return std::nullopt;
  Span span;
  span.enter.t = bp[first];
  span.exit.t = bp[last];
  auto normal_at = [&](int i, const Vec3& cap_normal) {
    return kind[i] == 2 ? cone_side_normal(c, a, k, ray_at(ray, bp[i])) : cap_normal;
  };
  if (!std::isinf(span.enter.t)) span.enter.normal = normal_at(first, n0);
  if (!std::isinf(span.exit.t)) span.exit.normal = normal_at(last, n1);
  // Open cones keep the inside of the whole solid (POV-Ray) but show no end caps.
  span.enter.visible = !(c.open && kind[first] != 2);
  span.exit.visible = !(c.open && kind[last] != 2);
  return span;
}

Cone as_cone(const Cylinder& cy) { return Cone{cy.base, cy.radius, cy.cap, cy.radius, cy.open}; }

LineCrossings line_crossings(const Ray& ray, const Sphere& s) { return from_span(intersect_span(ray, s)); }
LineCrossings line_crossings(const Ray& ray, const Box& b) { return from_span(intersect_span(ray, b)); }
LineCrossings line_crossings(const Ray& ray, const Plane& p) { return from_span(intersect_span(ray, p)); }
LineCrossings line_crossings(const Ray& ray, const Cone& c) { return from_span(intersect_span(ray, c)); }
LineCrossings line_crossings(const Ray& ray, const Cylinder& c) { return line_crossings(ray, as_cone(c)); }

std::optional<Crossing> first_of_span(const std::optional<Span>& span, double t_lo, double t_hi) {
  if (!span) return std::nullopt;
  // Infinite ends are no crossings, and (t_lo, t_hi) never holds them.
  if (span->enter.visible && span->enter.t > t_lo && span->enter.t < t_hi) return span->enter;
  if (span->exit.visible && span->exit.t > t_lo && span->exit.t < t_hi) return span->exit;
  return std::nullopt;
}
std::optional<Crossing> first_crossing(const Ray& ray, const Sphere& s, double t_lo, double t_hi, bool) {
  // first_of_span(intersect_span(ray, s), ...) without building the span: the same arithmetic, and
  // the normal only of the crossing returned (the exit is the answer only when the entry is not past t_lo).
  double tc, h;
  if (!sphere_line_roots(ray, s, tc, h)) return std::nullopt;
  const double enter = tc - h;
  const double t = enter > t_lo ? enter : tc + h;
  if (!(t > t_lo && t < t_hi)) return std::nullopt;
  return Crossing{t, ray_at(ray, t) - s.center};
}
std::optional<Crossing> first_crossing(const Ray& ray, const Box& b, double t_lo, double t_hi, bool) {
  // first_of_span(intersect_span(ray, b), ...) without building the span.
  BoxInterval r;
  if (!box_interval(ray, b, r)) return std::nullopt;
  if (r.enter > t_lo && r.enter < t_hi) return box_face(r.enter, r.enter_axis, r.enter_sign);
  if (r.exit > t_lo && r.exit < t_hi) return box_face(r.exit, r.exit_axis, r.exit_sign);
  return std::nullopt;
}
std::optional<Crossing> first_crossing(const Ray& ray, const Plane& p, double t_lo, double t_hi, bool) {
  // first_of_span(intersect_span(ray, p), ...) without building the span: its one finite crossing.
  const double dn = glm::dot(p.normal, ray.dir);
  if (dn == 0.0) return std::nullopt;
  const double side = glm::dot(p.normal, ray.origin) - p.distance;
  const double t = -side / dn;
  if (!(t > t_lo && t < t_hi)) return std::nullopt;
  return Crossing{t, p.normal};
}
std::optional<Crossing> first_crossing(const Ray& ray, const Cone& c, double t_lo, double t_hi, bool) {
  return first_of_span(intersect_span(ray, c), t_lo, t_hi);
}
std::optional<Crossing> first_crossing(const Ray& ray, const Cylinder& c, double t_lo, double t_hi, bool) {
  return first_of_span(intersect_span(ray, as_cone(c)), t_lo, t_hi);
}

LineCrossings line_crossings(const Ray& ray, const Disc& d) {
  LineCrossings lc;
  const Vec3 n = glm::normalize(d.normal);
  const double dn = glm::dot(n, ray.dir);
  const double side = glm::dot(n, ray.origin - d.center);
  if (dn == 0.0) {
    lc.starts_inside = side < 0.0;
    return lc;
  }
  // The disc's inside is the half-space behind its plane (POV-Ray), so the plane crossing always
  // toggles; only the annulus between hole and rim is a visible surface.
  lc.starts_inside = dn > 0.0;
  Crossing& c = lc.c[lc.count++];
  c.t = -side / dn;
  c.normal = n;
  const Vec3 r = ray_at(ray, c.t) - d.center;
  const double r2 = glm::dot(r, r) - glm::dot(r, n) * glm::dot(r, n);
  c.visible = r2 <= d.radius * d.radius && r2 >= d.hole_radius * d.hole_radius;
  return lc;
}

LineCrossings line_crossings(const Ray& ray, const Torus& tor) {
  LineCrossings lc;
  // The unit-speed line from its point closest to the centre also makes the cubic term vanish.
  const auto line = centred_line(ray);
  if (!line) return lc;
  const auto [speed, s0, o, d] = *line;
  const double R = std::abs(tor.major), r = std::abs(tor.minor);
  const double reach = (R + r) * (1.0 + kTorusSearchPad) + kPovEpsilon;
  const double c0 = glm::dot(o, o);
  if (c0 >= reach * reach) return lc;
  const double h = std::sqrt(reach * reach - c0);
  // (|p|² + R² - r²)² - 4R²(x² + z²) with p = o + s d and o·d = 0.
  const double kk = c0 + R * R - r * r;
  Poly p;
  p.degree = 4;
  p.c[4] = 1.0;
  p.c[3] = 0.0;
  p.c[2] = 2.0 * kk - 4.0 * R * R * (d.x * d.x + d.z * d.z);
  p.c[1] = -8.0 * R * R * (o.x * d.x + o.z * d.z);
  p.c[0] = kk * kk - 4.0 * R * R * (o.x * o.x + o.z * o.z);
  double roots[4];
  const int n = sign_changes(p, -h, h, roots).count;
  for (int i = 0; i < n && lc.count < kMaxCrossings; i++) {
    Crossing& c = lc.c[lc.count++];
    c.t = (s0 + roots[i]) / speed;
    c.normal = torus_normal(tor, ray_at(ray, c.t));
  }
  // The quartic is positive at both ends, so sign changes come in pairs; an odd count can only
  // come from a root landing exactly on an end, and the last one is then dropped.
  if (lc.count % 2 == 1) lc.count--;
  return lc;
}

LineCrossings line_crossings(const Ray& ray, const Quadric& q) {
  LineCrossings lc;
  const Vec3 o = ray.origin, d = ray.dir;
  const double a = q.squares.x * d.x * d.x + q.squares.y * d.y * d.y + q.squares.z * d.z * d.z +
                   q.mixed.x * d.x * d.y + q.mixed.y * d.x * d.z + q.mixed.z * d.y * d.z;
  const double b = 2.0 * (q.squares.x * o.x * d.x + q.squares.y * o.y * d.y + q.squares.z * o.z * d.z) +
                   q.mixed.x * (o.x * d.y + o.y * d.x) + q.mixed.y * (o.x * d.z + o.z * d.x) +
                   q.mixed.z * (o.y * d.z + o.z * d.y) + glm::dot(q.linear, d);
  const double c = quadric_value(q, o);
  // The sign of f at t = -inf: the leading non-zero coefficient decides.
  if (a != 0.0) lc.starts_inside = a < 0.0;
  else if (b != 0.0) lc.starts_inside = b > 0.0;
  else lc.starts_inside = c < 0.0;
  double roots[2];
  const int n = solve_quadratic(a, b, c, roots);
  if (n == 2 && roots[0] == roots[1]) return lc;  // tangent: no change of inside
  for (int i = 0; i < n; i++) {
    Crossing& x = lc.c[lc.count++];
    x.t = roots[i];
    x.normal = quadric_gradient(q, ray_at(ray, roots[i]));
  }
  return lc;
}

std::optional<Crossing> triangle_crossing(const Ray& ray, const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                          double t0, double t1) {
  // Shear the triangle into the ray's frame (z along the ray), then edge functions decide
  // containment; an edge function is computed from the edge's two vertices alone, so two
  // triangles sharing an edge get exactly opposite values there and no ray slips between them.
  const Vec3 ad = glm::abs(ray.dir);
  int kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
  int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
  if (ray.dir[kz] == 0.0) return std::nullopt;
  if (ray.dir[kz] < 0.0) std::swap(kx, ky);
  const double sx = ray.dir[kx] / ray.dir[kz], sy = ray.dir[ky] / ray.dir[kz], sz = 1.0 / ray.dir[kz];
  const Vec3 A = p0 - ray.origin, B = p1 - ray.origin, C = p2 - ray.origin;
  const double ax = A[kx] - sx * A[kz], ay = A[ky] - sy * A[kz];
  const double bx = B[kx] - sx * B[kz], by = B[ky] - sy * B[kz];
  const double cx = C[kx] - sx * C[kz], cy = C[ky] - sy * C[kz];
  double u = cx * by - cy * bx;  // weight of p0 (edge p1→p2)
  double v = ax * cy - ay * cx;  // weight of p1 (edge p2→p0)
  double w = bx * ay - by * ax;  // weight of p2 (edge p0→p1)
  if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return std::nullopt;
  const double det = u + v + w;
  if (det == 0.0) return std::nullopt;
  // A ray exactly through an edge: the edge belongs to the triangle on its "top-left" side, so
  // neighbours never both take it (or both drop it) and crossing parity stays right.
  const double s = det > 0.0 ? 1.0 : -1.0;
  auto owns = [s](double ex, double ey) {
    ex *= s, ey *= s;
    return ey > 0.0 || (ey == 0.0 && ex > 0.0);
  };
  if (u == 0.0 && !owns(cx - bx, cy - by)) return std::nullopt;
  if (v == 0.0 && !owns(ax - cx, ay - cy)) return std::nullopt;
  if (w == 0.0 && !owns(bx - ax, by - ay)) return std::nullopt;
  const double t = (u * sz * A[kz] + v * sz * B[kz] + w * sz * C[kz]) / det;
  if (!(t > t0 && t < t1)) return std::nullopt;
  Crossing c;
  c.t = t;
  c.normal = glm::cross(p2 - p0, p1 - p0);  // POV-Ray's orientation (what trace() reports)
  c.toggles = false;
  c.u = float(v / det);
  c.v = float(w / det);
  return c;
}

LineCrossings line_crossings(const Ray& ray, const Triangle& t) {
  LineCrossings lc;
  if (auto c = triangle_crossing(ray, t.p0, t.p1, t.p2, -kInfinity, kInfinity)) lc.c[lc.count++] = *c;
  return lc;
}

LineCrossings line_crossings(const Ray& ray, const SmoothTriangle& t) {
  LineCrossings lc;
  if (auto c = triangle_crossing(ray, t.p0, t.p1, t.p2, -kInfinity, kInfinity)) lc.c[lc.count++] = *c;
  return lc;
}

PreparedPolygon prepare_polygon(const Polygon& poly) {
  PreparedPolygon out;
  const std::vector<Vec3>& pts = poly.points;
  if (pts.size() < 3) return out;
  // Newell's method over all points gives a robust plane normal even for non-convex outlines.
  Vec3 n{0.0};
  for (size_t i = 0; i < pts.size(); i++) {
    const Vec3& a = pts[i];
    const Vec3& b = pts[(i + 1) % pts.size()];
    n += Vec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  if (glm::length(n) == 0.0) return out;
  out.normal = glm::normalize(n);
  out.distance = glm::dot(out.normal, pts[0]);
  const Vec3 an = glm::abs(out.normal);
  out.drop_axis = an.x > an.y ? (an.x > an.z ? 0 : 2) : (an.y > an.z ? 1 : 2);
  const int ax = (out.drop_axis + 1) % 3, ay = (out.drop_axis + 2) % 3;
  // Sub-polygons: each runs until its first point repeats; an unclosed tail is closed implicitly.
  size_t start = 0;
  while (start < pts.size()) {
    size_t end = start + 1;
    while (end < pts.size() && pts[end] != pts[start]) end++;
    if (end - start >= 3) {
      out.starts.push_back(int(out.points.size()));
      for (size_t i = start; i < end; i++) out.points.push_back({pts[i][ax], pts[i][ay]});
    }
    start = end + 1;
  }
  out.starts.push_back(int(out.points.size()));
  for (const Vec3& p : pts) out.box = merge(out.box, p);
  if (out.points.empty()) out.box = Aabb{};
  return out;
}

LineCrossings line_crossings(const Ray& ray, const PreparedPolygon& poly) {
  LineCrossings lc;
  if (poly.points.empty()) return lc;
  const double dn = glm::dot(poly.normal, ray.dir);
  if (dn == 0.0) return lc;
  const double t = (poly.distance - glm::dot(poly.normal, ray.origin)) / dn;
  if (!polygon_contains(poly, ray_at(ray, t))) return lc;
  Crossing& c = lc.c[lc.count++];
  c.t = t;
  c.normal = poly.normal;
  c.toggles = false;
  return lc;
}

PreparedMesh prepare_mesh(Mesh mesh) {
  PreparedMesh out;
  std::vector<Aabb> boxes;
  boxes.reserve(mesh.faces.size());
  for (const MeshFace& f : mesh.faces) {
    Aabb b;
    for (int k = 0; k < 3; k++) b = merge(b, mesh.vertices[f.v[k]]);
    boxes.push_back(b);
    out.box = merge(out.box, b);
  }
  out.bvh = make_bvh(boxes);
  out.mesh = std::move(mesh);
  return out;
}

Aabb bounds(const Sphere& s) { return {s.center - Vec3(s.radius), s.center + Vec3(s.radius)}; }
Aabb bounds(const Box& b) { return {b.lo, b.hi}; }
Aabb bounds(const Plane&) { return {Vec3(-kInfinity), Vec3(kInfinity)}; }
Aabb bounds(const Cone& c) {
  // Each end is a disc; its extent along world axis i is r·sqrt(1 - a_i²).
  const Vec3 axis = c.cap - c.base;
  const double len = glm::length(axis);
  const Vec3 a = len > 0.0 ? axis / len : Vec3(0.0);
  const Vec3 e = glm::sqrt(glm::max(Vec3(1.0) - a * a, Vec3(0.0)));
  Aabb b;
  b = merge(b, Aabb{c.base - e * c.base_radius, c.base + e * c.base_radius});
  b = merge(b, Aabb{c.cap - e * c.cap_radius, c.cap + e * c.cap_radius});
  return b;
}
Aabb bounds(const Cylinder& c) { return bounds(as_cone(c)); }
Aabb bounds(const Disc& d) {
  const Vec3 n = glm::normalize(d.normal);
  const Vec3 e = glm::sqrt(glm::max(Vec3(1.0) - n * n, Vec3(0.0))) * d.radius;
  return {d.center - e, d.center + e};
}
Aabb bounds(const Torus& t) {
  const double R = std::abs(t.major), r = std::abs(t.minor);
  return {Vec3(-(R + r), -r, -(R + r)), Vec3(R + r, r, R + r)};
}
Aabb bounds(const Quadric&) { return {Vec3(-kInfinity), Vec3(kInfinity)}; }
Aabb bounds(const Triangle& t) { return merge(merge(Aabb{t.p0, t.p0}, t.p1), t.p2); }
Aabb bounds(const SmoothTriangle& t) { return merge(merge(Aabb{t.p0, t.p0}, t.p1), t.p2); }
Aabb bounds(const PreparedPolygon& p) { return p.box; }
Aabb bounds(const PreparedMesh& m) { return m.box; }

bool inside(const Vec3& p, const Sphere& s) {
  const Vec3 d = p - s.center;
  return glm::dot(d, d) < s.radius * s.radius;
}
bool inside(const Vec3& p, const Box& b) {
  return glm::all(glm::greaterThanEqual(p, b.lo)) && glm::all(glm::lessThanEqual(p, b.hi));
}
bool inside(const Vec3& p, const Plane& pl) { return glm::dot(pl.normal, p) - pl.distance < kPovEpsilon; }
bool inside(const Vec3& p, const Cone& c) {
  const Vec3 axis = c.cap - c.base;
  const double len = glm::length(axis);
  if (!(len > 0.0)) return false;
  const Vec3 a = axis / len;
  const Vec3 w = p - c.base;
  const double h = glm::dot(w, a);
  if (h < 0.0 || h > len) return false;
  const double r = c.base_radius + (c.cap_radius - c.base_radius) * h / len;
  return glm::dot(w, w) - h * h <= r * r;
}
bool inside(const Vec3& p, const Cylinder& c) { return inside(p, as_cone(c)); }
bool inside(const Vec3& p, const Disc& d) { return glm::dot(d.normal, p - d.center) < 0.0; }
bool inside(const Vec3& p, const Torus& t) {
  const double rho = std::sqrt(p.x * p.x + p.z * p.z) - std::abs(t.major);
  return rho * rho + p.y * p.y <= t.minor * t.minor;
}
bool inside(const Vec3& p, const Quadric& q) { return quadric_value(q, p) < 0.0; }
bool inside(const Vec3&, const Triangle&) { return false; }
bool inside(const Vec3&, const SmoothTriangle&) { return false; }
bool inside(const Vec3&, const PreparedPolygon&) { return false; }
bool polygon_contains(const PreparedPolygon& poly, const Vec3& p) {
  const int ax = (poly.drop_axis + 1) % 3, ay = (poly.drop_axis + 2) % 3;
  const Vec2 q{p[ax], p[ay]};
  int count = 0;
  for (size_t k = 0; k + 1 < poly.starts.size(); k++) {
    const int b = poly.starts[k], e = poly.starts[k + 1];
    switch (polygon_side(poly.points.data() + b, e - b, q)) {
      case PolygonSide::boundary: return true;
      case PolygonSide::inside: count++; break;
      case PolygonSide::outside: break;
    }
  }
  return count % 2 == 1;
}
bool inside(const Vec3& p, const PreparedMesh& m) {
  if (!m.mesh.has_inside_vector) return false;
  int count = 0;
  mesh_crossings(Ray{p, m.mesh.inside_vector}, m, 0.0, kInfinity, [&](const Crossing&) {
    count++;
    return false;
  });
  return count % 2 == 1;
}

Vec3 shading_normal(const SmoothTriangle& t, int, double u, double v) {
  const Vec3 n = (1.0 - u - v) * t.n0 + u * t.n1 + v * t.n2;
  const double len = glm::length(n);
  return len > 0.0 ? n / len : glm::normalize(glm::cross(t.p2 - t.p0, t.p1 - t.p0));
}

Vec3 shading_normal(const PreparedMesh& m, int face, double u, double v) {
  const MeshFace& f = m.mesh.faces[face];
  const Vec3 geometric = glm::cross(m.mesh.vertices[f.v[2]] - m.mesh.vertices[f.v[0]],
                                    m.mesh.vertices[f.v[1]] - m.mesh.vertices[f.v[0]]);
  if (f.n[0] == kNoNormal || f.n[1] == kNoNormal || f.n[2] == kNoNormal) return glm::normalize(geometric);
  const Vec3 n = (1.0 - u - v) * m.mesh.normals[f.n[0]] + u * m.mesh.normals[f.n[1]] + v * m.mesh.normals[f.n[2]];
  const double len = glm::length(n);
  return len > 0.0 ? n / len : glm::normalize(geometric);
}

// ---- preparation: the transform folded in where the result is still the same solid -----------

std::optional<Sphere> folded_sphere(const Sphere& sphere, const Transform& world) {
  const double s = similarity_scale(world);
  if (!(s > 0.0)) return std::nullopt;
  return Sphere{apply_point(world.m, sphere.center), sphere.radius * s};
}

Prepared<Sphere> prepare(const Sphere& s, const Transform& w, PrepareContext&) {
  if (const auto f = folded_sphere(s, w)) return folded(*f);
  return kept(s);
}

Prepared<Box> prepare(const Box& b, const Transform& w, PrepareContext&) {
  const Box sorted{glm::min(b.lo, b.hi), glm::max(b.lo, b.hi)};  // corners in any order
  if (!axis_aligned(w)) return kept(sorted);
  const Vec3 lo = apply_point(w.m, sorted.lo), hi = apply_point(w.m, sorted.hi);
  return folded(Box{glm::min(lo, hi), glm::max(lo, hi)});
}

Prepared<Plane> prepare(const Plane& p, const Transform& w, PrepareContext&) {
  // POV-Ray normalises the normal but keeps the distance: plane{<0,2,0>,1} is y = 1.
  const double n0 = glm::length(p.normal);
  if (!(n0 > 0.0)) return kept(p);
  const Plane unit{p.normal / n0, p.distance};
  // n·p < d in object space with p = A q + b (A, b: the inverse) is (Aᵀn)·q < d - n·b.
  const glm::dmat3 a(w.inv);
  const Vec3 b(w.inv[3]);
  const Vec3 n = glm::transpose(a) * unit.normal;
  const double len = glm::length(n);
  if (!(len > 0.0)) return kept(unit);
  return folded(Plane{n / len, (unit.distance - glm::dot(unit.normal, b)) / len});
}

Prepared<Cone> prepare(const Cone& c, const Transform& w, PrepareContext&) {
  const double s = similarity_scale(w);
  if (!(s > 0.0)) return kept(c);
  return folded(Cone{apply_point(w.m, c.base), c.base_radius * s, apply_point(w.m, c.cap), c.cap_radius * s, c.open});
}

Prepared<Cylinder> prepare(const Cylinder& c, const Transform& w, PrepareContext&) {
  const double s = similarity_scale(w);
  if (!(s > 0.0)) return kept(c);
  return folded(Cylinder{apply_point(w.m, c.base), apply_point(w.m, c.cap), c.radius * s, c.open});
}

Prepared<Disc> prepare(const Disc& d, const Transform& w, PrepareContext&) {
  const double s = similarity_scale(w);
  if (!(s > 0.0)) return kept(d);
  return folded(Disc{apply_point(w.m, d.center), apply_vector(w.m, d.normal) / s, d.radius * s, d.hole_radius * s});
}

Prepared<Torus> prepare(const Torus& t, const Transform&, PrepareContext&) { return kept(t); }
Prepared<Quadric> prepare(const Quadric& q, const Transform&, PrepareContext&) { return kept(q); }

Prepared<Triangle> prepare(const Triangle& t, const Transform& w, PrepareContext&) {
  return folded(Triangle{apply_point(w.m, t.p0), apply_point(w.m, t.p1), apply_point(w.m, t.p2)});
}

Prepared<SmoothTriangle> prepare(const SmoothTriangle& t, const Transform& w, PrepareContext&) {
  return folded(SmoothTriangle{apply_point(w.m, t.p0), apply_point(w.m, t.p1), apply_point(w.m, t.p2),
                               apply_normal(w, t.n0), apply_normal(w, t.n1), apply_normal(w, t.n2)});
}

Prepared<PreparedPolygon> prepare(const Polygon& p, const Transform& w, PrepareContext&) {
  Polygon moved;
  moved.points.reserve(p.points.size());
  for (const Vec3& v : p.points) moved.points.push_back(apply_point(w.m, v));
  return folded(prepare_polygon(moved));
}

Prepared<MeshLeaf> prepare(const Mesh& m, const Transform&, PrepareContext& ctx) {
  // Every instance of one mesh shape shares one prepared copy (and one hierarchy).
  for (const auto& [shape, prepared] : ctx.meshes)
    if (shape == ctx.shape) return kept(MeshLeaf{prepared});
  std::shared_ptr<PreparedMesh> prepared;
  if (ctx.bounds_only) {
    prepared = std::make_shared<PreparedMesh>();
    prepared->mesh.has_inside_vector = m.has_inside_vector;
    for (const Vec3& v : m.vertices) prepared->box = merge(prepared->box, v);
  } else {
    prepared = std::make_shared<PreparedMesh>(prepare_mesh(m));
  }
  ctx.meshes.emplace_back(ctx.shape, prepared);
  return kept(MeshLeaf{prepared});
}

// ---- POV-Ray's rules per solid (see SolidRules) ------------------------------------------------

SolidRules solid_rules(const Sphere&) { return {}; }
SolidRules solid_rules(const Box&) { return {.surface_inside = true}; }
SolidRules solid_rules(const Plane&) { return {.surface_inside = true, .inverts_as_plane = true}; }
SolidRules solid_rules(const Cone& c) { return {.surface_inside = c.open}; }
SolidRules solid_rules(const Cylinder& c) { return {.surface_inside = c.open}; }
SolidRules solid_rules(const Disc&) { return {.inside_beyond_box = true}; }
SolidRules solid_rules(const Torus&) { return {.surface_inside = true}; }
SolidRules solid_rules(const Quadric&) { return {}; }
SolidRules solid_rules(const Triangle&) { return {.has_inside = false, .patch = true}; }
SolidRules solid_rules(const SmoothTriangle&) { return {.has_inside = false, .patch = true}; }
SolidRules solid_rules(const PreparedPolygon&) { return {.has_inside = false}; }
SolidRules solid_rules(const MeshLeaf& m) {
  const bool solid = m.prepared->mesh.has_inside_vector;
  return {.has_inside = solid, .patch = !solid};
}

// ---- POV-Ray's own boxes where they differ from the surface's -----------------------------------

Aabb culling_bounds(const Quadric& q) {
  // Along an axis with a positive square term the solid is confined when every other axis is too
  // or has no term at all (an ellipsoid is finite, x² + z² < 1 is finite in x and z); anything
  // else is unbounded, and so is any quadric with cross terms.
  if (q.mixed != Vec3(0.0)) return everything();
  double k = -q.constant;  // Σ A_i (x_i - c_i)² <= k with the squares completed
  for (int i = 0; i < 3; i++) {
    if (q.squares[i] > 0.0) k += q.linear[i] * q.linear[i] / (4.0 * q.squares[i]);
    else if (q.squares[i] < 0.0 || q.linear[i] != 0.0) return everything();
  }
  Aabb b = everything();
  if (k < 0.0) return Aabb{};
  for (int i = 0; i < 3; i++) {
    if (q.squares[i] <= 0.0) continue;
    const double c = -q.linear[i] / (2.0 * q.squares[i]), r = std::sqrt(k / q.squares[i]);
    b.lo[i] = c - r;
    b.hi[i] = c + r;
  }
  return b;
}

Aabb culling_bounds(const Disc& d) {
  // A square of side 2r in the disc's plane, 2 Small_Tolerance (0.001) thick: exactly r along the
  // other axes when the normal is an axis; otherwise the square's orientation is POV-Ray's own, so
  // take the largest box any orientation gives (culls no ray that POV-Ray keeps).
  constexpr double kPovSmallTolerance = 1e-3;
  const Vec3 n = glm::normalize(d.normal);
  const bool axis = std::abs(std::abs(n.x) + std::abs(n.y) + std::abs(n.z) - 1.0) < 1e-12;
  const Vec3 e = axis ? (Vec3(1.0) - glm::abs(n)) * d.radius + glm::abs(n) * kPovSmallTolerance
                      : glm::sqrt(2.0 * glm::max(Vec3(1.0) - n * n, Vec3(0.0))) * d.radius +
                            glm::abs(n) * kPovSmallTolerance;
  return {d.center - e, d.center + e};
}

// ---- mesh leaves ----------------------------------------------------------------------------------

Aabb bounds(const MeshLeaf& m) { return m.prepared->box; }
bool inside(const Vec3& p, const MeshLeaf& m) { return inside(p, *m.prepared); }
Vec3 shading_normal(const MeshLeaf& m, int face, double u, double v) { return shading_normal(*m.prepared, face, u, v); }

void line_crossings(const Ray& ray, const MeshLeaf& leaf, double t_lo, double t_hi, CrossingList& out) {
  const PreparedMesh& mesh = *leaf.prepared;
  // A solid mesh needs its crossings before the window too, for the parity at its start.
  const double from = mesh.mesh.has_inside_vector ? -kInfinity : t_lo;
  out.starts_inside = false;
  out.items.clear();
  mesh_crossings(ray, mesh, from, t_hi, [&](const Crossing& c) {
    out.items.push_back(c);
    return false;
  });
  std::sort(out.items.begin(), out.items.end(),
            [](const Crossing& a, const Crossing& b) { return a.t < b.t || (a.t == b.t && a.face < b.face); });
}

std::optional<Crossing> first_crossing(const Ray& ray, const MeshLeaf& leaf, double t_lo, double t_hi,
                                       bool any_hit) {
  // Closest hit through the mesh hierarchy, shrinking the search as faces are found.
  const PreparedMesh& mesh = *leaf.prepared;
  std::optional<Crossing> best;
  double t_far = t_hi;
  traverse_bvh(mesh.bvh, make_bvh_ray(ray), t_lo, t_far, [&](int face, double& tf) {
    const MeshFace& f = mesh.mesh.faces[face];
    auto c = triangle_crossing(ray, mesh.mesh.vertices[f.v[0]], mesh.mesh.vertices[f.v[1]],
                               mesh.mesh.vertices[f.v[2]], t_lo, tf);
    if (c) {
      tf = c->t;
      c->face = face;
      best = c;
    }
    return best.has_value() && any_hit;
  });
  return best;
}

}  // namespace solidray

// Solids of revolution about the y axis: lathe, sor and ovus, as POV-Ray 3.7 defines them.
// POV-Ray solves each spline segment's polynomial with its general solvers (its quartic solver
// for quadratic lathes loses roots now and then); here every root is isolated robustly, and the
// crossings a ray gets are made to agree with POV-Ray's own inside tests, so that CSG with these
// solids sees the same insides as POV-Ray's point tests.
#include "geometry/primitives.h"
#include "geometry/roots.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// POV-Ray's EPSILON (its near-zero and flat-coefficient tolerance).
constexpr double kPovEpsilon = 1e-10;
// POV-Ray's DEPTH_TOLERANCE: it draws no sor cap whose squared radius is below it.
constexpr double kPovDepthTolerance = 1e-4;
// Rays flatter than this (the sine of their angle with the horizontal plane) meet a lathe
// segment where its height equals theirs: eliminating the ray parameter through the height, as
// for steeper rays, would merge the two crossings of such a ray into a double root.
constexpr double kLatheFlatRay = 1e-6;
// Relative padding of the radius that bounds the search along a ray for a sor's surface.
constexpr double kSorSearchPad = 1e-9;

// A ray as a unit-speed line o + s u (t = s / speed) and its closest approach to the y axis.
struct AxisLine {
  Vec3 o{0.0}, u{0.0};
  double speed = 0.0;
  double r = 0.0;       // u.x² + u.z²: the rate at which the squared distance from the axis grows
  double s_axis = 0.0;  // s at the closest approach (0 for a line along the axis)
  double r0_2 = 0.0;    // squared distance from the axis there
};

std::optional<AxisLine> axis_line(const Ray& ray) {
  AxisLine l;
  l.speed = glm::length(ray.dir);
  if (!(l.speed > 0.0)) return std::nullopt;
  l.o = ray.origin;
  l.u = ray.dir / l.speed;
  l.r = l.u.x * l.u.x + l.u.z * l.u.z;
  if (l.r > 0.0) l.s_axis = -(l.o.x * l.u.x + l.o.z * l.u.z) / l.r;
  const double x = l.o.x + l.s_axis * l.u.x, z = l.o.z + l.s_axis * l.u.z;
  l.r0_2 = x * x + z * z;
  return l;
}

// Squared distance from the axis at s.
double axis_dist2(const AxisLine& l, double s) {
  const double v = s - l.s_axis;
  return l.r * v * v + l.r0_2;
}

// The values of s where the line is `radius` away from the axis, ascending (count returned).
int radius_hits(const AxisLine& l, double radius, double s[2]) {
  if (!(l.r > 0.0) || radius * radius < l.r0_2) return 0;
  const double h = std::sqrt((radius * radius - l.r0_2) / l.r);
  s[0] = l.s_axis - h;
  s[1] = l.s_axis + h;
  return 2;
}

double cubic_value(const double c[4], double w) { return ((c[3] * w + c[2]) * w + c[1]) * w + c[0]; }
double cubic_slope(const double c[4], double w) { return (3.0 * c[3] * w + 2.0 * c[2]) * w + c[1]; }


bool odd(size_t n) { return (n & 1u) != 0; }

// ---- lathe ----

// One coordinate of a segment from its control values, in POV-Ray's spline forms.
void spline_coefficients(LatheSpline kind, const double v[4], double c[4]) {
  switch (kind) {
    case LatheSpline::linear:
      c[0] = v[0], c[1] = -1.0 * v[0] + 1.0 * v[1], c[2] = 0.0, c[3] = 0.0;
      return;
    case LatheSpline::quadratic:
      c[0] = v[1], c[1] = -0.5 * v[0] + 0.5 * v[2], c[2] = 0.5 * v[0] - 1.0 * v[1] + 0.5 * v[2], c[3] = 0.0;
      return;
    case LatheSpline::cubic:  // Catmull-Rom through v[1] and v[2]
      c[0] = v[1];
      c[1] = -0.5 * v[0] + 0.5 * v[2];
      c[2] = v[0] - 2.5 * v[1] + 2.0 * v[2] - 0.5 * v[3];
      c[3] = -0.5 * v[0] + 1.5 * v[1] - 1.5 * v[2] + 0.5 * v[3];
      return;
    case LatheSpline::bezier:
      c[0] = v[0];
      c[1] = 3.0 * v[1] - 3.0 * v[0];
      c[2] = 3.0 * v[2] - 6.0 * v[1] + 3.0 * v[0];
      c[3] = v[3] - 3.0 * v[2] + 3.0 * v[1] - v[0];
      return;
  }
}

// The segments of a lathe's points: how many, where each one's control points start, how many
// it uses and which of them are its ends.
struct SplineLayout {
  int count = 0, step = 1, controls = 2, first_end = 0, last_end = 1;
};
SplineLayout spline_layout(LatheSpline kind, int points) {
  switch (kind) {
    case LatheSpline::linear: return {points - 1, 1, 2, 0, 1};
    case LatheSpline::quadratic: return {points - 2, 1, 3, 1, 2};
    case LatheSpline::cubic: return {points - 3, 1, 4, 1, 2};
    case LatheSpline::bezier: return {points / 4, 4, 4, 0, 3};
  }
  return {};
}

LatheLevel& level_at(std::vector<LatheLevel>& levels, double height) {
  for (LatheLevel& l : levels)
    if (l.height == height) return l;
  levels.push_back(LatheLevel{height, {}, {}});
  return levels.back();
}

// The range of |x| over a segment.
Vec2 radius_range(const LatheSegment& seg) {
  double lo, hi;
  poly_range(cubic_poly(seg.x), 0.0, 1.0, lo, hi);
  if (lo <= 0.0 && hi >= 0.0) return {0.0, std::max(-lo, hi)};
  return {std::min(std::abs(lo), std::abs(hi)), std::max(std::abs(lo), std::abs(hi))};
}

// The crossings of the line with one non-flat segment, by the segment's parameter w: the point
// at height y(w) is s - s_axis = (y(w) - y_axis) / u.y along the line, and its squared distance
// from the axis must be x(w)², so r (y(w) - y_axis)² - u.y² (x(w)² - r0²) = 0. The values at the
// segment's ends come from its points as written, so that neighbours agree on a shared end.
void lathe_segment_crossings(const AxisLine& l, const LatheSegment& seg, std::vector<Crossing>& out);
// The same for a near-horizontal line: where y(w) is the line's height, each w gives a circle.
void lathe_flat_ray_crossings(const AxisLine& l, const LatheSegment& seg, std::vector<Crossing>& out);

Crossing lathe_crossing(const AxisLine& l, const LatheSegment& seg, double s, double w) {
  Crossing c;
  c.t = s / l.speed;
  const Vec3 p = l.o + s * l.u;
  const double rho2 = p.x * p.x + p.z * p.z;
  // POV-Ray's normal: the profile's tangent turned about the axis (its sign follows the
  // direction the profile runs, which decides interior textures as it does in POV-Ray).
  const double dx = cubic_slope(seg.x, w), dy = cubic_slope(seg.y, w);
  c.normal = rho2 > kPovEpsilon ? Vec3(dy * p.x, -dx * std::sqrt(rho2), dy * p.z) : Vec3(0.0, 1.0, 0.0);
  c.toggles = cubic_value(seg.x, w) > 0.0;  // parts with x < 0 are drawn but never counted inside
  return c;
}

void lathe_segment_crossings(const AxisLine& l, const LatheSegment& seg, std::vector<Crossing>& out) {
  // Cull by the segment's radii and heights (exact bounds of its surface).
  if (l.r0_2 > seg.r_hi * seg.r_hi) return;
  double sa = (seg.y_lo - l.o.y) / l.u.y, sb = (seg.y_hi - l.o.y) / l.u.y;
  if (sa > sb) std::swap(sa, sb);
  const double s_near = std::clamp(l.s_axis, sa, sb);
  if (axis_dist2(l, s_near) > seg.r_hi * seg.r_hi * (1.0 + 1e-12)) return;
  const double y_axis = l.o.y + l.s_axis * l.u.y;
  const double uy2 = l.u.y * l.u.y;
  const RootPoly yc = cubic_poly(seg.y, y_axis), x = cubic_poly(seg.x);
  RootPoly p = poly_sum(poly_scaled(poly_product(yc, yc), l.r), poly_scaled(poly_product(x, x), -uy2));
  p.c[0] += uy2 * l.r0_2;
  auto at_point = [&](const Vec2& q) {
    const double dy = q.y - y_axis;
    return l.r * dy * dy - uy2 * (q.x * q.x - l.r0_2);
  };
  const double f0 = at_point(seg.start), f1 = at_point(seg.end);
  // No root when the Bernstein coefficients and the exact end values all share one sign.
  if ((f0 < 0.0) == (f1 < 0.0) && (p.c[0] < 0.0) == (f0 < 0.0) && no_root_in_unit(p)) return;
  double w[kMaxRootDegree];
  const int n = sign_change_roots(p, 0.0, 1.0, f0, f1, w);
  for (int i = 0; i < n; i++) {
    const double s = l.s_axis + (cubic_value(seg.y, w[i]) - y_axis) / l.u.y;
    out.push_back(lathe_crossing(l, seg, s, w[i]));
  }
}

void lathe_flat_ray_crossings(const AxisLine& l, const LatheSegment& seg, std::vector<Crossing>& out) {
  if (l.o.y < seg.y_lo || l.o.y > seg.y_hi || l.r0_2 > seg.r_hi * seg.r_hi) return;
  double w[3];
  const int n = sign_change_roots(cubic_poly(seg.y, l.o.y), 0.0, 1.0, seg.start.y - l.o.y, seg.end.y - l.o.y, w);
  for (int i = 0; i < n; i++) {
    double s[2];
    const int m = radius_hits(l, std::abs(cubic_value(seg.x, w[i])), s);
    for (int k = 0; k < m; k++) {
      // A tilt below kLatheFlatRay moves the crossing off the height; two Newton steps on
      // (y(w) = o.y + s u.y, x(w)² = dist²(s)) put it back on the surface.
      double wk = w[i], sk = s[k];
      for (int it = 0; it < 2 && l.u.y != 0.0; it++) {
        const double f1 = cubic_value(seg.y, wk) - l.o.y - sk * l.u.y;
        const double xw = cubic_value(seg.x, wk);
        const double f2 = xw * xw - axis_dist2(l, sk);
        const double a = cubic_slope(seg.y, wk), b = -l.u.y;
        const double c = 2.0 * xw * cubic_slope(seg.x, wk), d = -2.0 * l.r * (sk - l.s_axis);
        const double det = a * d - b * c;
        if (det == 0.0) break;
        wk -= (f1 * d - b * f2) / det;
        sk -= (a * f2 - c * f1) / det;
      }
      out.push_back(lathe_crossing(l, seg, sk, wk));
    }
  }
}

// Where the line crosses a level's plane: POV-Ray's parity changes there for radii below an odd
// number of the segment ends at that height, and flat segments are surfaces there.
void lathe_level_crossings(const AxisLine& l, const PreparedLathe& lathe, std::vector<Crossing>& out) {
  if (l.u.y == 0.0) return;
  for (const LatheLevel& level : lathe.levels) {
    const double s = (level.height - l.o.y) / l.u.y;
    const double rho = std::sqrt(axis_dist2(l, s));
    size_t beyond = 0;
    for (double x : level.end_x) beyond += x > rho ? 1 : 0;
    Crossing c;
    c.t = s / l.speed;
    c.toggles = rho >= lathe.radius_lo && odd(beyond);
    c.visible = false;
    c.normal = Vec3(0.0, 1.0, 0.0);
    for (const LatheFlat& flat : level.flats) {
      if (rho < flat.r_lo || rho > flat.r_hi) continue;
      c.visible = true;
      c.normal = Vec3(0.0, flat.normal_y, 0.0);
      break;
    }
    if (c.visible || c.toggles) out.push_back(c);
  }
}

// Points nearer the axis than POV-Ray's bounding cylinder are outside: where the spline crosses
// the height an odd number of times, the cylinder at radius_lo bounds the inside (unseen).
void lathe_core_crossings(const AxisLine& l, const PreparedLathe& lathe, std::vector<Crossing>& out) {
  if (!(lathe.radius_lo > 0.0)) return;
  double s[2];
  const int n = radius_hits(l, lathe.radius_lo, s);
  for (int i = 0; i < n; i++) {
    const double y = l.o.y + s[i] * l.u.y;
    const size_t below = size_t(std::lower_bound(lathe.end_heights.begin(), lathe.end_heights.end(), y) -
                                lathe.end_heights.begin());
    if (!odd(below)) continue;
    Crossing c;
    c.t = s[i] / l.speed;
    c.visible = false;
    c.normal = Vec3(0.0, 1.0, 0.0);
    out.push_back(c);
  }
}

}  // namespace

PreparedLathe prepare_lathe(const Lathe& lathe) {
  PreparedLathe out;
  const std::vector<Vec2>& pts = lathe.points;
  const SplineLayout lay = spline_layout(lathe.spline, int(pts.size()));
  out.radius_lo = out.height_lo = kInfinity;
  out.radius_hi = out.height_hi = -kInfinity;
  for (int k = 0; k < lay.count; k++) {
    const int first = k * lay.step;
    double vx[4] = {0, 0, 0, 0}, vy[4] = {0, 0, 0, 0};
    for (int i = 0; i < lay.controls; i++) vx[i] = pts[first + i].x, vy[i] = pts[first + i].y;
    LatheSegment seg;
    spline_coefficients(lathe.spline, vx, seg.x);
    spline_coefficients(lathe.spline, vy, seg.y);
    seg.start = pts[first + lay.first_end];
    seg.end = pts[first + lay.last_end];
    // POV-Ray drops polynomial terms below its EPSILON: a segment whose height terms all are
    // is flat, and its inside test finds no crossing there.
    seg.flat = std::abs(seg.y[1]) < kPovEpsilon && std::abs(seg.y[2]) < kPovEpsilon && std::abs(seg.y[3]) < kPovEpsilon;
    double x_lo, x_hi, y_lo, y_hi;
    poly_range(cubic_poly(seg.x), 0.0, 1.0, x_lo, x_hi);
    poly_range(cubic_poly(seg.y), 0.0, 1.0, y_lo, y_hi);
    seg.y_lo = y_lo, seg.y_hi = y_hi;
    const Vec2 radii = radius_range(seg);
    seg.r_hi = radii.y;
    // POV-Ray's bounding cylinder: Bézier segments by their control points, the others by the
    // curve's own extremes.
    if (lathe.spline == LatheSpline::bezier) {
      x_lo = std::min({vx[0], vx[1], vx[2], vx[3]}), x_hi = std::max({vx[0], vx[1], vx[2], vx[3]});
      y_lo = std::min({vy[0], vy[1], vy[2], vy[3]}), y_hi = std::max({vy[0], vy[1], vy[2], vy[3]});
    }
    out.radius_lo = std::min(out.radius_lo, x_lo), out.radius_hi = std::max(out.radius_hi, x_hi);
    out.height_lo = std::min(out.height_lo, y_lo), out.height_hi = std::max(out.height_hi, y_hi);
    if (seg.flat) {
      // POV-Ray's normal there is (0, -x'(w) |x|, 0): -y where x grows along the profile.
      level_at(out.levels, seg.y[0]).flats.push_back({radii.x, radii.y, seg.end.x > seg.start.x ? -1.0 : 1.0});
    } else {
      for (const Vec2& end : {seg.start, seg.end}) {
        level_at(out.levels, end.y).end_x.push_back(end.x);
        out.end_heights.push_back(end.y);
      }
    }
    out.segments.push_back(seg);
  }
  std::sort(out.end_heights.begin(), out.end_heights.end());
  return out;
}

Prepared<PreparedLathe> prepare(const Lathe& l, const Transform&, PrepareContext&) { return {prepare_lathe(l), false}; }
SolidRules solid_rules(const PreparedLathe&) { return {}; }

Aabb bounds(const PreparedLathe& l) {
  if (l.segments.empty()) return Aabb{};
  return {{-l.radius_hi, l.height_lo, -l.radius_hi}, {l.radius_hi, l.height_hi, l.radius_hi}};
}

bool inside(const Vec3& p, const PreparedLathe& l) {
  // POV-Ray's test: within the bounding cylinder, the spline (flat segments aside) crosses the
  // point's height an odd number of times at x >= the point's distance from the axis.
  if (p.y < l.height_lo || p.y > l.height_hi) return false;
  const double rho = std::sqrt(p.x * p.x + p.z * p.z);
  if (rho < l.radius_lo || rho > l.radius_hi) return false;
  size_t count = 0;
  for (const LatheSegment& seg : l.segments) {
    if (seg.flat || p.y < seg.y_lo - kPovEpsilon || p.y > seg.y_hi + kPovEpsilon) continue;
    double w[3];
    const int n = sign_change_roots(cubic_poly(seg.y, p.y), 0.0, 1.0, seg.start.y - p.y, seg.end.y - p.y, w);
    for (int i = 0; i < n; i++) count += cubic_value(seg.x, w[i]) >= rho ? 1 : 0;
  }
  return odd(count);
}

void line_crossings(const Ray& ray, const PreparedLathe& lathe, double, double, CrossingList& out) {
  out.starts_inside = false;
  out.items.clear();
  const auto line = axis_line(ray);
  if (!line || lathe.segments.empty()) return;
  const AxisLine& l = *line;
  if (l.r0_2 > lathe.radius_hi * lathe.radius_hi) return;
  const bool flat_ray = std::abs(l.u.y) < kLatheFlatRay;
  for (const LatheSegment& seg : lathe.segments) {
    if (seg.flat) continue;  // its annulus is a level's surface
    if (flat_ray) lathe_flat_ray_crossings(l, seg, out.items);
    else lathe_segment_crossings(l, seg, out.items);
  }
  lathe_level_crossings(l, lathe, out.items);
  lathe_core_crossings(l, lathe, out.items);
  std::sort(out.items.begin(), out.items.end(), [](const Crossing& a, const Crossing& b) { return a.t < b.t; });
}

// ---- sor ----

int sor_bad_point(const Sor& s) {
  const std::vector<Vec2>& p = s.points;
  const int n = int(p.size());
  for (int i = 0; i < n; i++)
    if (p[i].x < 0.0 || (i > 1 && i < n - 1 && p[i].y <= p[i - 1].y)) return i;
  // Each segment's slopes come from the heights of its neighbours, which must differ.
  for (int i = 0; i + 3 < n; i++) {
    if (std::abs(p[i + 2].y - p[i].y) < kPovEpsilon) return i + 2;
    if (std::abs(p[i + 3].y - p[i + 1].y) < kPovEpsilon) return i + 3;
  }
  return -1;
}

PreparedSor prepare_sor(const Sor& sor) {
  PreparedSor out;
  out.open = sor.open;
  const std::vector<Vec2>& p = sor.points;
  if (p.size() < 4) return out;
  out.radius_hi = 0.0;
  for (size_t i = 0; i + 3 < p.size(); i++) {
    SorSegment seg;
    seg.y0 = p[i + 1].y, seg.y1 = p[i + 2].y;
    const double h = seg.y1 - seg.y0;
    // x² through both points with the slopes d(x²)/dy of the chords to the neighbours (Hermite).
    const double a = p[i + 1].x * p[i + 1].x, b = p[i + 2].x * p[i + 2].x;
    const double m0 = h * 2.0 * p[i + 1].x * (p[i + 2].x - p[i].x) / (p[i + 2].y - p[i].y);
    const double m1 = h * 2.0 * p[i + 2].x * (p[i + 3].x - p[i + 1].x) / (p[i + 3].y - p[i + 1].y);
    seg.c[0] = a;
    seg.c[1] = m0;
    seg.c[2] = -3.0 * a + 3.0 * b - 2.0 * m0 - m1;
    seg.c[3] = 2.0 * a - 2.0 * b + m0 + m1;
    seg.r2_start = a, seg.r2_end = b;
    double lo, hi;
    poly_range(cubic_poly(seg.c), 0.0, 1.0, lo, hi);
    seg.r2_max = hi;
    out.radius_hi = std::max({out.radius_hi, p[i + 1].x, p[i + 2].x, std::sqrt(std::max(hi, 0.0))});
    out.segments.push_back(seg);
  }
  out.height_lo = out.segments.front().y0;
  out.height_hi = out.segments.back().y1;
  out.base_r2 = out.segments.front().r2_start;
  out.cap_r2 = out.segments.back().r2_end;
  return out;
}

Prepared<PreparedSor> prepare(const Sor& s, const Transform&, PrepareContext&) { return {prepare_sor(s), false}; }
// POV-Ray's inside test is inclusive: the surface and the caps count as inside.
SolidRules solid_rules(const PreparedSor&) { return {.surface_inside = true}; }

Aabb bounds(const PreparedSor& s) {
  if (s.segments.empty()) return Aabb{};
  return {{-s.radius_hi, s.height_lo, -s.radius_hi}, {s.radius_hi, s.height_hi, s.radius_hi}};
}

namespace {

// The segment POV-Ray's inside test uses at height y (the first one spanning it), or null.
const SorSegment* sor_segment_at(const PreparedSor& s, double y) {
  for (const SorSegment& seg : s.segments)
    if (y >= seg.y0 && y <= seg.y1) return &seg;
  return nullptr;
}

double sor_r2(const SorSegment& seg, double y) { return cubic_value(seg.c, (y - seg.y0) / (seg.y1 - seg.y0)); }

Crossing sor_curve_crossing(const AxisLine& l, const SorSegment& seg, double s) {
  Crossing c;
  c.t = s / l.speed;
  const Vec3 p = l.o + s * l.u;
  const double h = seg.y1 - seg.y0;
  // POV-Ray's normal: (x, -d(x²)/dy / 2, z).
  c.normal = Vec3(p.x, -0.5 * cubic_slope(seg.c, (p.y - seg.y0) / h) / h, p.z);
  return c;
}

// The crossings with one segment's surface, x² + z² = r²(y), where the line's height is within
// the segment and its distance from the axis within `reach` (beyond it no root can be).
void sor_segment_crossings(const AxisLine& l, const SorSegment& seg, double reach_lo, double reach_hi,
                           std::vector<Crossing>& out) {
  const double h = seg.y1 - seg.y0;
  const double s_start = (seg.y0 - l.o.y) / l.u.y, s_end = (seg.y1 - l.o.y) / l.u.y;
  // No root where the line stays farther from the axis than the segment's widest radius.
  if (axis_dist2(l, std::clamp(l.s_axis, std::min(s_start, s_end), std::max(s_start, s_end))) > seg.r2_max) return;
  // f(s) = r²(y(s)) - dist²(s) in v = s - s_axis; the ends have the exact values x² there.
  const double k = l.u.y / h, sigma0 = (l.o.y + l.s_axis * l.u.y - seg.y0) / h;
  RootPoly sigma;
  sigma.degree = 1, sigma.c[0] = sigma0, sigma.c[1] = k;
  RootPoly f;  // r²(sigma(v)) by Horner's scheme over polynomials
  f.c[0] = seg.c[3];
  for (int i = 2; i >= 0; i--) {
    f = poly_product(f, sigma);
    f.c[0] += seg.c[i];
  }
  f.c[2] -= l.r;
  f.c[0] -= l.r0_2;
  double s0 = s_start, s1 = s_end;
  double f0 = seg.r2_start - axis_dist2(l, s0), f1 = seg.r2_end - axis_dist2(l, s1);
  if (s0 > s1) std::swap(s0, s1), std::swap(f0, f1);
  if (s0 < reach_lo) s0 = reach_lo, f0 = eval(f, s0 - l.s_axis);
  if (s1 > reach_hi) s1 = reach_hi, f1 = eval(f, s1 - l.s_axis);
  if (!(s0 < s1)) return;
  double v[3];
  const int n = sign_change_roots(f, s0 - l.s_axis, s1 - l.s_axis, f0, f1, v);
  for (int i = 0; i < n; i++) out.push_back(sor_curve_crossing(l, seg, l.s_axis + v[i]));
}

void sor_cap_crossing(const AxisLine& l, const PreparedSor& s, double height, double r2, double ny,
                      std::vector<Crossing>& out) {
  const double at = (height - l.o.y) / l.u.y;
  if (axis_dist2(l, at) > r2) return;
  Crossing c;
  c.t = at / l.speed;
  c.normal = Vec3(0.0, ny, 0.0);
  // POV-Ray draws a cap only for rays not parallel to it and radii above its depth tolerance.
  c.visible = !s.open && std::abs(l.u.y) > kPovEpsilon && r2 > kPovDepthTolerance;
  out.push_back(c);
}

}  // namespace

bool inside(const Vec3& p, const PreparedSor& s) {
  if (p.y < s.height_lo || p.y > s.height_hi) return false;
  const double rho2 = p.x * p.x + p.z * p.z;
  if (rho2 > s.radius_hi * s.radius_hi) return false;
  const SorSegment* seg = sor_segment_at(s, p.y);
  return seg && rho2 <= sor_r2(*seg, p.y);
}

void line_crossings(const Ray& ray, const PreparedSor& s, double, double, CrossingList& out) {
  out.starts_inside = false;
  out.items.clear();
  const auto line = axis_line(ray);
  if (!line || s.segments.empty()) return;
  const AxisLine& l = *line;
  double reach[2];
  const double r_reach = s.radius_hi * (1.0 + kSorSearchPad) + kPovEpsilon;
  if (l.r0_2 > r_reach * r_reach) return;
  if (radius_hits(l, r_reach, reach) == 0) reach[0] = -kInfinity, reach[1] = kInfinity;  // along the axis
  if (l.u.y == 0.0) {
    // A horizontal line: one circle of the segment POV-Ray's inside test uses at its height.
    const SorSegment* seg = sor_segment_at(s, l.o.y);
    double at[2];
    if (seg && radius_hits(l, std::sqrt(std::max(sor_r2(*seg, l.o.y), 0.0)), at) == 2)
      for (double a : at) out.items.push_back(sor_curve_crossing(l, *seg, a));
    return;
  }
  sor_cap_crossing(l, s, s.height_lo, s.base_r2, -1.0, out.items);
  sor_cap_crossing(l, s, s.height_hi, s.cap_r2, 1.0, out.items);
  for (const SorSegment& seg : s.segments) sor_segment_crossings(l, seg, reach[0], reach[1], out.items);
  std::sort(out.items.begin(), out.items.end(), [](const Crossing& a, const Crossing& b) { return a.t < b.t; });
}

// ---- ovus ----

PreparedOvus prepare_ovus(const Ovus& o) {
  // The band is a circle of the (distance from axis, y) plane centred at (-horizontal, vertical)
  // and internally tangent to both spheres' circles; its radius is twice the larger sphere's.
  // Tangency to the circles of radius rb at 0 and rt at rb fixes its centre; the band runs
  // between the two points of tangency.
  PreparedOvus p;
  const double rb = o.bottom_radius, rt = o.top_radius;
  p.bottom = rb, p.top = rt;
  if (rb > rt) {
    p.connecting = 2.0 * rb;
    p.vertical = 2.0 * rt - rb - rt * rt / (2.0 * rb);
    p.horizontal = std::sqrt(std::max(rb * rb - p.vertical * p.vertical, 0.0));
    p.band_lo = -p.vertical;
    p.band_hi = (rb - p.vertical) * rt / (p.connecting - rt) + rb;
  } else {
    p.connecting = 2.0 * rt;
    p.vertical = -2.0 * rt + rb + 1.5 * rt * rt / rb;
    p.horizontal = std::sqrt(std::max(rt * rt - (p.vertical - rb) * (p.vertical - rb), 0.0));
    p.band_hi = 2.0 * rb - p.vertical;
    p.band_lo = -p.vertical * rb / (p.connecting - rb);
  }
  return p;
}

Prepared<PreparedOvus> prepare(const Ovus& o, const Transform&, PrepareContext&) { return {prepare_ovus(o), false}; }
SolidRules solid_rules(const PreparedOvus&) { return {}; }

Aabb bounds(const PreparedOvus& o) {
  const double r = std::max({o.connecting - o.horizontal, o.bottom, o.top});
  return {{-r, -o.bottom, -r}, {r, o.bottom + o.top, r}};
}

namespace {

// How far inside the band's torus a point is: negative inside (the band's surface is its zero).
double band_value(const PreparedOvus& o, const Vec3& p) {
  const double rho = std::sqrt(p.x * p.x + p.z * p.z) + o.horizontal, dy = p.y - o.vertical;
  return rho * rho + dy * dy - o.connecting * o.connecting;
}

// The interval of the line inside the band's torus and between its heights. The torus value is
// convex along any line ((distance from the axis + horizontal)² and (y - vertical)² both are), so
// its minimum is found by bisecting on the slope and its two roots are bracketed either side.
std::optional<Span> band_span(const Ray& ray, const PreparedOvus& o) {
  const auto chord = intersect_span(ray, Sphere{Vec3(0.0, o.vertical, 0.0), o.connecting});
  if (!chord) return std::nullopt;
  auto value = [&](double t, double& slope) {
    const Vec3 p = ray_at(ray, t);
    const double rho = std::sqrt(p.x * p.x + p.z * p.z);
    const double drho = rho > 0.0 ? (p.x * ray.dir.x + p.z * ray.dir.z) / rho : 0.0;
    slope = 2.0 * (rho + o.horizontal) * drho + 2.0 * (p.y - o.vertical) * ray.dir.y;
    return band_value(o, p);
  };
  double lo = chord->enter.t, hi = chord->exit.t, mid = 0.5 * (lo + hi), slope = 0.0;
  for (double v; (v = value(mid, slope)) >= 0.0;) {
    // The tangent there stays below a convex function: positive over [lo, hi], no root.
    if (v + slope * ((slope > 0.0 ? lo : hi) - mid) > 0.0) return std::nullopt;
    if (slope > 0.0) hi = mid;
    else lo = mid;
    const double next = 0.5 * (lo + hi);
    if (next == mid) return std::nullopt;
    mid = next;
  }
  Span span;
  span.enter.t = bracketed_root(value, chord->enter.t, mid, false);
  span.exit.t = bracketed_root(value, mid, chord->exit.t, true);
  for (Crossing* c : {&span.enter, &span.exit}) {
    const Vec3 p = ray_at(ray, c->t) - Vec3(0.0, o.vertical, 0.0);
    const double rho = std::sqrt(p.x * p.x + p.z * p.z);
    const double k = rho > 0.0 ? (rho + o.horizontal) / rho : 1.0;
    c->normal = Vec3(p.x * k, p.y, p.z * k);
  }
  // Clip to the band's heights (the clipped ends lie inside a sphere, so they never show).
  if (ray.dir.y == 0.0) {
    if (ray.origin.y <= o.band_lo || ray.origin.y >= o.band_hi) return std::nullopt;
    return span;
  }
  double a = (o.band_lo - ray.origin.y) / ray.dir.y, b = (o.band_hi - ray.origin.y) / ray.dir.y;
  if (a > b) std::swap(a, b);
  if (span.enter.t < a) span.enter.t = a;
  if (span.exit.t > b) span.exit.t = b;
  if (!(span.enter.t < span.exit.t)) return std::nullopt;
  return span;
}

}  // namespace

bool inside(const Vec3& p, const PreparedOvus& o) {
  // POV-Ray's test: inside either sphere, or inside the band's torus between its heights.
  if (glm::dot(p, p) < o.bottom * o.bottom) return true;
  const Vec3 q = p - Vec3(0.0, o.bottom, 0.0);
  if (glm::dot(q, q) < o.top * o.top) return true;
  return p.y > o.band_lo && p.y < o.band_hi && band_value(o, p) < 0.0;
}

LineCrossings line_crossings(const Ray& ray, const PreparedOvus& o) {
  // The three parts are convex and so is their union (the band is tangent to both spheres), so
  // the line's inside is one interval: from the earliest entry to the latest exit.
  const std::optional<Span> parts[3] = {intersect_span(ray, Sphere{Vec3(0.0), o.bottom}),
                                        intersect_span(ray, Sphere{Vec3(0.0, o.bottom, 0.0), o.top}),
                                        band_span(ray, o)};
  std::optional<Span> all;
  for (const auto& part : parts) {
    if (!part) continue;
    if (!all) {
      all = part;
      continue;
    }
    if (part->enter.t < all->enter.t) all->enter = part->enter;
    if (part->exit.t > all->exit.t) all->exit = part->exit;
  }
  LineCrossings lc;
  if (!all) return lc;
  lc.c[lc.count++] = all->enter;
  lc.c[lc.count++] = all->exit;
  return lc;
}

}  // namespace solidray

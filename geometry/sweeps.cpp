// sphere_sweep: the union of the spheres S(u) of centre c(u) and radius r(u) along a spline.
// POV-Ray intersects each segment's envelope (a polynomial of degree 2 for a linear segment, 10
// for a cubic one, solved by Sturm sequences), the spheres at the segment ends and the discs that
// close each segment, and joins the parts by counting along the ray. Here each segment is seen
// along the line as the intervals its spheres cover (see segment_line below), which holds every
// case the envelope does, lines square to a segment included, and the union is joined by the
// same counting. POV-Ray's inside test, which the crossings follow, is another matter: a point is
// inside when some sphere of a segment passes through it, so points inside every sphere of a
// short, fat segment are out (its "hole"), and the hole's ends are crossings too, unseen.
#include "geometry/primitives.h"
#include "geometry/roots.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// A coordinate polynomial of a segment: c[k][axis] or r[k] as a RootPoly of the segment's degree.
RootPoly centre_poly(const SweepSegment& seg, int axis) {
  RootPoly p;
  p.degree = seg.degree;
  for (int k = 0; k <= seg.degree; k++) p.c[k] = seg.c[k][axis];
  return p;
}
RootPoly radius_poly(const SweepSegment& seg) {
  RootPoly p;
  p.degree = seg.degree;
  for (int k = 0; k <= seg.degree; k++) p.c[k] = seg.r[k];
  return p;
}

Vec3 centre_at(const SweepSegment& seg, double u) {
  Vec3 c = seg.c[seg.degree];
  for (int k = seg.degree - 1; k >= 0; k--) c = c * u + seg.c[k];
  return c;
}
double radius_at(const SweepSegment& seg, double u) {
  double r = seg.r[seg.degree];
  for (int k = seg.degree - 1; k >= 0; k--) r = r * u + seg.r[k];
  return r;
}
// f(u) = |p - c(u)|² - r(u)² for a fixed point p, as a polynomial in u.
RootPoly point_poly(const SweepSegment& seg, const Vec3& p) {
  RootPoly f = poly_scaled(poly_product(radius_poly(seg), radius_poly(seg)), -1.0);
  for (int axis = 0; axis < 3; axis++) {
    RootPoly q = poly_scaled(centre_poly(seg, axis), -1.0);
    q.c[0] += p[axis];
    f = poly_sum(f, poly_product(q, q));
  }
  return f;
}

// The range of the same over u in [0, 1].
void point_range(const SweepSegment& seg, const Vec3& p, double& lo, double& hi) {
  poly_range(point_poly(seg, p), 0.0, 1.0, lo, hi);
}

// True when the whole line meets the box.
bool line_meets(const Vec3& o, const Vec3& d, const Aabb& b) {
  double lo = -kInfinity, hi = kInfinity;
  for (int axis = 0; axis < 3; axis++) {
    if (d[axis] == 0.0) {
      if (o[axis] < b.lo[axis] || o[axis] > b.hi[axis]) return false;
      continue;
    }
    double a = (b.lo[axis] - o[axis]) / d[axis], c = (b.hi[axis] - o[axis]) / d[axis];
    if (a > c) std::swap(a, c);
    lo = std::max(lo, a), hi = std::min(hi, c);
  }
  return lo <= hi;
}

// Events of the union along the line, kept in the output list until the final pass: a crossing
// of a segment's spheres (du = ±1, dr = du) or an end of a segment's hole (du = 0, dr = ±1).
void push_event(std::vector<Crossing>& out, double s, const Vec3& normal, int du, int dr) {
  Crossing c;
  c.t = s;
  c.normal = normal;
  c.face = (du + 1) * 3 + (dr + 1);
  out.push_back(c);
}

struct LineOf {
  Vec3 o, d;
};

// What the line sees of one segment's spheres: with q = o - c(u), sphere S(u) holds the line
// from s-(u) = -Q - sqrt(D) to s+(u) = -Q + sqrt(D), where Q = q·d and D = Q² - |q|² + r² (the
// squared half chord). Over a range of u where D >= 0 those intervals join into one, from the
// smallest s- to the largest s+, and the extremes of s± lie at the ends of the range or where
// ds/du = 0, which is where E(u) = K² - 2 Q K L + G L² vanishes (K = q·q' - r r', L = q'·d,
// G = |q|² - r²: the envelope condition df/du = 2 (s L + K) = 0 with s eliminated). E's roots
// of even order (a line square to a segment has E = K²) are its extrema, so the candidates are
// E's sign changes and extrema together.
struct SegmentLine {
  RootPoly Q, D, E;
};

SegmentLine segment_line(const SweepSegment& seg, const LineOf& l) {
  SegmentLine sl;
  RootPoly K, L, G;
  const RootPoly r = radius_poly(seg);
  K = poly_scaled(poly_product(r, derivative(r)), -1.0);
  G = poly_scaled(poly_product(r, r), -1.0);
  for (int axis = 0; axis < 3; axis++) {
    RootPoly q = poly_scaled(centre_poly(seg, axis), -1.0);
    q.c[0] += l.o[axis];
    const RootPoly dq = derivative(q);
    K = poly_sum(K, poly_product(q, dq));
    L = poly_sum(L, poly_scaled(dq, l.d[axis]));
    sl.Q = poly_sum(sl.Q, poly_scaled(q, l.d[axis]));
    G = poly_sum(G, poly_product(q, q));
  }
  sl.D = poly_sum(poly_product(sl.Q, sl.Q), poly_scaled(G, -1.0));
  const RootPoly KL = poly_product(K, L);
  sl.E = poly_sum(poly_sum(poly_product(K, K), poly_scaled(poly_product(sl.Q, KL), -2.0)),
                  poly_product(G, poly_product(L, L)));
  return sl;
}

// The extremes of s- and s+ over [ua, ub] (where D >= 0) and the spheres they come from.
struct Extremes {
  double low = kInfinity, low_u = 0.0;        // smallest s-
  double high = -kInfinity, high_u = 0.0;     // largest s+
  double low_max = -kInfinity;                // largest s- (the hole's start)
  double high_min = kInfinity;                // smallest s+ (the hole's end)
};

Extremes extremes(const SegmentLine& sl, double ua, double ub) {
  double at[2 * kMaxRootDegree + 2];
  int n = roots_and_extrema(sl.E, ua, ub, at);
  at[n++] = ua, at[n++] = ub;
  Extremes x;
  for (int i = 0; i < n; i++) {
    const double u = at[i];
    const double q = eval(sl.Q, u), h = std::sqrt(std::max(eval(sl.D, u), 0.0));
    const double lo = -q - h, hi = -q + h;
    if (lo < x.low) x.low = lo, x.low_u = u;
    if (hi > x.high) x.high = hi, x.high_u = u;
    x.low_max = std::max(x.low_max, lo);
    x.high_min = std::min(x.high_min, hi);
  }
  return x;
}

// One segment's events: each range of u whose spheres meet the line holds it over one interval
// (entering at the smallest s-, leaving at the largest s+); when every sphere meets the line,
// POV-Ray's inside test leaves out where all of them hold it, from the largest s- to the
// smallest s+.
void segment_events(const SweepSegment& seg, const LineOf& l, std::vector<Crossing>& out) {
  if (!line_meets(l.o, l.d, seg.box)) return;
  const SegmentLine sl = segment_line(seg, l);
  const bool meets_at_0 = eval(sl.D, 0.0) >= 0.0, meets_at_1 = eval(sl.D, 1.0) >= 0.0;
  if (!meets_at_0 && !meets_at_1 && sl.D.c[0] < 0.0 && no_root_in_unit(sl.D)) return;
  double cuts[kMaxRootDegree + 2];
  int n = 0;
  cuts[n++] = 0.0;
  n += sign_change_roots(sl.D, 0.0, 1.0, cuts + n);
  cuts[n++] = 1.0;
  // Ranges alternate between meeting and missing, starting as u = 0 does.
  for (int i = 0, meets = meets_at_0; i + 1 < n; i++, meets = !meets) {
    if (!meets || !(cuts[i] < cuts[i + 1])) continue;
    const Extremes x = extremes(sl, cuts[i], cuts[i + 1]);
    if (!(x.low < x.high)) continue;
    const Vec3 p0 = l.o + x.low * l.d, p1 = l.o + x.high * l.d;
    push_event(out, x.low, p0 - centre_at(seg, x.low_u), 1, 1);
    push_event(out, x.high, p1 - centre_at(seg, x.high_u), -1, -1);
    if (seg.hole && n == 2 && x.low_max < x.high_min) {
      push_event(out, x.low_max, Vec3(0.0, 1.0, 0.0), 0, -1);
      push_event(out, x.high_min, Vec3(0.0, 1.0, 0.0), 0, 1);
    }
  }
}

// The range of a cubic over [0, 1] bounded by its Bernstein coefficients.
void bernstein_bounds(double c0, double c1, double c2, double c3, double& lo, double& hi) {
  const double b[4] = {c0, c0 + c1 / 3.0, c0 + 2.0 * c1 / 3.0 + c2 / 3.0, c0 + c1 + c2 + c3};
  lo = std::min({b[0], b[1], b[2], b[3]});
  hi = std::max({b[0], b[1], b[2], b[3]});
}

// Segment coefficients from four spheres by a spline's basis (rows: powers of u; columns: spheres).
void basis_segment(const double basis[4][4], const Vec3* c, const double* r, SweepSegment& seg) {
  seg.degree = 3;
  for (int k = 0; k < 4; k++) {
    seg.c[k] = Vec3(0.0), seg.r[k] = 0.0;
    for (int j = 0; j < 4; j++) seg.c[k] += basis[k][j] * c[j], seg.r[k] += basis[k][j] * r[j];
  }
}

}  // namespace

PreparedSweep prepare_sweep(const SphereSweep& s) {
  // Catmull-Rom through spheres 1 .. N-2, and the uniform cubic B-spline, in powers of u.
  static constexpr double kCatmullRom[4][4] = {{0, 1, 0, 0}, {-0.5, 0, 0.5, 0}, {1, -2.5, 2, -0.5}, {-0.5, 1.5, -1.5, 0.5}};
  static constexpr double kBSpline[4][4] = {{1.0 / 6, 4.0 / 6, 1.0 / 6, 0},
                                            {-3.0 / 6, 0, 3.0 / 6, 0},
                                            {3.0 / 6, -6.0 / 6, 3.0 / 6, 0},
                                            {-1.0 / 6, 3.0 / 6, -3.0 / 6, 1.0 / 6}};
  PreparedSweep out;
  out.tolerance = s.tolerance;
  const int n = int(std::min(s.centers.size(), s.radii.size()));
  for (int i = 0; i < n; i++) {
    const double pad = (s.spline == SweepSpline::cubic ? 2.0 : 1.0) * s.radii[i];
    out.pov_box = merge(out.pov_box, Aabb{s.centers[i] - Vec3(pad), s.centers[i] + Vec3(pad)});
  }
  const int count = s.spline == SweepSpline::linear ? n - 1 : n - 3;
  for (int i = 0; i < count; i++) {
    SweepSegment seg;
    switch (s.spline) {
      case SweepSpline::linear:
        seg.degree = 1;
        seg.c[0] = s.centers[i], seg.c[1] = s.centers[i + 1] - s.centers[i];
        seg.r[0] = s.radii[i], seg.r[1] = s.radii[i + 1] - s.radii[i];
        break;
      case SweepSpline::b_spline: basis_segment(kBSpline, &s.centers[i], &s.radii[i], seg); break;
      case SweepSpline::cubic: basis_segment(kCatmullRom, &s.centers[i], &s.radii[i], seg); break;
    }
    for (int axis = 0; axis < 3; axis++) {
      double lo = kInfinity, hi = -kInfinity;
      for (double sign : {-1.0, 1.0}) {
        double a, b;
        auto k = [&](int j) { return j <= seg.degree ? seg.c[j][axis] + sign * seg.r[j] : 0.0; };
        bernstein_bounds(k(0), k(1), k(2), k(3), a, b);
        lo = std::min(lo, a), hi = std::max(hi, b);
      }
      seg.box.lo[axis] = lo, seg.box.hi[axis] = hi;
    }
    const Vec3 c0 = centre_at(seg, 0.0), c1 = centre_at(seg, 1.0);
    seg.hole = glm::length(c1 - c0) < std::abs(radius_at(seg, 0.0)) + std::abs(radius_at(seg, 1.0));
    out.box = merge(out.box, seg.box);
    out.segments.push_back(seg);
  }
  return out;
}

Prepared<PreparedSweep> prepare(const SphereSweep& s, const Transform& world, PrepareContext&) {
  // POV-Ray moves the spheres themselves under rotations, uniform scales and translations.
  const double k = similarity_scale(world);
  if (!(k > 0.0)) return {prepare_sweep(s), false};
  SphereSweep moved = s;
  for (Vec3& c : moved.centers) c = apply_point(world.m, c);
  for (double& r : moved.radii) r *= k;
  return {prepare_sweep(moved), true};
}

SolidRules solid_rules(const PreparedSweep&) { return {}; }
Aabb bounds(const PreparedSweep& s) { return s.box; }
Aabb culling_bounds(const PreparedSweep& s) { return s.pov_box; }

bool inside(const Vec3& p, const PreparedSweep& s) {
  // POV-Ray's test: some sphere of some segment has the point on its surface, i.e. f(u) = 0 for
  // a u in [0, 1]: f's smallest value there is <= 0 and its largest >= 0.
  for (const SweepSegment& seg : s.segments) {
    if (glm::any(glm::lessThan(p, seg.box.lo)) || glm::any(glm::greaterThan(p, seg.box.hi))) continue;
    double lo, hi;
    point_range(seg, p, lo, hi);
    if (lo <= 0.0 && hi >= 0.0) return true;
  }
  return false;
}

void line_crossings(const Ray& ray, const PreparedSweep& s, double, double, CrossingList& out) {
  out.starts_inside = false;
  out.items.clear();
  const double speed = glm::length(ray.dir);
  if (!(speed > 0.0)) return;
  const LineOf l{ray.origin, ray.dir / speed};
  if (!line_meets(l.o, l.d, s.box)) return;
  for (const SweepSegment& seg : s.segments) segment_events(seg, l, out.items);
  std::sort(out.items.begin(), out.items.end(), [](const Crossing& a, const Crossing& b) { return a.t < b.t; });
  // Count the segments holding the line (their spheres; and their spheres outside their holes,
  // which is POV-Ray's inside): the union's surface is where the first count leaves zero or
  // returns to it, and the inside changes where the second does.
  int held = 0, inside_count = 0;
  size_t kept = 0;
  for (const Crossing& e : out.items) {
    const int du = e.face / 3 - 1, dr = e.face % 3 - 1;
    const bool held_before = held > 0, in_before = inside_count > 0;
    held += du, inside_count += dr;
    Crossing c = e;
    c.face = 0;
    c.t = e.t / speed;
    c.visible = (held > 0) != held_before && c.t > s.tolerance;
    c.toggles = (inside_count > 0) != in_before;
    if (c.toggles || c.visible) out.items[kept++] = c;
  }
  out.items.resize(kept);
}

}  // namespace solidray

// The superellipsoid: F(p) = ((|x|^a + |y|^a)^(b/a) + |z|^b)^(1/b) <= 1 with a = 2/e, b = 2/n,
// POV-Ray's function (it is 1 on the same surface as the textbook form and grows like a norm).
// POV-Ray searches the ray between the points where it crosses the planes that cut the solid
// into pieces (x = 0, x = ±y, ...), with a secant and bisection search where the sign changes
// and a Newton probe where it does not. Here the same pieces are searched with the shape's
// structure in mind: for e, n <= 2 F is convex, so along a line F - 1 has one minimum and at most
// two roots, bracketed exactly; for e, n >= 2 F is concave within each piece; other exponents
// get each piece cut in four and both kinds of probe.
#include "geometry/primitives.h"
#include "geometry/roots.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// POV-Ray's inside tolerance (the surface counts as inside).
constexpr double kPovEpsilon = 1e-10;
// POV-Ray's box of a superellipsoid: the unit cube padded by 1e-4.
constexpr double kPovBox = 1.0001;
// The cube the search runs in: the solid lies in the unit cube, where F >= max(|x|, |y|, |z|).
constexpr double kSearchBox = 1.0 + 1e-6;
// Where a slope is taken near the end of a piece, as a share of the piece (the planes between
// pieces are where F's derivatives may be infinite).
constexpr double kSlopeInset = 1e-7;
// Pieces of a shape that is neither convex nor concave per piece are cut in this many.
constexpr int kMixedCuts = 4;

struct Shape {
  double a = 2.0, b = 2.0;  // 2/e and 2/n
  int ia = 2, ib = 2;       // a and b when they are whole numbers (up to 64), else 0
  bool same = true;         // a == b: no power of the x-y sum is needed
  bool convex = true;       // e, n <= 2: F is convex everywhere
  bool concave = false;     // e, n >= 2: F is concave within each piece
};

int whole(double p) { return p >= 1.0 && p <= 64.0 && p == std::floor(p) ? int(p) : 0; }

Shape shape_of(const Superellipsoid& s) {
  Shape sh;
  sh.a = 2.0 / s.e, sh.b = 2.0 / s.n;
  sh.ia = whole(sh.a), sh.ib = whole(sh.b);
  sh.same = sh.a == sh.b;
  sh.convex = sh.a >= 1.0 && sh.b >= 1.0;
  sh.concave = sh.a <= 1.0 && sh.b <= 1.0 && !sh.convex;
  return sh;
}

// x^p for x >= 0: by squaring for whole p (n), a square root for p = 1/2, else pow.
double power(double x, double p, int n) {
  if (n > 0) {
    double r = 1.0, base = x;
    for (; n > 0; n >>= 1, base *= base)
      if (n & 1) r *= base;
    return r;
  }
  if (p == 0.5) return std::sqrt(x);
  return std::pow(x, p);
}

// (x^p + y^p)^(1/p) for x, y >= 0, scaled by the larger so that large p neither overflows nor
// loses the smaller term.
double pnorm(double x, double y, double p) {
  const double hi = std::max(x, y), lo = std::min(x, y);
  if (hi == 0.0) return 0.0;
  const double r = lo / hi;
  if (p == 2.0) return hi * std::sqrt(1.0 + r * r);
  if (p == 1.0) return hi + lo;
  return hi * std::pow(1.0 + std::pow(r, p), 1.0 / p);
}

double sign(double v) { return v < 0.0 ? -1.0 : 1.0; }

// POV-Ray's function F(p) - 1, whose sign its inside test takes (with its tolerance).
double pov_value(const Shape& sh, const Vec3& p) {
  return pnorm(pnorm(std::abs(p.x), std::abs(p.y), sh.a), std::abs(p.z), sh.b) - 1.0;
}

// G(p) = (|x|^a + |y|^a)^(b/a) + |z|^b - 1 = F^b - 1: the same surface and sign, convex or
// concave where F is, and cheap (no power at all when a = b is whole). Within the search cube
// the coordinates are below 1 + 1e-6, so the powers neither overflow nor lose the surface.
// The gradient, when asked, is G's (along F's); a zero coordinate gets a zero component (the
// gradient of an edge of a star-shaped solid, as POV-Ray's normal has it).
double value(const Shape& sh, const Vec3& p, Vec3* gradient) {
  const double x = std::abs(p.x), y = std::abs(p.y), z = std::abs(p.z);
  const double X = power(x, sh.a, sh.ia), Y = power(y, sh.a, sh.ia), Z = power(z, sh.b, sh.ib);
  const double sum = X + Y;
  const double A = sh.same ? sum : sum > 0.0 ? std::pow(sum, sh.b / sh.a) : 0.0;  // (|x|^a + |y|^a)^(b/a)
  if (gradient) {
    // d/dx |x|^a = a |x|^a / |x|; d/dS S^(b/a) = (b/a) S^(b/a) / S.
    const double k = sh.same ? sh.a : sum > 0.0 ? sh.b * A / sum : 0.0;
    gradient->x = x > 0.0 ? sign(p.x) * k * X / x : 0.0;
    gradient->y = y > 0.0 ? sign(p.y) * k * Y / y : 0.0;
    gradient->z = z > 0.0 ? sign(p.z) * sh.b * Z / z : 0.0;
    if (*gradient == Vec3(0.0)) *gradient = Vec3(0.0, 1.0, 0.0);
  }
  return A + Z - 1.0;
}

// The function along a unit-speed line o + s u.
struct LineFunction {
  const Shape& sh;
  Vec3 o, u;
  double operator()(double s) const { return value(sh, o + s * u, nullptr); }
  double operator()(double s, double& slope) const {
    Vec3 g;
    const double v = value(sh, o + s * u, &g);
    slope = glm::dot(g, u);
    return v;
  }
};

// The line's parameters inside the search cube, or false.
bool cube_span(const Vec3& o, const Vec3& u, double& lo, double& hi) {
  lo = -kInfinity, hi = kInfinity;
  for (int axis = 0; axis < 3; axis++) {
    if (u[axis] == 0.0) {
      if (std::abs(o[axis]) > kSearchBox) return false;
      continue;
    }
    double a = (-kSearchBox - o[axis]) / u[axis], b = (kSearchBox - o[axis]) / u[axis];
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a), hi = std::min(hi, b);
  }
  return lo < hi;
}

// The ends of the pieces along the line within [lo, hi]: where it crosses the planes x = 0,
// y = 0, z = 0, x = ±y, x = ±z and y = ±z (POV-Ray's own nine), sorted, with lo and hi.
int piece_ends(const Vec3& o, const Vec3& u, double lo, double hi, double* out) {
  static constexpr double kPlanes[9][3] = {{1, 1, 0}, {1, -1, 0}, {1, 0, 1}, {1, 0, -1}, {0, 1, 1},
                                           {0, 1, -1}, {1, 0, 0},  {0, 1, 0}, {0, 0, 1}};
  int n = 0;
  out[n++] = lo;
  for (const auto& pl : kPlanes) {
    const Vec3 nrm(pl[0], pl[1], pl[2]);
    const double d = glm::dot(nrm, u);
    if (d == 0.0) continue;
    const double s = -glm::dot(nrm, o) / d;
    if (s > lo && s < hi) out[n++] = s;
  }
  out[n++] = hi;
  for (int i = 1; i < n; i++)  // insertion sort of a handful
    for (int j = i; j > 0 && out[j] < out[j - 1]; j--) std::swap(out[j], out[j - 1]);
  return n;
}

// The extreme of f inside (a, b) where f has the sign of `outside` (f > 0) at both ends, found
// by bisecting on the slope: a point where f takes the other sign, or none. With `convex_here`
// (f convex, or concave when !outside) the tangent proves there is none early.
std::optional<double> find_opposite(const LineFunction& f, double a, double b, bool outside, bool convex_here) {
  double mid = 0.5 * (a + b);
  for (int i = 0; i < 200; i++) {
    double slope = 0.0;
    const double v = f(mid, slope);
    if ((v < 0.0) == outside) return mid;
    const double toward = outside ? slope : -slope;  // > 0: the extreme lies before mid
    if (convex_here) {
      const double end = toward > 0.0 ? a : b;
      const double tangent = v + slope * (end - mid);
      if ((tangent > 0.0) == outside && tangent != 0.0) return std::nullopt;
    }
    if (toward > 0.0) b = mid;
    else a = mid;
    const double next = 0.5 * (a + b);
    if (next == mid) return std::nullopt;
    mid = next;
  }
  return std::nullopt;
}

// Where the crossings go, in ascending order: all of them into a list, or only the first one
// in the window (t_lo, t_hi), after which the search stops.
// With `any`, some crossing in the window will do (shadow rays ask only whether there is one):
// a bracket wholly inside the window then answers without its root being polished.
struct Sink {
  std::vector<Crossing>* list = nullptr;
  double t_lo = -kInfinity, t_hi = kInfinity;
  bool any = false;
  std::optional<Crossing> first;
};

void add_root(const LineFunction& f, double a, double b, bool neg_a, double speed, Sink& sink) {
  // Without a list only the window matters: a bracket wholly outside it holds no wanted root.
  if (!sink.list && (b / speed <= sink.t_lo || a / speed >= sink.t_hi)) return;
  if (sink.any && a / speed > sink.t_lo && b / speed < sink.t_hi) {
    Crossing c;
    c.t = 0.5 * (a + b) / speed;
    c.normal = Vec3(0.0, 1.0, 0.0);
    sink.first = c;
    return;
  }
  const double s = bracketed_root(f, a, b, neg_a);
  Vec3 g;
  value(f.sh, f.o + s * f.u, &g);
  Crossing c;
  c.t = s / speed;
  c.normal = g;
  if (sink.list) sink.list->push_back(c);
  else if (c.t > sink.t_lo && c.t < sink.t_hi) sink.first = c;
}

// The roots in one piece [a, b] with values fa, fb: where the sign changes, or a pair around an
// extreme that dips across zero (which only the piece's shape can tell).
void piece_roots(const LineFunction& f, double a, double b, double fa, double fb, double speed, Sink& sink) {
  if ((fa < 0.0) != (fb < 0.0)) {
    add_root(f, a, b, fa < 0.0, speed, sink);
    return;
  }
  const bool outside = fa >= 0.0;
  // A convex F dips below zero between two outside points only; a concave one rises above zero
  // between two inside points only.
  if (outside ? f.sh.concave : f.sh.convex) return;
  if (!sink.list && (b / speed <= sink.t_lo || a / speed >= sink.t_hi)) return;
  const double inset = kSlopeInset * (b - a);
  double sa = 0.0, sb = 0.0;
  f(a + inset, sa);
  f(b - inset, sb);
  const bool extreme = outside ? (sa < 0.0 && sb > 0.0) : (sa > 0.0 && sb < 0.0);
  if (!extreme) return;
  const auto m = find_opposite(f, a, b, outside, outside ? f.sh.convex : f.sh.concave);
  if (!m) return;
  add_root(f, a, *m, !outside, speed, sink);
  if (!sink.first) add_root(f, *m, b, outside, speed, sink);
}

// Every crossing of the line, in ascending order, into the sink (until it has what it wants).
void find_crossings(const Ray& ray, const Superellipsoid& s, Sink& sink) {
  const double speed = glm::length(ray.dir);
  if (!(speed > 0.0)) return;
  const Shape sh = shape_of(s);
  const LineFunction f{sh, ray.origin, ray.dir / speed};
  double lo, hi;
  if (!cube_span(f.o, f.u, lo, hi)) return;
  double ends[11];
  int n = piece_ends(f.o, f.u, lo, hi, ends);
  double at[11 * kMixedCuts];
  int m = 0;
  for (int i = 0; i < n; i++) {
    at[m++] = ends[i];
    if (sh.convex || sh.concave || i + 1 == n) continue;
    for (int k = 1; k < kMixedCuts; k++) at[m++] = ends[i] + (ends[i + 1] - ends[i]) * k / kMixedCuts;
  }
  double v[11 * kMixedCuts];
  int lowest = 0;
  for (int i = 0; i < m; i++) {
    v[i] = f(at[i]);
    if (v[i] < v[lowest]) lowest = i;
  }
  if (sh.convex) {
    // Convex: one minimum, at most two roots. Where a sample is inside they are where the sign
    // changes; else the minimum lies between the neighbours of the lowest sample.
    if (v[lowest] < 0.0) {
      for (int i = 0; i + 1 < m && !sink.first; i++)
        if ((v[i] < 0.0) != (v[i + 1] < 0.0)) add_root(f, at[i], at[i + 1], v[i] < 0.0, speed, sink);
      return;
    }
    const int a = std::max(lowest - 1, 0), b = std::min(lowest + 1, m - 1);
    if (!sink.list && (at[b] / speed <= sink.t_lo || at[a] / speed >= sink.t_hi)) return;
    const auto dip = find_opposite(f, at[a], at[b], true, true);
    if (dip) {
      add_root(f, at[a], *dip, false, speed, sink);
      if (!sink.first) add_root(f, *dip, at[b], true, speed, sink);
    }
    return;
  }
  for (int i = 0; i + 1 < m && !sink.first; i++) piece_roots(f, at[i], at[i + 1], v[i], v[i + 1], speed, sink);
}

}  // namespace

Prepared<Superellipsoid> prepare(const Superellipsoid& s, const Transform&, PrepareContext&) { return {s, false}; }
SolidRules solid_rules(const Superellipsoid&) { return {.surface_inside = true}; }
Aabb bounds(const Superellipsoid&) { return {Vec3(-kPovBox), Vec3(kPovBox)}; }
bool inside(const Vec3& p, const Superellipsoid& s) { return pov_value(shape_of(s), p) < kPovEpsilon; }

void line_crossings(const Ray& ray, const Superellipsoid& s, double, double, CrossingList& out) {
  out.starts_inside = false;
  out.items.clear();
  Sink sink;
  sink.list = &out.items;
  find_crossings(ray, s, sink);
}

std::optional<Crossing> first_crossing(const Ray& ray, const Superellipsoid& s, double t_lo, double t_hi,
                                       bool any_hit) {
  Sink sink;
  sink.t_lo = t_lo, sink.t_hi = t_hi, sink.any = any_hit;
  find_crossings(ray, s, sink);
  return sink.first;
}

}  // namespace solidray

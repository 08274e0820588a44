#include "geometry/polynomial.h"

#include "geometry/primitives.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace solidray {
namespace {

// Newton/bisection iterations when polishing a root; bisection alone converges in ~60.
constexpr int kRootIterations = 80;
// The margin of surely_one_sign relative to sum |c_i| max(|lo|, |hi|)^i: above the rounding of a
// Taylor shift and of Horner's rule at degree 15 (~n^2 epsilon) by a factor of a hundred.
constexpr double kOneSignRel = 1e-11;

// The value, the derivative and a bound on the rounding error of the value at x, in one Horner
// pass (the error of Horner's rule is below 2n eps sum |c_i| |x|^i).
void eval_with_slope(const Poly& p, double x, double& value, double& slope, double& error) {
  const double ax = std::abs(x);
  double v = p.c[p.degree], d = 0.0, e = std::abs(v);
  for (int i = p.degree - 1; i >= 0; i--) {
    d = d * x + v;
    v = v * x + p.c[i];
    e = e * ax + std::abs(p.c[i]);
  }
  value = v;
  slope = d;
  error = 2.0 * p.degree * std::numeric_limits<double>::epsilon() * e;
}


// The root of p in (lo, hi) where p(lo) = flo and p(hi) have opposite signs: Newton steps kept
// inside a shrinking bracket, falling back to bisection (never leaves the bracket, so never
// diverges). Starts from the secant point, which a monotone piece makes a good first guess, and
// stops where the value is lost in rounding: no point nearer the root can be told apart.
double polish_root(const Poly& p, double lo, double hi, double flo, double fhi) {
  double x = lo - flo * (hi - lo) / (fhi - flo);
  if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
  for (int i = 0; i < kRootIterations; i++) {
    double fx, d, err;
    eval_with_slope(p, x, fx, d, err);
    if (std::abs(fx) <= err) return x;
    if ((fx < 0.0) == (flo < 0.0)) lo = x, flo = fx;
    else hi = x;
    double next = d != 0.0 ? x - fx / d : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == x || hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * std::abs(x)) return next;
    x = next;
  }
  return x;
}

// The real roots of a cubic in (lo, hi), ascending, in closed form (the trigonometric form for
// three real roots, Cardano's for one): accurate to about 1e-12 relative, plenty for the
// breakpoints of a quartic, whose own roots are polished.
int cubic_roots(const Poly& p, double lo, double hi, double* out) {
  const double a = p.c[2] / p.c[3], b = p.c[1] / p.c[3], c = p.c[0] / p.c[3];
  const double q = (a * a - 3.0 * b) / 9.0, r = (2.0 * a * a * a - 9.0 * a * b + 27.0 * c) / 54.0;
  const double q3 = q * q * q;
  double roots[3];
  int n = 0;
  if (r * r < q3) {
    const double theta = std::acos(std::clamp(r / std::sqrt(q3), -1.0, 1.0));
    const double m = -2.0 * std::sqrt(q);
    roots[n++] = m * std::cos(theta / 3.0) - a / 3.0;
    roots[n++] = m * std::cos((theta + 2.0 * kPi) / 3.0) - a / 3.0;
    roots[n++] = m * std::cos((theta - 2.0 * kPi) / 3.0) - a / 3.0;
    std::sort(roots, roots + 3);
  } else {
    const double big = -std::copysign(std::cbrt(std::abs(r) + std::sqrt(r * r - q3)), r);
    roots[n++] = big + (big != 0.0 ? q / big : 0.0) - a / 3.0;
  }
  int count = 0;
  for (int i = 0; i < n; i++)
    if (roots[i] > lo && roots[i] < hi && (count == 0 || roots[i] != out[count - 1])) out[count++] = roots[i];
  return count;
}

// True when p surely keeps one strict sign over [lo, hi] (finite), with that sign in `negative`:
// the Bernstein coefficients of p over the interval (whose hull holds its graph) all exceed, in
// magnitude and with one sign, a bound far above the rounding of their computation and of any
// Horner value there. Then no breakpoint value can change sign either, so sign_changes would
// find no root: this only answers the same sooner (a narrow window, a clipped piece).
bool surely_one_sign(const Poly& p, double lo, double hi, bool& negative) {
  const int n = p.degree;
  const double w = hi - lo, reach = std::max(std::abs(lo), std::abs(hi));
  double q[kMaxPolyDegree + 1], size = 0.0, power = 1.0;
  for (int i = 0; i <= n; i++) {
    q[i] = p.c[i];
    size += std::abs(p.c[i]) * power;
    power *= reach;
  }
  // Taylor shift to lo (q(u) = p(lo + u)), then scale to the unit interval.
  for (int k = 0; k < n; k++)
    for (int i = n - 1; i >= k; i--) q[i] += lo * q[i + 1];
  double scale = 1.0;
  for (int i = 0; i <= n; i++, scale *= w) q[i] *= scale;
  const double tol = kOneSignRel * size;
  bool all_positive = true, all_negative = true;
  for (int k = 0; k <= n && (all_positive || all_negative); k++) {
    double b = 0.0, ratio = 1.0;  // ratio = C(k, i) / C(n, i)
    for (int i = 0; i <= k; i++) {
      b += ratio * q[i];
      if (i < k) ratio *= double(k - i) / double(n - i);
    }
    all_positive = all_positive && b > tol;
    all_negative = all_negative && b < -tol;
  }
  negative = all_negative;
  return all_positive || all_negative;
}

// Sign changes of a quadratic from its closed-form roots (two distinct ones change the sign).
SignChanges quadratic_sign_changes(const Poly& p, double lo, double hi, double* out) {
  SignChanges s;
  double r[2];
  const int n = solve_quadratic(p.c[2], p.c[1], p.c[0], r);
  if (n == 2 && r[0] != r[1])
    for (int i = 0; i < 2; i++)
      if (r[i] > lo && r[i] < hi) out[s.count++] = r[i];
  // The sign just after lo: the value halfway to the first root (or to hi).
  const double m = 0.5 * (lo + (s.count > 0 ? out[0] : hi));
  s.starts_negative = eval(p, m) < 0.0;
  return s;
}

// POV-Ray's inside tolerance of polynomial solids: a point is inside where the value is below it.
constexpr double kPolynomialInsideTolerance = 1e-4;
// A coefficient of the polynomial along a ray within this many times order * epsilon of the sum
// of the magnitudes of its terms is rounding noise (Horner's error bound, with room to spare).
constexpr double kNoiseFactor = 8.0;

// A polynomial in s being built by Horner steps; degree -1 is the zero polynomial.
struct Acc {
  double c[kMaxPolyDegree + 1];
  int degree = -1;
};

// p <- p (a + b s) + q.
void times_linear_plus(Acc& p, double a, double b, const Acc& q) {
  if (p.degree >= 0) {
    p.c[p.degree + 1] = b * p.c[p.degree];
    for (int k = p.degree; k >= 1; k--) p.c[k] = a * p.c[k] + b * p.c[k - 1];
    p.c[0] *= a;
    p.degree++;
  }
  for (int k = p.degree + 1; k <= q.degree; k++) p.c[k] = 0.0;
  for (int k = 0; k <= q.degree; k++) p.c[k] += q.c[k];
  p.degree = std::max(p.degree, q.degree);
}

// p <- p (a + b s) + constant.
void times_linear_plus(Acc& p, double a, double b, double constant) {
  if (p.degree < 0) {
    p.c[0] = constant;
    p.degree = 0;
    return;
  }
  p.c[p.degree + 1] = b * p.c[p.degree];
  for (int k = p.degree; k >= 1; k--) p.c[k] = a * p.c[k] + b * p.c[k - 1];
  p.c[0] = a * p.c[0] + constant;
  p.degree++;
}

// The polynomial along the line o + s d: x, y and z replaced by o + s d in the nested Horner
// scheme the coefficient order follows (i, then j, then k descending), in polynomial arithmetic.
// With `magnitudes`, the same with every coefficient and coordinate taken by absolute value: a
// bound on the size of the terms each coefficient sums, which scales its rounding error.
Acc substitute(const PreparedPolynomial& poly, Vec3 o, Vec3 d, bool magnitudes) {
  if (magnitudes) o = glm::abs(o), d = glm::abs(d);
  const int n = poly.order;
  Acc q;
  int index = 0, column = 0;
  for (int i = n; i >= 0; i--) {
    Acc s;
    for (int j = n - i; j >= 0; j--) {
      const int m = n - i - j;  // the column holds z^m .. z^0
      const int top = poly.column_top[column++];
      Acc r;
      for (int k = top; k >= 0; k--) {
        const double c = poly.coeffs[index + (m - k)];
        times_linear_plus(r, o.z, d.z, magnitudes ? std::abs(c) : c);
      }
      index += m + 1;
      times_linear_plus(s, o.y, d.y, r);
    }
    times_linear_plus(q, o.x, d.x, s);
  }
  return q;
}

// The sum of the magnitudes of the full-order terms at direction d, which the leading coefficient
// of the polynomial along the line sums: sum |c_ijk| |dx|^i |dy|^j |dz|^k over i + j + k = order
// (the first coefficient of every column).
double top_size(const PreparedPolynomial& poly, const Vec3& d) {
  const int n = poly.order;
  double px[kMaxPolyDegree + 1], py[kMaxPolyDegree + 1], pz[kMaxPolyDegree + 1];
  px[0] = py[0] = pz[0] = 1.0;
  for (int e = 1; e <= n; e++) {
    px[e] = px[e - 1] * std::abs(d.x);
    py[e] = py[e - 1] * std::abs(d.y);
    pz[e] = pz[e - 1] * std::abs(d.z);
  }
  double size = 0.0;
  int index = 0;
  for (int i = n; i >= 0; i--)
    for (int j = n - i; j >= 0; j--) {
      const int m = n - i - j;
      size += std::abs(poly.coeffs[index]) * px[i] * py[j] * pz[m];
      index += m + 1;
    }
  return size;
}

// The polynomial along the line o + s d, without leading coefficients that are only the rounding
// noise of cancelled terms (a ray along an asymptotic direction, where the top terms cancel).
Poly along_line(const PreparedPolynomial& poly, const Vec3& o, const Vec3& d) {
  const Acc q = substitute(poly, o, d, false);
  Poly out;
  out.degree = std::max(q.degree, 0);
  for (int k = 0; k <= q.degree; k++) out.c[k] = q.c[k];
  // A leading coefficient is noise when it is small against the terms it sums. The top one sums
  // only the terms of the full order, at the direction: checked first, cheaply.
  const double noise = kNoiseFactor * poly.order * std::numeric_limits<double>::epsilon();
  if (out.degree == poly.order && std::abs(out.c[out.degree]) > noise * top_size(poly, d)) return out;
  const Acc size = substitute(poly, o, d, true);
  while (out.degree > 0 && std::abs(out.c[out.degree]) <= noise * size.c[out.degree]) out.degree--;
  return out;
}

// The sign of p beyond every root: at +inf (upper) or -inf.
bool negative_beyond_roots(const Poly& p, bool upper) {
  const bool odd = p.degree % 2 == 1;
  return (p.c[p.degree] < 0.0) != (!upper && odd);
}

}  // namespace

double eval(const Poly& p, double x) {
  double v = p.c[p.degree];
  for (int i = p.degree - 1; i >= 0; i--) v = v * x + p.c[i];
  return v;
}

Poly derivative(const Poly& p) {
  Poly d;
  d.degree = std::max(p.degree - 1, 0);
  for (int i = 1; i <= p.degree; i++) d.c[i - 1] = i * p.c[i];
  return d;
}

double root_bound(const Poly& p) {
  // Fujiwara's bound: 2 max |c_(n-k) / c_n|^(1/k), the last term halved; much tighter than
  // Cauchy's when the leading coefficient is small, which shortens the search.
  const int n = p.degree;
  double bound = 0.0;
  for (int k = 1; k <= n; k++) {
    double r = std::abs(p.c[n - k] / p.c[n]);
    if (k == n) r *= 0.5;
    if (r == 0.0) continue;
    const double root = k == 1 ? r : k == 2 ? std::sqrt(r) : k == 3 ? std::cbrt(r) : std::pow(r, 1.0 / k);
    bound = std::max(bound, root);
  }
  return 2.0 * bound * (1.0 + 1e-12) + std::numeric_limits<double>::min();
}

int solve_quadratic(double a, double b, double c, double roots[2]) {
  if (a == 0.0) {
    if (b == 0.0) return 0;
    roots[0] = -c / b;
    return 1;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return 0;
  // q has the sign of b so that no subtraction of nearly equal numbers happens.
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  if (q == 0.0) {  // b == 0 and c == 0: a double root at zero
    roots[0] = roots[1] = 0.0;
    return 2;
  }
  double r0 = q / a, r1 = c / q;
  if (r0 > r1) std::swap(r0, r1);
  roots[0] = r0;
  roots[1] = r1;
  return 2;
}

std::optional<CentredLine> centred_line(const Ray& ray, const Vec3& centre) {
  const double speed = glm::length(ray.dir);
  if (!(speed > 0.0)) return std::nullopt;
  const Vec3 d = ray.dir / speed;
  const Vec3 rel = ray.origin - centre;
  const double s0 = -glm::dot(rel, d);
  return CentredLine{speed, s0, rel + s0 * d, d};
}

SignChanges sign_changes(const Poly& p, double lo, double hi, double* out) {
  SignChanges s;
  if (p.degree == 0) {
    s.starts_negative = p.c[0] < 0.0;
    return s;
  }
  if (p.degree == 1) {
    const double r = -p.c[0] / p.c[1];
    if (r > lo && r < hi) out[s.count++] = r;
    s.starts_negative = (r > lo) == (p.c[1] > 0.0);
    return s;
  }
  if (p.degree == 2) return quadratic_sign_changes(p, lo, hi, out);
  if (std::isfinite(lo) && std::isfinite(hi) && surely_one_sign(p, lo, hi, s.starts_negative)) return s;
  // p is strictly monotone between the points where p' changes sign, so each piece between
  // consecutive breakpoints holds at most one root, bracketed by the values at its ends.
  double breaks[kMaxPolyDegree + 1];
  breaks[0] = lo;
  const Poly slope = derivative(p);
  const int nc = p.degree == 4 ? cubic_roots(slope, lo, hi, breaks + 1) : sign_changes(slope, lo, hi, breaks + 1).count;
  const int nb = nc + 2;
  breaks[nb - 1] = hi;
  double values[kMaxPolyDegree + 2] = {};  // (zeroed: the compiler cannot see nb <= degree + 1)
  for (int i = 0; i < nb; i++) values[i] = eval(p, breaks[i]);
  // The sign just after lo is that of the first non-zero breakpoint value (a strictly monotone
  // piece cannot vanish at both ends). A zero at an inner breakpoint is a root exactly there
  // (a triple root, say): it counts when the signs on either side differ. A zero at hi is left
  // out, as promised.
  int first = 0;
  while (first < nb && values[first] == 0.0) first++;
  if (first == nb) return s;  // zero at every breakpoint: only rounding noise is left
  bool negative = values[first] < 0.0;
  s.starts_negative = negative;
  int zero_at = -1;  // an inner breakpoint where p vanishes, pending the next sign
  for (int i = first + 1; i < nb; i++) {
    if (values[i] == 0.0) {
      if (i < nb - 1 && zero_at < 0) zero_at = i;
      continue;
    }
    const bool neg = values[i] < 0.0;
    if (neg != negative) {
      out[s.count++] = zero_at >= 0 ? breaks[zero_at] : polish_root(p, breaks[i - 1], breaks[i], values[i - 1], values[i]);
      negative = neg;
    }
    zero_at = -1;
  }
  return s;
}

// ---- the poly solid ------------------------------------------------------------------------------

int polynomial_term_index(int order, int xi, int yj, int zk) {
  int n = 0;
  for (int i = order; i >= 0; i--)
    for (int j = order - i; j >= 0; j--)
      for (int k = order - i - j; k >= 0; k--, n++)
        if (i == xi && j == yj && k == zk) return n;
  return -1;
}

PreparedPolynomial prepare_polynomial(const Polynomial& p) {
  PreparedPolynomial out;
  out.order = p.order;
  out.coeffs = p.coeffs;
  int index = 0;
  for (int i = p.order; i >= 0; i--)
    for (int j = p.order - i; j >= 0; j--) {
      const int m = p.order - i - j;
      int top = -1;
      for (int k = m; k >= 0 && top < 0; k--)
        if (p.coeffs[index + (m - k)] != 0.0) top = k;
      out.column_top.push_back(top);
      index += m + 1;
    }
  return out;
}

Prepared<PreparedPolynomial> prepare(const Polynomial& p, const Transform&, PrepareContext&) {
  return {prepare_polynomial(p), false};
}

// A polynomial's inside test is inclusive by its tolerance.
SolidRules solid_rules(const PreparedPolynomial&) { return {.surface_inside = true, .keeps_bounded_by = true}; }
Aabb bounds(const PreparedPolynomial&) { return {Vec3(-kInfinity), Vec3(kInfinity)}; }

double polynomial_value(const PreparedPolynomial& poly, const Vec3& p, Vec3* gradient) {
  // Nested Horner in z, y, x with the derivatives carried along (d(Q x + S) = dQ x + Q for x).
  const int n = poly.order;
  double q = 0.0, qx = 0.0, qy = 0.0, qz = 0.0;
  int index = 0, column = 0;
  for (int i = n; i >= 0; i--) {
    double s = 0.0, sy = 0.0, sz = 0.0;
    for (int j = n - i; j >= 0; j--) {
      const int m = n - i - j;
      const int top = poly.column_top[column++];
      double r = 0.0, rz = 0.0;
      for (int k = top; k >= 0; k--) {
        rz = rz * p.z + r;
        r = r * p.z + poly.coeffs[index + (m - k)];
      }
      index += m + 1;
      sy = sy * p.y + s;
      s = s * p.y + r;
      sz = sz * p.y + rz;
    }
    qx = qx * p.x + q;
    q = q * p.x + s;
    qy = qy * p.x + sy;
    qz = qz * p.x + sz;
  }
  if (gradient) *gradient = Vec3(qx, qy, qz);
  return q;
}

bool inside(const Vec3& p, const PreparedPolynomial& poly) {
  return polynomial_value(poly, p) < kPolynomialInsideTolerance;
}

void line_crossings(const Ray& ray, const PreparedPolynomial& poly, double t_lo, double t_hi, CrossingList& out) {
  out.items.clear();
  const auto line = centred_line(ray);
  if (!line) {
    out.starts_inside = inside(ray.origin, poly);
    return;
  }
  const auto [speed, s0, o, d] = *line;
  const Poly q = along_line(poly, o, d);
  if (q.degree == 0) {  // constant along the line
    out.starts_inside = q.c[0] < kPolynomialInsideTolerance;
    return;
  }
  // Only the roots within the window are wanted, and every root lies within Cauchy's bound.
  const double bound = root_bound(q);
  const double s_lo = t_lo * speed - s0, s_hi = t_hi * speed - s0;
  const double lo = std::max(s_lo, -bound), hi = std::min(s_hi, bound);
  if (!(lo < hi)) {
    out.starts_inside = s_lo >= bound ? negative_beyond_roots(q, true)
                        : s_hi <= -bound ? negative_beyond_roots(q, false)
                                         : eval(q, s_lo) < 0.0;
    return;
  }
  double roots[kMaxPolyDegree];
  const SignChanges sc = sign_changes(q, lo, hi, roots);
  out.starts_inside = sc.starts_negative;
  for (int i = 0; i < sc.count; i++) {
    Crossing c;
    // A root just inside the window must stay there after the change of variable, or the state
    // at the window's start would be toggled twice.
    c.t = std::max((s0 + roots[i]) / speed, std::nextafter(t_lo, kInfinity));
    polynomial_value(poly, ray_at(ray, c.t), &c.normal);
    out.items.push_back(c);
  }
}

}  // namespace solidray

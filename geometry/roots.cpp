#include "geometry/roots.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace solidray {
namespace {

// Newton/bisection steps when polishing one root; bisection alone needs about 60.
constexpr int kPolishIterations = 80;

bool negative(double v) { return v < 0.0; }

// The root of p in [a, b] where the sign at a is `neg_a` and the other end's is the opposite:
// Newton steps inside a shrinking bracket, bisection whenever a step would leave it.
double polish(const RootPoly& p, const RootPoly& dp, double a, double b, bool neg_a) {
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  double x = 0.5 * (a + b);
  for (int i = 0; i < kPolishIterations; i++) {
    const double fx = eval(p, x);
    if (fx == 0.0) return x;
    if (negative(fx) == neg_a) a = x;
    else b = x;
    const double d = eval(dp, x);
    double next = d != 0.0 ? x - fx / d : 0.5 * (a + b);
    if (!(next > a && next < b)) next = 0.5 * (a + b);
    const double scale = std::max(std::abs(a), std::abs(b));
    if (b - a <= 4.0 * kEps * scale || std::abs(next - x) <= 2.0 * kEps * scale) return next;
    x = next;
  }
  return x;
}

}  // namespace

RootPoly poly_sum(const RootPoly& a, const RootPoly& b) {
  RootPoly s;
  s.degree = std::max(a.degree, b.degree);
  for (int i = 0; i <= s.degree; i++) s.c[i] = (i <= a.degree ? a.c[i] : 0.0) + (i <= b.degree ? b.c[i] : 0.0);
  return s;
}

RootPoly poly_scaled(const RootPoly& a, double k) {
  RootPoly s = a;
  for (int i = 0; i <= s.degree; i++) s.c[i] *= k;
  return s;
}

RootPoly poly_product(const RootPoly& a, const RootPoly& b) {
  RootPoly m;
  m.degree = std::min(a.degree + b.degree, kMaxRootDegree);
  for (int i = 0; i <= a.degree; i++)
    for (int j = 0; j <= b.degree && i + j <= kMaxRootDegree; j++) m.c[i + j] += a.c[i] * b.c[j];
  return m;
}

void trim_degree(RootPoly& p, double rel) {
  double largest = 0.0;
  for (int i = 0; i <= p.degree; i++) largest = std::max(largest, std::abs(p.c[i]));
  while (p.degree > 0 && std::abs(p.c[p.degree]) <= rel * largest) p.degree--;
}

namespace {

// The sign-change roots of p in (lo, hi) into `roots`, and the extrema of p between them (the
// sign-change roots of p') into `extrema` (at most degree - 1 of them).
int isolate(const RootPoly& p_in, double lo, double hi, double f_lo, double f_hi, double* roots, double* extrema,
            int& n_extrema) {
  n_extrema = 0;
  if (!(lo < hi)) return 0;
  RootPoly p = p_in;
  trim_degree(p);
  if (p.degree == 0) {
    // A constant between ends that disagree: the change is at whichever end differs from it.
    if (negative(f_lo) == negative(f_hi)) return 0;
    roots[0] = negative(p.c[0]) == negative(f_lo) ? hi : lo;
    return 1;
  }
  const RootPoly dp = derivative(p);
  if (p.degree >= 2) n_extrema = sign_change_roots(dp, lo, hi, extrema);
  // Breakpoints: the ends and the extrema of p between them; p is monotone between two.
  double at[kMaxRootDegree + 1];
  double value[kMaxRootDegree + 1];
  int n = 0;
  at[n] = lo, value[n++] = f_lo;
  for (int i = 0; i < n_extrema; i++) at[n] = extrema[i], value[n++] = eval(p, extrema[i]);
  at[n] = hi, value[n++] = f_hi;
  int count = 0;
  for (int i = 0; i + 1 < n; i++)
    if (negative(value[i]) != negative(value[i + 1]))
      roots[count++] = polish(p, dp, at[i], at[i + 1], negative(value[i]));
  return count;
}

}  // namespace

int sign_change_roots(const RootPoly& p, double lo, double hi, double f_lo, double f_hi, double* out) {
  double extrema[kMaxRootDegree];
  int n_extrema = 0;
  return isolate(p, lo, hi, f_lo, f_hi, out, extrema, n_extrema);
}

int roots_and_extrema(const RootPoly& p, double lo, double hi, double* out) {
  double extrema[kMaxRootDegree];
  int n_extrema = 0;
  const int n = isolate(p, lo, hi, eval(p, lo), eval(p, hi), out, extrema, n_extrema);
  std::copy(extrema, extrema + n_extrema, out + n);
  std::inplace_merge(out, out + n, out + n + n_extrema);
  return n + n_extrema;
}

int sign_change_roots(const RootPoly& p_in, double lo, double hi, double* out) {
  RootPoly p = p_in;
  trim_degree(p);
  if (p.degree == 2 && lo < hi) {
    // A quadratic (every cubic's derivative) in closed form, without cancellation: its distinct
    // real roots are where it changes sign.
    const double a = p.c[2], b = p.c[1], c = p.c[0];
    const double disc = b * b - 4.0 * a * c;
    if (!(disc > 0.0)) return 0;
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    double r0 = q / a, r1 = q != 0.0 ? c / q : -r0;
    if (r0 > r1) std::swap(r0, r1);
    int n = 0;
    for (double r : {r0, r1})
      if (r > lo && r < hi) out[n++] = r;
    return n;
  }
  return sign_change_roots(p, lo, hi, eval(p, lo), eval(p, hi), out);
}

bool no_root_in_unit(const RootPoly& p) {
  // Bernstein coefficient k on [0, 1]: sum over i <= k of C(k, i) / C(n, i) c_i.
  const int n = p.degree;
  bool all_positive = true, all_negative = true;
  for (int k = 0; k <= n && (all_positive || all_negative); k++) {
    double b = 0.0;
    double ratio = 1.0;  // C(k, i) / C(n, i), starting at i = 0
    for (int i = 0; i <= k; i++) {
      b += ratio * p.c[i];
      if (i < k) ratio *= double(k - i) / double(n - i);
    }
    all_positive = all_positive && b > 0.0;
    all_negative = all_negative && b < 0.0;
  }
  return all_positive || all_negative;
}

void poly_range(const RootPoly& p, double lo, double hi, double& min_value, double& max_value) {
  min_value = std::min(eval(p, lo), eval(p, hi));
  max_value = std::max(eval(p, lo), eval(p, hi));
  if (p.degree < 2) return;
  double crit[kMaxRootDegree];
  const int nc = sign_change_roots(derivative(p), lo, hi, crit);
  for (int i = 0; i < nc; i++) {
    const double v = eval(p, crit[i]);
    min_value = std::min(min_value, v);
    max_value = std::max(max_value, v);
  }
}

RootPoly cubic_poly(const double c[4], double minus) {
  RootPoly p;
  p.degree = 3;
  while (p.degree > 0 && c[p.degree] == 0.0) p.degree--;
  for (int k = 0; k < 4; k++) p.c[k] = c[k];
  p.c[0] -= minus;
  return p;
}

}  // namespace solidray

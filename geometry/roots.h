// Real roots of polynomials in one variable of degree up to kMaxRootDegree, by isolation: the
// roots of the derivative cut an interval into pieces where the polynomial is monotone, and a
// piece whose ends differ in sign holds exactly one root, polished by Newton steps that never
// leave its bracket. Only roots where the sign changes are reported (a touching root is a ray
// grazing a surface, which changes nothing). Used by the solids of revolution and the sweeps.
#pragma once

#include "geometry/polynomial.h"

#include <algorithm>
#include <cmath>

namespace solidray {

// The polynomials are polynomial.h's (degree up to kMaxPolyDegree; a cubic sphere sweep's
// envelope is of degree 10), with its eval and derivative.
using RootPoly = Poly;
constexpr int kMaxRootDegree = kMaxPolyDegree;

// a + b.
RootPoly poly_sum(const RootPoly& a, const RootPoly& b);
// k a.
RootPoly poly_scaled(const RootPoly& a, double k);
// a b; the degrees must add up to at most kMaxRootDegree.
RootPoly poly_product(const RootPoly& a, const RootPoly& b);
// Lowers the degree past leading coefficients that are rounding noise: |c| <= rel * max |c_i|.
void trim_degree(RootPoly& p, double rel = 1e-14);
// The cubic c[0] + ... + c[3] w³ minus a constant, of the degree its non-zero terms give (linear
// and quadratic splines then cost what they are).
RootPoly cubic_poly(const double c[4], double minus = 0.0);

// The roots of p in (lo, hi) where p changes sign, ascending, written to out (at most p.degree).
// The signs at the ends are those of f_lo and f_hi (zero counts as positive), so that two
// polynomials meeting at a point where they are meant to be equal decide that point alike.
int sign_change_roots(const RootPoly& p, double lo, double hi, double f_lo, double f_hi, double* out);
// The same with the ends evaluated from p.
int sign_change_roots(const RootPoly& p, double lo, double hi, double* out);
// The points of (lo, hi) where p changes sign or has an extremum, ascending (at most 2 degree - 1;
// every root of p is among them, touching ones included: those are extrema).
int roots_and_extrema(const RootPoly& p, double lo, double hi, double* out);
// True when p surely has no root in [0, 1]: its Bernstein coefficients there all have one strict sign.
bool no_root_in_unit(const RootPoly& p);
// The smallest and largest value of p over [lo, hi].
void poly_range(const RootPoly& p, double lo, double hi, double& min_value, double& max_value);

// The root of a continuous function in [a, b] whose ends differ in sign (neg_a: negative at a):
// Newton steps kept inside the shrinking bracket, bisection whenever a step would leave it.
// f(x, slope) returns the value at x and sets slope to the derivative there.
template <class F>
double bracketed_root(F&& f, double a, double b, bool neg_a) {
  double x = 0.5 * (a + b);
  for (int i = 0; i < 100; i++) {
    double slope = 0.0;
    const double fx = f(x, slope);
    if (fx == 0.0) return x;
    if ((fx < 0.0) == neg_a) a = x;
    else b = x;
    double next = slope != 0.0 ? x - fx / slope : 0.5 * (a + b);
    if (!(next > a && next < b)) next = 0.5 * (a + b);
    const double scale = std::max(std::abs(a), std::abs(b));
    if (b - a <= 1e-15 * scale || next == x) return next;
    x = next;
  }
  return x;
}

}  // namespace solidray

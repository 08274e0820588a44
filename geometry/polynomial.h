// Real polynomials of one variable (up to degree 15, the highest order of POV-Ray's poly) and
// their real roots, for the solids whose surface along a ray is a polynomial's zero set: torus,
// poly/cubic/quartic/polynomial, blob. The roots are isolated between the roots of the
// derivative (where the polynomial is monotone, each piece holds at most one), recursively, and
// polished by Newton steps kept inside a shrinking bracket, so no root is lost or invented by
// rounding the way closed-form and Sturm-sequence solvers can.
#pragma once

#include "geometry/math.h"

#include <optional>

namespace solidray {

// Highest degree handled (POV-Ray's poly goes to 15).
constexpr int kMaxPolyDegree = 15;

// c[0] + c[1] x + ... + c[degree] x^degree; the terms above `degree` are zero.
struct Poly {
  double c[kMaxPolyDegree + 1] = {};
  int degree = 0;
};

// The value at x (Horner).
double eval(const Poly& p, double x);
// The derivative.
Poly derivative(const Poly& p);

// Where a polynomial changes sign within an interval (see sign_changes).
struct SignChanges {
  int count = 0;               // roots written to the output, ascending
  bool starts_negative = false;  // the sign just after the interval's start is negative
};

// The points of (lo, hi) where p changes sign, ascending, into out (room for p.degree values),
// and p's sign just after lo. Roots of even multiplicity (tangencies) change no sign and are
// left out; a root exactly at lo counts in starts_negative, one exactly at hi is left out.
// A polynomial of degree 0 is negative or not everywhere.
SignChanges sign_changes(const Poly& p, double lo, double hi, double* out);

// A bound on the absolute value of every real root of p (degree >= 1): 1 + max |c_i / c_degree|
// (Cauchy).
double root_bound(const Poly& p);

// Real roots of a t² + b t + c in ascending order (count returned); stable for tiny a, a double
// root counted twice.
int solve_quadratic(double a, double b, double c, double roots[2]);

// A ray as a unit-speed line measured from its point closest to a centre: origin + t dir is
// centre + o + s d with s = t * speed - s0 and o ⟂ d. Solving in s keeps a polynomial's
// coefficients of the size of the object, whatever the ray origin.
struct CentredLine {
  double speed = 1.0;
  double s0 = 0.0;
  Vec3 o{0.0};  // relative to the centre
  Vec3 d{0.0, 0.0, 1.0};
};
// The line of a ray around a centre, or nothing for a zero direction.
std::optional<CentredLine> centred_line(const Ray& ray, const Vec3& centre = Vec3(0.0));

}  // namespace solidray

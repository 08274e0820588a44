// POV-Ray's spline objects, `spline { [linear_spline | quadratic_spline | cubic_spline |
// natural_spline] t, <v>, ... }`: a vector of up to five components as a function of t. Below
// geometry, so functions (`function { spline { ... } }`) evaluate them at render time too.
#pragma once

#include <array>
#include <vector>

#include "func/function.h"

namespace solidray {

// How the points are joined: POV-Ray's cubic_spline is a Catmull-Rom spline.
enum class SplineKind { linear, quadratic, cubic, natural };

// One point of a spline: its parameter, its vector and the natural spline's second derivatives.
struct SplinePoint {
  double t = 0.0;
  std::array<double, 5> v{0, 0, 0, 0, 0};
  std::array<double, 5> second{0, 0, 0, 0, 0};
};

// A spline: points sorted by t (one per t), the kind, and how many components its vectors had
// (at least 2, as POV-Ray counts them; a call gives a vector of that size).
struct Spline {
  SplineKind kind = SplineKind::linear;
  std::vector<SplinePoint> points;
  int terms = 2;
};

// Adds the point (t, v) in order of t; a point with the same t replaces the old one (POV-Ray).
void insert_point(Spline& s, double t, const std::array<double, 5>& v);

// Computes what the natural spline needs (its second derivatives); call after the last insert_point
// and after changing the kind.
void prepare_spline(Spline& s);

// The spline's vector at t (all five components). Outside the points the end points' vectors;
// the cubic (Catmull-Rom) spline holds the second and the next-to-last points beyond them.
std::array<double, 5> spline_value(const Spline& s, double t);

// A spline as the body of a function (`function { spline { ... } }`): its vector at x.
struct SplineExternal : FnExternal {
  Spline spline;
  explicit SplineExternal(Spline s) : spline(std::move(s)) {}
  void evaluate(double x, double, double, double out[5]) const override;
};

}  // namespace solidray

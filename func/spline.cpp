// POV-Ray's four spline interpolations, written from its documentation and the formulas of its
// source (splines.cpp): segment search, linear, quadratic through three points, natural cubic
// (second derivatives from the tridiagonal system with zero end curvature) and Catmull-Rom.
#include "func/spline.h"

namespace solidray {

namespace {

// The index of the first point whose t is at or after `t`: 0 at or before the first point, the
// point count at or after the last (POV-Ray's findt).
int segment_end(const std::vector<SplinePoint>& p, double t) {
  const int n = static_cast<int>(p.size());
  if (n == 0 || t <= p[0].t) return 0;
  if (t >= p[n - 1].t) return n;
  int lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    if (t > p[mid].t) lo = mid;
    else hi = mid;
  }
  return hi;
}

double linear(const std::vector<SplinePoint>& p, int i, int k, double t) {
  const double t1 = p[i].t, t2 = p[i + 1].t, v1 = p[i].v[k], v2 = p[i + 1].v[k];
  return (t - t1) * (v2 - v1) / (t2 - t1) + v1;
}

// The parabola through points i-1, i, i+1, as a t² + b t + c.
double quadratic(const std::vector<SplinePoint>& p, int i, int k, double t) {
  const double p1 = p[i - 1].t, p2 = p[i].t, p3 = p[i + 1].t;
  const double v1 = p[i - 1].v[k], v2 = p[i].v[k], v3 = p[i + 1].v[k];
  const double n = (p2 - p1) * (p3 - p1) * (p3 - p2);
  const double a = (-p2 * v1 + p3 * v1 + p1 * v2 - p3 * v2 - p1 * v3 + p2 * v3) / n;
  const double b = (p2 * p2 * v1 - p3 * p3 * v1 - p1 * p1 * v2 + p3 * p3 * v2 + p1 * p1 * v3 - p2 * p2 * v3) / n;
  const double c = (-p2 * p2 * p3 * v1 + p2 * p3 * p3 * v1 + p1 * p1 * p3 * v2 - p1 * p3 * p3 * v2 -
                    p1 * p1 * p2 * v3 + p1 * p2 * p2 * v3) / n;
  return (a * t + b) * t + c;
}

// The natural cubic on segment i..i+1 from the second derivatives at its ends.
double natural(const std::vector<SplinePoint>& p, int i, int k, double t) {
  const double h = p[i + 1].t - p[i].t, d = t - p[i].t;
  double s = p[i].second[k] / 2.0 + (d * (p[i + 1].second[k] - p[i].second[k])) / (6.0 * h);
  s = -(h / 6.0) * (p[i + 1].second[k] + 2.0 * p[i].second[k]) + (p[i + 1].v[k] - p[i].v[k]) / h + d * s;
  return p[i].v[k] + d * s;
}

// Catmull-Rom on segment i..i+1 (needs points i-1 and i+2): tangents are the means of the
// neighbouring secants, scaled to the segment.
double catmull_rom(const std::vector<SplinePoint>& p, int i, int k, double t) {
  const double dt = p[i + 1].t - p[i].t;
  const double u = (t - p[i].t) / dt;
  const double s0 = (p[i].v[k] - p[i - 1].v[k]) / (p[i].t - p[i - 1].t);
  const double s1 = (p[i + 1].v[k] - p[i].v[k]) / (p[i + 1].t - p[i].t);
  const double s2 = (p[i + 2].v[k] - p[i + 1].v[k]) / (p[i + 2].t - p[i + 1].t);
  const double m0 = (s0 + s1) / 2.0 * dt, m1 = (s2 + s1) / 2.0 * dt;
  return p[i].v[k] * (2 * u * u * u - 3 * u * u + 1) + p[i + 1].v[k] * (3 * u * u - 2 * u * u * u) +
         m0 * (u * u * u - 2 * u * u + u) + m1 * (u * u * u - u * u);
}

}  // namespace

void insert_point(Spline& s, double t, const std::array<double, 5>& v) {
  const int i = segment_end(s.points, t);
  const int n = static_cast<int>(s.points.size());
  if (n > 0 && i < n && s.points[i].t == t) {
    s.points[i].v = v;
  } else if (n > 0 && i == n && s.points[n - 1].t == t) {
    s.points[n - 1].v = v;
  } else {
    SplinePoint p;
    p.t = t;
    p.v = v;
    s.points.insert(s.points.begin() + i, p);
  }
}

void prepare_spline(Spline& s) {
  const int n = static_cast<int>(s.points.size());
  for (SplinePoint& p : s.points) p.second = {0, 0, 0, 0, 0};
  if (s.kind != SplineKind::natural || n < 3) return;
  std::vector<double> h(n), b(n), u(n), w(n);
  for (int k = 0; k < 5; k++) {
    for (int i = 0; i <= n - 2; i++) {
      h[i] = s.points[i + 1].t - s.points[i].t;
      b[i] = (s.points[i + 1].v[k] - s.points[i].v[k]) / h[i];
    }
    u[1] = 2 * (h[0] + h[1]);
    w[1] = 6 * (b[1] - b[0]);
    for (int i = 2; i <= n - 2; i++) {
      u[i] = 2 * (h[i] + h[i - 1]) - (h[i - 1] * h[i - 1]) / u[i - 1];
      w[i] = 6 * (b[i] - b[i - 1]) - (h[i - 1] * w[i - 1]) / u[i - 1];
    }
    s.points[n - 1].second[k] = 0;
    for (int i = n - 2; i > 0; i--) s.points[i].second[k] = (w[i] - h[i] * s.points[i + 1].second[k]) / u[i];
    s.points[0].second[k] = 0;
  }
}

std::array<double, 5> spline_value(const Spline& s, double t) {
  const std::vector<SplinePoint>& p = s.points;
  std::array<double, 5> out{0, 0, 0, 0, 0};
  if (p.empty()) return out;
  const int last = static_cast<int>(p.size()) - 1;
  if (last == 0) return p[0].v;
  const int i = segment_end(p, t);
  for (int k = 0; k < 5; k++) {
    switch (s.kind) {
      case SplineKind::linear:
        out[k] = i == 0 ? p[0].v[k] : i > last ? p[last].v[k] : linear(p, i - 1, k, t);
        break;
      case SplineKind::quadratic:
        if (i == 0) out[k] = p[0].v[k];
        else if (i > last) out[k] = p[last].v[k];
        else if (last == 1) out[k] = linear(p, i - 1, k, t);
        else out[k] = quadratic(p, i > 1 ? i - 1 : i, k, t);
        break;
      case SplineKind::natural:
        out[k] = i == 0 ? p[0].v[k] : i > last ? p[last].v[k] : natural(p, i - 1, k, t);
        break;
      case SplineKind::cubic:
        if (last == 1) out[k] = (p[0].v[k] + p[1].v[k]) / 2.0;
        else if (i < 2) out[k] = p[1].v[k];
        else if (i >= last) out[k] = p[last - 1].v[k];
        else out[k] = catmull_rom(p, i - 1, k, t);
        break;
    }
  }
  return out;
}

void SplineExternal::evaluate(double x, double, double, double out[5]) const {
  const std::array<double, 5> v = spline_value(spline, x);
  for (int i = 0; i < 5; i++) out[i] = v[i];
}

}  // namespace solidray

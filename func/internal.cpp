// POV-Ray's internal functions, as functions.inc declares them (`internal(N)`): the names and
// parameter counts of POV-Ray 3.7 and the formulas its documentation and source give, written
// here from those formulas. p[0..2] are x, y, z; p[3...] the extra parameters in POV-Ray's order.
#include "func/function.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace solidray {

namespace {

// Many of POV-Ray's polynomial surfaces scale by their first parameter ("field strength") and
// clip the result to [-10, 10].
double clip10(double strength, double r) { return std::min(10.0, std::max(strength * r, -10.0)); }

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

double sq(double v) { return v * v; }

// POV-Ray's "_2d" surfaces (and the algebraic cylinders) sweep a curve of the x-y plane: when `on`
// is positive the curve is turned around the y axis at distance `d` (x becomes the distance from
// the axis, less d) and then turned by `angle` degrees in that plane. x and y change in place.
void sweep_2d(double& x, double& y, double z, double on, double d, double angle) {
  if (!(on > 0)) return;
  const double s = std::sqrt(x * x + z * z) - d;
  const double a = angle * kPi / 180;
  if (a != 0) {
    x = s * std::cos(a) - y * std::sin(a);
    y = s * std::sin(a) + y * std::cos(a);
  } else {
    x = s;
  }
}

// The cross sections of POV-Ray's helices and spiral: 1 circle, 0 square, else the superellipse
// of exponent 2/section ((|u|^e + |v|^e)^(section/2)).
double section_radius(double u, double v, double section) {
  if (section == 1) return std::sqrt(u * u + v * v);
  if (section == 0) return std::max(std::fabs(u), std::fabs(v));
  const double e = 2.0 / section;
  return std::pow(std::pow(std::fabs(u), e) + std::pow(std::fabs(v), e), section * 0.5);
}

// The three Gaussian ellipsoids of f_cross_ellipsoids, f_flange_cover and f_isect_ellipsoids,
// each stretched by p[3] along two axes, with strength p[4].
void three_ellipsoids(const double* p, double out[3]) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2], e = p[3], s = p[4];
  out[0] = std::exp(-(x2 * e + y2 * e + z2) * s);
  out[1] = std::exp(-(x2 * e + y2 + z2 * e) * s);
  out[2] = std::exp(-(x2 + y2 * e + z2 * e) * s);
}

// f_algbr_cyl1..4: p[3] field strength, p[4] field limit (the result is clipped to +-p[4]),
// p[5..7] the sweep (sweep_2d).
double f_algbr_cyl1(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[5], p[6], p[7]);
  const double x2 = x * x, y2 = y * y;
  const double r = -(x2 * std::fabs(x) - x2 + y2);
  return -std::min(p[4], std::max(p[3] * r, -p[4]));
}

double f_algbr_cyl2(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[5], p[6], p[7]);
  const double x2 = x * x, y2 = y * y;
  const double r = -(2 * x2 * x2 - 3 * x2 * y + y2 - 2 * y2 * y + y2 * y2);
  return std::min(p[4], std::max(p[3] * r, -p[4]));
}

double f_algbr_cyl3(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[5], p[6], p[7]);
  const double x2 = x * x, y2 = y * y;
  const double r = -(x2 * x2 + x2 * y2 - 2 * x2 * y - x * y2 + y2);
  return std::min(p[4], std::max(p[3] * r, -p[4]));
}

double f_algbr_cyl4(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[5], p[6], p[7]);
  const double x2 = x * x, y2 = y * y;
  const double r = -(x2 * x2 + y2 * y2 + 2 * x2 * y2 + 3 * x2 * y - y2 * y);
  return std::min(p[4], std::max(p[3] * r, -p[4]));
}

double f_bicorn(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2], a = p[4];
  const double t = x2 + z2 + 2 * a * p[1] - a * a;
  return clip10(p[3], y2 * (a * a - (x2 + z2)) - t * t);
}

double f_bifolia(const double* p) {
  const double x2 = p[0] * p[0], z2 = p[2] * p[2];
  const double r = x2 + p[1] * p[1] + z2;
  return clip10(p[3], -(r * r - p[4] * (x2 + z2) * p[1]));
}

// Two spheres p[3] apart along x, of strengths p[4] and p[6] and inverse radii p[5] and p[7].
double f_blob(const double* p) {
  const double y2 = p[1] * p[1], z2 = p[2] * p[2], h = p[3] * 0.5;
  const double a = std::min(1.0, (sq(p[0] + h) + y2 + z2) * p[5] * p[5]);
  const double b = std::min(1.0, (sq(p[0] - h) + y2 + z2) * p[7] * p[7]);
  return -(p[4] * sq(1 - a) + p[6] * sq(1 - b));
}

double f_blob2(const double* p) {
  const double y2 = p[1] * p[1], z2 = p[2] * p[2];
  const double r = std::exp(-(p[0] * p[0] + y2 + z2) * p[4]) + std::exp(-(sq(p[0] - p[3]) + y2 + z2) * p[4]);
  return p[6] - r * p[5];
}

double f_boy_surface(const double* p) {
  const double x = p[0], y = p[1], z = p[2], x2 = x * x, y2 = y * y, z2 = z * z;
  const double w = 1 - z, q = x2 + y2, root2 = std::sqrt(2.0);
  const double r = p[4] * (64 * w * w * w * z2 * z - 48 * w * w * z2 * (3 * x2 + 3 * y2 + 2 * z2) +
                           12 * w * z * (27 * q * q - 24 * z2 * q + 36 * root2 * y * z * (y2 - 3 * x2) + 4 * z2 * z2) +
                           (9 * x2 + 9 * y2 - 2 * z2) * (-81 * q * q - 72 * z2 * q + 108 * root2 * x * z * (x2 - 3 * y2) + 4 * z2 * z2));
  return clip10(p[3], r);
}

double f_comma(const double* p) {
  const double y = p[1], z = p[2], s = p[3];
  const double x = (p[0] == 0 && z == 0) ? 0.0001 : p[0];
  const double th = std::atan2(z, x);
  const double r = std::sqrt(sq(x + s * 0.25) + z * z);
  const double tail = std::min(z, std::cos(th * 0.5) * s * 0.5 - std::sqrt(sq(r - s * 0.75) + y * y));
  const double head = s * 0.5 - std::sqrt(sq(x - s * 0.5) + z * z + y * y);
  return -std::max(tail, head);
}

double f_cross_ellipsoids(const double* p) {
  double e[3];
  three_ellipsoids(p, e);
  return p[6] - std::max(std::max(e[0], e[1]), e[2]) * p[5];
}

double f_crossed_trough(const double* p) { return clip10(p[3], p[0] * p[0] * p[2] * p[2] - p[1]); }

double f_cubic_saddle(const double* p) { return clip10(p[3], -(p[0] * p[0] * p[0] - p[1] * p[1] * p[1] - p[2])); }

// f_cushion and f_odd: the same quartic.
double cushion_quartic(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z = p[2], z2 = z * z;
  return z2 * x2 - z2 * z2 - 2 * z * x2 + 2 * z2 * z + x2 - z2 - sq(x2 - z) - y2 * y2 - 2 * x2 * y2 - y2 * z2 +
         2 * y2 * z + y2;
}

double f_cushion(const double* p) { return clip10(p[3], cushion_quartic(p)); }

double f_devils_curve(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  return clip10(p[3], -(x2 * x2 + 2 * x2 * z2 - 0.36 * x2 - y2 * y2 + 0.25 * y2 + z2 * z2));
}

double f_devils_curve_2d(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[6], p[7], p[8]);
  const double x2 = x * x, y2 = y * y;
  return clip10(p[3], -(x2 * (x2 - p[4] * p[4]) - y2 * (y2 - p[5] * p[5])));
}

double f_dupin_cyclid(const double* p) {
  const double x = p[0], y = p[1], x2 = x * x, y2 = y * y, z2 = p[2] * p[2];
  const double a = p[4], b = p[5], c = p[6], d = p[7], e = p[8];
  const double e2 = e * e, b2 = b * b, d2 = d * d, c2 = c * c, a2 = a * a;
  const double k1 = b2 - d2 - sq(c + a), k2 = b2 - d2 - sq(c - a);
  const double s = x2 + y2 + z2;
  const double r = -(k1 * k2 * (x2 * x2 + y2 * y2 + z2 * z2) + 2 * (k1 * k2 * (x2 * y2 + x2 * z2 + y2 * z2)) +
                     2 * e2 * ((-d2 - c2 + b2 + a2) * (2 * x * c + 2 * y * d - e2) - 4 * d * b2 * y) * s +
                     4 * e2 * e2 * (c * x + d * y) * (-e2 + d * y + c * x) + 4 * e2 * e2 * a2 * y2 + e2 * e2 * e2 * e2);
  return clip10(p[3], r);
}

double f_ellipsoid(const double* p) {
  return std::sqrt(p[0] * p[0] * p[3] * p[3] + p[1] * p[1] * p[4] * p[4] + p[2] * p[2] * p[5] * p[5]);
}

// POV-Ray's f_enneper divides integers in three places (2/3, 1/4, 8/9 and 2/9 are all 0 in its C
// source), so those terms vanish; measured the same with povray.
double f_enneper(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1];
  const double z = std::fabs(p[2]) < 0.2 ? 0.2 : p[2];
  const double z2 = p[2] * p[2];  // squared before the clamp, as POV-Ray does
  const double r = (y2 - x2) / (2 * z) + 2 * z2 / 9;
  const double r2 = (y2 - x2) / (4 * z);
  return clip10(p[3], -(r * r * r - 6 * r2 * r2));
}

double f_flange_cover(const double* p) {
  double e[3];
  three_ellipsoids(p, e);
  return p[6] - (e[0] + e[1] + e[2]) * p[5];
}

double f_folium_surface(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  return clip10(p[3], (y2 + z2) * (1 + (p[5] - 4 * p[4]) * p[0]) + x2 * (1 + p[5]));
}

double f_folium_surface_2d(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[6], p[7], p[8]);
  return clip10(p[3], -(y * y * (1 + (p[5] - 4 * p[4]) * x) + x * x * (1 + p[5])));
}

double f_glob(const double* p) {
  const double x2 = p[0] * p[0];
  return clip10(p[3], 0.5 * x2 * x2 * p[0] + 0.5 * x2 * x2 - (p[1] * p[1] + p[2] * p[2]));
}

double f_heart(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  const double s = 2 * x2 + y2 + z2 - 1;
  return clip10(p[3], -(s * s * s - 0.1 * x2 * z2 * p[2] - y2 * z2 * p[2]));
}

// A torus of major radius p[3] wound by a tube: p[4] loops, p[5] their twist, p[6] the tube's
// fatness, p[7] a threshold, p[8] the negative minor radius, p[9] the scale of the winding's
// angle, p[10] and p[12] the frequencies of its waves around the tube and the torus, p[11] their
// stretch (functions.inc's order).
double f_helical_torus(const double* p) {
  const double y = p[1], z = p[2];
  const double major = p[3], n_y = p[4], n_self = p[5], amp = p[6], base = p[7], tube = p[8];
  const double scale_th = p[9], freq = p[10], stretch = p[11], phase = p[12];
  const double dist = std::sqrt(p[0] * p[0] + z * z);
  const double x = (p[0] == 0 && z == 0) ? 0.000001 : p[0];
  const double ph = std::atan2(x, z);
  const double r = std::sqrt(sq(dist - major) + y * y);
  double th = std::fmod(ph * n_y + std::atan2(dist - major, y) * n_self, kTwoPi);
  if (th < 0) th += kTwoPi;
  double wave = std::atan2((th - kPi) * stretch, r - tube);
  wave = std::cos(wave * freq + ph * phase) * amp + base;
  const double outer = base + tube - major - dist;
  th -= kPi;
  wave -= std::min(std::sqrt(sq(r - tube) + th * th * scale_th), r + tube);
  return -std::max(outer, wave);
}

// Helices around y: p[3] of them, period p[4], tube radius p[5] around the major radius p[6],
// stretched along the helix by p[7], cross section p[8] (section_radius) turned by p[9] degrees.
double f_helix1(const double* p) {
  const double x = p[0], y = p[1], z = p[2];
  const double count = p[3], period = p[4], minor = p[5], major = p[6], shape = p[7], section = p[8];
  const double r = std::sqrt(x * x + z * z);
  const double ax = (x == 0 && z == 0) ? 0.000001 : x;
  double th = std::fmod(std::atan2(z, ax) * count + y * period * count, kTwoPi);
  if (th < 0) th += kTwoPi;
  double v = (th - kTwoPi / 2) / shape / (period * count);
  double u = r - major;
  double r2;
  if (section == 1) {
    r2 = std::sqrt(u * u + v * v);
  } else {
    if (p[9] != 0) {
      const double c = std::cos(p[9] * kTwoPi / 360), s = std::sin(p[9] * kTwoPi / 360);
      const double u2 = u * c - v * s;
      v = u * s + v * c;
      u = u2;
    }
    r2 = section_radius(u, v, section);
  }
  return -minor + std::min(major + r, r2);
}

// One helix whose tube is wider than its radius: the point turned back along the helix (period
// p[4], radius p[6]), then the cross section p[8] of radius p[5] (p[3], p[7], p[9] unused).
double f_helix2(const double* p) {
  const double a = p[1] * p[4], c = std::cos(a), s = std::sin(a);
  const double dx = p[0] - p[6] * c, dz = p[2] - p[6] * s;
  const double u = dx * c + dz * s, v = -dx * s + dz * c;
  return section_radius(u, v, p[8]) - p[5];
}

// The hexagonal tiling of f_hex_x / f_hex_y: the point folded into one cell, then the cell's
// nearest corner; `want_x` picks the coordinate POV-Ray returns.
double hex_cell(const double* p, bool want_x) {
  const double w = std::sqrt(3.0);
  double x1 = std::fabs(std::fmod(std::fabs(p[0]), w) - w / 2);
  double y1 = std::fabs(std::fmod(std::fabs(p[1]), 3.0) - 1.5);
  const double x2 = w / 2 - x1, y2 = 1.5 - y1;
  if (x1 * x1 + y1 * y1 > x2 * x2 + y2 * y2) {
    x1 = x2;
    y1 = y2;
  }
  const double th = std::atan2(y1, x1);
  if (th < kPi / 6) return want_x ? x1 : y1;
  if (want_x) return std::cos(kPi / 3) * x1 + std::sin(kPi / 3) * y1;
  return std::fabs(-std::sin(kPi / 3) * x1 + std::cos(kPi / 3) * y1);
}

double f_hex_x(const double* p) { return hex_cell(p, true); }
double f_hex_y(const double* p) { return hex_cell(p, false); }

double f_hunt_surface(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  const double s = x2 + y2 + z2 - 13, t = 3 * x2 + y2 - 4 * z2 - 12;
  return clip10(p[3], -(4 * s * s * s + 27 * t * t));
}

double f_hyperbolic_torus(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  const double a = p[4] * p[4], b = p[5] * p[5];
  return clip10(p[3], -(x2 * x2 + 2 * x2 * y2 - 2 * x2 * z2 - 2 * (a + b) * x2 + y2 * y2 - 2 * y2 * z2 +
                        2 * (a - b) * y2 + z2 * z2 + 2 * (a + b) * z2 + sq(a - b)));
}

double f_isect_ellipsoids(const double* p) {
  double e[3];
  three_ellipsoids(p, e);
  return p[6] - std::min(std::min(e[0], e[1]), e[2]) * p[5];
}

double f_kampyle_of_eudoxus(const double* p) {
  const double x2 = p[0] * p[0], a = p[4], b = p[5];
  return clip10(p[3], -((p[1] * p[1] + p[2] * p[2]) - b * b * x2 * x2 + b * b * a * a * x2));
}

// POV-Ray's source multiplies p[5]*p[5]*p[4]*p[5] here (not the p[4]^2 of the 3-D version).
double f_kampyle_of_eudoxus_2d(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[6], p[7], p[8]);
  const double x2 = x * x, b = p[5];
  return clip10(p[3], -(y * y - b * b * x2 * x2 + b * b * p[4] * b * x2));
}

double f_klein_bottle(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  const double s = x2 + y2 + z2, m = s - 2 * p[1] - 1;
  return clip10(p[3], -((s + 2 * p[1] - 1) * (m * m - 8 * z2) + 16 * p[0] * p[2] * m));
}

double f_kummer_surface_v1(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  return clip10(p[3], -(x2 * x2 + y2 * y2 + z2 * z2 - x2 - y2 - z2 - x2 * y2 - x2 * z2 - y2 * z2 + 1));
}

double f_kummer_surface_v2(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  return clip10(p[3], -(x2 * x2 + y2 * y2 + z2 * z2 + p[4] * (x2 + y2 + z2) + p[5] * (x2 * y2 + x2 * z2 + y2 * z2) +
                        p[6] * p[0] * p[1] * p[2] - 1));
}

double f_lemniscate_of_gerono(const double* p) {
  const double x2 = p[0] * p[0];
  return clip10(p[3], -(x2 * x2 - x2 + p[1] * p[1] + p[2] * p[2]));
}

double f_lemniscate_of_gerono_2d(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[6], p[7], p[8]);
  const double x2 = x * x, a = p[4], b = p[5];
  return clip10(p[3], -(y * y - b * b * a * a * x2 + b * b * x2 * x2));
}

// Threads woven along x and z: distance p[3] (x) and p[4] (z) between them, p[5] a scale of the
// distance across, p[6] the weave's amplitude, p[7] a scale of the distance in y.
double f_mesh1(const double* p) {
  const double x = p[0], y = p[1], z = p[2], dx = p[3], dz = p[4];
  const double wx = kPi / dx, wz = kPi / dz;
  // The distance from one thread: `along` folded into its period 2*step, `up` its height.
  auto thread = [&](double along, double step, double up) {
    double r = std::fmod(along, step * 2);
    if (r < 0) r += step * 2;
    r = std::fabs(r - step) * p[5];
    const double h = up * p[7];
    return -std::sqrt(h * h + r * r);
  };
  double t = thread(x, dx, y - std::cos(z * wz) * p[6]);
  t = std::max(thread(x - dx, dx, y + std::cos(z * wz) * p[6]), t);
  t = std::max(thread(z, dz, y + std::cos(x * wx) * p[6]), t);
  return -std::max(thread(z - dz, dz, y - std::cos(x * wx) * p[6]), t);
}

double f_mitre(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  return clip10(p[3], -(4 * x2 * (x2 + y2 + z2) - y2 * (1 - y2 - z2)));
}

double f_nodal_cubic(const double* p) {
  const double y = p[1], z = p[2];
  return clip10(p[3], -(y * y * y + z * z * z - 6 * y * z));
}

double f_odd(const double* p) { return clip10(p[3], cushion_quartic(p)); }

double f_ovals_of_cassini(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  const double s = x2 + y2 + z2 + p[4] * p[4];
  return clip10(p[3], -(s * s - p[6] * p[4] * p[4] * (x2 + z2) - p[5] * p[5]));
}

double f_paraboloid(const double* p) { return clip10(p[3], -(p[0] * p[0] - p[1] + p[2] * p[2])); }

double f_parabolic_torus(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z = p[2], z2 = z * z;
  const double a = p[4] * p[4], b = p[5] * p[5];
  return clip10(p[3], -(x2 * x2 + 2 * x2 * y2 - 2 * x2 * z - (a + b) * x2 + y2 * y2 - 2 * y2 * z + (a - b) * y2 + z2 +
                        (a + b) * z + sq(a - b)));
}

double f_ph(const double* p) { return std::atan2(std::sqrt(p[0] * p[0] + p[2] * p[2]), p[1]); }

double f_pillow(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  return clip10(p[3], x2 * x2 + y2 * y2 + z2 * z2 - (x2 + y2 + z2));
}

// POV-Ray negates this one's clipped value.
double f_piriform(const double* p) {
  const double x2 = p[0] * p[0];
  return -clip10(p[3], -((x2 * x2 - x2 * p[0]) + p[1] * p[1] + p[2] * p[2]));
}

double f_piriform_2d(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[7], p[8], p[9]);
  const double x2 = x * x, k = p[6] * p[6];
  return clip10(p[3], -(y * y - p[4] * k * x2 * x - p[5] * k * x2 * x2));
}

// A tube around y whose radius is the polynomial p[3] + p[4] y + ... + p[7] y^4 (at least -5).
double f_poly4(const double* p) {
  const double y = p[1], y2 = y * y;
  const double radius = std::max(-5.0, p[3] + p[4] * y + p[5] * y2 + p[6] * y2 * y + p[7] * y2 * y2);
  return -radius + std::sqrt(p[0] * p[0] + p[2] * p[2]);
}

// p[3] tubes (whole part) around y at the distance p[4] + p[5] y + ... + p[8] y^4.
double f_polytubes(const double* p) {
  const double y = p[1], y2 = y * y;
  const double d = p[4] + p[5] * y + p[6] * y2 + p[7] * y2 * y + p[8] * y2 * y2;
  const int n = static_cast<int>(p[3]);
  double r = -10000;
  for (int i = 0; i < n; i++) {
    const double a = 2 * kPi / p[3] * i;
    const double dx = p[0] - d * std::sin(a), dz = p[2] - d * std::cos(a);
    r = std::max(r, -std::sqrt(dx * dx + dz * dz));
  }
  return -r;
}

double f_quantum(const double* p) {
  const double y = p[1];
  const double x = (p[0] == 0 && p[2] == 0) ? 1e-6 : p[0];
  const double rxz = std::sqrt(x * x + p[2] * p[2]);
  const double c = std::cos(std::atan2(rxz, y));
  const double r = std::sqrt(rxz * rxz + y * y) * 2.0;
  const double t = r * r * std::exp(-r * 0.33333333) * (3.0 * c * c - 1);
  return (t * t - 12.0) * -0.1;
}

double f_quartic_paraboloid(const double* p) {
  const double x2 = p[0] * p[0], z2 = p[2] * p[2];
  return clip10(p[3], -(x2 * x2 + z2 * z2 - p[1]));
}

double f_quartic_saddle(const double* p) {
  const double x2 = p[0] * p[0], z2 = p[2] * p[2];
  return clip10(p[3], -(x2 * x2 - z2 * z2 - p[1]));
}

double f_quartic_cylinder(const double* p) {
  const double s = p[0] * p[0] + p[2] * p[2], b2 = p[5] * p[5];
  return clip10(p[3], -(s * p[1] * p[1] + b2 * s - b2 * p[4] * p[4]));
}

double f_r(const double* p) { return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]); }

// The distance to a box of half sizes p[4..6] with edges rounded by radius p[3], less the radius
// and a small 1e-6.
double f_rounded_box(const double* p) {
  const double r = p[3];
  double d[3];
  for (int i = 0; i < 3; i++) {
    const double inner = p[4 + i] - r;
    const double above = p[i] < inner ? 0.0 : p[i] - inner;
    const double below = p[i] > -inner ? 0.0 : -inner - p[i];
    d[i] = std::max(below, above);
  }
  return -r + std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - 1e-6;
}

double f_sphere(const double* p) { return -p[3] + std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]); }

double f_spikes(const double* p) {
  double e[3];
  three_ellipsoids(p, e);
  const double ball = std::exp(-(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) * p[6]) * p[7];
  return -(ball - e[0] - e[1] - e[2]) * p[5];
}

double f_spikes_2d(const double* p) {
  const double x = p[0], z = p[2];
  return -(p[3] * std::cos(p[4] * x) * std::cos(p[5] * z) * std::exp(-p[6] * (x * x + z * z)) - p[1]);
}

// A flat spiral around y: p[3] between its turns, thickness p[4], outer radius p[5], cross section
// p[8] (p[6], p[7] unused).
double f_spiral(const double* p) {
  const double y = p[1], z = p[2], step = p[3];
  const double x = (p[0] == 0 && z == 0) ? 0.000001 : p[0];
  const double turn = std::sqrt(p[0] * p[0] + z * z) + step * std::atan2(z, x) / kTwoPi;
  const double u = std::fmod(turn, step) - step * 0.5;
  double r2;
  if (p[8] == 1) {
    r2 = std::sqrt(u * u + y * y);
  } else if (p[8] != 0) {
    const double e = 2 / p[8];
    r2 = std::pow(std::pow(std::fabs(u), e) + std::pow(std::fabs(y), e), 1.0 / e);
  } else {
    r2 = std::max(std::fabs(u), std::fabs(y));
  }
  const double r = std::sqrt(x * x + y * y + z * z);
  return -std::min(p[5] - r, p[4] - std::min(r2, r));
}

double f_steiners_roman(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  return clip10(p[3], -(x2 * y2 + x2 * z2 + y2 * z2 + p[0] * p[1] * p[2]));
}

double f_strophoid(const double* p) {
  const double x = p[0], x2 = x * x, k = p[6] * p[6];
  return clip10(p[3], -((p[5] - x) * (p[1] * p[1] + p[2] * p[2]) - k * p[4] * x2 - k * x2 * x));
}

double f_strophoid_2d(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[7], p[8], p[9]);
  const double x2 = x * x, k = p[6] * p[6];
  return clip10(p[3], -((p[5] - x) * y * y - k * p[4] * x2 - k * x2 * x));
}

// 1 - ((|x|^(2/e) + |y|^(2/e))^(e/n) + |z|^(2/n))^(n/2), e = p[3] (east-west), n = p[4].
double f_superellipsoid(const double* p) {
  const double e = p[3], n = p[4];
  const double xy = std::pow(std::fabs(p[0]), 2 / e) + std::pow(std::fabs(p[1]), 2 / e);
  return 1 - std::pow(std::pow(xy, e / n) + std::pow(std::fabs(p[2]), 2 / n), n * 0.5);
}

double f_th(const double* p) { return std::atan2(p[0], p[2]); }

// Major radius p[3] around y, minor radius p[4].
double f_torus(const double* p) {
  const double rx = std::sqrt(p[0] * p[0] + p[2] * p[2]) - p[3];
  return -p[4] + std::sqrt(rx * rx + p[1] * p[1]);
}

double f_torus2(const double* p) {
  const double x2 = p[0] * p[0], y2 = p[1] * p[1], z2 = p[2] * p[2];
  const double ph = p[4] * p[4], th = p[5] * p[5];
  const double r = x2 * x2 + y2 * y2 + z2 * z2 + 2 * x2 * y2 + 2 * x2 * z2 + 2 * y2 * z2 - 2 * (ph + th) * x2 +
                   2 * (ph - th) * y2 - 2 * (ph + th) * z2 + (ph - th) * (ph - th);
  return clip10(p[3], -r);
}

double f_torus_gumdrop(const double* p) {
  const double x2 = p[0] * p[0], yz = p[1] * p[1] + p[2] * p[2];
  return clip10(p[3], -(4 * (x2 * x2 + yz * yz) + 17 * x2 * yz - 20 * (x2 + yz) + 17));
}

double f_umbrella(const double* p) { return clip10(p[3], -(p[0] * p[0] - p[1] * p[2] * p[2])); }

// f_pattern written as internal(77): POV-Ray gives 0 (a function { pattern } is its only real use,
// which the language compiles on its own).
double f_pattern(const double*) { return 0.0; }

double f_witch_of_agnesi(const double* p) {
  return clip10(p[3], -(p[4] * (p[1] - 1) + (p[0] * p[0] + p[2] * p[2]) * p[1]));
}

double f_witch_of_agnesi_2d(const double* p) {
  double x = p[0], y = p[1];
  sweep_2d(x, y, p[2], p[6], p[7], p[8]);
  return clip10(p[3], -(p[4] * p[4] * y + x * x * y - p[5]));
}

// Names and parameter counts (x, y, z included) in POV-Ray's numbering.
constexpr InternalFunction kInternals[] = {
    {"f_algbr_cyl1", 8, f_algbr_cyl1},        {"f_algbr_cyl2", 8, f_algbr_cyl2},
    {"f_algbr_cyl3", 8, f_algbr_cyl3},        {"f_algbr_cyl4", 8, f_algbr_cyl4},
    {"f_bicorn", 5, f_bicorn},            {"f_bifolia", 5, f_bifolia},
    {"f_blob", 8, f_blob},              {"f_blob2", 7, f_blob2},
    {"f_boy_surface", 5, f_boy_surface},       {"f_comma", 4, f_comma},
    {"f_cross_ellipsoids", 7, f_cross_ellipsoids},  {"f_crossed_trough", 4, f_crossed_trough},
    {"f_cubic_saddle", 4, f_cubic_saddle},      {"f_cushion", 4, f_cushion},
    {"f_devils_curve", 4, f_devils_curve},      {"f_devils_curve_2d", 9, f_devils_curve_2d},
    {"f_dupin_cyclid", 9, f_dupin_cyclid},      {"f_ellipsoid", 6, f_ellipsoid},
    {"f_enneper", 4, f_enneper},           {"f_flange_cover", 7, f_flange_cover},
    {"f_folium_surface", 6, f_folium_surface},    {"f_folium_surface_2d", 9, f_folium_surface_2d},
    {"f_glob", 4, f_glob},               {"f_heart", 4, f_heart},
    {"f_helical_torus", 13, f_helical_torus},    {"f_helix1", 10, f_helix1},
    {"f_helix2", 10, f_helix2},           {"f_hex_x", 4, f_hex_x},
    {"f_hex_y", 4, f_hex_y},             {"f_hetero_mf", 9, nullptr},
    {"f_hunt_surface", 4, f_hunt_surface},      {"f_hyperbolic_torus", 6, f_hyperbolic_torus},
    {"f_isect_ellipsoids", 7, f_isect_ellipsoids},  {"f_kampyle_of_eudoxus", 6, f_kampyle_of_eudoxus},
    {"f_kampyle_of_eudoxus_2d", 9, f_kampyle_of_eudoxus_2d}, {"f_klein_bottle", 4, f_klein_bottle},
    {"f_kummer_surface_v1", 4, f_kummer_surface_v1}, {"f_kummer_surface_v2", 7, f_kummer_surface_v2},
    {"f_lemniscate_of_gerono", 4, f_lemniscate_of_gerono}, {"f_lemniscate_of_gerono_2d", 9, f_lemniscate_of_gerono_2d},
    {"f_mesh1", 8, f_mesh1},             {"f_mitre", 4, f_mitre},
    {"f_nodal_cubic", 4, f_nodal_cubic},       {"f_odd", 4, f_odd},
    {"f_ovals_of_cassini", 7, f_ovals_of_cassini},  {"f_paraboloid", 4, f_paraboloid},
    {"f_parabolic_torus", 6, f_parabolic_torus},   {"f_ph", 3, f_ph},
    {"f_pillow", 4, f_pillow},            {"f_piriform", 4, f_piriform},
    {"f_piriform_2d", 10, f_piriform_2d},      {"f_poly4", 8, f_poly4},
    {"f_polytubes", 9, f_polytubes},         {"f_quantum", 4, f_quantum},
    {"f_quartic_paraboloid", 4, f_quartic_paraboloid}, {"f_quartic_saddle", 4, f_quartic_saddle},
    {"f_quartic_cylinder", 6, f_quartic_cylinder},  {"f_r", 3, f_r},
    {"f_ridge", 9, nullptr},             {"f_ridged_mf", 9, nullptr},
    {"f_rounded_box", 7, f_rounded_box}, {"f_sphere", 4, f_sphere},
    {"f_spikes", 8, f_spikes},            {"f_spikes_2d", 7, f_spikes_2d},
    {"f_spiral", 9, f_spiral},            {"f_steiners_roman", 4, f_steiners_roman},
    {"f_strophoid", 7, f_strophoid},         {"f_strophoid_2d", 10, f_strophoid_2d},
    {"f_superellipsoid", 5, f_superellipsoid}, {"f_th", 3, f_th},
    {"f_torus", 5, f_torus},             {"f_torus2", 6, f_torus2},
    {"f_torus_gumdrop", 4, f_torus_gumdrop},     {"f_umbrella", 4, f_umbrella},
    {"f_witch_of_agnesi", 5, f_witch_of_agnesi},   {"f_witch_of_agnesi_2d", 9, f_witch_of_agnesi_2d},
    {"f_noise3d", 3, nullptr},           {"f_pattern", 3, f_pattern},
    {"f_noise_generator", 4, nullptr},
};
static_assert(std::size(kInternals) == kInternalCount, "one row per internal function of POV-Ray 3.7");

}  // namespace

const InternalFunction* internal_function(int n) {
  if (n < 0 || n >= kInternalCount) return nullptr;
  return &kInternals[n];
}

}  // namespace solidray

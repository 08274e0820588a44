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

double f_ellipsoid(const double* p) {
  return std::sqrt(p[0] * p[0] * p[3] * p[3] + p[1] * p[1] * p[4] * p[4] + p[2] * p[2] * p[5] * p[5]);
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

// Helices around y: p[3] of them, period p[4], tube radius p[5] around the major radius p[6],
// stretched along the helix by p[7], cross section p[8] (1 circle, 2 diamond, below 1 rounded
// rectangle, 0 square) turned by p[9] degrees.
double f_helix1(const double* p) {
  const double x = p[0], y = p[1], z = p[2];
  const double count = p[3], period = p[4], minor = p[5], major = p[6], shape = p[7], section = p[8];
  const double r = std::sqrt(x * x + z * z);
  const double ax = (x == 0 && z == 0) ? 0.000001 : x;
  constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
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
    if (section != 0) {
      const double e = 2.0 / section;
      r2 = std::pow(std::pow(std::fabs(u), e) + std::pow(std::fabs(v), e), section * 0.5);
    } else {
      r2 = std::max(std::fabs(u), std::fabs(v));
    }
  }
  return -minor + std::min(major + r, r2);
}

double f_paraboloid(const double* p) { return clip10(p[3], -(p[0] * p[0] - p[1] + p[2] * p[2])); }

double f_ph(const double* p) { return std::atan2(std::sqrt(p[0] * p[0] + p[2] * p[2]), p[1]); }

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

// Names and parameter counts (x, y, z included) in POV-Ray's numbering.
constexpr InternalFunction kInternals[] = {
    {"f_algbr_cyl1", 8, nullptr},        {"f_algbr_cyl2", 8, nullptr},
    {"f_algbr_cyl3", 8, nullptr},        {"f_algbr_cyl4", 8, nullptr},
    {"f_bicorn", 5, nullptr},            {"f_bifolia", 5, nullptr},
    {"f_blob", 8, nullptr},              {"f_blob2", 7, nullptr},
    {"f_boy_surface", 5, nullptr},       {"f_comma", 4, nullptr},
    {"f_cross_ellipsoids", 7, nullptr},  {"f_crossed_trough", 4, nullptr},
    {"f_cubic_saddle", 4, nullptr},      {"f_cushion", 4, nullptr},
    {"f_devils_curve", 4, nullptr},      {"f_devils_curve_2d", 9, nullptr},
    {"f_dupin_cyclid", 9, nullptr},      {"f_ellipsoid", 6, f_ellipsoid},
    {"f_enneper", 4, nullptr},           {"f_flange_cover", 7, nullptr},
    {"f_folium_surface", 6, nullptr},    {"f_folium_surface_2d", 9, nullptr},
    {"f_glob", 4, f_glob},               {"f_heart", 4, f_heart},
    {"f_helical_torus", 13, nullptr},    {"f_helix1", 10, f_helix1},
    {"f_helix2", 10, nullptr},           {"f_hex_x", 4, nullptr},
    {"f_hex_y", 4, nullptr},             {"f_hetero_mf", 9, nullptr},
    {"f_hunt_surface", 4, nullptr},      {"f_hyperbolic_torus", 6, nullptr},
    {"f_isect_ellipsoids", 7, nullptr},  {"f_kampyle_of_eudoxus", 6, nullptr},
    {"f_kampyle_of_eudoxus_2d", 9, nullptr}, {"f_klein_bottle", 4, nullptr},
    {"f_kummer_surface_v1", 4, nullptr}, {"f_kummer_surface_v2", 7, nullptr},
    {"f_lemniscate_of_gerono", 4, nullptr}, {"f_lemniscate_of_gerono_2d", 9, nullptr},
    {"f_mesh1", 8, nullptr},             {"f_mitre", 4, nullptr},
    {"f_nodal_cubic", 4, nullptr},       {"f_odd", 4, nullptr},
    {"f_ovals_of_cassini", 7, nullptr},  {"f_paraboloid", 4, f_paraboloid},
    {"f_parabolic_torus", 6, nullptr},   {"f_ph", 3, f_ph},
    {"f_pillow", 4, nullptr},            {"f_piriform", 4, nullptr},
    {"f_piriform_2d", 10, nullptr},      {"f_poly4", 8, nullptr},
    {"f_polytubes", 9, nullptr},         {"f_quantum", 4, nullptr},
    {"f_quartic_paraboloid", 4, nullptr}, {"f_quartic_saddle", 4, nullptr},
    {"f_quartic_cylinder", 6, nullptr},  {"f_r", 3, f_r},
    {"f_ridge", 9, nullptr},             {"f_ridged_mf", 9, nullptr},
    {"f_rounded_box", 7, f_rounded_box}, {"f_sphere", 4, f_sphere},
    {"f_spikes", 8, nullptr},            {"f_spikes_2d", 7, nullptr},
    {"f_spiral", 9, nullptr},            {"f_steiners_roman", 4, nullptr},
    {"f_strophoid", 7, nullptr},         {"f_strophoid_2d", 10, nullptr},
    {"f_superellipsoid", 5, f_superellipsoid}, {"f_th", 3, f_th},
    {"f_torus", 5, f_torus},             {"f_torus2", 6, f_torus2},
    {"f_torus_gumdrop", 4, nullptr},     {"f_umbrella", 4, nullptr},
    {"f_witch_of_agnesi", 5, nullptr},   {"f_witch_of_agnesi_2d", 9, nullptr},
    {"f_noise3d", 3, nullptr},           {"f_pattern", 3, nullptr},
    {"f_noise_generator", 4, nullptr},
};
static_assert(std::size(kInternals) == kInternalCount, "one row per internal function of POV-Ray 3.7");

}  // namespace

const InternalFunction* internal_function(int n) {
  if (n < 0 || n >= kInternalCount) return nullptr;
  return &kInternals[n];
}

}  // namespace solidray

#include "render/tiling.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

constexpr double kSqrt3 = 1.7320508075688772935;
constexpr double kHalfSqrt3 = 0.86602540378443864676;

// Tiling 1: unit squares centred on the half-integers; the value is the larger of the two axis
// distances from the centre, 1 on the edges.
double square_tiles(double x, double z) {
  auto from_centre = [](double u) { return 2.0 * std::abs(u - std::floor(u) - 0.5); };
  return std::max(from_centre(x), from_centre(z));
}

// Tiling 2: hexagons of side 1 with two edges parallel to x, centred at (0.5 + 1.5 a,
// sqrt3/2 (1 + a) + sqrt3 b). The value is the largest distance from the centre along the three
// edge normals, over the apothem (sqrt3/2): 0 at the centre, 1 on the edges.
double hexagon_tiles(double x, double z) {
  double best = 1e300;
  const double column = std::floor((x - 0.5) / 1.5);
  for (double a = column; a <= column + 1.0; a += 1.0) {
    const double cx = 0.5 + 1.5 * a, cz0 = kHalfSqrt3 * (1.0 + a);
    const double b = std::round((z - cz0) / kSqrt3);
    for (double bb = b - 1.0; bb <= b + 1.0; bb += 1.0) {
      const double dx = x - cx, dz = z - (cz0 + kSqrt3 * bb);
      const double d = std::max({std::abs(dz), std::abs(kHalfSqrt3 * dx + 0.5 * dz), std::abs(kHalfSqrt3 * dx - 0.5 * dz)});
      best = std::min(best, d);
    }
  }
  return std::clamp(best / kHalfSqrt3, 0.0, 1.0);
}

// Tiling 3: equilateral triangles of side 1 with vertices at (i + j/2, j sqrt3/2). Each triangle
// is valued by its nearest edge, 1 - distance / inradius: in [0, 0.5] for those pointing up (+z),
// [0.5, 1] for those pointing down.
double triangle_tiles(double x, double z) {
  constexpr double kInradius = 0.28867513459481288225;  // 1 / (2 sqrt3)
  const double row = std::floor(z / kHalfSqrt3);
  const double h = z - row * kHalfSqrt3;  // height in the row
  double u = x - 0.5 * row;
  u -= std::floor(u);  // across the row's unit cell, vertices at u = 0 and 1 on its base
  const double left = (kSqrt3 * u - h) * 0.5, right = (kSqrt3 * (1.0 - u) - h) * 0.5;
  if (left >= 0.0 && right >= 0.0) {
    const double d = std::min({h, left, right});
    return 0.5 * (1.0 - d / kInradius);
  }
  // A down-pointing triangle: below the row's top, between the edges through the base vertex.
  const double w = std::min(u, 1.0 - u);  // mirrored onto the one at u = 0
  const double d = std::min({kHalfSqrt3 - h, (h - kSqrt3 * w) * 0.5, (h + kSqrt3 * w) * 0.5});
  return 0.5 + 0.5 * (1.0 - d / kInradius);
}

}  // namespace

double tiling_value(int n, const Vec3& p) {
  switch (n) {
    case 2: return hexagon_tiles(p.x, p.z);
    case 3: return triangle_tiles(p.x, p.z);
    default: return square_tiles(p.x, p.z);
  }
}

}  // namespace solidray

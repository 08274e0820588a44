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

// The hexagons of tiling 2: side 1, two edges parallel to x, centred at (0.5 + 1.5 a,
// sqrt3/2 (1 + a) + sqrt3 b). Returns p's offset from its hexagon's centre; `reach` is the largest
// distance from that centre along the three edge normals (the apothem sqrt3/2 on the edges).
glm::dvec2 hexagon_offset(double x, double z, double& reach) {
  reach = 1e300;
  glm::dvec2 offset(0.0);
  const double column = std::floor((x - 0.5) / 1.5);
  for (double a = column; a <= column + 1.0; a += 1.0) {
    const double cx = 0.5 + 1.5 * a, cz0 = kHalfSqrt3 * (1.0 + a);
    const double b = std::round((z - cz0) / kSqrt3);
    for (double bb = b - 1.0; bb <= b + 1.0; bb += 1.0) {
      const double dx = x - cx, dz = z - (cz0 + kSqrt3 * bb);
      const double d = std::max({std::abs(dz), std::abs(kHalfSqrt3 * dx + 0.5 * dz), std::abs(kHalfSqrt3 * dx - 0.5 * dz)});
      if (d < reach) reach = d, offset = {dx, dz};
    }
  }
  return offset;
}

// Tiling 2: the hexagons, 0 at the centre and 1 on the edges.
double hexagon_tiles(double x, double z) {
  double reach;
  hexagon_offset(x, z, reach);
  return std::clamp(reach / kHalfSqrt3, 0.0, 1.0);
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

// Tiling 4: rhombi of side 1 and angle 60 degrees, all alike: rows sqrt3/2 high whose vertices lie
// at (i + j/2, j sqrt3/2) (the triangle lattice of tiling 3), two edges along x and two along
// (1/2, sqrt3/2). The value is 1 - (distance to the nearest edge) / (the inradius sqrt3/4).
double lozenge_tiles(double x, double z) {
  const double row = std::floor(z / kHalfSqrt3);
  const double h = z - row * kHalfSqrt3;
  double u = x - 0.5 * row - h / kSqrt3;  // along x, sheared so the slanted edges are u = integer
  u -= std::floor(u);
  const double d = std::min({h, kHalfSqrt3 - h, kHalfSqrt3 * u, kHalfSqrt3 * (1.0 - u)});
  return 1.0 - d / (0.5 * kHalfSqrt3);
}

// Tiling 5: each hexagon of tiling 2 cut into three rhombi by the segments from its centre to the
// vertices at 0, 120 and 240 degrees (from +x towards +z). The rhombus between the spokes at
// 0 and 120 degrees is kind 2, between 120 and 240 kind 1, between 240 and 360 kind 0; the value
// is (kind + 1 - 2 min(s, 1 - s, t, 1 - t)) / 3 where s, t are the point's coordinates along the
// rhombus' two spokes (the lozenge value of tiling 4 within the rhombus).
double rhombus_tiles(double x, double z) {
  double reach;
  const glm::dvec2 d = hexagon_offset(x, z, reach);
  const glm::dvec2 spoke[3] = {{1.0, 0.0}, {-0.5, kHalfSqrt3}, {-0.5, -kHalfSqrt3}};
  for (int k = 0; k < 3; k++) {
    const glm::dvec2 e1 = spoke[k], e2 = spoke[(k + 1) % 3];
    // d = s e1 + t e2; the two spokes are 120 degrees apart, so the determinant is sqrt3/2.
    const double s = (d.x * e2.y - d.y * e2.x) / kHalfSqrt3, t = (e1.x * d.y - e1.y * d.x) / kHalfSqrt3;
    if (s < 0.0 || t < 0.0) continue;
    const double m = std::min({s, 1.0 - s, t, 1.0 - t});
    return std::clamp((double(2 - k) + 1.0 - 2.0 * m) / 3.0, 0.0, 1.0);
  }
  return 0.0;  // the centre itself (rounding)
}

}  // namespace

double tiling_value(int n, const Vec3& p) {
  switch (n) {
    case 2: return hexagon_tiles(p.x, p.z);
    case 3: return triangle_tiles(p.x, p.z);
    case 4: return lozenge_tiles(p.x, p.z);
    case 5: return rhombus_tiles(p.x, p.z);
    default: return square_tiles(p.x, p.z);
  }
}

}  // namespace solidray

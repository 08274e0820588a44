#include "geometry/uv.h"

#include "geometry/leaf.h"
#include "geometry/roots.h"
#include "geometry/scene_geometry.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// POV-Ray's EPSILON: a point this near the axis (squared distance) takes longitude 0.
constexpr double kPovEpsilon = 1e-10;

// The longitude of a point about the y axis, from +x (0) towards +z (1/4), in [0, 1); 0 on the
// axis (POV-Ray's sphere, lathe, sor and ovus share this).
double longitude(const Vec3& p) {
  const double len2 = p.x * p.x + p.z * p.z;
  if (!(len2 > kPovEpsilon)) return 0.0;
  const double len = std::sqrt(len2);
  double theta;
  if (p.z == 0.0) theta = p.x > 0.0 ? 0.0 : kPi;
  else {
    theta = std::acos(std::clamp(p.x / len, -1.0, 1.0));
    if (p.z < 0.0) theta = 2.0 * kPi - theta;
  }
  return theta / (2.0 * kPi);
}

// A sphere's uv of the direction d from its centre.
Vec2 direction_uv(const Vec3& d) {
  const double len = glm::length(d);
  if (len == 0.0) return Vec2(0.0);  // POV-Ray leaves the uv unset there
  const Vec3 n = d / len;
  return {longitude(n), 0.5 + std::asin(std::clamp(n.y, -1.0, 1.0)) / kPi};
}

double cubic_at(const double c[4], double w) { return ((c[3] * w + c[2]) * w + c[1]) * w + c[0]; }


// The spline parameter where one lathe segment passes nearest to (radius, height), and how far.
double nearest_on_segment(const LatheSegment& seg, double radius, double height, double& w_best) {
  double candidates[3 * kMaxRootDegree + 2];
  int n = 0;
  candidates[n++] = 0.0;
  candidates[n++] = 1.0;
  // Where the profile is at the point's height, and where it is at the point's radius (flat
  // segments): the point lies on the surface at one of them.
  n += roots_and_extrema(cubic_poly(seg.y, height), 0.0, 1.0, candidates + n);
  n += roots_and_extrema(cubic_poly(seg.x, radius), 0.0, 1.0, candidates + n);
  n += roots_and_extrema(cubic_poly(seg.x, -radius), 0.0, 1.0, candidates + n);
  double best = kInfinity;
  for (int i = 0; i < n; i++) {
    const double w = candidates[i];
    const double dr = std::abs(cubic_at(seg.x, w)) - radius, dy = cubic_at(seg.y, w) - height;
    const double d2 = dr * dr + dy * dy;
    if (d2 < best) best = d2, w_best = w;
  }
  return best;
}

}  // namespace

Vec2 sphere_uv(const Sphere& s, const Vec3& p) { return direction_uv(p - s.center); }

Vec2 box_uv(const Box& b, const Vec3& p) {
  const Vec3 size = b.hi - b.lo;
  const Vec3 q = (p - b.lo) / size;  // the box as the unit cube
  // The face: the nearest of the six planes (POV-Ray records the face it hit; off the edges the
  // nearest plane is that face).
  const double d[6] = {std::abs(p.x - b.lo.x), std::abs(p.x - b.hi.x), std::abs(p.y - b.lo.y),
                       std::abs(p.y - b.hi.y), std::abs(p.z - b.lo.z), std::abs(p.z - b.hi.z)};
  const int face = int(std::min_element(d, d + 6) - d);
  switch (face) {
    case 0: return {q.z / 4.0, 1.0 / 3.0 + q.y / 3.0};
    case 1: return {3.0 / 4.0 - q.z / 4.0, 1.0 / 3.0 + q.y / 3.0};
    case 2: return {1.0 / 4.0 + q.x / 4.0, q.z / 3.0};
    case 3: return {1.0 / 4.0 + q.x / 4.0, 1.0 - q.z / 3.0};
    case 4: return {1.0 - q.x / 4.0, 1.0 / 3.0 + q.y / 3.0};
  }
  return {1.0 / 4.0 + q.x / 4.0, 1.0 / 3.0 + q.y / 3.0};  // max z
}

Vec2 torus_uv(const Torus& t, const Vec3& p) {
  const double u = 1.0 - (std::atan2(p.z, p.x) + kPi) / (2.0 * kPi);
  const double x = std::sqrt(p.x * p.x + p.z * p.z) - std::abs(t.major);
  return {u, (std::atan2(p.y, x) + kPi) / (2.0 * kPi)};
}

Vec2 lathe_uv(const PreparedLathe& l, const Vec3& p) {
  const double radius = std::sqrt(p.x * p.x + p.z * p.z);
  double best = kInfinity, v = 0.0;
  const int count = int(l.segments.size());
  for (int i = 0; i < count; i++) {
    double w = 0.0;
    const double d = nearest_on_segment(l.segments[i], radius, p.y, w);
    if (d < best) best = d, v = (w + i) / count;
  }
  return {longitude(p), std::min(v, 1.0)};
}

Vec2 sor_uv(const PreparedSor& s, const Vec3& p) {
  const double r2 = p.x * p.x + p.z * p.z;
  const double u = longitude(p);
  if (s.segments.empty()) return {u, 0.0};
  // The caps lie at the lowest and highest heights; a point there (within rounding of the hit
  // point) is on a cap, and at the rim, where the surface meets it, both give the same v.
  const double lo = s.segments.front().y0, hi = s.segments.back().y1;
  const double tolerance = 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)});
  if (p.y <= lo + tolerance && s.base_r2 > 0.0) return {u, std::sqrt(r2 / s.base_r2) - 1.0};
  if (p.y >= hi - tolerance && s.cap_r2 > 0.0) return {u, 2.0 - std::sqrt(r2 / s.cap_r2)};
  const int count = int(s.segments.size());
  int i = 0;
  while (i + 1 < count && p.y > s.segments[i].y1) i++;
  const SorSegment& seg = s.segments[i];
  return {u, ((p.y - seg.y0) / (seg.y1 - seg.y0) + i) / count};
}

Vec2 ovus_uv(const PreparedOvus& o, const Vec3& p) { return direction_uv(p - Vec3(0.0, o.top / 2.0, 0.0)); }

Vec2 mesh_uv(const PreparedMesh& m, int face, double u, double v) {
  if (face < 0 || face >= int(m.mesh.uv_faces.size())) return Vec2(0.0);
  const std::array<int, 3>& f = m.mesh.uv_faces[face];
  return (1.0 - u - v) * m.mesh.uvs[f[0]] + u * m.mesh.uvs[f[1]] + v * m.mesh.uvs[f[2]];
}

Vec2 patch_uv(const PatchLeaf& p, int face, double u, double v) {
  // POV-Ray maps the parameters swapped, <v, u>, through the corners bilinearly.
  const Vec2 param = mesh_uv(*p.mesh, face, u, v);
  const Vec2* st = p.uv_corners;
  const Vec2 along = st[0] + param.y * (st[1] - st[0]);
  const Vec2 across = st[3] + param.y * (st[2] - st[3]);
  return along + param.x * (across - along);
}

namespace {

// A leaf's uv at its object-space point, or nothing when its solid has none of its own.
std::optional<Vec2> leaf_uv(const LeafGeom& g, const Vec3& p, int face, double u, double v) {
  return std::visit(
      [&](const auto& s) -> std::optional<Vec2> {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, Sphere>) return sphere_uv(s, p);
        else if constexpr (std::is_same_v<S, Box>) return box_uv(s, p);
        else if constexpr (std::is_same_v<S, Torus>) return torus_uv(s, p);
        else if constexpr (std::is_same_v<S, PreparedLathe>) return lathe_uv(s, p);
        else if constexpr (std::is_same_v<S, PreparedSor>) return sor_uv(s, p);
        else if constexpr (std::is_same_v<S, PreparedOvus>) return ovus_uv(s, p);
        else if constexpr (std::is_same_v<S, MeshLeaf>) return mesh_uv(*s.prepared, face, u, v);
        else if constexpr (std::is_same_v<S, PatchLeaf>) return patch_uv(s, face, u, v);
        else return std::nullopt;
      },
      g);
}

}  // namespace

Vec2 surface_uv(const SceneGeometry& geo, const Hit& hit) {
  if (hit.sphere_item >= 0) return sphere_uv(geo.spheres[hit.sphere_item].sphere, hit.point);
  if (hit.leaf_node >= 0) {
    const CsgLeaf& leaf = geo.program.leaves[geo.program.nodes[hit.leaf_node].leaf];
    const Transform* w = leaf_transform(geo.program, leaf);
    const Vec3 p = w ? apply_point(w->inv, hit.point) : hit.point;
    if (const auto uv = leaf_uv(leaf.geom, p, hit.face, hit.bary_u, hit.bary_v)) return *uv;
  }
  return {hit.point.x, hit.point.y};
}

}  // namespace solidray

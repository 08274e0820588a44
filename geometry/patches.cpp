// Bicubic Bezier patches, subdivided as POV-Ray 3.7 does (bezier.cpp): a subpatch is split in
// halves (u first up to u_steps levels, v up to v_steps) until its control points lie within
// `flatness` of the plane of three of its corners; each leaf is the two triangles of its corners
// (00, 03, 33) and (00, 33, 30), shaded with the patch's exact normals at their (u, v), which
// the triangles interpolate. POV-Ray's type 0 finds these triangles per ray and type 1 keeps
// them: the same triangles, so both are a mesh here.
#include "geometry/primitives.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// POV-Ray's EPSILON (distinct corners) and BEZIER_EPSILON (degenerate normals).
constexpr double kPovEpsilon = 1e-10;
constexpr double kBezierEpsilon = 1e-10;

using PatchPoints = Vec3[4][4];

// The patch's unit normal at (u, v) from the cross product of its tangents; +x where they are
// parallel (POV-Ray's bezier_value).
Vec3 patch_normal(const PatchPoints& p, double u, double v) {
  const double bu[4] = {(1 - u) * (1 - u) * (1 - u), 3 * u * (1 - u) * (1 - u), 3 * u * u * (1 - u), u * u * u};
  const double bv[4] = {(1 - v) * (1 - v) * (1 - v), 3 * v * (1 - v) * (1 - v), 3 * v * v * (1 - v), v * v * v};
  const double du[4] = {-3 * (1 - u) * (1 - u), 3 * (1 - u) * (1 - 3 * u), 3 * u * (2 - 3 * u), 3 * u * u};
  const double dv[4] = {-3 * (1 - v) * (1 - v), 3 * (1 - v) * (1 - 3 * v), 3 * v * (2 - 3 * v), 3 * v * v};
  Vec3 tu(0.0), tv(0.0);
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) {
      tu += du[i] * bv[j] * p[i][j];
      tv += bu[i] * dv[j] * p[i][j];
    }
  const Vec3 n = glm::cross(tu, tv);
  const double n2 = glm::dot(n, n);
  if (n2 > kBezierEpsilon * glm::dot(tu, tu) * glm::dot(tv, tv)) return n / std::sqrt(n2);
  return {1.0, 0.0, 0.0};
}

// How far the control points lie from the plane of three corners (-1 when no three distinct
// corners make a plane), picking the corners as POV-Ray does.
double flatness_of(const PatchPoints& p) {
  const Vec3& v0 = p[0][0];
  Vec3 v1 = p[0][3], v2 = p[3][0];
  if (glm::length(v0 - v1) < kPovEpsilon) {
    v1 = p[3][3];
    if (glm::length(v0 - v1) < kPovEpsilon || glm::length(v1 - v2) < kPovEpsilon) return -1.0;
  } else if (glm::length(v1 - v2) < kPovEpsilon) {
    return -1.0;
  }
  const Vec3 a = v0 - v1, b = v2 - v1;
  Vec3 n = glm::cross(a, b);
  const double n2 = glm::dot(n, n);
  if (n2 <= kBezierEpsilon * glm::dot(a, a) * glm::dot(b, b)) return -1.0;
  n /= std::sqrt(n2);
  double dist = 0.0;
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) dist = std::max(dist, std::abs(glm::dot(p[i][j] - v0, n)));
  return dist;
}

// De Casteljau halves of a cubic: a, b, c, d -> left (l0..l3) and right (r0..r3).
void split_curve(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, Vec3 left[4], Vec3 right[4]) {
  const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), cd = 0.5 * (c + d);
  const Vec3 abc = 0.5 * (ab + bc), bcd = 0.5 * (bc + cd), mid = 0.5 * (abc + bcd);
  left[0] = a, left[1] = ab, left[2] = abc, left[3] = mid;
  right[0] = mid, right[1] = bcd, right[2] = cd, right[3] = d;
}

// Splits in u (the first index) or in v.
void split(const PatchPoints& p, bool in_u, PatchPoints& lo, PatchPoints& hi) {
  for (int k = 0; k < 4; k++) {
    Vec3 l[4], r[4];
    if (in_u) split_curve(p[0][k], p[1][k], p[2][k], p[3][k], l, r);
    else split_curve(p[k][0], p[k][1], p[k][2], p[k][3], l, r);
    for (int m = 0; m < 4; m++) {
      (in_u ? lo[m][k] : lo[k][m]) = l[m];
      (in_u ? hi[m][k] : hi[k][m]) = r[m];
    }
  }
}

struct Tessellation {
  const BicubicPatch& patch;
  Mesh mesh;

  // The corner triangles of a leaf, with the whole patch's normals at their (u, v).
  void leaf(const PatchPoints& p, double u0, double u1, double v0, double v1) {
    const Vec3 corners[4] = {p[0][0], p[0][3], p[3][3], p[3][0]};
    const double cu[4] = {u0, u0, u1, u1}, cv[4] = {v0, v1, v1, v0};
    const int base = int(mesh.vertices.size());
    for (int k = 0; k < 4; k++) {
      mesh.vertices.push_back(corners[k]);
      mesh.normals.push_back(patch_normal(patch.points, cu[k], cv[k]));
      mesh.uvs.push_back({cu[k], cv[k]});  // the parameters, which the triangles interpolate
    }
    MeshFace a{{base, base + 1, base + 2}, {base, base + 1, base + 2}};
    MeshFace b{{base, base + 2, base + 3}, {base, base + 2, base + 3}};
    mesh.faces.push_back(a);
    mesh.faces.push_back(b);
    mesh.uv_faces.push_back({base, base + 1, base + 2});
    mesh.uv_faces.push_back({base, base + 2, base + 3});
  }

  // POV-Ray's subdivision: flat enough, or deep enough in both directions, makes a leaf.
  void subdivide(const PatchPoints& p, double u0, double u1, double v0, double v1, int depth) {
    const double flat = flatness_of(p);
    const bool split_u = depth < patch.u_steps, split_v = depth < patch.v_steps;
    if ((flat >= 0.0 && flat < patch.flatness) || (!split_u && !split_v)) return leaf(p, u0, u1, v0, v1);
    const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
    PatchPoints a, b;
    if (!split_u) {
      split(p, false, a, b);
      subdivide(a, u0, u1, v0, vm, depth + 1);
      subdivide(b, u0, u1, vm, v1, depth + 1);
      return;
    }
    split(p, true, a, b);
    if (!split_v) {
      subdivide(a, u0, um, v0, v1, depth + 1);
      subdivide(b, um, u1, v0, v1, depth + 1);
      return;
    }
    PatchPoints a0, a1, b0, b1;
    split(a, false, a0, a1);
    split(b, false, b0, b1);
    subdivide(a0, u0, um, v0, vm, depth + 1);
    subdivide(a1, u0, um, vm, v1, depth + 1);
    subdivide(b0, um, u1, v0, vm, depth + 1);
    subdivide(b1, um, u1, vm, v1, depth + 1);
  }
};

MeshLeaf as_mesh(const PatchLeaf& p) { return MeshLeaf{p.mesh}; }

}  // namespace

Mesh tessellate_patch(const BicubicPatch& patch) {
  Tessellation t{patch, {}};
  t.subdivide(patch.points, 0.0, 1.0, 0.0, 1.0, 0);
  return std::move(t.mesh);
}

Prepared<PatchLeaf> prepare(const BicubicPatch& p, const Transform& world, PrepareContext& ctx) {
  BicubicPatch moved = p;
  Aabb box;
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) {
      moved.points[i][j] = apply_point(world.m, p.points[i][j]);
      box = merge(box, moved.points[i][j]);
    }
  PatchLeaf leaf;
  leaf.pov_box = box;
  std::copy(std::begin(p.uv_corners), std::end(p.uv_corners), leaf.uv_corners);
  if (ctx.bounds_only) {
    auto empty = std::make_shared<PreparedMesh>();
    empty->box = box;
    leaf.mesh = empty;
  } else {
    leaf.mesh = std::make_shared<const PreparedMesh>(prepare_mesh(tessellate_patch(moved)));
  }
  return {leaf, true};
}

// A patch is an open surface, and POV-Ray's inside() refuses objects holding one.
SolidRules solid_rules(const PatchLeaf&) { return {.has_inside = false, .patch = true}; }
Aabb bounds(const PatchLeaf& p) { return p.mesh->box; }
Aabb culling_bounds(const PatchLeaf& p) { return p.pov_box; }
bool inside(const Vec3&, const PatchLeaf&) { return false; }
void line_crossings(const Ray& ray, const PatchLeaf& p, double t_lo, double t_hi, CrossingList& out) {
  line_crossings(ray, as_mesh(p), t_lo, t_hi, out);
}
std::optional<Crossing> first_crossing(const Ray& ray, const PatchLeaf& p, double t_lo, double t_hi, bool any_hit) {
  return first_crossing(ray, as_mesh(p), t_lo, t_hi, any_hit);
}
Vec3 shading_normal(const PatchLeaf& p, int face, double u, double v) { return shading_normal(*p.mesh, face, u, v); }

}  // namespace solidray

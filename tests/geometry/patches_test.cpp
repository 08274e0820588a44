#include "geometry/csg.h"
#include "geometry/primitives.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

namespace {

// A patch whose control points are p(i/3, j/3) of a function of the grid.
template <class F>
BicubicPatch patch_of(F&& point, int type, double flatness, int u_steps, int v_steps) {
  BicubicPatch b;
  b.type = type;
  b.flatness = flatness;
  b.u_steps = u_steps;
  b.v_steps = v_steps;
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) b.points[i][j] = point(i, j);
  return b;
}

// POV-Ray's sample wave (objects/bezier.pov).
BicubicPatch wave(int type, double flatness, int u_steps, int v_steps) {
  return patch_of(
      [](int i, int j) {
        const double bend[4][4] = {{2, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {-2, 0, 0, -2}};
        return Vec3(i, j, (i == 0 || i == 3) && (j == 0 || j == 3) ? bend[i][j] : 0.0);
      },
      type, flatness, u_steps, v_steps);
}

// The Bezier surface at (u, v).
Vec3 bezier(const BicubicPatch& b, double u, double v) {
  auto basis = [](double t, int k) {
    const double c[4] = {1, 3, 3, 1};
    return c[k] * std::pow(t, k) * std::pow(1 - t, 3 - k);
  };
  Vec3 p(0.0);
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) p += basis(u, i) * basis(v, j) * b.points[i][j];
  return p;
}

PatchLeaf leaf_of(const BicubicPatch& b, const Transform& t = {}) {
  PrepareContext ctx;
  return prepare(b, t, ctx).geom;
}

}  // namespace

TEST_CASE("bicubic patch: a flat patch is one leaf, two triangles, normal along z", "[geometry]") {
  const BicubicPatch flat = patch_of([](int i, int j) { return Vec3(i, j, 0); }, 1, 0.01, 3, 3);
  const Mesh m = tessellate_patch(flat);
  CHECK(m.faces.size() == 2);
  const PatchLeaf leaf = leaf_of(flat);
  CrossingList c;
  line_crossings(Ray{{1.2, 0.7, -5}, {0, 0, 1}}, leaf, 0.0, kInfinity, c);
  REQUIRE(c.items.size() == 1);
  CHECK(c.items[0].t == Approx(5.0));
  CHECK_FALSE(c.items[0].toggles);
  CHECK(std::abs(shading_normal(leaf, c.items[0].face, c.items[0].u, c.items[0].v).z) == Approx(1.0));
  CHECK_FALSE(inside(Vec3(1, 1, 0), leaf));
  CHECK(solid_rules(leaf).patch);
  CHECK_FALSE(solid_rules(leaf).has_inside);
  // Beside the patch: nothing.
  CHECK_FALSE(first_crossing(Ray{{3.2, 0.7, -5}, {0, 0, 1}}, leaf, 0.0, kInfinity, false));
}

TEST_CASE("bicubic patch: without flatness, u_steps and v_steps levels split each direction", "[geometry]") {
  CHECK(tessellate_patch(wave(0, 0.0, 0, 0)).faces.size() == 2);
  CHECK(tessellate_patch(wave(0, 0.0, 2, 1)).faces.size() == 2 * 4 * 2);
  CHECK(tessellate_patch(wave(1, 0.0, 3, 3)).faces.size() == 2 * 8 * 8);
  // Every corner of a uniform subdivision lies on the surface at its (u, v) of the grid.
  const BicubicPatch b = wave(1, 0.0, 2, 2);
  const Mesh m = tessellate_patch(b);
  for (const Vec3& v : m.vertices) {
    double best = kInfinity;
    for (int i = 0; i <= 4; i++)
      for (int j = 0; j <= 4; j++) best = std::min(best, glm::length(v - bezier(b, i / 4.0, j / 4.0)));
    CHECK(best < 1e-12);
  }
  // The normals at the corners are the surface's, unit length.
  for (const Vec3& n : m.normals) CHECK(glm::length(n) == Approx(1.0));
}

TEST_CASE("bicubic patch: flatness stops the subdivision, measured after the transform", "[geometry]") {
  const size_t coarse = tessellate_patch(wave(1, 0.1, 8, 8)).faces.size();
  const size_t fine = tessellate_patch(wave(1, 0.01, 8, 8)).faces.size();
  CHECK(coarse > 2);
  CHECK(fine > coarse);
  CHECK(fine < 2 * 256 * 256);  // the steps cap it far above
  // Scaled up 10 times the same flatness needs more triangles (POV-Ray transforms the control
  // points before subdividing).
  const PatchLeaf small = leaf_of(wave(1, 0.1, 8, 8)), big = leaf_of(wave(1, 0.1, 8, 8), scaling({10, 10, 10}));
  CHECK(big.mesh->mesh.faces.size() > small.mesh->mesh.faces.size());
  CHECK(culling_bounds(big).hi.x == Approx(30.0));
  // Types 0 and 1 give the same triangles.
  CHECK(tessellate_patch(wave(0, 0.05, 5, 5)).vertices == tessellate_patch(wave(1, 0.05, 5, 5)).vertices);
}

TEST_CASE("bicubic patch: hits lie on the surface to within the flatness", "[geometry]") {
  const BicubicPatch b = wave(1, 0.01, 6, 6);
  const PatchLeaf leaf = leaf_of(b);
  std::mt19937_64 rng(5);
  int hits = 0;
  for (int i = 0; i < 500; i++) {
    const double u = uniform(rng, 0.05, 0.95), v = uniform(rng, 0.05, 0.95);
    const Vec3 target = bezier(b, u, v);
    const Ray ray{target + Vec3(0.3, 0.2, -6), glm::normalize(Vec3(-0.3, -0.2, 6))};
    const auto c = first_crossing(ray, leaf, 0.0, kInfinity, false);
    if (!c) continue;
    hits++;
    CHECK(glm::length(ray_at(ray, c->t) - target) < 0.1);
  }
  CHECK(hits > 450);
}

TEST_CASE("bicubic patch: in CSG with a box and a sphere", "[geometry]") {
  // The flat unit patch clipped by a box to x < 1.5, joined with a sphere behind it.
  ShapeSet set;
  const int patch = add(set, patch_of([](int i, int j) { return Vec3(i, j, 0); }, 0, 0.01, 2, 2));
  const int box = add(set, Box{{-1, -1, -1}, {1.5, 4, 1}});
  const int cut = add_csg(set, CsgOp::intersection_op, {patch, box});
  const int ball = add(set, Sphere{{1, 1, 3}, 0.5});
  const SceneGeometry geo = build_root(set, add_csg(set, CsgOp::union_op, {cut, ball}));
  const auto front = all_hits(geo, Ray{{1, 1, -5}, {0, 0, 1}});
  REQUIRE(front.size() == 3);
  CHECK(front[0].point.z == Approx(0.0));
  CHECK(front[0].shape == patch);
  CHECK(front[1].point.z == Approx(2.5));
  // Past the box the patch is cut away; the box's faces never show (a patch has no inside).
  const auto beyond = all_hits(geo, Ray{{2, 1, -5}, {0, 0, 1}});
  CHECK(beyond.empty());
}

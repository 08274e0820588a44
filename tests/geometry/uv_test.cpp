// POV-Ray 3.7's uv coordinates of each solid that has them (geometry/uv.h), at points where the
// formulas of its UVCoord functions give round values; the renders are compared with povray in
// tests/scenes/uv_*.scene.
#include "geometry/uv.h"

#include "geometry/scene_geometry.h"
#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

namespace {
void check_uv(const Vec2& uv, double u, double v) {
  CHECK(uv.x == Approx(u).margin(1e-12));
  CHECK(uv.y == Approx(v).margin(1e-12));
}
}  // namespace

TEST_CASE("uv: a sphere's longitude runs from +x towards +z, its latitude from the south pole", "[geometry]") {
  const Sphere s{{1, 2, 3}, 2};
  check_uv(sphere_uv(s, {3, 2, 3}), 0.0, 0.5);
  check_uv(sphere_uv(s, {1, 2, 5}), 0.25, 0.5);
  check_uv(sphere_uv(s, {-1, 2, 3}), 0.5, 0.5);
  check_uv(sphere_uv(s, {1, 2, 1}), 0.75, 0.5);
  check_uv(sphere_uv(s, {1, 4, 3}), 0.0, 1.0);  // the poles take longitude 0
  check_uv(sphere_uv(s, {1, 0, 3}), 0.0, 0.0);
  check_uv(sphere_uv(s, {1 + std::sqrt(2.0), 2 + std::sqrt(2.0), 3}), 0.0, 0.75);  // 45 degrees north
}

TEST_CASE("uv: a box's faces are laid out as POV-Ray's cube cross", "[geometry]") {
  const Box b{{0, 0, 0}, {2, 1, 4}};
  check_uv(box_uv(b, {0, 0.5, 2}), 0.125, 0.5);                  // min x
  check_uv(box_uv(b, {2, 0.5, 2}), 0.625, 0.5);                  // max x
  check_uv(box_uv(b, {1, 0, 2}), 0.375, 1.0 / 6.0);              // min y
  check_uv(box_uv(b, {1, 1, 2}), 0.375, 1.0 - 1.0 / 6.0);        // max y
  check_uv(box_uv(b, {1, 0.5, 0}), 0.875, 0.5);                  // min z
  check_uv(box_uv(b, {1, 0.5, 4}), 0.375, 0.5);                  // max z
  check_uv(box_uv(b, {0, 0, 0}), 0.0, 1.0 / 3.0);                // a corner: the min x face
}

TEST_CASE("uv: a torus' u goes round the axis from -x, its v round the tube from inside", "[geometry]") {
  const Torus t{1.0, 0.25};
  check_uv(torus_uv(t, {1.25, 0, 0}), 0.5, 0.5);
  check_uv(torus_uv(t, {0, 0, 1.25}), 0.25, 0.5);
  check_uv(torus_uv(t, {0, 0, -1.25}), 0.75, 0.5);
  check_uv(torus_uv(t, {1, 0.25, 0}), 0.5, 0.75);
  check_uv(torus_uv(t, {1, -0.25, 0}), 0.5, 0.25);
}

TEST_CASE("uv: a lathe's v is the segment plus its spline parameter over the segments", "[geometry]") {
  const PreparedLathe l = prepare_lathe(Lathe{LatheSpline::linear, {{1, 0}, {1, 1}, {0.5, 2}}});
  check_uv(lathe_uv(l, {1, 0.5, 0}), 0.0, 0.25);
  check_uv(lathe_uv(l, {0, 1.5, 0.75}), 0.25, 0.75);
  check_uv(lathe_uv(l, {0, 2, -0.5}), 0.75, 1.0);
  // A flat segment: its parameter is found by the radius.
  const PreparedLathe flat = prepare_lathe(Lathe{LatheSpline::linear, {{0, 0}, {1, 0}, {1, 1}}});
  check_uv(lathe_uv(flat, {0.25, 0, 0}), 0.0, 0.125);
}

TEST_CASE("uv: a sor's v rises over its segments, its caps go below 0 and above 1", "[geometry]") {
  const PreparedSor s = prepare_sor(Sor{{{1, -1}, {1, 0}, {1, 1}, {1, 2}, {1, 3}}, false});
  check_uv(sor_uv(s, {1, 0.5, 0}), 0.0, 0.25);
  check_uv(sor_uv(s, {0, 1.5, -1}), 0.75, 0.75);
  check_uv(sor_uv(s, {0.5, 0, 0}), 0.0, -0.5);  // the base cap
  check_uv(sor_uv(s, {0.5, 2, 0}), 0.0, 1.5);   // the top cap
}

TEST_CASE("uv: an ovus is mapped as a sphere about half its top radius up", "[geometry]") {
  const PreparedOvus o = prepare_ovus(Ovus{1.0, 0.6});
  check_uv(ovus_uv(o, {1, 0.3, 0}), 0.0, 0.5);
  check_uv(ovus_uv(o, {0, 1.6, 0}), 0.0, 1.0);
}

TEST_CASE("uv: a mesh face interpolates its corners' uv by the barycentrics - none given is <0, 0>", "[geometry]") {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.faces = {MeshFace{{0, 1, 2}, {kNoNormal, kNoNormal, kNoNormal}}};
  const PreparedMesh plain = prepare_mesh(m);
  check_uv(mesh_uv(plain, 0, 0.3, 0.3), 0.0, 0.0);
  m.uvs = {{0.2, 0.4}, {1, 0}, {0, 1}};
  m.uv_faces = {{0, 1, 2}};
  const PreparedMesh mapped = prepare_mesh(m);
  check_uv(mesh_uv(mapped, 0, 0.0, 0.0), 0.2, 0.4);
  check_uv(mesh_uv(mapped, 0, 0.5, 0.25), 0.5 * 1 + 0.25 * 0.2, 0.25 * 1 + 0.25 * 0.4);
}

TEST_CASE("uv: a bicubic patch gives its parameters swapped, through its uv_vectors corners", "[geometry]") {
  BicubicPatch b;
  b.type = 1;
  b.flatness = 0.0;
  b.u_steps = b.v_steps = 1;
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) b.points[i][j] = Vec3(i, j, 0);
  PrepareContext ctx;
  PatchLeaf leaf = prepare(b, Transform{}, ctx).geom;
  // Face 0 of the first leaf: corners (u, v) = (0, 0), (0, 0.5), (0.5, 0.5).
  check_uv(patch_uv(leaf, 0, 1.0, 0.0), 0.5, 0.0);  // corner 1: u = 0, v = 0.5
  check_uv(patch_uv(leaf, 0, 0.0, 1.0), 0.5, 0.5);
  b.uv_corners[0] = {1, 1};
  b.uv_corners[1] = {3, 1};
  b.uv_corners[2] = {3, 2};
  b.uv_corners[3] = {1, 2};
  leaf = prepare(b, Transform{}, ctx).geom;
  check_uv(patch_uv(leaf, 0, 0.0, 1.0), 2.0, 1.5);
}

TEST_CASE("uv: a hit's uv follows the solid's frame, a uv-mapped sphere's rotation included", "[geometry]") {
  ShapeSet set;
  const int s = add(set, Sphere{{0, 0, 0}, 1}, rotation({0, 90, 0}));
  set.roots = {s};
  set.shapes[s].flags |= kUvMapped;
  const SceneGeometry mapped = build_geometry(set);
  const Ray ray{{5, 0, 0}, {-1, 0, 0}};
  auto h = intersect(mapped, ray, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  // rotate y*90 takes the object's +z to the world's +x, where the ray hits.
  check_uv(surface_uv(mapped, *h), 0.25, 0.5);
  // Without the flag the sphere folds into its centre, and the world point decides.
  set.shapes[s].flags = 0;
  const SceneGeometry folded = build_geometry(set);
  h = intersect(folded, ray, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  check_uv(surface_uv(folded, *h), 0.0, 0.5);
  // A solid without uv of its own answers the world point's x and y.
  ShapeSet planes;
  planes.roots = {add(planes, Plane{{0, 1, 0}, 0})};
  const SceneGeometry floor = build_geometry(planes);
  h = intersect(floor, Ray{{0.25, 2, 3}, {0, -1, 0}}, kMinIsectDepth, kInfinity);
  REQUIRE(h);
  check_uv(surface_uv(floor, *h), 0.25, 0.0);
}

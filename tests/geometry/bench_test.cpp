// The cost of the geometry queries: counted (a unit test: hierarchy nodes and objects tested per
// ray, which are deterministic) and timed (hidden benchmarks: run with `solidray_tests "[.bench]"`;
// times are printed, never asserted).
#include "geometry/scene_geometry.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>

using namespace solidray;
using namespace solidray::test;

namespace {

// Thread CPU seconds: steadier than wall time on a shared machine.
double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Casts a W×H pinhole image at the scene and returns primary rays per second; `shadows` adds
// one occlusion ray per hit towards a fixed light.
double cast_image(const SceneGeometry& geo, const Vec3& eye, const Vec3& look_at, int w, int h, bool shadows,
                  int* hit_count) {
  const Vec3 fwd = glm::normalize(look_at - eye);
  const Vec3 right = glm::normalize(glm::cross(Vec3(0, 1, 0), fwd)) * 1.33;
  const Vec3 up = glm::normalize(glm::cross(fwd, right));
  const Vec3 light{20, 30, -20};
  QueryScratch scratch;
  ShadowCache cache;
  int hits = 0;
  const double t0 = cpu_seconds();
  for (int j = 0; j < h; j++) {
    for (int i = 0; i < w; i++) {
      const double x = (i + 0.5) / w - 0.5, y = 0.5 - (j + 0.5) / h;
      const Ray ray{eye, glm::normalize(fwd + x * right + y * up)};
      const auto hit = intersect(geo, ray, kMinIsectDepth, kInfinity, 0, scratch);
      if (!hit) continue;
      hits++;
      if (shadows) {
        const Vec3 to_light = light - hit->point;
        const double dist = glm::length(to_light);
        (void)occluded(geo, Ray{hit->point, to_light / dist}, kMinIsectDepth, dist, kNoShadow, scratch, cache);
      }
    }
  }
  const double s = cpu_seconds() - t0;
  if (hit_count) *hit_count = hits;
  return w * h / s;
}

ShapeSet plate_with_holes(int n, bool union_of_holes = false) {
  ShapeSet set;
  const int side = int(std::ceil(std::sqrt(double(n))));
  const double pitch = 10.0 / side;
  std::vector<int> ops{add(set, Box{{-5.5, -0.5, -5.5}, {5.5, 0.5, 5.5}})};
  for (int k = 0; k < n; k++) {
    const double x = -5 + pitch * (k % side + 0.5), z = -5 + pitch * (k / side + 0.5);
    ops.push_back(add(set, Cylinder{{x, -1, z}, {x, 1, z}, pitch * 0.3, false}));
  }
  if (union_of_holes) {
    // difference { plate union { holes } }: the union operand gets its own hierarchy.
    const std::vector<int> holes(ops.begin() + 1, ops.end());
    ops = {ops[0], add_csg(set, CsgOp::union_op, holes)};
  }
  set.roots = {add_csg(set, CsgOp::difference_op, ops)};
  return set;
}

// n spheres on a jittered grid filling [-10,10]^3, each a third of its cell across: the same
// picture at every n, with ever smaller spheres.
ShapeSet sphere_cloud(int n) {
  ShapeSet set;
  const int side = int(std::ceil(std::cbrt(double(n))));
  const double cell = 20.0 / side;
  std::mt19937_64 rng{uint64_t(n)};
  for (int k = 0; k < n; k++) {
    const Vec3 corner{-10 + cell * (k % side), -10 + cell * (k / side % side), -10 + cell * (k / side / side)};
    const Vec3 jitter{uniform(rng, 0.35, 0.65), uniform(rng, 0.35, 0.65), uniform(rng, 0.35, 0.65)};
    set.roots.push_back(add(set, Sphere{corner + jitter * cell, cell / 6}));
  }
  return set;
}

// Top-level hierarchy nodes and objects tested per ray, over a 64×48 image of rays from outside
// the cloud (some of them miss it).
struct QueryCost {
  double box_tests = 0.0;
  double object_tests = 0.0;
};

QueryCost cost_per_ray(const SceneGeometry& geo) {
  const Vec3 eye{6, 9, -40}, fwd = glm::normalize(-eye);
  const Vec3 right = glm::normalize(glm::cross(Vec3(0, 1, 0), fwd)) * 0.8;
  const Vec3 up = glm::normalize(glm::cross(fwd, right)) * 0.6;
  const int w = 64, h = 48;
  QueryScratch scratch;
  for (int j = 0; j < h; j++)
    for (int i = 0; i < w; i++) {
      const double x = (i + 0.5) / w - 0.5, y = 0.5 - (j + 0.5) / h;
      (void)intersect(geo, Ray{eye, glm::normalize(fwd + x * right + y * up)}, kMinIsectDepth, kInfinity, 0, scratch);
    }
  return {double(scratch.box_tests) / (w * h), double(scratch.object_tests) / (w * h)};
}

}  // namespace

TEST_CASE("bvh: a ray tests logarithmically many nodes, from 10^3 to 10^5 objects", "[geometry][bvh]") {
  // A flat list would test 100 times more nodes at 10^5 objects than at 10^3, and a walk through a
  // grid of cells 10^(2/3) = 4.6 times more; a hierarchy adds about the same count per decade of
  // objects (logarithmic growth). The counts are exact: the build and the rays are deterministic.
  const QueryCost small = cost_per_ray(build_geometry(sphere_cloud(1000)));
  const QueryCost medium = cost_per_ray(build_geometry(sphere_cloud(10000)));
  const QueryCost large = cost_per_ray(build_geometry(sphere_cloud(100000)));
  INFO("box tests per ray: " << small.box_tests << ", " << medium.box_tests << ", " << large.box_tests);
  INFO("object tests per ray: " << small.object_tests << ", " << medium.object_tests << ", " << large.object_tests);
  CHECK(small.box_tests > 1.0);
  CHECK(small.box_tests < medium.box_tests);
  CHECK(medium.box_tests < large.box_tests);
  CHECK(large.box_tests - medium.box_tests <= 1.25 * (medium.box_tests - small.box_tests));
  CHECK(large.box_tests < 3.0 * small.box_tests);
  // The objects tested are those near the ray, about as many at every size.
  CHECK(large.object_tests < 3.0 * small.object_tests);
}

TEST_CASE("bench: plate minus N holes, build time and rays per second", "[.bench]") {
  for (int n : {10, 100, 1000, 10000, -1000}) {
    const auto t0 = std::chrono::steady_clock::now();
    const SceneGeometry geo = build_geometry(plate_with_holes(std::abs(n), n < 0));
    const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    int hits = 0;
    const double rate = cast_image(geo, {3, 12, -9}, {0, 0, 0}, 640, 480, true, &hits);
    std::printf("plate - %5d holes%s: build %.1f ms, %.2f M primary(+shadow) rays/s, %d hits\n", std::abs(n), n < 0 ? " (as one union)" : "", build * 1e3,
                rate / 1e6, hits);
  }
}

TEST_CASE("bench: 64 CSG objects", "[.bench]") {
  ShapeSet set;
  for (int i = 0; i < 8; i++) {
    for (int j = 0; j < 8; j++) {
      const Vec3 c{(i - 3.5) * 2.5, 0, (j - 3.5) * 2.5};
      const int s = add(set, Sphere{c, 1});
      const int b = add(set, Box{c - Vec3(0.8), c + Vec3(0.8)});
      const int cy = add(set, Cylinder{c - Vec3(0, 1.5, 0), c + Vec3(0, 1.5, 0), 0.4, false});
      const int k = (i + j) % 3;
      int root;
      if (k == 0) root = add_csg(set, CsgOp::difference_op, {add_csg(set, CsgOp::intersection_op, {s, b}), cy});
      else if (k == 1) root = add_csg(set, CsgOp::merge_op, {s, cy});
      else root = add_csg(set, CsgOp::difference_op, {b, s});
      set.roots.push_back(root);
    }
  }
  set.roots.push_back(add(set, Plane{{0, 1, 0}, -1}));
  const SceneGeometry geo = build_geometry(set);
  int hits = 0;
  const double rate = cast_image(geo, {0, 14, -22}, {0, 0, 0}, 1280, 960, false, &hits);
  std::printf("64 CSG objects + plane: %.2f M primary rays/s (%d hits)\n", rate / 1e6, hits);
  const double rate2 = cast_image(geo, {0, 14, -22}, {0, 0, 0}, 640, 480, true, &hits);
  std::printf("64 CSG objects + plane: %.2f M primary+shadow rays/s\n", rate2 / 1e6);
}

TEST_CASE("bench: one sphere, one plane", "[.bench]") {
  ShapeSet set;
  set.roots = {add(set, Sphere{{0, 0, 0}, 1}), add(set, Plane{{0, 1, 0}, -1})};
  const SceneGeometry geo = build_geometry(set);
  int hits = 0;
  const double rate = cast_image(geo, {0, 2, -5}, {0, 0, 0}, 1280, 960, false, &hits);
  std::printf("sphere + plane: %.2f M primary rays/s (%d hits)\n", rate / 1e6, hits);
}

TEST_CASE("bench: a 1M-triangle mesh", "[.bench]") {
  // A bumpy 708x708 height field: 1.0M triangles.
  const int n = 708;
  Mesh m;
  for (int j = 0; j <= n; j++)
    for (int i = 0; i <= n; i++) {
      const double x = -5 + 10.0 * i / n, z = -5 + 10.0 * j / n;
      m.vertices.push_back({x, 0.3 * std::sin(3 * x) * std::cos(2 * z), z});
    }
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.faces.push_back(MeshFace{{a, b, d}, {kNoNormal, kNoNormal, kNoNormal}});
      m.faces.push_back(MeshFace{{a, d, c}, {kNoNormal, kNoNormal, kNoNormal}});
    }
  ShapeSet set;
  set.roots = {add(set, m)};
  const double t0 = cpu_seconds();
  const SceneGeometry geo = build_geometry(set);
  const double build = cpu_seconds() - t0;
  int hits = 0;
  const double rate = cast_image(geo, {0, 6, -9}, {0, 0, 0}, 640, 480, true, &hits);
  std::printf("mesh %zu triangles: build %.2f s (%.2f Mtri/s), %.2f M primary+shadow rays/s (%d hits)\n",
              m.faces.size(), build, m.faces.size() / build / 1e6, rate / 1e6, hits);
}

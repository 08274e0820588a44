// Sphere sweeps: capsules and cones of spheres, the spline kinds, POV-Ray's boxes and its inside
// test (with the hole it leaves in short, fat segments), and the seeded crossings-against-inside
// checks.
#include "geometry/primitives.h"

#include "tests/geometry/solid_checks.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

namespace {

SphereSweep sweep_of(SweepSpline spline, std::vector<Vec3> c, std::vector<double> r) {
  SphereSweep s;
  s.spline = spline;
  s.centers = std::move(c);
  s.radii = std::move(r);
  return s;
}

std::vector<Crossing> crossings(const PreparedSweep& s, const Ray& ray) {
  CrossingList out;
  line_crossings(ray, s, -kInfinity, kInfinity, out);
  return out.items;
}

std::vector<SphereSweep> sample_sweeps() {
  return {
      sweep_of(SweepSpline::linear, {{-1, 0, 0}, {0.5, 0.8, 0}, {1, 0, 0.5}}, {0.3, 0.15, 0.4}),
      sweep_of(SweepSpline::b_spline, {{-1.5, 0, 0}, {-1, 1, 0}, {0, -0.5, 0.5}, {1, 1, -0.5}, {1.5, 0, 0}, {0, -1, 1}},
               {0.2, 0.3, 0.25, 0.35, 0.2, 0.3}),
      sweep_of(SweepSpline::cubic, {{-1.5, 0, 0}, {-1, 1, 0}, {0, -0.5, 0.5}, {1, 1, -0.5}, {1.5, 0, 0}, {0, -1, 1}},
               {0.2, 0.3, 0.25, 0.35, 0.2, 0.3}),
      // Short and fat: POV-Ray's inside test has a hole where every sphere holds the point.
      sweep_of(SweepSpline::linear, {{0, 0, 0}, {0.5, 0, 0}}, {1, 0.8}),
      sweep_of(SweepSpline::b_spline, {{0, 0, 0}, {0.2, 0.1, 0}, {0.3, 0, 0.1}, {0.4, 0, 0}}, {1, 1.2, 1, 0.9}),
  };
}

}  // namespace

TEST_CASE("sphere_sweep: a linear capsule is hit on its tube and its end spheres", "[geometry]") {
  const PreparedSweep s = prepare_sweep(sweep_of(SweepSpline::linear, {{-1, 0, 0}, {1, 0, 0}}, {0.5, 0.5}));
  const std::vector<Crossing> across = crossings(s, Ray{{0.3, 5, 0}, {0, -1, 0}});
  REQUIRE(across.size() == 2);
  CHECK(across[0].t == Approx(4.5));
  CHECK(across[1].t == Approx(5.5));
  CHECK(glm::normalize(across[0].normal).y == Approx(1));
  const std::vector<Crossing> along = crossings(s, Ray{{-5, 0, 0}, {1, 0, 0}});
  REQUIRE(along.size() == 2);
  CHECK(along[0].t == Approx(3.5));
  CHECK(along[1].t == Approx(6.5));
  CHECK(inside(Vec3(0, 0.4, 0), s));
  CHECK_FALSE(inside(Vec3(0, 0.6, 0), s));
  CHECK(crossings(s, Ray{{0, 0.6, -5}, {0, 0, 1}}).empty());
}

TEST_CASE("sphere_sweep: a cone of spheres touches both end spheres", "[geometry]") {
  // Radius 1 at x = 0 to 0.5 at x = 4: the tube's half-angle has sin = 0.5 / 4.
  const PreparedSweep s = prepare_sweep(sweep_of(SweepSpline::linear, {{0, 0, 0}, {4, 0, 0}}, {1, 0.5}));
  const double sin_a = 0.5 / 4, cos_a = std::sqrt(1 - sin_a * sin_a);
  // The tube's surface line from the tangent point on the big sphere to the small one's.
  const Vec3 p0{sin_a, cos_a, 0}, p1 = Vec3(4, 0, 0) + 0.5 * Vec3(sin_a, cos_a, 0);
  const Vec3 mid = 0.5 * (p0 + p1);
  const Vec3 n{sin_a, cos_a, 0};
  const std::vector<Crossing> c = crossings(s, Ray{mid + 3.0 * n, -n});
  REQUIRE(c.size() == 2);
  CHECK(c[0].t == Approx(3.0).epsilon(1e-10));
  CHECK(glm::dot(glm::normalize(c[0].normal), n) == Approx(1.0).epsilon(1e-9));
}

TEST_CASE("sphere_sweep: a straight Catmull-Rom or B-spline sweep is a tube", "[geometry]") {
  for (const SweepSpline k : {SweepSpline::cubic, SweepSpline::b_spline}) {
    const PreparedSweep s =
        prepare_sweep(sweep_of(k, {{-3, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {3, 0, 0}}, {0.4, 0.4, 0.4, 0.4}));
    const std::vector<Crossing> c = crossings(s, Ray{{0.1, -5, 0.2}, {0, 1, 0}});
    REQUIRE(c.size() == 2);
    const double y = std::sqrt(0.16 - 0.04);
    CHECK(c[0].t == Approx(5 - y).epsilon(1e-9));
    CHECK(c[1].t == Approx(5 + y).epsilon(1e-9));
  }
  // POV-Ray's boxes: the written spheres, twice their radius for Catmull-Rom.
  const PreparedSweep cr = prepare_sweep(sweep_of(SweepSpline::cubic, {{-3, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {3, 0, 0}},
                                                  {0.4, 0.4, 0.4, 0.4}));
  CHECK(culling_bounds(cr).lo == Vec3(-3.8, -0.8, -0.8));
  CHECK(bounds(cr).lo.x == Approx(-1.4));
}

TEST_CASE("sphere_sweep: POV-Ray's inside test leaves a hole in a short fat segment", "[geometry]") {
  // Spheres of radius 1 at x = 0 and 0.5: points inside both have no sphere through them.
  const PreparedSweep s = prepare_sweep(sweep_of(SweepSpline::linear, {{0, 0, 0}, {0.5, 0, 0}}, {1, 1}));
  CHECK_FALSE(inside(Vec3(0.25, 0, 0), s));
  CHECK(inside(Vec3(-0.9, 0, 0), s));
  CHECK(inside(Vec3(1.4, 0, 0), s));
  const std::vector<Crossing> c = crossings(s, Ray{{-5, 0, 0}, {1, 0, 0}});
  REQUIRE(c.size() == 4);
  CHECK(c[0].t == Approx(4));
  CHECK(c[0].visible);
  CHECK(c[1].t == Approx(4.5));  // the hole: from the second sphere's surface ...
  CHECK_FALSE(c[1].visible);
  CHECK(c[2].t == Approx(6));    // ... to the first one's
  CHECK_FALSE(c[2].visible);
  CHECK(c[3].t == Approx(6.5));
  for (const Crossing& x : c) CHECK(x.toggles);
}

TEST_CASE("sphere_sweep: crossings nearer than the tolerance are not seen", "[geometry]") {
  SphereSweep sweep = sweep_of(SweepSpline::linear, {{-1, 0, 0}, {1, 0, 0}}, {0.5, 0.5});
  sweep.tolerance = 0.2;
  const PreparedSweep s = prepare_sweep(sweep);
  const std::vector<Crossing> c = crossings(s, Ray{{0, 0.6, 0}, {0, -1, 0}});
  REQUIRE(c.size() == 2);
  CHECK_FALSE(c[0].visible);  // at t = 0.1
  CHECK(c[0].toggles);
  CHECK(c[1].visible);
}

TEST_CASE("sphere_sweep: crossings agree with POV-Ray's inside test, transformed and in CSG", "[geometry]") {
  uint64_t seed = 5001;
  for (const SphereSweep& s : sample_sweeps()) check_solid_everywhere(s, seed++, 200);
}

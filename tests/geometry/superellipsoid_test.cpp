// Superellipsoids: analytic crossings (sphere, octahedron, near-box), POV-Ray's inside test and
// box, non-convex shapes with many crossings, and the seeded crossings-against-inside checks.
#include "geometry/primitives.h"

#include "tests/geometry/solid_checks.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

namespace {

std::vector<double> crossing_ts(const Superellipsoid& s, const Ray& ray) {
  CrossingList out;
  line_crossings(ray, s, -kInfinity, kInfinity, out);
  std::vector<double> t;
  for (const Crossing& c : out.items) t.push_back(c.t);
  return t;
}

}  // namespace

TEST_CASE("superellipsoid: <1, 1> is the unit sphere", "[geometry]") {
  const Superellipsoid s{1, 1};
  std::mt19937_64 rng(3);
  for (int i = 0; i < 500; i++) {
    const Vec3 o = 3.0 * random_dir(rng);
    const Ray ray{o, (0.8 * random_dir(rng) - o) * uniform(rng, 0.5, 2.0)};
    const auto sphere = intersect_span(ray, Sphere{Vec3(0.0), 1.0});
    const std::vector<double> t = crossing_ts(s, ray);
    if (!sphere) {
      CHECK(t.empty());
      continue;
    }
    if (sphere->exit.t - sphere->enter.t < 1e-6) continue;  // grazing
    REQUIRE(t.size() == 2);
    CHECK(t[0] == Approx(sphere->enter.t).epsilon(1e-10));
    CHECK(t[1] == Approx(sphere->exit.t).epsilon(1e-10));
  }
  CrossingList out;
  line_crossings(Ray{{0, 0, -5}, {0, 0, 1}}, s, -kInfinity, kInfinity, out);
  REQUIRE(out.items.size() == 2);
  CHECK(glm::normalize(out.items[0].normal).z == Approx(-1));
  CHECK(inside(Vec3(0, 0, 1), s));  // POV-Ray's tolerance: the surface is inside
  CHECK_FALSE(inside(Vec3(0, 0, 1.001), s));
}

TEST_CASE("superellipsoid: <2, 2> is the octahedron, <0.1, 0.1> nearly the cube", "[geometry]") {
  const std::vector<double> oct = crossing_ts(Superellipsoid{2, 2}, Ray{{-5, 0.2, 0.1}, {1, 0, 0}});
  REQUIRE(oct.size() == 2);
  CHECK(oct[0] == Approx(5 - 0.7));
  CHECK(oct[1] == Approx(5 + 0.7));
  // Near-box: |x|^20 = 1 - 2 * 0.5^20 on the line y = z = 0.5.
  const double x = std::pow(1.0 - 2.0 * std::pow(0.5, 20), 1.0 / 20);
  const std::vector<double> box = crossing_ts(Superellipsoid{0.1, 0.1}, Ray{{-5, 0.5, 0.5}, {1, 0, 0}});
  REQUIRE(box.size() == 2);
  CHECK(box[0] == Approx(5 - x).epsilon(1e-12));
  CHECK(box[1] == Approx(5 + x).epsilon(1e-12));
  // Rays along an edge of the near-box: its edges are rounded, at y = z = 2^(-1/20) ~ 0.966.
  CHECK(crossing_ts(Superellipsoid{0.1, 0.1}, Ray{{-5, 0.96, 0.96}, {1, 0, 0}}).size() == 2);
  CHECK(crossing_ts(Superellipsoid{0.1, 0.1}, Ray{{-5, 0.97, 0.97}, {1, 0, 0}}).empty());
  const Aabb b = bounds(Superellipsoid{1, 1});
  CHECK(b.hi == Vec3(1.0001));  // POV-Ray's box
}

TEST_CASE("superellipsoid: a star-shaped one crosses a line more than four times", "[geometry]") {
  const Superellipsoid star{4, 4};
  std::mt19937_64 rng(17);
  size_t most = 0;
  for (int i = 0; i < 2000; i++) {
    const Vec3 o = 3.0 * random_dir(rng);
    most = std::max(most, crossing_ts(star, Ray{o, glm::normalize(0.3 * random_dir(rng) - o)}).size());
  }
  CHECK(most > 4);
  CHECK(inside(Vec3(0.9, 0, 0), star));
  CHECK_FALSE(inside(Vec3(0.3, 0.3, 0), star));
}

TEST_CASE("superellipsoid: crossings agree with POV-Ray's inside test, transformed and in CSG", "[geometry]") {
  uint64_t seed = 4001;
  for (const Superellipsoid& s : {Superellipsoid{1, 1}, Superellipsoid{0.1, 0.1}, Superellipsoid{1.9, 1.9},
                                  Superellipsoid{2, 2}, Superellipsoid{0.5, 1.5}, Superellipsoid{3, 3},
                                  Superellipsoid{3.5, 0.25}, Superellipsoid{0.25, 3.5}})
    check_solid_everywhere(s, seed++, 300);
}

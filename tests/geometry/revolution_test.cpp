// Lathe, sor and ovus: analytic crossings, POV-Ray's inside tests, and seeded checks that the
// crossings agree with those inside tests along random rays, alone, transformed and in CSG.
#include "geometry/primitives.h"

#include "tests/geometry/solid_checks.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

namespace {

Lathe lathe_of(LatheSpline spline, std::vector<Vec2> points) { return Lathe{spline, std::move(points)}; }

// A tube of inner radius 1 and outer radius 2 from y = 0 to 1, as a closed linear profile.
Lathe tube() { return lathe_of(LatheSpline::linear, {{1, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 0}}); }

// The lathes of POV-Ray's templates and sample scenes, one per spline type, and two open ones.
std::vector<Lathe> sample_lathes() {
  return {
      lathe_of(LatheSpline::linear, {{2, 1}, {2, -1}, {3, -1}, {3.4, -2}, {4, -1.1}, {3.6, -0.9}, {2.6, 0}, {3.6, 0.9},
                                     {4, 1.1}, {3.4, 2}, {3, 1}, {2, 1}}),
      lathe_of(LatheSpline::quadratic, {{2, 0}, {3, 0}, {3, 5}, {2, 5}, {2, 0}}),
      lathe_of(LatheSpline::cubic, {{0.870, 0.571}, {1.325, 0.623}, {1.579, 0.404}, {1.412, 0.069}, {0.709, 0.011},
                                    {0.593, 0.236}, {0.853, 0.357}, {1.124, 0.184}, {1.274, 0.149}}),
      // objects/lathe2.pov's first shape: starts on the axis, loops, ends near it (open).
      lathe_of(LatheSpline::cubic, {{0, 0}, {0, 0}, {0.277027, 0}, {0.277027, 0}, {0.064189, 0.081081}, {0.057432, 0.256757},
                                    {0.260135, 0.422297}, {0.152027, 1}, {0.128378, 0.996622}, {0.222973, 0.452703},
                                    {0, 0.307432}, {0.023649, 0.523649}}),
      // Two Bézier segments: a closed bulb, and an open arc off the axis.
      lathe_of(LatheSpline::bezier, {{0, 0}, {1.5, 0}, {1.5, 1}, {0.5, 1.5}, {0.5, 1.5}, {0.2, 1.7}, {0.1, 2}, {0, 2}}),
      lathe_of(LatheSpline::bezier, {{1, 0}, {2, 0.5}, {2, 1.5}, {1, 2}}),
  };
}

std::vector<Sor> sample_sors() {
  return {
      Sor{{{0, 0}, {0.12, 0}, {0.62, 0.54}, {0.21, 0.83}, {0.19, 1.46}, {0.29, 1.5}, {0.46, 1.53}}, false},
      Sor{{{0.517241379, -0.132625995}, {0.249336870, 0}, {0.068965517, 0.031830239}, {0.021220159, 0.050397878},
           {0.058355438, 0.347480106}, {0.132625995, 0.381962865}, {0.196286472, 0.464190981},
           {0.238726790, 0.602122016}, {0.249336870, 0.721485411}, {0.233421751, 0.864721485},
           {0.167108753, 1}, {0.084880637, 1.055702918}},
          true},
  };
}

LineCrossings fixed_of(const CrossingList& l) {
  LineCrossings lc;
  lc.starts_inside = l.starts_inside;
  for (const Crossing& c : l.items)
    if (lc.count < kMaxCrossings) lc.c[lc.count++] = c;
  return lc;
}

std::vector<double> visible_ts(const CrossingList& l) {
  std::vector<double> t;
  for (const Crossing& c : l.items)
    if (c.visible) t.push_back(c.t);
  return t;
}

}  // namespace

TEST_CASE("lathe: a linear tube is hit on both walls, flat faces are surfaces", "[geometry]") {
  const PreparedLathe l = prepare_lathe(tube());
  CrossingList out;
  line_crossings(Ray{{-5, 0.5, 0}, {1, 0, 0}}, l, -kInfinity, kInfinity, out);
  REQUIRE(out.items.size() == 4);
  CHECK(out.items[0].t == Approx(3));
  CHECK(out.items[1].t == Approx(4));
  CHECK(out.items[2].t == Approx(6));
  CHECK(out.items[3].t == Approx(7));
  for (const Crossing& c : out.items) CHECK(c.toggles);
  // Straight down through the annulus: the top and the bottom face.
  line_crossings(Ray{{1.5, 5, 0}, {0, -1, 0}}, l, -kInfinity, kInfinity, out);
  REQUIRE(out.items.size() == 2);
  CHECK(out.items[0].t == Approx(4));
  CHECK(out.items[1].t == Approx(5));
  CHECK(out.items[0].visible);
  CHECK(std::abs(glm::normalize(out.items[0].normal).y) == Approx(1));
  // Down the hole and along the axis: nothing.
  line_crossings(Ray{{0.5, 5, 0}, {0, -1, 0}}, l, -kInfinity, kInfinity, out);
  CHECK(out.items.empty());
  line_crossings(Ray{{0, -5, 0}, {0, 1, 0}}, l, -kInfinity, kInfinity, out);
  CHECK(out.items.empty());
  // Tangent to the outer wall (z = 2): no change of inside.
  line_crossings(Ray{{-5, 0.5, 2}, {1, 0, 0}}, l, -kInfinity, kInfinity, out);
  CHECK(out.items.size() % 2 == 0);
  CHECK(inside(Vec3(1.5, 0.5, 0), l));
  CHECK(inside(Vec3(0, 0.5, -1.9), l));
  CHECK_FALSE(inside(Vec3(0.5, 0.5, 0), l));
  CHECK_FALSE(inside(Vec3(2.1, 0.5, 0), l));
  CHECK_FALSE(inside(Vec3(1.5, 1.1, 0), l));
  const Aabb b = bounds(l);
  CHECK(b.lo == Vec3(-2, 0, -2));
  CHECK(b.hi == Vec3(2, 1, 2));
}

TEST_CASE("lathe: a ray from inside the wall leaves once, then crosses the far wall", "[geometry]") {
  const PreparedLathe l = prepare_lathe(tube());
  CrossingList out;
  line_crossings(Ray{{-1.5, 0.5, 0}, {1, 0, 0}}, l, -kInfinity, kInfinity, out);
  const LineCrossings lc = fixed_of(out);
  REQUIRE(lc.count == 4);
  CHECK(lc.c[0].t == Approx(-0.5));
  CHECK(lc.c[1].t == Approx(0.5));
  CHECK(lc.c[2].t == Approx(2.5));
  CHECK(lc.c[3].t == Approx(3.5));
}

TEST_CASE("lathe: a Bezier quarter circle turns into a sphere", "[geometry]") {
  // Two cubic Bézier quarters of the unit circle (control distance 0.5523): within 3e-4 of it.
  const double k = 0.5522847498;
  const PreparedLathe l = prepare_lathe(
      lathe_of(LatheSpline::bezier, {{0, -1}, {k, -1}, {1, -k}, {1, 0}, {1, 0}, {1, k}, {k, 1}, {0, 1}}));
  std::mt19937_64 rng(77);
  for (int i = 0; i < 500; i++) {
    const Vec3 o = 3.0 * random_dir(rng);
    const Ray ray{o, glm::normalize(0.7 * random_dir(rng) - o)};
    CrossingList out;
    line_crossings(ray, l, -kInfinity, kInfinity, out);
    const auto sphere = intersect_span(ray, Sphere{Vec3(0.0), 1.0});
    const std::vector<double> t = visible_ts(out);
    if (!sphere || sphere->exit.t - sphere->enter.t < 0.05) continue;
    REQUIRE(t.size() == 2);
    CHECK(std::abs(t[0] - sphere->enter.t) < 1e-3);
    CHECK(std::abs(t[1] - sphere->exit.t) < 1e-3);
  }
}

TEST_CASE("lathe: horizontal rays agree with slightly tilted ones", "[geometry]") {
  for (const Lathe& shape : sample_lathes()) {
    const PreparedLathe l = prepare_lathe(shape);
    std::mt19937_64 rng(5);
    for (int i = 0; i < 200; i++) {
      const double y = uniform(rng, l.height_lo, l.height_hi);
      const double a = uniform(rng, 0, 2 * kPi);
      const Vec3 d{std::cos(a), 0, std::sin(a)};
      const Vec3 o = Vec3(0, y, 0) + uniform(rng, -l.radius_hi, l.radius_hi) * Vec3(-d.z, 0, d.x) - 10.0 * d;
      CrossingList flat, tilted;
      line_crossings(Ray{o, d}, l, -kInfinity, kInfinity, flat);
      line_crossings(Ray{o - Vec3(0, 1e-5, 0), glm::normalize(d + Vec3(0, 1e-6, 0))}, l, -kInfinity, kInfinity, tilted);
      const std::vector<double> a_t = visible_ts(flat), b_t = visible_ts(tilted);
      INFO("ray " << i);
      REQUIRE(a_t.size() == b_t.size());
      for (size_t k = 0; k < a_t.size(); k++) CHECK(std::abs(a_t[k] - b_t[k]) < 1e-3);
    }
  }
}

TEST_CASE("lathe: crossings agree with POV-Ray's inside test, transformed and in CSG", "[geometry]") {
  uint64_t seed = 1001;
  for (const Lathe& l : sample_lathes()) check_solid_everywhere(l, seed++, 300);
}

TEST_CASE("sor: a cylinder's side and caps - open keeps the inside but hides the caps", "[geometry]") {
  Sor s{{{1, -1}, {1, 0}, {1, 1}, {1, 2}}, false};
  const PreparedSor closed = prepare_sor(s);
  CrossingList out;
  line_crossings(Ray{{-5, 0.5, 0}, {1, 0, 0}}, closed, -kInfinity, kInfinity, out);
  REQUIRE(out.items.size() == 2);
  CHECK(out.items[0].t == Approx(4));
  CHECK(out.items[1].t == Approx(6));
  line_crossings(Ray{{0.5, 5, 0}, {0, -1, 0}}, closed, -kInfinity, kInfinity, out);
  REQUIRE(out.items.size() == 2);
  CHECK(out.items[0].t == Approx(4));
  CHECK(out.items[0].visible);
  CHECK(glm::normalize(out.items[0].normal).y == Approx(1));
  s.open = true;
  const PreparedSor open = prepare_sor(s);
  line_crossings(Ray{{0.5, 5, 0}, {0, -1, 0}}, open, -kInfinity, kInfinity, out);
  REQUIRE(out.items.size() == 2);
  CHECK_FALSE(out.items[0].visible);
  CHECK(out.items[0].toggles);
  CHECK(inside(Vec3(0.5, 0.5, 0), open));  // open: the inside stays POV-Ray's
  CHECK(inside(Vec3(1, 1, 0), closed));    // the surface counts as inside
  CHECK_FALSE(inside(Vec3(1.01, 0.5, 0), closed));
  CHECK_FALSE(inside(Vec3(0, 1.01, 0), closed));
  // Horizontal ray: one circle.
  line_crossings(Ray{{0, 0.25, -3}, {0, 0, 1}}, closed, -kInfinity, kInfinity, out);
  REQUIRE(out.items.size() == 2);
  CHECK(out.items[0].t == Approx(2));
}

TEST_CASE("sor: points on a cone give the cone exactly", "[geometry]") {
  // x = y + 1: x² is quadratic in y, which the segments' cubics reproduce.
  const PreparedSor s = prepare_sor(Sor{{{1, 0}, {2, 1}, {3, 2}, {4, 3}, {5, 4}}, false});
  std::mt19937_64 rng(9);
  for (int i = 0; i < 300; i++) {
    const double y = uniform(rng, 1.05, 2.95);
    CrossingList out;
    line_crossings(Ray{{-10, y, 0.3}, {1, 0, 0}}, s, -kInfinity, kInfinity, out);
    REQUIRE(out.items.size() == 2);
    const double x = std::sqrt((y + 1) * (y + 1) - 0.09);
    CHECK(out.items[0].t == Approx(10 - x).epsilon(1e-10));
    CHECK(out.items[1].t == Approx(10 + x).epsilon(1e-10));
  }
  CHECK(sor_bad_point(Sor{{{1, 0}, {2, 1}, {3, 1}, {4, 3}}, false}) == 2);  // heights must rise
  CHECK(sor_bad_point(Sor{{{1, 0}, {-2, 1}, {3, 2}, {4, 3}}, false}) == 1);
  CHECK(sor_bad_point(Sor{{{1, 0}, {2, 1}, {3, 2}, {4, 3}}, false}) == -1);
}

TEST_CASE("sor: crossings agree with POV-Ray's inside test, transformed and in CSG", "[geometry]") {
  uint64_t seed = 2001;
  for (const Sor& s : sample_sors()) check_solid_everywhere(s, seed++, 300);
}

TEST_CASE("ovus: two spheres joined by the band, POV-Ray's inside and box", "[geometry]") {
  const PreparedOvus o = prepare_ovus(Ovus{1.0, 0.6});
  CHECK(o.connecting == Approx(2.0));
  CHECK(o.vertical == Approx(0.02));
  CHECK(o.band_lo == Approx(-0.02));
  CHECK(o.band_hi == Approx(1.42));
  const LineCrossings down = line_crossings(Ray{{0, 5, 0}, {0, -1, 0}}, o);
  REQUIRE(down.count == 2);
  CHECK(down.c[0].t == Approx(5 - 1.6));
  CHECK(down.c[1].t == Approx(6));
  // At y = 0 the band is slightly wider than the bottom sphere.
  const double rho = std::sqrt(4.0 - 0.02 * 0.02) - o.horizontal;
  const LineCrossings across = line_crossings(Ray{{-5, 0, 0}, {1, 0, 0}}, o);
  REQUIRE(across.count == 2);
  CHECK(across.c[0].t == Approx(5 - rho).epsilon(1e-12));
  CHECK(across.c[1].t == Approx(5 + rho).epsilon(1e-12));
  // The band's circle is centred at y = 0.02, so its normal there leans down a little.
  CHECK(glm::normalize(across.c[0].normal).x == Approx(-(rho + o.horizontal) / 2.0));
  CHECK(inside(Vec3(0, 1.5, 0), o));
  CHECK(inside(Vec3(1.00005, 0, 0), o));
  CHECK_FALSE(inside(Vec3(0, 1.61, 0), o));
  CHECK_FALSE(inside(Vec3(0, 1.6, 0), o));  // the surface counts as outside
  const Aabb b = bounds(o);
  CHECK(b.lo.x == Approx(-(2.0 - o.horizontal)));
  CHECK(b.hi.y == Approx(1.6));
  // The band meets each sphere where its circle touches the sphere's.
  for (const double y : {o.band_lo, o.band_hi}) {
    const double band = std::sqrt(4.0 - (y - o.vertical) * (y - o.vertical)) - o.horizontal;
    const double sphere = y < 0.5 ? std::sqrt(1 - y * y) : std::sqrt(0.36 - (y - 1) * (y - 1));
    CHECK(band == Approx(sphere).epsilon(1e-9));
  }
}

TEST_CASE("ovus: crossings agree with POV-Ray's inside test, transformed and in CSG", "[geometry]") {
  uint64_t seed = 3001;
  for (const Ovus& o : {Ovus{1.0, 0.6}, Ovus{1.0, 1.5}, Ovus{0.5, 0.05}, Ovus{1, 1}})
    check_solid_everywhere(o, seed++, 300);
}

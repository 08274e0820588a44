#include "geometry/csg.h"
#include "geometry/primitives.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

#include <complex>

using namespace solidray;
using namespace solidray::test;

namespace {

PreparedFractal fractal(const Vec4& c, FractalAlgebra algebra, FractalFunction f, int iterations = 12,
                        double precision = 20.0) {
  JuliaFractal j;
  j.julia = c;
  j.algebra = algebra;
  j.function = f;
  j.max_iteration = iterations;
  j.precision = 1.0 / precision;
  PrepareContext ctx;
  return prepare(j, Transform{}, ctx).geom;
}

CrossingList crossings(const Ray& ray, const PreparedFractal& f, double t_lo = 1e-4) {
  CrossingList out;
  line_crossings(ray, f, t_lo, kInfinity, out);
  return out;
}

// The inside test of a hypercomplex z -> f(z) + c computed independently, in duplex form (two
// complex numbers, std::complex), for a point with w = 0.
using C = std::complex<double>;
bool duplex_inside(C (*f)(C), const Vec4& c, const Vec3& p, int iterations) {
  C a(p.x, p.y + p.z), b(p.x, p.y - p.z);
  const C ca(c.x - c.w, c.y + c.z), cb(c.x + c.w, c.y - c.z);
  for (int i = 0; i < iterations; i++) {
    if ((std::norm(a) + std::norm(b)) / 2.0 > 16.0) return false;
    a = f(a) + ca;
    b = f(b) + cb;
  }
  return true;
}

}  // namespace

TEST_CASE("julia: with c = 0 the quaternion set is the unit ball", "[geometry]") {
  const PreparedFractal f = fractal(Vec4(0.0), FractalAlgebra::quaternion, FractalFunction::sqr);
  CHECK(f.radius == Approx(1.0).margin(1e-6));
  CHECK(inside(Vec3(0.5, 0.5, 0.5), f));
  CHECK_FALSE(inside(Vec3(0.6, 0.6, 0.6), f));
  // Through the centre: in at the sphere, to the marcher's 1e-7. The set reaches its bounding
  // sphere, where the marcher stops before seeing the way out (POV-Ray shows no surface there
  // either): the state changes there with no visible surface.
  const Ray ray{{0, 0, -5}, {0, 0, 1}};
  const CrossingList c = crossings(ray, f);
  REQUIRE(c.items.size() == 2);
  CHECK_FALSE(c.starts_inside);
  CHECK(c.items[0].t == Approx(4.0).margin(1e-6));
  CHECK(c.items[0].visible);
  CHECK(c.items[1].t == Approx(6.0).margin(1e-6));
  CHECK_FALSE(c.items[1].visible);
  CHECK(std::abs(glm::normalize(c.items[0].normal).z) == Approx(1.0).margin(1e-6));
  // From inside, the way out; first_crossing stops at the first crossing.
  const CrossingList out = crossings(Ray{{0.2, 0, 0}, {1, 0, 0}}, f);
  REQUIRE(out.items.size() == 1);
  CHECK(out.starts_inside);
  CHECK(out.items[0].t == Approx(0.8).margin(1e-6));
  CrossingList scratch;
  const auto first = first_crossing(ray, f, 1e-4, kInfinity, false, scratch);
  REQUIRE(first);
  CHECK(first->t == c.items[0].t);
  CHECK_FALSE(first_crossing(Ray{{0, 2, -5}, {0, 0, 1}}, f, 1e-4, kInfinity, false, scratch));
  CHECK(bounds(f).hi.x == Approx(1.0).margin(1e-6));
}

TEST_CASE("julia: with c = 0 the hypercomplex set is two crossed cylinders", "[geometry]") {
  // z² squares both duplex parts x + i(y ± z): bounded where x² + (y ± z)² <= 1 for both signs.
  const PreparedFractal f = fractal(Vec4(0.0), FractalAlgebra::hypercomplex, FractalFunction::sqr, 30);
  CHECK(bounds(f).hi.x == 4.0);
  CHECK(inside(Vec3(0.99, 0, 0), f));
  CHECK_FALSE(inside(Vec3(0.2, 0.5, 0.5), f));  // x² + (y + z)² = 1.04
  CHECK(inside(Vec3(0.2, 0.48, 0.48), f));
  // Along the diagonal y = z the set ends where (2y)² = 1.
  const Vec3 d = glm::normalize(Vec3(0, 1, 1));
  const CrossingList c = crossings(Ray{-3.0 * d, d}, f);
  REQUIRE(c.items.size() == 2);
  CHECK(c.items[0].t == Approx(3.0 - 0.5 * std::sqrt(2.0)).margin(1e-5));
  CHECK(c.items[1].t == Approx(3.0 + 0.5 * std::sqrt(2.0)).margin(1e-5));
}

TEST_CASE("julia: hypercomplex functions match a duplex std::complex iteration", "[geometry]") {
  struct Case {
    FractalFunction f;
    C (*ref)(C);
    Vec4 c{0.3, 0.2, -0.1, 0.0};
  };
  const Case cases[] = {
      {FractalFunction::exp, [](C z) { return std::exp(z); }, {-1.5, 0.1, 0, 0}},
      {FractalFunction::ln, [](C z) { return std::log(z); }},
      {FractalFunction::sin, [](C z) { return std::sin(z); }},   {FractalFunction::cos, [](C z) { return std::cos(z); }},
      {FractalFunction::sinh, [](C z) { return std::sinh(z); }},
      {FractalFunction::cosh, [](C z) { return std::cosh(z); }, {-0.5, 0.2, 0, 0}},
      {FractalFunction::tan, [](C z) { return std::tan(z); }},   {FractalFunction::tanh, [](C z) { return std::tanh(z); }},
      {FractalFunction::asin, [](C z) { return std::asin(z); }}, {FractalFunction::atan, [](C z) { return std::atan(z); }},
      {FractalFunction::asinh, [](C z) { return std::asinh(z); }},
      {FractalFunction::atanh, [](C z) { return std::atanh(z); }},
      {FractalFunction::reciprocal, [](C z) { return 1.0 / z; }},
  };
  std::mt19937_64 rng(7);
  for (const Case& k : cases) {
    const Vec4 c = k.c;
    const PreparedFractal f = fractal(c, FractalAlgebra::hypercomplex, k.f, 5);
    int agree = 0, in = 0;
    const int n = 2000;
    for (int i = 0; i < n; i++) {
      // z = y: POV-Ray's inside test of the functions starts from z = y (kept), moot here.
      const double x = uniform(rng, -2, 2), y = uniform(rng, -2, 2);
      const Vec3 p(x, y, y);
      const bool mine = inside(p, f);
      agree += mine == duplex_inside(k.ref, c, p, 5);
      in += mine;
    }
    INFO("function " << int(k.f) << ": " << agree << " of " << n << " agree, " << in << " inside");
    CHECK(agree >= n * 99 / 100);
    CHECK(in > 20);
  }
  // pwr(2, 0) is squaring: the same set as sqr's duplex form.
  JuliaFractal p;
  p.julia = Vec4(-0.4, 0.5, 0.1, 0);
  p.algebra = FractalAlgebra::hypercomplex;
  p.function = FractalFunction::pwr;
  p.exponent = Vec2(2.0, 0.0);
  p.max_iteration = 6;
  PrepareContext ctx;
  const PreparedFractal pw = prepare(p, Transform{}, ctx).geom;
  int agree = 0;
  for (int i = 0; i < 2000; i++) {
    const double x = uniform(rng, -2, 2), y = uniform(rng, -2, 2);
    agree += inside(Vec3(x, y, y), pw) == duplex_inside([](C z) { return z * z; }, p.julia, Vec3(x, y, y), 6);
  }
  CHECK(agree >= 1980);
}

TEST_CASE("julia: the inside test of the hypercomplex functions starts from z = y, as POV-Ray's", "[geometry]") {
  const PreparedFractal f = fractal(Vec4(0.3, 0.2, -0.1, 0.0), FractalAlgebra::hypercomplex, FractalFunction::sin, 5);
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200; i++) {
    const Vec3 p = rand_point(rng, 1.5);
    CHECK(inside(p, f) == inside(Vec3(p.x, p.y, p.y), f));
  }
}

TEST_CASE("julia property: the marcher's crossings agree with the inside test", "[geometry]") {
  const uint64_t seed = 1717;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  // Sets with thin parts are missed between steps, as POV-Ray misses them; smooth ones are not.
  const PreparedFractal sets[] = {
      fractal(Vec4(-0.083, 0.0, -0.83, -0.025), FractalAlgebra::quaternion, FractalFunction::sqr, 8, 20),
      fractal(Vec4(-0.2, 0.4, 0.1, 0.0), FractalAlgebra::quaternion, FractalFunction::cube, 6, 20),
      fractal(Vec4(0.2, 0.1, 0.59, -0.2), FractalAlgebra::hypercomplex, FractalFunction::sqr, 7, 20)};
  for (const PreparedFractal& f : sets) {
    int checked = 0, agree = 0, crossed = 0;
    CrossingList list;
    for (int r = 0; r < 400; r++) {
      const Vec3 o = 5.0 * random_dir(rng);
      const Ray ray{o, glm::normalize(rand_point(rng, 0.6) - o)};
      line_crossings(ray, f, 1e-4, kInfinity, list);
      bool state = list.starts_inside;
      double t = 1e-4;
      for (size_t i = 0; i <= list.items.size(); i++) {
        const double next = i < list.items.size() ? list.items[i].t : t + 1.0;
        if (next - t > 1e-5) {
          agree += inside(ray_at(ray, 0.5 * (t + next)), f) == state;
          checked++;
        }
        if (i < list.items.size()) state = !state, t = next, crossed++;
      }
    }
    INFO(agree << " of " << checked << " agree, " << crossed << " crossings");
    CHECK(crossed > 200);
    CHECK(agree >= checked * 95 / 100);
  }
}

TEST_CASE("julia: in CSG with a box and a sphere", "[geometry]") {
  // The unit ball (c = 0) cut by a box to x < 0.5, joined with a sphere at x = 3.
  ShapeSet set;
  JuliaFractal j;
  j.julia = Vec4(0.0);
  const int ball = add(set, j);
  const int box = add(set, Box{{-3, -3, -3}, {0.5, 3, 3}});
  const int cut = add_csg(set, CsgOp::intersection_op, {ball, box});
  const int sphere = add(set, Sphere{{3, 0, 0}, 0.5});
  const SceneGeometry geo = build_root(set, add_csg(set, CsgOp::union_op, {cut, sphere}));
  const auto hits = all_hits(geo, Ray{{-5, 0, 0}, {1, 0, 0}});
  REQUIRE(hits.size() == 4);
  CHECK(hits[0].point.x == Approx(-1.0).margin(1e-6));
  CHECK(hits[0].shape == ball);
  CHECK(hits[1].point.x == Approx(0.5));
  CHECK(hits[1].shape == box);
  CHECK(hits[2].point.x == Approx(2.5));
  CHECK(inside_any(geo, Vec3(0, 0.5, 0)));
  CHECK_FALSE(inside_any(geo, Vec3(0.7, 0, 0)));
  // Scaled by 2 through its transform (its way out lies on the bounding sphere: not seen).
  ShapeSet s2;
  const SceneGeometry g2 = build_root(s2, add(s2, j, scaling({2, 2, 2})));
  const auto h2 = all_hits(g2, Ray{{0, 0, -5}, {0, 0, 1}});
  REQUIRE(h2.size() == 1);
  CHECK(h2[0].t == Approx(3.0).margin(1e-5));
}

#include "geometry/polynomial.h"
#include "geometry/primitives.h"

#include <catch2/catch.hpp>

#include <random>

using namespace solidray;

namespace {

// A polynomial from (i, j, k, coefficient) terms, placed in POV-Ray's coefficient order.
Polynomial polynomial_of(int order, std::initializer_list<std::tuple<int, int, int, double>> terms) {
  Polynomial p;
  p.order = order;
  p.coeffs.assign(polynomial_terms(order), 0.0);
  for (const auto& [xi, yj, zk, c] : terms) p.coeffs[polynomial_term_index(order, xi, yj, zk)] = c;
  return p;
}
PreparedPolynomial make_polynomial(int order, std::initializer_list<std::tuple<int, int, int, double>> terms) {
  return prepare_polynomial(polynomial_of(order, terms));
}

// Every crossing of the whole line.
CrossingList all_crossings(const Ray& ray, const PreparedPolynomial& p) {
  CrossingList out;
  line_crossings(ray, p, -kInfinity, kInfinity, out);
  return out;
}

// The torus (x²+y²+z²+R²-r²)² - 4R²(x²+z²) expanded.
PreparedPolynomial torus_polynomial(double R, double r) {
  const double c = R * R - r * r;
  return make_polynomial(4, {{4, 0, 0, 1},          {0, 4, 0, 1},          {0, 0, 4, 1},
                             {2, 2, 0, 2},          {2, 0, 2, 2},          {0, 2, 2, 2},
                             {2, 0, 0, 2 * c - 4 * R * R}, {0, 2, 0, 2 * c}, {0, 0, 2, 2 * c - 4 * R * R},
                             {0, 0, 0, c * c}});
}

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return glm::normalize(Vec3(n(rng), n(rng), n(rng)));
}

}  // namespace

TEST_CASE("polynomial: coefficient order and count follow POV-Ray", "[geometry]") {
  CHECK(polynomial_terms(2) == 10);
  CHECK(polynomial_terms(3) == 20);
  CHECK(polynomial_terms(4) == 35);
  // quartic: A1 x^4, A2 x^3 y, A3 x^3 z, A4 x^3, A5 x^2 y^2 ... A35 constant.
  const Polynomial p = polynomial_of(4, {{3, 1, 0, 7}, {2, 2, 0, 5}, {0, 0, 0, -1}});
  CHECK(p.coeffs[1] == 7);
  CHECK(p.coeffs[4] == 5);
  CHECK(p.coeffs[34] == -1);
}

TEST_CASE("polynomial: a sphere as poly order 2 crosses where the sphere does", "[geometry]") {
  const PreparedPolynomial p = make_polynomial(2, {{2, 0, 0, 1}, {0, 2, 0, 1}, {0, 0, 2, 1}, {0, 0, 0, -4}});
  const Sphere s{Vec3(0.0), 2.0};
  std::mt19937 rng(7);
  for (int i = 0; i < 500; i++) {
    const Ray ray{random_unit(rng) * 5.0, random_unit(rng) * (0.5 + i % 3)};
    const CrossingList a = all_crossings(ray, p);
    const LineCrossings b = line_crossings(ray, s);
    INFO("ray " << i);
    REQUIRE(int(a.items.size()) == b.count);
    CHECK(a.starts_inside == b.starts_inside);
    for (int k = 0; k < b.count; k++) {
      CHECK(a.items[k].t == Approx(b.c[k].t).epsilon(1e-9));
      CHECK(glm::dot(glm::normalize(a.items[k].normal), glm::normalize(b.c[k].normal)) == Approx(1.0).epsilon(1e-9));
    }
  }
  CHECK(inside(Vec3(0.0), p));
  CHECK(inside(Vec3(2, 0, 0), p));  // POV-Ray's tolerance makes the surface inside
  CHECK_FALSE(inside(Vec3(2.01, 0, 0), p));
}

TEST_CASE("polynomial: a quartic torus crosses where the torus primitive does", "[geometry]") {
  const PreparedPolynomial p = torus_polynomial(1.0, 0.3);
  const Torus t{1.0, 0.3};
  std::mt19937 rng(11);
  int crossings = 0;
  for (int i = 0; i < 2000; i++) {
    // Rays from outside aimed near the torus, so that many cross it twice or four times.
    const Vec3 target = random_unit(rng) * 1.1;
    const Vec3 origin = random_unit(rng) * 6.0;
    const Ray ray{origin, target - origin};
    const CrossingList a = all_crossings(ray, p);
    const LineCrossings b = line_crossings(ray, t);
    INFO("ray " << i);
    REQUIRE(int(a.items.size()) == b.count);
    for (int k = 0; k < b.count; k++) {
      CHECK(a.items[k].t == Approx(b.c[k].t).epsilon(1e-7));
      CHECK(glm::dot(glm::normalize(a.items[k].normal), glm::normalize(b.c[k].normal)) == Approx(1.0).epsilon(1e-6));
    }
    crossings += b.count;
  }
  CHECK(crossings > 1000);
  CHECK(inside(Vec3(1, 0, 0), p));
  CHECK_FALSE(inside(Vec3(0, 0, 0), p));
  CHECK(is_unbounded(bounds(p)));
}

TEST_CASE("polynomial: a ray along an asymptotic direction loses its leading terms", "[geometry]") {
  // x^2 - y - 1 (a parabolic cylinder, written as a cubic with zero cubic terms): a ray along y
  // sees a linear polynomial with one crossing.
  const PreparedPolynomial p = make_polynomial(3, {{2, 0, 0, 1}, {0, 1, 0, -1}, {0, 0, 0, -1}});
  const CrossingList lc = all_crossings(Ray{{0.5, -5, 0}, {0, 1, 0}}, p);
  REQUIRE(lc.items.size() == 1);
  CHECK(lc.items[0].t == Approx(5.0 - 0.75));
  CHECK_FALSE(lc.starts_inside);  // far below, x² - y - 1 > 0
}

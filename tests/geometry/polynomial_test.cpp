#include "geometry/csg.h"
#include "geometry/polynomial.h"
#include "geometry/primitives.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <random>

using namespace solidray;
using solidray::test::add;
using solidray::test::add_csg;
using solidray::test::all_hits;
using solidray::test::build_root;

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

// The polynomial's value at x on the line y = 0.3, z = 0 (for the ten-root test).
double eval_at(const PreparedPolynomial& p, double x) { return polynomial_value(p, Vec3(x, 0.3, 0)); }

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

namespace {

// (x² + y² + z²)^n - 1 (the unit sphere as a polynomial of order 2n), times x when `times_x`.
PreparedPolynomial sphere_power(int n, bool times_x) {
  const int order = 2 * n + (times_x ? 1 : 0);
  Polynomial p;
  p.order = order;
  p.coeffs.assign(polynomial_terms(order), 0.0);
  auto factorial = [](int k) { double f = 1; for (int i = 2; i <= k; i++) f *= i; return f; };
  for (int a = 0; a <= n; a++)
    for (int b = 0; a + b <= n; b++) {
      const int c = n - a - b;
      p.coeffs[polynomial_term_index(order, 2 * a + (times_x ? 1 : 0), 2 * b, 2 * c)] +=
          factorial(n) / (factorial(a) * factorial(b) * factorial(c));
    }
  p.coeffs[polynomial_term_index(order, times_x ? 1 : 0, 0, 0)] -= 1.0;
  return prepare_polynomial(p);
}

}  // namespace

TEST_CASE("polynomial: orders 6 to 14 of the unit sphere cross where the sphere does", "[geometry]") {
  const Sphere s{Vec3(0.0), 1.0};
  std::mt19937 rng(21);
  for (int n : {3, 5, 7}) {
    const PreparedPolynomial p = sphere_power(n, false);
    for (int i = 0; i < 300; i++) {
      const Ray ray{random_unit(rng) * 4.0, random_unit(rng) * (0.5 + i % 3)};
      const CrossingList a = all_crossings(ray, p);
      const LineCrossings b = line_crossings(ray, s);
      INFO("order " << 2 * n << " ray " << i);
      REQUIRE(int(a.items.size()) == b.count);
      for (int k = 0; k < b.count; k++) CHECK(a.items[k].t == Approx(b.c[k].t).epsilon(1e-7));
    }
    CHECK(inside(Vec3(0.3, 0.4, 0.5), p));
    CHECK_FALSE(inside(Vec3(0.75, 0.7, 0.1), p));
  }
}

TEST_CASE("polynomial: order 15 lists more than four crossings", "[geometry]") {
  // x ((x² + y² + z²)^7 - 1): the plane x = 0 and the unit sphere.
  const PreparedPolynomial p = sphere_power(7, true);
  const CrossingList c = all_crossings(Ray{{-3, 0.1, 0.2}, {1, 0, 0}}, p);
  const double h = std::sqrt(1 - 0.05);
  REQUIRE(c.items.size() == 3);
  CHECK(c.items[0].t == Approx(3 - h));
  CHECK(c.items[1].t == Approx(3.0));
  CHECK(c.items[2].t == Approx(3 + h));
  // Ten roots along x: prod (x - k), k = 1 .. 10, and a window keeps the ones within it.
  Polynomial ten;
  ten.order = 10;
  ten.coeffs.assign(polynomial_terms(10), 0.0);
  double prod[11] = {1};
  for (int k = 1; k <= 10; k++)
    for (int e = k; e >= 0; e--) prod[e] = (e > 0 ? prod[e - 1] : 0.0) - k * prod[e];
  for (int e = 0; e <= 10; e++) ten.coeffs[polynomial_term_index(10, e, 0, 0)] = prod[e];
  const PreparedPolynomial tp = prepare_polynomial(ten);
  const CrossingList all = all_crossings(Ray{{0, 0.3, 0}, {1, 0, 0}}, tp);
  REQUIRE(all.items.size() == 10);
  // Wilkinson's lesson: the coefficients' rounding alone moves these roots by ~1e-8.
  for (int k = 0; k < 10; k++) CHECK(all.items[k].t == Approx(k + 1.0).epsilon(1e-7));
  CrossingList window;
  line_crossings(Ray{{0, 0.3, 0}, {1, 0, 0}}, tp, 3.5, 7.5, window);
  REQUIRE(window.items.size() == 4);
  CHECK(window.items[0].t == Approx(4.0));
  CHECK(window.starts_inside == (eval_at(tp, 3.6) < 0));
}

TEST_CASE("polynomial: rays far from a high-order solid find no rounding-noise roots", "[geometry]") {
  // x^12 + y^12 + z^12 = 1 seen from far away: the leading coefficient is tiny against the others
  // but not noise; dropping it (as a relative test does) invents roots.
  Polynomial p;
  p.order = 12;
  p.coeffs.assign(polynomial_terms(12), 0.0);
  p.coeffs[polynomial_term_index(12, 12, 0, 0)] = 1;
  p.coeffs[polynomial_term_index(12, 0, 12, 0)] = 1;
  p.coeffs[polynomial_term_index(12, 0, 0, 12)] = 1;
  p.coeffs[polynomial_term_index(12, 0, 0, 0)] = -1;
  const PreparedPolynomial pp = prepare_polynomial(p);
  std::mt19937 rng(5);
  for (int i = 0; i < 500; i++) {
    const Vec3 o = random_unit(rng) * 40.0;
    const Vec3 d = glm::normalize(random_unit(rng) * 30.0 - o);  // passing 10 to 70 units away
    const CrossingList c = all_crossings(Ray{o, d}, pp);
    const Vec3 q = o - glm::dot(o, d) * d;  // the nearest point to the origin
    if (glm::length(q) > 2.0) CHECK(c.items.empty());
  }
}

TEST_CASE("polynomial property: crossings agree with the inside test under transforms", "[geometry]") {
  const uint64_t seed = 31337;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  const PreparedPolynomial solids[] = {sphere_power(3, false), torus_polynomial(1.0, 0.3), sphere_power(4, true)};
  int checked = 0, which = 0;
  for (const PreparedPolynomial& p : solids) {
    INFO("solid " << which++);
    ShapeSet set;
    Polynomial desc;
    desc.order = p.order;
    desc.coeffs = p.coeffs;
    const Transform world =
        then(scaling({solidray::test::uniform(rng, 0.5, 1.5), 1.0, solidray::test::uniform(rng, 0.5, 1.5)}),
             rotation({30, 60, 10}));
    const int id = add(set, desc, world);
    CsgProgram prog;
    const int node = compile_shape(set, id, CompileParent{}, false, prog);
    CsgScratch sc;
    for (int r = 0; r < 300; r++) {
      const Vec3 o = 4.0 * solidray::test::random_dir(rng);
      const Ray ray{o, glm::normalize(solidray::test::rand_point(rng, 0.8) - o)};
      const CsgSpans s = evaluate(prog, node, make_csg_ray(ray), 0.0, kInfinity, 0, sc);
      bool state = s.starts_inside;
      double t = 0.0;
      for (int i = s.begin; i <= s.end; i++) {
        const double next = i < s.end ? sc.events[i].t : t + 10.0;
        // Skip slivers, and points within POV-Ray's inside tolerance of the surface (near the
        // plane x = 0 of the third solid its inside test and the sign of the value differ).
        const Vec3 mid = ray_at(ray, 0.5 * (t + next));
        if (next - t > 1e-6 && std::abs(polynomial_value(p, apply_point(world.inv, mid))) > 1e-3) {
          CHECK(inside(prog, node, mid) == state);
          checked++;
        }
        if (i < s.end) state = sc.events[i].inside_after, t = next;
      }
      sc.events.resize(s.begin);
    }
  }
  CHECK(checked > 1500);
}

TEST_CASE("polynomial: an order-6 solid in CSG with a box and a sphere", "[geometry]") {
  ShapeSet set;
  Polynomial desc;
  const PreparedPolynomial sixth = sphere_power(3, false);
  desc.order = 6;
  desc.coeffs = sixth.coeffs;
  const int ball = add(set, desc);
  const int box = add(set, Box{{-3, -3, -3}, {0.5, 3, 3}});
  const int cut = add_csg(set, CsgOp::difference_op, {ball, box});
  const int sphere = add(set, Sphere{{3, 0, 0}, 0.5});
  const SceneGeometry geo = build_root(set, add_csg(set, CsgOp::union_op, {cut, sphere}));
  const auto hits = all_hits(geo, Ray{{-5, 0, 0}, {1, 0, 0}});
  REQUIRE(hits.size() == 4);
  CHECK(hits[0].point.x == Approx(0.5));
  CHECK(hits[0].shape == box);
  CHECK(hits[0].normal.x == Approx(-1.0));
  CHECK(hits[1].point.x == Approx(1.0));
  CHECK(hits[1].shape == ball);
  CHECK(hits[2].point.x == Approx(2.5));
}

namespace {

// ---- the alternative measured against: Sturm sequences (POV-Ray's polysolve, reimplemented
// here for the comparison only) ----

struct SturmSequence {
  Poly p[kMaxPolyDegree + 1];
  int count = 0;
};

// The remainder of a / b (degrees as given), its rounding noise cut at `tiny` of its size.
Poly remainder(Poly a, const Poly& b) {
  for (int k = a.degree; k >= b.degree; k--) {
    const double q = a.c[k] / b.c[b.degree];
    for (int j = 0; j <= b.degree; j++) a.c[k - b.degree + j] -= q * b.c[j];
  }
  Poly r;
  r.degree = std::max(b.degree - 1, 0);
  double largest = 0.0;
  for (int k = 0; k <= r.degree; k++) r.c[k] = a.c[k], largest = std::max(largest, std::abs(a.c[k]));
  while (r.degree > 0 && std::abs(r.c[r.degree]) <= 1e-12 * largest) r.degree--;
  return r;
}

SturmSequence sturm_sequence(const Poly& p) {
  SturmSequence s;
  s.p[s.count++] = p;
  s.p[s.count++] = derivative(p);
  while (s.p[s.count - 1].degree > 0) {
    Poly r = remainder(s.p[s.count - 2], s.p[s.count - 1]);
    const double scale = std::abs(r.c[r.degree]);
    if (scale == 0.0) break;
    for (int k = 0; k <= r.degree; k++) r.c[k] = -r.c[k] / scale;
    s.p[s.count++] = r;
  }
  return s;
}

int sign_variations(const SturmSequence& s, double x) {
  int changes = 0;
  double last = 0.0;
  for (int i = 0; i < s.count; i++) {
    const double v = eval(s.p[i], x);
    if (v == 0.0) continue;
    if (last != 0.0 && (v < 0.0) != (last < 0.0)) changes++;
    last = v;
  }
  return changes;
}

// Roots in (lo, hi): bisect until each interval holds one, then bisect that one to convergence.
void sturm_isolate(const SturmSequence& s, double lo, double hi, int vlo, int vhi, int depth, std::vector<double>& out) {
  const int n = vlo - vhi;
  if (n <= 0) return;
  if (n == 1 || depth > 60) {
    double flo = eval(s.p[0], lo), fhi = eval(s.p[0], hi);
    if ((flo < 0.0) == (fhi < 0.0)) return;  // an even root: no crossing
    for (int i = 0; i < 100 && hi - lo > 1e-15 * std::max(1.0, std::abs(lo)); i++) {
      const double m = 0.5 * (lo + hi), fm = eval(s.p[0], m);
      if ((fm < 0.0) == (flo < 0.0)) lo = m, flo = fm;
      else hi = m;
    }
    out.push_back(0.5 * (lo + hi));
    return;
  }
  const double m = 0.5 * (lo + hi);
  const int vm = sign_variations(s, m);
  sturm_isolate(s, lo, m, vlo, vm, depth + 1, out);
  sturm_isolate(s, m, hi, vm, vhi, depth + 1, out);
}

// A polynomial with the given real roots and complex pairs (re ± i im), scaled by k.
Poly poly_with_roots(const std::vector<double>& real, const std::vector<std::pair<double, double>>& pairs, double k) {
  Poly p;
  p.c[0] = k;
  auto times = [&](const double* f, int n) {  // p *= f (n + 1 coefficients)
    Poly q;
    q.degree = p.degree + n;
    for (int i = 0; i <= p.degree; i++)
      for (int j = 0; j <= n; j++) q.c[i + j] += p.c[i] * f[j];
    p = q;
  };
  for (double r : real) {
    const double f[2] = {-r, 1.0};
    times(f, 1);
  }
  for (const auto& [re, im] : pairs) {
    const double f[3] = {re * re + im * im, -2.0 * re, 1.0};
    times(f, 2);
  }
  return p;
}

// Thread CPU seconds: steadier than wall time on a shared machine.
double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace

TEST_CASE("polynomial solver: derivative isolation against Sturm sequences (timing)", "[.bench]") {
  // Random polynomials of degrees 5 to 15 with known real roots in [-2, 2] (kept 0.05 apart) and
  // complex pairs; both solvers on [-3, 3]; roots found within 1e-6 of a true one, and time.
  std::mt19937_64 rng(2024);
  for (int degree : {5, 8, 12, 15}) {
    std::vector<Poly> polys;
    std::vector<std::vector<double>> truth;
    for (int n = 0; n < 2000; n++) {
      const int real = degree % 2 + 2 * int(rng() % (degree / 2 + 1));
      std::vector<double> roots;
      while (int(roots.size()) < real) {
        const double r = solidray::test::uniform(rng, -2, 2);
        bool apart = true;
        for (double q : roots) apart = apart && std::abs(q - r) > 0.05;
        if (apart) roots.push_back(r);
      }
      std::sort(roots.begin(), roots.end());
      std::vector<std::pair<double, double>> pairs;
      for (int i = real; i < degree; i += 2)
        pairs.push_back({solidray::test::uniform(rng, -2, 2), solidray::test::uniform(rng, 0.05, 1.0)});
      polys.push_back(poly_with_roots(roots, pairs, solidray::test::uniform(rng, 0.5, 2.0)));
      truth.push_back(roots);
    }
    auto score = [&](const std::vector<std::vector<double>>& found) {
      int right = 0, total = 0;
      for (size_t i = 0; i < truth.size(); i++) {
        total += int(truth[i].size());
        if (found[i].size() != truth[i].size()) continue;
        for (size_t k = 0; k < truth[i].size(); k++) right += std::abs(found[i][k] - truth[i][k]) < 1e-6;
      }
      return std::make_pair(right, total);
    };
    std::vector<std::vector<double>> mine(polys.size()), sturm(polys.size());
    const double t0 = cpu_now();
    for (size_t i = 0; i < polys.size(); i++) {
      double roots[kMaxPolyDegree];
      const int n = sign_changes(polys[i], -3.0, 3.0, roots).count;
      mine[i].assign(roots, roots + n);
    }
    const double t1 = cpu_now();
    for (size_t i = 0; i < polys.size(); i++) {
      const SturmSequence s = sturm_sequence(polys[i]);
      sturm_isolate(s, -3.0, 3.0, sign_variations(s, -3.0), sign_variations(s, 3.0), 0, sturm[i]);
    }
    const double t2 = cpu_now();
    const auto [mr, mt] = score(mine);
    const auto [sr, st] = score(sturm);
    const double us = 1e6 / double(polys.size());
    std::printf("degree %2d: derivative isolation %6.2f us, %d of %d roots; Sturm %6.2f us, %d of %d roots\n", degree,
                (t1 - t0) * us, mr, mt, (t2 - t1) * us, sr, st);
    CHECK(mr >= mt * 999 / 1000);
  }
}

TEST_CASE("polynomial: sign changes over narrow and wide windows match a dense scan", "[geometry]") {
  // Random quartics with four, two or no real roots near the origin, over windows from a hundredth
  // to a hundred wide: the roots lie in the window, ascending; every sign change a dense scan sees
  // (values well clear of rounding on either side) holds a reported root, and the sign after the
  // start is the scan's first. Narrow windows without a root take the one-sign shortcut; the answers must not
  // tell it apart from root isolation.
  const uint32_t seed = 20261218;
  INFO("seed " << seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0), width(-2.0, 2.0);
  int windows_with_roots = 0, windows_without = 0;
  for (int n = 0; n < 3000; n++) {
    // (x - r0)(x - r1)(x² + b x + c) scaled, with c pushed up or down to change the root count.
    const double r0 = u(rng), r1 = u(rng), b = u(rng), c = u(rng), k = std::pow(10.0, u(rng));
    Poly p;
    p.degree = 4;
    const double q0 = r0 * r1, q1 = -(r0 + r1);  // x² + q1 x + q0
    p.c[0] = k * q0 * c;
    p.c[1] = k * (q0 * b + q1 * c);
    p.c[2] = k * (q0 + q1 * b + c);
    p.c[3] = k * (q1 + b);
    p.c[4] = k;
    const double lo = u(rng), hi = lo + std::pow(10.0, width(rng));
    INFO("case " << n << " window " << lo << " .. " << hi);
    double roots[kMaxPolyDegree];
    const SignChanges s = sign_changes(p, lo, hi, roots);
    for (int i = 0; i < s.count; i++) {
      REQUIRE(roots[i] > lo);
      REQUIRE(roots[i] < hi);
      if (i > 0) REQUIRE(roots[i - 1] <= roots[i]);
    }
    // The scan: values clear of rounding (relative to the terms' size) decide signs.
    const int steps = 4000;
    auto clear = [&](double x) {
      double size = 0.0, power = 1.0;
      for (int i = 0; i <= 4; i++, power *= std::abs(x)) size += std::abs(p.c[i]) * power;
      return std::abs(eval(p, x)) > 1e-9 * size;
    };
    double prev_x = lo;
    bool prev_known = false, prev_neg = false, first = true;
    int scanned_changes = 0;
    for (int i = 1; i < steps; i++) {
      const double x = lo + (hi - lo) * i / steps;
      if (!clear(x)) continue;
      const bool neg = eval(p, x) < 0.0;
      if (first) {
        if (i == 1 && (s.count == 0 || roots[0] > x)) CHECK(s.starts_negative == neg);
        first = false;
      }
      if (prev_known && neg != prev_neg) {
        scanned_changes++;
        // Some reported root lies between the two samples.
        CHECK(std::any_of(roots, roots + s.count, [&](double r) { return r > prev_x && r < x; }));
      }
      prev_known = true;
      prev_neg = neg;
      prev_x = x;
    }
    CHECK(s.count >= scanned_changes);
    if (s.count > 0) windows_with_roots++;
    else windows_without++;
  }
  CHECK(windows_with_roots > 300);
  CHECK(windows_without > 300);
}

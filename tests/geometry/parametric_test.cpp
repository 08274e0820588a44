#include "func/function.h"
#include "geometry/csg.h"
#include "geometry/primitives.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace solidray;
using namespace solidray::test;

namespace {

FnInstr op(FnOp o, uint32_t a = 0, double k = 0.0) { return FnInstr{o, a, k}; }

// A function of (u, v) = parameters 0 and 1: a*u + b*v + c.
std::shared_ptr<const CompiledFunction> linear(double a, double b, double c) {
  auto f = std::make_shared<CompiledFunction>();
  f->params = {"x", "y", "z"};
  f->var_count = 3;
  f->code = {op(FnOp::load, 0), op(FnOp::constant, 0, a), op(FnOp::mul), op(FnOp::load, 1),
             op(FnOp::constant, 0, b), op(FnOp::mul), op(FnOp::add), op(FnOp::constant, 0, c), op(FnOp::add)};
  return f;
}

// 0.3 sin(3u): a rippled sheet's height.
std::shared_ptr<const CompiledFunction> ripple() {
  auto f = std::make_shared<CompiledFunction>();
  f->params = {"x", "y", "z"};
  f->var_count = 3;
  f->code = {op(FnOp::load, 0), op(FnOp::constant, 0, 3.0), op(FnOp::mul), op(FnOp::sin), op(FnOp::constant, 0, 0.3),
             op(FnOp::mul)};
  return f;
}

// The sheet (u, v, z0) over [-1, 1]², in the default box.
Parametric flat_sheet(double z0) {
  Parametric p;
  p.functions[0] = linear(1, 0, 0);
  p.functions[1] = linear(0, 1, 0);
  p.functions[2] = linear(0, 0, z0);
  p.u_lo = p.v_lo = -1;
  p.u_hi = p.v_hi = 1;
  return p;
}

ParametricLeaf leaf(const Parametric& p) {
  PrepareContext ctx;
  return prepare(p, Transform{}, ctx).geom;
}

CrossingList crossings(const Ray& ray, const ParametricLeaf& l) {
  CrossingList out;
  line_crossings(ray, l, 1e-4, kInfinity, out);
  return out;
}

}  // namespace

TEST_CASE("parametric: a flat sheet is hit once within the accuracy, normal along z, never inside", "[geometry]") {
  const ParametricLeaf sheet = leaf(flat_sheet(0.2));
  const CrossingList c = crossings(Ray{{0.3, -0.4, -5}, {0, 0, 1}}, sheet);
  REQUIRE(c.items.size() == 1);
  CHECK_FALSE(c.starts_inside);
  // POV-Ray's solver takes the low end of the last t range, which it offsets by the accuracy.
  CHECK(c.items[0].t == Approx(5.2).margin(3 * sheet.par.accuracy));
  CHECK(c.items[0].visible);
  CHECK_FALSE(c.items[0].toggles);
  const Vec3 n = glm::normalize(c.items[0].normal);
  CHECK(std::fabs(n.z) == Approx(1.0));
  CHECK(c.items[0].u == Approx(0.3).margin(0.01));
  CHECK(c.items[0].v == Approx(-0.4).margin(0.01));
  CHECK_FALSE(inside(Vec3(0.3, -0.4, 0.2), sheet));
  CHECK_FALSE(inside(Vec3(0, 0, 0), sheet));
  const SolidRules rules = solid_rules(sheet);
  CHECK_FALSE(rules.has_inside);
  CHECK(rules.patch);
}

TEST_CASE("parametric: rays that miss the uv patch or the container, or run parallel beside it, miss", "[geometry]") {
  Parametric p = flat_sheet(0.0);
  p.u_hi = 0.5;  // x only up to 0.5
  const ParametricLeaf sheet = leaf(p);
  CHECK(crossings(Ray{{0.8, 0, -5}, {0, 0, 1}}, sheet).items.empty());   // beyond the patch's u range
  CHECK(crossings(Ray{{3, 0, -5}, {0, 0, 1}}, sheet).items.empty());     // beside the container
  CHECK(crossings(Ray{{-5, 0, 0.5}, {1, 0, 0}}, sheet).items.empty());   // parallel, above the sheet
  CHECK(crossings(Ray{{0, 0, -5}, {0, 0, -1}}, sheet).items.empty());    // the container is behind
  CHECK(crossings(Ray{{-0.2, 0.1, -5}, {0, 0, 1}}, sheet).items.size() == 1);
}

TEST_CASE("parametric: from inside the container the one hit is the first along the line, behind or not", "[geometry]") {
  const ParametricLeaf sheet = leaf(flat_sheet(-0.5));
  // The origin is past the sheet: POV-Ray's search starts at the container's entry behind it.
  const CrossingList behind = crossings(Ray{{0, 0, 0}, {0, 0, 1}}, sheet);
  REQUIRE(behind.items.size() == 1);
  CHECK(behind.items[0].t == Approx(-0.5).margin(0.005));
  // Looking back at it, the same surface ahead.
  const CrossingList ahead = crossings(Ray{{0, 0, 0}, {0, 0, -1}}, sheet);
  REQUIRE(ahead.items.size() == 1);
  CHECK(ahead.items[0].t == Approx(0.5).margin(0.005));
}

TEST_CASE("parametric: hits lie on the surface, with and without precompute", "[geometry]") {
  Parametric p;
  p.functions[0] = linear(1, 0, 0);
  p.functions[1] = ripple();
  p.functions[2] = linear(0, 1, 0);
  p.u_lo = p.v_lo = -1;
  p.u_hi = p.v_hi = 1;
  p.max_gradient = 1.5;
  Parametric pre = p;
  pre.precompute_depth = 10;
  pre.precompute[0] = pre.precompute[1] = pre.precompute[2] = true;
  const ParametricLeaf plain = leaf(p), tabled = leaf(pre);
  REQUIRE(tabled.tables);
  CHECK(tabled.tables->lo[1].size() == 1024);
  const unsigned seed = 77;
  std::mt19937_64 rng(seed);
  int hits = 0;
  for (int i = 0; i < 200; i++) {
    INFO("seed " << seed << " ray " << i);
    // POV-Ray's solver takes t from the z range of the last piece (the last axis the ray is not
    // parallel to): rays well slanted in x and z pin it within the accuracy.
    const Vec3 dir = glm::normalize(Vec3(uniform(rng, 0.3, 0.6) * (i % 2 ? 1 : -1), -1.0, uniform(rng, 0.3, 0.6)));
    const Vec3 origin = Vec3(uniform(rng, -0.5, 0.5), 0.0, uniform(rng, -0.5, 0.5)) - 3.0 * dir;
    const Ray ray{origin, dir};
    const CrossingList a = crossings(ray, plain), b = crossings(ray, tabled);
    REQUIRE(a.items.size() == b.items.size());
    if (a.items.empty()) continue;
    hits++;
    const Vec3 q = ray_at(ray, a.items[0].t);
    if (std::fabs(q.x) > 0.95 || std::fabs(q.z) > 0.95) continue;  // near the patch's edge
    CHECK(q.y == Approx(0.3 * std::sin(3 * q.x)).margin(0.02));
    CHECK(b.items[0].t == Approx(a.items[0].t).margin(0.01));
  }
  CHECK(hits > 150);
}

TEST_CASE("parametric: in an intersection with a box only the surface inside the box shows", "[geometry]") {
  ShapeSet set;
  const int a = add(set, flat_sheet(0.0));
  const int b = add(set, Box{Vec3(-0.5, -0.5, -2), Vec3(0.5, 0.5, 2)});
  const int root = add_csg(set, CsgOp::intersection_op, {a, b});
  CsgProgram prog;
  const int node = compile_shape(set, root, CompileParent{}, false, prog);
  CsgScratch sc;
  // Through the box: the sheet (the box's faces are never inside the sheet).
  const auto in = nearest_surface(prog, node, make_csg_ray(Ray{{0.2, 0.1, -5}, {0, 0, 1}}), 1e-4, kInfinity, 0, sc);
  REQUIRE(in);
  CHECK(in->t == Approx(5.0).margin(0.005));
  // Beside the box: nothing, though the sheet is there.
  CHECK_FALSE(nearest_surface(prog, node, make_csg_ray(Ray{{0.8, 0.1, -5}, {0, 0, 1}}), 1e-4, kInfinity, 0, sc));
  // Both behind the ray: nothing.
  CHECK_FALSE(nearest_surface(prog, node, make_csg_ray(Ray{{0.2, 0.1, -5}, {0, 0, -1}}), 1e-4, kInfinity, 0, sc));
}

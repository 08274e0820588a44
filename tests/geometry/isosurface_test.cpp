#include "func/function.h"
#include "geometry/csg.h"
#include "geometry/primitives.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

#include <random>

using namespace solidray;
using namespace solidray::test;

namespace {

FnInstr op(FnOp o, uint32_t a = 0, double k = 0.0) { return FnInstr{o, a, k}; }

// f(x, y, z) = x² + y² + z² - r², compiled by hand.
std::shared_ptr<const CompiledFunction> ball(double r) {
  auto f = std::make_shared<CompiledFunction>();
  f->params = {"x", "y", "z"};
  f->var_count = 3;
  for (uint32_t i = 0; i < 3; i++) {
    f->code.push_back(op(FnOp::load, i));
    f->code.push_back(op(FnOp::sqr));
    if (i) f->code.push_back(op(FnOp::add));
  }
  f->code.push_back(op(FnOp::constant, 0, r * r));
  f->code.push_back(op(FnOp::sub));
  return f;
}

// f = sin(2x) + sin(2y) + z: many sheets, for the crossings-against-sign-changes check.
std::shared_ptr<const CompiledFunction> waves() {
  auto f = std::make_shared<CompiledFunction>();
  f->params = {"x", "y", "z"};
  f->var_count = 3;
  f->code = {op(FnOp::load, 0), op(FnOp::constant, 0, 2.0), op(FnOp::mul), op(FnOp::sin),
             op(FnOp::load, 1), op(FnOp::constant, 0, 2.0), op(FnOp::mul), op(FnOp::sin),
             op(FnOp::add),     op(FnOp::load, 2),            op(FnOp::add)};
  return f;
}

IsosurfaceLeaf leaf(const Isosurface& iso) {
  PrepareContext ctx;
  return prepare(iso, Transform{}, ctx).geom;
}

CrossingList crossings(const Ray& ray, const IsosurfaceLeaf& l) {
  CrossingList out;
  line_crossings(ray, l, 1e-4, kInfinity, out);
  return out;
}

}  // namespace

TEST_CASE("isosurface: a ball in a box is hit from outside and from inside within the accuracy", "[geometry]") {
  Isosurface iso;
  iso.function = ball(0.8);
  iso.box_lo = Vec3(-1.0);
  iso.box_hi = Vec3(1.0);
  iso.max_gradient = 2.0;
  const IsosurfaceLeaf l = leaf(iso);
  CrossingList scratch;
  const auto outside = first_crossing(Ray{{0, 0, -5}, {0, 0, 1}}, l, 1e-4, kInfinity, false, scratch);
  REQUIRE(outside);
  CHECK(outside->t == Approx(4.2).margin(iso.accuracy));
  CHECK(glm::normalize(outside->normal).z == Approx(-1.0).margin(1e-2));
  // From the centre the surface is met leaving the inside.
  const auto from_inside = first_crossing(Ray{{0, 0, 0}, {1, 0, 0}}, l, 1e-4, kInfinity, false, scratch);
  REQUIRE(from_inside);
  CHECK(from_inside->t == Approx(0.8).margin(iso.accuracy));
  // A ray past the ball, through the container, meets nothing.
  CHECK_FALSE(first_crossing(Ray{{0, 0.9, -5}, {0, 0, 1}}, l, 1e-4, kInfinity, false, scratch));
  CHECK(inside(Vec3(0.5, 0, 0), l));
  CHECK_FALSE(inside(Vec3(0.85, 0, 0), l));
  CHECK_FALSE(inside(Vec3(2, 0, 0), l));
  CHECK(bounds(l).hi == Vec3(1.0));
}

TEST_CASE("isosurface: where the inside reaches the container, its wall is the surface unless open", "[geometry]") {
  Isosurface iso;
  iso.function = ball(3.0);  // negative everywhere in the box
  const Ray ray{{0, 0, -5}, {0, 0, 1}};
  CrossingList scratch;
  const auto wall = first_crossing(ray, leaf(iso), 1e-4, kInfinity, false, scratch);
  REQUIRE(wall);
  CHECK(wall->t == Approx(4.0));
  CHECK(wall->normal == Vec3(0, 0, -1));
  // The state: in at the wall, out at the far wall (no surface listed there when entering).
  const CrossingList c = crossings(ray, leaf(iso));
  REQUIRE(c.items.size() == 2);
  CHECK_FALSE(c.starts_inside);
  CHECK(c.items[0].visible);
  CHECK_FALSE(c.items[1].visible);
  CHECK(c.items[1].t == Approx(6.0));
  iso.open = true;
  CHECK_FALSE(first_crossing(ray, leaf(iso), 1e-4, kInfinity, false, scratch));
}

TEST_CASE("isosurface: max_trace lists that many surfaces - crossings follow the sign changes", "[geometry]") {
  Isosurface iso;
  iso.function = waves();
  iso.box_lo = Vec3(-2.0);
  iso.box_hi = Vec3(2.0);
  iso.max_gradient = 4.0;
  iso.max_trace = 1;
  const Ray along{{-3, 0.3, 0.2}, {1, 0, 0}};
  CrossingList one = crossings(along, leaf(iso));
  int visible = 0;
  for (const Crossing& c : one.items) visible += c.visible;
  CHECK(visible == 1);
  iso.max_trace = kIsosurfaceMaxTrace;
  const IsosurfaceLeaf all = leaf(iso);
  const uint64_t seed = 77;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int r = 0; r < 200; r++) {
    INFO("seed " << seed << " ray " << r);
    const Vec3 origin(u(rng) * 4, u(rng) * 4, u(rng) * 4);
    const Vec3 target(u(rng), u(rng), u(rng));
    const Ray ray{origin, glm::normalize(target - origin)};
    const CrossingList c = crossings(ray, all);
    // Between crossings (away from them by more than the accuracy) the state is the inside test's.
    bool state = c.starts_inside;
    double from = 0.0;
    for (size_t i = 0; i <= c.items.size(); i++) {
      const double to = i < c.items.size() ? c.items[i].t : from + 10.0;
      for (double t = from + 0.01; t < to - 0.01; t += 0.05) {
        CHECK(inside(ray_at(ray, t), all) == state);
        checked++;
      }
      if (i < c.items.size()) {
        if (c.items[i].toggles) state = !state;
        from = to;
      }
    }
  }
  CHECK(checked > 1000);
}

TEST_CASE("isosurface: in CSG, a box cut out of a ball shows the box's walls inside the ball", "[geometry]") {
  Isosurface iso;
  iso.function = ball(1.0);
  iso.box_lo = Vec3(-1.1);
  iso.box_hi = Vec3(1.1);
  iso.max_trace = kIsosurfaceMaxTrace;
  ShapeSet set;
  const int a = add(set, iso);
  const int b = add(set, Box{Vec3(-0.5, -0.5, -2), Vec3(0.5, 0.5, 0)});
  const int root = add_csg(set, CsgOp::difference_op, {a, b});
  CsgProgram prog;
  const int node = compile_shape(set, root, CompileParent{}, false, prog);
  CsgScratch sc;
  // Through the hole: the cut's floor at z = 0.
  const auto hole = nearest_surface(prog, node, make_csg_ray(Ray{{0, 0, -5}, {0, 0, 1}}), 1e-4, kInfinity, 0, sc);
  REQUIRE(hole);
  CHECK(hole->t == Approx(5.0));
  // Beside the hole: the ball.
  const auto side = nearest_surface(prog, node, make_csg_ray(Ray{{0.7, 0, -5}, {0, 0, 1}}), 1e-4, kInfinity, 0, sc);
  REQUIRE(side);
  CHECK(side->t == Approx(5.0 - std::sqrt(1 - 0.49)).margin(2e-3));
}

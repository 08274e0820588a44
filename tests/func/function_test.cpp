#include "func/function.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace solidray;

namespace {

FnInstr op(FnOp o, uint32_t a = 0, double k = 0.0) { return FnInstr{o, a, k}; }

double call_internal(const char* name, std::vector<double> args) {
  for (int n = 0; n < kInternalCount; n++) {
    const InternalFunction* f = internal_function(n);
    if (std::string(f->name) == name) {
      REQUIRE(f->formula);
      REQUIRE(static_cast<int>(args.size()) == f->params);
      return f->formula(args.data());
    }
  }
  FAIL("no internal function " << name);
  return 0.0;
}

}  // namespace

TEST_CASE("function evaluator: stack code with parameters, jumps and calls", "[func]") {
  // f(a, b) = a * 2 - b
  auto f = std::make_shared<CompiledFunction>();
  f->params = {"a", "b"};
  f->var_count = 2;
  f->code = {op(FnOp::load, 0), op(FnOp::constant, 0, 2.0), op(FnOp::mul), op(FnOp::load, 1), op(FnOp::sub)};
  const double ab[2] = {3.0, 1.5};
  CHECK(evaluate(*f, ab) == 4.5);
  // g(x, y, z) = select(x, f(y, z), 10): a call and a jump.
  CompiledFunction g;
  g.params = {"x", "y", "z"};
  g.var_count = 3;
  g.callees = {f};
  g.code = {op(FnOp::load, 0), op(FnOp::jump_unless_neg, 6), op(FnOp::load, 1), op(FnOp::load, 2),
            op(FnOp::call, 0),  op(FnOp::jump, 7),            op(FnOp::constant, 0, 10.0)};
  CHECK(evaluate_at(g, -1.0, 4.0, 1.0) == 7.0);
  CHECK(evaluate_at(g, 0.0, 4.0, 1.0) == 10.0);
}

TEST_CASE("function evaluator: comparisons are exact and logic tests against 0", "[func]") {
  CompiledFunction f;
  f.params = {"x", "y", "z"};
  f.var_count = 3;
  f.code = {op(FnOp::load, 0), op(FnOp::load, 1), op(FnOp::eq)};
  CHECK(evaluate_at(f, 1.0, 1.0 + 1e-12, 0) == 0.0);
  CHECK(evaluate_at(f, 2.0, 2.0, 0) == 1.0);
  f.code = {op(FnOp::load, 0), op(FnOp::load, 1), op(FnOp::and_), op(FnOp::load, 2), op(FnOp::or_)};
  CHECK(evaluate_at(f, 1e-300, 3.0, 0.0) == 1.0);
  CHECK(evaluate_at(f, 0.0, 3.0, 0.0) == 0.0);
  CHECK(evaluate_at(f, 0.0, 3.0, -2.0) == 1.0);
}

TEST_CASE("internal functions: POV-Ray's parameter counts and formulas at random points", "[func]") {
  CHECK(internal_function(61)->params == 4);  // f_sphere: x, y, z, radius
  CHECK(std::string(internal_function(70)->name) == "f_torus");
  CHECK(internal_function(79) == nullptr);
  CHECK(internal_function(-1) == nullptr);
  const unsigned seed = 1234;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0), pos(0.2, 1.5);
  for (int i = 0; i < 200; i++) {
    INFO("seed " << seed << " sample " << i);
    const double x = u(rng), y = u(rng), z = u(rng), r = pos(rng), s = pos(rng);
    const double len = std::sqrt(x * x + y * y + z * z);
    CHECK(call_internal("f_sphere", {x, y, z, r}) == Approx(len - r));
    CHECK(call_internal("f_r", {x, y, z}) == Approx(len));
    CHECK(call_internal("f_torus", {x, y, z, r, s}) == Approx(std::hypot(std::hypot(x, z) - r, y) - s));
    CHECK(call_internal("f_th", {x, y, z}) == Approx(std::atan2(x, z)));
    CHECK(call_internal("f_ph", {x, y, z}) == Approx(std::acos(y / len)).margin(1e-9));
    // A rounded box of half size s and radius r/4 (r/4 < s): the distance to the box shrunk by the
    // radius, less the radius.
    const double rr = r / 4 < s ? r / 4 : s / 2;
    const double inner = s - rr;
    const double dx = std::max(std::fabs(x) - inner, 0.0), dy = std::max(std::fabs(y) - inner, 0.0),
                 dz = std::max(std::fabs(z) - inner, 0.0);
    CHECK(call_internal("f_rounded_box", {x, y, z, rr, s, s, s}) == Approx(std::sqrt(dx * dx + dy * dy + dz * dz) - rr - 1e-6).margin(1e-9));
    CHECK(call_internal("f_ellipsoid", {x, y, z, r, s, 1.0}) == Approx(std::sqrt(x * x * r * r + y * y * s * s + z * z)));
    // With both exponents 1 the superellipsoid is the unit sphere: 1 - |p|.
    CHECK(call_internal("f_superellipsoid", {x, y, z, 1.0, 1.0}) == Approx(1.0 - len));
    CHECK(call_internal("f_paraboloid", {x, y, z, 0.5}) == Approx(std::clamp(-0.5 * (x * x - y + z * z), -10.0, 10.0)));
  }
}

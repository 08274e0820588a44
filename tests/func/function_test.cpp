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

namespace {

// Random stack code as the compiler emits it: expressions of x, y, z and constants with every
// operation, internal calls (f_sphere), select's jumps through a stored condition, and a sum loop.
struct RandomCode {
  std::mt19937& rng;
  CompiledFunction& f;
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); }
  void emit(FnOp o, uint32_t a = 0, double k = 0.0) { f.code.push_back(FnInstr{o, a, k}); }
  void expression(int depth) {
    const int kind = depth <= 0 ? pick(2) : pick(9);
    if (kind == 0) return emit(FnOp::load, static_cast<uint32_t>(pick(3)));
    if (kind == 1) return emit(FnOp::constant, 0, std::uniform_real_distribution<double>(-3.0, 3.0)(rng));
    if (kind <= 4) {
      static constexpr FnOp kBinary[] = {FnOp::add, FnOp::sub, FnOp::mul, FnOp::div, FnOp::lt, FnOp::ge, FnOp::eq,
                                         FnOp::and_, FnOp::or_, FnOp::min, FnOp::max, FnOp::atan2, FnOp::pow};
      expression(depth - 1);
      expression(depth - 1);
      // add, sub and mul most often, so products meet sums (the fused operations).
      return emit(pick(2) ? kBinary[pick(3)] : kBinary[pick(std::size(kBinary))]);
    }
    if (kind == 5) {
      static constexpr FnOp kUnary[] = {FnOp::neg, FnOp::abs, FnOp::sin, FnOp::sqrt, FnOp::floor, FnOp::exp, FnOp::sqr};
      expression(depth - 1);
      return emit(kUnary[pick(std::size(kUnary))]);
    }
    if (kind == 6) {  // f_sphere(e, e, e, e): internal(61)
      for (int i = 0; i < 4; i++) expression(depth - 2);
      return emit(FnOp::internal, 61);
    }
    if (kind == 7) {  // select(c, a, b, d) as the compiler emits it
      const uint32_t cond = static_cast<uint32_t>(f.var_count++);
      expression(depth - 1);
      emit(FnOp::store, cond);
      emit(FnOp::load, cond);
      const size_t to_second = f.code.size();
      emit(FnOp::jump_unless_neg);
      expression(depth - 1);
      const size_t end_first = f.code.size();
      emit(FnOp::jump);
      f.code[to_second].a = static_cast<uint32_t>(f.code.size());
      emit(FnOp::load, cond);
      const size_t to_third = f.code.size();
      emit(FnOp::jump_unless_zero);
      expression(depth - 1);
      const size_t end_second = f.code.size();
      emit(FnOp::jump);
      f.code[to_third].a = static_cast<uint32_t>(f.code.size());
      expression(depth - 1);
      f.code[end_first].a = f.code[end_second].a = static_cast<uint32_t>(f.code.size());
      return;
    }
    // sum(i, 1, 3, e * i)
    const uint32_t i = static_cast<uint32_t>(f.var_count++), limit = static_cast<uint32_t>(f.var_count++),
                   acc = static_cast<uint32_t>(f.var_count++);
    emit(FnOp::constant, 0, 1.0), emit(FnOp::store, i);
    emit(FnOp::constant, 0, 3.0), emit(FnOp::store, limit);
    emit(FnOp::constant, 0, 0.0), emit(FnOp::store, acc);
    const uint32_t loop = static_cast<uint32_t>(f.code.size());
    emit(FnOp::load, i), emit(FnOp::load, limit);
    const size_t exit = f.code.size();
    emit(FnOp::jump_if_greater);
    expression(depth - 1);
    emit(FnOp::load, i), emit(FnOp::mul);
    emit(FnOp::load, acc), emit(FnOp::add), emit(FnOp::store, acc);
    emit(FnOp::load, i), emit(FnOp::constant, 0, 1.0), emit(FnOp::add), emit(FnOp::store, i);
    emit(FnOp::jump, loop);
    f.code[exit].a = static_cast<uint32_t>(f.code.size());
    emit(FnOp::load, acc);
  }
};

bool same_double(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

}  // namespace

TEST_CASE("register code: the same results as the stack code, bit for bit, on random programs, alone and side by side", "[func]") {
  const unsigned seed = 20261218;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  int fused = 0, straight = 0;
  for (int n = 0; n < 400; n++) {
    CompiledFunction f;
    f.params = {"x", "y", "z"};
    f.var_count = 3;
    RandomCode{rng, f}.expression(5);
    const CompiledFunction stack = f;
    compile_registers(f);
    INFO("seed " << seed << " program " << n << " (" << f.code.size() << " stack instructions)");
    REQUIRE_FALSE(f.reg_code.empty());
    REQUIRE(f.reg_code.size() <= f.code.size() + 8);
    for (const RegInstr& r : f.reg_code) fused += r.op == RegOp::madd || r.op == RegOp::nmsub || r.op == RegOp::msubr;
    for (int i = 0; i < 20; i++) {
      const double x = u(rng), y = u(rng), z = u(rng);
      const double want = evaluate_at(stack, x, y, z), got = evaluate_at(f, x, y, z);
      INFO("at " << x << ", " << y << ", " << z << ": " << want << " vs " << got);
      CHECK(same_double(want, got));
    }
    // Several points at once (side by side when the code has no jumps): each as alone.
    straight += f.reg_straight;
    double xs[kFnLanes], ys[kFnLanes], zs[kFnLanes], lanes[kFnLanes];
    for (int l = 0; l < kFnLanes; l++) xs[l] = u(rng), ys[l] = u(rng), zs[l] = u(rng);
    const int count = 1 + n % kFnLanes;
    evaluate_lanes(f, count, xs, ys, zs, lanes);
    for (int l = 0; l < count; l++) {
      INFO("lane " << l << " of " << count);
      CHECK(same_double(lanes[l], evaluate_at(stack, xs[l], ys[l], zs[l])));
    }
  }
  CHECK(fused > 50);     // the fused operations were met
  CHECK(straight > 50);  // and code without jumps, which evaluate_lanes runs side by side
}

TEST_CASE("register code: loads and constants disappear, products join sums, stores keep old values", "[func]") {
  // x*x + y*y + z*z - 0.5 is mul, madd, madd, subk and ret.
  CompiledFunction f;
  f.params = {"x", "y", "z"};
  f.var_count = 3;
  f.code = {op(FnOp::load, 0), op(FnOp::load, 0), op(FnOp::mul),  op(FnOp::load, 1),        op(FnOp::load, 1),
            op(FnOp::mul),     op(FnOp::add),     op(FnOp::load, 2), op(FnOp::load, 2),      op(FnOp::mul),
            op(FnOp::add),     op(FnOp::constant, 0, 0.5), op(FnOp::sub)};
  compile_registers(f);
  REQUIRE(f.reg_code.size() == 5);
  CHECK(f.reg_code[0].op == RegOp::mul);
  CHECK(f.reg_code[1].op == RegOp::madd);
  CHECK(f.reg_code[2].op == RegOp::madd);
  CHECK(f.reg_code[3].op == RegOp::subk);
  CHECK(f.reg_code[4].op == RegOp::ret);
  CHECK(evaluate_at(f, 1.0, 2.0, 3.0) == 13.5);
  // A value loaded from a variable before the variable is stored to keeps the old value:
  // x (loaded), then x = 5 stored, then x + loaded x.
  CompiledFunction g;
  g.params = {"x"};
  g.var_count = 1;
  g.code = {op(FnOp::load, 0), op(FnOp::constant, 0, 5.0), op(FnOp::store, 0), op(FnOp::load, 0), op(FnOp::add)};
  compile_registers(g);
  REQUIRE_FALSE(g.reg_code.empty());
  const double two = 2.0;
  CHECK(evaluate(g, &two) == 7.0);
  // f_sphere(x, y, z, 2) reads x, y, z where they are: one constant set, the call, the return;
  // with the variables in another order, or below another value, they are moved first.
  CompiledFunction s;
  s.params = {"x", "y", "z"};
  s.var_count = 3;
  s.code = {op(FnOp::load, 0), op(FnOp::load, 1), op(FnOp::load, 2), op(FnOp::constant, 0, 2.0), op(FnOp::internal, 61)};
  compile_registers(s);
  CHECK(s.reg_code.size() == 3);
  CHECK(evaluate_at(s, 0.0, 3.0, 4.0) == 3.0);
  s.code = {op(FnOp::load, 1), op(FnOp::load, 0), op(FnOp::load, 2), op(FnOp::constant, 0, 2.0), op(FnOp::internal, 61)};
  compile_registers(s);
  CHECK(s.reg_code.size() == 6);
  CHECK(evaluate_at(s, 0.0, 3.0, 4.0) == 3.0);
  s.code = {op(FnOp::constant, 0, 1.0), op(FnOp::load, 0), op(FnOp::load, 1), op(FnOp::load, 2),
            op(FnOp::load, 0), op(FnOp::internal, 61), op(FnOp::add)};
  compile_registers(s);
  CHECK(evaluate_at(s, 0.0, 3.0, 4.0) == 6.0);
  // Code that is not well formed (a jump out of range) keeps the stack form.
  CompiledFunction bad;
  bad.params = {"x"};
  bad.var_count = 1;
  bad.code = {op(FnOp::jump, 7)};
  compile_registers(bad);
  CHECK(bad.reg_code.empty());
}

// Nanoseconds per evaluation of a 20-operation user function in solidray's function bytecode
// (func/function.cpp, the code lang/function_compiler.cpp emits for it, written out here by hand)
// against the same formula written in C++, and 4 points at a time (evaluate_lanes), over 10^7 points:
//   f(x, y, z) = x*x + y*y + z*z - 0.5*x*y + 0.25*y*z - 0.125*z*x + sin(x)*cos(z) + abs(y) - 1
// (9 multiplications, 8 additions or subtractions, sin, cos, abs: 20 operations).
//   g++ -O2 -std=c++20 -I. -o /tmp/function_eval bench/function_eval.cpp func/function.cpp func/registers.cpp func/internal.cpp
//   /tmp/function_eval
// Times are CPU seconds of this thread (steadier than wall time on a shared machine); for counts
// that do not depend on the load, run it under `valgrind --tool=callgrind` with N=1000000.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <vector>

#include "func/function.h"

using namespace solidray;

namespace {

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double by_hand(double x, double y, double z) {
  return x * x + y * y + z * z - 0.5 * x * y + 0.25 * y * z - 0.125 * z * x + std::sin(x) * std::cos(z) +
         std::fabs(y) - 1;
}

// The stack code of the formula, in the order the compiler emits it (left to right).
CompiledFunction compiled() {
  CompiledFunction f;
  f.params = {"x", "y", "z"};
  f.var_count = 3;
  auto op = [&](FnOp o, uint32_t a = 0, double k = 0.0) { f.code.push_back(FnInstr{o, a, k}); };
  auto load = [&](uint32_t v) { op(FnOp::load, v); };
  auto k = [&](double c) { op(FnOp::constant, 0, c); };
  load(0), load(0), op(FnOp::mul);
  load(1), load(1), op(FnOp::mul), op(FnOp::add);
  load(2), load(2), op(FnOp::mul), op(FnOp::add);
  k(0.5), load(0), op(FnOp::mul), load(1), op(FnOp::mul), op(FnOp::sub);
  k(0.25), load(1), op(FnOp::mul), load(2), op(FnOp::mul), op(FnOp::add);
  k(0.125), load(2), op(FnOp::mul), load(0), op(FnOp::mul), op(FnOp::sub);
  load(0), op(FnOp::sin), load(2), op(FnOp::cos), op(FnOp::mul), op(FnOp::add);
  load(1), op(FnOp::abs), op(FnOp::add);
  k(1.0), op(FnOp::sub);
  f.stack_size = 4;
  compile_registers(f);  // as the compiler does
  return f;
}

}  // namespace

int main() {
  const char* env = std::getenv("N");
  const int n = env ? std::atoi(env) : 10'000'000;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<double> pts(3 * 4096);
  for (double& v : pts) v = u(rng);
  const CompiledFunction f = compiled();
  // Both agree first.
  for (size_t i = 0; i < pts.size(); i += 3) {
    const double a = evaluate(f, &pts[i]), b = by_hand(pts[i], pts[i + 1], pts[i + 2]);
    if (std::fabs(a - b) > 1e-12 * (1 + std::fabs(b))) {
      std::printf("bytecode and C++ disagree at point %zu: %.17g vs %.17g\n", i / 3, a, b);
      return 1;
    }
  }
  double sum_code = 0.0, sum_hand = 0.0;
  const double t0 = cpu_seconds();
  for (int i = 0; i < n; i++) sum_code += evaluate(f, &pts[3 * (i & 4095)]);
  const double t1 = cpu_seconds();
  for (int i = 0; i < n; i++) {
    const double* p = &pts[3 * (i & 4095)];
    sum_hand += by_hand(p[0], p[1], p[2]);
  }
  const double t2 = cpu_seconds();
  // The same evaluations kFnLanes at a time (evaluate_lanes: the operations run side by side).
  double sum_lanes = 0.0;
  for (int i = 0; i < n; i += kFnLanes) {
    double xs[kFnLanes], ys[kFnLanes], zs[kFnLanes], out[kFnLanes];
    for (int l = 0; l < kFnLanes; l++) {
      const double* p = &pts[3 * ((i + l) & 4095)];
      xs[l] = p[0], ys[l] = p[1], zs[l] = p[2];
    }
    evaluate_lanes(f, kFnLanes, xs, ys, zs, out);
    for (int l = 0; l < kFnLanes; l++) sum_lanes += out[l];
  }
  const double t3 = cpu_seconds();
  std::printf("%d evaluations of a 20-operation function (%zu instructions of stack code, %zu of register code)\n", n,
              f.code.size(), f.reg_code.size());
  std::printf("bytecode: %.1f ns per evaluation\n", 1e9 * (t1 - t0) / n);
  std::printf("C++:      %.1f ns per evaluation\n", 1e9 * (t2 - t1) / n);
  std::printf("%d lanes:  %.1f ns per evaluation\n", kFnLanes, 1e9 * (t3 - t2) / n);
  std::printf("ratio:    %.2f\n", (t1 - t0) / (t2 - t1));
  std::printf("(checksums %.6g %.6g %.6g)\n", sum_code, sum_hand, sum_lanes);
  return 0;
}

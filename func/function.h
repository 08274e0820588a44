// Compiled POV-Ray user functions: a small stack bytecode that the scene language compiles once
// (lang/function_compiler.cpp) and that many threads evaluate at render time, with no allocation
// and no locks. Sits below geometry, so isosurfaces (geometry) and patterns (render) share it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace solidray {

// One instruction's operation. Operands come from the value stack (last pushed = right operand);
// results are pushed back.
enum class FnOp : uint8_t {
  constant,  // push k
  load,      // push vars[a]
  store,     // vars[a] = pop
  add, sub, mul, div, neg,
  // POV-Ray's comparisons are exact and give 1 or 0; and/or test against 0.
  eq, ne, lt, le, gt, ge, and_, or_,
  abs, acos, acosh, asin, asinh, atan, atanh, ceil, cos, cosh, exp, floor, int_, ln, log, sin, sinh, sqrt,
  tan, tanh, sqr,
  atan2, pow, mod, idiv, min, max,
  jump,            // pc = a
  jump_unless_neg, // pop c; if !(c < 0) pc = a
  jump_unless_zero,// pop c; if c != 0 pc = a
  jump_if_greater, // pop b, pop a; if a > b pc = a (the loop test of sum/prod)
  call,            // pop the callee's arguments, push callees[a](args)
  internal,        // pop the internal function's arguments, push internal(a)(args)
  external,        // pop x y z, push component (k) of externals[a](x, y, z)
  external_call,   // pop k arguments, push externals[a].call(args) (noise-based internal functions)
  kCount
};

// One instruction: its operation, an index (variable, jump target, callee, internal number) and a
// constant (or the component of an external).
struct FnInstr {
  FnOp op = FnOp::constant;
  uint32_t a = 0;
  double k = 0.0;
};

// What an external gives: a pattern's value (component 0) or a pigment's colour, in the order of
// POV-Ray's members .red .green .blue .filter .transmit, then .gray.
enum class FnComponent : uint8_t { red, green, blue, filter, transmit, gray, kCount };

// A pattern or pigment of the scene called as a function of a point. The language makes it and
// the renderer knows how to evaluate it (patterns live in render/): out gets red, green, blue,
// filter, transmit (a pattern's value in all three colours).
struct FnExternal {
  virtual ~FnExternal() = default;
  virtual void evaluate(double x, double y, double z, double out[5]) const = 0;
  // Called with all of a function's arguments (x, y, z first): by default component 0 at x, y, z;
  // POV-Ray's internal functions built on noise take more.
  virtual double call(const double* args) const {
    double out[5] = {0, 0, 0, 0, 0};
    evaluate(args[0], args[1], args[2], out);
    return out[0];
  }
};

// Limits of one compiled function (checked by the compiler, so evaluation needs no checks).
constexpr int kMaxFnStack = 64;   // values on the stack at once
constexpr int kMaxFnVars = 64;    // parameters and locals (sum/prod counters, select conditions)
constexpr int kMaxFnParams = 56;  // parameters of one function

// A compiled function: the code, its variables (parameters first) and what it calls.
struct CompiledFunction {
  std::vector<FnInstr> code;
  std::vector<std::string> params;  // names, x y z when the declaration lists none
  int var_count = 0;                // parameters + locals
  int stack_size = 0;               // the most values on the stack at once
  std::vector<std::shared_ptr<const CompiledFunction>> callees;
  std::vector<std::shared_ptr<const FnExternal>> externals;
  // A function whose body is a pigment (a vector function: its callers pick a member); its code
  // is then empty and callers evaluate the external themselves.
  std::shared_ptr<const FnExternal> vector_body;
  // What a vector body gives when the scene calls it while parsing: a colour of five components
  // (pigments) or a vector of `vector_size` (splines, whose one parameter is x).
  bool vector_is_colour = true;
  int vector_size = 5;
  int param_count() const { return static_cast<int>(params.size()); }
};

// Evaluates f with its parameters in args (param_count() of them). Never allocates.
double evaluate(const CompiledFunction& f, const double* args);

// f at a point: the parameters x, y, z (the first three) set, any others 0.
double evaluate_at(const CompiledFunction& f, double x, double y, double z);

// ---- POV-Ray's internal functions (functions.inc: internal(N)) ----

// One internal function: its name in functions.inc, how many parameters it takes (x, y, z first)
// and its formula; null for the ones built on noise (f_hetero_mf, f_ridge, f_ridged_mf,
// f_noise3d, f_noise_generator), which the renderer computes (lang/parser.h PatternFunctions).
struct InternalFunction {
  const char* name;
  int params;
  double (*formula)(const double* p);
};

// The internal function numbered n as functions.inc numbers it, or null when n is out of range.
const InternalFunction* internal_function(int n);

// Number of internal functions POV-Ray 3.7 has (0 to kInternalCount - 1).
constexpr int kInternalCount = 79;

}  // namespace solidray

// Compiled POV-Ray user functions: a small stack bytecode that the scene language compiles once
// (lang/function_compiler.cpp), turned into register code (func/registers.cpp) that many threads
// evaluate at render time, with no allocation and no locks. Sits below geometry, so isosurfaces
// (geometry) and patterns (render) share it.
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

// ---- The register form (func/registers.cpp): what evaluate runs when a function has it ----
// The stack code turned into three-address code over one register file: the variables first
// (parameters, then locals), then one register per stack slot. Loads and constants disappear into
// the operands, an operation with a constant operand carries it (addk .. kdiv), a product added to
// or subtracted from a value is one instruction (madd, nmsub, msubr: the same two roundings as
// the separate operations, no fused multiply-add).
#define SOLIDRAY_REG_OPS(X)                                                                              \
  X(set) X(mov)                                          /* r[dst] = k;  r[dst] = r[a] */              \
  X(add) X(sub) X(mul) X(div)                            /* r[dst] = r[a] op r[b] */                   \
  X(addk) X(subk) X(ksub) X(mulk) X(divk) X(kdiv)        /* r[a] + k, r[a] - k, k - r[a], ... */       \
  X(madd) X(nmsub) X(msubr)                              /* r[c] + r[a]*r[b], r[c] - .., r[a]*r[b] - r[c] */ \
  X(neg) X(eq) X(ne) X(lt) X(le) X(gt) X(ge) X(and_) X(or_)                                            \
  X(abs) X(acos) X(acosh) X(asin) X(asinh) X(atan) X(atanh) X(ceil) X(cos) X(cosh) X(exp) X(floor)    \
  X(int_) X(ln) X(log) X(sin) X(sinh) X(sqrt) X(tan) X(tanh) X(sqr)                                   \
  X(atan2) X(pow) X(mod) X(idiv) X(min) X(max)                                                          \
  X(jump)                 /* ip = n */                                                                  \
  X(jump_unless_neg)      /* if !(r[a] < 0) ip = n */                                                   \
  X(jump_unless_zero)     /* if r[a] != 0 ip = n */                                                     \
  X(jump_if_greater)      /* if r[a] > r[b] ip = n */                                                   \
  X(call)                 /* r[dst] = callees[n](&r[a]) */                                              \
  X(internal)             /* r[dst] = formula(&r[a]) */                                                 \
  X(external)             /* r[dst] = component b of externals[n] at r[a], r[a+1], r[a+2] */           \
  X(external_call)        /* r[dst] = externals[n].call(&r[a]) */                                       \
  X(ret) X(retk)          /* the result: r[a], k */

// One register operation (SOLIDRAY_REG_OPS).
enum class RegOp : uint8_t {
#define SOLIDRAY_REG_ENUM(name) name,
  SOLIDRAY_REG_OPS(SOLIDRAY_REG_ENUM)
#undef SOLIDRAY_REG_ENUM
  kCount
};

// One register instruction: registers dst, a, b, c (a call's argument count), an index n (jump
// target, callee, external) and a constant k (or the internal function's formula).
struct RegInstr {
  RegOp op = RegOp::retk;
  uint8_t dst = 0, a = 0, b = 0, c = 0;
  uint32_t n = 0;
  double k = 0.0;
  double (*formula)(const double* p) = nullptr;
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
  std::vector<RegInstr> reg_code;    // the register form of code (compile_registers); empty: run code
  bool reg_straight = false;         // reg_code has no jumps (evaluate_lanes runs it on all lanes at once)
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

// Builds f.reg_code from f.code, which evaluate then runs (the same results, faster); leaves it
// empty when the code is not the well-formed stack code the compiler emits.
void compile_registers(CompiledFunction& f);

// Evaluates f with its parameters in args (param_count() of them). Never allocates.
double evaluate(const CompiledFunction& f, const double* args);

// f at a point: the parameters x, y, z (the first three) set, any others 0.
double evaluate_at(const CompiledFunction& f, double x, double y, double z);

// How many points evaluate_lanes takes at once.
constexpr int kFnLanes = 4;

// f at n <= kFnLanes points (x[i], y[i], z[i]) into out[i], each as evaluate_at gives it, to the
// last bit: the register code runs once with every operation done for all points, so their
// latencies overlap (code with jumps runs point by point).
void evaluate_lanes(const CompiledFunction& f, int n, const double* x, const double* y, const double* z, double* out);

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

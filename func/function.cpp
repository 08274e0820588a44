// The evaluator of compiled functions: one loop over the code with the value stack and the
// variables on the C++ stack (their sizes are bounded by the compiler), so threads share the
// code and nothing is allocated.
#include "func/function.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace solidray {

namespace {

// POV-Ray's .gray of a colour (the weights of its Colour::Greyscale).
double gray_of(const double c[5]) { return 0.297 * c[0] + 0.589 * c[1] + 0.114 * c[2]; }

// The arithmetic of the register operations, one list for the one-point and the lanes
// evaluators: each defines UNARY(name, expr) and BINARY(name, expr) over its operands a and b,
// and ACC, the register a fused product is added to. madd, nmsub and msubr round the product
// before the sum, as the two operations they replace; POV-Ray's min and max keep the first value
// unless the next is strictly smaller (larger).
#define SOLIDRAY_REG_ARITHMETIC(UNARY, BINARY) \
  BINARY(add, a + b) \
  BINARY(sub, a - b) \
  BINARY(mul, a * b) \
  BINARY(div, a / b) \
  UNARY(addk, a + ip->k) \
  UNARY(subk, a - ip->k) \
  UNARY(ksub, ip->k - a) \
  UNARY(mulk, a * ip->k) \
  UNARY(divk, a / ip->k) \
  UNARY(kdiv, ip->k / a) \
  BINARY(madd, ACC + a * b) \
  BINARY(nmsub, ACC - a * b) \
  BINARY(msubr, a * b - ACC) \
  UNARY(neg, -a) \
  BINARY(eq, a == b ? 1.0 : 0.0) \
  BINARY(ne, a != b ? 1.0 : 0.0) \
  BINARY(lt, a < b ? 1.0 : 0.0) \
  BINARY(le, a <= b ? 1.0 : 0.0) \
  BINARY(gt, a > b ? 1.0 : 0.0) \
  BINARY(ge, a >= b ? 1.0 : 0.0) \
  BINARY(and_, (a != 0.0 && b != 0.0) ? 1.0 : 0.0) \
  BINARY(or_, (a != 0.0 || b != 0.0) ? 1.0 : 0.0) \
  UNARY(abs, std::fabs(a)) \
  UNARY(acos, std::acos(a)) \
  UNARY(acosh, std::acosh(a)) \
  UNARY(asin, std::asin(a)) \
  UNARY(asinh, std::asinh(a)) \
  UNARY(atan, std::atan(a)) \
  UNARY(atanh, std::atanh(a)) \
  UNARY(ceil, std::ceil(a)) \
  UNARY(cos, std::cos(a)) \
  UNARY(cosh, std::cosh(a)) \
  UNARY(exp, std::exp(a)) \
  UNARY(floor, std::floor(a)) \
  UNARY(int_, std::trunc(a)) \
  UNARY(ln, std::log(a)) \
  UNARY(log, std::log10(a)) \
  UNARY(sin, std::sin(a)) \
  UNARY(sinh, std::sinh(a)) \
  UNARY(sqrt, std::sqrt(a)) \
  UNARY(tan, std::tan(a)) \
  UNARY(tanh, std::tanh(a)) \
  UNARY(sqr, a * a) \
  BINARY(atan2, std::atan2(a, b)) \
  BINARY(pow, std::pow(a, b)) \
  BINARY(mod, std::fmod(a, b)) \
  BINARY(idiv, std::trunc(a / b)) \
  BINARY(min, b < a ? b : a) \
  BINARY(max, b > a ? b : a)

// The register code (func/registers.cpp) with threaded dispatch: each handler jumps straight to
// the next instruction's handler through a table of label addresses (GCC's and Clang's labels as
// values), so the branch predictor sees one indirect jump per handler instead of one shared one.
double evaluate_registers(const CompiledFunction& f, const double* args) {
  double r[kMaxFnVars + kMaxFnStack];
  const int nparams = f.param_count();
  for (int i = 0; i < nparams; i++) r[i] = args[i];
  for (int i = nparams; i < f.var_count; i++) r[i] = 0.0;
  const RegInstr* const code = f.reg_code.data();
  const RegInstr* ip = code;
#define SOLIDRAY_REG_LABEL(name) &&op_##name,
  static const void* const kHandlers[] = {SOLIDRAY_REG_OPS(SOLIDRAY_REG_LABEL)};
#undef SOLIDRAY_REG_LABEL
  static_assert(std::size(kHandlers) == static_cast<size_t>(RegOp::kCount), "one handler per register operation");
#define NEXT goto* kHandlers[static_cast<int>((++ip)->op)]
#define ACC r[ip->c]
#define UNARY(name, expr)    \
  op_##name : {              \
    const double a = r[ip->a]; \
    r[ip->dst] = (expr);     \
    NEXT;                    \
  }
#define BINARY(name, expr)                        \
  op_##name : {                                   \
    const double a = r[ip->a], b = r[ip->b];      \
    r[ip->dst] = (expr);                          \
    NEXT;                                         \
  }
  goto* kHandlers[static_cast<int>(ip->op)];
op_set:
  r[ip->dst] = ip->k;
  NEXT;
op_mov:
  r[ip->dst] = r[ip->a];
  NEXT;
  SOLIDRAY_REG_ARITHMETIC(UNARY, BINARY)
op_jump:
  ip = code + ip->n;
  goto* kHandlers[static_cast<int>(ip->op)];
op_jump_unless_neg:
  if (!(r[ip->a] < 0.0)) {
    ip = code + ip->n;
    goto* kHandlers[static_cast<int>(ip->op)];
  }
  NEXT;
op_jump_unless_zero:
  if (r[ip->a] != 0.0) {
    ip = code + ip->n;
    goto* kHandlers[static_cast<int>(ip->op)];
  }
  NEXT;
op_jump_if_greater:
  if (r[ip->a] > r[ip->b]) {
    ip = code + ip->n;
    goto* kHandlers[static_cast<int>(ip->op)];
  }
  NEXT;
op_call:
  r[ip->dst] = evaluate(*f.callees[ip->n], r + ip->a);
  NEXT;
op_internal:
  r[ip->dst] = ip->formula(r + ip->a);
  NEXT;
op_external: {
  double out[5] = {0, 0, 0, 0, 0};
  f.externals[ip->n]->evaluate(r[ip->a], r[ip->a + 1], r[ip->a + 2], out);
  r[ip->dst] = ip->b == static_cast<int>(FnComponent::gray) ? gray_of(out) : out[ip->b];
  NEXT;
}
op_external_call:
  r[ip->dst] = f.externals[ip->n]->call(r + ip->a);
  NEXT;
op_ret:
  return r[ip->a];
op_retk:
  return ip->k;
#undef NEXT
#undef ACC
#undef UNARY
#undef BINARY
}

// The register code on kFnLanes points at once (straight code only): each operation loops over
// the lanes, so the points' chains of dependent operations run side by side.
void evaluate_straight_lanes(const CompiledFunction& f, const double* x, const double* y, const double* z,
                             double* out) {
  constexpr int L = kFnLanes;
  double r[kMaxFnVars + kMaxFnStack][L];
  const int nparams = f.param_count();
  for (int l = 0; l < L; l++) {
    if (nparams > 0) r[0][l] = x[l];
    if (nparams > 1) r[1][l] = y[l];
    if (nparams > 2) r[2][l] = z[l];
  }
  for (int i = std::min(nparams, 3); i < f.var_count; i++)
    for (int l = 0; l < L; l++) r[i][l] = 0.0;
  const RegInstr* ip = f.reg_code.data();
#define SOLIDRAY_REG_LABEL(name) &&op_##name,
  static const void* const kHandlers[] = {SOLIDRAY_REG_OPS(SOLIDRAY_REG_LABEL)};
#undef SOLIDRAY_REG_LABEL
#define NEXT goto* kHandlers[static_cast<int>((++ip)->op)]
#define ACC r[ip->c][l]
#define UNARY(name, expr)                          \
  op_##name : {                                    \
    for (int l = 0; l < L; l++) {                  \
      const double a = r[ip->a][l];                \
      r[ip->dst][l] = (expr);                      \
    }                                              \
    NEXT;                                          \
  }
#define BINARY(name, expr)                         \
  op_##name : {                                    \
    for (int l = 0; l < L; l++) {                  \
      const double a = r[ip->a][l], b = r[ip->b][l]; \
      r[ip->dst][l] = (expr);                      \
    }                                              \
    NEXT;                                          \
  }
  // The arguments of a call for lane l, gathered from their consecutive registers.
#define GATHER(l)                                                \
  double p[kMaxFnParams];                                        \
  for (int i = 0; i < ip->c; i++) p[i] = r[ip->a + i][l]
  goto* kHandlers[static_cast<int>(ip->op)];
op_set:
  for (int l = 0; l < L; l++) r[ip->dst][l] = ip->k;
  NEXT;
op_mov:
  for (int l = 0; l < L; l++) r[ip->dst][l] = r[ip->a][l];
  NEXT;
  SOLIDRAY_REG_ARITHMETIC(UNARY, BINARY)
  // Straight code has no jumps (reg_straight).
op_jump:
op_jump_unless_neg:
op_jump_unless_zero:
op_jump_if_greater:
  return;
op_call:
  for (int l = 0; l < L; l++) {
    GATHER(l);
    r[ip->dst][l] = evaluate(*f.callees[ip->n], p);
  }
  NEXT;
op_internal:
  for (int l = 0; l < L; l++) {
    GATHER(l);
    r[ip->dst][l] = ip->formula(p);
  }
  NEXT;
op_external:
  for (int l = 0; l < L; l++) {
    double c[5] = {0, 0, 0, 0, 0};
    f.externals[ip->n]->evaluate(r[ip->a][l], r[ip->a + 1][l], r[ip->a + 2][l], c);
    r[ip->dst][l] = ip->b == static_cast<int>(FnComponent::gray) ? gray_of(c) : c[ip->b];
  }
  NEXT;
op_external_call:
  for (int l = 0; l < L; l++) {
    GATHER(l);
    r[ip->dst][l] = f.externals[ip->n]->call(p);
  }
  NEXT;
op_ret:
  for (int l = 0; l < L; l++) out[l] = r[ip->a][l];
  return;
op_retk:
  for (int l = 0; l < L; l++) out[l] = ip->k;
  return;
#undef NEXT
#undef ACC
#undef UNARY
#undef BINARY
#undef GATHER
}

}  // namespace

void evaluate_lanes(const CompiledFunction& f, int n, const double* x, const double* y, const double* z, double* out) {
  if (!f.reg_straight || n < 2) {
    for (int i = 0; i < n; i++) out[i] = evaluate_at(f, x[i], y[i], z[i]);
    return;
  }
  // Unused lanes repeat the first point (no garbage through the operations).
  double px[kFnLanes], py[kFnLanes], pz[kFnLanes], res[kFnLanes];
  for (int l = 0; l < kFnLanes; l++) {
    const int i = l < n ? l : 0;
    px[l] = x[i];
    py[l] = y[i];
    pz[l] = z[i];
  }
  evaluate_straight_lanes(f, px, py, pz, res);
  for (int i = 0; i < n; i++) out[i] = res[i];
}

double evaluate(const CompiledFunction& f, const double* args) {
  if (!f.reg_code.empty()) return evaluate_registers(f, args);
  double stack[kMaxFnStack];
  double vars[kMaxFnVars];
  const int nparams = f.param_count();
  for (int i = 0; i < nparams; i++) vars[i] = args[i];
  for (int i = nparams; i < f.var_count; i++) vars[i] = 0.0;
  int sp = 0;  // the number of values on the stack
  const FnInstr* code = f.code.data();
  const uint32_t size = static_cast<uint32_t>(f.code.size());
  for (uint32_t pc = 0; pc < size; pc++) {
    const FnInstr& in = code[pc];
    double* top = stack + sp - 1;  // the last value pushed
    switch (in.op) {
      case FnOp::constant: stack[sp++] = in.k; break;
      case FnOp::load: stack[sp++] = vars[in.a]; break;
      case FnOp::store: vars[in.a] = stack[--sp]; break;
      case FnOp::add: top[-1] += top[0]; sp--; break;
      case FnOp::sub: top[-1] -= top[0]; sp--; break;
      case FnOp::mul: top[-1] *= top[0]; sp--; break;
      case FnOp::div: top[-1] /= top[0]; sp--; break;
      case FnOp::neg: top[0] = -top[0]; break;
      case FnOp::eq: top[-1] = top[-1] == top[0] ? 1.0 : 0.0; sp--; break;
      case FnOp::ne: top[-1] = top[-1] != top[0] ? 1.0 : 0.0; sp--; break;
      case FnOp::lt: top[-1] = top[-1] < top[0] ? 1.0 : 0.0; sp--; break;
      case FnOp::le: top[-1] = top[-1] <= top[0] ? 1.0 : 0.0; sp--; break;
      case FnOp::gt: top[-1] = top[-1] > top[0] ? 1.0 : 0.0; sp--; break;
      case FnOp::ge: top[-1] = top[-1] >= top[0] ? 1.0 : 0.0; sp--; break;
      case FnOp::and_: top[-1] = (top[-1] != 0.0 && top[0] != 0.0) ? 1.0 : 0.0; sp--; break;
      case FnOp::or_: top[-1] = (top[-1] != 0.0 || top[0] != 0.0) ? 1.0 : 0.0; sp--; break;
      case FnOp::abs: top[0] = std::fabs(top[0]); break;
      case FnOp::acos: top[0] = std::acos(top[0]); break;
      case FnOp::acosh: top[0] = std::acosh(top[0]); break;
      case FnOp::asin: top[0] = std::asin(top[0]); break;
      case FnOp::asinh: top[0] = std::asinh(top[0]); break;
      case FnOp::atan: top[0] = std::atan(top[0]); break;
      case FnOp::atanh: top[0] = std::atanh(top[0]); break;
      case FnOp::ceil: top[0] = std::ceil(top[0]); break;
      case FnOp::cos: top[0] = std::cos(top[0]); break;
      case FnOp::cosh: top[0] = std::cosh(top[0]); break;
      case FnOp::exp: top[0] = std::exp(top[0]); break;
      case FnOp::floor: top[0] = std::floor(top[0]); break;
      case FnOp::int_: top[0] = std::trunc(top[0]); break;
      case FnOp::ln: top[0] = std::log(top[0]); break;
      case FnOp::log: top[0] = std::log10(top[0]); break;
      case FnOp::sin: top[0] = std::sin(top[0]); break;
      case FnOp::sinh: top[0] = std::sinh(top[0]); break;
      case FnOp::sqrt: top[0] = std::sqrt(top[0]); break;
      case FnOp::tan: top[0] = std::tan(top[0]); break;
      case FnOp::tanh: top[0] = std::tanh(top[0]); break;
      case FnOp::sqr: top[0] = top[0] * top[0]; break;
      case FnOp::atan2: top[-1] = std::atan2(top[-1], top[0]); sp--; break;
      case FnOp::pow: top[-1] = std::pow(top[-1], top[0]); sp--; break;
      case FnOp::mod: top[-1] = std::fmod(top[-1], top[0]); sp--; break;
      case FnOp::idiv: top[-1] = std::trunc(top[-1] / top[0]); sp--; break;
      // POV-Ray's min and max keep the first value unless the next is strictly smaller (larger).
      case FnOp::min: top[-1] = top[0] < top[-1] ? top[0] : top[-1]; sp--; break;
      case FnOp::max: top[-1] = top[0] > top[-1] ? top[0] : top[-1]; sp--; break;
      case FnOp::jump: pc = in.a - 1; break;
      case FnOp::jump_unless_neg:
        if (!(stack[--sp] < 0.0)) pc = in.a - 1;
        break;
      case FnOp::jump_unless_zero:
        if (stack[--sp] != 0.0) pc = in.a - 1;
        break;
      case FnOp::jump_if_greater:
        sp -= 2;
        if (stack[sp] > stack[sp + 1]) pc = in.a - 1;
        break;
      case FnOp::call: {
        const CompiledFunction& callee = *f.callees[in.a];
        sp -= callee.param_count();
        stack[sp] = evaluate(callee, stack + sp);
        sp++;
        break;
      }
      case FnOp::internal: {
        const InternalFunction& fn = *internal_function(static_cast<int>(in.a));
        sp -= fn.params;
        stack[sp] = fn.formula(stack + sp);
        sp++;
        break;
      }
      case FnOp::external: {
        double out[5] = {0, 0, 0, 0, 0};
        sp -= 3;
        f.externals[in.a]->evaluate(stack[sp], stack[sp + 1], stack[sp + 2], out);
        const int c = static_cast<int>(in.k);
        stack[sp++] = c == static_cast<int>(FnComponent::gray) ? gray_of(out) : out[c];
        break;
      }
      case FnOp::external_call: {
        sp -= static_cast<int>(in.k);
        stack[sp] = f.externals[in.a]->call(stack + sp);
        sp++;
        break;
      }
      case FnOp::kCount: break;
    }
  }
  return sp > 0 ? stack[sp - 1] : 0.0;
}

double evaluate_at(const CompiledFunction& f, double x, double y, double z) {
  // Only the parameters the function has are set (clearing all kMaxFnParams cost more than many
  // functions do).
  double args[kMaxFnParams];
  args[0] = x;
  args[1] = y;
  args[2] = z;
  for (int i = 3; i < f.param_count(); i++) args[i] = 0.0;
  return evaluate(f, args);
}

}  // namespace solidray

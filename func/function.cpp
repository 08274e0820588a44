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
  BINARY(add, a + b)
  BINARY(sub, a - b)
  BINARY(mul, a * b)
  BINARY(div, a / b)
  UNARY(addk, a + ip->k)
  UNARY(subk, a - ip->k)
  UNARY(ksub, ip->k - a)
  UNARY(mulk, a * ip->k)
  UNARY(divk, a / ip->k)
  UNARY(kdiv, ip->k / a)
  // The product is rounded before the sum, as in the two operations it replaces.
  BINARY(madd, r[ip->c] + a * b)
  BINARY(nmsub, r[ip->c] - a * b)
  BINARY(msubr, a * b - r[ip->c])
  UNARY(neg, -a)
  BINARY(eq, a == b ? 1.0 : 0.0)
  BINARY(ne, a != b ? 1.0 : 0.0)
  BINARY(lt, a < b ? 1.0 : 0.0)
  BINARY(le, a <= b ? 1.0 : 0.0)
  BINARY(gt, a > b ? 1.0 : 0.0)
  BINARY(ge, a >= b ? 1.0 : 0.0)
  BINARY(and_, (a != 0.0 && b != 0.0) ? 1.0 : 0.0)
  BINARY(or_, (a != 0.0 || b != 0.0) ? 1.0 : 0.0)
  UNARY(abs, std::fabs(a))
  UNARY(acos, std::acos(a))
  UNARY(acosh, std::acosh(a))
  UNARY(asin, std::asin(a))
  UNARY(asinh, std::asinh(a))
  UNARY(atan, std::atan(a))
  UNARY(atanh, std::atanh(a))
  UNARY(ceil, std::ceil(a))
  UNARY(cos, std::cos(a))
  UNARY(cosh, std::cosh(a))
  UNARY(exp, std::exp(a))
  UNARY(floor, std::floor(a))
  UNARY(int_, std::trunc(a))
  UNARY(ln, std::log(a))
  UNARY(log, std::log10(a))
  UNARY(sin, std::sin(a))
  UNARY(sinh, std::sinh(a))
  UNARY(sqrt, std::sqrt(a))
  UNARY(tan, std::tan(a))
  UNARY(tanh, std::tanh(a))
  UNARY(sqr, a * a)
  BINARY(atan2, std::atan2(a, b))
  BINARY(pow, std::pow(a, b))
  BINARY(mod, std::fmod(a, b))
  BINARY(idiv, std::trunc(a / b))
  // POV-Ray's min and max keep the first value unless the next is strictly smaller (larger).
  BINARY(min, b < a ? b : a)
  BINARY(max, b > a ? b : a)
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
#undef UNARY
#undef BINARY
}

}  // namespace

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

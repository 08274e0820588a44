// The translation of a function's stack code into its register form (func/function.h RegOp).
// The stack code's depth at each instruction is fixed, so stack slot i becomes register
// var_count + i. While translating, the stack holds references instead of values: a load or a
// constant emits nothing and the operation that takes it reads the variable or carries the
// constant. References are written into their slots ("materialized") only where a slot must hold
// its value: at jump targets and before jumps (all paths meet with the same registers), as the
// arguments of a call (which read consecutive registers), and before a variable they name is
// stored to.
#include <algorithm>
#include <optional>
#include <vector>

#include "func/function.h"

namespace solidray {

namespace {

// A value of the translated stack: a register or a constant.
struct Ref {
  bool is_const = false;
  uint8_t reg = 0;
  double k = 0.0;
};

std::optional<RegOp> unary_op(FnOp op) {
  switch (op) {
    case FnOp::neg: return RegOp::neg;
    case FnOp::abs: return RegOp::abs;
    case FnOp::acos: return RegOp::acos;
    case FnOp::acosh: return RegOp::acosh;
    case FnOp::asin: return RegOp::asin;
    case FnOp::asinh: return RegOp::asinh;
    case FnOp::atan: return RegOp::atan;
    case FnOp::atanh: return RegOp::atanh;
    case FnOp::ceil: return RegOp::ceil;
    case FnOp::cos: return RegOp::cos;
    case FnOp::cosh: return RegOp::cosh;
    case FnOp::exp: return RegOp::exp;
    case FnOp::floor: return RegOp::floor;
    case FnOp::int_: return RegOp::int_;
    case FnOp::ln: return RegOp::ln;
    case FnOp::log: return RegOp::log;
    case FnOp::sin: return RegOp::sin;
    case FnOp::sinh: return RegOp::sinh;
    case FnOp::sqrt: return RegOp::sqrt;
    case FnOp::tan: return RegOp::tan;
    case FnOp::tanh: return RegOp::tanh;
    case FnOp::sqr: return RegOp::sqr;
    case FnOp::constant: case FnOp::load: case FnOp::store: case FnOp::add: case FnOp::sub: case FnOp::mul:
    case FnOp::div: case FnOp::eq: case FnOp::ne: case FnOp::lt: case FnOp::le: case FnOp::gt: case FnOp::ge:
    case FnOp::and_: case FnOp::or_: case FnOp::atan2: case FnOp::pow: case FnOp::mod: case FnOp::idiv:
    case FnOp::min: case FnOp::max: case FnOp::jump: case FnOp::jump_unless_neg: case FnOp::jump_unless_zero:
    case FnOp::jump_if_greater: case FnOp::call: case FnOp::internal: case FnOp::external:
    case FnOp::external_call: case FnOp::kCount:
      return std::nullopt;
  }
  return std::nullopt;
}

std::optional<RegOp> binary_op(FnOp op) {
  switch (op) {
    case FnOp::add: return RegOp::add;
    case FnOp::sub: return RegOp::sub;
    case FnOp::mul: return RegOp::mul;
    case FnOp::div: return RegOp::div;
    case FnOp::eq: return RegOp::eq;
    case FnOp::ne: return RegOp::ne;
    case FnOp::lt: return RegOp::lt;
    case FnOp::le: return RegOp::le;
    case FnOp::gt: return RegOp::gt;
    case FnOp::ge: return RegOp::ge;
    case FnOp::and_: return RegOp::and_;
    case FnOp::or_: return RegOp::or_;
    case FnOp::atan2: return RegOp::atan2;
    case FnOp::pow: return RegOp::pow;
    case FnOp::mod: return RegOp::mod;
    case FnOp::idiv: return RegOp::idiv;
    case FnOp::min: return RegOp::min;
    case FnOp::max: return RegOp::max;
    case FnOp::constant: case FnOp::load: case FnOp::store: case FnOp::neg: case FnOp::abs: case FnOp::acos:
    case FnOp::acosh: case FnOp::asin: case FnOp::asinh: case FnOp::atan: case FnOp::atanh: case FnOp::ceil:
    case FnOp::cos: case FnOp::cosh: case FnOp::exp: case FnOp::floor: case FnOp::int_: case FnOp::ln:
    case FnOp::log: case FnOp::sin: case FnOp::sinh: case FnOp::sqrt: case FnOp::tan: case FnOp::tanh:
    case FnOp::sqr: case FnOp::jump: case FnOp::jump_unless_neg: case FnOp::jump_unless_zero:
    case FnOp::jump_if_greater: case FnOp::call: case FnOp::internal: case FnOp::external:
    case FnOp::external_call: case FnOp::kCount:
      return std::nullopt;
  }
  return std::nullopt;
}

bool is_jump(FnOp op) {
  return op == FnOp::jump || op == FnOp::jump_unless_neg || op == FnOp::jump_unless_zero || op == FnOp::jump_if_greater;
}

class Translation {
 public:
  explicit Translation(const CompiledFunction& f)
      : f_(f), vars_(f.var_count), targets_(f.code.size() + 1, false), depth_at_(f.code.size() + 1, -1),
        new_pc_(f.code.size() + 1, 0) {}

  // The register code, or nothing when the stack code is not well formed.
  std::optional<std::vector<RegInstr>> run() {
    const size_t size = f_.code.size();
    if (vars_ < f_.param_count() || vars_ > kMaxFnVars) return std::nullopt;
    for (const FnInstr& in : f_.code)
      if (is_jump(in.op)) {
        if (in.a > size) return std::nullopt;
        targets_[in.a] = true;
      }
    bool after_jump = false;  // the previous instruction was an unconditional jump
    for (size_t pc = 0; pc <= size; pc++) {
      if (after_jump) {
        // Reached only by jumps: the stack is what they left, in its slots.
        if (!targets_[pc] || depth_at_[pc] < 0) return std::nullopt;
        stack_.clear();
        for (int i = 0; i < depth_at_[pc]; i++) stack_.push_back(Ref{false, home(i), 0.0});
      } else if (targets_[pc]) {
        materialize_all();
        if (depth_at_[pc] >= 0 && depth_at_[pc] != depth()) return std::nullopt;
        depth_at_[pc] = depth();
      }
      if (targets_[pc]) fuse_floor_ = out_.size();
      new_pc_[pc] = static_cast<uint32_t>(out_.size());
      if (pc == size) break;
      const FnInstr& in = f_.code[pc];
      if (!step(in)) return std::nullopt;
      if (max_depth_ + vars_ > kMaxFnVars + kMaxFnStack) return std::nullopt;
      after_jump = in.op == FnOp::jump;
    }
    finish();
    for (RegInstr& r : out_)
      if (r.op == RegOp::jump || r.op == RegOp::jump_unless_neg || r.op == RegOp::jump_unless_zero ||
          r.op == RegOp::jump_if_greater)
        r.n = new_pc_[r.n];
    return out_;
  }

 private:
  const CompiledFunction& f_;
  int vars_;
  std::vector<bool> targets_;    // per instruction: some jump goes there
  std::vector<int> depth_at_;    // per instruction: the stack depth there (-1 not known yet)
  std::vector<uint32_t> new_pc_; // per instruction: where its translation starts
  std::vector<Ref> stack_;
  std::vector<RegInstr> out_;
  size_t fuse_floor_ = 0;  // no instruction before this index may be fused (a jump target follows it)
  int max_depth_ = 0;

  int depth() const { return static_cast<int>(stack_.size()); }
  uint8_t home(int slot) const { return static_cast<uint8_t>(vars_ + slot); }
  void push(const Ref& r) {
    stack_.push_back(r);
    max_depth_ = std::max(max_depth_, depth());
  }
  void emit(RegOp op, uint8_t dst, uint8_t a = 0, uint8_t b = 0, uint32_t n = 0, double k = 0.0) {
    RegInstr r;
    r.op = op;
    r.dst = dst;
    r.a = a;
    r.b = b;
    r.n = n;
    r.k = k;
    out_.push_back(r);
  }
  // Writes slot i's value into its register; returns that register.
  uint8_t materialize(int slot) {
    Ref& r = stack_[slot];
    const uint8_t h = home(slot);
    if (r.is_const) emit(RegOp::set, h, 0, 0, 0, r.k);
    else if (r.reg != h) emit(RegOp::mov, h, r.reg);
    r = Ref{false, h, 0.0};
    return h;
  }
  void materialize_all() {
    for (int i = 0; i < depth(); i++) materialize(i);
  }
  // The register holding slot i's value (a constant is written into the slot's register).
  uint8_t reg_of(int slot) { return stack_[slot].is_const ? materialize(slot) : stack_[slot].reg; }
  // The record of the stack depth a jump leaves at its target.
  bool jump_depth(uint32_t target) {
    if (depth_at_[target] >= 0 && depth_at_[target] != depth()) return false;
    depth_at_[target] = depth();
    return true;
  }

  bool step(const FnInstr& in) {
    if (const std::optional<RegOp> u = unary_op(in.op)) {
      if (depth() < 1) return false;
      const int s = depth() - 1;
      emit(*u, home(s), reg_of(s));
      stack_[s] = Ref{false, home(s), 0.0};
      return true;
    }
    if (const std::optional<RegOp> b = binary_op(in.op)) return binary(in.op, *b);
    switch (in.op) {
      case FnOp::constant: push(Ref{true, 0, in.k}); return true;
      case FnOp::load:
        if (in.a >= static_cast<uint32_t>(vars_)) return false;
        push(Ref{false, static_cast<uint8_t>(in.a), 0.0});
        return true;
      case FnOp::store: return store(in.a);
      case FnOp::jump:
        materialize_all();
        emit(RegOp::jump, 0, 0, 0, in.a);
        return jump_depth(in.a);
      case FnOp::jump_unless_neg:
      case FnOp::jump_unless_zero: {
        if (depth() < 1) return false;
        const uint8_t c = reg_of(depth() - 1);
        stack_.pop_back();
        materialize_all();
        emit(in.op == FnOp::jump_unless_neg ? RegOp::jump_unless_neg : RegOp::jump_unless_zero, 0, c, 0, in.a);
        return jump_depth(in.a);
      }
      case FnOp::jump_if_greater: {
        if (depth() < 2) return false;
        const uint8_t a = reg_of(depth() - 2), b = reg_of(depth() - 1);
        stack_.resize(stack_.size() - 2);
        materialize_all();
        emit(RegOp::jump_if_greater, 0, a, b, in.a);
        return jump_depth(in.a);
      }
      case FnOp::call:
        if (in.a >= f_.callees.size()) return false;
        return call(RegOp::call, f_.callees[in.a]->param_count(), in.a, 0, nullptr);
      case FnOp::internal: {
        const InternalFunction* fn = internal_function(static_cast<int>(in.a));
        if (!fn || !fn->formula) return false;
        return call(RegOp::internal, fn->params, in.a, 0, fn->formula);
      }
      case FnOp::external:
        if (in.a >= f_.externals.size() || in.k < 0 || in.k >= static_cast<double>(FnComponent::kCount)) return false;
        return call(RegOp::external, 3, in.a, static_cast<uint8_t>(in.k), nullptr);
      case FnOp::external_call:
        if (in.a >= f_.externals.size()) return false;
        return call(RegOp::external_call, static_cast<int>(in.k), in.a, 0, nullptr);
      case FnOp::add: case FnOp::sub: case FnOp::mul: case FnOp::div: case FnOp::neg: case FnOp::eq: case FnOp::ne:
      case FnOp::lt: case FnOp::le: case FnOp::gt: case FnOp::ge: case FnOp::and_: case FnOp::or_: case FnOp::abs:
      case FnOp::acos: case FnOp::acosh: case FnOp::asin: case FnOp::asinh: case FnOp::atan: case FnOp::atanh:
      case FnOp::ceil: case FnOp::cos: case FnOp::cosh: case FnOp::exp: case FnOp::floor: case FnOp::int_:
      case FnOp::ln: case FnOp::log: case FnOp::sin: case FnOp::sinh: case FnOp::sqrt: case FnOp::tan:
      case FnOp::tanh: case FnOp::sqr: case FnOp::atan2: case FnOp::pow: case FnOp::mod: case FnOp::idiv:
      case FnOp::min: case FnOp::max: case FnOp::kCount:
        return false;  // the operations above, or not an operation
    }
    return false;
  }

  bool store(uint32_t v) {
    if (depth() < 1 || v >= static_cast<uint32_t>(vars_)) return false;
    const Ref value = stack_.back();
    stack_.pop_back();
    // Slots still naming the variable keep its old value.
    for (int i = 0; i < depth(); i++)
      if (!stack_[i].is_const && stack_[i].reg == v) materialize(i);
    if (value.is_const) emit(RegOp::set, static_cast<uint8_t>(v), 0, 0, 0, value.k);
    else emit(RegOp::mov, static_cast<uint8_t>(v), value.reg);
    return true;
  }

  // Arguments in n consecutive slots, the result in the first of them.
  bool call(RegOp op, int n, uint32_t index, uint8_t b, double (*formula)(const double*)) {
    if (n < 0 || depth() < n) return false;
    const int s = depth() - n;
    const int lead = leading_variables(s, n);
    uint8_t args = home(s);
    if (lead > 0) {
      // f(x, y, z, ...) at the bottom of the stack of a function of x, y, z: the variables are the
      // first arguments where they are and the others follow them in slots 0, 1, ... (moved down
      // in increasing order, so none is overwritten before it is read).
      for (int i = lead; i < n; i++) {
        const Ref r = stack_[i];
        if (r.is_const) emit(RegOp::set, home(i - lead), 0, 0, 0, r.k);
        else if (r.reg != home(i - lead)) emit(RegOp::mov, home(i - lead), r.reg);
      }
      args = 0;
    } else {
      for (int i = s; i < depth(); i++) materialize(i);
    }
    emit(op, home(s), args, b, index);
    out_.back().formula = formula;
    out_.back().c = static_cast<uint8_t>(n);
    stack_.resize(static_cast<size_t>(s));
    push(Ref{false, home(s), 0.0});
    return true;
  }

  // How many of a call's n arguments, from slot s = 0, are all the variables in order (then the
  // registers already hold them, and the other arguments can follow from slot 0); 0 when not so.
  int leading_variables(int s, int n) const {
    if (s != 0 || vars_ == 0 || n < vars_) return 0;
    for (int i = 0; i < vars_; i++)
      if (stack_[i].is_const || stack_[i].reg != i) return 0;
    return vars_;
  }

  bool binary(FnOp op, RegOp rop) {
    if (depth() < 2) return false;
    const int s = depth() - 2;
    const Ref a = stack_[s], b = stack_[s + 1];
    const uint8_t dst = home(s);
    const bool arith = op == FnOp::add || op == FnOp::sub || op == FnOp::mul || op == FnOp::div;
    if (arith && a.is_const != b.is_const) {
      // One constant operand: it goes into the instruction. a + k and k + a are the same
      // (IEEE addition and multiplication commute); k - a and k / a have their own operations.
      const Ref& r = a.is_const ? b : a;
      const double k = a.is_const ? a.k : b.k;
      RegOp kop = RegOp::addk;
      if (op == FnOp::mul) kop = RegOp::mulk;
      if (op == FnOp::sub) kop = a.is_const ? RegOp::ksub : RegOp::subk;
      if (op == FnOp::div) kop = a.is_const ? RegOp::kdiv : RegOp::divk;
      emit(kop, dst, r.reg, 0, 0, k);
    } else if ((op == FnOp::add || op == FnOp::sub) && fuse_product(op, s, a, b)) {
      // done: the product just computed became a multiply-add
    } else {
      const uint8_t ra = reg_of(s), rb = reg_of(s + 1);
      emit(rop, dst, ra, rb);
    }
    stack_.resize(static_cast<size_t>(s));
    push(Ref{false, dst, 0.0});
    return true;
  }

  // a + b or a - b where one of them is the product the last instruction computed into its slot:
  // that instruction becomes the multiply-add (both roundings kept).
  bool fuse_product(FnOp op, int s, const Ref& a, const Ref& b) {
    if (a.is_const || b.is_const || out_.size() <= fuse_floor_) return false;
    RegInstr& last = out_.back();
    if (last.op != RegOp::mul) return false;
    const bool b_fresh = b.reg == home(s + 1) && last.dst == home(s + 1);
    const bool a_fresh = !b_fresh && a.reg == home(s) && last.dst == home(s);
    if (!a_fresh && !b_fresh) return false;
    last.c = b_fresh ? a.reg : b.reg;
    last.dst = home(s);
    if (op == FnOp::add) last.op = RegOp::madd;
    else last.op = b_fresh ? RegOp::nmsub : RegOp::msubr;
    return true;
  }

  void finish() {
    if (stack_.empty()) {
      emit(RegOp::retk, 0);
      return;
    }
    const Ref& top = stack_.back();
    if (top.is_const) emit(RegOp::retk, 0, 0, 0, 0, top.k);
    else emit(RegOp::ret, 0, top.reg);
  }
};

}  // namespace

void compile_registers(CompiledFunction& f) {
  f.reg_code.clear();
  f.reg_straight = false;
  if (f.vector_body || f.code.empty()) return;
  Translation t(f);
  if (std::optional<std::vector<RegInstr>> code = t.run()) f.reg_code = std::move(*code);
  f.reg_straight = !f.reg_code.empty();
  for (const RegInstr& r : f.reg_code)
    if (r.op == RegOp::jump || r.op == RegOp::jump_unless_neg || r.op == RegOp::jump_unless_zero ||
        r.op == RegOp::jump_if_greater)
      f.reg_straight = false;
}

}  // namespace solidray

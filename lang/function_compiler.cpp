// The compiler of POV-Ray's function language: `function [ (params) ] { body }` read through the
// parser's token layer (so directives and macros in the body run at declaration, as in POV-Ray)
// and turned into func/function.h's stack code, with constants folded. The language of function
// bodies is POV-Ray's, not the scene language's: floats only, exact comparisons, no '!' and no
// '?:', declared floats read as constants, x/u y/v z naming the first registers.
#include "lang/expressions.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "func/function.h"

namespace solidray {

namespace {

// A built-in of the function language: its keyword, its operation (for the one- and two-argument
// ones) and how many arguments it takes (-1: the special forms below).
struct FnBuiltin {
  std::string_view name;
  FnOp op;
  int args;
};

constexpr FnBuiltin kFnBuiltins[] = {
    {"abs", FnOp::abs, 1},     {"acos", FnOp::acos, 1},   {"acosh", FnOp::acosh, 1}, {"asin", FnOp::asin, 1},
    {"asinh", FnOp::asinh, 1}, {"atan", FnOp::atan, 1},   {"atanh", FnOp::atanh, 1}, {"ceil", FnOp::ceil, 1},
    {"cos", FnOp::cos, 1},     {"cosh", FnOp::cosh, 1},   {"exp", FnOp::exp, 1},     {"floor", FnOp::floor, 1},
    {"int", FnOp::int_, 1},    {"ln", FnOp::ln, 1},       {"log", FnOp::log, 1},     {"sin", FnOp::sin, 1},
    {"sinh", FnOp::sinh, 1},   {"sqrt", FnOp::sqrt, 1},   {"tan", FnOp::tan, 1},     {"tanh", FnOp::tanh, 1},
    {"sqr", FnOp::sqr, 1},     {"atan2", FnOp::atan2, 2}, {"pow", FnOp::pow, 2},     {"mod", FnOp::mod, 2},
    {"div", FnOp::idiv, 2},    {"radians", FnOp::mul, -1}, {"degrees", FnOp::mul, -1}, {"min", FnOp::min, -1},
    {"max", FnOp::max, -1},    {"select", FnOp::jump, -1}, {"sum", FnOp::add, -1},   {"prod", FnOp::mul, -1},
};

// How many values an operation takes off the stack and puts back (jumps and calls aside).
int pops(FnOp op) {
  switch (op) {
    case FnOp::constant: case FnOp::load: case FnOp::jump: return 0;
    case FnOp::store: case FnOp::jump_unless_neg: case FnOp::jump_unless_zero: return 1;
    case FnOp::jump_if_greater: return 2;
    case FnOp::add: case FnOp::sub: case FnOp::mul: case FnOp::div: case FnOp::eq: case FnOp::ne: case FnOp::lt:
    case FnOp::le: case FnOp::gt: case FnOp::ge: case FnOp::and_: case FnOp::or_: case FnOp::atan2: case FnOp::pow:
    case FnOp::mod: case FnOp::idiv: case FnOp::min: case FnOp::max: return 2;
    case FnOp::neg: case FnOp::abs: case FnOp::acos: case FnOp::acosh: case FnOp::asin: case FnOp::asinh:
    case FnOp::atan: case FnOp::atanh: case FnOp::ceil: case FnOp::cos: case FnOp::cosh: case FnOp::exp:
    case FnOp::floor: case FnOp::int_: case FnOp::ln: case FnOp::log: case FnOp::sin: case FnOp::sinh:
    case FnOp::sqrt: case FnOp::tan: case FnOp::tanh: case FnOp::sqr: return 1;
    case FnOp::call: case FnOp::internal: case FnOp::external: case FnOp::external_call: case FnOp::kCount:
      return 0;  // counted by the caller
  }
  return 0;
}
// Whether an operation leaves a value on the stack (all but stores and jumps do).
bool pushes(FnOp op) {
  return !(op == FnOp::store || op == FnOp::jump || op == FnOp::jump_unless_neg || op == FnOp::jump_unless_zero ||
           op == FnOp::jump_if_greater || op == FnOp::kCount);
}

class FnCompiler {
 public:
  FnCompiler(Parser& p, CompiledFunction& f) : p_(p), f_(f) {
    f_.var_count = f_.param_count();
    // x and u name the same register, as do y and v: the last parameter of either name.
    for (int i = 0; i < f_.param_count(); i++) {
      const std::string& n = f_.params[i];
      if (n == "x" || n == "u") reg_[0] = i;
      if (n == "y" || n == "v") reg_[1] = i;
      if (n == "z") reg_[2] = i;
    }
  }

  // expression = logic_or ;  (stops before the ')' ',' or '}' that follows it)
  void expression() { binary(1); }

  // Set when the body calls a function solidray cannot compute: that function's kind.
  std::string uncomputed;

 private:
  Parser& p_;
  CompiledFunction& f_;
  int reg_[3] = {-1, -1, -1};
  std::vector<std::pair<std::string, int>> locals_;  // sum/prod counters in scope, innermost last
  int depth_ = 0;          // values on the stack now
  size_t fold_floor_ = 0;  // no folding across a jump target: code before this index is fixed

  // ---- emitting ----
  uint32_t emit(FnOp op, uint32_t a = 0, double k = 0.0, int extra_pops = 0, const Token* at = nullptr) {
    depth_ -= pops(op) + extra_pops;
    if (pushes(op)) depth_++;
    if (depth_ > kMaxFnStack) p_.fail(at ? *at : p_.peek().tok, "function too deeply nested (more than 64 values at once)");
    f_.stack_size = std::max(f_.stack_size, depth_);
    f_.code.push_back(FnInstr{op, a, k});
    return static_cast<uint32_t>(f_.code.size() - 1);
  }
  // The code from `from` on is only constants followed by `op`: replace it by its value.
  void fold(size_t from) {
    if (from < fold_floor_) return;
    for (size_t i = from; i + 1 < f_.code.size(); i++)
      if (f_.code[i].op != FnOp::constant) return;
    CompiledFunction tmp;
    tmp.code.assign(f_.code.begin() + static_cast<std::ptrdiff_t>(from), f_.code.end());
    tmp.stack_size = kMaxFnStack;
    const double v = evaluate(tmp, nullptr);
    f_.code.resize(from);
    f_.code.push_back(FnInstr{FnOp::constant, 0, v});
  }
  void label() { fold_floor_ = f_.code.size(); }
  void patch(uint32_t jump) { f_.code[jump].a = static_cast<uint32_t>(f_.code.size()); }
  int new_var(const Token& at) {
    if (f_.var_count >= kMaxFnVars) p_.fail(at, "too many local values in one function (more than 64)");
    return f_.var_count++;
  }

  // ---- the grammar ----
  // binary = unary { binop unary } ;  | 1, & 2, comparisons 3, + - 4, * / 5, all left-associative
  void binary(int min_prec) {
    const size_t start = f_.code.size();
    unary();
    for (;;) {
      const PToken& next = p_.peek();
      const int prec = precedence(next);
      if (prec == 0 || prec < min_prec) return;
      const Token op = next.tok;
      p_.drop_peeked();
      binary(prec + 1);
      emit(binary_op(op.text), 0, 0.0, 0, &op);
      fold(start);
    }
  }
  static int precedence(const PToken& t) {
    if (t.tok.kind != TokenKind::symbol) return 0;
    const std::string_view s = t.tok.text;
    if (s == "|") return 1;
    if (s == "&") return 2;
    if (s == "=" || s == "!=" || s == "<" || s == "<=" || s == ">" || s == ">=") return 3;
    if (s == "+" || s == "-") return 4;
    if (s == "*" || s == "/") return 5;
    return 0;
  }
  static FnOp binary_op(std::string_view s) {
    if (s == "|") return FnOp::or_;
    if (s == "&") return FnOp::and_;
    if (s == "=") return FnOp::eq;
    if (s == "!=") return FnOp::ne;
    if (s == "<") return FnOp::lt;
    if (s == "<=") return FnOp::le;
    if (s == ">") return FnOp::gt;
    if (s == ">=") return FnOp::ge;
    if (s == "+") return FnOp::add;
    if (s == "-") return FnOp::sub;
    if (s == "*") return FnOp::mul;
    return FnOp::div;
  }

  // unary = ( "-" | "+" ) unary | primary ;
  void unary() {
    const PToken& next = p_.peek();
    if (next.tok.kind == TokenKind::symbol && (next.tok.text == "-" || next.tok.text == "+")) {
      const bool minus = next.tok.text == "-";
      p_.drop_peeked();
      const size_t start = f_.code.size();
      unary();
      if (minus) {
        emit(FnOp::neg);
        fold(start);
      }
      return;
    }
    if (next.tok.kind == TokenKind::symbol && next.tok.text == "!")
      p_.fail(next.tok, "'!' cannot be used in a function (POV-Ray's functions have no logical not; use 1 - a or a = 0)");
    primary();
  }

  // primary = number | "(" expression ")" | parameter | local | float_identifier | constant
  //         | builtin "(" args ")" | function_identifier "(" args ")" [ "." member ] ;
  void primary() {
    Parser::DepthGuard guard(p_, p_.peek().tok);
    PToken t = p_.next();
    const Token& tok = t.tok;
    if (tok.kind == TokenKind::number) {
      emit(FnOp::constant, 0, tok.number);
      return;
    }
    if (tok.kind == TokenKind::symbol && tok.text == "(") {
      expression();
      p_.expect_symbol(")", "to close '(' in the function");
      return;
    }
    if (tok.kind == TokenKind::identifier || tok.kind == TokenKind::keyword) {
      if (variable(tok)) return;
      if (tok.kind == TokenKind::keyword && tok.role == KeywordRole::function) return builtin(t);
      if (tok.kind == TokenKind::keyword && tok.role == KeywordRole::constant) {
        ExprParser e(p_);
        std::optional<Value> v = e.constant(t);
        if (v && std::holds_alternative<double>(v->data)) {
          emit(FnOp::constant, 0, std::get<double>(v->data));
          return;
        }
      }
      if (tok.kind == TokenKind::identifier) return identifier(t);
    }
    if (tok.kind == TokenKind::end_of_file) p_.fail(tok, "expected an expression in the function, found end of file");
    p_.fail(tok, "expected an expression in the function, found " + p_.describe(tok));
  }

  // x y z u v, a sum/prod counter or a parameter: true when the token names one.
  bool variable(const Token& tok) {
    const std::string_view n = tok.text;
    if (n.size() == 1 && (n == "x" || n == "u" || n == "y" || n == "v" || n == "z")) {
      const int r = reg_[n == "x" || n == "u" ? 0 : n == "y" || n == "v" ? 1 : 2];
      if (r < 0) emit(FnOp::constant, 0, 0.0);  // POV-Ray's registers x, y, z start at 0
      else emit(FnOp::load, static_cast<uint32_t>(r));
      return true;
    }
    for (auto it = locals_.rbegin(); it != locals_.rend(); ++it)
      if (it->first == n) {
        emit(FnOp::load, static_cast<uint32_t>(it->second));
        return true;
      }
    for (int i = 0; i < f_.param_count(); i++)
      if (f_.params[i] == n) {
        emit(FnOp::load, static_cast<uint32_t>(i));
        return true;
      }
    return false;
  }

  // A declared identifier: a float is a constant, a function is called.
  void identifier(const PToken& t) {
    const Token& tok = t.tok;
    if (!t.sym) {
      std::vector<std::string_view> names = p_.visible_names();
      for (const std::string& n : f_.params) names.push_back(n);
      const std::string guess = closest_match(tok.text, names);
      p_.fail(tok, "undeclared identifier '" + std::string(tok.text) + "' in the function" +
                       (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    }
    const Value& v = *t.sym;
    if (const double* d = std::get_if<double>(&v.data)) {
      emit(FnOp::constant, 0, *d);
      return;
    }
    if (auto* u = std::get_if<Unsupported>(&v.data)) p_.fail_unsupported(tok, *u);
    if (auto* fn = std::get_if<std::shared_ptr<const FunctionDef>>(&v.data)) return call(t, **fn);
    p_.fail(tok, "a function can use only floats and functions; '" + std::string(tok.text) + "' is a " + type_name(v));
  }

  // Reads "(" expression { "," expression } ")" emitting each; returns how many.
  int arguments(const PToken& name) {
    p_.expect_symbol("(", {"after '", name.tok.text, "'"});
    int n = 0;
    if (p_.accept_symbol(")")) return 0;
    for (;;) {
      expression();
      n++;
      if (p_.accept_symbol(")")) return n;
      p_.expect_symbol(",", {"between the arguments of '", name.tok.text, "'"});
    }
  }

  void call(const PToken& name, const FunctionDef& def) {
    if (!def.compiled) {
      // A call of a function solidray cannot compute: so is this one (reported where it is used).
      if (uncomputed.empty()) uncomputed = def.not_computed;
      p_.skip_parens(name);
      if (p_.at_symbol(".")) {
        p_.next();
        p_.next();
      }
      emit(FnOp::constant, 0, 0.0);
      return;
    }
    const CompiledFunction& callee = *def.compiled;
    const int n = arguments(name);
    if (n != callee.param_count())
      p_.fail(name.tok, "function '" + std::string(name.tok.text) + "' takes " + std::to_string(callee.param_count()) +
                            " argument(s), " + std::to_string(n) + " given");
    if (callee.vector_body) {
      // A pigment function: the caller names the component it wants.
      p_.expect_symbol(".", {"after the call of the pigment function '", name.tok.text, "' (a member: .red, .gray, ...)"});
      PToken member = p_.next();
      // The external takes x, y, z: a one-parameter (spline) function gets y = z = 0.
      for (int i = n; i < 3; i++) emit(FnOp::constant, 0, 0.0);
      f_.externals.push_back(callee.vector_body);
      emit(FnOp::external, static_cast<uint32_t>(f_.externals.size() - 1), component(member), 3);
      return;
    }
    if (runs_in_place(callee)) {
      // functions.inc's f_* are `load 0 .. load n-1` and one internal (or noise) operation: the
      // arguments are on the stack already, so the operation runs here, with no nested call.
      const FnInstr& body = callee.code.back();
      uint32_t a = body.a;
      if (body.op != FnOp::internal) {
        f_.externals.push_back(callee.externals[body.a]);
        a = static_cast<uint32_t>(f_.externals.size() - 1);
      }
      emit(body.op, a, body.k, n, &name.tok);
      return;
    }
    f_.callees.push_back(def.compiled);
    emit(FnOp::call, static_cast<uint32_t>(f_.callees.size() - 1), 0.0, n, &name.tok);
  }

  // Whether a function is only its parameters loaded in order and one internal, external or
  // external_call operation that takes them all.
  static bool runs_in_place(const CompiledFunction& f) {
    const int n = f.param_count();
    if (static_cast<int>(f.code.size()) != n + 1 || f.var_count != n) return false;
    for (int i = 0; i < n; i++)
      if (f.code[i].op != FnOp::load || f.code[i].a != static_cast<uint32_t>(i)) return false;
    const FnInstr& last = f.code.back();
    if (last.op == FnOp::internal) return true;
    if (last.op == FnOp::external) return n == 3;
    return last.op == FnOp::external_call && static_cast<int>(last.k) == n;
  }

  double component(const PToken& member) {
    const std::string_view m = member.tok.text;
    FnComponent c = FnComponent::kCount;
    if (m == "x" || m == "u" || m == "red") c = FnComponent::red;
    if (m == "y" || m == "v" || m == "green") c = FnComponent::green;
    if (m == "z" || m == "blue") c = FnComponent::blue;
    if (m == "t" || m == "filter") c = FnComponent::filter;
    if (m == "transmit") c = FnComponent::transmit;
    if (m == "gray" || m == "grey") c = FnComponent::gray;
    if (c == FnComponent::kCount)
      p_.fail(member.tok, "expected a colour or vector member after '.' (x, y, z, t, red, green, blue, filter, transmit, gray), found " +
                              p_.describe(member.tok));
    return static_cast<double>(c);
  }

  void builtin(const PToken& name) {
    const std::string_view w = name.tok.text;
    const auto* b = std::find_if(std::begin(kFnBuiltins), std::end(kFnBuiltins), [&](const FnBuiltin& r) { return r.name == w; });
    if (b == std::end(kFnBuiltins))
      p_.fail(name.tok, "'" + std::string(w) + "' cannot be used in a function (functions take floats only)");
    if (w == "select") return select(name);
    if (w == "sum" || w == "prod") return sum(name, b->op);
    const size_t start = f_.code.size();
    const int n = arguments(name);
    auto count = [&](bool ok, const char* what) {
      if (!ok) p_.fail(name.tok, "'" + std::string(w) + "' takes " + what + " argument(s), " + std::to_string(n) + " given");
    };
    if (w == "radians" || w == "degrees") {
      count(n == 1, "1");
      emit(FnOp::constant, 0, w == "radians" ? kPi / 180.0 : 180.0 / kPi);
      emit(FnOp::mul);
    } else if (w == "min" || w == "max") {
      count(n >= 2, "at least 2");
      // The arguments are on the stack; fold them pairwise from the right: same result.
      for (int i = 1; i < n; i++) emit(b->op);
    } else {
      count(n == b->args, b->args == 1 ? "1" : "2");
      emit(b->op);
    }
    fold(start);
  }

  // select(c, a, b [, d]): a when c < 0, else b; with d: b when c = 0 and d when c > 0. Only the
  // chosen branch is evaluated.
  void select(const PToken& name) {
    p_.expect_symbol("(", "after 'select'");
    const int base = depth_;
    expression();  // the condition
    p_.expect_symbol(",", "after the condition of 'select'");
    // With four arguments the condition is kept in a local for the second test; the form is known
    // only after the third argument, so it is always stored.
    const int cond = new_var(name.tok);
    emit(FnOp::store, static_cast<uint32_t>(cond));
    emit(FnOp::load, static_cast<uint32_t>(cond));
    const uint32_t to_second = emit(FnOp::jump_unless_neg);
    expression();
    const uint32_t end_first = emit(FnOp::jump);
    depth_ = base;
    patch(to_second);
    label();
    p_.expect_symbol(",", "between the arguments of 'select'");
    // The second branch: with a fourth argument, test c = 0 first.
    const size_t second_at = f_.code.size();
    emit(FnOp::load, static_cast<uint32_t>(cond));
    const uint32_t to_third = emit(FnOp::jump_unless_zero);
    expression();
    if (p_.accept_symbol(")")) {
      // Three arguments: no zero test.
      f_.code.erase(f_.code.begin() + static_cast<std::ptrdiff_t>(second_at), f_.code.begin() + static_cast<std::ptrdiff_t>(second_at) + 2);
      for (size_t i = second_at; i < f_.code.size(); i++) shift_jump(f_.code[i], second_at, -2);
      patch(end_first);
      label();
      return;
    }
    p_.expect_symbol(",", "between the arguments of 'select'");
    const uint32_t end_second = emit(FnOp::jump);
    depth_ = base;
    patch(to_third);
    label();
    expression();
    p_.expect_symbol(")", "to close 'select' (it takes 3 or 4 arguments)");
    patch(end_first);
    patch(end_second);
    label();
  }
  // A jump inside code that moved by `delta` after index `from` keeps its target.
  static void shift_jump(FnInstr& in, size_t from, int delta) {
    const bool jumps = in.op == FnOp::jump || in.op == FnOp::jump_unless_neg || in.op == FnOp::jump_unless_zero ||
                       in.op == FnOp::jump_if_greater;
    if (jumps && in.a >= from) in.a = static_cast<uint32_t>(static_cast<int>(in.a) + delta);
  }

  // sum(i, from, to, expr) and prod(...): expr added (multiplied) for i = from, from + 1, ... to.
  void sum(const PToken& name, FnOp op) {
    p_.expect_symbol("(", {"after '", name.tok.text, "'"});
    PToken var = p_.next();
    if (var.tok.kind != TokenKind::identifier && var.tok.kind != TokenKind::keyword)
      p_.fail(var.tok, "expected the name of the counter of '" + std::string(name.tok.text) + "', found " + p_.describe(var.tok));
    const int i = new_var(var.tok), limit = new_var(var.tok), acc = new_var(var.tok);
    p_.expect_symbol(",", {"after the counter of '", name.tok.text, "'"});
    expression();
    emit(FnOp::store, static_cast<uint32_t>(i));
    p_.expect_symbol(",", {"between the arguments of '", name.tok.text, "'"});
    expression();
    emit(FnOp::store, static_cast<uint32_t>(limit));
    p_.expect_symbol(",", {"between the arguments of '", name.tok.text, "'"});
    emit(FnOp::constant, 0, op == FnOp::add ? 0.0 : 1.0);
    emit(FnOp::store, static_cast<uint32_t>(acc));
    label();
    const uint32_t loop = static_cast<uint32_t>(f_.code.size());
    emit(FnOp::load, static_cast<uint32_t>(i));
    emit(FnOp::load, static_cast<uint32_t>(limit));
    const uint32_t exit = emit(FnOp::jump_if_greater);
    locals_.emplace_back(std::string(var.tok.text), i);
    expression();
    locals_.pop_back();
    p_.expect_symbol(")", {"to close '", name.tok.text, "' (it takes 4 arguments)"});
    emit(FnOp::load, static_cast<uint32_t>(acc));
    emit(op);
    emit(FnOp::store, static_cast<uint32_t>(acc));
    emit(FnOp::load, static_cast<uint32_t>(i));
    emit(FnOp::constant, 0, 1.0);
    emit(FnOp::add);
    emit(FnOp::store, static_cast<uint32_t>(i));
    emit(FnOp::jump, loop);
    patch(exit);
    label();
    emit(FnOp::load, static_cast<uint32_t>(acc));
  }
};

}  // namespace

std::string compile_function_expression(Parser& p, CompiledFunction& f) {
  FnCompiler c(p, f);
  c.expression();
  return c.uncomputed;
}

}  // namespace solidray

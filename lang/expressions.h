// The expression grammar (internal to lang/): one function per rule, sharing the Parser's token layer.
#pragma once

#include "lang/parser_impl.h"

#include <optional>

namespace solidray {

// Caps the nesting of expressions and blocks so a hostile file cannot overflow the stack.
struct DepthGuard {
  Parser& p;
  DepthGuard(Parser& parser, const Token& at) : p(parser) {
    if (++p.expr_depth() > p.limits().max_expression_depth) {
      p.expr_depth() = 0;
      p.error(at, "expressions or blocks nested deeper than " + std::to_string(p.limits().max_expression_depth) + " levels");
      throw ParseStop{};
    }
  }
  ~DepthGuard() { p.expr_depth() = std::max(0, p.expr_depth() - 1); }
  DepthGuard(const DepthGuard&) = delete;
  DepthGuard& operator=(const DepthGuard&) = delete;
};

// Recursive-descent rules for expressions; a thin view over the Parser.
class ExprParser {
 public:
  explicit ExprParser(Parser& parser) : p(parser) {}
  // expression = ternary
  Value expression();
  // binary operators at or above `min_prec`
  Value binary(int min_prec);
  Value unary();
  Value postfix();
  Value primary();
  Value element(const Value& array);
  Value vector_literal(const PToken& open);
  Value color_term(const PToken& keyword);
  // Built-in constants (pi, x, clock, ...) or nothing.
  std::optional<Value> constant(const PToken& t);
  // Built-in functions called with '(' (abs, vrotate, str, ...) or nothing.
  std::optional<Value> function(const PToken& t);
  Value arith(const Value& a, const Value& b, std::string_view op, const Token& at);

 private:
  Parser& p;
};

}  // namespace solidray

// The expression grammar (internal to lang/): one function per rule, sharing the Parser's token layer.
#pragma once

#include "lang/parser_impl.h"

#include <memory>
#include <optional>

namespace solidray {

struct CompiledFunction;

// Compiles a function body's expression (up to the '}' after it) into f's code (function_compiler.cpp);
// returns the kind of a function it calls that solidray cannot compute ("internal", "spline"), or "".
std::string compile_function_expression(Parser& p, CompiledFunction& f);

// Recursive-descent rules for expressions; a thin view over the Parser. A value made with an
// unsupported feature (an Unsupported) passes through every rule, so the whole expression is still
// read; Parser::parse_expression and the other entry points then report it.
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
  // Parser::parse_color's rule; `unknown` receives a part made with an unsupported feature.
  VecValue color(std::unique_ptr<Value>& unknown);
  // Built-in constants (pi, x, clock, ...) or nothing.
  std::optional<Value> constant(const PToken& t);
  // Built-in functions called with '(' (abs, vrotate, str, ...) or nothing.
  std::optional<Value> function(const PToken& t);
  Value arith(const Value& a, const Value& b, std::string_view op, const Token& at);

 private:
  Parser& p;
};

}  // namespace solidray

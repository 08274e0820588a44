// Expressions: one precedence table for the binary operators, unary operators, dot components,
// vector and colour literals, identifiers and array elements. Values are typed dynamically
// (float, vector, colour, string, ...) and floats promote to vectors where POV-Ray promotes them.
#include "lang/expressions.h"
#include "lang/splines.h"

#include <algorithm>

#include <cmath>

namespace solidray {

const char* type_name(const Value& v) {
  switch (v.data.index()) {
    case 0: return "nothing";
    case 1: return "float";
    case 2: return std::get<VecValue>(v.data).color ? "colour" : "vector";
    case 3: return "string";
    case 4: return "array";
    case 5: return "object";
    case 6: return "pigment";
    case 7: return "finish";
    case 8: return "texture";
    case 9: return "interior";
    case 10: return "material";
    case 11: return "normal";
    case 12: return "transform";
    case 13: return "camera";
    case 14: return "macro";
    case 15: return "unsupported feature";
    case 16: return "function";
    case 17: return "colour map";
    case 18: return "sky_sphere";
    case 19: return "file";
    case 20: return "media";
    case 21: return "spline";
  }
  return "value";
}

namespace {

// The precedence of a binary operator token (higher binds tighter), 0 when it is none:
// | 1, & 2, comparisons 3, + - 4, * / 5.
int precedence_of(const PToken& t, bool in_angle) {
  if (t.tok.kind != TokenKind::symbol) return 0;
  const bool two = t.tok.text.size() == 2;
  switch (t.tok.text[0]) {
    case '|': return 1;
    case '&': return 2;
    case '=': case '<': return 3;
    case '!': return two ? 3 : 0;  // "!=", not "!"
    case '>': return in_angle && !two ? 0 : 3;  // inside < >, a bare '>' closes the vector
    case '+': case '-': return 4;
    case '*': case '/': return 5;
    default: return 0;
  }
}

}  // namespace

VecValue Parser::to_vec(const Value& v, int n, const Token& at) {
  if (auto* f = std::get_if<double>(&v.data)) {
    VecValue out;
    out.size = n;
    for (int i = 0; i < n; i++) out.c[i] = *f;
    return out;
  }
  if (auto* vec = std::get_if<VecValue>(&v.data)) {
    VecValue out = *vec;
    for (int i = out.size; i < 5; i++) out.c[i] = 0.0;
    out.size = std::max(n, out.size);
    return out;
  }
  if (auto* u = std::get_if<Unsupported>(&v.data)) fail_unsupported(at, *u);
  fail(at, std::string("expected a vector, found a ") + type_name(v));
}

double Parser::to_float(const Value& v, const Token& at) {
  if (auto* f = std::get_if<double>(&v.data)) return *f;
  if (auto* u = std::get_if<Unsupported>(&v.data)) fail_unsupported(at, *u);
  fail(at, std::string("expected a float, found a ") + type_name(v));
}

namespace {

// x / y as POV-Ray 3.7 divides: by exactly zero the value is +infinity, whatever x is, and
// `by_zero` is set so the caller warns (POV-Ray's "Divide by zero.").
double divide(double x, double y, bool& by_zero) {
  if (y != 0.0) return x / y;
  by_zero = true;
  return HUGE_VAL;
}

}  // namespace

// Combines two values with an arithmetic operator, promoting floats to vectors.
Value ExprParser::arith(const Value& a, const Value& b, std::string_view op, const Token& at) {
  if (is_unsupported(a)) return a;
  if (is_unsupported(b)) return b;
  auto fa = std::get_if<double>(&a.data);
  auto fb = std::get_if<double>(&b.data);
  const char o = op[0];  // one of + - * /
  bool divided_by_zero = false;
  auto apply = [o, &divided_by_zero](double x, double y) {
    if (o == '+') return x + y;
    if (o == '-') return x - y;
    if (o == '*') return x * y;
    return divide(x, y, divided_by_zero);
  };
  if (fa && fb) {
    const double r = apply(*fa, *fb);
    if (divided_by_zero) p.warn_once(at, "division by zero (the value is taken as infinity, as POV-Ray does)");
    return Value{r, at.loc};
  }
  auto is_vec = [](const Value& v) { return std::holds_alternative<VecValue>(v.data) || std::holds_alternative<double>(v.data); };
  if (!is_vec(a) || !is_vec(b)) {
    const Value& bad = is_vec(a) ? b : a;
    p.fail(at, "operator '" + std::string(op) + "' cannot be applied to a " + type_name(bad));
  }
  // A colour combined with anything is a colour of 5 components; vectors take the larger size.
  bool color = (std::holds_alternative<VecValue>(a.data) && std::get<VecValue>(a.data).color) ||
               (std::holds_alternative<VecValue>(b.data) && std::get<VecValue>(b.data).color);
  int n = 0;
  if (!fa) n = std::max(n, std::get<VecValue>(a.data).size);
  if (!fb) n = std::max(n, std::get<VecValue>(b.data).size);
  if (color) n = 5;
  VecValue va = p.to_vec(a, n, at), vb = p.to_vec(b, n, at);
  VecValue out;
  out.size = n;
  out.color = color;
  for (int i = 0; i < n; i++) out.c[i] = apply(va.c[i], vb.c[i]);
  if (divided_by_zero) p.warn_once(at, "division by zero (the value is taken as infinity, as POV-Ray does)");
  return Value{out, at.loc};
}

// expression = ternary ;  ternary = binary [ "?" expression ":" expression ] ;
Value ExprParser::expression() {
  Parser::DepthGuard guard(p, p.peek().tok);
  Value cond = binary(1);
  if (p.at_symbol("?")) {
    PToken q = p.next();
    const bool unknown = is_unsupported(cond);
    double c = unknown ? 0.0 : p.to_float(cond, q.tok);
    Value a = expression();
    p.expect_symbol(":", "in the '?:' expression");
    Value b = expression();
    if (unknown) return cond;
    return std::fabs(c) > 1e-10 ? a : b;
  }
  return cond;
}

// binary = unary { binop unary } ;  (precedence climbing over kBinaryOps)
Value ExprParser::binary(int min_prec) {
  Value left = unary();
  for (;;) {
    const PToken& next = p.peek();
    int prec = precedence_of(next, p.in_angle());
    // Comparisons take floats (or two strings), so a '<' after a vector starts the next vector:
    // box { <0,0,0> <1,1,1> }.
    const bool text = std::holds_alternative<std::string>(left.data);
    if (prec == 3 && !std::holds_alternative<double>(left.data) && !text && !is_unsupported(left)) return left;
    if (prec == 0 || prec < min_prec) return left;
    const Token op = next.tok;  // a copy: the reference dies with the next token call
    p.drop_peeked();
    Value right = binary(prec + 1);
    std::string_view o = op.text;
    const char c = o[0];
    const bool two = o.size() == 2;  // "!=", "<=", ">="
    if (c == '+' || c == '-' || c == '*' || c == '/') {
      if (std::holds_alternative<double>(left.data) && std::holds_alternative<double>(right.data)) {
        double a = std::get<double>(left.data), b = std::get<double>(right.data);
        if (c == '/' && b == 0.0) {
          left = arith(left, right, o, op);  // the warning, and POV-Ray's value
          continue;
        }
        left.data = c == '+' ? a + b : c == '-' ? a - b : c == '*' ? a * b : a / b;
        left.loc = op.loc;
      } else {
        left = arith(left, right, o, op);
      }
      continue;
    }
    // Two strings compare by their characters, as in POV-Ray 3.7 ("a" < "b", S != "").
    if (prec == 3 && text && std::holds_alternative<std::string>(right.data)) {
      const int order = std::get<std::string>(left.data).compare(std::get<std::string>(right.data));
      const bool r = c == '=' ? order == 0 : c == '!' ? order != 0 : c == '<' ? (two ? order <= 0 : order < 0)
                                                                                : (two ? order >= 0 : order > 0);
      left = Value{r ? 1.0 : 0.0, op.loc};
      continue;
    }
    // Comparisons and logic work on floats (POV-Ray compares with a small epsilon for '=').
    if (!std::holds_alternative<double>(left.data) || !std::holds_alternative<double>(right.data)) {
      if (is_unsupported(left)) continue;
      if (is_unsupported(right)) {
        left = std::move(right);
        continue;
      }
    }
    double a = p.to_float(left, op), b = p.to_float(right, op);
    double r = 0;
    if (c == '|') r = (std::fabs(a) > 1e-10 || std::fabs(b) > 1e-10);
    else if (c == '&') r = (std::fabs(a) > 1e-10 && std::fabs(b) > 1e-10);
    else if (c == '=') r = std::fabs(a - b) < 1e-10;
    else if (c == '!') r = std::fabs(a - b) >= 1e-10;
    else if (c == '<') r = two ? a <= b : a < b;
    else if (c == '>') r = two ? a >= b : a > b;
    left = Value{r, op.loc};
  }
}

// unary = ( "-" | "+" | "!" ) unary | postfix ;
Value ExprParser::unary() {
  const PToken& next = p.peek();
  if (next.tok.kind == TokenKind::symbol &&
      (same_text(next.tok.text, "-") || same_text(next.tok.text, "+") || same_text(next.tok.text, "!"))) {
    const Token t = next.tok;  // a copy: the reference dies with the next token call
    p.drop_peeked();
    Value v = unary();
    if (same_text(t.text, "+") || is_unsupported(v)) return v;
    if (same_text(t.text, "!")) return Value{std::fabs(p.to_float(v, t)) < 1e-10 ? 1.0 : 0.0, t.loc};
    return arith(Value{-1.0, t.loc}, v, "*", t);
  }
  return postfix();
}

// postfix = primary { "." component | "[" expression "]" } ;
Value ExprParser::postfix() {
  Value v = primary();
  for (;;) {
    if (p.at_symbol(".")) {
      PToken dot = p.next();
      PToken c = p.next();
      if (is_unsupported(v)) continue;  // a component of it is made with the feature too
      std::string_view n = c.tok.text;
      int idx = -1;
      if (same_text(n, "x") || same_text(n, "u") || same_text(n, "red")) idx = 0;
      else if (same_text(n, "y") || same_text(n, "v") || same_text(n, "green")) idx = 1;
      else if (same_text(n, "z") || same_text(n, "blue")) idx = 2;
      else if (same_text(n, "t") || same_text(n, "filter")) idx = 3;
      else if (same_text(n, "transmit")) idx = 4;
      auto* vec = std::get_if<VecValue>(&v.data);
      if (same_text(n, "gray") || same_text(n, "grey")) {
        if (!vec) p.fail(c.tok, std::string("'.gray' needs a colour, found a ") + type_name(v));
        v = Value{0.297 * vec->c[0] + 0.589 * vec->c[1] + 0.114 * vec->c[2], c.tok.loc};
        continue;
      }
      if (same_text(n, "hf")) {
        if (!vec) p.fail(c.tok, std::string("'.hf' needs a colour, found a ") + type_name(v));
        v = Value{vec->c[0] + vec->c[1] / 256.0, c.tok.loc};
        continue;
      }
      if (idx < 0) p.fail(c.tok, "unknown component " + p.describe(c.tok) + " after '.'; expected x, y, z, t, u, v, red, green, blue, filter, transmit or gray");
      if (!vec) p.fail(dot.tok, std::string("'.") + std::string(n) + "' needs a vector or colour, found a " + type_name(v));
      if (idx >= vec->size) p.fail(c.tok, "'." + std::string(n) + "' is past the " + std::to_string(vec->size) + " components of this vector");
      v = Value{vec->c[idx], c.tok.loc};
      continue;
    }
    if (std::holds_alternative<std::shared_ptr<ArrayValue>>(v.data) && p.at_symbol("[")) {
      v = element(v);
      continue;
    }
    return v;
  }
}

// element = array { "[" expression "]" } ;  (all dimensions at once)
Value ExprParser::element(const Value& arr_value) {
  const ArrayValue& a = *std::get<std::shared_ptr<ArrayValue>>(arr_value.data);
  size_t flat = 0;
  PToken first = p.peek();
  std::unique_ptr<Value> unknown;  // an index made with an unsupported feature
  for (size_t d = 0; d < a.dims.size(); d++) {
    PToken open = p.next();
    if (!is_text(open, "[")) p.fail(open.tok, "expected '[' for dimension " + std::to_string(d + 1) + " of the array, found " + p.describe(open.tok));
    PToken at = p.peek();
    Value index = [&] {
      Parser::AngleContext angle(p, false);
      return expression();
    }();
    p.expect_symbol("]", "after the array index");
    if (is_unsupported(index)) {
      unknown = std::make_unique<Value>(std::move(index));  // the other indices are still read
      continue;
    }
    const double f = p.to_float(index, at.tok);
    int i = static_cast<int>(std::floor(f + 1e-9));
    if (i < 0 || i >= a.dims[d])
      p.fail(at.tok, "array index " + std::to_string(i) + " is out of range 0.." + std::to_string(a.dims[d] - 1));
    flat = flat * a.dims[d] + i;
  }
  if (unknown) return std::move(*unknown);
  if (!a.elems[flat]) p.fail(first.tok, "this array element was never assigned");
  return *a.elems[flat];
}

// vector = "<" expression { "," expression } ">" ;  (2 to 5 components)
Value ExprParser::vector_literal(const PToken& open) {
  VecValue v;
  v.size = 0;
  std::unique_ptr<Value> unknown;  // a component made with an unsupported feature: the vector is too
  Parser::AngleContext angle(p, true);
  for (;;) {
    const Token at = p.peek().tok;
    Value c = expression();
    if (v.size >= 5) p.fail(at, "a vector has at most 5 components");
    if (const double* f = std::get_if<double>(&c.data)) {
      v.c[v.size++] = *f;
    } else if (is_unsupported(c)) {
      unknown = std::make_unique<Value>(std::move(c));
      v.c[v.size++] = 0.0;
    } else {
      p.to_float(c, at);  // fails, naming what it found
    }
    PToken sep = p.next();
    if (is_text(sep, ">")) break;
    if (is_text(sep, ",") && p.at_symbol(">")) {  // POV-Ray accepts a trailing comma: <1,2,3,>
      p.next();
      break;
    }
    if (!is_text(sep, ",")) {
      // POV-Ray's commas are optional where the next component can start: <1 2 3> is a vector.
      bool starts = sep.tok.kind == TokenKind::number || sep.tok.kind == TokenKind::identifier ||
                    is_text(sep, "(") || is_text(sep, "-") || is_text(sep, "+") ||
                    (sep.tok.kind == TokenKind::keyword && p.peek_is_value_keyword(sep));
      if (!starts)
        p.fail(sep.tok, "expected ',' or '>' in the vector opened at " + std::to_string(open.tok.loc.line) + ":" +
                            std::to_string(open.tok.loc.col) + ", found " + p.describe(sep.tok));
      p.unget(sep);
    }
  }
  if (v.size < 2) p.fail(open.tok, "a vector needs at least 2 components");
  if (unknown) return std::move(*unknown);
  return Value{v, open.tok.loc};
}

// colour_term = ( "rgb" | "rgbf" | "rgbt" | "rgbft" | "srgb"... ) unary-level expression ;
Value ExprParser::color_term(const PToken& kw) {
  std::string_view k = kw.tok.text;
  bool srgb = k.substr(0, 4) == "srgb";
  std::string_view base = srgb ? k.substr(1) : k;
  int n = same_text(base, "rgb") ? 3 : same_text(base, "rgbft") ? 5 : 4;
  PToken at = p.peek();
  Value v = binary(4);
  if (is_unsupported(v)) return v;
  VecValue in = p.to_vec(v, n, at.tok);
  VecValue out;
  out.size = 5;
  out.color = true;
  for (int i = 0; i < 3; i++) out.c[i] = in.c[i];
  if (same_text(base, "rgbf")) out.c[3] = in.c[3];
  if (same_text(base, "rgbt")) out.c[4] = in.c[3];
  if (same_text(base, "rgbft")) {
    out.c[3] = in.c[3];
    out.c[4] = in.c[4];
  }
  if (srgb) {
    // sRGB-encoded input decoded to linear working space.
    for (int i = 0; i < 3; i++) {
      double c = out.c[i];
      out.c[i] = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
    }
  }
  return Value{out, kw.tok.loc};
}

// colour = [ "color" | "colour" ] ( colour_items | expression colour_items ) ;
// colour_items = { ( "red" | "green" | "blue" | "filter" | "transmit" ) float | colour_term } ;
VecValue ExprParser::color(std::unique_ptr<Value>& unknown) {
  p.accept_keyword("color") || p.accept_keyword("colour");
  VecValue c;
  c.size = 5;
  c.color = true;
  const Token t = p.peek().tok;
  auto is_item = [](const Token& k) {
    return k.kind == TokenKind::keyword && (same_text(k.text, "red") || same_text(k.text, "green") ||
                                            same_text(k.text, "blue") || same_text(k.text, "filter") ||
                                            same_text(k.text, "transmit"));
  };
  if (!is_item(t)) {
    Value v = expression();
    if (is_unsupported(v)) {
      unknown = std::make_unique<Value>(std::move(v));
    } else {
      c = p.to_vec(v, 5, t);
      // A plain float used as a colour: rgb only, POV-Ray's usual reading.
      if (std::holds_alternative<double>(v.data)) c.c[3] = c.c[4] = 0.0;
    }
    c.size = 5;
    c.color = true;
  }
  for (;;) {
    const Token k = p.peek().tok;
    if (!is_item(k)) break;
    p.drop_peeked();
    const Token at = p.peek().tok;
    Value f = expression();
    if (is_unsupported(f)) {
      unknown = std::make_unique<Value>(std::move(f));
      continue;
    }
    const std::string_view w = k.text;
    const int idx = same_text(w, "red") ? 0 : same_text(w, "green") ? 1 : same_text(w, "blue") ? 2 : same_text(w, "filter") ? 3 : 4;
    c.c[idx] = p.to_float(f, at);
  }
  return c;
}

VecValue Parser::parse_color() {
  ExprParser e(*this);
  std::unique_ptr<Value> unknown;
  const VecValue c = e.color(unknown);
  if (unknown) fail_unsupported(std::get<Unsupported>(unknown->data));
  return c;
}

// primary = number | string | "(" expression ")" | vector | constant | colour_term | function
//         | identifier ;
Value ExprParser::primary() {
  PToken t = p.next();
  const Token& tok = t.tok;
  switch (tok.kind) {
    case TokenKind::number:
      if (std::isinf(tok.number)) p.warn_once(tok, "number " + p.describe(tok).substr(7) + " is too large for a double: it reads as infinity");
      return Value{tok.number, tok.loc};
    case TokenKind::string: {
      bool bad = false;
      std::string s = decode_string(tok.text, &bad);
      return Value{s, tok.loc};
    }
    case TokenKind::symbol:
      if (same_text(tok.text, "(")) {
        Value v = [&] {
          Parser::AngleContext angle(p, false);
          return expression();
        }();
        if (!p.accept_symbol(")"))
          p.expect_symbol(")", "to close '(' at " + std::to_string(tok.loc.line) + ":" + std::to_string(tok.loc.col));
        return v;
      }
      if (same_text(tok.text, "<")) return vector_literal(t);
      break;
    case TokenKind::keyword: {
      // Inside a user function, x y z (and u v t) name its parameters.
      if (p.function_depth() > 0 && tok.role == KeywordRole::constant && tok.text.size() == 1) {
        if (Slot param = p.lookup(tok.text)) return *param;
      }
      if (tok.role == KeywordRole::constant) {
        if (auto c = constant(t)) return std::move(*c);
      } else if (tok.role == KeywordRole::color) {
        if (same_text(tok.text, "color") || same_text(tok.text, "colour")) {
          p.unget(t);
          std::unique_ptr<Value> unknown;
          const VecValue c = color(unknown);
          if (unknown) return std::move(*unknown);
          return Value{c, tok.loc};
        }
        return color_term(t);
      } else if (tok.role == KeywordRole::function) {
        if (auto f = function(t)) return std::move(*f);
      }
      break;
    }
    case TokenKind::identifier: {
      if (!t.sym) {
        const std::string guess = p.want_suggestion() ? closest_match(tok.text, p.visible_names()) : "";
        p.fail(tok, "undeclared identifier '" + std::string(tok.text) + "'" +
                        (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
      }
      const Value& v = *t.sym;
      // A value made with an unsupported feature is reported where it is used, then passed on
      // (a call of it, such as a spline's, is read and gives the same value).
      if (auto* u = std::get_if<Unsupported>(&v.data)) {
        p.unsupported(tok, *u);
        if (p.at_symbol("(")) p.skip_parens(t);
      }
      if (std::holds_alternative<std::monostate>(v.data)) p.fail(tok, "'" + std::string(tok.text) + "' has no value");
      if (auto* fn = std::get_if<std::shared_ptr<const FunctionDef>>(&v.data)) {
        if (p.at_symbol("(")) return p.call_function(t, **fn);
      }
      if (auto* sp = std::get_if<std::shared_ptr<const Spline>>(&v.data)) {
        if (p.at_symbol("(")) return call_spline(p, t, **sp);
      }
      return v;
    }
    default:
      break;
  }
  if (tok.kind == TokenKind::end_of_file) p.fail(tok, "expected an expression, found end of file");
  p.fail(tok, "expected an expression, found " + p.describe(tok));
}

Value Parser::parse_expression() {
  ExprParser e(*this);
  Value v = e.expression();
  if (auto* u = std::get_if<Unsupported>(&v.data)) fail_unsupported(*u);
  return v;
}

double Parser::parse_float() {
  const Token at = peek().tok;
  Value v = parse_expression();
  if (auto* f = std::get_if<double>(&v.data)) return *f;
  fail(at, std::string("expected a float, found a ") + type_name(v));
}

double Parser::parse_float_in(std::string_view context) {
  PToken at = peek();
  Value v = parse_expression();
  if (auto* f = std::get_if<double>(&v.data)) return *f;
  fail(at.tok, std::string("expected a float ") + std::string(context) + ", found a " + type_name(v));
}

VecValue Parser::parse_vector_n(int n) {
  PToken at = peek();
  Value v = parse_expression();
  if (std::holds_alternative<VecValue>(v.data) && std::get<VecValue>(v.data).color && n <= 3)
    fail(at.tok, "expected a vector, found a colour");
  return to_vec(v, n, at.tok);
}

Vec3 Parser::parse_vector() {
  VecValue v = parse_vector_n(3);
  return {v.c[0], v.c[1], v.c[2]};
}

std::string Parser::parse_string() {
  PToken at = peek();
  Value v = parse_expression();
  if (auto* s = std::get_if<std::string>(&v.data)) return *s;
  fail(at.tok, std::string("expected a string, found a ") + type_name(v));
}

bool Parser::parse_bool_optional() {
  // "hollow", "hollow on", "hollow false", "hollow 0": a value follows only if it starts an expression.
  PToken t = peek();
  bool starts = t.tok.kind == TokenKind::number || is_text(t, "(") || is_text(t, "!") ||
                (t.tok.kind == TokenKind::keyword &&
                 (is_text(t, "on") || is_text(t, "off") || is_text(t, "true") || is_text(t, "false") ||
                  is_text(t, "yes") || is_text(t, "no"))) ||
                (t.tok.kind == TokenKind::identifier && t.sym && std::holds_alternative<double>(t.sym->data));
  if (!starts) return true;
  return std::fabs(parse_float()) > 1e-10;
}

}  // namespace solidray

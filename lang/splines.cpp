// The spline block and spline calls of the scene language, on func/spline.h's evaluation.
#include "lang/splines.h"

#include "func/spline.h"

namespace solidray {

namespace {

// The spline kind a keyword names; false for other tokens.
bool spline_kind(const PToken& t, SplineKind& kind) {
  if (t.tok.kind != TokenKind::keyword) return false;
  const std::string_view w = t.tok.text;
  if (w == "linear_spline") kind = SplineKind::linear;
  else if (w == "quadratic_spline") kind = SplineKind::quadratic;
  else if (w == "cubic_spline") kind = SplineKind::cubic;
  else if (w == "natural_spline") kind = SplineKind::natural;
  else return false;
  return true;
}

// One point's vector: a float stands for two equal components (POV-Ray's Parse_Express with two
// terms); a vector or colour keeps its size.
std::array<double, 5> point_vector(Parser& p, const PToken& at, int& terms) {
  const Value v = p.parse_expression();
  std::array<double, 5> out{0, 0, 0, 0, 0};
  if (const double* d = std::get_if<double>(&v.data)) {
    out[0] = out[1] = *d;
    terms = 2;
    return out;
  }
  const VecValue* vec = std::get_if<VecValue>(&v.data);
  if (!vec) p.fail(at.tok, std::string("expected a vector for the spline point, found a ") + type_name(v));
  for (int i = 0; i < vec->size && i < 5; i++) out[i] = vec->c[i];
  terms = vec->size;
  return out;
}

}  // namespace

Value parse_spline_block(Parser& p, const PToken& keyword) {
  p.expect_open(keyword);
  auto s = std::make_shared<Spline>();
  const PToken& first = p.peek();
  if (first.tok.kind == TokenKind::identifier && first.sym) {
    if (const auto* old = std::get_if<std::shared_ptr<const Spline>>(&first.sym->data)) {
      *s = **old;
      p.next();
    }
  }
  SplineKind kind = s->kind;
  while (spline_kind(p.peek(), kind)) p.next();
  s->kind = kind;
  for (;;) {
    const PToken at = p.peek();
    if (is_text(at, "}")) break;
    if (at.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, at);
    const double t = p.parse_float();
    p.accept_symbol(",");
    const PToken vat = p.peek();
    int terms = 2;
    const std::array<double, 5> v = point_vector(p, vat, terms);
    if (terms > 5) p.fail(vat.tok, "too many components in the spline point's vector");
    s->terms = std::max(s->terms, terms);
    p.accept_symbol(",");
    insert_point(*s, t, v);
  }
  const PToken close = p.next();
  if (s->points.empty()) p.fail(close.tok, "a spline needs at least one point");
  prepare_spline(*s);
  return Value{std::shared_ptr<const Spline>(s), keyword.tok.loc};
}

Value call_spline(Parser& p, const PToken& name, const Spline& s) {
  p.expect_symbol("(", {"to call the spline '", name.tok.text, "'"});
  const double t = p.parse_float();
  std::array<double, 5> v;
  if (p.accept_symbol(",")) {
    const PToken k = p.next();
    Spline other = s;
    if (!spline_kind(k, other.kind))
      p.fail(k.tok, "expected linear_spline, quadratic_spline, natural_spline or cubic_spline, found " + p.describe(k.tok));
    prepare_spline(other);
    v = spline_value(other, t);
  } else {
    v = spline_value(s, t);
  }
  p.expect_symbol(")", {"to close the call of the spline '", name.tok.text, "'"});
  VecValue out;
  out.size = s.terms;
  for (int i = 0; i < 5; i++) out.c[i] = v[i];
  return Value{out, name.tok.loc};
}

}  // namespace solidray

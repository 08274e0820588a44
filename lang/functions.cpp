// Built-in constants and functions of the expression language (one table, kBuiltins), arrays,
// user functions, and the right-hand side of #declare (any value: expression, object, pigment,
// texture, array, ...).
#include "lang/expressions.h"
#include "lang/media_parser.h"
#include "lang/patterns.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unordered_map>

#include "geometry/scene_geometry.h"
#include "func/function.h"
#include "func/spline.h"
#include "lang/solids.h"
#include "lang/splines.h"

namespace solidray {

namespace {

Value vec3_value(const Vec3& v, const SourceLoc& loc) {
  VecValue out;
  out.size = 3;
  out.c = {v.x, v.y, v.z, 0, 0};
  return Value{out, loc};
}

Value vec_value(std::initializer_list<double> c, const SourceLoc& loc) {
  VecValue out;
  out.size = static_cast<int>(c.size());
  int i = 0;
  for (double d : c) out.c[i++] = d;
  return Value{out, loc};
}

// The first shape of an object's tree that solidray cannot render, or null.
const Unsupported* first_unsupported(const ObjectNode& n) {
  if (n.unsupported) return &*n.unsupported;
  for (const auto* list : {&n.children, &n.clipped_by, &n.bounded_by})
    for (const ObjectPtr& c : *list)
      if (const Unsupported* u = first_unsupported(*c)) return u;
  return nullptr;
}

// World bounds of a parsed object, as min_extent/max_extent report them: geometry's POV-Ray box
// of the object, with unbounded sides at +-1e10 as POV-Ray reports them. An object holding a shape
// solidray cannot bound has no answer: the value is the caller's to report.
Aabb object_bounds(const ObjectNode& n) {
  const auto [set, root] = shapes_of_object(n);
  if (root == kNoShape) return {};
  Aabb b = pov_bounds(set, root);
  if (is_empty(b)) return b;
  for (int i = 0; i < 3; i++) {
    b.lo[i] = std::max(b.lo[i], -1e10);
    b.hi[i] = std::min(b.hi[i], 1e10);
  }
  return b;
}

// POV-Ray's inside(OBJECT, POINT): geometry's inside test of the compiled object (its CSG tree,
// inverse and clipped_by). Like POV-Ray, refuses objects holding a surface patch (a triangle, a
// mesh without inside_vector), which have no inside.
bool object_inside(Parser& p, const Token& at, const ObjectNode& n, const Vec3& point) {
  const auto [set, root] = shapes_of_object(n);
  if (root == kNoShape) return false;
  CsgProgram program;
  const int node = compile_shape(set, root, CompileParent{}, false, program);
  for (const CsgLeaf& leaf : program.leaves)
    if (leaf_rules(leaf.geom).patch)
      p.fail(at, "'inside' needs a solid object; this one holds a surface without an inside (a triangle, or a "
                 "mesh without inside_vector), which POV-Ray refuses too");
  return inside(program, node, point);
}

// POV-Ray's trace(OBJECT, A, B [, N]): the nearest point where the ray from A along B (normalised)
// meets the object's surface at a distance of at least MIN_ISECT_DEPTH, and there the surface's
// normal (outward, reversed on complemented surfaces as POV-Ray reverses inverted ones); no hit
// gives <0,0,0> for both.
std::pair<Vec3, Vec3> object_trace(const ObjectNode& n, const Vec3& origin, const Vec3& direction) {
  const Vec3 none(0.0);
  const double length = glm::length(direction);
  const auto [set, root] = shapes_of_object(n);
  if (root == kNoShape || !(length > 0.0)) return {none, none};
  CsgProgram program;
  const int node = compile_shape(set, root, CompileParent{}, false, program);
  const Ray ray{origin, direction / length};
  CsgScratch scratch;
  const std::optional<CsgEvent> hit =
      nearest_surface(program, node, make_csg_ray(ray), kMinIsectDepth, kInfinity, 0, scratch);
  if (!hit || hit->leaf_node == kNoNode) return {none, none};
  Vec3 normal, shading;
  event_normals(program, *hit, normal, shading);
  return {ray_at(ray, hit->t), shading};
}

// printf-style formatting of str(): negative width pads with zeros, negative precision means 6.
std::string format_float(double v, int width, int precision) {
  char buf[512];
  bool zero = width < 0;
  int w = std::min(std::abs(width), 200);
  int prec = precision < 0 ? 6 : std::min(precision, 100);
  std::snprintf(buf, sizeof buf, zero ? "%0*.*f" : "%*.*f", w, prec, v);
  return buf;
}

// ---------------------------------------------------------------- the built-in functions

// The built-in functions; kBuiltins below has one row for each, in this order.
enum class Builtin : uint8_t {
  abs, acos, acosh, asin, asinh, atan, atanh, atan2, ceil, cos, cosh, degrees, radians, exp, floor,
  int_, ln, log, max, min, mod, div, pow, sin, sinh, sqrt, tan, tanh, select, vdot, vcross, vlength,
  vnormalize, vrotate, vaxis_rotate, seed, rand, str, concat, chr, strlen, substr, strupr, strlwr, val, asc,
  defined, dimensions, dimension_size, file_exists, strcmp, vstr, bitwise_and, bitwise_or, bitwise_xor, sqr,
  min_extent, max_extent, inside, trace, vturbulence, datetime, prod, sum,
  kCount
};

constexpr int kUnbounded = 1 << 30;

// The arguments a built-in takes, one letter each: f float, v vector (a float is promoted),
// s string, o object, r array, a anything, n a name read without evaluating it. Those after '|'
// may be left out, and a '+' after the last letter lets it repeat ("f+": one or more floats).
struct Signature {
  int min = 0;
  int max = 0;
  int count = 0;
  std::array<char, 6> kinds{};
  // The kind of argument i (later arguments take the last one).
  char kind(size_t i) const { return count == 0 ? 'a' : kinds[std::min<size_t>(i, count - 1)]; }
};

constexpr Signature signature(std::string_view spec) {
  Signature s;
  bool optional = false;
  for (char c : spec) {
    if (c == '|') {
      optional = true;
    } else if (c == '+') {
      s.max = kUnbounded;
    } else {
      s.kinds[s.count++] = c;
      s.min += optional ? 0 : 1;
      s.max++;
    }
  }
  return s;
}

// True when a value is of the kind a signature letter asks for.
bool fits(const Value& v, char kind) {
  switch (kind) {
    case 'f': return std::holds_alternative<double>(v.data);
    case 'v': return std::holds_alternative<double>(v.data) || std::holds_alternative<VecValue>(v.data);
    case 's': return std::holds_alternative<std::string>(v.data);
    case 'o': return std::holds_alternative<ObjectPtr>(v.data);
    case 'r': return std::holds_alternative<std::shared_ptr<ArrayValue>>(v.data);
    default: return true;  // 'a', 'n'
  }
}

// One call being evaluated: its arguments, already checked against the signature.
struct BuiltinCall {
  Parser& p;
  Builtin fn;
  const Token& at;  // the function's name
  const Parser::CallArgs& args;

  double f(size_t i) const { return *std::get_if<double>(&args[i].data); }
  Vec3 v(size_t i) const {
    const VecValue w = p.to_vec(args[i], 3, args.at(i));
    return {w.c[0], w.c[1], w.c[2]};
  }
  const std::string& s(size_t i) const { return *std::get_if<std::string>(&args[i].data); }
  const ObjectNode& object(size_t i) const { return **std::get_if<ObjectPtr>(&args[i].data); }
  const ArrayValue& array(size_t i) const { return **std::get_if<std::shared_ptr<ArrayValue>>(&args[i].data); }
  void domain(bool ok) const {
    if (!ok) p.fail(at, "argument of '" + std::string(at.text) + "' is outside its domain");
  }
  Value number(double d) const { return Value{d, at.loc}; }
  Value vector(const Vec3& v) const { return vec3_value(v, at.loc); }
  Value text(std::string s) const {
    if (s.size() > p.limits().max_string_length)
      p.stop_at_limit(at, "string longer than the limit of " + std::to_string(p.limits().max_string_length) + " characters");
    return Value{std::move(s), at.loc};
  }
  // The value of a call on an object solidray cannot bound or test: the feature is reported
  // ("'min_extent' of 'text'") and the value is the feature's.
  Value unsupported_object(const Unsupported& u) const {
    const Unsupported of{u.feature, u.loc, "'" + std::string(at.text) + "' of" + (u.kind.empty() ? "" : " " + u.kind)};
    p.unsupported(args.at(0), of);
    return Value{of, at.loc};
  }
};

// The handlers longer than a line, and rand's (called directly on the hot path, see function()).

Value eval_rand(const BuiltinCall& c) { return c.number(c.p.next_rand(c.f(0), c.args.at(0))); }

Value eval_extremes(const BuiltinCall& c) {
  double r = c.f(0);
  for (size_t i = 1; i < c.args.size(); i++) r = c.fn == Builtin::max ? std::max(r, c.f(i)) : std::min(r, c.f(i));
  return c.number(r);
}

Value eval_select(const BuiltinCall& c) {
  const double s = c.f(0);
  if (c.args.size() == 3) return s < 0 ? c.args[1] : c.args[2];
  return s < 0 ? c.args[1] : (s == 0 ? c.args[2] : c.args[3]);
}

Value eval_bitwise(const BuiltinCall& c) {
  long long r = static_cast<long long>(c.f(0));
  for (size_t i = 1; i < c.args.size(); i++) {
    const long long b = static_cast<long long>(c.f(i));
    r = c.fn == Builtin::bitwise_and ? (r & b) : c.fn == Builtin::bitwise_or ? (r | b) : (r ^ b);
  }
  return c.number(static_cast<double>(r));
}

Value eval_vnormalize(const BuiltinCall& c) {
  const Vec3 a = c.v(0);
  const double len = glm::length(a);
  if (len == 0.0) {
    c.p.warn(c.at, "vnormalize of a zero vector gives <0,0,0>");
    return c.vector(Vec3(0.0));
  }
  return c.vector(a / len);
}

Value eval_vaxis_rotate(const BuiltinCall& c) {
  Vec3 axis = c.v(1);
  const double len = glm::length(axis);
  c.domain(len > 0.0);
  axis /= len;
  // Rodrigues' rotation in POV-Ray's left-handed sense (same sign as rotate about a basis axis).
  const Vec3 v = c.v(0);
  const double a = c.f(2) * kPi / 180.0;
  return c.vector(v * std::cos(a) + glm::cross(axis, v) * std::sin(a) + axis * glm::dot(axis, v) * (1 - std::cos(a)));
}

Value eval_vstr(const BuiltinCall& c) {
  const int n = std::clamp(static_cast<int>(c.f(0)), 1, 5);
  const VecValue v = c.p.to_vec(c.args[1], n, c.args.at(1));
  std::string out;
  for (int i = 0; i < n; i++) {
    if (i) out += c.s(2);
    out += format_float(v.c[i], static_cast<int>(c.f(3)), static_cast<int>(c.f(4)));
  }
  return c.text(out);
}

Value eval_concat(const BuiltinCall& c) {
  std::string out;
  for (size_t i = 0; i < c.args.size(); i++) {
    out += c.s(i);
    if (out.size() > c.p.limits().max_string_length) break;  // reported by text()
  }
  return c.text(out);
}

Value eval_chr(const BuiltinCall& c) {
  const int code = static_cast<int>(c.f(0));
  c.domain(code >= 0 && code < 0x110000);
  std::string s;
  append_utf8(s, static_cast<unsigned>(code));
  return Value{s, c.at.loc};
}

Value eval_substr(const BuiltinCall& c) {
  const std::string& s = c.s(0);
  const int pos = static_cast<int>(c.f(1)), len = static_cast<int>(c.f(2));
  if (pos < 1 || len < 0 || static_cast<size_t>(pos - 1 + len) > s.size())
    c.p.fail(c.at, "substr(\"" + s + "\", " + std::to_string(pos) + ", " + std::to_string(len) + ") is out of range");
  return Value{s.substr(pos - 1, len), c.at.loc};
}

Value eval_case(const BuiltinCall& c) {
  std::string s = c.s(0);
  for (char& ch : s)
    ch = static_cast<char>(c.fn == Builtin::strupr ? std::toupper(static_cast<unsigned char>(ch))
                                                   : std::tolower(static_cast<unsigned char>(ch)));
  return Value{s, c.at.loc};
}

Value eval_dimensions(const BuiltinCall& c) {
  const ArrayValue& a = c.array(0);
  if (c.fn == Builtin::dimensions) return c.number(static_cast<double>(a.dims.size()));
  const int d = static_cast<int>(c.f(1));
  if (d < 1 || d > static_cast<int>(a.dims.size())) return c.number(0.0);
  return c.number(static_cast<double>(a.dims[d - 1]));
}

Value eval_file_exists(const BuiltinCall& c) {
  std::error_code ec;
  // Only files the scene is allowed to read can be seen.
  for (const std::string& path : {c.s(0), std::string("/usr/share/povray-3.7/include/") + c.s(0)}) {
    if (c.p.path_allowed(path) && std::filesystem::is_regular_file(path, ec)) return c.number(1.0);
  }
  return c.number(0.0);
}

Value eval_inside(const BuiltinCall& c) {
  if (const Unsupported* u = first_unsupported(c.object(0))) return c.unsupported_object(*u);
  return c.number(object_inside(c.p, c.args.at(0), c.object(0), c.v(1)) ? 1.0 : 0.0);
}

Value eval_trace(const BuiltinCall& c) {
  if (const Unsupported* u = first_unsupported(c.object(0))) return c.unsupported_object(*u);
  const auto [point, normal] = object_trace(c.object(0), c.v(1), c.v(2));
  if (c.args.size() == 4) {
    // POV-Ray assigns the normal to a vector variable that exists already.
    const Slot slot = c.p.lookup(c.s(3));
    const VecValue* old = slot ? std::get_if<VecValue>(&slot->data) : nullptr;
    if (!old || old->size != 3)
      c.p.fail(c.args.at(3), "the fourth argument of 'trace' must be a declared vector variable, which "
                             "receives the normal");
    *slot = vec3_value(normal, slot->loc);
  }
  return c.vector(point);
}

Value eval_extent(const BuiltinCall& c) {
  if (const Unsupported* u = first_unsupported(c.object(0))) return c.unsupported_object(*u);
  const Aabb b = object_bounds(c.object(0));
  if (is_empty(b)) return c.vector(Vec3(0.0));
  return c.vector(c.fn == Builtin::min_extent ? b.lo : b.hi);
}

// vturbulence(lambda, omega, octaves, p): the renderer's vector turbulence, octaves clamped to
// 1..10 as POV-Ray does; reported as not supported when the parse has no renderer.
Value eval_vturbulence(const BuiltinCall& c) {
  const PatternFunctions* services = c.p.options().pattern_functions.get();
  if (!services) {
    const Unsupported u{std::string(c.at.text), c.at.loc, ""};
    c.p.unsupported(c.at, u);
    return Value{u, c.at.loc};
  }
  const int octaves = std::clamp(static_cast<int>(c.f(2)), 1, 10);
  return c.vector(services->vturbulence(c.f(0), c.f(1), octaves, c.v(3)));
}

// One row per built-in: its name, its arguments (Signature) and how it is computed; no
// evaluator for the ones solidray recognises but does not compute.
struct BuiltinRule {
  Builtin fn;
  std::string_view name;
  Signature args;
  Value (*eval)(const BuiltinCall&);
};

using C = const BuiltinCall&;
constexpr BuiltinRule kBuiltins[] = {
    {Builtin::abs, "abs", signature("f"), [](C c) { return c.number(std::fabs(c.f(0))); }},
    {Builtin::acos, "acos", signature("f"), [](C c) { c.domain(std::fabs(c.f(0)) <= 1.0); return c.number(std::acos(c.f(0))); }},
    {Builtin::acosh, "acosh", signature("f"), [](C c) { c.domain(c.f(0) >= 1.0); return c.number(std::acosh(c.f(0))); }},
    {Builtin::asin, "asin", signature("f"), [](C c) { c.domain(std::fabs(c.f(0)) <= 1.0); return c.number(std::asin(c.f(0))); }},
    {Builtin::asinh, "asinh", signature("f"), [](C c) { return c.number(std::asinh(c.f(0))); }},
    {Builtin::atan, "atan", signature("f"), [](C c) { return c.number(std::atan(c.f(0))); }},
    {Builtin::atanh, "atanh", signature("f"), [](C c) { c.domain(std::fabs(c.f(0)) < 1.0); return c.number(std::atanh(c.f(0))); }},
    {Builtin::atan2, "atan2", signature("ff"), [](C c) { return c.number(std::atan2(c.f(0), c.f(1))); }},
    {Builtin::ceil, "ceil", signature("f"), [](C c) { return c.number(std::ceil(c.f(0))); }},
    {Builtin::cos, "cos", signature("f"), [](C c) { return c.number(std::cos(c.f(0))); }},
    {Builtin::cosh, "cosh", signature("f"), [](C c) { return c.number(std::cosh(c.f(0))); }},
    {Builtin::degrees, "degrees", signature("f"), [](C c) { return c.number(c.f(0) * 180.0 / kPi); }},
    {Builtin::radians, "radians", signature("f"), [](C c) { return c.number(c.f(0) * kPi / 180.0); }},
    {Builtin::exp, "exp", signature("f"), [](C c) { return c.number(std::exp(c.f(0))); }},
    {Builtin::floor, "floor", signature("f"), [](C c) { return c.number(std::floor(c.f(0))); }},
    {Builtin::int_, "int", signature("f"), [](C c) { return c.number(std::trunc(c.f(0))); }},
    {Builtin::ln, "ln", signature("f"), [](C c) { c.domain(c.f(0) > 0.0); return c.number(std::log(c.f(0))); }},
    {Builtin::log, "log", signature("f"), [](C c) { c.domain(c.f(0) > 0.0); return c.number(std::log10(c.f(0))); }},
    {Builtin::max, "max", signature("f+"), eval_extremes},
    {Builtin::min, "min", signature("f+"), eval_extremes},
    {Builtin::mod, "mod", signature("ff"), [](C c) { c.domain(c.f(1) != 0.0); return c.number(std::fmod(c.f(0), c.f(1))); }},
    {Builtin::div, "div", signature("ff"), [](C c) { c.domain(c.f(1) != 0.0); return c.number(std::trunc(c.f(0) / c.f(1))); }},
    {Builtin::pow, "pow", signature("ff"), [](C c) { return c.number(std::pow(c.f(0), c.f(1))); }},
    {Builtin::sin, "sin", signature("f"), [](C c) { return c.number(std::sin(c.f(0))); }},
    {Builtin::sinh, "sinh", signature("f"), [](C c) { return c.number(std::sinh(c.f(0))); }},
    {Builtin::sqrt, "sqrt", signature("f"), [](C c) { c.domain(c.f(0) >= 0.0); return c.number(std::sqrt(c.f(0))); }},
    {Builtin::tan, "tan", signature("f"), [](C c) { return c.number(std::tan(c.f(0))); }},
    {Builtin::tanh, "tanh", signature("f"), [](C c) { return c.number(std::tanh(c.f(0))); }},
    {Builtin::select, "select", signature("faa|a"), eval_select},
    {Builtin::vdot, "vdot", signature("vv"), [](C c) { return c.number(glm::dot(c.v(0), c.v(1))); }},
    {Builtin::vcross, "vcross", signature("vv"), [](C c) { return c.vector(glm::cross(c.v(0), c.v(1))); }},
    {Builtin::vlength, "vlength", signature("v"), [](C c) { return c.number(glm::length(c.v(0))); }},
    {Builtin::vnormalize, "vnormalize", signature("v"), eval_vnormalize},
    {Builtin::vrotate, "vrotate", signature("vv"), [](C c) { return c.vector(apply_point(rotation(c.v(1)).m, c.v(0))); }},
    {Builtin::vaxis_rotate, "vaxis_rotate", signature("vvf"), eval_vaxis_rotate},
    {Builtin::seed, "seed", signature("f"), [](C c) { return c.number(c.p.add_rand_stream(c.f(0))); }},
    {Builtin::rand, "rand", signature("f"), eval_rand},
    {Builtin::str, "str", signature("fff"),
     [](C c) { return c.text(format_float(c.f(0), static_cast<int>(c.f(1)), static_cast<int>(c.f(2)))); }},
    {Builtin::concat, "concat", signature("|s+"), eval_concat},
    {Builtin::chr, "chr", signature("f"), eval_chr},
    {Builtin::strlen, "strlen", signature("s"), [](C c) { return c.number(static_cast<double>(c.s(0).size())); }},
    {Builtin::substr, "substr", signature("sff"), eval_substr},
    {Builtin::strupr, "strupr", signature("s"), eval_case},
    {Builtin::strlwr, "strlwr", signature("s"), eval_case},
    {Builtin::val, "val", signature("s"), [](C c) { return c.number(std::strtod(c.s(0).c_str(), nullptr)); }},
    {Builtin::asc, "asc", signature("s"),
     [](C c) { return c.number(c.s(0).empty() ? 0.0 : static_cast<double>(static_cast<unsigned char>(c.s(0)[0]))); }},
    {Builtin::defined, "defined", signature("n"), [](C c) { return c.number(c.p.lookup(c.s(0)) != nullptr ? 1.0 : 0.0); }},
    {Builtin::dimensions, "dimensions", signature("r"), eval_dimensions},
    {Builtin::dimension_size, "dimension_size", signature("rf"), eval_dimensions},
    {Builtin::file_exists, "file_exists", signature("s"), eval_file_exists},
    {Builtin::strcmp, "strcmp", signature("ss"),
     [](C c) {
       const int r = c.s(0).compare(c.s(1));
       return c.number(r < 0 ? -1.0 : r > 0 ? 1.0 : 0.0);
     }},
    {Builtin::vstr, "vstr", signature("fvsff"), eval_vstr},
    {Builtin::bitwise_and, "bitwise_and", signature("f+"), eval_bitwise},
    {Builtin::bitwise_or, "bitwise_or", signature("f+"), eval_bitwise},
    {Builtin::bitwise_xor, "bitwise_xor", signature("f+"), eval_bitwise},
    {Builtin::sqr, "sqr", signature("f"), [](C c) { return c.number(c.f(0) * c.f(0)); }},
    {Builtin::min_extent, "min_extent", signature("o"), eval_extent},
    {Builtin::max_extent, "max_extent", signature("o"), eval_extent},
    {Builtin::inside, "inside", signature("ov"), eval_inside},
    {Builtin::trace, "trace", signature("ovv|n"), eval_trace},
    {Builtin::vturbulence, "vturbulence", signature("fffv"), eval_vturbulence},
    {Builtin::datetime, "datetime", signature(""), nullptr},
    {Builtin::prod, "prod", signature(""), nullptr},
    {Builtin::sum, "sum", signature(""), nullptr},
};
static_assert(std::size(kBuiltins) == static_cast<size_t>(Builtin::kCount), "one row per built-in");
static_assert(
    [] {
      for (size_t i = 0; i < std::size(kBuiltins); i++)
        if (kBuiltins[i].fn != static_cast<Builtin>(i)) return false;
      return true;
    }(),
    "the rows follow the Builtin enum");

// The built-in a keyword token names, found by its keyword index; nullptr for other keywords.
const BuiltinRule* builtin_of(const Token& t) {
  static const std::vector<const BuiltinRule*> kByKeyword = [] {
    std::vector<const BuiltinRule*> v(all_keywords().size(), nullptr);
    for (const BuiltinRule& r : kBuiltins) {
      const auto& k = all_keywords();
      const auto it = std::find(k.begin(), k.end(), r.name);
      if (it != k.end()) v[it - k.begin()] = &r;
    }
    return v;
  }();
  return t.id < kByKeyword.size() ? kByKeyword[t.id] : nullptr;
}

}  // namespace

std::optional<Value> ExprParser::constant(const PToken& t) {
  std::string_view k = t.tok.text;
  const SourceLoc& l = t.tok.loc;
  const ParseOptions& o = p.options();
  if (same_text(k, "pi")) return Value{kPi, l};
  if (same_text(k, "true") || same_text(k, "yes") || same_text(k, "on")) return Value{1.0, l};
  if (same_text(k, "false") || same_text(k, "no") || same_text(k, "off")) return Value{0.0, l};
  if (same_text(k, "x")) return vec_value({1, 0, 0}, l);
  if (same_text(k, "y")) return vec_value({0, 1, 0}, l);
  if (same_text(k, "z")) return vec_value({0, 0, 1}, l);
  if (same_text(k, "t")) return vec_value({0, 0, 0, 1}, l);
  if (same_text(k, "u")) return vec_value({1, 0}, l);
  if (same_text(k, "v")) return vec_value({0, 1}, l);
  if (same_text(k, "clock")) return Value{o.clock, l};
  if (same_text(k, "clock_delta")) return Value{o.clock_delta, l};
  if (same_text(k, "clock_on")) return Value{o.clock_on ? 1.0 : 0.0, l};
  if (same_text(k, "initial_clock")) return Value{o.initial_clock, l};
  if (same_text(k, "final_clock")) return Value{o.final_clock, l};
  if (same_text(k, "frame_number")) return Value{o.frame_number, l};
  if (same_text(k, "initial_frame")) return Value{o.initial_frame, l};
  if (same_text(k, "final_frame")) return Value{o.final_frame, l};
  if (same_text(k, "image_width")) return Value{static_cast<double>(o.image_width), l};
  if (same_text(k, "image_height")) return Value{static_cast<double>(o.image_height), l};
  if (same_text(k, "version")) return Value{p.version(), l};
  return std::nullopt;
}

// call = BUILTIN "(" [ argument { "," argument } ] ")" ;  arguments as the built-in's Signature says
std::optional<Value> ExprParser::function(const PToken& t) {
  const BuiltinRule* rule = builtin_of(t.tok);
  if (!rule) return std::nullopt;
  const Token& at = t.tok;
  if (!rule->eval) {
    // Recognised, not computed: the arguments are skipped and the value is the feature's.
    const Unsupported u{std::string(at.text), at.loc, ""};
    p.unsupported(at, u);
    p.skip_parens(t);
    return Value{u, at.loc};
  }
  p.expect_symbol("(", {"after '", at.text, "'"});
  Parser::AngleContext angle(p, false);
  const Signature& sig = rule->args;
  Parser::CallArgs args(p);
  if (!p.at_symbol(")")) {
    for (;;) {
      if (sig.kind(args.size()) == 'n') {
        // A name, looked at without being evaluated: defined(IDENT).
        const PToken name = p.name_token();
        const std::string_view text = name.tok.kind == TokenKind::identifier ? name.tok.text : "";
        args.push_token(name.tok);
        args.push_value(Value{std::string(text), name.tok.loc});
      } else {
        args.push_token(p.peek().tok);
        args.push_value(expression());
      }
      if (!p.accept_symbol(",")) break;
    }
  }
  p.expect_symbol(")", {"to close the arguments of '", at.text, "'"});
  const int given = static_cast<int>(args.size());
  if (given < sig.min || given > sig.max) {
    const std::string n = sig.max == kUnbounded ? "at least " + std::to_string(sig.min)
                          : sig.min == sig.max  ? std::to_string(sig.min)
                                                : std::to_string(sig.min) + " to " + std::to_string(sig.max);
    p.fail(at, "'" + std::string(at.text) + "' takes " + n + " argument(s), " + std::to_string(given) + " given");
  }
  for (size_t i = 0; i < args.size(); i++) {
    const char kind = sig.kind(i);
    if (kind == 'f' ? std::holds_alternative<double>(args[i].data) : fits(args[i], kind)) continue;
    if (is_unsupported(args[i])) return args[i];  // the call's value is made with it too
    const std::string k(at.text);
    if (kind == 'f') p.to_float(args[i], args.at(i));
    if (kind == 'v') p.to_vec(args[i], 3, args.at(i));
    if (kind == 's') p.fail(args.at(i), "expected a string argument to '" + k + "', found a " + type_name(args[i]));
    p.fail(args.at(i), "'" + k + "' needs " + (kind == 'o' ? "an object" : "an array") + ", found a " + type_name(args[i]));
  }
  const BuiltinCall call{p, rule->fn, at, args};
  // rand, the built-in loops call most, is called directly: a call through the table's pointer is
  // an indirect branch, which the processor predicts badly when built-ins alternate (in three of
  // the four scenes of tests/data/bench most calls are rand's).
  if (rule->eval == eval_rand) return eval_rand(call);
  Value result = rule->eval(call);
  if (const double* d = std::get_if<double>(&result.data); d && !std::isfinite(*d)) {
    // inf or nan out of finite arguments (pow(0, -1), mod(1, 0), ln(0)) is worth a word: it
    // renders as nothing or everything without another sign.
    bool finite_args = true;
    for (size_t i = 0; i < args.size(); i++)
      if (const double* a = std::get_if<double>(&args[i].data); a && !std::isfinite(*a)) finite_args = false;
    if (finite_args)
      p.warn_once(at, "'" + std::string(at.text) + "' gives " + (std::isnan(*d) ? "nan (not a number)" : "infinity") +
                          " for these arguments");
  }
  return result;
}

namespace {

// array_init = "{" ( rvalue | array_init ) { "," ... } "}" filling one dimension per level.
void parse_array_init(Parser& p, ArrayValue& a, size_t dim, size_t base, const PToken& kw) {
  PToken open = p.next();
  if (!is_text(open, "{")) p.fail(open.tok, "expected '{' to start the array initialiser, found " + p.describe(open.tok));
  size_t stride = 1;
  for (size_t d = dim + 1; d < a.dims.size(); d++) stride *= a.dims[d];
  int count = 0;
  for (;;) {
    if (p.at_symbol("}")) break;
    PToken at = p.peek();
    if (count >= a.dims[dim])
      p.fail(at.tok, "too many elements in the initialiser (dimension " + std::to_string(dim + 1) + " has " +
                         std::to_string(a.dims[dim]) + ")");
    if (dim + 1 < a.dims.size()) {
      parse_array_init(p, a, dim + 1, base + count * stride, kw);
    } else {
      a.elems[base + count] = p.parse_rvalue();
    }
    count++;
    // Commas between elements are optional in POV-Ray.
    if (!p.accept_symbol(",")) {
      const PToken& n = p.peek();
      bool element = p.starts_value(n) || is_text(n, "{") || (n.tok.kind == TokenKind::identifier && n.sym) ||
                     (n.tok.kind == TokenKind::keyword &&
                      (p.is_object_keyword(n.tok.text) || is_text(n, "pigment") || is_text(n, "texture") ||
                       is_text(n, "finish") || is_text(n, "interior") || is_text(n, "material") || is_text(n, "normal")));
      if (!element) break;
    }
  }
  PToken close = p.next();
  if (!is_text(close, "}")) p.fail_unclosed(open, close);
  if (count < a.dims[dim])
    p.fail(close.tok, "too few elements in the initialiser: " + std::to_string(count) + " of " + std::to_string(a.dims[dim]));
}

bool is_unsupported_value_keyword(std::string_view w) {
  static constexpr std::string_view kWords[] = {
      "media", "density", "fog", "rainbow", "photons", "interior_texture",
      "pigment_map", "normal_map", "slope_map", "texture_map", "density_map",
      "material_map", "radiosity"};
  return std::find(std::begin(kWords), std::end(kWords), w) != std::end(kWords);
}

}  // namespace

// rvalue = object | pigment | finish | texture { texture } | interior | color_map | material | normal
//        | camera | sky_sphere | transform | array | function_decl | unsupported_block | expression ;
Value Parser::parse_rvalue() {
  PToken t = next();  // expands a macro call, so '#declare S = MakeBall(2)' sees the 'sphere'
  unget(t);
  if (t.tok.kind == TokenKind::keyword) {
    try {
      if (std::optional<Value> v = block_value(t)) return std::move(*v);
    } catch (const UnsupportedAbort&) {
      abandoned_value_ = unsupported_value(t.tok, abandoned_for_);
      throw;
    }
  }
  // An expression; one made with an unsupported feature is declared as it is.
  ExprParser e(*this);
  return e.expression();
}

std::optional<Value> Parser::block_value(const PToken& t) {
  std::string_view w = t.tok.text;
  const SourceLoc& l = t.tok.loc;
  if (is_object_keyword(w)) {
    next();
    return Value{parse_object(t), l};
  }
  if (same_text(w, "pigment")) { next(); return Value{parse_pigment(t), l}; }
  if (same_text(w, "finish")) {
    // A declared finish starts from the #default one, as POV-Ray's does.
    next();
    return Value{std::make_shared<const Finish>(parse_finish(t, default_texture_->layers.front().finish)), l};
  }
  if (same_text(w, "texture")) {
    // Several textures in a row make one layered texture; each later one goes on top.
    next();
    std::shared_ptr<const TextureValue> tex = parse_texture(t);
    while (at_keyword("texture")) {
      PToken k = next();
      auto top = std::make_shared<TextureValue>(*parse_texture(k));
      for (const Texture& layer : tex->layers) top->layers.push_back(layer);
      if (!top->unsupported) top->unsupported = tex->unsupported;
      tex = top;
    }
    return Value{tex, l};
  }
  if (same_text(w, "interior")) { next(); return Value{parse_interior(t, Interior{}), l}; }
  if (same_text(w, "media")) { next(); return Value{std::make_shared<const MediaDesc>(parse_media(*this, t)), l}; }
  if (same_text(w, "density")) {
    // A density is held as the pigment it is evaluated as.
    next();
    auto pg = std::make_shared<PigmentValue>();
    pg->pigment = parse_density(*this, t);
    return Value{std::shared_ptr<const PigmentValue>(pg), l};
  }
  if (same_text(w, "color_map") || same_text(w, "colour_map")) {
    next();
    auto map = std::make_shared<ColorMapValue>();
    map->entries = parse_color_map(*this, t);
    return Value{std::shared_ptr<const ColorMapValue>(map), l};
  }
  if (same_text(w, "material")) { next(); return Value{parse_material(t), l}; }
  if (same_text(w, "normal")) { next(); return Value{std::make_shared<const NormalValue>(parse_normal(t)), l}; }
  if (same_text(w, "camera")) { next(); return Value{std::make_shared<const CameraDesc>(parse_camera(t)), l}; }
  if (same_text(w, "sky_sphere")) {
    next();
    return Value{std::make_shared<const SkySphereValue>(parse_sky_sphere(t)), l};
  }
  if (same_text(w, "transform")) { next(); return Value{std::make_shared<const Transform>(parse_transform_block(t)), l}; }
  if (same_text(w, "array")) {
    next();
    auto a = std::make_shared<ArrayValue>();
    size_t total = 1;
    while (at_symbol("[")) {
      next();
      PToken at = peek();
      double n = parse_float();
      expect_symbol("]", "after the array size");
      if (!(n >= 1 && n <= static_cast<double>(limits_.max_array_elements)))
        fail(at.tok, "array size " + format_count(n) + " is out of range (1 to " +
                         std::to_string(limits_.max_array_elements) + ")");
      a->dims.push_back(static_cast<int>(n));
      total *= static_cast<size_t>(n);
      if (total > limits_.max_array_elements)
        stop_at_limit(at.tok, "array larger than the limit of " + std::to_string(limits_.max_array_elements) + " elements");
    }
    if (a->dims.empty()) fail(t.tok, "expected '[' and a size after 'array'");
    check_memory(t.tok, total * sizeof(Value), "an array");
    a->elems.resize(total);
    if (at_symbol("{")) parse_array_init(*this, *a, 0, 0, t);
    return Value{a, l};
  }
  if (same_text(w, "function")) {
    next();
    return parse_function_decl(t);
  }
  if (same_text(w, "spline")) {
    next();
    return parse_spline_block(*this, t);
  }
  if (is_unsupported_value_keyword(w)) {
    // Declared, not used yet: reported where a value is needed.
    next();
    skip_block(t);
    return Value{Unsupported{std::string(w), l, ""}, l};
  }
  return std::nullopt;
}

Value Parser::unsupported_value(const Token& first, const Unsupported& u) const {
  const std::string_view w = first.text;
  if (first.kind == TokenKind::keyword && is_object_keyword(w)) {
    auto node = std::make_shared<ObjectNode>();
    node->loc = first.loc;
    node->keyword = std::string(w);
    node->unsupported = u;
    return Value{ObjectPtr(node), first.loc};
  }
  // The kinds of value that carry an unsupported feature of their own.
  auto holding = [&](auto value) {
    value->unsupported = u;
    return Value{std::shared_ptr<const typename decltype(value)::element_type>(std::move(value)), first.loc};
  };
  if (same_text(w, "pigment")) return holding(std::make_shared<PigmentValue>());
  if (same_text(w, "texture")) return holding(std::make_shared<TextureValue>(*default_texture_));
  if (same_text(w, "normal")) return holding(std::make_shared<NormalValue>());
  if (same_text(w, "sky_sphere")) return holding(std::make_shared<SkySphereValue>());
  return Value{u, first.loc};
}

namespace {

// Hidden names for the parameters of an internal function past x, y, z: they cannot be written.
std::string hidden_param(int i) { return "#" + std::to_string(i); }

// A transform function (`function { transform { ... } }`): the point x, y, z transformed, a
// vector its callers take a member of, as POV-Ray's f_transform gives it.
struct TransformExternal : FnExternal {
  Mat4 m{1.0};
  explicit TransformExternal(const Mat4& matrix) : m(matrix) {}
  void evaluate(double x, double y, double z, double out[5]) const override {
    const Vec3 p = apply_point(m, Vec3(x, y, z));
    out[0] = p.x;
    out[1] = p.y;
    out[2] = p.z;
    out[3] = out[4] = 0.0;
  }
};

}  // namespace

// function_decl = "function" [ "(" IDENT { "," IDENT } ")" ] "{" body "}" ;
// body = expression | "internal" "(" INT ")" | "pattern" "{" ... "}" | "pigment" "{" ... "}"
//      | ( "spline" | "transform" ) "{" ... "}" ;
Value Parser::parse_function_decl(const PToken& keyword) {
  auto def = std::make_shared<FunctionDef>();
  auto f = std::make_shared<CompiledFunction>();
  def->loc = keyword.tok.loc;
  const bool listed = accept_symbol("(");
  if (listed) {
    for (;;) {
      PToken p = next();
      if (!is_word(p)) fail(p.tok, "expected a parameter name in 'function (', found " + describe(p.tok));
      if (f->param_count() >= kMaxFnParams) fail(p.tok, "a function takes at most " + std::to_string(kMaxFnParams) + " parameters");
      f->params.emplace_back(p.tok.text);
      PToken sep = next();
      if (is_text(sep, ")")) break;
      if (!is_text(sep, ",")) fail(sep.tok, "expected ',' or ')' in the parameters of 'function', found " + describe(sep.tok));
    }
  } else {
    f->params = {"x", "y", "z"};
  }
  expect_open(keyword);
  PToken first = peek();
  const std::string_view w = first.tok.kind == TokenKind::keyword ? first.tok.text : std::string_view{};
  if (w == "internal") {
    next();
    expect_symbol("(", "after 'internal'");
    PToken at = peek();
    const double n = parse_float();
    expect_symbol(")", "after the number of the internal function");
    const InternalFunction* fn = internal_function(static_cast<int>(n));
    if (!fn || n != std::floor(n)) fail(at.tok, "there is no internal function " + std::to_string(n) + " (POV-Ray has 0 to 78)");
    if (!listed)
      for (int i = 3; i < fn->params; i++) f->params.push_back(hidden_param(i));
    if (f->param_count() != fn->params)
      fail(at.tok, "internal function " + std::string(fn->name) + " takes " + std::to_string(fn->params) + " parameters");
    for (int i = 0; i < fn->params; i++) f->code.push_back(FnInstr{FnOp::load, static_cast<uint32_t>(i), 0.0});
    f->var_count = f->stack_size = fn->params;
    const int id = static_cast<int>(n);
    const PatternFunctions* services = options().pattern_functions.get();
    if (fn->formula) {
      f->code.push_back(FnInstr{FnOp::internal, static_cast<uint32_t>(id), 0.0});
    } else if (id == 76 && services) {
      // f_noise3d: POV-Ray's noise with the scene's generator.
      f->externals.push_back(services->noise(global_settings().noise_generator));
      f->code.resize(3);
      f->code.push_back(FnInstr{FnOp::external, 0, 0.0});
    } else if (services) {
      // The others built on noise take all their arguments (the generator among them).
      f->externals.push_back(services->noise_internal(id));
      f->code.push_back(FnInstr{FnOp::external_call, 0, static_cast<double>(fn->params)});
    } else {
      def->not_computed = "internal";
    }
  } else if (w == "pattern" || w == "pigment") {
    next();
    std::shared_ptr<const PigmentValue> pig = parse_pigment(first);
    const PatternFunctions* services = options().pattern_functions.get();
    if (pig->unsupported || !services) {
      def->not_computed = std::string(w);
    } else if (w == "pattern") {
      PatternDesc pattern = pig->pigment.pattern;
      apply_global_settings(pattern, global_settings().noise_generator, global_settings().number_of_waves);
      f->externals.push_back(services->pattern(pattern));
      for (uint32_t i = 0; i < 3; i++) f->code.push_back(FnInstr{FnOp::load, i, 0.0});
      f->code.push_back(FnInstr{FnOp::external, 0, 0.0});
      f->var_count = f->stack_size = 3;
    } else {
      // The noise generator and number_of_waves of global_settings reach the copied pigment and
      // every pigment of its maps (measured: wallstucco.pov's wrinkles under noise_generator 1).
      const GlobalSettings& g = global_settings();
      PigmentDesc pigment = pig->pigment;
      std::vector<PigmentDesc> pool = scene_.pigment_pool;
      apply_global_settings(pigment.pattern, g.noise_generator, g.number_of_waves);
      for (PigmentDesc& q : pool) apply_global_settings(q.pattern, g.noise_generator, g.number_of_waves);
      f->vector_body = services->pigment(pigment, pool);
      f->var_count = 3;
    }
  } else if (w == "spline") {
    next();
    const Value v = parse_spline_block(*this, first);
    const Spline& spline = *std::get<std::shared_ptr<const Spline>>(v.data);
    if (!listed) f->params = {"x"};
    if (f->param_count() != 1) fail(first.tok, "a spline function takes one parameter");
    f->vector_body = std::make_shared<SplineExternal>(spline);
    f->vector_is_colour = false;
    f->vector_size = spline.terms;
    f->var_count = 1;
  } else if (w == "transform") {
    next();
    if (listed) fail(first.tok, "a transform function takes no parameter list (POV-Ray: x, y, z)");
    f->vector_body = std::make_shared<TransformExternal>(parse_transform_block(first).m);
    f->vector_is_colour = false;
    f->vector_size = 3;
    f->var_count = 3;
  } else {
    const std::string calls = compile_function_expression(*this, *f);
    if (!calls.empty()) def->not_computed = calls;
  }
  PToken close = next();
  if (!is_text(close, "}")) {
    if (close.tok.kind == TokenKind::end_of_file) fail_unclosed(keyword, close);
    fail(close.tok, "expected an operator or '}' to close the 'function' opened at " + std::to_string(keyword.tok.loc.line) +
                        ":" + std::to_string(keyword.tok.loc.col) + ", found " + describe(close.tok));
  }
  def->params = f->params;
  compile_registers(*f);  // the form evaluate runs (func/registers.cpp)
  if (def->not_computed.empty()) def->compiled = f;
  return Value{std::shared_ptr<const FunctionDef>(def), keyword.tok.loc};
}

Value Parser::call_function(const PToken& name, const FunctionDef& f) {
  if (!f.compiled) {
    const Unsupported u{std::string(name.tok.text), f.loc, f.not_computed + " function"};
    unsupported(name.tok, u);
    skip_parens(name);
    return Value{u, name.tok.loc};
  }
  expect_symbol("(", {"to call '", name.tok.text, "'"});
  std::vector<double> args;
  std::unique_ptr<Value> unknown;  // an argument made with an unsupported feature: so is the call's value
  ExprParser e(*this);
  if (!accept_symbol(")")) {
    AngleContext angle(*this, false);
    for (;;) {
      PToken at = peek();
      Value v = e.expression();
      if (args.size() >= f.params.size())
        fail(at.tok, "too many arguments to function '" + std::string(name.tok.text) + "' (it takes " +
                         std::to_string(f.params.size()) + ")");
      if (is_unsupported(v)) unknown = std::make_unique<Value>(v);
      args.push_back(is_unsupported(v) ? 0.0 : to_float(v, at.tok));
      if (accept_symbol(")")) break;
      expect_symbol(",", {"between the arguments of '", name.tok.text, "'"});
    }
  }
  if (args.size() != f.params.size())
    fail(name.tok, "function '" + std::string(name.tok.text) + "' takes " + std::to_string(f.params.size()) +
                       " argument(s), " + std::to_string(args.size()) + " given");
  if (unknown) return std::move(*unknown);
  if (f.compiled->vector_body) {
    // A pigment function called while parsing gives its colour.
    VecValue c;
    c.size = f.compiled->vector_size;
    c.color = f.compiled->vector_is_colour;
    double out[5] = {0, 0, 0, 0, 0};
    args.resize(3, 0.0);  // a spline function takes one
    f.compiled->vector_body->evaluate(args[0], args[1], args[2], out);
    for (int i = 0; i < 5; i++) c.c[i] = out[i];
    return Value{c, name.tok.loc};
  }
  return Value{evaluate(*f.compiled, args.data()), name.tok.loc};
}

bool Parser::peek_is_value_keyword(const PToken& t) const {
  // The lexer marks constants, built-in functions and colour keywords (KeywordRole).
  return t.tok.kind == TokenKind::keyword && t.tok.role != KeywordRole::other;
}

bool Parser::starts_value(const PToken& t) const {
  if (t.tok.kind == TokenKind::number || t.tok.kind == TokenKind::string) return true;
  if (is_text(t, "(") || is_text(t, "<") || is_text(t, "-") || is_text(t, "+") || is_text(t, "!")) return true;
  if (t.tok.kind == TokenKind::identifier)
    return t.sym && (std::holds_alternative<double>(t.sym->data) || std::holds_alternative<VecValue>(t.sym->data) ||
                     std::holds_alternative<std::shared_ptr<ArrayValue>>(t.sym->data));
  return peek_is_value_keyword(t);
}

std::optional<Value> Parser::block_base() {
  PToken first = next();
  unget(first);
  if (first.tok.kind != TokenKind::identifier || !first.sym) return std::nullopt;
  if (std::holds_alternative<double>(first.sym->data) || std::holds_alternative<VecValue>(first.sym->data))
    return std::nullopt;  // a colour or float: the block's own grammar reads it
  if (auto* u = std::get_if<Unsupported>(&first.sym->data)) fail_unsupported(first.tok, *u);
  if (auto* a = std::get_if<std::shared_ptr<ArrayValue>>(&first.sym->data)) {
    // An array of colours or floats: the block's own grammar reads the element as a colour.
    if (array_of_numbers(**a)) return std::nullopt;
    return parse_expression();
  }
  next();
  return *first.sym;
}

}  // namespace solidray

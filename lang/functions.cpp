// Built-in constants and functions of the expression language, arrays, and the right-hand side of
// #declare (any value: expression, object, pigment, texture, array, ...).
#include "lang/expressions.h"
#include "lang/patterns.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unordered_map>

#include "geometry/scene_geometry.h"
#include "lang/solids.h"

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

// World bounds of a parsed object, as `fn` (min_extent, max_extent) reports them: geometry's
// POV-Ray box of the object, with unbounded sides at +-1e10 as POV-Ray reports them.
Aabb object_bounds(Parser& p, const Token& at, std::string_view fn, const ObjectNode& n) {
  if (const Unsupported* u = first_unsupported(n))
    p.fail(at, "'" + std::string(fn) + "' of " + describe_unsupported(*u) + " (" + p.where(u->loc) +
                   ") is not supported by solidray yet");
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
  if (const Unsupported* u = first_unsupported(n))
    p.fail(at, "'inside' of " + describe_unsupported(*u) + (is_valid(u->loc) ? " (" + p.where(u->loc) + ")" : std::string()) +
                   " is not supported by solidray yet");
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

// printf-style formatting of str(): negative width pads with zeros, negative precision means 6.
std::string format_float(double v, int width, int precision) {
  char buf[512];
  bool zero = width < 0;
  int w = std::min(std::abs(width), 200);
  int prec = precision < 0 ? 6 : std::min(precision, 100);
  std::snprintf(buf, sizeof buf, zero ? "%0*.*f" : "%*.*f", w, prec, v);
  return buf;
}

// The top of a stack from `base` up, popped when it goes out of scope (also on errors).
template <class T>
struct StackView {
  std::vector<T>& stack;
  size_t base;
  explicit StackView(std::vector<T>& s) : stack(s), base(s.size()) {}
  ~StackView() { stack.resize(base); }
  StackView(const StackView&) = delete;
  StackView& operator=(const StackView&) = delete;
  size_t size() const { return stack.size() - base; }
  bool empty() const { return size() == 0; }
  T& operator[](size_t i) { return stack[base + i]; }
  void push_back(const T& v) { stack.push_back(v); }
  void push_back(T&& v) { stack.push_back(std::move(v)); }
};

// The built-in functions, found once per call by name so the rules below compare integers.
enum class Builtin {
  none, abs, acos, acosh, asin, asinh, atan, atanh, atan2, ceil, cos, cosh, degrees, radians, exp, floor,
  int_, ln, log, max, min, mod, div, pow, sin, sinh, sqrt, tan, tanh, select, vdot, vcross, vlength,
  vnormalize, vrotate, vaxis_rotate, seed, rand, str, concat, chr, strlen, substr, strupr, strlwr, val, asc,
  defined, dimensions, dimension_size, file_exists, strcmp, vstr, bitwise_and, bitwise_or, bitwise_xor, sqr,
  min_extent, max_extent, inside,
};

Builtin builtin_named(std::string_view name) {
  static const std::unordered_map<std::string_view, Builtin> kTable = {
      {"abs", Builtin::abs},
      {"acos", Builtin::acos},
      {"acosh", Builtin::acosh},
      {"asin", Builtin::asin},
      {"asinh", Builtin::asinh},
      {"atan", Builtin::atan},
      {"atanh", Builtin::atanh},
      {"atan2", Builtin::atan2},
      {"ceil", Builtin::ceil},
      {"cos", Builtin::cos},
      {"cosh", Builtin::cosh},
      {"degrees", Builtin::degrees},
      {"radians", Builtin::radians},
      {"exp", Builtin::exp},
      {"floor", Builtin::floor},
      {"int", Builtin::int_},
      {"ln", Builtin::ln},
      {"log", Builtin::log},
      {"max", Builtin::max},
      {"min", Builtin::min},
      {"mod", Builtin::mod},
      {"div", Builtin::div},
      {"pow", Builtin::pow},
      {"sin", Builtin::sin},
      {"sinh", Builtin::sinh},
      {"sqrt", Builtin::sqrt},
      {"tan", Builtin::tan},
      {"tanh", Builtin::tanh},
      {"select", Builtin::select},
      {"vdot", Builtin::vdot},
      {"vcross", Builtin::vcross},
      {"vlength", Builtin::vlength},
      {"vnormalize", Builtin::vnormalize},
      {"vrotate", Builtin::vrotate},
      {"vaxis_rotate", Builtin::vaxis_rotate},
      {"seed", Builtin::seed},
      {"rand", Builtin::rand},
      {"str", Builtin::str},
      {"concat", Builtin::concat},
      {"chr", Builtin::chr},
      {"strlen", Builtin::strlen},
      {"substr", Builtin::substr},
      {"strupr", Builtin::strupr},
      {"strlwr", Builtin::strlwr},
      {"val", Builtin::val},
      {"asc", Builtin::asc},
      {"defined", Builtin::defined},
      {"dimensions", Builtin::dimensions},
      {"dimension_size", Builtin::dimension_size},
      {"file_exists", Builtin::file_exists},
      {"strcmp", Builtin::strcmp},
      {"vstr", Builtin::vstr},
      {"bitwise_and", Builtin::bitwise_and},
      {"bitwise_or", Builtin::bitwise_or},
      {"bitwise_xor", Builtin::bitwise_xor},
      {"sqr", Builtin::sqr},
      {"min_extent", Builtin::min_extent},
      {"max_extent", Builtin::max_extent},
      {"inside", Builtin::inside},
};
  auto it = kTable.find(name);
  return it == kTable.end() ? Builtin::none : it->second;
}

// The built-in a keyword token names, by its keyword index (Builtin::none for other keywords).
Builtin builtin_of(const Token& t) {
  static const std::vector<Builtin> kByKeyword = [] {
    std::vector<Builtin> v;
    for (std::string_view k : all_keywords()) v.push_back(builtin_named(k));
    return v;
  }();
  return t.id < kByKeyword.size() ? kByKeyword[t.id] : Builtin::none;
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

std::optional<Value> ExprParser::function(const PToken& t) {
  std::string_view k = t.tok.text;
  const Token& at = t.tok;
  const SourceLoc& l = at.loc;
  const Builtin fn = builtin_of(t.tok);
  if (fn == Builtin::none) {
    static constexpr std::string_view kUnsupported[] = {"trace", "vturbulence", "datetime", "prod", "sum",
                                                        "eval_pigment"};
    if (std::find(std::begin(kUnsupported), std::end(kUnsupported), k) != std::end(kUnsupported))
      p.fail(at, "'" + std::string(k) + "' is not supported by solidray yet");
    return std::nullopt;
  }
  p.expect_symbol("(", {"after '", k, "'"});
  p.angle_context().push_back(false);

  // defined(IDENT) looks at the name without evaluating it.
  if (fn == Builtin::defined) {
    PToken name = p.name_token();
    bool d = name.tok.kind == TokenKind::identifier && p.lookup(name.tok.text) != nullptr;
    p.expect_symbol(")", "after the identifier of 'defined'");
    p.angle_context().pop_back();
    return Value{d ? 1.0 : 0.0, l};
  }

  // Arguments live on the parser's argument stacks, so a call allocates nothing once they are warm.
  StackView<Value> args(p.arg_values());
  StackView<Token> arg_at(p.arg_tokens());
  if (!p.at_symbol(")")) {
    for (;;) {
      arg_at.push_back(p.peek().tok);
      args.push_back(expression());
      if (!p.accept_symbol(",")) break;
    }
  }
  p.expect_symbol(")", {"to close the arguments of '", k, "'"});
  p.angle_context().pop_back();

  auto need = [&](size_t lo, size_t hi) {
    if (args.size() < lo || args.size() > hi) {
      std::string n = lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi);
      p.fail(at, "'" + std::string(k) + "' takes " + n + " argument(s), " + std::to_string(args.size()) + " given");
    }
  };
  auto F = [&](size_t i) { return p.to_float(args[i], arg_at[i]); };
  auto V = [&](size_t i) {
    VecValue v = p.to_vec(args[i], 3, arg_at[i]);
    return Vec3(v.c[0], v.c[1], v.c[2]);
  };
  auto S = [&](size_t i) -> std::string {
    if (auto* s = std::get_if<std::string>(&args[i].data)) return *s;
    p.fail(arg_at[i], std::string("expected a string argument to '") + std::string(k) + "', found a " + type_name(args[i]));
  };
  auto domain = [&](bool ok) {
    if (!ok) p.fail(at, "argument of '" + std::string(k) + "' is outside its domain");
  };
  auto checked_string = [&](std::string s) {
    if (s.size() > p.limits().max_string_length) {
      p.error(at, "string longer than the limit of " + std::to_string(p.limits().max_string_length) + " characters");
      throw ParseStop{};
    }
    return Value{std::move(s), l};
  };

  // One-argument float functions.
  struct Unary {
    Builtin name;
    double (*fn)(double);
  };
  static const Unary kUnary[] = {
      {Builtin::abs, [](double a) { return std::fabs(a); }}, {Builtin::ceil, [](double a) { return std::ceil(a); }},
      {Builtin::cos, [](double a) { return std::cos(a); }},  {Builtin::cosh, [](double a) { return std::cosh(a); }},
      {Builtin::exp, [](double a) { return std::exp(a); }},  {Builtin::floor, [](double a) { return std::floor(a); }},
      {Builtin::int_, [](double a) { return std::trunc(a); }}, {Builtin::sin, [](double a) { return std::sin(a); }},
      {Builtin::sinh, [](double a) { return std::sinh(a); }}, {Builtin::tan, [](double a) { return std::tan(a); }},
      {Builtin::tanh, [](double a) { return std::tanh(a); }}, {Builtin::atan, [](double a) { return std::atan(a); }},
      {Builtin::asinh, [](double a) { return std::asinh(a); }}, {Builtin::sqr, [](double a) { return a * a; }},
      {Builtin::degrees, [](double a) { return a * 180.0 / kPi; }}, {Builtin::radians, [](double a) { return a * kPi / 180.0; }},
  };
  // rand first: it is the built-in loops call most.
  if (fn == Builtin::rand) {
    need(1, 1);
    // POV-Ray's generator: a 32-bit LCG, scaled to [0, 1].
    uint32_t& s = p.rand_stream(F(0), arg_at[0]);
    s = s * 1812433253u + 12345u;
    return Value{static_cast<double>(s) / 4294967295.0, l};
  }
  // The one-argument float functions, found by index rather than by a walk over kUnary.
  static const std::vector<double (*)(double)> kUnaryOf = [] {
    std::vector<double (*)(double)> v(static_cast<size_t>(Builtin::inside) + 1, nullptr);
    for (const Unary& u : kUnary) v[static_cast<size_t>(u.name)] = u.fn;
    return v;
  }();
  if (double (*unary_fn)(double) = kUnaryOf[static_cast<size_t>(fn)]) {
    need(1, 1);
    return Value{unary_fn(F(0)), l};
  }
  if (fn == Builtin::acos || fn == Builtin::asin) {
    need(1, 1);
    double a = F(0);
    domain(a >= -1.0 && a <= 1.0);
    return Value{fn == Builtin::acos ? std::acos(a) : std::asin(a), l};
  }
  if (fn == Builtin::acosh) { need(1, 1); domain(F(0) >= 1.0); return Value{std::acosh(F(0)), l}; }
  if (fn == Builtin::atanh) { need(1, 1); domain(std::fabs(F(0)) < 1.0); return Value{std::atanh(F(0)), l}; }
  if (fn == Builtin::sqrt) { need(1, 1); domain(F(0) >= 0.0); return Value{std::sqrt(F(0)), l}; }
  if (fn == Builtin::ln) { need(1, 1); domain(F(0) > 0.0); return Value{std::log(F(0)), l}; }
  if (fn == Builtin::log) { need(1, 1); domain(F(0) > 0.0); return Value{std::log10(F(0)), l}; }
  if (fn == Builtin::atan2) { need(2, 2); return Value{std::atan2(F(0), F(1)), l}; }
  if (fn == Builtin::pow) { need(2, 2); return Value{std::pow(F(0), F(1)), l}; }
  if (fn == Builtin::mod) { need(2, 2); domain(F(1) != 0.0); return Value{std::fmod(F(0), F(1)), l}; }
  if (fn == Builtin::div) { need(2, 2); domain(F(1) != 0.0); return Value{std::trunc(F(0) / F(1)), l}; }
  if (fn == Builtin::max || fn == Builtin::min) {
    if (args.empty()) need(1, 64);
    double r = F(0);
    for (size_t i = 1; i < args.size(); i++) r = fn == Builtin::max ? std::max(r, F(i)) : std::min(r, F(i));
    return Value{r, l};
  }
  if (fn == Builtin::select) {
    need(3, 4);
    double s = F(0);
    if (args.size() == 3) return s < 0 ? args[1] : args[2];
    return s < 0 ? args[1] : (s == 0 ? args[2] : args[3]);
  }
  if (fn == Builtin::bitwise_and || fn == Builtin::bitwise_or || fn == Builtin::bitwise_xor) {
    if (args.empty()) need(1, 64);
    long long r = static_cast<long long>(F(0));
    for (size_t i = 1; i < args.size(); i++) {
      long long b = static_cast<long long>(F(i));
      r = fn == Builtin::bitwise_and ? (r & b) : fn == Builtin::bitwise_or ? (r | b) : (r ^ b);
    }
    return Value{static_cast<double>(r), l};
  }
  if (fn == Builtin::vdot) { need(2, 2); return Value{glm::dot(V(0), V(1)), l}; }
  if (fn == Builtin::vcross) { need(2, 2); return vec3_value(glm::cross(V(0), V(1)), l); }
  if (fn == Builtin::vlength) { need(1, 1); return Value{glm::length(V(0)), l}; }
  if (fn == Builtin::vnormalize) {
    need(1, 1);
    Vec3 a = V(0);
    double len = glm::length(a);
    if (len == 0.0) {
      p.warn(at, "vnormalize of a zero vector gives <0,0,0>");
      return vec3_value(Vec3(0.0), l);
    }
    return vec3_value(a / len, l);
  }
  if (fn == Builtin::vrotate) {
    need(2, 2);
    return vec3_value(apply_point(rotation(V(1)).m, V(0)), l);
  }
  if (fn == Builtin::vaxis_rotate) {
    need(3, 3);
    Vec3 axis = V(1);
    double len = glm::length(axis);
    domain(len > 0.0);
    axis /= len;
    // Rodrigues' rotation in POV-Ray's left-handed sense (same sign as rotate about a basis axis).
    Vec3 v = V(0);
    double a = F(2) * kPi / 180.0;
    Vec3 r = v * std::cos(a) + glm::cross(axis, v) * std::sin(a) + axis * glm::dot(axis, v) * (1 - std::cos(a));
    return vec3_value(r, l);
  }
  if (fn == Builtin::seed) {
    need(1, 1);
    p.rand_streams().push_back(static_cast<uint32_t>(static_cast<int64_t>(F(0))));
    return Value{static_cast<double>(p.rand_streams().size() - 1), l};
  }
  if (fn == Builtin::str) {
    need(3, 3);
    return checked_string(format_float(F(0), static_cast<int>(F(1)), static_cast<int>(F(2))));
  }
  if (fn == Builtin::vstr) {
    need(5, 5);
    int n = static_cast<int>(F(0));
    VecValue v = p.to_vec(args[1], std::clamp(n, 1, 5), arg_at[1]);
    std::string sep = S(2), out;
    for (int i = 0; i < std::clamp(n, 1, 5); i++) {
      if (i) out += sep;
      out += format_float(v.c[i], static_cast<int>(F(3)), static_cast<int>(F(4)));
    }
    return checked_string(out);
  }
  if (fn == Builtin::concat) {
    std::string out;
    for (size_t i = 0; i < args.size(); i++) {
      out += S(i);
      if (out.size() > p.limits().max_string_length) return checked_string(out);
    }
    return checked_string(out);
  }
  if (fn == Builtin::chr) {
    need(1, 1);
    int c = static_cast<int>(F(0));
    domain(c >= 0 && c < 0x110000);
    std::string s;
    if (c < 0x80) s += static_cast<char>(c);
    else if (c < 0x800) { s += static_cast<char>(0xC0 | (c >> 6)); s += static_cast<char>(0x80 | (c & 0x3F)); }
    else { s += static_cast<char>(0xE0 | (c >> 12)); s += static_cast<char>(0x80 | ((c >> 6) & 0x3F)); s += static_cast<char>(0x80 | (c & 0x3F)); }
    return Value{s, l};
  }
  if (fn == Builtin::strlen) { need(1, 1); return Value{static_cast<double>(S(0).size()), l}; }
  if (fn == Builtin::substr) {
    need(3, 3);
    std::string s = S(0);
    int pos = static_cast<int>(F(1)), len = static_cast<int>(F(2));
    if (pos < 1 || len < 0 || static_cast<size_t>(pos - 1 + len) > s.size())
      p.fail(at, "substr(\"" + s + "\", " + std::to_string(pos) + ", " + std::to_string(len) + ") is out of range");
    return Value{s.substr(pos - 1, len), l};
  }
  if (fn == Builtin::strupr || fn == Builtin::strlwr) {
    need(1, 1);
    std::string s = S(0);
    for (char& c : s) c = fn == Builtin::strupr ? static_cast<char>(std::toupper(static_cast<unsigned char>(c)))
                                        : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return Value{s, l};
  }
  if (fn == Builtin::val) { need(1, 1); return Value{std::strtod(S(0).c_str(), nullptr), l}; }
  if (fn == Builtin::asc) {
    need(1, 1);
    std::string s = S(0);
    return Value{s.empty() ? 0.0 : static_cast<double>(static_cast<unsigned char>(s[0])), l};
  }
  if (fn == Builtin::strcmp) {
    need(2, 2);
    int c = S(0).compare(S(1));
    return Value{static_cast<double>(c < 0 ? -1 : c > 0 ? 1 : 0), l};
  }
  if (fn == Builtin::dimensions || fn == Builtin::dimension_size) {
    need(fn == Builtin::dimensions ? 1 : 2, fn == Builtin::dimensions ? 1 : 2);
    auto* arr = std::get_if<std::shared_ptr<ArrayValue>>(&args[0].data);
    if (!arr) p.fail(arg_at[0], std::string("'") + std::string(k) + "' needs an array, found a " + type_name(args[0]));
    const ArrayValue& a = **arr;
    if (fn == Builtin::dimensions) return Value{static_cast<double>(a.dims.size()), l};
    int d = static_cast<int>(F(1));
    if (d < 1 || d > static_cast<int>(a.dims.size())) return Value{0.0, l};
    return Value{static_cast<double>(a.dims[d - 1]), l};
  }
  if (fn == Builtin::inside) {
    need(2, 2);
    auto* obj = std::get_if<ObjectPtr>(&args[0].data);
    if (!obj) p.fail(arg_at[0], "'inside' needs an object, found a " + std::string(type_name(args[0])));
    return Value{object_inside(p, arg_at[0], **obj, V(1)) ? 1.0 : 0.0, l};
  }
  if (fn == Builtin::min_extent || fn == Builtin::max_extent) {
    need(1, 1);
    auto* obj = std::get_if<ObjectPtr>(&args[0].data);
    if (!obj) p.fail(arg_at[0], std::string("'") + std::string(k) + "' needs an object, found a " + type_name(args[0]));
    const Aabb b = object_bounds(p, arg_at[0], k, **obj);
    if (is_empty(b)) return vec3_value(Vec3(0.0), l);
    return vec3_value(fn == Builtin::min_extent ? b.lo : b.hi, l);
  }
  if (fn == Builtin::file_exists) {
    need(1, 1);
    std::string name = S(0);
    std::error_code ec;
    // Only files the scene is allowed to read can be seen.
    for (const std::string& path : {name, std::string("/usr/share/povray-3.7/include/") + name}) {
      if (std::filesystem::is_regular_file(path, ec) && p.path_allowed(path)) return Value{1.0, l};
    }
    return Value{0.0, l};
  }
  p.fail(at, "'" + std::string(k) + "' is not supported by solidray yet");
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
      "function", "spline", "media", "density", "fog", "rainbow", "photons", "interior_texture",
      "pigment_map", "normal_map", "slope_map", "texture_map", "density_map",
      "material_map", "radiosity", "light_group"};
  return std::find(std::begin(kWords), std::end(kWords), w) != std::end(kWords);
}

}  // namespace

Value Parser::parse_rvalue() {
  PToken t = next();  // expands a macro call, so '#declare S = MakeBall(2)' sees the 'sphere'
  unget(t);
  std::string_view w = t.tok.text;
  const SourceLoc& l = t.tok.loc;
  if (t.tok.kind == TokenKind::keyword) {
    if (is_object_keyword(w)) {
      next();
      return Value{parse_object(t), l};
    }
    if (same_text(w, "pigment")) { next(); return Value{parse_pigment(t), l}; }
    if (same_text(w, "finish")) { next(); return Value{std::make_shared<const Finish>(parse_finish(t, Finish{})), l}; }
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
        if (n < 1 || n > static_cast<double>(limits_.max_array_elements))
          fail(at.tok, "array size " + std::to_string(static_cast<long long>(n)) + " is out of range");
        a->dims.push_back(static_cast<int>(n));
        total *= static_cast<size_t>(n);
        if (total > limits_.max_array_elements) {
          error(at.tok, "array larger than the limit of " + std::to_string(limits_.max_array_elements) + " elements");
          throw ParseStop{};
        }
      }
      if (a->dims.empty()) fail(t.tok, "expected '[' and a size after 'array'");
      a->elems.resize(total);
      if (at_symbol("{")) parse_array_init(*this, *a, 0, 0, t);
      return Value{a, l};
    }
    if (same_text(w, "function")) {
      next();
      return parse_function_decl(t);
    }
    if (is_unsupported_value_keyword(w)) {
      next();
      // function(x,y,z) { ... } has a parameter list before the block.
      if (same_text(w, "function") && at_symbol("(")) {
        int depth = 0;
        do {
          PToken k = next();
          if (k.tok.kind == TokenKind::end_of_file) fail(k.tok, "unterminated parameter list of 'function'");
          if (is_text(k, "(")) depth++;
          if (is_text(k, ")")) depth--;
        } while (depth > 0);
      }
      skip_block(t);
      return Value{Unsupported{std::string(w), l, ""}, l};
    }
  }
  return parse_expression();
}

}  // namespace solidray

namespace solidray {

Value Parser::parse_function_decl(const PToken& keyword) {
  auto f = std::make_shared<FunctionDef>();
  f->loc = keyword.tok.loc;
  if (accept_symbol("(")) {
    for (;;) {
      PToken p = next();
      if (!is_word(p)) fail(p.tok, "expected a parameter name in 'function (', found " + describe(p.tok));
      f->params.emplace_back(p.tok.text);
      PToken sep = next();
      if (is_text(sep, ")")) break;
      if (!is_text(sep, ",")) fail(sep.tok, "expected ',' or ')' in the parameters of 'function', found " + describe(sep.tok));
    }
  } else {
    f->params = {"x", "y", "z"};
  }
  expect_open(keyword);
  if (!pushback_.empty()) fail(keyword.tok, "internal: lookahead inside a function declaration");
  // Record the body and skip it without running anything: it is read again at each call.
  Frame& fr = frames_.back();
  f->file = fr.file;
  f->body_begin = fr.pos;
  int depth = 1;
  for (;;) {
    Token t = lex_next(fr.text, fr.file, fr.pos);
    if (t.kind == TokenKind::end_of_file || t.loc.offset >= fr.end) fail_unclosed(keyword, PToken{t, nullptr});
    if (t.kind == TokenKind::symbol && same_text(t.text, "{")) depth++;
    if (t.kind == TokenKind::symbol && same_text(t.text, "}") && --depth == 0) {
      f->body_end = t.loc.offset;
      brace_depth_--;  // the '{' was counted when read; this '}' was read raw
      break;
    }
  }
  return Value{std::shared_ptr<const FunctionDef>(f), keyword.tok.loc};
}

Value Parser::call_function(const PToken& name, const FunctionDef& f) {
  expect_symbol("(", {"to call '", name.tok.text, "'"});
  Scope args;
  size_t i = 0;
  angle_context().push_back(false);
  if (!accept_symbol(")")) {
    for (;;) {
      PToken at = peek();
      Value v = parse_expression();
      if (i >= f.params.size())
        fail(at.tok, "too many arguments to function '" + std::string(name.tok.text) + "' (it takes " +
                         std::to_string(f.params.size()) + ")");
      args[f.params[i++]] = Slot(Value{to_float(v, at.tok), at.tok.loc});
      if (accept_symbol(")")) break;
      expect_symbol(",", {"between the arguments of '", name.tok.text, "'"});
    }
  }
  angle_context().pop_back();
  if (i != f.params.size())
    fail(name.tok, "function '" + std::string(name.tok.text) + "' takes " + std::to_string(f.params.size()) +
                       " argument(s), " + std::to_string(i) + " given");
  if (macro_depth_ + function_depth_ + 1 > limits_.max_macro_depth) {
    error(name.tok, "function call depth limit of " + std::to_string(limits_.max_macro_depth) + " reached");
    throw ParseStop{};
  }
  // The body is read as a frame of its own; its end reads as end of file, which closes the
  // expression so the caller's operators cannot run into it.
  std::vector<PToken> saved = std::move(pushback_);
  pushback_.clear();
  Frame fr = body_frame(FrameKind::function, f.file, f.body_begin, f.body_end, name.tok.loc,
                        std::string(name.tok.text));
  size_t depth = frames_.size();
  scopes_.push_back(std::move(args));
  symbols_changed();
  function_depth_++;
  frames_.push_back(fr);
  // On an error inside the body, close the body's frame so recovery goes on in the caller.
  struct Unwind {
    Parser& p;
    size_t depth;
    std::vector<PToken>* saved;
    bool done = false;
    ~Unwind() {
      if (done) return;
      while (p.frames_.size() > depth) {
        const Frame& f = p.frames_.back();
        p.scopes_.resize(f.scope_depth);
        p.symbols_changed();
        p.conds_.resize(std::min(p.conds_.size(), f.cond_depth));
        if (f.kind == FrameKind::function) p.function_depth_--;
        else if (f.kind == FrameKind::macro) p.macro_depth_--;
        else p.include_depth_--;
        p.frames_.pop_back();
      }
      p.pushback_ = std::move(*saved);
    }
  } unwind{*this, depth, &saved};
  PToken at = peek();
  Value v = parse_expression();
  PToken end = next();
  if (end.tok.kind != TokenKind::end_of_file)
    fail(end.tok, "unexpected " + describe(end.tok) + " in the body of function '" + std::string(name.tok.text) + "'");
  while (frames_.size() > depth) end_frame();
  unwind.done = true;
  pushback_ = std::move(saved);
  if (!std::holds_alternative<double>(v.data))
    fail(at.tok, std::string("function '") + std::string(name.tok.text) + "' must give a float, not a " + type_name(v));
  return Value{std::get<double>(v.data), name.tok.loc};
}

bool Parser::peek_is_value_keyword(const PToken& t) const {
  static constexpr std::string_view kWords[] = {
      "pi", "x", "y", "z", "t", "u", "v", "true", "false", "yes", "no", "on", "off", "clock", "clock_delta",
      "frame_number", "image_width", "image_height", "version", "rgb", "rgbf", "rgbt", "rgbft", "color", "colour",
      "abs", "acos", "asin", "atan", "atan2", "ceil", "cos", "cosh", "degrees", "radians", "exp", "floor", "int",
      "ln", "log", "max", "min", "mod", "div", "pow", "sin", "sinh", "sqrt", "tan", "tanh", "select", "vdot",
      "vlength", "vcross", "vnormalize", "vrotate", "vaxis_rotate", "rand", "seed", "strlen", "val", "asc",
      "defined", "dimensions", "dimension_size", "file_exists", "strcmp", "initial_clock", "final_clock"};
  return t.tok.kind == TokenKind::keyword && std::find(std::begin(kWords), std::end(kWords), t.tok.text) != std::end(kWords);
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
  if (std::holds_alternative<std::shared_ptr<ArrayValue>>(first.sym->data)) {
    PToken at = peek();
    Value v = parse_expression();
    if (std::holds_alternative<double>(v.data) || std::holds_alternative<VecValue>(v.data)) {
      // An element that is a colour: give it back as a literal value for the block to read.
      fail(at.tok, "a colour from an array must be written as 'color " + std::string(at.tok.text) + "[...]'");
    }
    return v;
  }
  next();
  return *first.sym;
}

}  // namespace solidray

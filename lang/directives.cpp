// The directives, one small handler each, run through one table indexed by the directive token's
// id: #declare/#local/#undef, #if/#ifdef/#ifndef/#else/#elseif, #while, #for, #switch/#case/#range/
// #break, #end, #macro and macro calls, #include, #version, #default, #debug/#warning/#error,
// #fopen/#read/#write/#fclose (writes kept in memory, see ParseResult::written_files), #render/#statistics.
#include "lang/expressions.h"
#include "lang/parser_impl.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace solidray {

namespace fs = std::filesystem;

namespace {

bool opens_block(std::string_view d) {
  return same_text(d, "if") || same_text(d, "ifdef") || same_text(d, "ifndef") || same_text(d, "while") ||
         same_text(d, "for") || same_text(d, "switch") || same_text(d, "macro");
}

Cond make_cond(CondKind kind, const Token& opener, size_t frame_depth) {
  Cond c;
  c.kind = kind;
  c.loc = opener.loc;
  c.opener = opener;
  c.frame_depth = frame_depth;
  return c;
}

std::string loc_text(const SourceLoc& l) { return std::to_string(l.line) + ":" + std::to_string(l.col); }

}  // namespace

// Skips raw tokens up to a directive in `stops` at nesting depth 0 (or the matching #end);
// `stopped` receives that directive.
void Parser::skip_conditional(const Token& opener, std::initializer_list<std::string_view> stops, Token* stopped) {
  int depth = 0;
  for (;;) {
    Frame& f = frames_.back();
    const Token& t = lex_in(f);
    if (t.kind == TokenKind::end_of_file || t.loc.offset >= f.end) {
      std::string d(directive_name(opener));
      fail(opener, "missing '#end' for '#" + d + "' opened at " + loc_text(opener.loc));
    }
    if (t.kind != TokenKind::directive) continue;
    std::string_view d = directive_name(t);
    if (opens_block(d)) {
      depth++;
      continue;
    }
    if (same_text(d, "end")) {
      if (depth == 0) {
        *stopped = t;
        return;
      }
      depth--;
      continue;
    }
    if (depth == 0) {
      for (std::string_view s : stops) {
        if (s == d) {
          *stopped = t;
          return;
        }
      }
    }
  }
}

std::optional<double> Parser::directive_float() {
  try {
    return parse_float();
  } catch (const UnsupportedAbort&) {
    // Reported, and the expression was read to its end. A loop whose progress depends on such a
    // value could run for ever, so their number is limited.
    if (++unknown_conditions_ > limits_.max_unknown_conditions) {
      note("too many conditions depend on unsupported features; parsing stopped");
      throw ParseStop{};
    }
    return std::nullopt;
  }
}

std::optional<bool> Parser::condition(const Token& directive) {
  expect_symbol("(", {"after '#", directive_name(directive), "'"});
  const std::optional<double> v = directive_float();
  expect_symbol(")", {"to close the condition of '#", directive_name(directive), "'"});
  if (!v) return std::nullopt;
  return std::fabs(*v) > 1e-10;
}

void Parser::handle_directive(const Token& t) {
  using Handler = void (Parser::*)(const Token&);
  struct DirectiveRule {
    std::string_view name;
    Handler handle;
  };
  // One row per directive, in the order of kDirectiveNames: a directive token's id is its row + 1.
  static constexpr DirectiveRule kRules[] = {
      {"break", &Parser::directive_break},     {"case", &Parser::directive_case},
      {"debug", &Parser::directive_message},   {"declare", &Parser::directive_declare},
      {"default", &Parser::directive_default}, {"else", &Parser::directive_else},
      {"elseif", &Parser::directive_else},     {"end", &Parser::directive_end},
      {"error", &Parser::directive_message},   {"fclose", &Parser::directive_fclose},
      {"fopen", &Parser::directive_fopen},     {"for", &Parser::directive_for},
      {"if", &Parser::directive_if},           {"ifdef", &Parser::directive_ifdef},
      {"ifndef", &Parser::directive_ifdef},    {"include", &Parser::directive_include},
      {"local", &Parser::directive_declare},   {"macro", &Parser::directive_macro},
      {"range", &Parser::directive_case},      {"read", &Parser::directive_read},
      {"render", &Parser::directive_render},   {"statistics", &Parser::directive_render},
      {"switch", &Parser::directive_switch},   {"undef", &Parser::directive_undef},
      {"version", &Parser::directive_version}, {"warning", &Parser::directive_message},
      {"while", &Parser::directive_while},     {"write", &Parser::directive_write},
  };
  static_assert(std::size(kRules) == std::size(kDirectiveNames), "one rule per directive name");
  static_assert(
      [] {
        for (size_t i = 0; i < std::size(kRules); i++)
          if (kRules[i].name != kDirectiveNames[i]) return false;
        return true;
      }(),
      "the rules follow kDirectiveNames");
  if (t.id != 0) return (this->*kRules[t.id - 1].handle)(t);
  const std::string_view d = directive_name(t);
  if (d.empty()) {
    warn(t, "'#' without a directive name is ignored");
    return;
  }
  const std::string guess = closest_match(d, all_directives());
  fail(t, "unknown directive '#" + std::string(d) + "'" + (guess.empty() ? "" : "; did you mean '#" + guess + "'?"));
}

// declare = ( "#declare" | "#local" ) [ "deprecated" [ "once" ] [ string ] ] IDENT { "[" float "]" } "=" rvalue [ ";" ] ;
void Parser::directive_declare(const Token& t) {
  const std::string_view d = directive_name(t);
  const bool local = same_text(d, "local");
  PToken name = name_token();
  // #declare deprecated [once] "message" NAME = ...: the note is accepted and not repeated.
  if (name.tok.kind == TokenKind::identifier && same_text(name.tok.text, "deprecated")) {
    name = name_token();
    if (same_text(name.tok.text, "once")) name = name_token();
    if (name.tok.kind == TokenKind::string) name = name_token();
  }
  if (name.tok.kind == TokenKind::keyword)
    fail(name.tok, "'" + std::string(name.tok.text) + "' is a reserved keyword and cannot be declared");
  if (name.tok.kind != TokenKind::identifier)
    fail(name.tok, "expected an identifier after '#" + std::string(d) + "', found " + describe(name.tok));
  std::string id(name.tok.text);
  // #declare A[i][j] = ...: assignment into an array element.
  std::vector<int> index;
  while (accept_symbol("[")) {
    index.push_back(static_cast<int>(std::floor(parse_float())));
    expect_symbol("]", "after the array index");
  }
  expect_symbol("=", {"after '#", d, " ", id, "'"});
  const size_t scopes = scopes_.size();
  auto read = [&]() -> Value {
    try {
      return parse_rvalue();
    } catch (const UnsupportedAbort&) {
      // The name holds the feature, so using it reports that (once) rather than an unknown name.
      if (index.empty()) declare(id, abandoned_value_, local, name.tok, scopes);
      throw;
    }
  };
  Value v = read();
  v.loc = name.tok.loc;
  if (index.empty()) {
    declare(id, std::move(v), local, name.tok, scopes);
    accept_symbol(";");
    return;
  }
  Slot slot = lookup(id);
  auto* arr = slot ? std::get_if<std::shared_ptr<ArrayValue>>(&slot->data) : nullptr;
  if (!arr) fail(name.tok, "'" + id + "' is not an array");
  ArrayValue& a = **arr;
  if (index.size() != a.dims.size())
    fail(name.tok, "'" + id + "' has " + std::to_string(a.dims.size()) + " dimension(s), indexed with " +
                       std::to_string(index.size()));
  size_t flat = 0;
  for (size_t i = 0; i < index.size(); i++) {
    if (index[i] < 0 || index[i] >= a.dims[i])
      fail(name.tok, "array index " + std::to_string(index[i]) + " is out of range 0.." +
                         std::to_string(a.dims[i] - 1) + " of '" + id + "'");
    flat = flat * a.dims[i] + index[i];
  }
  a.elems[flat] = v;
  accept_symbol(";");
}

// undef = "#undef" IDENT ;
void Parser::directive_undef(const Token&) { undeclare(name_token().tok.text); }

// if = "#if" condition { statement } { "#elseif" condition { statement } } [ "#else" { statement } ] "#end" ;
// condition = "(" float ")" ;  one that needs an unsupported feature is false.
void Parser::directive_if(const Token& t) {
  Token stop = t;
  for (std::optional<bool> holds = condition(t); !holds.value_or(false); holds = condition(stop)) {
    skip_conditional(t, {"else", "elseif"}, &stop);
    const std::string_view s = directive_name(stop);
    if (same_text(s, "end")) return;
    if (same_text(s, "else")) break;
  }
  conds_.push_back(make_cond(CondKind::if_true, t, frames_.size()));
}

// ifdef = ( "#ifdef" | "#ifndef" ) "(" IDENT { "[" float "]" } ")" { statement } [ "#else" { statement } ] "#end" ;
void Parser::directive_ifdef(const Token& t) {
  const std::string_view d = directive_name(t);
  expect_symbol("(", {"after '#", d, "'"});
  PToken name = name_token();
  bool defined = name.tok.kind == TokenKind::identifier && lookup(name.tok.text) != nullptr;
  // #ifdef (A[i]) tests one array element.
  if (defined && at_symbol("[")) {
    Slot s = lookup(name.tok.text);
    auto* arr = std::get_if<std::shared_ptr<ArrayValue>>(&s->data);
    size_t flat = 0;
    size_t k = 0;
    while (accept_symbol("[")) {
      int i = static_cast<int>(parse_float());
      expect_symbol("]", "after the array index");
      if (arr && k < (*arr)->dims.size()) flat = flat * (*arr)->dims[k] + std::max(i, 0);
      k++;
    }
    defined = arr && flat < (*arr)->elems.size() && (*arr)->elems[flat].has_value();
  }
  expect_symbol(")", {"after the identifier of '#", d, "'"});
  if (same_text(d, "ifdef") != defined) {
    Token stop;
    skip_conditional(t, {"else"}, &stop);
    if (directive_name(stop) != "else") return;
  }
  conds_.push_back(make_cond(CondKind::if_true, t, frames_.size()));
}

// else = "#else" | "#elseif" condition ;  reached after a branch that ran, so the rest of the #if
// is skipped ("#else" also opens the default clause of a #switch).
void Parser::directive_else(const Token& t) {
  const std::string_view d = directive_name(t);
  if (!conds_.empty() && conds_.back().kind == CondKind::if_true) {
    const Token opener = conds_.back().opener;
    conds_.pop_back();  // first, so a missing '#end' is reported once
    Token stop;
    skip_conditional(opener, {}, &stop);
    return;
  }
  if (!conds_.empty() && conds_.back().kind == CondKind::switch_run && same_text(d, "else")) return;
  fail(t, "'#" + std::string(d) + "' without a matching '#if'");
}

// while = "#while" condition { statement } "#end" ;
void Parser::directive_while(const Token& t) {
  const LexPos cond_pos = frames_.back().pos;
  if (condition(t).value_or(false)) {
    Cond c = make_cond(CondKind::while_loop, t, frames_.size());
    c.resume_pos = cond_pos;
    conds_.push_back(c);
    return;
  }
  Token stop;
  skip_conditional(t, {}, &stop);
}

// for = "#for" "(" IDENT "," float "," float [ "," float ] ")" { statement } "#end" ;
// Bounds that need an unsupported feature: the loop does not run.
void Parser::directive_for(const Token& t) {
  expect_symbol("(", "after '#for'");
  PToken name = name_token();
  if (name.tok.kind != TokenKind::identifier)
    fail(name.tok, "expected the loop variable after '#for (', found " + describe(name.tok));
  expect_symbol(",", "after the loop variable");
  const std::optional<double> start = directive_float();
  expect_symbol(",", "after the start value of '#for'");
  const std::optional<double> end = directive_float();
  std::optional<double> step = 1.0;
  if (accept_symbol(",")) step = directive_float();
  expect_symbol(")", "to close '#for ('");
  Token stop;
  if (!start || !end || !step) return skip_conditional(t, {}, &stop);
  if (*step == 0.0) fail(t, "'#for' step must not be 0");
  declare(std::string(name.tok.text), Value{*start, name.tok.loc}, false, name.tok);
  if ((*step > 0 && *start > *end) || (*step < 0 && *start < *end)) return skip_conditional(t, {}, &stop);
  Cond c = make_cond(CondKind::for_loop, t, frames_.size());
  c.resume_pos = frames_.back().pos;
  c.var = std::string(name.tok.text);
  c.end = *end;
  c.step = *step;
  conds_.push_back(c);
}

// switch = "#switch" "(" float ")" { clause { statement } [ "#break" ] } [ "#else" { statement } ] "#end" ;
// clause = "#case" "(" float ")" | "#range" "(" float "," float ")" ;
// The first clause that matches runs and falls through; none runs when the value needs an
// unsupported feature.
void Parser::directive_switch(const Token& t) {
  expect_symbol("(", "after '#switch'");
  const std::optional<double> value = directive_float();
  expect_symbol(")", "to close the value of '#switch'");
  Cond c = make_cond(CondKind::switch_skip, t, frames_.size());
  c.switch_value = value.value_or(0.0);
  conds_.push_back(c);
  for (;;) {
    Token stop;
    skip_conditional(t, {"case", "range", "else"}, &stop);
    const std::string_view s = directive_name(stop);
    if (same_text(s, "end")) {
      conds_.pop_back();
      return;
    }
    bool match = value.has_value();
    if (!same_text(s, "else")) {
      expect_symbol("(", {"after '#", s, "'"});
      const std::optional<double> lo = directive_float();
      std::optional<double> hi = lo;
      if (same_text(s, "range")) {
        expect_symbol(",", "between the bounds of '#range'");
        hi = directive_float();
      }
      expect_symbol(")", {"to close '#", s, " ('"});
      match = value && lo && hi &&
              (same_text(s, "case") ? std::fabs(*lo - *value) < 1e-10 : *value >= *lo && *value <= *hi);
    }
    if (match) {
      conds_.back().kind = CondKind::switch_run;
      return;
    }
  }
}

// case = "#case" "(" float ")" | "#range" "(" float "," float ")" ;  reached while running a
// clause: POV-Ray falls through into the next one.
void Parser::directive_case(const Token& t) {
  const std::string_view d = directive_name(t);
  if (conds_.empty() || conds_.back().kind != CondKind::switch_run) fail(t, "'#" + std::string(d) + "' outside '#switch'");
  expect_symbol("(", {"after '#", d, "'"});
  directive_float();
  if (same_text(d, "range")) {
    expect_symbol(",", "between the bounds of '#range'");
    directive_float();
  }
  expect_symbol(")", {"to close '#", d, " ('"});
}

// break = "#break" ;  leaves the innermost #switch (skipping out of any #if inside it).
void Parser::directive_break(const Token& t) {
  size_t i = conds_.size();
  while (i > 0 && conds_[i - 1].kind == CondKind::if_true) i--;
  if (i == 0 || conds_[i - 1].kind != CondKind::switch_run) fail(t, "'#break' outside '#switch'");
  const size_t extra = conds_.size() - i;
  Token stop;
  for (size_t k = 0; k <= extra; k++) skip_conditional(t, {}, &stop);
  conds_.resize(i - 1);
}

// end = "#end" ;  of an #if, #while, #for or #switch (a #macro's closes its body and is never run).
void Parser::directive_end(const Token& t) {
  if (conds_.empty() || conds_.back().frame_depth != frames_.size())
    fail(t, "'#end' without an open '#if', '#while', '#for', '#switch' or '#macro'");
  const CondKind kind = conds_.back().kind;
  if (kind == CondKind::while_loop || kind == CondKind::for_loop) return end_loop(t);
  conds_.pop_back();
}

void Parser::end_loop(const Token& t) {
  if (++loop_iterations_ > limits_.max_loop_iterations)
    stop_at_limit(t, "loop limit of " + std::to_string(limits_.max_loop_iterations) + " iterations reached");
  Cond& c = conds_.back();
  if (c.kind == CondKind::while_loop) {
    const Token opener = c.opener;
    frames_.back().pos = c.resume_pos;
    if (!condition(opener).value_or(false)) {
      conds_.pop_back();
      Token stop;
      skip_conditional(opener, {}, &stop);
    }
    return;
  }
  // #for: the variable takes one more step and the loop goes round while it is within the end.
  Slot s = lookup(c.var);
  const double cur = (s && std::holds_alternative<double>(s->data)) ? std::get<double>(s->data) : c.end;
  const double nv = cur + c.step;
  declare(c.var, Value{nv, t.loc}, false, t);
  if ((c.step > 0 && nv <= c.end + 1e-12) || (c.step < 0 && nv >= c.end - 1e-12)) {
    frames_.back().pos = c.resume_pos;
  } else {
    conds_.pop_back();
  }
}

// macro = "#macro" IDENT "(" [ param { "," param } ] ")" body "#end" ;  param = [ "optional" ] IDENT ;
void Parser::directive_macro(const Token& t) {
  PToken name = name_token();
  if (name.tok.kind != TokenKind::identifier)
    fail(name.tok, "expected the macro name after '#macro', found " + describe(name.tok));
  auto m = std::make_shared<MacroDef>();
  m->name = std::string(name.tok.text);
  m->loc = name.tok.loc;
  PToken open = name_token();
  if (!is_text(open, "(")) fail(open.tok, "expected '(' after the macro name, found " + describe(open.tok));
  for (;;) {
    PToken p = name_token();
    if (is_text(p, ")")) break;
    // POV-Ray 3.7.1: 'optional NAME' may be left out by a call; 'optional' alone is a name.
    bool optional = false;
    if (p.tok.kind == TokenKind::identifier && same_text(p.tok.text, "optional")) {
      PToken after = name_token();
      if (after.tok.kind == TokenKind::identifier) {
        p = after;
        optional = true;
      } else {
        unget(after);
      }
    }
    if (p.tok.kind != TokenKind::identifier)
      fail(p.tok, "expected a parameter name in '#macro " + m->name + "', found " + describe(p.tok));
    m->params.emplace_back(p.tok.text);
    m->optional.push_back(optional);
    PToken sep = name_token();
    if (is_text(sep, ")")) break;
    if (!is_text(sep, ",")) fail(sep.tok, "expected ',' or ')' in the parameters of '" + m->name + "'");
  }
  m->file = frames_.back().file;
  m->body_begin = frames_.back().pos;
  Token stop;
  skip_conditional(t, {}, &stop);
  m->body_end = stop.loc.offset;
  declare(m->name, Value{std::shared_ptr<const MacroDef>(m), name.tok.loc}, false, name.tok);
}

// include = "#include" string ;  the file is read in a frame and a #local scope of its own.
void Parser::directive_include(const Token& t) {
  const size_t held = held_frame_;
  held_frame_ = frames_.size();
  std::string name;
  try {
    name = parse_string();
  } catch (...) {
    held_frame_ = held;
    throw;
  }
  held_frame_ = held;
  // The string expression looked one token past its end; give that token back to this file so
  // it is read after the included file (at the file's end that is its end, not yet consumed).
  if (!pushback_.empty()) {
    Frame& f = frames_.back();
    for (const PToken& p : pushback_) {
      if (p.tok.loc.file != f.file) fail(t, "'#include' must be followed by a new statement or directive");
      if (p.tok.kind == TokenKind::symbol && same_text(p.tok.text, "{")) brace_depth_--;
      if (p.tok.kind == TokenKind::symbol && same_text(p.tok.text, "}")) brace_depth_++;
    }
    if (pushback_.back().tok.kind != TokenKind::end_of_file) f.pos = lex_pos_of(pushback_.back().tok);
    pushback_.clear();
  }
  const std::string path = resolve_include(name, t);
  check_include_cycle(path, t);
  const int id = open_file(path, t.loc);
  if (id == kNoFile) fail(t, "cannot read include file '" + path + "'");
  Frame f;
  f.kind = FrameKind::file;
  f.file = id;
  f.text = sources_.file(id).text;
  f.end = static_cast<uint32_t>(f.text.size());
  f.call_loc = t.loc;
  push_frame(f, Scope{}, t);
}

void Parser::check_include_cycle(const std::string& path, const Token& at) {
  // A file may not include itself while it is open: without a guard that never ends, and POV-Ray
  // would only stop at its include depth after the same file was read 64 times.
  std::error_code ec;
  const fs::path key = fs::weakly_canonical(fs::absolute(path, ec), ec);
  std::vector<std::string> chain;
  bool cycle = false;
  for (const Frame& f : frames_) {
    if (f.kind != FrameKind::file || f.file == kNoFile) continue;
    const std::string& open = sources_.file(f.file).name;
    if (!cycle) cycle = fs::weakly_canonical(fs::absolute(open, ec), ec) == key;
    if (cycle) chain.push_back(open);
  }
  if (!cycle) return;
  std::string names;
  for (const std::string& n : chain) names += "'" + n + "' -> ";
  stop_at_limit(at, "include cycle: " + names + "'" + path + "' (a file may not include itself while it is open)");
}

// version = "#version" float [ ";" ] ;
void Parser::directive_version(const Token&) {
  set_version(parse_float());
  accept_symbol(";");
}

// message = ( "#debug" | "#warning" | "#error" ) string ;
void Parser::directive_message(const Token& t) {
  const std::string_view d = directive_name(t);
  const std::string text = parse_string();
  if (same_text(d, "debug")) {
    messages_ += text;
  } else if (same_text(d, "warning")) {
    warn(t, text);
  } else {
    error(t, "#error: " + text);
    throw ParseStop{};
  }
}

// render = ( "#render" | "#statistics" ) string ;  printed like #debug.
void Parser::directive_render(const Token&) { messages_ += parse_string(); }

// default = "#default" default_block ;
void Parser::directive_default(const Token&) { parse_default_block(); }

namespace {

// One value of a data file: a float (with its sign), a vector <a, b, ...> or a string, as POV-Ray's
// #write writes them; nothing at the end of the file. Numbers only inside vectors, no expressions.
std::optional<Value> read_data_value(Parser& p, const SourceFile& file, int id, LexPos& pos, const Token& at) {
  auto number = [&](Token t) {
    double sign = 1.0;
    if (t.kind == TokenKind::symbol && (same_text(t.text, "-") || same_text(t.text, "+"))) {
      if (same_text(t.text, "-")) sign = -1.0;
      t = lex_next(file.text, id, pos);
    }
    if (t.kind != TokenKind::number)
      p.fail(at, "'#read' expected a number in '" + file.name + "' at " + std::to_string(t.loc.line) + ":" +
                     std::to_string(t.loc.col) + ", found " + p.describe(t));
    return sign * t.number;
  };
  Token t = lex_next(file.text, id, pos);
  if (t.kind == TokenKind::symbol && same_text(t.text, ",")) t = lex_next(file.text, id, pos);
  if (t.kind == TokenKind::end_of_file) return std::nullopt;
  if (t.kind == TokenKind::string) return Value{decode_string(t.text), at.loc};
  if (t.kind == TokenKind::symbol && same_text(t.text, "<")) {
    VecValue v;
    v.size = 0;
    for (;;) {
      if (v.size == 5) p.fail(at, "'#read' found a vector of more than 5 components in '" + file.name + "'");
      v.c[v.size++] = number(lex_next(file.text, id, pos));
      Token sep = lex_next(file.text, id, pos);
      if (sep.kind == TokenKind::symbol && same_text(sep.text, ">")) break;
      if (sep.kind != TokenKind::symbol || !same_text(sep.text, ","))
        p.fail(at, "'#read' expected ',' or '>' in a vector in '" + file.name + "' at " + std::to_string(sep.loc.line) +
                       ":" + std::to_string(sep.loc.col) + ", found " + p.describe(sep));
    }
    if (v.size < 2) p.fail(at, "'#read' found a vector of fewer than 2 components in '" + file.name + "'");
    return Value{v, at.loc};
  }
  return Value{number(t), at.loc};
}

}  // namespace

std::string write_format(const Value& v) {
  char buf[64];
  if (const auto* f = std::get_if<double>(&v.data)) {
    std::snprintf(buf, sizeof buf, "%g", *f);
    return buf;
  }
  if (const auto* s = std::get_if<std::string>(&v.data)) return *s;
  const auto* vec = std::get_if<VecValue>(&v.data);
  if (!vec || vec->color || vec->size < 2) return "";
  std::string out = "<";
  for (int i = 0; i < vec->size; i++) {
    std::snprintf(buf, sizeof buf, i ? ",%g" : "%g", vec->c[i]);
    out += buf;
  }
  return out + "> ";
}

namespace {

// The data file a '#read', '#write' or '#fclose' names, or a failure saying what it is instead.
std::shared_ptr<DataFile> opened_file(Parser& p, const PToken& name, std::string_view directive) {
  Slot slot = name.tok.kind == TokenKind::identifier ? p.lookup(name.tok) : Slot();
  auto* fp = slot ? std::get_if<std::shared_ptr<DataFile>>(&slot->data) : nullptr;
  if (fp) return *fp;
  p.fail(name.tok, "expected a file opened by '#fopen' after '#" + std::string(directive) + "', found " +
                       (slot ? std::string("a ") + type_name(*slot) : p.describe(name.tok)));
}

}  // namespace

// fopen = "#fopen" IDENT string ( "read" | "write" | "append" ) ;
void Parser::directive_fopen(const Token& t) {
  PToken name = name_token();
  if (name.tok.kind != TokenKind::identifier)
    fail(name.tok, "expected a file identifier after '#fopen', found " + describe(name.tok));
  const Token name_at = peek().tok;
  const std::string file_name = parse_string();
  PToken mode = next();
  auto f = std::make_shared<DataFile>();
  if (is_text(mode, "write") || is_text(mode, "append")) {
    // As POV-Ray opens it: relative to the current folder. Confined to the folders the renderer
    // allows (the current one and the output folder), decided by the name before any disk access.
    if (!write_allowed(file_name))
      fail(name_at, "'#fopen' may not write '" + file_name +
                        "': scenes write only below the current folder and the output image's folder");
    const bool append = is_text(mode, "append");
    int index = written_index(file_name);
    if (index < 0) {
      index = static_cast<int>(written_.size());
      WrittenFile w;
      w.path = file_name;
      // 'append' keeps what the file held; a file that cannot be read starts empty, as in POV-Ray.
      if (append) w.text = read_file(file_name).value_or("");
      written_.push_back(std::move(w));
    } else if (!append) {
      written_[index].text.clear();
    }
    f->output = index;
    declare(std::string(name.tok.text), Value{f, name.tok.loc}, false, name.tok);
    return;
  }
  if (!is_text(mode, "read"))
    fail(mode.tok, "expected 'read', 'write' or 'append' after the file name of '#fopen', found " + describe(mode.tok));
  const std::string path = resolve_include(file_name, t, "data file");
  const int id = open_file(path, t.loc);
  if (id == kNoFile) fail(t, "cannot read data file '" + path + "'");
  f->file = id;
  declare(std::string(name.tok.text), Value{f, name.tok.loc}, false, name.tok);
}

// read = "#read" "(" IDENT "," IDENT { "," IDENT } ")" ;  at the end of the data the file closes itself.
void Parser::directive_read(const Token&) {
  expect_symbol("(", "after '#read'");
  const PToken name = name_token();
  const std::shared_ptr<DataFile> file = opened_file(*this, name, "read");
  if (file->output >= 0)
    fail(name.tok, "cannot '#read' from '" + std::string(name.tok.text) + "': it is open for writing");
  const SourceFile& src = sources_.file(file->file);
  for (;;) {
    expect_symbol(",", "between the arguments of '#read'");
    PToken var = name_token();
    if (var.tok.kind != TokenKind::identifier)
      fail(var.tok, "expected an identifier to read into, found " + describe(var.tok));
    std::optional<Value> v = read_data_value(*this, src, file->file, file->pos, var.tok);
    if (v) declare(std::string(var.tok.text), std::move(*v), false, var.tok);
    if (accept_symbol(")")) break;
  }
  // At the end of the data (a trailing ',' aside), the file closes itself, as in POV-Ray: it is no
  // longer defined, which ends '#while (defined(F))' loops.
  LexPos probe = file->pos;
  Token rest = lex_next(src.text, file->file, probe);
  if (rest.kind == TokenKind::symbol && same_text(rest.text, ",")) rest = lex_next(src.text, file->file, probe);
  if (rest.kind == TokenKind::end_of_file) undeclare(name.tok.text);
}

// fclose = "#fclose" IDENT ;
// A name no longer declared is accepted, as POV-Ray accepts it: '#read' closes a file at the end
// of its data, and scenes still '#fclose' it (language/fileio/fileio.pov).
void Parser::directive_fclose(const Token&) {
  const PToken name = name_token();
  if (name.tok.kind == TokenKind::identifier && !lookup(name.tok)) return;
  opened_file(*this, name, "fclose");
  undeclare(name.tok.text);
}

// write = "#write" "(" IDENT [ "," ] { ( string | float | vector ) [ "," ] } ")" ;
// Floats as C's "%g", vectors of 2 to 5 components as "<%g,...,%g> " (with the space), strings as
// they are: the formats POV-Ray 3.7 writes (tests/lang/write_format_test.cpp checks them).
void Parser::directive_write(const Token&) {
  expect_symbol("(", "after '#write'");
  const PToken name = name_token();
  const std::shared_ptr<DataFile> file = opened_file(*this, name, "write");
  if (file->output < 0)
    fail(name.tok, "cannot '#write' to '" + std::string(name.tok.text) + "': it is open for reading only");
  accept_symbol(",");
  std::string text;
  while (!accept_symbol(")")) {
    const PToken at = peek();
    // A string is one term, as POV-Ray reads it: '"|" -1' writes "|" then -1.
    static constexpr std::string_view kStringFunctions[] = {"concat", "str", "chr", "substr", "vstr",
                                                            "strupr", "strlwr", "datetime"};
    bool string_term = at.tok.kind == TokenKind::string ||
                       (at.tok.kind == TokenKind::identifier && at.sym && std::holds_alternative<std::string>(at.sym->data));
    for (std::string_view f : kStringFunctions) string_term = string_term || (at.tok.kind == TokenKind::keyword && is_text(at, f));
    const Value v = string_term ? ExprParser(*this).postfix() : parse_rvalue();
    const std::string piece = write_format(v);
    if (piece.empty() && !std::holds_alternative<std::string>(v.data))
      fail(at.tok, std::string("'#write' writes strings, floats and vectors, found a ") + type_name(v));
    text += piece;
    accept_symbol(",");
  }
  written_[file->output].text += text;
}

// default_block = "{" { texture | pigment | finish | normal } "}" ;  (#default and old 'default')
void Parser::parse_default_block() {
  PToken open = next();
  if (!is_text(open, "{")) fail(open.tok, "expected '{' after '#default', found " + describe(open.tok));
  for (;;) {
    PToken k = next();
    if (is_text(k, "}")) break;
    auto tex = std::make_shared<TextureValue>(*default_texture_);
    if (is_text(k, "texture")) {
      auto nt = parse_texture(k);
      tex = std::make_shared<TextureValue>(*nt);
    } else if (is_text(k, "pigment")) {
      auto pg = parse_pigment(k);
      tex->layers.front().pigment = pg->pigment;
      if (pg->unsupported) tex->unsupported = pg->unsupported;
    } else if (is_text(k, "finish")) {
      tex->layers.front().finish = parse_finish(k, tex->layers.front().finish);
    } else if (is_text(k, "normal")) {
      NormalValue n = parse_normal(k, tex->layers.front().normal.get());
      if (n.unsupported) tex->unsupported = n.unsupported;
      default_bump_size_ = n.normal.amount;
      tex->layers.front().normal = n.has_normal ? std::make_shared<const NormalDesc>(n.normal) : nullptr;
    } else {
      fail(k.tok, "expected texture, pigment, finish or normal in '#default', found " + describe(k.tok));
    }
    default_texture_ = tex;
  }
}

// macro_call = IDENT "(" [ arg { "," arg } ] ")" ;  a lone identifier argument is passed by reference.
void Parser::invoke_macro(const PToken& t, const MacroDef& m) {
  PToken open = next();
  if (!is_text(open, "("))
    fail(open.tok, "expected '(' to call macro '" + m.name + "', found " + describe(open.tok),
         {{m.loc, "'" + m.name + "' declared here"}});
  Scope args;
  size_t i = 0;
  if (!accept_symbol(")")) {
    for (;;) {
      PToken first = peek();
      // An optional parameter left empty ("M(1, )", "M(1, , 3)") stays undefined in the body.
      if (i < m.params.size() && m.optional[i] && (is_text(first, ",") || is_text(first, ")"))) {
        i++;
        if (accept_symbol(")")) break;
        next();  // the ','
        if (i == m.params.size() && at_symbol(")")) {
          next();
          break;
        }
        continue;
      }
      if (i >= m.params.size())
        fail(first.tok, "too many arguments to macro '" + m.name + "' (it takes " + std::to_string(m.params.size()) + ")",
             {{m.loc, "'" + m.name + "' declared here"}});
      // A lone identifier is passed by reference: the macro may assign to it.
      bool by_ref = false;
      if (first.tok.kind == TokenKind::identifier && first.sym) {
        PToken id = next();
        PToken after = peek();
        if (is_text(after, ",") || is_text(after, ")")) {
          args[m.params[i]] = id.sym;
          by_ref = true;
        } else {
          unget(id);
        }
      }
      if (!by_ref) {
        Value v = parse_rvalue();
        args[m.params[i]] = Slot(std::move(v));
      }
      i++;
      PToken sep = next();
      if (is_text(sep, ")")) break;
      if (is_text(sep, ",")) continue;
      // POV-Ray's commas between arguments are optional: "M(Obj -y)" passes two.
      if (i < m.params.size() && sep.tok.kind != TokenKind::end_of_file && !is_text(sep, "}") && !is_text(sep, ";")) {
        unget(sep);
        continue;
      }
      fail(sep.tok, "expected ',' or ')' in the call of macro '" + m.name + "', found " + describe(sep.tok));
    }
  }
  const size_t given = i;
  while (i < m.params.size() && m.optional[i]) i++;  // optional parameters left out at the end
  if (i < m.params.size()) {
    size_t required = m.params.size();
    while (required > 0 && m.optional[required - 1]) required--;
    std::string takes = required == m.params.size()
                            ? std::to_string(required)
                            : std::to_string(required) + " to " + std::to_string(m.params.size());
    fail(t.tok, "macro '" + m.name + "' takes " + takes + " argument(s), " + std::to_string(given) + " given",
         {{m.loc, "'" + m.name + "' declared here"}});
  }
  if (!pushback_.empty()) fail(t.tok, "internal: lookahead across a macro call");
  push_frame(body_frame(FrameKind::macro, m.file, m.body_begin, m.body_end, t.tok.loc, m.name), std::move(args), t.tok);
}

Frame Parser::body_frame(FrameKind kind, int file, LexPos begin, uint32_t end, SourceLoc call,
                         std::string name) const {
  Frame f;
  f.kind = kind;
  f.file = file;
  f.text = sources_.file(file).text;
  f.pos = begin;
  f.end = end;
  f.scope_depth = scopes_.size();
  f.cond_depth = conds_.size();
  f.call_loc = call;
  f.macro_name = std::move(name);
  return f;
}

}  // namespace solidray

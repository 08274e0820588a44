// The directives: #declare/#local/#undef, #if/#ifdef/#ifndef/#else/#elseif, #while, #for, #switch,
// #macro and macro calls, #include, #version, #default, #debug/#warning/#error.
#include "lang/parser_impl.h"

#include <cmath>
#include <filesystem>

namespace solidray {

namespace {

bool opens_block(std::string_view d) {
  return same_text(d, "if") || same_text(d, "ifdef") || same_text(d, "ifndef") || same_text(d, "while") || same_text(d, "for") || same_text(d, "switch") || same_text(d, "macro");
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

namespace {

// Reads '(' cond ')' for #if/#elseif/#while.
bool parse_condition(Parser& p, const Token& directive) {
  p.expect_symbol("(", {"after '#", directive_name(directive), "'"});
  double v = p.parse_float();
  p.expect_symbol(")", {"to close the condition of '#", directive_name(directive), "'"});
  return std::fabs(v) > 1e-10;
}

}  // namespace

void Parser::handle_directive(const Token& t) {
  const std::string_view d = directive_name(t);
  Token stop;
  if (d.empty()) {
    warn(t, "'#' without a directive name is ignored");
    return;
  }
  if (same_text(d, "declare") || same_text(d, "local")) {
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
    Value v = parse_rvalue();
    v.loc = name.tok.loc;
    if (!index.empty()) {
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
    } else {
      declare(id, std::move(v), same_text(d, "local"), name.tok);
    }
    accept_symbol(";");
    return;
  }
  if (same_text(d, "undef")) {
    PToken name = name_token();
    for (auto it = scopes_.rbegin(); it != scopes_.rend(); ++it) {
      if (it->erase(std::string(name.tok.text))) break;
    }
    symbols_changed();
    return;
  }
  if (same_text(d, "if")) {
    if (parse_condition(*this, t)) {
      conds_.push_back(make_cond(CondKind::if_true, t, frames_.size()));
      return;
    }
    for (;;) {
      skip_conditional(t, {"else", "elseif"}, &stop);
      std::string_view s = directive_name(stop);
      if (same_text(s, "end")) return;
      if (same_text(s, "else")) {
        conds_.push_back(make_cond(CondKind::if_true, t, frames_.size()));
        return;
      }
      if (parse_condition(*this, stop)) {
        conds_.push_back(make_cond(CondKind::if_true, t, frames_.size()));
        return;
      }
    }
  }
  if (same_text(d, "ifdef") || same_text(d, "ifndef")) {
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
    bool run = (same_text(d, "ifdef")) == defined;
    if (run) {
      conds_.push_back(make_cond(CondKind::if_true, t, frames_.size()));
      return;
    }
    skip_conditional(t, {"else"}, &stop);
    if (directive_name(stop) == "else") conds_.push_back(make_cond(CondKind::if_true, t, frames_.size()));
    return;
  }
  if (same_text(d, "else") || same_text(d, "elseif")) {
    if (!conds_.empty() && conds_.back().kind == CondKind::if_true) {
      // The taken branch ended: skip the rest of the #if.
      Token opener = conds_.back().opener;
      conds_.pop_back();  // first, so a missing '#end' is reported once
      skip_conditional(opener, {}, &stop);
      return;
    }
    if (!conds_.empty() && conds_.back().kind == CondKind::switch_run && same_text(d, "else")) return;
    fail(t, "'#" + std::string(d) + "' without a matching '#if'");
  }
  if (same_text(d, "while")) {
    LexPos cond_pos = frames_.back().pos;
    if (parse_condition(*this, t)) {
      Cond c = make_cond(CondKind::while_loop, t, frames_.size());
      c.resume_pos = cond_pos;
      conds_.push_back(c);
      return;
    }
    skip_conditional(t, {}, &stop);
    return;
  }
  if (same_text(d, "for")) {
    expect_symbol("(", "after '#for'");
    PToken name = name_token();
    if (name.tok.kind != TokenKind::identifier)
      fail(name.tok, "expected the loop variable after '#for (', found " + describe(name.tok));
    expect_symbol(",", "after the loop variable");
    double start = parse_float();
    expect_symbol(",", "after the start value of '#for'");
    double end = parse_float();
    double step = 1.0;
    if (accept_symbol(",")) step = parse_float();
    expect_symbol(")", "to close '#for ('");
    if (step == 0.0) fail(t, "'#for' step must not be 0");
    declare(std::string(name.tok.text), Value{start, name.tok.loc}, false, name.tok);
    if ((step > 0 && start > end) || (step < 0 && start < end)) {
      skip_conditional(t, {}, &stop);
      return;
    }
    Cond c = make_cond(CondKind::for_loop, t, frames_.size());
    c.resume_pos = frames_.back().pos;
    c.var = std::string(name.tok.text);
    c.end = end;
    c.step = step;
    conds_.push_back(c);
    return;
  }
  if (same_text(d, "switch")) {
    expect_symbol("(", "after '#switch'");
    double v = parse_float();
    expect_symbol(")", "to close the value of '#switch'");
    Cond c = make_cond(CondKind::switch_skip, t, frames_.size());
    c.switch_value = v;
    conds_.push_back(c);
    // Find the first clause that matches.
    for (;;) {
      skip_conditional(t, {"case", "range", "else"}, &stop);
      std::string_view s = directive_name(stop);
      if (same_text(s, "end")) {
        conds_.pop_back();
        return;
      }
      if (same_text(s, "else")) {
        conds_.back().kind = CondKind::switch_run;
        return;
      }
      expect_symbol("(", {"after '#", s, "'"});
      bool match;
      if (same_text(s, "case")) {
        match = std::fabs(parse_float() - v) < 1e-10;
      } else {
        double lo = parse_float();
        expect_symbol(",", "between the bounds of '#range'");
        double hi = parse_float();
        match = v >= lo && v <= hi;
      }
      expect_symbol(")", {"to close '#", s, " ('"});
      if (match) {
        conds_.back().kind = CondKind::switch_run;
        return;
      }
    }
  }
  if (same_text(d, "case") || same_text(d, "range")) {
    // Reached while running a clause: POV-Ray falls through into the next clause.
    if (conds_.empty() || conds_.back().kind != CondKind::switch_run)
      fail(t, "'#" + std::string(d) + "' outside '#switch'");
    expect_symbol("(", {"after '#", d, "'"});
    parse_float();
    if (same_text(d, "range")) {
      expect_symbol(",", "between the bounds of '#range'");
      parse_float();
    }
    expect_symbol(")", {"to close '#", d, " ('"});
    return;
  }
  if (same_text(d, "break")) {
    // Leave the innermost #switch (skipping out of any #if inside it).
    size_t i = conds_.size();
    while (i > 0 && conds_[i - 1].kind == CondKind::if_true) i--;
    if (i == 0 || conds_[i - 1].kind != CondKind::switch_run) fail(t, "'#break' outside '#switch'");
    size_t extra = conds_.size() - i;
    for (size_t k = 0; k <= extra; k++) skip_conditional(t, {}, &stop);
    conds_.resize(i - 1);
    return;
  }
  if (same_text(d, "end")) {
    if (conds_.empty() || conds_.back().frame_depth != frames_.size())
      fail(t, "'#end' without an open '#if', '#while', '#for', '#switch' or '#macro'");
    Cond& c = conds_.back();
    if (c.kind == CondKind::while_loop) {
      if (++loop_iterations_ > limits_.max_loop_iterations) {
        error(t, "loop limit of " + std::to_string(limits_.max_loop_iterations) + " iterations reached");
        throw ParseStop{};
      }
      Token opener = c.opener;
      frames_.back().pos = c.resume_pos;
      if (!parse_condition(*this, opener)) {
        conds_.pop_back();
        skip_conditional(opener, {}, &stop);
      }
      return;
    }
    if (c.kind == CondKind::for_loop) {
      if (++loop_iterations_ > limits_.max_loop_iterations) {
        error(t, "loop limit of " + std::to_string(limits_.max_loop_iterations) + " iterations reached");
        throw ParseStop{};
      }
      Slot s = lookup(c.var);
      double cur = (s && std::holds_alternative<double>(s->data)) ? std::get<double>(s->data) : c.end;
      double nv = cur + c.step;
      if ((c.step > 0 && nv <= c.end + 1e-12) || (c.step < 0 && nv >= c.end - 1e-12)) {
        declare(c.var, Value{nv, t.loc}, false, t);
        frames_.back().pos = c.resume_pos;
      } else {
        declare(c.var, Value{nv, t.loc}, false, t);
        conds_.pop_back();
      }
      return;
    }
    conds_.pop_back();
    return;
  }
  if (same_text(d, "macro")) {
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
    skip_conditional(t, {}, &stop);
    m->body_end = stop.loc.offset;
    declare(m->name, Value{std::shared_ptr<const MacroDef>(m), name.tok.loc}, false, name.tok);
    return;
  }
  if (same_text(d, "include")) {
    std::string name = parse_string();
    // The string expression looked one token past its end; give that token back to this file so
    // it is read after the included file.
    if (!pushback_.empty()) {
      Frame& f = frames_.back();
      for (const PToken& p : pushback_) {
        if (p.tok.loc.file != f.file)
          fail(t, "'#include' must be followed by a new statement or directive");
        if (p.tok.kind == TokenKind::symbol && same_text(p.tok.text, "{")) brace_depth_--;
        if (p.tok.kind == TokenKind::symbol && same_text(p.tok.text, "}")) brace_depth_++;
      }
      f.pos = lex_pos_of(pushback_.back().tok);  // the earliest token looked at
      pushback_.clear();
    }
    if (include_depth_ + 1 > limits_.max_include_depth) {
      error(t, "include depth limit of " + std::to_string(limits_.max_include_depth) + " reached");
      throw ParseStop{};
    }
    std::string path = resolve_include(name, t);
    int id = open_file(path, t.loc);
    if (id == kNoFile) fail(t, "cannot read include file '" + path + "'");
    Frame f;
    f.kind = FrameKind::file;
    f.file = id;
    f.text = sources_.file(id).text;
    f.end = static_cast<uint32_t>(f.text.size());
    f.scope_depth = scopes_.size();
    f.cond_depth = conds_.size();
    f.call_loc = t.loc;
    scopes_.emplace_back();
    symbols_changed();
    include_depth_++;
    frames_.push_back(f);
    return;
  }
  if (same_text(d, "version")) {
    double v = parse_float();
    set_version(v);
    accept_symbol(";");
    return;
  }
  if (same_text(d, "debug") || same_text(d, "warning") || same_text(d, "error")) {
    std::string text = parse_string();
    if (same_text(d, "debug")) {
      messages_ += text;
    } else if (same_text(d, "warning")) {
      warn(t, text);
    } else {
      error(t, "#error: " + text);
      throw ParseStop{};
    }
    return;
  }
  if (same_text(d, "default")) {
    parse_default_block();
    return;
  }
  if (same_text(d, "fopen") || same_text(d, "fclose") || same_text(d, "read") || same_text(d, "write")) {
    handle_file_directive(t, d);
    return;
  }
  if (same_text(d, "render") || same_text(d, "statistics")) {
    std::string text = parse_string();
    messages_ += text;
    return;
  }
  std::vector<std::string_view> names = all_directives();
  std::string guess = closest_match(d, names);
  fail(t, "unknown directive '#" + std::string(d) + "'" + (guess.empty() ? "" : "; did you mean '#" + guess + "'?"));
}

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

// file_directive = "#fopen" IDENT string "read" | "#read" "(" IDENT "," IDENT { "," IDENT } ")"
//                | "#fclose" IDENT ;  (scenes never write: "write", "append" and #write are refused)
void Parser::handle_file_directive(const Token& t, std::string_view d) {
  if (same_text(d, "write"))
    fail(t, "'#write' is not supported by solidray: scenes cannot write files");
  if (same_text(d, "fopen")) {
    PToken name = name_token();
    if (name.tok.kind != TokenKind::identifier)
      fail(name.tok, "expected a file identifier after '#fopen', found " + describe(name.tok));
    std::string file_name = parse_string();
    PToken mode = next();
    if (is_text(mode, "write") || is_text(mode, "append"))
      fail(mode.tok, "'#fopen ... " + std::string(mode.tok.text) + "' is not supported by solidray: scenes cannot write files");
    if (!is_text(mode, "read"))
      fail(mode.tok, "expected 'read' after the file name of '#fopen', found " + describe(mode.tok));
    std::string path = resolve_include(file_name, t, "data file");
    int id = open_file(path, t.loc);
    if (id == kNoFile) fail(t, "cannot read data file '" + path + "'");
    auto f = std::make_shared<ReadFile>();
    f->file = id;
    declare(std::string(name.tok.text), Value{f, name.tok.loc}, false, name.tok);
    return;
  }
  if (same_text(d, "read")) {
    expect_symbol("(", "after '#read'");
  }
  PToken name = name_token();
  Slot slot = name.tok.kind == TokenKind::identifier ? lookup(name.tok) : Slot();
  auto* fp = slot ? std::get_if<std::shared_ptr<ReadFile>>(&slot->data) : nullptr;
  if (!fp) {
    fail(name.tok, "expected a file opened by '#fopen' after '#" + std::string(d) + "', found " +
                       (slot ? std::string("a ") + type_name(*slot) : describe(name.tok)));
  }
  auto close = [&] {
    // A closed (or exhausted) file is no longer defined, which ends '#while (defined(F))' loops.
    for (size_t i = scopes_.size(); i-- > 0;)
      if (scopes_[i].erase(std::string(name.tok.text))) break;
    symbols_changed();
  };
  if (same_text(d, "fclose")) {
    close();
    return;
  }
  std::shared_ptr<ReadFile> file = *fp;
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
  // At the end of the data (a trailing ',' aside), the file closes itself, as in POV-Ray.
  LexPos probe = file->pos;
  Token rest = lex_next(src.text, file->file, probe);
  if (rest.kind == TokenKind::symbol && same_text(rest.text, ",")) rest = lex_next(src.text, file->file, probe);
  if (rest.kind == TokenKind::end_of_file) close();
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
      tex->layers.front().normal = n.has_normal ? std::make_shared<const NormalDesc>(n.normal) : nullptr;
    } else {
      fail(k.tok, "expected texture, pigment, finish or normal in '#default', found " + describe(k.tok));
    }
    default_texture_ = tex;
  }
}

void Parser::invoke_macro(const PToken& t, const MacroDef& m) {
  if (macro_depth_ + 1 > limits_.max_macro_depth) {
    error(t.tok, "macro recursion limit of " + std::to_string(limits_.max_macro_depth) + " nested calls reached in '" +
                     m.name + "'");
    throw ParseStop{};
  }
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
      if (!is_text(sep, ","))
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
  Frame f = body_frame(FrameKind::macro, m.file, m.body_begin, m.body_end, t.tok.loc, m.name);
  scopes_.push_back(std::move(args));
  symbols_changed();
  macro_depth_++;
  frames_.push_back(f);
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

// Token layer of the interpreter: frames (files, macro and function bodies) and nesting limits,
// lookahead, the symbol table, diagnostics (unsupported features among them) and error recovery.
// Directives (directives.cpp) run here, between any two tokens the grammar asks for.
#include "lang/expressions.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <sstream>

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define SOLIDRAY_SANITIZER_HEAP 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SOLIDRAY_SANITIZER_HEAP 1
#endif
#ifdef SOLIDRAY_SANITIZER_HEAP
// The sanitizers' runtime (GCC's and clang's) has it; only clang ships its header.
extern "C" size_t __sanitizer_get_current_allocated_bytes();
#else
#include <malloc.h>
#endif

namespace solidray {

namespace fs = std::filesystem;

Parser::Parser(SourceManager& sources, DiagnosticSink& sink, const ParseOptions& options, std::string main_dir)
    : sources_(sources), sink_(sink), options_(options), limits_(options.limits), main_dir_(std::move(main_dir)) {
  scopes_.emplace_back();  // the global table
  symbols_changed();
  default_texture_ = std::make_shared<TextureValue>();
}

// ---------------------------------------------------------------- diagnostics

std::string Parser::describe(const Token& t) const {
  // A long token (a string of a megabyte) is named by its start.
  constexpr size_t kLongest = 60;
  const std::string text = t.text.size() <= kLongest ? std::string(t.text) : std::string(t.text.substr(0, kLongest)) + "...";
  switch (t.kind) {
    case TokenKind::end_of_file: return "end of file";
    case TokenKind::number: return "number '" + text + "'";
    case TokenKind::string: return "string " + text;
    default: return "'" + text + "'";
  }
}

std::string Parser::where(const SourceLoc& loc) const { return sources_.describe(loc, false); }

std::vector<DiagnosticNote> Parser::macro_chain() const {
  // The innermost calls and the outermost one; a deep recursion in between is one line.
  constexpr size_t kInner = 8;
  std::vector<DiagnosticNote> notes;
  size_t calls = 0, left_out = 0;
  for (auto it = frames_.rbegin(); it != frames_.rend(); ++it) {
    if (it->kind == FrameKind::file) continue;
    const bool outermost = std::none_of(it + 1, frames_.rend(), [](const Frame& f) { return f.kind != FrameKind::file; });
    if (++calls > kInner && !outermost) {
      left_out++;
      continue;
    }
    if (left_out > 0)
      notes.push_back({{}, "... " + std::to_string(left_out) + " more nested calls not shown"});
    left_out = 0;
    const char* kind = it->kind == FrameKind::macro ? "macro" : "function";
    notes.push_back({it->call_loc, std::string("in ") + kind + " '" + it->macro_name + "' called here"});
  }
  return notes;
}

void Parser::error(const Token& at, const std::string& message, std::vector<DiagnosticNote> notes) {
  if (panic_) return;  // cascades of the first error are muted until resynchronisation
  for (auto& n : macro_chain()) notes.push_back(n);
  sink_.report({.severity = Severity::error, .begin = at.loc, .end = token_end(at), .message = message,
                .notes = std::move(notes)});
  panic_ = true;
  if (++errors_ >= limits_.max_errors) {
    note("too many errors; parsing stopped");
    throw ParseStop{};
  }
}

void Parser::warn_once(const Token& at, const std::string& message) {
  if (warned_.emplace(at.loc.file, at.loc.offset, message).second) warn(at, message);
}

bool Parser::want_suggestion() {
  // Muted messages need none, and a scene that misspells a name in a loop would search again and
  // again (each search compares with every visible name).
  return !panic_ && ++suggestions_ <= limits_.max_suggestions;
}

void Parser::note(const std::string& message) { sink_.report({.severity = Severity::note, .message = message}); }

void Parser::stop_at_limit(const Token& at, const std::string& message) {
  panic_ = false;  // a limit reached while skipping after an error is still reported
  error(at, message);
  throw ParseStop{};
}

void Parser::fail(const Token& at, const std::string& message, std::vector<DiagnosticNote> notes) {
  error(at, message, std::move(notes));
  throw ParseAbort{};
}

void Parser::warn(const Token& at, const std::string& message) {
  // Warnings about POV-Ray's own include files are noise for the scene author.
  if (is_valid(at.loc) && sources_.file(at.loc.file).name.rfind("/usr/share/povray-3.7/include/", 0) == 0) return;
  sink_.report({.severity = Severity::warning, .begin = at.loc, .end = token_end(at), .message = message,
                .notes = macro_chain()});
}

// ---------------------------------------------------------------- parse work and memory

namespace {

// Bytes of heap in use by this process (the sanitizers' allocators keep their own count).
size_t heap_in_use() {
#ifdef SOLIDRAY_SANITIZER_HEAP
  return __sanitizer_get_current_allocated_bytes();
#else
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
#endif
}

// How often (in tokens) count_token looks at the heap: rarely enough to cost nothing.
constexpr long long kMemoryCheckEvery = 1 << 18;

std::string megabytes(size_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MB"; }

}  // namespace

std::string format_count(double n) {
  if (std::isnan(n)) return "nan";
  if (std::fabs(n) < 1e15) return std::to_string(static_cast<long long>(n));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", n);
  return buf;
}

void Parser::work_check(const Token& at) {
  if (tokens_ == 1) heap_at_start_ = heap_in_use();
  if (tokens_ > limits_.max_tokens)
    stop_at_limit(at, "parse work limit of " + std::to_string(limits_.max_tokens) +
                          " tokens reached (loops and macros count every token they read again); "
                          "the scene never ends or needs a higher limit");
  check_memory(at, 0, nullptr);
  next_work_check_ = std::min(limits_.max_tokens + 1, tokens_ + kMemoryCheckEvery);
}

void Parser::check_memory(const Token& at, size_t bytes, const char* what) {
  const size_t heap = heap_in_use();
  const size_t used = heap > heap_at_start_ ? heap - heap_at_start_ : 0;
  if (bytes <= limits_.max_memory && used <= limits_.max_memory - bytes) return;
  if (what)
    stop_at_limit(at, std::string(what) + " of " + megabytes(bytes) + " would take the parse past its memory limit of " +
                          megabytes(limits_.max_memory) + " (" + megabytes(used) + " in use; --max-memory)");
  stop_at_limit(at, "the parse reached its memory limit of " + megabytes(limits_.max_memory) + " (" + megabytes(used) +
                        " of objects, arrays and strings; --max-memory)");
}

// ---------------------------------------------------------------- unsupported features

void Parser::unsupported(const Token& at, const Unsupported& u) {
  if (panic_) return;  // inside a cascade being skipped, like errors
  const std::string what = describe_unsupported(u);
  const bool elsewhere = is_valid(u.loc) && (u.loc.file != at.loc.file || u.loc.offset != at.loc.offset);
  const SourceLoc& place = is_valid(u.loc) ? u.loc : at.loc;
  if (!unsupported_seen_.emplace(what, place.file, place.offset).second) return;
  if (++unsupported_listed_ > limits_.max_unsupported) {
    if (unsupported_listed_ == limits_.max_unsupported + 1)
      note("too many unsupported features; the others are not listed");
    return;
  }
  std::vector<DiagnosticNote> notes;
  if (elsewhere) notes.push_back({u.loc, "'" + u.feature + "' written here"});
  for (auto& n : macro_chain()) notes.push_back(n);
  Diagnostic d{.severity = Severity::error, .begin = at.loc, .end = token_end(at),
               .message = what + (elsewhere ? " (" + where(u.loc) + ")" : std::string()) +
                          " is not supported by solidray yet",
               .notes = std::move(notes)};
  // The feature without quotes: "text", "pigment pattern image_map".
  for (char c : what)
    if (c != '\'') d.feature += c;
  sink_.report(std::move(d));
}

void Parser::skip_unsupported(const PToken& keyword, Skip skip, std::string kind) {
  unsupported(keyword.tok, Unsupported{std::string(keyword.tok.text), keyword.tok.loc, std::move(kind)});
  switch (skip) {
    case Skip::nothing: return;
    case Skip::block: return skip_block(keyword);
    case Skip::parens: return skip_parens(keyword);
    case Skip::value: {
      // Read to its end and dropped; one needing another unsupported feature abandons nothing.
      ExprParser e(*this);
      do e.expression();
      while (accept_symbol(","));
      return;
    }
  }
}

void Parser::fail_unsupported(const Token& at, const Unsupported& u) {
  unsupported(at, u);
  abandoned_for_ = u;
  abandoned_value_ = Value{u, u.loc};
  throw UnsupportedAbort{};
}

void Parser::fail_unsupported(const Unsupported& u) {
  Token at;
  at.kind = TokenKind::keyword;
  at.text = u.feature;  // only its length is used (for the caret)
  at.loc = u.loc;
  fail_unsupported(at, u);
}

// ---------------------------------------------------------------- files

bool Parser::path_allowed(const std::string& path) const {
  // Reading stays inside the scene's folder, the library paths, the allowed folders and POV-Ray's
  // standard include folder.
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  auto inside = [&](const std::string& dir) {
    if (dir.empty()) return false;
    std::error_code e2;
    fs::path d = fs::weakly_canonical(fs::absolute(dir, e2), e2);
    auto rel = p.lexically_relative(d);
    return !rel.empty() && *rel.begin() != "..";
  };
  if (inside(main_dir_.empty() ? "." : main_dir_)) return true;
  for (const auto& d : options_.library_paths) if (inside(d)) return true;
  for (const auto& d : options_.allow_read) if (inside(d)) return true;
  if (inside("/usr/share/povray-3.7/include")) return true;
  // A file right in POV-Ray's include folder as installed: its fonts are links into /usr/share/fonts.
  const fs::path rel = fs::absolute(path, ec).lexically_normal().lexically_relative("/usr/share/povray-3.7/include");
  return std::distance(rel.begin(), rel.end()) == 1 && rel != ".." && rel != ".";
}

namespace {

// One spelling for a path, so that two names of the same file compare equal before it exists.
std::string normal_path(const std::string& path) {
  std::error_code ec;
  return fs::absolute(path, ec).lexically_normal().string();
}

// True when `path` lies in `dir` or below it (both made absolute and normal first).
bool is_below(const std::string& path, const std::string& dir) {
  const fs::path rel = fs::path(normal_path(path)).lexically_relative(normal_path(dir));
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

bool Parser::write_allowed(const std::string& path) const {
  // Symbolic links are followed (weakly_canonical) so a link in the current folder cannot lead a
  // write outside it.
  std::error_code ec;
  const std::string real = fs::weakly_canonical(fs::absolute(path, ec), ec).string();
  for (const std::string& d : options_.write_folders) {
    if (d.empty()) continue;
    const std::string real_dir = fs::weakly_canonical(fs::absolute(d, ec), ec).string();
    if (is_below(real, real_dir) && is_below(path, d)) return true;
  }
  return false;
}

int Parser::written_index(const std::string& path) const {
  const std::string key = normal_path(path);
  for (size_t i = 0; i < written_.size(); i++)
    if (normal_path(written_[i].path) == key) return static_cast<int>(i);
  return -1;
}

std::string Parser::resolve_include(const std::string& name, const Token& at, const char* what) {
  // A file this parse wrote (kept in memory until the end) is found where it was written: by its
  // name from the current folder, as '#fopen' wrote it, or in the folders searched below.
  if (written_index(name) >= 0) return name;
  std::vector<std::string> dirs;
  dirs.push_back(main_dir_.empty() ? "." : main_dir_);
  for (const auto& d : options_.library_paths) dirs.push_back(d);
  dirs.push_back("/usr/share/povray-3.7/include");
  // A place outside the allowed folders is refused by its name alone, before anything looks at
  // the disk: whether a file exists there is not the scene's business.
  bool refused = false;
  for (const auto& d : dirs) {
    fs::path p = fs::path(name).is_absolute() ? fs::path(name) : fs::path(d) / name;
    std::error_code ec;
    if (written_index(p.string()) >= 0) return p.string();
    if (!path_allowed(p.string())) {
      refused = true;
    } else if (fs::is_regular_file(p, ec)) {
      return p.string();
    }
    if (fs::path(name).is_absolute()) break;
  }
  if (refused) fail(at, "'" + name + "' is outside the folders this scene may read (use --allow-read DIR)");
  fail(at, std::string("cannot find ") + what + " '" + name + "' (searched the scene folder, the library paths and /usr/share/povray-3.7/include)");
}

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int Parser::open_file(const std::string& path, const SourceLoc& from) {
  const int written = written_index(path);
  std::optional<std::string> text = written >= 0 ? std::optional(written_[written].text) : read_file(path);
  return text ? sources_.add(path, std::move(*text), from) : kNoFile;
}

// ---------------------------------------------------------------- raw tokens and frames

void Parser::nesting_limit_reached(Nesting what, const Token& at, std::string_view name) {
  const std::string limit = std::to_string(nesting_limit(what));
  switch (what) {
    case Nesting::macro:
      stop_at_limit(at, "macro recursion limit of " + limit + " nested calls reached in '" + std::string(name) + "'");
    case Nesting::function: stop_at_limit(at, "function call depth limit of " + limit + " reached");
    case Nesting::include: stop_at_limit(at, "include depth limit of " + limit + " reached");
    case Nesting::expression: stop_at_limit(at, "expressions or blocks nested deeper than " + limit + " levels");
    case Nesting::kCount: break;
  }
  stop_at_limit(at, "nesting limit reached");
}

namespace {

Nesting nesting_of(FrameKind kind) {
  switch (kind) {
    case FrameKind::file: return Nesting::include;
    case FrameKind::macro: return Nesting::macro;
    case FrameKind::function: return Nesting::function;
  }
  return Nesting::include;
}

}  // namespace

void Parser::push_frame(Frame f, Scope scope, const Token& at) {
  enter(nesting_of(f.kind), at, f.macro_name);
  f.scope_depth = scopes_.size();
  f.cond_depth = conds_.size();
  scopes_.push_back(std::move(scope));
  symbols_changed();
  frames_.push_back(std::move(f));
}

void Parser::pop_frame() {
  const Frame& f = frames_.back();
  scopes_.resize(f.scope_depth);
  symbols_changed();
  conds_.resize(std::min(conds_.size(), f.cond_depth));
  leave(nesting_of(f.kind));
  frames_.pop_back();
}

void Parser::end_frame() {
  // Conditionals opened in this frame must be closed in it.
  const Frame& f = frames_.back();
  if (conds_.size() <= f.cond_depth) return pop_frame();
  Token at;
  at.kind = TokenKind::directive;
  at.loc = conds_.back().loc;
  at.text = "#";
  const bool macro = f.kind == FrameKind::macro;
  pop_frame();
  fail(at, macro ? "missing '#end' for this directive before the end of the macro"
                 : "missing '#end' for this directive before the end of the file");
}

PToken Parser::name_token() {
  if (!pushback_.empty()) {
    PToken t = std::move(pushback_.back());
    pushback_.pop_back();
    return t;
  }
  PToken t{raw_next(), nullptr};
  if (t.tok.kind == TokenKind::identifier) t.sym = lookup_raw(t.tok);
  return t;
}

void Parser::read_lookahead() {
  // The common case inside loops and macros: the next token of the frame is in its cache, lies
  // before the frame's end and is no error. It goes straight from the cache onto pushback_.
  Frame& f = frames_.back();
  if (f.cache && !(f.kind == FrameKind::file && conds_.loops() == 0)) {
    const uint32_t slot = f.cache->index[f.pos.offset];
    if (slot != 0) {
      TokenCache::CachedToken& c = f.cache->tokens[slot - 1];
      const Token& t = c.tok;
      if (t.kind != TokenKind::end_of_file && t.kind != TokenKind::error && t.loc.offset < f.end) {
        count_token(t);
        f.pos = c.next;
        last_cached_ = &c;
        PToken& p = pushback_.emplace_back();
        p.tok = t;
        if (t.kind == TokenKind::identifier) {
          p.sym = lookup_raw(t);
        } else if (t.kind == TokenKind::symbol) {
          if (t.text[0] == '{') brace_depth_++;
          if (t.text[0] == '}') brace_depth_--;
        }
        return;
      }
    }
  }
  read_lookahead_slow();
}

void Parser::read_lookahead_slow() {
  // What fetch(true) does with an empty pushback_, written straight into its new top. Nothing
  // here runs a directive or a macro, so pushback_ is not touched meanwhile.
  pushback_.emplace_back();
  try {
    PToken& p = pushback_.back();
    p.tok = raw_next();
    note_raw(p);
  } catch (...) {
    pushback_.pop_back();
    throw;
  }
}

void Parser::run_branch_ends() {
  while (pushback_.size() == 1 && pushback_.back().tok.kind == TokenKind::directive && !conds_.empty()) {
    const Cond& c = conds_.back();
    if (c.kind != CondKind::if_true || c.frame_depth != frames_.size()) return;
    const std::string_view d = directive_name(pushback_.back().tok);
    if (!same_text(d, "end") && !same_text(d, "else") && !same_text(d, "elseif")) return;
    const Token t = pushback_.back().tok;
    pushback_.pop_back();
    handle_directive(t);
    read_lookahead();
  }
}

PToken Parser::fetch(bool stop_at_directive) {
  for (;;) {
    PToken p;
    if (!pushback_.empty()) {
      p = std::move(pushback_.back());
      pushback_.pop_back();
    } else {
      p.tok = raw_next();
      note_raw(p);
    }
    // Lookahead never runs a directive or calls a macro: that happens when the grammar really
    // moves past it, so "#include "a.inc" #debug ..." includes before it prints, and
    // '#declare A = "" M(A)' declares A before M is called.
    if (p.tok.kind == TokenKind::directive) {
      if (stop_at_directive) return p;
      handle_directive(p.tok);
      continue;
    }
    if (p.sym && !stop_at_directive) {
      if (auto* m = std::get_if<std::shared_ptr<const MacroDef>>(&p.sym->data)) {
        invoke_macro(p, **m);
        continue;
      }
    }
    return p;
  }
}

void Parser::unget(PToken t) { pushback_.push_back(std::move(t)); }

void Parser::expect_symbol(std::string_view s, std::string_view context) {
  PToken t = next();
  if (t.tok.kind == TokenKind::symbol && same_text(t.tok.text, s)) return;
  std::string msg = "expected '" + std::string(s) + "'";
  if (!context.empty()) msg += " " + std::string(context);
  fail(t.tok, msg + ", found " + describe(t.tok));
}

void Parser::expect_symbol_failed(std::string_view s, std::initializer_list<std::string_view> context) {
  std::string joined;
  for (std::string_view part : context) joined += part;
  expect_symbol(s, joined);
  throw ParseAbort{};  // not reached: the symbol is missing, so expect_symbol failed
}

void Parser::expect_open(const PToken& keyword) {
  if (accept_symbol("{")) return;  // the common case, without copying the token out
  PToken t = next();  // runs a directive or macro call first
  if (t.tok.kind == TokenKind::symbol && same_text(t.tok.text, "{")) return;
  fail(t.tok, "expected '{' after '" + std::string(keyword.tok.text) + "', found " + describe(t.tok));
}

void Parser::fail_unclosed(const PToken& keyword, const PToken& found) {
  std::string kw(keyword.tok.text);
  // The token that shows the block was left open starts the next statement: give it back.
  if (found.tok.kind != TokenKind::end_of_file) {
    unget(found);
    resync_here_ = true;
    // Blocks around the abandoned one are still open; their '}' will come as stray statements.
    pending_closers_ = std::max(0, brace_depth_ - 1);
  }
  fail(found.tok,
       "expected '}' to close '" + kw + "' opened at " + std::to_string(keyword.tok.loc.line) + ":" +
           std::to_string(keyword.tok.loc.col) + ", found " + describe(found.tok),
       {{keyword.tok.loc, "to close '" + kw + "' opened here"}});
}

void Parser::skip_parens(const PToken& keyword) {
  expect_symbol("(", {"after '", keyword.tok.text, "'"});
  for (int depth = 1; depth > 0;) {
    PToken t = next();
    if (t.tok.kind == TokenKind::end_of_file)
      fail(t.tok, "expected ')' to close '(' after '" + std::string(keyword.tok.text) + "', found end of file");
    if (is_text(t, "(")) depth++;
    if (is_text(t, ")")) depth--;
  }
}

void Parser::skip_block(const PToken& keyword, bool open_read) {
  if (!open_read) expect_open(keyword);
  // The rest of a map entry "[value BODY]" (its '[' is the keyword) ends at its ']'.
  const bool entry = open_read && is_text(keyword, "[");
  const std::string_view open = entry ? "[" : "{", close = entry ? "]" : "}";
  int depth = 1;
  while (depth > 0) {
    PToken t = next();
    if (t.tok.kind == TokenKind::end_of_file) fail_unclosed(keyword, t);
    if (t.tok.kind == TokenKind::symbol) {
      if (same_text(t.tok.text, open)) depth++;
      if (same_text(t.tok.text, close)) depth--;
    }
  }
}

// ---------------------------------------------------------------- symbols

Slot Parser::lookup(std::string_view name) const { return lookup(HashedName{name, name_hash(name)}); }

Slot Parser::lookup(const HashedName& name) const {
  const Slot* s = find_slot(name);
  return s ? *s : Slot();
}

const Slot* Parser::find_slot(const HashedName& name) const {
  for (auto it = scopes_.rbegin(); it != scopes_.rend(); ++it) {
    auto f = it->find(name);
    if (f != it->end()) return &f->second;
  }
  return nullptr;
}

namespace {

// Arrays have value semantics in POV-Ray: a declaration copies them.
void copy_arrays(Value& v) {
  if (auto* a = std::get_if<std::shared_ptr<ArrayValue>>(&v.data)) *a = std::make_shared<ArrayValue>(**a);
}

}  // namespace

void Parser::declare(const std::string& name_text, Value v, bool local, const Token& at, size_t scopes) {
  (void)at;
  copy_arrays(v);
  const HashedName name{name_text, name_hash(name_text)};
  // The scopes the declaration sees: a macro called by its value may still be open.
  const size_t visible = scopes == 0 || scopes > scopes_.size() ? scopes_.size() : scopes;
  if (local) {
    Scope& s = scopes_[visible - 1];
    auto f = s.find(name);
    if (f != s.end()) {
      *f->second = std::move(v);
    } else {
      s.emplace(name_text, Slot(std::move(v)));
      symbols_changed();
    }
    return;
  }
  // #declare updates a local of that name if one is visible (POV-Ray 3.7 does the same, which is
  // how macros write back through their parameters); otherwise it writes the global table.
  for (size_t i = visible; i-- > 1;) {
    auto f = scopes_[i].find(name);
    if (f != scopes_[i].end()) {
      *f->second = std::move(v);
      return;
    }
  }
  auto f = scopes_[0].find(name);
  if (f != scopes_[0].end()) {
    *f->second = std::move(v);
  } else {
    scopes_[0].emplace(name_text, Slot(std::move(v)));
    symbols_changed();
  }
}

void Parser::undeclare(std::string_view name) {
  for (size_t i = scopes_.size(); i-- > 0;) {
    auto f = scopes_[i].find(name);
    if (f != scopes_[i].end()) {
      scopes_[i].erase(f);
      break;
    }
  }
  symbols_changed();
}

std::vector<std::string_view> Parser::visible_names() const {
  std::vector<std::string_view> out;
  for (const Scope& s : scopes_)
    for (const auto& [k, v] : s) out.push_back(k);
  return out;
}

double Parser::add_rand_stream(double seed) {
  rand_streams_.push_back(static_cast<uint32_t>(static_cast<int64_t>(seed)));
  return static_cast<double>(rand_streams_.size() - 1);
}

// ---------------------------------------------------------------- recovery

void Parser::synchronize() {
  // Skip to the next top-level statement: a statement keyword at brace depth 0, or a keyword that
  // can only start a statement at any depth (the block before it was left open).
  bool after_end = false;
  for (int guard = 0; guard < 10'000'000 && !resync_here_; guard++) {
    PToken t;
    try {
      t = peek();
    } catch (const ParseAbort&) {
      continue;
    }
    const std::string_view w = t.tok.text;
    if (t.tok.kind == TokenKind::end_of_file) break;
    // A directive at statement level is a safe place to resume: it runs with errors reported again.
    if (t.tok.kind == TokenKind::directive && brace_depth_ <= 0) break;
    bool starter = t.tok.kind == TokenKind::keyword &&
                   (is_object_keyword(w) || same_text(w, "camera") || same_text(w, "light_source") || same_text(w, "global_settings") ||
                    same_text(w, "background") || same_text(w, "sky_sphere") || same_text(w, "fog"));
    bool top_only = t.tok.kind == TokenKind::keyword &&
                    (same_text(w, "camera") || same_text(w, "global_settings") || same_text(w, "background") || same_text(w, "sky_sphere"));
    // An unknown word right after a ';' or '}' at the top level is most likely a misspelt statement.
    bool typo_start = brace_depth_ <= 0 && after_end && t.tok.kind == TokenKind::identifier && !t.sym;
    if ((brace_depth_ <= 0 && starter) || top_only || typo_start) break;
    after_end = t.tok.kind == TokenKind::symbol && (same_text(w, ";") || same_text(w, "}"));
    try {
      next();
    } catch (const ParseAbort&) {
      continue;
    }
    if (t.tok.kind == TokenKind::symbol && same_text(w, "}") && brace_depth_ <= 0) break;
  }
  brace_depth_ = 0;
  panic_ = false;
  resync_here_ = false;
}

}  // namespace solidray

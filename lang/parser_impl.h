// The scene-language interpreter (internal to lang/): a token layer that runs directives and macros,
// an expression evaluator, and recursive-descent rules for scene items. Split over several .cpp files:
// tokens.cpp (token stream, symbols, directives), expressions.cpp, functions.cpp, objects.cpp,
// materials.cpp and builder.cpp.
#pragma once

// GCC 12 reports a false -Wrestrict inside libstdc++ for `"literal" + std::string` (GCC bug 105329);
// messages are built that way throughout the parser, so the warning is silenced for these files only.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include "lang/diagnostics.h"
#include "lang/lexer.h"
#include "lang/parser.h"
#include "lang/values.h"

#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace solidray {

struct SceneBuilder;
class FontFile;  // geometry/font.h

// Thrown after an error has been reported: unwinds to the statement loop, which resynchronises.
struct ParseAbort {};
// Thrown when parsing must end now (#error, a limit, too many errors).
struct ParseStop {};

// Limits that protect against hostile or runaway scene files.
struct ParseLimits {
  int max_macro_depth = 200;       // nested macro calls
  int max_include_depth = 64;      // nested #include
  long long max_loop_iterations = 20'000'000;  // all #while/#for iterations of one parse
  size_t max_array_elements = 10'000'000;
  size_t max_string_length = 1 << 20;
  int max_expression_depth = 256;  // nested parentheses / sub-expressions / blocks
  int max_errors = 20;             // stop after this many errors
};

// A symbol's storage: one Value shared by the scope that declared it, by-reference macro arguments
// and the tokens that named it. Counted without atomics (a parse runs on one thread): the token
// path copies these millions of times.
class Slot {
 public:
  Slot() = default;
  Slot(std::nullptr_t) {}
  explicit Slot(Value v) : box_(new Box{std::move(v), 1}) {}
  Slot(const Slot& o) : box_(o.box_) {
    if (box_) box_->refs++;
  }
  Slot(Slot&& o) noexcept : box_(o.box_) { o.box_ = nullptr; }
  Slot& operator=(Slot o) noexcept {
    std::swap(box_, o.box_);
    return *this;
  }
  ~Slot() {
    if (box_ && --box_->refs == 0) release();
  }
  Value& operator*() const { return box_->value; }
  Value* operator->() const { return &box_->value; }
  explicit operator bool() const { return box_ != nullptr; }
  bool operator==(std::nullptr_t) const { return box_ == nullptr; }

 private:
  struct Box {
    Value value;
    int refs;
  };
  // Out of line, so the common case (another reference remains) inlines.
  [[gnu::noinline]] void release() { delete box_; }
  Box* box_ = nullptr;
};

// A token handed to the grammar: the lexer token plus the symbol it named when it was read
// (identifiers are resolved at read time because scopes change as macros return).
struct PToken {
  Token tok;
  Slot sym;  // set for declared identifiers
};

// A name with its name_hash, so a lookup through several scopes hashes it once.
struct HashedName {
  std::string_view name;
  uint32_t hash;
};
// Hash and equality that accept string_view and HashedName keys, so lookups build no std::string.
struct NameHash {
  using is_transparent = void;
  size_t operator()(std::string_view s) const { return name_hash(s); }
  size_t operator()(const HashedName& h) const { return h.hash; }
};
struct NameEq {
  using is_transparent = void;
  bool operator()(std::string_view a, std::string_view b) const { return a == b; }
  bool operator()(const HashedName& a, std::string_view b) const { return a.name == b; }
  bool operator()(std::string_view a, const HashedName& b) const { return a == b.name; }
};
using Scope = std::unordered_map<std::string, Slot, NameHash, NameEq>;

// Tokens of one file lexed inside loops and macros: `index[offset]` is 1 + the position in
// `tokens` of the token lexed from that offset, 0 when none was yet.
// An identifier's symbol is remembered with the symbol generation it was found in: while no
// scope gained or lost a name, reading the token again needs no lookup.
struct TokenCache {
  struct CachedToken {
    Token tok;
    LexPos next;              // where the lexer stood after it
    uint32_t symbols_gen = 0;  // Parser::symbols_gen_ when `sym` was found (0: never)
    const Slot* sym = nullptr;  // the slot in its scope's table, or nullptr for an undeclared name
  };
  std::vector<uint32_t> index;
  std::vector<CachedToken> tokens;
};

enum class FrameKind { file, macro, function };

// A stretch of tokens being read: an included file or a macro body.
struct Frame {
  FrameKind kind = FrameKind::file;
  int file = kNoFile;
  std::string_view text;    // the file's buffer (owned by SourceManager)
  LexPos pos;               // where the next token is read; tokens are lexed on demand
  uint32_t end = 0;         // byte offset where the frame ends (a macro's '#end', a file's size)
  size_t scope_depth = 0;   // scopes to keep when the frame ends
  size_t cond_depth = 0;    // open conditionals when the frame began
  SourceLoc call_loc;       // where the macro was called / the file included
  std::string macro_name;
  struct TokenCache* cache = nullptr;  // the file's token cache, once this frame used it
};

enum class CondKind { if_true, while_loop, for_loop, switch_skip, switch_run };

// One open #if / #while / #for / #switch.
struct Cond {
  CondKind kind = CondKind::if_true;
  SourceLoc loc;             // the directive that opened it
  Token opener;              // that directive's token (for messages)
  size_t frame_depth = 0;    // frames_.size() when it opened
  LexPos resume_pos;         // loops: where to read again
  std::string var;           // #for variable
  double end = 0.0, step = 1.0;
  double switch_value = 0.0;
};

// The open conditionals, counting the loops among them (tokens are cached while a loop is open).
class CondStack {
 public:
  void push_back(Cond c) {
    loops_ += is_loop(c);
    items_.push_back(std::move(c));
  }
  void pop_back() {
    loops_ -= is_loop(items_.back());
    items_.pop_back();
  }
  void resize(size_t n) {
    while (items_.size() > n) pop_back();
  }
  void clear() { resize(0); }
  Cond& back() { return items_.back(); }
  const Cond& back() const { return items_.back(); }
  Cond& operator[](size_t i) { return items_[i]; }
  size_t size() const { return items_.size(); }
  bool empty() const { return items_.empty(); }
  std::vector<Cond>::const_iterator begin() const { return items_.begin(); }
  std::vector<Cond>::const_iterator end() const { return items_.end(); }
  // Number of open #while and #for loops.
  int loops() const { return loops_; }

 private:
  static int is_loop(const Cond& c) { return c.kind == CondKind::while_loop || c.kind == CondKind::for_loop; }
  std::vector<Cond> items_;
  int loops_ = 0;
};

// The interpreter for one parse.
class Parser {
 public:
  Parser(SourceManager& sources, DiagnosticSink& sink, const ParseOptions& options, std::string main_dir);
  // Parses the main file and returns the scene (nothing when errors were reported).
  std::optional<SceneDesc> run(int main_file);
  // Text printed by #debug.
  const std::string& messages() const { return messages_; }

  // ---- token layer (tokens.cpp) ----
  // The next token for the grammar, after running any directives and macro calls before it.
  PToken next();
  // The next token without consuming it; a directive comes back unexecuted (it ends expressions).
  // The reference is valid until the next token call.
  const PToken& peek();
  void unget(PToken t);
  // Moves past the symbol or keyword peek() just returned (cheaper than next(), which copies it out).
  void drop_peeked();
  bool at_symbol(std::string_view s);
  bool accept_symbol(std::string_view s);
  bool at_keyword(std::string_view k);
  bool accept_keyword(std::string_view k);
  void expect_symbol(std::string_view s, std::string_view context);
  // The same with the context in parts, joined only when the symbol is missing (hot in loops).
  void expect_symbol(std::string_view s, std::initializer_list<std::string_view> context) {
    if (!accept_symbol(s)) expect_symbol_failed(s, context);
  }
  [[noreturn]] void expect_symbol_failed(std::string_view s, std::initializer_list<std::string_view> context);
  // Reads '{' after a block keyword; returns the keyword token as the opener for messages.
  void expect_open(const PToken& keyword);
  // Reports the missing '}' of the block opened by `keyword` at the token `found`.
  [[noreturn]] void fail_unclosed(const PToken& keyword, const PToken& found);
  // Skips a balanced { ... } block whose '{' is next (or already read when `open_read`).
  void skip_block(const PToken& keyword, bool open_read = false);

  // ---- diagnostics ----
  [[noreturn]] void fail(const Token& at, const std::string& message, std::vector<DiagnosticNote> notes = {});
  void error(const Token& at, const std::string& message, std::vector<DiagnosticNote> notes = {});
  void warn(const Token& at, const std::string& message);
  std::string describe(const Token& t) const;  // "'sphere'", "end of file", "number 3"
  std::string where(const SourceLoc& loc) const;  // "file:line"

  // ---- symbols ----
  Slot lookup(std::string_view name) const;
  Slot lookup(const HashedName& name) const;
  // The slot a name is stored in (in its scope's table), or nullptr when none is visible.
  const Slot* find_slot(const HashedName& name) const;
  // The symbol of an identifier token raw_next just returned, remembered in the token cache.
  Slot lookup_raw(const Token& t);
  // Called whenever a scope gains or loses a name, or a scope is pushed or popped.
  void symbols_changed() { symbols_gen_++; }
  // The symbol an identifier token names (its hash was computed by the lexer).
  Slot lookup(const Token& t) const { return lookup(HashedName{t.text, t.id}); }
  void declare(const std::string& name, Value v, bool local, const Token& at);
  std::vector<std::string_view> visible_names() const;

  // ---- expressions (expressions.cpp, functions.cpp) ----
  Value parse_expression();
  Value parse_rvalue();  // anything #declare accepts
  double parse_float();
  double parse_float_in(std::string_view context);
  Vec3 parse_vector();
  VecValue parse_vector_n(int n);  // promoted / padded to n components
  VecValue parse_color();
  std::string parse_string();
  bool parse_bool_optional();  // an optional boolean after a flag keyword (hollow on)
  double to_float(const Value& v, const Token& at);
  VecValue to_vec(const Value& v, int n, const Token& at);

  // ---- scene items (objects.cpp, materials.cpp) ----
  void parse_statement();
  ObjectPtr parse_object(const PToken& keyword);
  // The object an object { } names, read into `node` (after '{').
  void parse_object_reference(ObjectNode& node);
  bool is_object_keyword(std::string_view w) const;
  // `base`: the pigment being modified (a texture's or an object's current one); POV-Ray applies
  // a pigment block's modifiers to it, and a colour or a pattern keyword replaces it.
  std::shared_ptr<const PigmentValue> parse_pigment(const PToken& keyword, const Pigment* base = nullptr);
  Finish parse_finish(const PToken& keyword, Finish base);
  std::shared_ptr<const TextureValue> parse_texture(const PToken& keyword);
  Interior parse_interior(const PToken& keyword, Interior base);
  std::shared_ptr<const MaterialValue> parse_material(const PToken& keyword);
  // `base`: the normal being modified (the texture's current one); a pattern keyword replaces it.
  NormalValue parse_normal(const PToken& keyword, const NormalDesc* base = nullptr);
  Transform parse_transform_block(const PToken& keyword);
  CameraDesc parse_camera(const PToken& keyword);
  // sky_sphere = "sky_sphere" "{" [ IDENT ] { pigment | "emission" colour | transform } "}" ;
  SkySphereValue parse_sky_sphere(const PToken& keyword);
  // Reads one transform item (translate/rotate/scale/matrix/transform) if next; returns whether it did.
  bool parse_transform_item(Transform* t);

 private:
  friend struct ExprRules;
  friend struct DirectiveRules;
  friend struct ObjectRules;

  SourceManager& sources_;
  DiagnosticSink& sink_;
  const ParseOptions& options_;
  ParseLimits limits_;
  std::string main_dir_;
  std::vector<Frame> frames_;
  CondStack conds_;
  std::vector<PToken> pushback_;
  std::vector<Scope> scopes_;
  std::vector<std::unique_ptr<TokenCache>> token_cache_;  // per file id (stable: frames point at them)
  Token lexed_;      // the last token lexed outside the cache
  TokenCache::CachedToken* last_cached_ = nullptr;  // where lex_in's last token came from, if cached
  // Counts changes to which names the scopes hold (a name added or removed, a scope pushed or
  // popped); a remembered lookup of an older generation is looked up again.
  uint32_t symbols_gen_ = 1;
  Token end_token_;  // the end of file (or of a function body) raw_next returned last
  int brace_depth_ = 0;
  int macro_depth_ = 0;
  int function_depth_ = 0;
  int include_depth_ = 0;
  long long loop_iterations_ = 0;
  int expr_depth_ = 0;
  std::vector<bool> angle_context_;  // true inside < > where '>' closes the vector
  std::string messages_;
  std::vector<uint32_t> rand_streams_;
  std::vector<Value> arg_values_;
  std::vector<Token> arg_tokens_;
  bool panic_ = false;
  bool resync_here_ = false;  // the failing token was given back: resume right at it
  int pending_closers_ = 0;   // '}' of blocks left open by an error, ignored when they arrive

  // The scene under construction: each top-level object goes into it as soon as it is parsed,
  // so the parse trees of a million objects never exist at once.
  SceneDesc scene_;
  std::shared_ptr<SceneBuilder> builder_;  // shared_ptr: the type is complete in builder.cpp only
  std::shared_ptr<const TextureValue> default_texture_;
  double version_ = 3.7;
  bool has_version_ = false;
  bool has_assumed_gamma_ = false;
  bool has_camera_ = false;
  int charset_ = 0;  // global_settings charset: 0 ascii, 1 utf8, 2 sys (POV-Ray's stringEncoding)
  // Fonts opened by text { }, by resolved path (shared_ptr: the type is complete in primitives.cpp).
  std::vector<std::pair<std::string, std::shared_ptr<FontFile>>> fonts_;

  friend class ExprParser;

 public:
  // ---- internals shared across the .cpp files ----
  // The next raw token (no directives run); the reference is valid until the next raw read.
  const Token& raw_next();
  // Lexes the next token of a frame; inside loops and macros the result is cached by position,
  // because those tokens are read again and again.
  const Token& lex_in(Frame& f);
  PToken fetch(bool stop_at_directive);
  // fetch(true) into a new top of pushback_, without copying the token twice (peek's slow path).
  void read_lookahead();
  // read_lookahead for a token not yet cached, a frame's end or an error token.
  [[gnu::noinline]] void read_lookahead_slow();
  // The symbol bookkeeping of a raw token just read: its slot, the brace depth; fails on errors.
  void note_raw(PToken& p);
  // True for keywords that start a value (pi, x, on, rgb, functions ...).
  bool peek_is_value_keyword(const PToken& t) const;
  // True when the token can start an expression (for optional values after flags).
  bool starts_value(const PToken& t) const;
  // A block's leading identifier (pigment { P_Gold } / texture { Textures[i] }) as a value, if any.
  std::optional<Value> block_base();
  PToken name_token();  // next token without macro expansion or directive processing
  void handle_directive(const Token& t);
  void invoke_macro(const PToken& t, const MacroDef& m);
  // A frame reading the body [begin, end) of a macro or function in `file`, called at `call`.
  Frame body_frame(FrameKind kind, int file, LexPos begin, uint32_t end, SourceLoc call, std::string name) const;
  void parse_default_block();
  // function_decl = "function" [ "(" IDENT { "," IDENT } ")" ] "{" body "}" ;  the body is kept, not read
  Value parse_function_decl(const PToken& keyword);
  // Calls a user function: reads '(' args ')' and evaluates the body with the arguments bound.
  Value call_function(const PToken& name, const FunctionDef& f);
  int function_depth() const { return function_depth_; }
  void skip_conditional(const Token& opener, std::initializer_list<std::string_view> stops, Token* stopped);
  void end_frame();
  int open_file(const std::string& path, const SourceLoc& from);
  // The readable path of `name` (an "include file", a "data file"), or fails saying so.
  std::string resolve_include(const std::string& name, const Token& at, const char* what = "include file");
  // #fopen / #read / #fclose (directives.cpp).
  void handle_file_directive(const Token& t, std::string_view d);
  bool path_allowed(const std::string& path) const;
  std::vector<DiagnosticNote> macro_chain() const;
  void synchronize();
  // The statement was complete when the error was found: resume right after it.
  void resync_after_statement() { resync_here_ = true; }
  // True while reading a macro body or a loop body.
  bool in_repeated_code() const {
    for (const Frame& f : frames_) if (f.kind == FrameKind::macro) return true;
    for (const Cond& c : conds_) if (c.kind == CondKind::while_loop || c.kind == CondKind::for_loop) return true;
    return false;
  }
  void add_root(ObjectPtr obj, const PToken& at);
  void check_supported(const ObjectNode& obj, const PToken& at, bool direct);
  // Puts a top-level object (and the lights in it) into the scene, with the #default texture in
  // force where it was written (builder.cpp).
  void emit_root(const ObjectNode& obj);
  // Finishes the scene after the last statement (builder.cpp).
  void build_scene();
  uint32_t& rand_stream(double id, const Token& at);
  std::shared_ptr<TextureValue> texture_copy(const ObjectNode& node) const;
  const std::shared_ptr<const TextureValue>& default_texture() const { return default_texture_; }
  void set_default_texture(std::shared_ptr<const TextureValue> t) { default_texture_ = std::move(t); }
  double version() const { return version_; }
  const ParseOptions& options() const { return options_; }
  const ParseLimits& limits() const { return limits_; }
  std::vector<bool>& angle_context() { return angle_context_; }
  int& expr_depth() { return expr_depth_; }
  std::vector<uint32_t>& rand_streams() { return rand_streams_; }
  // Arguments of the built-in function calls being evaluated (reused, so calls do not allocate).
  std::vector<Value>& arg_values() { return arg_values_; }
  std::vector<Token>& arg_tokens() { return arg_tokens_; }
  const SourceManager& sources() const { return sources_; }
  SceneDesc& scene() { return scene_; }
  std::string& messages_out() { return messages_; }
  bool& has_assumed_gamma() { return has_assumed_gamma_; }
  bool& has_camera() { return has_camera_; }
  // The scene's charset as global_settings set it so far (0 ascii, 1 utf8, 2 sys).
  int& charset() { return charset_; }
  // The font file `name` names, found like an include file and opened once per parse (text { }).
  FontFile& font_file(const std::string& name, const Token& at);
  // #version: include files switch the version and restore it; only the scene's own counts as given.
  void set_version(double v) {
    version_ = v;
    if (frames_.size() == 1) has_version_ = true;
  }
};

// Word equality without a memcmp call for the one- and two-character symbols that dominate.
// Inlined, so a comparison with a literal compiles to a length test and a few byte compares.
[[gnu::always_inline]] inline bool same_text(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  if (a.size() <= 2) return a.size() == 0 || (a[0] == b[0] && (a.size() == 1 || a[1] == b[1]));
  return __builtin_memcmp(a.data(), b.data(), a.size()) == 0;
}
// ---- the token fast paths, inline because the grammar calls them for every token ----

[[gnu::always_inline]] inline Slot Parser::lookup_raw(const Token& t) {
  TokenCache::CachedToken* c = last_cached_;
  if (!c) return lookup(t);
  if (c->symbols_gen != symbols_gen_) {
    c->sym = find_slot(HashedName{t.text, t.id});
    c->symbols_gen = symbols_gen_;
  }
  return c->sym ? *c->sym : Slot();
}

[[gnu::always_inline]] inline const Token& Parser::lex_in(Frame& f) {
  // Straight-line code is read once: lex it directly. Loop and macro bodies are read again and
  // again, so their tokens are kept, found by the offset they were lexed from.
  if (f.kind == FrameKind::file && conds_.loops() == 0) {
    lexed_ = lex_next(f.text, f.file, f.pos);
    last_cached_ = nullptr;
    return lexed_;
  }
  if (!f.cache) {
    if (static_cast<int>(token_cache_.size()) <= f.file) token_cache_.resize(f.file + 1);
    if (!token_cache_[f.file]) {
      token_cache_[f.file] = std::make_unique<TokenCache>();
      token_cache_[f.file]->index.assign(f.text.size() + 1, 0);
    }
    f.cache = token_cache_[f.file].get();
  }
  TokenCache& cache = *f.cache;
  uint32_t& slot = cache.index[f.pos.offset];
  if (slot != 0) {
    TokenCache::CachedToken& c = cache.tokens[slot - 1];
    f.pos = c.next;
    last_cached_ = &c;
    return c.tok;
  }
  cache.tokens.push_back(TokenCache::CachedToken{lex_next(f.text, f.file, f.pos), {}});
  cache.tokens.back().next = f.pos;
  slot = static_cast<uint32_t>(cache.tokens.size());
  last_cached_ = &cache.tokens.back();
  return cache.tokens.back().tok;
}

[[gnu::always_inline]] inline const Token& Parser::raw_next() {
  for (;;) {
    Frame& f = frames_.back();
    LexPos before = f.pos;
    const Token& t = lex_in(f);
    if (t.kind != TokenKind::end_of_file && t.loc.offset < f.end) return t;
    f.pos = before;  // the end is never consumed
    end_token_ = Token{};
    end_token_.kind = TokenKind::end_of_file;
    end_token_.loc = t.loc;
    if (t.kind == TokenKind::end_of_file) end_token_ = t;
    // A function body ends like a file: the caller closes the frame (Parser::call_function).
    if (f.kind == FrameKind::function) return end_token_;
    if (frames_.size() == 1) {
      // The main file's end: report unclosed conditionals once, then keep returning end of file.
      if (!conds_.empty()) {
        Cond c = conds_.back();
        conds_.clear();
        error(c.opener, "missing '#end' for '#" + std::string(directive_name(c.opener)) + "' opened at " +
                            std::to_string(c.loc.line) + ":" + std::to_string(c.loc.col));
        panic_ = false;
      }
      return end_token_;
    }
    end_frame();
  }
}

[[gnu::always_inline]] inline void Parser::note_raw(PToken& p) {
  const Token& t = p.tok;
  if (t.kind == TokenKind::error) fail(t, t.error);
  if (t.kind == TokenKind::identifier) {
    p.sym = lookup_raw(t);
  } else if (t.kind == TokenKind::symbol) {
    if (t.text[0] == '{') brace_depth_++;
    if (t.text[0] == '}') brace_depth_--;
  }
}


inline PToken Parser::next() {
  // A looked-at token that is neither a directive nor a macro name comes back as it is.
  if (!pushback_.empty()) {
    PToken& top = pushback_.back();
    bool plain = top.tok.kind != TokenKind::directive &&
                 !(top.sym && std::holds_alternative<std::shared_ptr<const MacroDef>>(top.sym->data));
    if (plain) {
      PToken t = std::move(top);
      pushback_.pop_back();
      return t;
    }
  }
  return fetch(false);
}

inline const PToken& Parser::peek() {
  // A token already looked at stays on the stack; fetching it again would give the same token.
  if (pushback_.empty()) read_lookahead();
  return pushback_.back();
}

inline bool Parser::at_symbol(std::string_view s) {
  const PToken& t = peek();
  return t.tok.kind == TokenKind::symbol && same_text(t.tok.text, s);
}

inline void Parser::drop_peeked() {
  // A symbol or keyword on top of pushback_ is neither a directive nor a macro name, so next()
  // would hand it out as it is.
  pushback_.pop_back();
}

inline bool Parser::accept_symbol(std::string_view s) {
  if (!at_symbol(s)) return false;
  drop_peeked();
  return true;
}

inline bool Parser::at_keyword(std::string_view k) {
  const PToken& t = peek();
  return t.tok.kind == TokenKind::keyword && same_text(t.tok.text, k);
}

inline bool Parser::accept_keyword(std::string_view k) {
  if (!at_keyword(k)) return false;
  drop_peeked();
  return true;
}

// Token text equality helper.
inline bool is_text(const PToken& t, std::string_view s) { return same_text(t.tok.text, s); }
// True for an identifier or keyword token.
inline bool is_word(const PToken& t) {
  return t.tok.kind == TokenKind::identifier || t.tok.kind == TokenKind::keyword;
}

}  // namespace solidray

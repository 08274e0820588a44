// The scene-language interpreter (internal to lang/): a token layer that runs directives and macros,
// an expression evaluator, and recursive-descent rules for scene items. Split over several .cpp files:
// tokens.cpp (token stream, frames, symbols, diagnostics, recovery), directives.cpp, expressions.cpp,
// functions.cpp, objects.cpp, primitives.cpp, materials.cpp, patterns.cpp, builder.cpp and parser.cpp.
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
#include "imagefile/decode.h"

#include <array>
#include <cmath>
#include <initializer_list>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <unordered_map>
#include <vector>

namespace solidray {

struct SceneBuilder;
class FontFile;  // geometry/font.h

// Thrown after an error has been reported: unwinds to the statement loop, which resynchronises.
struct ParseAbort {};
// Thrown when a statement needs a value made with an unsupported feature (already reported): the
// statement is abandoned like after an error, but parsing goes on, in loops and macros too.
struct UnsupportedAbort : ParseAbort {};
// Thrown when parsing must end now (#error, a limit, too many errors).
struct ParseStop {};

// What the nesting limits count. Macro and function calls share one limit.
enum class Nesting : uint8_t { macro, function, include, expression, kCount };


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

// What follows an unsupported feature's keyword, skipped after it is reported.
enum class Skip : uint8_t {
  nothing,  // already read by the caller
  block,    // "{" ... "}"
  parens,   // "(" ... ")"
  value,    // an expression, or several separated by commas
};

// The interpreter for one parse.
class Parser {
 public:
  Parser(SourceManager& sources, DiagnosticSink& sink, const ParseOptions& options, std::string main_dir);
  // Parses the main file and returns the scene (nothing when errors were reported).
  std::optional<SceneDesc> run(int main_file);
  // Text printed by #debug.
  const std::string& messages() const { return messages_; }
  // The files '#write' wrote (whole texts, kept in memory until the parse ends).
  const std::vector<WrittenFile>& written_files() const { return written_; }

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
  [[gnu::always_inline]] void expect_symbol(std::string_view s, std::initializer_list<std::string_view> context) {
    if (!accept_symbol(s)) expect_symbol_failed(s, context);
  }
  [[noreturn]] void expect_symbol_failed(std::string_view s, std::initializer_list<std::string_view> context);
  // Reads '{' after a block keyword; returns the keyword token as the opener for messages.
  void expect_open(const PToken& keyword);
  // Reports the missing '}' of the block opened by `keyword` at the token `found`.
  [[noreturn]] void fail_unclosed(const PToken& keyword, const PToken& found);
  // Skips a balanced { ... } block whose '{' is next (or already read when `open_read`; with
  // `keyword` '[', the rest of a map entry up to its ']').
  void skip_block(const PToken& keyword, bool open_read = false);
  // Skips a balanced ( ... ) whose '(' is next.
  void skip_parens(const PToken& keyword);

  // ---- diagnostics (tokens.cpp) ----
  [[noreturn]] void fail(const Token& at, const std::string& message, std::vector<DiagnosticNote> notes = {});
  void error(const Token& at, const std::string& message, std::vector<DiagnosticNote> notes = {});
  void warn(const Token& at, const std::string& message);
  // A warning reported once per place and message: loops and macros would repeat it every pass.
  void warn_once(const Token& at, const std::string& message);
  // True when a message may search for a "did you mean" suggestion (not muted, and fewer than
  // ParseLimits::max_suggestions searched so far).
  bool want_suggestion();
  // A note without a place (why parsing stopped, what was left out).
  void note(const std::string& message);
  // Counts one token read toward ParseLimits::max_tokens; now and then also checks the memory.
  [[gnu::always_inline]] void count_token(const Token& at) {
    if (++tokens_ >= next_work_check_) work_check(at);
  }
  // Ends the parse when `bytes` more (`what`: "an array") would take the heap past
  // ParseLimits::max_memory.
  void check_memory(const Token& at, size_t bytes, const char* what);
  // Tokens read so far.
  long long tokens_read() const { return tokens_; }
  // Reports a limit reached at `at` and ends the parse (throws ParseStop).
  [[noreturn]] void stop_at_limit(const Token& at, const std::string& message);
  std::string describe(const Token& t) const;  // "'sphere'", "end of file", "number 3"
  std::string where(const SourceLoc& loc) const;  // "file:line"

  // ---- unsupported features (tokens.cpp) ----
  // Reports at `at` a use of a POV-Ray feature solidray recognises but cannot render yet:
  // "<feature> (file:line) is not supported by solidray yet", the place shown (with a note) when it
  // is written elsewhere, Diagnostic::feature set. Once per feature and place, so loops and macros
  // report it once; these errors do not count toward ParseLimits::max_errors. Does not throw: the
  // caller skips the item and parsing goes on (the scene still fails).
  void unsupported(const Token& at, const Unsupported& u);
  // Reports the feature `keyword` names ("fog 'turbulence'" with kind "fog") and skips what follows it.
  void skip_unsupported(const PToken& keyword, Skip skip, std::string kind = {});
  // Reports it (if not yet) and abandons the statement, which needs a value made with it
  // (throws UnsupportedAbort; a declaration being read then holds the feature instead).
  [[noreturn]] void fail_unsupported(const Token& at, const Unsupported& u);
  [[noreturn]] void fail_unsupported(const Unsupported& u);

  // ---- symbols (tokens.cpp) ----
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
  // #declare (`local` false) or #local; `scopes`: how many scopes were open where the declaration
  // began (a macro its value calls may not have ended yet), 0 for all.
  void declare(const std::string& name, Value v, bool local, const Token& at, size_t scopes = 0);
  // Removes the innermost visible symbol of that name (#undef, a closed data file).
  void undeclare(std::string_view name);
  std::vector<std::string_view> visible_names() const;

  // ---- expressions (expressions.cpp, functions.cpp) ----
  // These give a value made with an unsupported feature to no one: they report it and abandon
  // the statement (fail_unsupported). Only parse_rvalue hands such a value on (to be declared).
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

  // function_decl after its keyword (functions.cpp): a FunctionDef value, compiled.
  Value parse_function(const PToken& keyword) { return parse_function_decl(keyword); }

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
  // One focal blur item of a camera (aperture, blur_samples, focal_point, confidence, variance)
  // if `k` is one; returns whether it was.
  bool parse_focal_blur_item(const PToken& k, CameraDesc& c);
  // sky_sphere = "sky_sphere" "{" [ IDENT ] { pigment | "emission" colour | transform } "}" ;
  SkySphereValue parse_sky_sphere(const PToken& keyword);
  // Reads one transform item (translate/rotate/scale/matrix/transform) if next; returns whether it did.
  bool parse_transform_item(Transform* t);

  // ---- the scene being filled ----
  // The global settings so far (global_settings blocks add to them).
  const GlobalSettings& global_settings() const { return scene_.settings; }
  // The pigments pigment_map entries name so far (pigment_pattern keeps a copy).
  const std::vector<PigmentDesc>& pigment_pool() const { return scene_.pigment_pool; }
  void set_global_settings(const GlobalSettings& g) { scene_.settings = g; }
  // Adds a pigment, normal or texture used by a map entry to its pool; returns its index there.
  int add_pool_pigment(const PigmentDesc& p);
  int add_pool_normal(const NormalDesc& n);
  int add_pool_texture(Material m);
  // How many patterned textures nest in pool texture `index`, its own pattern included (0 for a
  // plain texture).
  int pool_texture_nesting(int index);

  // ---- nesting (counted by DepthGuard and frames) and the angle-bracket context ----
  // Depth of user function calls now being evaluated (x, y, z name parameters inside them).
  int function_depth() const { return depth_[static_cast<size_t>(Nesting::function)]; }
  // True directly inside '<' '>', where a bare '>' closes the vector instead of comparing.
  bool in_angle() const { return !angle_context_.empty() && angle_context_.back(); }

  // One level of expression or block nesting, counted while it lives.
  class DepthGuard {
   public:
    DepthGuard(Parser& p, const Token& at) : p_(p) { p_.enter(Nesting::expression, at); }
    ~DepthGuard() { p_.leave(Nesting::expression); }
    DepthGuard(const DepthGuard&) = delete;
    DepthGuard& operator=(const DepthGuard&) = delete;

   private:
    Parser& p_;
  };
  // While it lives, '>' closes a vector (`in_angle` true: inside '<' '>') or compares (false:
  // inside '(' ')' or '[' ']' within a vector).
  class AngleContext {
   public:
    AngleContext(Parser& p, bool in_angle) : p_(p) { p_.angle_context_.push_back(in_angle); }
    ~AngleContext() { p_.angle_context_.pop_back(); }
    AngleContext(const AngleContext&) = delete;
    AngleContext& operator=(const AngleContext&) = delete;

   private:
    Parser& p_;
  };
  // The arguments of one built-in function call, on stacks the parser reuses so that calls do not
  // allocate; popped when it goes out of scope (also on errors).
  class CallArgs {
   public:
    explicit CallArgs(Parser& p) : p_(p), values_(p.arg_values_.size()), tokens_(p.arg_tokens_.size()) {}
    [[gnu::always_inline]] ~CallArgs() {
      // Popped one by one: calls have few arguments, and this stays inline.
      while (p_.arg_values_.size() > values_) p_.arg_values_.pop_back();
      while (p_.arg_tokens_.size() > tokens_) p_.arg_tokens_.pop_back();
    }
    CallArgs(const CallArgs&) = delete;
    CallArgs& operator=(const CallArgs&) = delete;
    // An argument is pushed in two steps, its token first: evaluating it may push calls of its own.
    void push_token(const Token& at) { p_.arg_tokens_.push_back(at); }
    void push_value(Value v) { p_.arg_values_.push_back(std::move(v)); }
    size_t size() const { return p_.arg_values_.size() - values_; }
    bool empty() const { return size() == 0; }
    const Value& operator[](size_t i) const { return p_.arg_values_[values_ + i]; }
    const Token& at(size_t i) const { return p_.arg_tokens_[tokens_ + i]; }

   private:
    Parser& p_;
    size_t values_;  // where this call's arguments start on the two stacks
    size_t tokens_;
  };

  // ---- rand() streams ----
  // seed(value): a new stream; returns its number.
  double add_rand_stream(double seed);
  // rand(stream): the stream's next number in [0, 1] (POV-Ray's generator: a 32-bit LCG).
  double next_rand(double stream, const Token& at) {
    const long i = std::lround(stream);
    if (i < 0 || i >= static_cast<long>(rand_streams_.size())) fail(at, "rand() needs a stream made by seed()");
    uint32_t& s = rand_streams_[i];
    s = s * 1812433253u + 12345u;
    return static_cast<double>(s) / 4294967295.0;
  }

 private:
  SourceManager& sources_;
  DiagnosticSink& sink_;
  const ParseOptions& options_;
  const ParseLimits limits_;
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
  size_t held_frame_ = 0;  // frames_.size() while an #include reads its name (raw_next keeps it open)
  std::array<int, static_cast<size_t>(Nesting::kCount)> depth_{};  // current nesting per kind
  long long loop_iterations_ = 0;
  long long tokens_ = 0;           // tokens read (count_token)
  long long next_work_check_ = 0;  // tokens_ at which work_check runs next
  size_t heap_at_start_ = 0;       // heap in use when the parse began
  int suggestions_ = 0;            // "did you mean" searches made
  std::set<std::tuple<int, uint32_t, std::string>> warned_;  // (file, offset, message) of warn_once
  // The token budget and the memory check of count_token.
  [[gnu::noinline]] void work_check(const Token& at);
  std::vector<bool> angle_context_;  // true inside < > where '>' closes the vector
  std::string messages_;
  std::vector<WrittenFile> written_;  // '#fopen ... write/append' files, see written_files()
  std::vector<uint32_t> rand_streams_;
  std::vector<Value> arg_values_;
  std::vector<Token> arg_tokens_;
  bool panic_ = false;
  bool resync_here_ = false;  // the failing token was given back: resume right at it
  int pending_closers_ = 0;   // '}' of blocks left open by an error, ignored when they arrive
  int errors_ = 0;            // errors reported, unsupported features aside
  // Unsupported features reported: (description, file, offset) of where each is written.
  std::set<std::tuple<std::string, int, uint32_t>> unsupported_seen_;
  int unsupported_listed_ = 0;
  int unsupported_aborts_ = 0;
  int unknown_conditions_ = 0;
  Unsupported abandoned_for_;  // what the last UnsupportedAbort was thrown for
  Value abandoned_value_;      // what a declaration then holds (Parser::unsupported_value)

  // The scene under construction: each top-level object goes into it as soon as it is parsed,
  // so the parse trees of a million objects never exist at once.
  SceneDesc scene_;
  std::shared_ptr<SceneBuilder> builder_;  // shared_ptr: the type is complete in builder.cpp only
  std::shared_ptr<const TextureValue> default_texture_;
  // The bump_size of the #default normal, even one without a pattern: POV-Ray starts every new
  // normal (and every normal_map entry) as a copy of the default one.
  double default_bump_size_ = 0.5;
  double version_ = 3.7;
  bool has_version_ = false;
  std::vector<int> pool_texture_nesting_;  // per SceneDesc::texture_pool entry, -1 until asked
  int charset_ = 0;  // global_settings charset: 0 ascii, 1 utf8, 2 sys (POV-Ray's stringEncoding)
  // Fonts opened by text { }, by resolved path (shared_ptr: the type is complete in primitives.cpp).
  std::vector<std::pair<std::string, std::shared_ptr<FontFile>>> fonts_;

  // One handler per directive (directives.cpp), found through the directive token's index.
  void directive_declare(const Token& t);
  void directive_undef(const Token& t);
  void directive_if(const Token& t);
  void directive_ifdef(const Token& t);
  void directive_else(const Token& t);
  void directive_while(const Token& t);
  void directive_for(const Token& t);
  void directive_switch(const Token& t);
  void directive_case(const Token& t);
  void directive_break(const Token& t);
  void directive_end(const Token& t);
  void directive_macro(const Token& t);
  void directive_include(const Token& t);
  // Ends the parse with a diagnostic naming the cycle when `path` is a file already open.
  void check_include_cycle(const std::string& path, const Token& at);
  void directive_version(const Token& t);
  void directive_message(const Token& t);
  void directive_default(const Token& t);
  void directive_fopen(const Token& t);
  void directive_read(const Token& t);
  void directive_fclose(const Token& t);
  void directive_write(const Token& t);
  void directive_render(const Token& t);
  // The #end of a #while or #for: counts the turn and goes round again or leaves the loop.
  void end_loop(const Token& t);
  // '(' float ')' of #if/#elseif/#while; nothing when it needs an unsupported feature (reported).
  std::optional<bool> condition(const Token& directive);
  // A float a directive needs; nothing when it needs an unsupported feature (reported).
  std::optional<double> directive_float();
  // The block values of parse_rvalue (an object, pigment, ...) when `keyword` starts one.
  std::optional<Value> block_value(const PToken& keyword);
  // The value a declaration gets when reading it met an unsupported feature: the feature held in
  // the kind of value the declaration starts with (an object, pigment, texture ...), so using it
  // reports the feature rather than an unknown name.
  Value unsupported_value(const Token& first, const Unsupported& u) const;
  // Counts one more level of `what` (`name`: the macro or function called), or reports the limit
  // and ends the parse.
  void enter(Nesting what, const Token& at, std::string_view name = {}) {
    if (nested(what) >= nesting_limit(what)) nesting_limit_reached(what, at, name);
    depth_[static_cast<size_t>(what)]++;
  }
  void leave(Nesting what) { depth_[static_cast<size_t>(what)]--; }
  // Pushes a frame (a macro or function body, an included file) with its own scope, counting its
  // nesting at `at`; pop_frame removes the top one with its scope and open conditionals.
  void push_frame(Frame f, Scope scope, const Token& at);
  void pop_frame();
  // The nesting that counts toward the limit of `what` (macro and function calls count together).
  int nested(Nesting what) const {
    const auto depth = [&](Nesting n) { return depth_[static_cast<size_t>(n)]; };
    if (what == Nesting::macro || what == Nesting::function) return depth(Nesting::macro) + depth(Nesting::function);
    return depth(what);
  }
  int nesting_limit(Nesting what) const {
    switch (what) {
      case Nesting::macro:
      case Nesting::function: return limits_.max_call_depth;
      case Nesting::include: return limits_.max_include_depth;
      case Nesting::expression: return limits_.max_expression_depth;
      case Nesting::kCount: break;
    }
    return 0;
  }
  [[noreturn]] void nesting_limit_reached(Nesting what, const Token& at, std::string_view name);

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
  // Runs the directives on top of the lookahead that only end or skip a branch of an #if that
  // ran ('#end', '#else', '#elseif'), so that an expression goes on past them as in POV-Ray: a
  // macro whose value ends its '#if' ("#if (A) 1 #end") can be used in "M()*2". Others stay
  // unrun: a loop's '#end' must see the #declare before it completed.
  [[gnu::noinline]] void run_branch_ends();
  // The symbol bookkeeping of a raw token just read: its slot, the brace depth; fails on errors.
  void note_raw(PToken& p);
  // True for keywords that start a value (pi, x, on, rgb, functions ...).
  bool peek_is_value_keyword(const PToken& t) const;
  // True when the token can start an expression (for optional values after flags).
  bool starts_value(const PToken& t) const;
  // A block's leading identifier (pigment { P_Gold } / texture { Textures[i] }) as a value, if any.
  std::optional<Value> block_base();
  PToken name_token();  // next token without macro expansion or directive processing
  // Runs the directive `t` (directives.cpp).
  void handle_directive(const Token& t);
  void invoke_macro(const PToken& t, const MacroDef& m);
  // A frame reading the body [begin, end) of a macro or function in `file`, called at `call`.
  Frame body_frame(FrameKind kind, int file, LexPos begin, uint32_t end, SourceLoc call, std::string name) const;
  void parse_default_block();
  // function_decl = "function" [ "(" IDENT { "," IDENT } ")" ] "{" body "}" ;  the body is kept, not read
  Value parse_function_decl(const PToken& keyword);
  // Calls a user function: reads '(' args ')' and evaluates its compiled code with them
  // (a value made with an unsupported feature when an argument or the body needs one).
  Value call_function(const PToken& name, const FunctionDef& f);
  void skip_conditional(const Token& opener, std::initializer_list<std::string_view> stops, Token* stopped);
  void end_frame();
  // Reads a file into the source manager; kNoFile when it cannot be read.
  int open_file(const std::string& path, const SourceLoc& from);
  // The readable path of `name` (an "include file", a "data file"), or fails saying so.
  std::string resolve_include(const std::string& name, const Token& at, const char* what = "include file");
  bool path_allowed(const std::string& path) const;
  // Whether '#fopen ... write' may write `path`: below a ParseOptions::write_folders folder.
  bool write_allowed(const std::string& path) const;
  // The index in written_ of the file this parse wrote at `path`, or -1.
  int written_index(const std::string& path) const;
  std::vector<DiagnosticNote> macro_chain() const;
  void synchronize();
  // True while reading a macro body or a loop body.
  bool in_repeated_code() const {
    for (const Frame& f : frames_) if (f.kind == FrameKind::macro) return true;
    return conds_.loops() > 0;
  }
  void add_root(ObjectPtr obj, const PToken& at);
  void check_supported(const ObjectNode& obj, const PToken& at, bool direct);
  // Puts a top-level object (and the lights in it) into the scene, with the #default texture in
  // force where it was written (builder.cpp); nothing once an error was reported.
  void emit_root(const ObjectNode& obj);
  // Finishes the scene after the last statement (builder.cpp).
  void build_scene();
  std::shared_ptr<TextureValue> texture_copy(const ObjectNode& node) const;
  // Reads a texture, pigment, normal or finish item (keyword k, already taken) into the texture
  // of a part of an object (null: the #default texture), as the object's own items do.
  bool parse_part_surface_item(const PToken& k, std::shared_ptr<const TextureValue>& texture);
  const std::shared_ptr<const TextureValue>& default_texture() const { return default_texture_; }
  double default_bump_size() const { return default_bump_size_; }
  double version() const { return version_; }
  // True once the scene's own #version was read.
  bool has_version() const { return has_version_; }
  const ParseOptions& options() const { return options_; }
  const ParseLimits& limits() const { return limits_; }
  // The scene's charset as global_settings set it so far (0 ascii, 1 utf8, 2 sys).
  int& charset() { return charset_; }
  // The font file `name` names, found like an include file and opened once per parse (text { }).
  FontFile& font_file(const std::string& name, const Token& at);
  // The image file `name` names, found like an include file and decoded (lang/images.cpp); fails
  // at `at` naming the file when it is missing, outside the readable folders or unreadable.
  std::shared_ptr<const DecodedImage> read_scene_image(const std::string& name, ImageFileType type,
                                                       const ImageReadOptions& options, const Token& at);
  // #version: any one counts as given, an include file's too (POV-Ray 3.7's languageVersionSet):
  // a scene without #version that includes colors.inc, which sets 3.5 and restores `version`
  // (3.7), is a 3.7 scene to POV-Ray, with assumed_gamma 1.0 implied.
  void set_version(double v) {
    version_ = v;
    has_version_ = true;
  }
};

// The bytes of a file, or nothing when it cannot be read (tokens.cpp).
std::optional<std::string> read_file(const std::string& path);

// A count for a message: the integer when it is one a long long holds, else "1e+300", "inf", "nan".
std::string format_count(double n);

// True for a value made with an unsupported feature (already reported where it was made).
inline bool is_unsupported(const Value& v) { return std::holds_alternative<Unsupported>(v.data); }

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
    count_token(t);
    if (t.kind != TokenKind::end_of_file && t.loc.offset < f.end) return t;
    f.pos = before;  // the end is never consumed
    end_token_ = Token{};
    end_token_.kind = TokenKind::end_of_file;
    end_token_.loc = t.loc;
    if (t.kind == TokenKind::end_of_file) end_token_ = t;
    // A function body ends like a file: the caller closes the frame (Parser::call_function).
    if (f.kind == FrameKind::function) return end_token_;
    // The string of an #include looks one token past it: at the end of its frame that frame stays
    // open, so the included file nests inside it (and counts toward the include depth).
    if (held_frame_ == frames_.size()) return end_token_;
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

[[gnu::always_inline]] inline const PToken& Parser::peek() {
  // A token already looked at stays on the stack; fetching it again would give the same token.
  if (pushback_.empty()) {
    read_lookahead();
    if (pushback_.back().tok.kind == TokenKind::directive) run_branch_ends();
  }
  return pushback_.back();
}

[[gnu::always_inline]] inline bool Parser::at_symbol(std::string_view s) {
  const PToken& t = peek();
  return t.tok.kind == TokenKind::symbol && same_text(t.tok.text, s);
}

[[gnu::always_inline]] inline void Parser::drop_peeked() {
  // A symbol or keyword on top of pushback_ is neither a directive nor a macro name, so next()
  // would hand it out as it is.
  pushback_.pop_back();
}

[[gnu::always_inline]] inline bool Parser::accept_symbol(std::string_view s) {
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

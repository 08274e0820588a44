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

// A token handed to the grammar: the lexer token plus the symbol it named when it was read
// (identifiers are resolved at read time because scopes change as macros return).
struct PToken {
  Token tok;
  std::shared_ptr<Value> sym;  // set for declared identifiers
};

using Slot = std::shared_ptr<Value>;
// Hash and equality that accept string_view keys, so lookups do not build a std::string.
struct NameHash {
  using is_transparent = void;
  size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
};
using Scope = std::unordered_map<std::string, Slot, NameHash, std::equal_to<>>;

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
  bool at_symbol(std::string_view s);
  bool accept_symbol(std::string_view s);
  bool at_keyword(std::string_view k);
  bool accept_keyword(std::string_view k);
  void expect_symbol(std::string_view s, std::string_view context);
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
  std::vector<Cond> conds_;
  std::vector<PToken> pushback_;
  std::vector<Scope> scopes_;
  struct CachedToken {
    Token tok;
    LexPos next;
  };
  std::vector<std::unordered_map<uint32_t, CachedToken>> token_cache_;  // per file id
  int brace_depth_ = 0;
  int macro_depth_ = 0;
  int function_depth_ = 0;
  int include_depth_ = 0;
  long long loop_iterations_ = 0;
  int expr_depth_ = 0;
  std::vector<bool> angle_context_;  // true inside < > where '>' closes the vector
  std::string messages_;
  std::vector<uint32_t> rand_streams_;
  bool panic_ = false;
  bool resync_here_ = false;  // the failing token was given back: resume right at it
  int pending_closers_ = 0;   // '}' of blocks left open by an error, ignored when they arrive

  // The scene under construction.
  SceneDesc scene_;
  std::vector<ObjectPtr> roots_;
  std::vector<std::shared_ptr<const TextureValue>> root_default_textures_;
  std::shared_ptr<const TextureValue> default_texture_;
  double version_ = 3.7;
  bool has_version_ = false;
  bool has_assumed_gamma_ = false;
  bool has_camera_ = false;

  friend class ExprParser;

 public:
  // ---- internals shared across the .cpp files ----
  Token raw_next();
  // Lexes the next token of a frame; inside loops and macros the result is cached by position,
  // because those tokens are read again and again.
  Token lex_in(Frame& f);
  PToken fetch(bool stop_at_directive);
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
  std::string resolve_include(const std::string& name, const Token& at);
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
  const SourceManager& sources() const { return sources_; }
  SceneDesc& scene() { return scene_; }
  std::string& messages_out() { return messages_; }
  bool& has_assumed_gamma() { return has_assumed_gamma_; }
  bool& has_camera() { return has_camera_; }
  // #version: include files switch the version and restore it; only the scene's own counts as given.
  void set_version(double v) {
    version_ = v;
    if (frames_.size() == 1) has_version_ = true;
  }
};

// Word equality without a memcmp call for the one- and two-character symbols that dominate.
inline bool same_text(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  if (a.size() <= 2) return a[0] == b[0] && (a.size() == 1 || a[1] == b[1]);
  return a == b;
}
// Token text equality helper.
inline bool is_text(const PToken& t, std::string_view s) { return same_text(t.tok.text, s); }
// True for an identifier or keyword token.
inline bool is_word(const PToken& t) {
  return t.tok.kind == TokenKind::identifier || t.tok.kind == TokenKind::keyword;
}

}  // namespace solidray

// Entry points: parse a file or a text, run the statement loop with error recovery, apply the
// command-line defines and the end-of-parse rules (assumed_gamma), and render the diagnostics.
#include "lang/parser_impl.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>

namespace solidray {

std::optional<SceneDesc> Parser::run(int main_file) {
  Frame f;
  f.file = main_file;
  f.text = sources_.file(main_file).text;
  f.end = static_cast<uint32_t>(f.text.size());
  f.scope_depth = 1;
  frames_.push_back(f);

  // -D NAME=VALUE: a float when the value reads as a number, else a string.
  for (const auto& [name, value] : options_.defines) {
    if (const std::string why = define_name_error(name); !why.empty()) {
      sink_.report({Severity::error, {}, {}, why, {}});
      continue;
    }
    double d = 0;
    auto res = std::from_chars(value.data(), value.data() + value.size(), d);
    if (res.ec == std::errc() && res.ptr == value.data() + value.size()) scopes_[0][name] = Slot(Value{d, {}});
    else scopes_[0][name] = Slot(Value{value, {}});
    symbols_changed();
  }

  try {
    for (;;) {
      try {
        if (peek().tok.kind == TokenKind::end_of_file) break;
        parse_statement();
      } catch (const UnsupportedAbort&) {
        // The statement needed a value made with an unsupported feature (reported once): skip it
        // and go on, in loops and macros too, so that every feature the scene uses is listed.
        if (++unsupported_aborts_ > limits_.max_unsupported_aborts) {
          note("too many statements skipped for unsupported features; parsing stopped");
          throw ParseStop{};
        }
        panic_ = true;  // what the skipped statement would cause is muted, as after an error
        synchronize();
      } catch (const ParseAbort&) {
        // Inside a loop or a macro the same code runs again and would repeat the error; stop
        // there (POV-Ray stops at its first error anyway). Elsewhere resume at the next statement.
        if (in_repeated_code()) throw ParseStop{};
        synchronize();
      }
    }
  } catch (const ParseStop&) {
  }
  if (sink_.error_count() > 0) return std::nullopt;

  // POV-Ray 3.7: without assumed_gamma, a 3.7+ scene gets 1.0 and a warning.
  // POV-Ray 3.7 (checked with the binary): with '#version 3.7' or later and no assumed_gamma,
  // 1.0 is implied with a warning; with no #version at all, gamma correction is turned off.
  if (!scene_.settings.has_assumed_gamma) {
    LexPos start;
    SourceLoc at = lex_next(sources_.file(main_file).text, main_file, start).loc;
    if (has_version_ && version_ >= 3.7) {
      sink_.report({.severity = Severity::warning, .begin = at, .end = at,
                    .message = "assumed_gamma not specified in this POV-Ray 3.7 or later scene; using 1.0"});
      scene_.settings.assumed_gamma = 1.0;
    } else if (!has_version_) {
      sink_.report({.severity = Severity::warning, .begin = at, .end = at,
                    .message = "no #version and no assumed_gamma: gamma correction is off, as POV-Ray 3.7 "
                               "does for pre-3.7 scenes"});
    }
  }
  scene_.has_version = has_version_;
  build_scene();
  return std::move(scene_);
}

std::string define_name_error(const std::string& name) {
  const bool identifier = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_') &&
                          std::all_of(name.begin(), name.end(), [](char c) {
                            return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                          });
  if (!identifier) return "-D " + name + ": '" + name + "' is not an identifier";
  if (!is_keyword(name)) return "";
  static constexpr std::string_view kAnimation[] = {"clock", "clock_delta", "clock_on", "frame_number",
                                                    "initial_frame", "final_frame", "initial_clock", "final_clock"};
  const bool animation = std::find(std::begin(kAnimation), std::end(kAnimation), name) != std::end(kAnimation);
  return "-D " + name + ": '" + name + "' is a reserved word and cannot be declared" +
         (animation ? " (the animation options --clock, --frames, --subset and --cyclic set it)" : "");
}

namespace {

ParseResult parse_with(const std::string& text, const std::string& name, const ParseOptions& options) {
  auto sources = std::make_shared<SourceManager>();
  DiagnosticSink sink;
  int id = sources->add(name, text);
  std::string dir = std::filesystem::path(name).parent_path().string();
  Parser parser(*sources, sink, options, dir);
  ParseResult result;
  result.scene = parser.run(id);
  result.error_count = sink.error_count();
  result.warning_count = sink.warning_count();
  result.diagnostics = format_all(sink, *sources);
  result.messages = parser.messages();
  result.tokens = parser.tokens_read();
  result.written_files = parser.written_files();
  result.diagnostic_list = sink.all();
  result.sources = std::move(sources);
  return result;
}

}  // namespace

ParseResult parse_scene_file(const std::string& path, const ParseOptions& options) {
  std::optional<std::string> text = read_file(path);
  if (!text) {
    ParseResult r;
    r.error_count = 1;
    r.diagnostics = path + ": error: cannot open the scene file\n";
    // Line 0: the error is about the file as a whole, not a place in it.
    auto sources = std::make_shared<SourceManager>();
    const SourceLoc file{sources->add(path, ""), 0, 0, 0};
    Diagnostic d;
    d.begin = d.end = file;
    d.message = "cannot open the scene file";
    r.diagnostic_list.push_back(std::move(d));
    r.sources = std::move(sources);
    return r;
  }
  return parse_with(*text, path, options);
}

ParseResult parse_scene_text(const std::string& text, const std::string& name, const ParseOptions& options) {
  return parse_with(text, name, options);
}

}  // namespace solidray

// Source locations, the source manager that keeps file buffers alive, diagnostics and their sink.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace solidray {

constexpr int kNoFile = -1;

// A position in a source buffer: file id, 1-based line and column, byte offset.
struct SourceLoc {
  int file = kNoFile;
  int line = 0;
  int col = 0;
  uint32_t offset = 0;
};

// True when the location points into a real file.
inline bool is_valid(const SourceLoc& loc) { return loc.file != kNoFile; }

// One loaded buffer: its name as given, its text, and where it was included from (if anywhere).
struct SourceFile {
  std::string name;
  std::string text;
  SourceLoc included_from;  // invalid for the main file
};

// Owns every buffer for the whole parse so tokens and diagnostics can keep views into them.
class SourceManager {
 public:
  // Adds a buffer and returns its file id; `included_from` builds the include chain.
  int add(std::string name, std::string text, SourceLoc included_from = {});
  // The buffer with this id.
  const SourceFile& file(int id) const { return *files_[id]; }
  // Number of buffers loaded so far.
  int size() const { return static_cast<int>(files_.size()); }
  // The text of the 1-based line that holds `loc` (without its newline).
  std::string_view line_text(const SourceLoc& loc) const;
  // "name:line:col" for the location; "name:line" when `with_col` is false.
  std::string describe(const SourceLoc& loc, bool with_col = true) const;

 private:
  std::vector<std::unique_ptr<SourceFile>> files_;  // stable addresses: views point into them
};

enum class Severity { note, warning, error };

// "note", "warning" or "error", as diagnostics print it.
const char* severity_name(Severity s);

// A note attached to a diagnostic, with its own location (may be invalid for a plain note).
struct DiagnosticNote {
  SourceLoc loc;
  std::string message;
};

// One message: severity, the span [begin, end) it is about, text and notes.
struct Diagnostic {
  Severity severity = Severity::error;
  SourceLoc begin;
  SourceLoc end;  // one past the last character; equal to begin for a single caret
  std::string message;
  std::vector<DiagnosticNote> notes;
  // Set on errors about a POV-Ray feature solidray recognises but cannot render yet: the feature's
  // keyword ("text", "radiosity", "#fopen write"); empty for every other diagnostic.
  std::string feature;
};

// Collects diagnostics during a parse; the parser decides what to report, the sink only stores.
class DiagnosticSink {
 public:
  // Stores a diagnostic.
  void report(Diagnostic d);
  // All diagnostics in the order reported.
  const std::vector<Diagnostic>& all() const { return diagnostics_; }
  // Number of errors reported.
  int error_count() const { return errors_; }
  // Number of warnings reported.
  int warning_count() const { return warnings_; }

 private:
  std::vector<Diagnostic> diagnostics_;
  int errors_ = 0;
  int warnings_ = 0;
};

// Renders one diagnostic: include chain, "file:line:col: error: msg", the source line, caret and tildes, notes.
std::string format_diagnostic(const Diagnostic& d, const SourceManager& sources);
// Renders every diagnostic of the sink, in order.
std::string format_all(const DiagnosticSink& sink, const SourceManager& sources);
// Levenshtein distance between two words (for "did you mean").
int edit_distance(std::string_view a, std::string_view b);
// The candidate closest to `word` if it is close enough to be a likely typo, else "".
std::string closest_match(std::string_view word, const std::vector<std::string_view>& candidates);

}  // namespace solidray

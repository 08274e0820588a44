// Source buffers and their lines, the diagnostic sink, rendering a diagnostic (include chain,
// file:line:col, the source line with caret and tildes, notes), and "did you mean" by edit distance.
#include "lang/diagnostics.h"

// GCC 12 reports a false -Wrestrict inside libstdc++ for `"literal" + std::string` (GCC bug 105329);
// messages are built that way throughout the parser, so the warning is silenced for these files only.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <algorithm>

namespace solidray {

int SourceManager::add(std::string name, std::string text, SourceLoc included_from) {
  files_.push_back(std::make_unique<SourceFile>(SourceFile{std::move(name), std::move(text), included_from}));
  return static_cast<int>(files_.size()) - 1;
}

std::string_view SourceManager::line_text(const SourceLoc& loc) const {
  if (!is_valid(loc) || loc.file >= size()) return {};
  const std::string& text = files_[loc.file]->text;
  // The offset is exact; walk back to the line start and forward to its end.
  size_t at = std::min<size_t>(loc.offset, text.size());
  size_t begin = at;
  while (begin > 0 && text[begin - 1] != '\n') begin--;
  size_t end = at;
  while (end < text.size() && text[end] != '\n' && text[end] != '\r') end++;
  return std::string_view(text).substr(begin, end - begin);
}

std::string SourceManager::describe(const SourceLoc& loc, bool with_col) const {
  if (!is_valid(loc) || loc.file >= size()) return "<command line>";
  std::string out = files_[loc.file]->name + ":" + std::to_string(loc.line);
  if (with_col) out += ":" + std::to_string(loc.col);
  return out;
}

void DiagnosticSink::report(Diagnostic d) {
  if (d.severity == Severity::error) errors_++;
  if (d.severity == Severity::warning) warnings_++;
  diagnostics_.push_back(std::move(d));
}

const char* severity_name(Severity s) {
  switch (s) {
    case Severity::note: return "note";
    case Severity::warning: return "warning";
    case Severity::error: return "error";
  }
  return "error";
}

namespace {

// The quoted source line and a caret line; whitespace before the caret copies the source's tabs so
// the caret lines up in any tab width.
void append_excerpt(std::string& out, const SourceLoc& begin, const SourceLoc& end, const SourceManager& sources) {
  if (!is_valid(begin)) return;
  std::string_view line = sources.line_text(begin);
  size_t col = static_cast<size_t>(std::max(begin.col, 1)) - 1;
  // A long line (a generated mesh on one line) is quoted as a window around the caret, with
  // "..." where it was cut.
  constexpr size_t kBefore = 60, kAfter = 100;
  bool cut_front = false, cut_back = false;
  if (line.size() > kBefore + kAfter) {
    const size_t at = std::min(col, line.size());
    const size_t from = at > kBefore ? at - kBefore : 0;
    const size_t to = std::min(line.size(), at + kAfter);
    cut_front = from > 0;
    cut_back = to < line.size();
    line = line.substr(from, to - from);
    col = at - from;
  }
  if (cut_front) out += "...";
  out += line;
  if (cut_back) out += "...";
  out += '\n';
  if (cut_front) out += "   ";
  for (size_t i = 0; i < col; i++) out += (i < line.size() && line[i] == '\t') ? '\t' : ' ';
  out += '^';
  // Tildes only within the same line as the caret.
  if (end.file == begin.file && end.offset > begin.offset + 1) {
    size_t len = std::min<size_t>(end.offset - begin.offset, line.size() > col ? line.size() - col : 1);
    for (size_t i = 1; i < len; i++) out += '~';
  }
  out += '\n';
}

// "in file included from a.scene:2:1" lines, innermost first.
void append_include_chain(std::string& out, const SourceLoc& loc, const SourceManager& sources) {
  if (!is_valid(loc) || loc.file >= sources.size()) return;
  SourceLoc from = sources.file(loc.file).included_from;
  int guard = 0;
  while (is_valid(from) && guard++ < 256) {
    out += "in file included from " + sources.describe(from) + "\n";
    from = sources.file(from.file).included_from;
  }
}

}  // namespace

std::string format_diagnostic(const Diagnostic& d, const SourceManager& sources) {
  std::string out;
  append_include_chain(out, d.begin, sources);
  out += sources.describe(d.begin) + ": " + severity_name(d.severity) + ": " + d.message + "\n";
  append_excerpt(out, d.begin, d.end, sources);
  for (const DiagnosticNote& n : d.notes) {
    if (is_valid(n.loc)) {
      out += sources.describe(n.loc) + ": note: " + n.message + "\n";
      append_excerpt(out, n.loc, n.loc, sources);
    } else {
      out += "note: " + n.message + "\n";
    }
  }
  return out;
}

std::string format_all(const DiagnosticSink& sink, const SourceManager& sources) {
  std::string out;
  for (const Diagnostic& d : sink.all()) out += format_diagnostic(d, sources);
  return out;
}

int edit_distance(std::string_view a, std::string_view b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); j++) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); i++) {
    int diag = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); j++) {
      int up = row[j];
      int cost = (a[i - 1] == b[j - 1]) ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + cost});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string closest_match(std::string_view word, const std::vector<std::string_view>& candidates) {
  // A third of the word's length (at least 1, at most 3) separates typos from different words.
  int limit = std::clamp(static_cast<int>(word.size()) / 3, 1, 3);
  std::string_view best;
  int best_distance = limit + 1;
  for (std::string_view c : candidates) {
    if (c == word) continue;
    int dist = edit_distance(word, c);
    if (dist < best_distance) {
      best_distance = dist;
      best = c;
    }
  }
  return std::string(best);
}

}  // namespace solidray

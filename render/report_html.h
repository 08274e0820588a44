// The HTML pages of `solidray compare`: report.html for one scene (a viewer with zoom in step,
// flip, blink and the heat map) and summary.html for a corpus (a table to sort and filter).
// Each page is one self-contained file: images inline as data URLs, script and style inline.
#pragma once

#include "render/compare.h"
#include "render/corpus.h"

#include <string>
#include <utility>
#include <vector>

namespace solidray {

// A label and its value, both plain text.
using TextRow = std::pair<std::string, std::string>;

// Everything report.html shows about one comparison; text is plain (the page escapes it).
struct ComparePage {
  std::string scene_name;  // the scene's file name, the page's title
  std::string scene_path;
  bool pass = false;
  ImageMetrics metrics;          // the worst pixels are marked from here
  int width = 0, height = 0;     // the images' size
  std::string povray_png;        // the bytes of povray.png
  std::string solidray_png;      // of solidray.png
  std::string heat_png;          // of diff.png (the heat map)
  std::string scale_png;         // the heat map's colour bar, left (no difference) to right
  double scale_full = 32.0;      // the error (of 255) at the colour bar's right end
  std::vector<TextRow> numbers;  // the metrics against the bar, rounded for people
  std::vector<std::string> povray_command;    // the povray command line, one argument each
  std::vector<std::string> solidray_command;  // a solidray command line that renders solidray.png
  std::vector<TextRow> settings;              // size, anti-aliasing, threads, include folders, ...
  std::vector<std::string> povray_warnings;   // from povray.log
  std::vector<std::string> solidray_warnings; // from solidray.log
};

// One scene of a corpus summary.
struct CorpusRow {
  std::string scene;    // its path below the corpus folder
  std::string outcome;  // matched, differs, unsupported, ...
  std::string detail;
  double seconds = 0.0;
  double psnr = -1.0;       // dB when it was compared (infinite when identical), else -1
  std::string report_href;  // its report.html relative to the summary, or "" when it has none
};

// What summary.html shows.
struct CorpusPage {
  std::string dir;   // the corpus folder
  std::string size;  // "160x120" or "check only"
  std::vector<std::pair<std::string, int>> counts;  // outcome and its number of scenes, in order
  std::vector<FeatureCount> blockers;
  std::vector<CorpusRow> rows;
};

// report.html for one comparison.
std::string compare_report_html(const ComparePage& page);
// summary.html for a corpus run.
std::string corpus_summary_html(const CorpusPage& page);

// Text made safe for HTML element content and quoted attribute values.
std::string html_escape(const std::string& text);
// A number for people: `digits` significant digits (at least the units), no exponent for everyday
// sizes; "∞" for infinity.
std::string round_for_people(double value, int digits = 3);
// A command line as one would type it in a POSIX shell (arguments quoted where needed).
std::string shell_command(const std::vector<std::string>& args);
// The warnings in POV-Ray's console output, each with its continuation lines joined.
std::vector<std::string> povray_log_warnings(const std::string& log);
// The warnings solidray printed (`file:line:col: warning: ...` lines and `solidray: warning: ...`).
std::vector<std::string> solidray_log_warnings(const std::string& log);
// The warnings of a `--json` diagnostics document, each as `file:line:col: warning: message`.
std::vector<std::string> solidray_json_warnings(const std::string& json);

}  // namespace solidray

#include "render/report_html.h"

#include "render/json.h"
#include "render/process.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace solidray {

// The pages' style and scripts (render/report_assets.cpp).
extern const char* const kReportStyle;
extern const char* const kCompareScript;
extern const char* const kCorpusScript;

namespace {

std::string base64(const std::string& bytes) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = uint8_t(bytes[i]) << 16 | uint8_t(bytes[i + 1]) << 8 | uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; k--) out += kTable[(v >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = uint8_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= uint8_t(bytes[i + 1]) << 8;
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kTable[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string png_data_url(const std::string& png) { return "data:image/png;base64," + base64(png); }

// JSON placed inside a <script> element: "</" would end the element, so it is written "<\/".
std::string script_safe(std::string json) {
  for (size_t at = 0; (at = json.find("</", at)) != std::string::npos; at += 3) json.replace(at, 2, "<\\/");
  return json;
}

// The page's head: title, style.
std::string page_head(const std::string& title) {
  return "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html_escape(title) +
         "</title><style>" + kReportStyle + "</style></head>\n<body>\n";
}

std::string table_rows(const std::vector<TextRow>& rows) {
  std::string out;
  for (const auto& [label, value] : rows) out += "<tr><th>" + html_escape(label) + "</th><td>" + html_escape(value) + "</td></tr>";
  return out;
}

// The viewer: its buttons, the three side-by-side panes, the single pane of flip, blink and heat
// map, the colour bar and the pixel readout.
std::string viewer_section(const ComparePage& page) {
  std::ostringstream html;
  html << "<section id=\"viewer\"><div id=\"toolbar\">"
       << "<span class=\"group\">view <button data-view=\"side\" title=\"s\">side by side</button>"
       << "<button data-view=\"flip\" title=\"f or space flips\">flip</button>"
       << "<button data-view=\"blink\" title=\"b\">blink</button>"
       << "<button data-view=\"heat\" title=\"h\">heat map</button></span>"
       << "<span class=\"group\">zoom <button id=\"zoom-out\" title=\"-\">&minus;</button>"
       << "<output id=\"zoom-label\">fit</output><button id=\"zoom-in\" title=\"+\">+</button>"
       << "<button id=\"zoom-fit\" title=\"0\">fit</button><button id=\"zoom-1\" title=\"1\">1:1</button></span>"
       << "<label class=\"group\"><input type=\"checkbox\" id=\"marks\" checked> mark the worst pixels (m)</label>"
       << "</div>\n<div id=\"side\" class=\"panes\">";
  for (const char* key : {"povray", "solidray", "heat"})
    html << "<figure class=\"pane\" data-shows=\"" << key << "\"><canvas></canvas><figcaption></figcaption></figure>";
  html << "</div>\n<div id=\"single-wrap\" class=\"panes\"><figure class=\"pane\" id=\"single\" data-shows=\"povray\">"
       << "<canvas></canvas><figcaption></figcaption></figure></div>\n"
       << "<div id=\"scale\"><span>0</span><img id=\"scale-bar\" alt=\"colour bar\" src=\"" << png_data_url(page.scale_png)
       << "\"><span>" << round_for_people(page.scale_full) << "/255 and more</span> <span class=\"note\">largest channel"
       << " difference per pixel</span></div>\n<p id=\"readout\">Point at a pixel to read both values; drag to pan,"
       << " wheel to zoom (all panes in step).</p></section>\n";
  return html.str();
}

// The worst pixels, each a link that centres the viewer on it.
std::string worst_section(const ImageMetrics& m) {
  std::ostringstream html;
  html << "<section id=\"worst\"><h2>Worst pixels</h2>";
  if (m.worst.empty()) html << "<p>No pixel differs.</p>";
  html << "<ol>";
  for (size_t i = 0; i < m.worst.size(); i++)
    html << "<li><a href=\"#\" data-index=\"" << i << "\">(" << m.worst[i].x << ", " << m.worst[i].y << "): "
         << round_for_people(m.worst[i].error) << "/255</a></li>";
  html << "</ol></section>\n";
  return html.str();
}

std::string warning_list(const char* id, const std::vector<std::string>& warnings) {
  if (warnings.empty()) return std::string("<p id=\"") + id + "\">none</p>";
  std::string out = std::string("<ul id=\"") + id + "\">";
  for (const std::string& w : warnings) out += "<li>" + html_escape(w) + "</li>";
  return out + "</ul>";
}

// Both command lines, the settings and both renderers' warnings, with links to their logs.
std::string runs_section(const ComparePage& page) {
  std::ostringstream html;
  html << "<section id=\"commands\"><h2>Command lines</h2><h3>POV-Ray</h3><pre id=\"povray-command\">"
       << html_escape(shell_command(page.povray_command)) << "</pre><h3>solidray</h3><pre id=\"solidray-command\">"
       << html_escape(shell_command(page.solidray_command)) << "</pre><h3>Settings</h3><table>"
       << table_rows(page.settings) << "</table></section>\n<section id=\"warnings\"><h2>Warnings</h2>"
       << "<h3>POV-Ray (" << page.povray_warnings.size() << ") &middot; <a href=\"povray.log\">povray.log</a></h3>"
       << warning_list("povray-warnings", page.povray_warnings) << "<h3>solidray (" << page.solidray_warnings.size()
       << ") &middot; <a href=\"solidray.log\">solidray.log</a></h3>" << warning_list("solidray-warnings", page.solidray_warnings)
       << "</section>\n";
  return html.str();
}

// The data the viewer's script reads: sizes, the worst pixels, the colour bar's range.
std::string compare_data_json(const ComparePage& page) {
  std::ostringstream json;
  json << "{\"width\": " << page.width << ", \"height\": " << page.height << ", \"scaleFull\": " << page.scale_full
       << ", \"worst\": [";
  for (size_t i = 0; i < page.metrics.worst.size(); i++)
    json << (i ? ", " : "") << "{\"x\": " << page.metrics.worst[i].x << ", \"y\": " << page.metrics.worst[i].y
         << ", \"error\": " << page.metrics.worst[i].error << "}";
  json << "]}";
  return json.str();
}

// The corpus table's rows; each cell carries the value it sorts by.
std::string corpus_rows(const std::vector<CorpusRow>& rows) {
  std::ostringstream html;
  for (const CorpusRow& r : rows) {
    html << "<tr data-outcome=\"" << html_escape(r.outcome) << "\"><td data-sort=\"" << html_escape(r.scene) << "\">";
    if (r.report_href.empty()) html << html_escape(r.scene);
    else html << "<a href=\"" << html_escape(r.report_href) << "\">" << html_escape(r.scene) << "</a>";
    const std::string psnr_sort = r.psnr < 0 ? "-1" : std::isfinite(r.psnr) ? std::to_string(r.psnr) : "1e308";
    const std::string psnr_text = r.psnr < 0 ? "" : std::isfinite(r.psnr) ? round_for_people(r.psnr) : "identical";
    html << "</td><td data-sort=\"" << html_escape(r.outcome) << "\" class=\"outcome " << html_escape(r.outcome)
         << "\">" << html_escape(r.outcome) << "</td><td data-sort=\"" << psnr_sort << "\">" << psnr_text
         << "</td><td data-sort=\"" << r.seconds << "\">" << round_for_people(r.seconds, 2) << "</td><td data-sort=\""
         << html_escape(r.detail) << "\">" << html_escape(r.detail) << "</td></tr>\n";
  }
  return html.str();
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string round_for_people(double value, int digits) {
  if (std::isnan(value)) return "?";
  if (std::isinf(value)) return value > 0 ? "∞" : "-∞";
  char buffer[64];
  const double magnitude = std::abs(value);
  if (magnitude >= std::pow(10.0, digits)) std::snprintf(buffer, sizeof buffer, "%.0f", value);
  else if (magnitude != 0.0 && magnitude < 1e-4) std::snprintf(buffer, sizeof buffer, "%.*e", std::max(0, digits - 1), value);
  else std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string shell_command(const std::vector<std::string>& args) {
  std::string out;
  for (const std::string& a : args) {
    bool plain = !a.empty();
    for (char c : a)
      if (!(std::isalnum(uint8_t(c)) || std::string_view("_@%+=:,./-").find(c) != std::string_view::npos)) plain = false;
    if (!out.empty()) out += ' ';
    out += plain ? a : shell_quote(a);
  }
  return out;
}

std::vector<std::string> povray_log_warnings(const std::string& log) {
  std::vector<std::string> warnings;
  bool in_warning = false;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // A warning starts with its kind ("Parse Warning:", "File 'x' line 4: Parse Warning: ...",
    // "Possible Parse Error: ..."); POV-Ray wraps it onto lines that begin with a space.
    if (line.find("Warning:") != std::string::npos || line.rfind("Possible ", 0) == 0) {
      warnings.push_back(line);
      in_warning = true;
    } else if (in_warning && line.size() > 1 && line[0] == ' ' && line.find_first_not_of(' ') != std::string::npos) {
      warnings.back() += line;
    } else {
      in_warning = false;
    }
  }
  return warnings;
}

std::vector<std::string> solidray_log_warnings(const std::string& log) {
  std::vector<std::string> warnings;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);)
    if (line.find(": warning: ") != std::string::npos) warnings.push_back(line);
  return warnings;
}

std::vector<std::string> solidray_json_warnings(const std::string& json) {
  std::vector<std::string> warnings;
  const std::optional<JsonValue> doc = parse_json(json);
  const JsonValue* list = doc ? json_member(*doc, "diagnostics") : nullptr;
  if (!list || list->kind != JsonValue::Kind::array) return warnings;
  for (const JsonValue& d : list->array) {
    if (json_string_member(d, "severity") != "warning") continue;
    const JsonValue* line = json_member(d, "line");
    const JsonValue* col = json_member(d, "col");
    warnings.push_back(json_string_member(d, "file") + ":" + std::to_string(line ? int(line->number) : 0) + ":" +
                       std::to_string(col ? int(col->number) : 0) + ": warning: " + json_string_member(d, "message"));
  }
  return warnings;
}

std::string compare_report_html(const ComparePage& page) {
  std::ostringstream html;
  html << page_head("solidray vs POV-Ray: " + page.scene_name) << "<header><h1>" << html_escape(page.scene_name)
       << ": <span id=\"verdict\" class=\"" << (page.pass ? "pass\">match" : "fail\">differs") << "</span></h1><p class=\"path\">"
       << html_escape(page.scene_path) << "</p></header>\n"
       << viewer_section(page) << "<div class=\"columns\"><section id=\"numbers\"><h2>Numbers</h2><table>"
       << table_rows(page.numbers) << "</table><p class=\"note\">Rounded; the exact values are in "
       << "<a href=\"metrics.json\">metrics.json</a>.</p></section>\n"
       << worst_section(page.metrics) << "</div>\n" << runs_section(page);
  // The pictures the canvases draw, decoded once by the browser.
  html << "<div hidden>";
  for (const auto& [id, png] : {std::pair{"img-povray", &page.povray_png}, std::pair{"img-solidray", &page.solidray_png},
                                std::pair{"img-heat", &page.heat_png}})
    html << "<img id=\"" << id << "\" alt=\"\" src=\"" << png_data_url(*png) << "\">";
  html << "</div>\n<script>const REPORT = " << script_safe(compare_data_json(page)) << ";\n"
       << kCompareScript << "</script>\n</body></html>\n";
  return html.str();
}

std::string corpus_summary_html(const CorpusPage& page) {
  std::ostringstream html;
  html << page_head("solidray corpus: " + page.dir) << "<h1>solidray corpus: " << html_escape(page.dir) << "</h1><p>"
       << html_escape(page.size) << "</p><table id=\"counts\">";
  for (const auto& [outcome, count] : page.counts)
    html << "<tr><th><a href=\"#\" data-outcome=\"" << html_escape(outcome) << "\">" << html_escape(outcome)
         << "</a></th><td>" << count << "</td></tr>";
  html << "</table><h2>Unsupported features</h2><table><tr><th>scenes it alone blocks</th><th>scenes that use it</th>"
       << "<th>feature</th></tr>";
  for (const FeatureCount& f : page.blockers)
    html << "<tr><td>" << f.alone << "</td><td>" << f.uses << "</td><td>" << html_escape(f.feature) << "</td></tr>";
  html << "</table><h2>Scenes</h2><div id=\"filters\"><label>filter <input id=\"filter\" type=\"search\" "
       << "placeholder=\"scene or detail\"></label> <label>outcome <select id=\"outcome-filter\"><option value=\"\">"
       << "all</option>";
  for (const auto& [outcome, count] : page.counts)
    html << "<option value=\"" << html_escape(outcome) << "\">" << html_escape(outcome) << "</option>";
  html << "</select></label> <output id=\"shown-count\"></output></div>\n<table id=\"scenes\"><thead><tr>"
       << "<th data-type=\"text\"><button>scene</button></th><th data-type=\"text\"><button>outcome</button></th>"
       << "<th data-type=\"number\"><button>PSNR (dB)</button></th><th data-type=\"number\"><button>seconds</button></th>"
       << "<th data-type=\"text\"><button>detail</button></th></tr></thead><tbody>\n"
       << corpus_rows(page.rows) << "</tbody></table>\n<script>" << kCorpusScript << "</script>\n</body></html>\n";
  return html.str();
}

}  // namespace solidray

#include "render/corpus.h"

#include "render/cli.h"
#include "render/process.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace solidray {
namespace fs = std::filesystem;

namespace {

enum class Outcome { parsed, matched, differs, unsupported, error, povray_failed, crash, timeout };

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::parsed: return "parsed";
    case Outcome::matched: return "matched";
    case Outcome::differs: return "differs";
    case Outcome::unsupported: return "unsupported";
    case Outcome::error: return "error";
    case Outcome::povray_failed: return "povray failed";
    case Outcome::crash: return "crash";
    case Outcome::timeout: return "timeout";
  }
  return "?";
}

struct SceneResult {
  std::string path;
  Outcome outcome = Outcome::error;
  std::string detail;  // the blocking feature, the first error line, or the PSNR
  double seconds = 0.0;
};

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The feature named in a "... is not supported by solidray yet" diagnostic, or "": the quoted
// text before "is not supported", without a trailing "(file:line)".
std::string unsupported_feature(const std::string& log) {
  const size_t at = log.find("is not supported by solidray");
  if (at == std::string::npos) return "";
  const size_t line_start = log.rfind('\n', at) == std::string::npos ? 0 : log.rfind('\n', at) + 1;
  std::string text = log.substr(line_start, at - line_start);
  const size_t error = text.find("error: ");
  if (error != std::string::npos) text = text.substr(error + 7);
  while (!text.empty() && text.back() == ' ') text.pop_back();
  if (!text.empty() && text.back() == ')') {
    const size_t open = text.rfind(" (");
    if (open != std::string::npos) text = text.substr(0, open);
  }
  // Strip the quotes around a single quoted name ('text'), not those of "'a' in 'b'".
  const bool quoted = text.size() >= 2 && (text.front() == '\'' || text.front() == '`') && text.back() == text.front();
  if (quoted && text.find(text.front(), 1) == text.size() - 1) text = text.substr(1, text.size() - 2);
  return text.empty() ? "unnamed feature" : text;
}

std::string first_error(const std::string& log) {
  const size_t at = log.find("error:");
  if (at == std::string::npos) return "";
  const size_t end = log.find('\n', at);
  return log.substr(at + 7, end == std::string::npos ? std::string::npos : end - at - 7);
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') { out += "\\n"; continue; }
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

SceneResult run_scene(const CorpusRequest& request, const fs::path& scene, const fs::path& scene_out) {
  SceneResult r;
  r.path = scene.string();
  fs::create_directories(scene_out);
  const fs::path check_log = scene_out / "check.log";
  const ChildResult check = run_child({request.self, "check", scene.string()}, "", check_log, request.time_limit);
  r.seconds = check.seconds;
  const std::string log = read_text(check_log);
  if (check.timed_out) {
    r.outcome = Outcome::timeout;
    r.detail = "check";
    return r;
  }
  if (check.signal) {
    r.outcome = Outcome::crash;
    r.detail = "signal " + std::to_string(check.signal) + " in check";
    return r;
  }
  if (check.exit_code != kExitOk) {
    const std::string feature = unsupported_feature(log);
    r.outcome = feature.empty() ? Outcome::error : Outcome::unsupported;
    r.detail = feature.empty() ? first_error(log) : feature;
    return r;
  }
  if (request.check_only) {
    r.outcome = Outcome::parsed;
    return r;
  }
  const fs::path compare_log = scene_out / "compare.log";
  const ChildResult cmp = run_child({request.self, "compare", scene.string(), "--width", std::to_string(request.width),
                                     "--height", std::to_string(request.height), "--threads", "2", "--quiet",
                                     "--out", scene_out.string()},
                                    "", compare_log, request.time_limit);
  r.seconds += cmp.seconds;
  const std::string clog = read_text(compare_log);
  if (cmp.timed_out) {
    r.outcome = Outcome::timeout;
    r.detail = "render";
  } else if (cmp.signal) {
    r.outcome = Outcome::crash;
    r.detail = "signal " + std::to_string(cmp.signal) + " in render";
  } else if (cmp.exit_code == kExitOk || cmp.exit_code == kExitImagesDiffer) {
    r.outcome = cmp.exit_code == kExitOk ? Outcome::matched : Outcome::differs;
    const std::string metrics = read_text(scene_out / "metrics.json");
    const size_t at = metrics.find("\"psnr\": ");
    r.detail = at == std::string::npos ? "" : "PSNR " + metrics.substr(at + 8, metrics.find(',', at) - at - 8);
  } else if (clog.find("povray failed") != std::string::npos) {
    r.outcome = Outcome::povray_failed;
    r.detail = "see " + (scene_out / "povray.log").string();
  } else {
    const std::string feature = unsupported_feature(clog);
    r.outcome = feature.empty() ? Outcome::error : Outcome::unsupported;
    r.detail = feature.empty() ? first_error(clog) : feature;
  }
  return r;
}

}  // namespace

int run_corpus(const CorpusRequest& request) {
  std::vector<fs::path> scenes;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(request.dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string ext = it->path().extension().string();
    if (it->is_regular_file() && (ext == ".pov" || ext == ".scene")) scenes.push_back(it->path());
  }
  if (ec) {
    std::fprintf(stderr, "solidray: error: cannot read '%s': %s\n", request.dir.c_str(), ec.message().c_str());
    return kExitIoError;
  }
  std::sort(scenes.begin(), scenes.end());
  fs::create_directories(request.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "solidray: error: cannot create '%s'\n", request.out_dir.c_str());
    return kExitIoError;
  }

  std::vector<SceneResult> results;
  std::map<Outcome, int> counts;
  std::map<std::string, int> blockers;
  for (size_t i = 0; i < scenes.size(); i++) {
    const fs::path rel = fs::relative(scenes[i], request.dir);
    std::string name = rel.string();
    std::replace(name.begin(), name.end(), '/', '_');
    SceneResult r = run_scene(request, scenes[i], fs::path(request.out_dir) / fs::path(name).stem());
    r.path = rel.string();
    counts[r.outcome]++;
    if (r.outcome == Outcome::unsupported) blockers[r.detail]++;
    std::fprintf(stderr, "[%zu/%zu] %-50s %-13s %s\n", i + 1, scenes.size(), r.path.c_str(), outcome_name(r.outcome),
                 r.detail.c_str());
    results.push_back(r);
  }

  std::vector<std::pair<std::string, int>> ranking(blockers.begin(), blockers.end());
  std::stable_sort(ranking.begin(), ranking.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::vector<Outcome> order = {Outcome::matched, Outcome::differs, Outcome::unsupported, Outcome::error,
                                Outcome::povray_failed, Outcome::crash, Outcome::timeout};
  if (request.check_only) order = {Outcome::parsed, Outcome::unsupported, Outcome::error, Outcome::crash, Outcome::timeout};

  std::ostringstream txt;
  txt << "solidray corpus: " << request.dir << " (" << scenes.size() << " scenes, "
      << (request.check_only ? "check only" : std::to_string(request.width) + "x" + std::to_string(request.height))
      << ")\n\n";
  for (Outcome o : order) txt << "  " << outcome_name(o) << ": " << counts[o] << "\n";
  txt << "\nunsupported features by scenes blocked:\n";
  for (const auto& [feature, n] : ranking) txt << "  " << n << "  " << feature << "\n";
  txt << "\nscenes:\n";
  for (const SceneResult& r : results)
    txt << "  " << r.path << "  " << outcome_name(r.outcome) << "  " << r.detail << "\n";
  std::ofstream(fs::path(request.out_dir) / "summary.txt") << txt.str();

  std::ostringstream json;
  json << "{\n  \"dir\": \"" << json_escape(request.dir) << "\",\n  \"scenes\": " << scenes.size() << ",\n  \"counts\": {";
  bool first = true;
  for (Outcome o : order) json << (first ? "" : ", ") << "\"" << outcome_name(o) << "\": " << counts[o], first = false;
  json << "},\n  \"blockers\": [";
  first = true;
  for (const auto& [feature, n] : ranking)
    json << (first ? "" : ", ") << "{\"feature\": \"" << json_escape(feature) << "\", \"scenes\": " << n << "}", first = false;
  json << "],\n  \"results\": [\n";
  for (size_t i = 0; i < results.size(); i++)
    json << "    {\"scene\": \"" << json_escape(results[i].path) << "\", \"outcome\": \"" << outcome_name(results[i].outcome)
         << "\", \"detail\": \"" << json_escape(results[i].detail) << "\", \"seconds\": " << results[i].seconds << "}"
         << (i + 1 < results.size() ? ",\n" : "\n");
  json << "  ]\n}\n";
  std::ofstream(fs::path(request.out_dir) / "summary.json") << json.str();

  std::ofstream html(fs::path(request.out_dir) / "summary.html");
  html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>solidray corpus</title><style>"
       << "body{font-family:sans-serif;margin:2em}td,th{padding:2px 10px;text-align:left}</style></head><body>"
       << "<h1>solidray corpus: " << html_escape(request.dir) << "</h1><table>";
  for (Outcome o : order) html << "<tr><th>" << outcome_name(o) << "</th><td>" << counts[o] << "</td></tr>";
  html << "</table><h2>Unsupported features by scenes blocked</h2><table>";
  for (const auto& [feature, n] : ranking) html << "<tr><td>" << n << "</td><td>" << html_escape(feature) << "</td></tr>";
  html << "</table><h2>Scenes</h2><table><tr><th>scene</th><th>outcome</th><th>detail</th><th>seconds</th></tr>";
  for (const SceneResult& r : results)
    html << "<tr><td>" << html_escape(r.path) << "</td><td>" << outcome_name(r.outcome) << "</td><td>"
         << html_escape(r.detail) << "</td><td>" << r.seconds << "</td></tr>";
  html << "</table></body></html>\n";

  std::fputs(txt.str().substr(0, txt.str().find("\nscenes:")).c_str(), stdout);
  std::fputs("\n", stdout);
  // A crash or a timeout is a failure of solidray whatever the scene asks for.
  return counts[Outcome::crash] + counts[Outcome::timeout] > 0 ? kExitImagesDiffer : kExitOk;
}

}  // namespace solidray

#include "render/corpus.h"

#include "render/cli.h"
#include "render/json.h"
#include "render/process.h"
#include "render/report_html.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace solidray {
namespace fs = std::filesystem;

namespace {

enum class Outcome { parsed, matched, matched_sampled, differs, unsupported, error, povray_failed, crash, timeout };

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::parsed: return "parsed";
    case Outcome::matched: return "matched";
    case Outcome::matched_sampled: return "matched (sampled)";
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
  std::string detail;  // the unsupported features, the first error, or the PSNR
  SceneErrors errors;  // when it stopped with errors
  double seconds = 0.0;
  double psnr = -1.0;   // dB when compared (infinite when identical), else -1
  std::string folder;   // its folder below the output folder
};

std::string join(const std::vector<std::string>& words, const char* separator) {
  std::string out;
  for (size_t i = 0; i < words.size(); i++) out += (i ? separator : "") + words[i];
  return out;
}

// The outcome of a scene whose child stopped with errors, from the diagnostics it printed with
// --json into `json_file`: unsupported when any error names a feature, else error.
void classify_errors(const fs::path& json_file, const fs::path& log, SceneResult& r) {
  r.errors = scene_errors(read_file(json_file));
  const SceneErrors& e = r.errors;
  r.outcome = e.features.empty() ? Outcome::error : Outcome::unsupported;
  if (!e.read) {
    r.detail = "no diagnostics (see " + log.string() + ")";
  } else if (e.features.empty()) {
    r.detail = e.other_errors ? e.first_error : "failed with no error reported (see " + log.string() + ")";
  } else {
    r.detail = join(e.features, ", ");
    if (e.other_errors) r.detail += " (and " + std::to_string(e.other_errors) + " other errors: " + e.first_error + ")";
  }
}

// The sampled features a compare's metrics.json names (it held the scene to the sampled bar).
std::vector<std::string> sampled_in(const JsonValue& metrics) {
  std::vector<std::string> features;
  if (const JsonValue* sampled = json_member(metrics, "sampled"))
    for (const JsonValue& f : sampled->array) features.push_back(f.string);
  return features;
}

// The PSNR line of a compare's metrics.json, its value in `db` (infinite for identical images);
// for a scene held to the sampled bar, its SSIM, mean shift and sampled features too.
std::string metrics_detail(const JsonValue& metrics, double& db) {
  const JsonValue* psnr = json_member(metrics, "psnr");
  if (!psnr) return "";
  if (psnr->kind == JsonValue::Kind::string) {
    db = kInfinity;
    return "PSNR " + psnr->string;
  }
  db = psnr->number;
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "PSNR %.2f", psnr->number);
  std::string detail = buffer;
  const std::vector<std::string> features = sampled_in(metrics);
  if (features.empty()) return detail;
  const JsonValue* ssim = json_member(metrics, "ssim");
  const JsonValue* shift = json_member(metrics, "mean_shift");
  std::snprintf(buffer, sizeof buffer, ", SSIM %.3f, mean shift %.2f", ssim ? ssim->number : 0.0,
                shift ? shift->number : 0.0);
  return detail + buffer + " (sampled: " + join(features, ", ") + ")";
}

// Sets a timeout or a crash from how the child ended; false when it ended normally.
bool abnormal_end(const ChildResult& child, const char* step, SceneResult& r) {
  if (child.timed_out) {
    r.outcome = Outcome::timeout;
    r.detail = step;
  } else if (child.signal) {
    r.outcome = Outcome::crash;
    r.detail = "signal " + std::to_string(child.signal) + " in " + step;
  }
  return child.timed_out || child.signal;
}

SceneResult run_scene(const CorpusRequest& request, const fs::path& scene, const fs::path& scene_out) {
  SceneResult r;
  r.path = scene.string();
  fs::create_directories(scene_out);
  const fs::path check_log = scene_out / "check.log", check_json = scene_out / "check.json";
  const ChildResult check =
      run_child({request.self, "check", scene.string(), "--json"}, "", check_log, request.time_limit, check_json);
  r.seconds = check.seconds;
  if (abnormal_end(check, "check", r)) return r;
  if (check.exit_code != kExitOk) {
    classify_errors(check_json, check_log, r);
    return r;
  }
  if (request.check_only) {
    r.outcome = Outcome::parsed;
    return r;
  }
  const fs::path compare_log = scene_out / "compare.log", compare_json = scene_out / "compare.json";
  const ChildResult cmp = run_child({request.self, "compare", scene.string(), "--width", std::to_string(request.width),
                                     "--height", std::to_string(request.height), "--threads", "2", "--quiet",
                                     "--json", "--sampled-bar", "--out", scene_out.string()},
                                    "", compare_log, request.time_limit, compare_json);
  r.seconds += cmp.seconds;
  if (abnormal_end(cmp, "render", r)) return r;
  if (cmp.exit_code == kExitOk || cmp.exit_code == kExitImagesDiffer) {
    const std::optional<JsonValue> metrics = parse_json(read_file(scene_out / "metrics.json"));
    r.detail = metrics ? metrics_detail(*metrics, r.psnr) : "";
    const bool sampled = metrics && !sampled_in(*metrics).empty();
    r.outcome = cmp.exit_code != kExitOk ? Outcome::differs : sampled ? Outcome::matched_sampled : Outcome::matched;
  } else if (cmp.exit_code == kExitSceneError) {
    classify_errors(compare_json, compare_log, r);
  } else if (read_file(compare_log).find("povray failed") != std::string::npos) {
    r.outcome = Outcome::povray_failed;
    r.detail = "see " + (scene_out / "povray.log").string();
  } else {
    r.outcome = Outcome::error;
    r.detail = "compare exit " + std::to_string(cmp.exit_code) + " (see " + compare_log.string() + ")";
  }
  return r;
}

// The three summary files share these.
struct Summary {
  const CorpusRequest& request;
  size_t scene_count;
  std::vector<Outcome> order;  // the outcomes to list, in this order
  std::map<Outcome, int> counts;
  std::vector<FeatureCount> ranking;
  std::vector<SceneResult> results;
};

std::string summary_text(const Summary& s) {
  std::ostringstream txt;
  txt << "solidray corpus: " << s.request.dir << " (" << s.scene_count << " scenes, "
      << (s.request.check_only ? "check only"
                               : std::to_string(s.request.width) + "x" + std::to_string(s.request.height))
      << ")\n\n";
  for (Outcome o : s.order) txt << "  " << outcome_name(o) << ": " << s.counts.at(o) << "\n";
  txt << "\nunsupported features: scenes they alone block, scenes that use them\n";
  for (const FeatureCount& f : s.ranking) txt << "  " << f.alone << "  " << f.uses << "  " << f.feature << "\n";
  txt << "\nscenes:\n";
  for (const SceneResult& r : s.results) txt << "  " << r.path << "  " << outcome_name(r.outcome) << "  " << r.detail << "\n";
  return txt.str();
}

std::string summary_json(const Summary& s) {
  std::ostringstream json;
  json << "{\n  \"dir\": " << json_string(s.request.dir) << ",\n  \"scenes\": " << s.scene_count << ",\n  \"counts\": {";
  for (size_t i = 0; i < s.order.size(); i++)
    json << (i ? ", " : "") << json_string(outcome_name(s.order[i])) << ": " << s.counts.at(s.order[i]);
  json << "},\n  \"blockers\": [";
  for (size_t i = 0; i < s.ranking.size(); i++)
    json << (i ? ",\n    " : "\n    ") << "{\"feature\": " << json_string(s.ranking[i].feature)
         << ", \"alone\": " << s.ranking[i].alone << ", \"uses\": " << s.ranking[i].uses << "}";
  json << "],\n  \"results\": [\n";
  for (size_t i = 0; i < s.results.size(); i++) {
    const SceneResult& r = s.results[i];
    json << "    {\"scene\": " << json_string(r.path) << ", \"outcome\": " << json_string(outcome_name(r.outcome))
         << ", \"detail\": " << json_string(r.detail) << ", \"features\": [";
    for (size_t k = 0; k < r.errors.features.size(); k++) json << (k ? ", " : "") << json_string(r.errors.features[k]);
    json << "], \"seconds\": " << r.seconds << "}" << (i + 1 < s.results.size() ? ",\n" : "\n");
  }
  json << "  ]\n}\n";
  return json.str();
}

// summary.html: the page of report_html.cpp, each scene linked to its report when it has one.
std::string summary_html(const Summary& s) {
  CorpusPage page;
  page.dir = s.request.dir;
  page.size = s.request.check_only ? "check only"
                                   : std::to_string(s.request.width) + "x" + std::to_string(s.request.height);
  for (Outcome o : s.order) page.counts.push_back({outcome_name(o), s.counts.at(o)});
  page.blockers = s.ranking;
  for (const SceneResult& r : s.results) {
    CorpusRow row{r.path, outcome_name(r.outcome), r.detail, r.seconds, r.psnr, ""};
    if (fs::exists(fs::path(s.request.out_dir) / r.folder / "report.html")) row.report_href = r.folder + "/report.html";
    page.rows.push_back(row);
  }
  return corpus_summary_html(page);
}

}  // namespace

SceneErrors scene_errors(std::string_view diagnostics_json) {
  SceneErrors e;
  const std::optional<JsonValue> doc = parse_json(diagnostics_json);
  const JsonValue* list = doc ? json_member(*doc, "diagnostics") : nullptr;
  if (!list || list->kind != JsonValue::Kind::array) return e;
  e.read = true;
  for (const JsonValue& d : list->array) {
    if (json_string_member(d, "severity") != "error") continue;
    const std::string feature = json_string_member(d, "feature");
    if (feature.empty()) {
      if (e.other_errors++ == 0) e.first_error = json_string_member(d, "message");
    } else if (std::find(e.features.begin(), e.features.end(), feature) == e.features.end()) {
      e.features.push_back(feature);
    }
  }
  return e;
}

std::vector<FeatureCount> rank_features(const std::vector<SceneErrors>& scenes) {
  std::vector<FeatureCount> ranking;
  for (const SceneErrors& scene : scenes) {
    for (const std::string& feature : scene.features) {
      auto it = std::find_if(ranking.begin(), ranking.end(), [&](const FeatureCount& f) { return f.feature == feature; });
      if (it == ranking.end()) it = ranking.insert(ranking.end(), FeatureCount{feature});
      it->uses++;
      if (scene.features.size() == 1 && scene.other_errors == 0) it->alone++;
    }
  }
  std::sort(ranking.begin(), ranking.end(), [](const FeatureCount& a, const FeatureCount& b) {
    if (a.alone != b.alone) return a.alone > b.alone;
    if (a.uses != b.uses) return a.uses > b.uses;
    return a.feature < b.feature;
  });
  return ranking;
}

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

  Summary summary{request, scenes.size(), {}, {}, {}, {}};
  summary.order = {Outcome::matched, Outcome::matched_sampled, Outcome::differs, Outcome::unsupported, Outcome::error,
                   Outcome::povray_failed, Outcome::crash, Outcome::timeout};
  if (request.check_only)
    summary.order = {Outcome::parsed, Outcome::unsupported, Outcome::error, Outcome::crash, Outcome::timeout};
  for (Outcome o : summary.order) summary.counts[o] = 0;
  for (size_t i = 0; i < scenes.size(); i++) {
    const fs::path rel = fs::relative(scenes[i], request.dir);
    std::string name = rel.string();
    std::replace(name.begin(), name.end(), '/', '_');
    SceneResult r = run_scene(request, scenes[i], fs::path(request.out_dir) / fs::path(name).stem());
    r.path = rel.string();
    r.folder = fs::path(name).stem().string();
    summary.counts[r.outcome]++;
    std::fprintf(stderr, "[%zu/%zu] %-50s %-13s %s\n", i + 1, scenes.size(), r.path.c_str(), outcome_name(r.outcome),
                 r.detail.c_str());
    summary.results.push_back(r);
  }
  std::vector<SceneErrors> stopped;
  for (const SceneResult& r : summary.results) stopped.push_back(r.errors);
  summary.ranking = rank_features(stopped);

  const std::string txt = summary_text(summary);
  std::ofstream(fs::path(request.out_dir) / "summary.txt") << txt;
  std::ofstream(fs::path(request.out_dir) / "summary.json") << summary_json(summary);
  std::ofstream(fs::path(request.out_dir) / "summary.html") << summary_html(summary);
  std::fputs(txt.substr(0, txt.find("\nscenes:")).c_str(), stdout);
  std::fputs("\n", stdout);
  // A crash or a timeout is a failure of solidray whatever the scene asks for.
  return summary.counts[Outcome::crash] + summary.counts[Outcome::timeout] > 0 ? kExitImagesDiffer : kExitOk;
}

}  // namespace solidray

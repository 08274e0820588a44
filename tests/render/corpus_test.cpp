#include "render/corpus.h"

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "render/json.h"

using namespace solidray;
namespace fs = std::filesystem;

namespace {

// An error diagnostic at line 1 of a.pov, about `feature` when one is given.
Diagnostic error(const std::string& message, const std::string& feature = "") {
  Diagnostic d;
  d.begin = d.end = {0, 1, 1, 0};
  d.message = message;
  d.feature = feature;
  return d;
}

// The errors of a scene as the corpus reads them: through the JSON that `check --json` prints.
SceneErrors errors_of(const std::vector<Diagnostic>& diagnostics) {
  SourceManager sources;
  sources.add("a.pov", "");
  return scene_errors(diagnostics_json("a.pov", diagnostics, sources));
}

// Runs `solidray compare --corpus DIR/scenes OPTIONS --out DIR/out`: its exit status and summary.json.
struct CorpusRun {
  int status = -1;
  std::string text;
  std::optional<JsonValue> summary;
};
CorpusRun run_corpus(const fs::path& dir, const std::string& options) {
  const std::string command = std::string("'") + SOLIDRAY_BINARY + "' compare --corpus '" + (dir / "scenes").string() +
                              "' " + options + " --out '" + (dir / "out").string() + "' >/dev/null 2>&1";
  CorpusRun run;
  run.status = WEXITSTATUS(std::system(command.c_str()));
  std::ifstream in(dir / "out" / "summary.json");
  run.text.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  run.summary = parse_json(run.text);
  return run;
}

}  // namespace

TEST_CASE("corpus: a scene's errors list each unsupported feature once, in order",
          "[render][corpus_summary]") {
  Diagnostic warning = error("'radiosity' block is ignored", "");
  warning.severity = Severity::warning;
  const SceneErrors e = errors_of({error("'text' is not supported", "text"), warning,
                                   error("'media' is not supported", "media"), error("expected '}'"),
                                   error("'text' is not supported", "text"), error("unknown identifier")});
  CHECK(e.read);
  CHECK(e.features == std::vector<std::string>{"text", "media"});
  CHECK(e.other_errors == 2);
  CHECK(e.first_error == "expected '}'");
  CHECK_FALSE(scene_errors("not json").read);
}

TEST_CASE("corpus: the ranking counts the scenes a feature alone blocks beside those that use it",
          "[render][corpus_summary]") {
  const std::vector<SceneErrors> scenes = {
      errors_of({error("t", "text")}),                              // text alone
      errors_of({error("t", "text"), error("r", "radiosity")}),     // both, neither alone
      errors_of({error("r", "radiosity"), error("syntax")}),        // radiosity with another error
      errors_of({error("m", "media"), error("m again", "media")}),  // media alone, twice
      errors_of({error("syntax")}),                                 // no feature
      errors_of({error("f", "#fopen write")}),
      errors_of({error("f", "#fopen write")}),  // alone, twice
  };
  const std::vector<FeatureCount> ranking = rank_features(scenes);
  REQUIRE(ranking.size() == 4);
  CHECK(ranking[0].feature == "#fopen write");
  CHECK(ranking[0].alone == 2);
  CHECK(ranking[0].uses == 2);
  CHECK(ranking[1].feature == "text");  // ties on alone go to the most used
  CHECK(ranking[1].alone == 1);
  CHECK(ranking[1].uses == 2);
  CHECK(ranking[2].feature == "media");
  CHECK(ranking[2].alone == 1);
  CHECK(ranking[2].uses == 1);
  CHECK(ranking[3].feature == "radiosity");
  CHECK(ranking[3].alone == 0);
  CHECK(ranking[3].uses == 2);
}

TEST_CASE("corpus: --check-only sorts scenes into parsed and error and writes the summaries",
          "[render][corpus_summary]") {
  const fs::path dir = fs::temp_directory_path() / "solidray_corpus_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "scenes" / "sub");
  std::ofstream(dir / "scenes" / "good.pov") << "#version 3.7;\nglobal_settings { assumed_gamma 1 }\ncamera "
                                                "{ location -3 look_at 0 }\nsphere { 0, 1 }\n";
  std::ofstream(dir / "scenes" / "sub" / "bad.pov") << "sphere { 0, 1\n";
  std::ofstream(dir / "scenes" / "notes.txt") << "not a scene\n";
  const CorpusRun run = run_corpus(dir, "--check-only");
  CHECK(run.status == 0);
  INFO(run.text);
  const std::optional<JsonValue>& summary = run.summary;
  REQUIRE(summary);
  const JsonValue* counts = json_member(*summary, "counts");
  REQUIRE(counts);
  CHECK(json_member(*counts, "parsed")->number == 1);
  CHECK(json_member(*counts, "error")->number == 1);
  const JsonValue* results = json_member(*summary, "results");
  REQUIRE(results);
  REQUIRE(results->array.size() == 2);
  CHECK(json_string_member(results->array[0], "scene") == "good.pov");
  CHECK(json_string_member(results->array[1], "scene") == "sub/bad.pov");
  CHECK(json_string_member(results->array[1], "outcome") == "error");
  CHECK(json_string_member(results->array[1], "detail").find("expected '}' to close 'sphere'") == 0);
  CHECK(fs::exists(dir / "out" / "summary.txt"));
  CHECK(fs::exists(dir / "out" / "summary.html"));
  CHECK(fs::exists(dir / "out" / "sub_bad" / "check.json"));
}

// Two features solidray does not have yet (subsurface, tiling 27: solidray has tilings 1 to 5): when one lands, pick
// another.
TEST_CASE("corpus: stopped scenes list every unsupported feature from check --json", "[corpus_summary]") {
  const fs::path dir = fs::temp_directory_path() / "solidray_corpus_features_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "scenes");
  const char* head = "#version 3.7;\nglobal_settings { assumed_gamma 1 }\ncamera { location -3 look_at 0 }\n";
  const char* feature = "global_settings { subsurface { samples 50, 50 } }\n";
  std::ofstream(dir / "scenes" / "a_subsurface.pov") << head << feature;
  std::ofstream(dir / "scenes" / "b_subsurface_tiling.pov")
      << head << feature
      << "sphere { 0, 1 pigment { tiling 27 } }\n";
  std::ofstream(dir / "scenes" / "c_ok.pov") << head << "sphere { 0, 1 }\n";
  const CorpusRun run = run_corpus(dir, "--check-only");
  CHECK(run.status == 0);
  INFO(run.text);
  const std::optional<JsonValue>& summary = run.summary;
  REQUIRE(summary);
  CHECK(json_member(*json_member(*summary, "counts"), "unsupported")->number == 2);
  const JsonValue& results = *json_member(*summary, "results");
  REQUIRE(results.array.size() == 3);
  const JsonValue& both = *json_member(results.array[1], "features");
  REQUIRE(both.array.size() == 2);
  CHECK(both.array[0].string == "subsurface");
  CHECK(both.array[1].string == "pattern tiling 27");
  const JsonValue& blockers = *json_member(*summary, "blockers");
  REQUIRE(blockers.array.size() == 2);
  CHECK(json_string_member(blockers.array[0], "feature") == "subsurface");
  CHECK(json_member(blockers.array[0], "alone")->number == 1);
  CHECK(json_member(blockers.array[0], "uses")->number == 2);
  CHECK(json_string_member(blockers.array[1], "feature") == "pattern tiling 27");
  CHECK(json_member(blockers.array[1], "alone")->number == 0);
  CHECK(json_member(blockers.array[1], "uses")->number == 1);
}

// A scene that samples (a jittered area light) is held to the sampled bar and counted apart; a
// plain scene keeps the pixel bar. Needs povray (the corpus renders with both).
TEST_CASE("corpus: scenes that sample are matched on the sampled bar and counted apart", "[corpus_summary]") {
  const fs::path dir = fs::temp_directory_path() / "solidray_corpus_sampled_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "scenes");
  const char* head = "#version 3.7;\nglobal_settings { assumed_gamma 1 }\ncamera { location <0, 1, -4> look_at 0 }\n"
                     "sphere { 0, 1 pigment { rgb 1 } }\nplane { y, -1 pigment { rgb 0.5 } }\n";
  std::ofstream(dir / "scenes" / "a_plain.pov") << head << "light_source { <3, 5, -4> rgb 1 }\n";
  std::ofstream(dir / "scenes" / "b_jitter.pov")
      << head << "light_source { <3, 5, -4> rgb 1 area_light 2*x, 2*z, 5, 5 jitter }\n";
  const CorpusRun run = run_corpus(dir, "--width 64 --height 48");
  CHECK(run.status == 0);
  INFO(run.text);
  const std::optional<JsonValue>& summary = run.summary;
  REQUIRE(summary);
  const JsonValue& counts = *json_member(*summary, "counts");
  CHECK(json_member(counts, "matched")->number == 1);
  CHECK(json_member(counts, "matched (sampled)")->number == 1);
  const JsonValue& results = *json_member(*summary, "results");
  REQUIRE(results.array.size() == 2);
  CHECK(json_string_member(results.array[0], "outcome") == "matched");
  CHECK(json_string_member(results.array[1], "outcome") == "matched (sampled)");
  CHECK(json_string_member(results.array[1], "detail").find("(sampled: jittered area light)") != std::string::npos);
}

TEST_CASE("corpus: a scene past the time limit leaves no povray running", "[corpus_summary]") {
  const fs::path dir = fs::temp_directory_path() / "solidray_corpus_timeout_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "scenes");
  // About 12 s in povray at 64x48 (a 300x300 area light), so it is still rendering at the limit.
  std::ofstream(dir / "scenes" / "slow.pov")
      << "#version 3.7;\nglobal_settings { assumed_gamma 1 }\ncamera { location <0, 1, -4> look_at 0 }\n"
         "light_source { <3, 5, -4> rgb 1 area_light 2*x, 2*z, 300, 300 }\n"
         "sphere { 0, 1 pigment { rgb 1 } }\nplane { y, -1 pigment { rgb 0.5 } }\n";
  const CorpusRun run = run_corpus(dir, "--width 64 --height 48 --time-limit 2");
  INFO(run.text);
  REQUIRE(run.summary);
  CHECK(json_member(*json_member(*run.summary, "counts"), "timeout")->number == 1);
  // The compare's povray runs in a process group of its own; it must end with its parent.
  usleep(200000);
  const int found = WEXITSTATUS(std::system("pgrep -f 'povray.*solidray_corpus_[t]imeout_test' >/dev/null"));
  std::system("pkill -f 'povray.*solidray_corpus_[t]imeout_test'");
  CHECK(found == 1);  // pgrep: 1 when no process matched
}

// `solidray compare --corpus DIR`: every scene below a folder, checked and compared with POV-Ray,
// summarised as a table of outcomes and a ranking of the features that block scenes.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace solidray {

// What a corpus run is asked.
struct CorpusRequest {
  std::string self;        // path of the solidray binary (each scene runs in a child process)
  std::string dir;         // folder searched for .pov and .scene files
  std::string out_dir;     // summary.{txt,json,html} and one folder per scene
  int width = 160;
  int height = 120;
  double time_limit = 60.0;  // seconds per scene and step
  bool check_only = false;   // parse and build only (no POV-Ray renders)
};

// The errors of a scene that stopped, read from the diagnostics its `check --json` printed.
struct SceneErrors {
  bool read = false;                  // the text held a diagnostics list
  std::vector<std::string> features;  // each unsupported feature (an error's `feature`), once, in order
  int other_errors = 0;               // errors that name no unsupported feature
  std::string first_error;            // the message of the first of those
};

// Per feature, what keeps scenes from rendering.
struct FeatureCount {
  std::string feature;
  int alone = 0;  // scenes whose only errors are this feature: supporting it would let them render
  int uses = 0;   // stopped scenes with this feature among their errors
};

// Reads the errors out of a `--json` diagnostics document (README.md, "Using it").
SceneErrors scene_errors(std::string_view diagnostics_json);
// Counts every feature over the stopped scenes; the features that alone block most scenes first,
// then the most used, then by name.
std::vector<FeatureCount> rank_features(const std::vector<SceneErrors>& scenes);

// Runs the corpus and writes the summary; returns kExitOk, kExitImagesDiffer when any scene crashed
// or timed out, or kExitIoError when the folders could not be read or written.
int run_corpus(const CorpusRequest& request);

}  // namespace solidray

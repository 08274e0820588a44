// `solidray compare --corpus DIR`: every scene below a folder, checked and compared with POV-Ray,
// summarised as a table of outcomes and a ranking of the features that block scenes.
#pragma once

#include <string>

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

// Runs the corpus and writes the summary; returns kExitOk, kExitImagesDiffer when any scene crashed
// or timed out, or kExitIoError when the folders could not be read or written.
int run_corpus(const CorpusRequest& request);

}  // namespace solidray

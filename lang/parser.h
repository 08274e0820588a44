// Entry point of the scene language: reads a .scene/.pov file into a SceneDesc.
#pragma once

#include "lang/diagnostics.h"
#include "lang/scene.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace solidray {

// What the command line passes to the parser.
struct ParseOptions {
  std::vector<std::string> library_paths;                  // -L DIR, searched after the scene's folder
  std::vector<std::pair<std::string, std::string>> defines;  // -D NAME=VALUE (a float or a string)
  std::vector<std::string> allow_read;                     // extra folders #include may read
  int image_width = 800;
  int image_height = 600;
  double clock = 0.0;
};

// The parsed scene (absent when there were errors) and the diagnostics, rendered and as values.
struct ParseResult {
  std::optional<SceneDesc> scene;
  int error_count = 0;
  int warning_count = 0;
  std::string diagnostics;  // "file:line:col: error: ..." blocks with source lines and carets
  std::string messages;     // text printed by #debug (and #render/#statistics)
  std::vector<Diagnostic> diagnostic_list;       // the same diagnostics as values, in order
  std::shared_ptr<const SourceManager> sources;  // the files their locations point into
};

// Parses the scene file at path.
ParseResult parse_scene_file(const std::string& path, const ParseOptions& options);
// Parses scene text held in memory; `name` is used in diagnostics and for relative includes.
ParseResult parse_scene_text(const std::string& text, const std::string& name, const ParseOptions& options);

}  // namespace solidray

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

struct FnExternal;  // func/function.h

// How functions call patterns, pigments and noise, which render/ evaluates: the renderer gives
// one (render/session.cpp); without it, such functions are reported as not supported.
struct PatternFunctions {
  virtual ~PatternFunctions() = default;
  // The pattern's value at a point (component 0; its warps, turbulence and wave included).
  virtual std::shared_ptr<const FnExternal> pattern(const PatternDesc& pattern) const = 0;
  // The pigment's colour at a point; its pigment_map entries index `pool`.
  virtual std::shared_ptr<const FnExternal> pigment(const PigmentDesc& pigment, const std::vector<PigmentDesc>& pool) const = 0;
  // POV-Ray's Noise with generator 1, 2 or 3 (f_noise3d).
  virtual std::shared_ptr<const FnExternal> noise(int generator) const = 0;
};

// What the command line passes to the parser.
struct ParseOptions {
  std::shared_ptr<const PatternFunctions> pattern_functions;  // patterns in functions (see above)
  std::vector<std::string> library_paths;                  // -L DIR, searched after the scene's folder
  std::vector<std::pair<std::string, std::string>> defines;  // -D NAME=VALUE (a float or a string)
  std::vector<std::string> allow_read;                     // extra folders #include may read
  int image_width = 800;
  int image_height = 600;
  // The animation values as POV-Ray 3.7 declares them (render/animation.cpp works them out):
  // outside an animation all are 0, and clock_on is true only when a clock was given.
  double clock = 0.0;
  bool clock_on = false;
  double clock_delta = 0.0;
  double initial_clock = 0.0;
  double final_clock = 0.0;
  double frame_number = 0.0;
  double initial_frame = 0.0;
  double final_frame = 0.0;
};

// Why NAME cannot be declared with -D (a reserved word such as clock or frame_number, or not an
// identifier); empty when it can.
std::string define_name_error(const std::string& name);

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

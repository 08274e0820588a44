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
  // POV-Ray's internal function `id` that is built on noise (f_hetero_mf 29, f_ridge 58,
  // f_ridged_mf 59, f_noise_generator 78), called with all its arguments (FnExternal::call).
  virtual std::shared_ptr<const FnExternal> noise_internal(int id) const = 0;
  // vturbulence(lambda, omega, octaves, p): POV-Ray's vector turbulence (DTurbulence) at p.
  virtual Vec3 vturbulence(double lambda, double omega, int octaves, const Vec3& p) const = 0;
};

// Limits that protect against hostile or runaway scene files; reaching one ends the parse with an
// error naming it. The README lists them with their defaults.
struct ParseLimits {
  int max_call_depth = 200;        // nested macro and function calls
  int max_include_depth = 64;      // nested #include (a file may never include itself while open)
  int max_expression_depth = 256;  // nested parentheses / sub-expressions / blocks
  long long max_loop_iterations = 20'000'000;  // all #while/#for iterations of one parse
  long long max_tokens = 1'000'000'000;  // all tokens read in one parse: loops and macros re-read theirs
  size_t max_memory = size_t{8} << 30;   // heap the parse may grow by (objects, arrays, strings), bytes
  size_t max_array_elements = 10'000'000;
  size_t max_string_length = 1 << 20;
  int max_errors = 20;             // stop after this many errors (unsupported features not counted)
  int max_unsupported = 100;       // list this many unsupported features; later ones are not listed
  int max_unsupported_aborts = 10'000;  // stop after abandoning this many statements for them
  int max_unknown_conditions = 10'000;  // stop after this many conditions needed them (loops
                                        // that depend on such a value may never end)
  int max_suggestions = 100;       // "did you mean" searches; later messages go without one
};

// What the command line passes to the parser.
struct ParseOptions {
  std::shared_ptr<const PatternFunctions> pattern_functions;  // patterns in functions (see above)
  std::vector<std::string> library_paths;                  // -L DIR, searched after the scene's folder
  std::vector<std::pair<std::string, std::string>> defines;  // -D NAME=VALUE (a float or a string)
  std::vector<std::string> allow_read;                     // extra folders #include may read
  // Folders (with their subfolders) '#fopen ... write' and 'append' may write in; the renderer
  // gives the current folder and the output image's folder. Empty: scenes cannot write.
  std::vector<std::string> write_folders;
  ParseLimits limits;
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

// A file the scene wrote with '#fopen ... write' or 'append' and '#write': its path (relative to
// the current folder, as POV-Ray opens it) and its whole text (for 'append', what the file held
// before, then what was added). The parse keeps it in memory; the caller writes it to disk.
struct WrittenFile {
  std::string path;
  std::string text;
};

// The parsed scene (absent when there were errors) and the diagnostics, rendered and as values.
struct ParseResult {
  std::optional<SceneDesc> scene;
  int error_count = 0;
  int warning_count = 0;
  std::string diagnostics;  // "file:line:col: error: ..." blocks with source lines and carets
  std::string messages;     // text printed by #debug (and #render/#statistics)
  long long tokens = 0;     // tokens the parse read, as ParseLimits::max_tokens counts them
  std::vector<WrittenFile> written_files;  // what '#write' wrote, in the order the files were opened
  std::vector<Diagnostic> diagnostic_list;       // the same diagnostics as values, in order
  std::shared_ptr<const SourceManager> sources;  // the files their locations point into
};

// Parses the scene file at path.
ParseResult parse_scene_file(const std::string& path, const ParseOptions& options);
// Parses scene text held in memory; `name` is used in diagnostics and for relative includes.
ParseResult parse_scene_text(const std::string& text, const std::string& name, const ParseOptions& options);

}  // namespace solidray

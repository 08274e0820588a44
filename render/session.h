// One render from scene file to image file, as the command line runs it.
#pragma once

#include "lang/parser.h"
#include "render/animation.h"
#include "render/image_io.h"
#include "render/renderer.h"

#include <cstdint>
#include <string>

namespace solidray {

// Wall-clock seconds of each phase, and the peak resident memory in bytes after the parse, after
// the build and at the end.
struct SessionTimes {
  double parse = 0.0;
  double build = 0.0;
  double render = 0.0;
  double render_cpu = 0.0;  // CPU seconds of all threads during the render
  double write = 0.0;
  double total = 0.0;
  uint64_t peak_after_parse = 0;
  uint64_t peak_after_build = 0;
  uint64_t peak = 0;
};

// How diagnostics are printed: text blocks on stderr, or one JSON document on stdout (`--json`).
enum class DiagnosticFormat { text, json };

// What to render and where.
struct RenderRequest {
  std::string scene_path;
  std::string output_path;
  ParseOptions parse;
  RenderOptions render;
  GeometryOptions geometry;  // --accel
  OutputOptions output;      // --alpha, --bits
  bool progress = false;    // progress line on stderr
  bool statistics = false;  // statistics block on stderr
  DiagnosticFormat diagnostics = DiagnosticFormat::text;
};

// Parses, builds, renders and writes atomically. Diagnostics are printed in request.diagnostics'
// format. Returns an ExitCode.
int render_file(const RenderRequest& request, SessionTimes& times, RenderStats& stats);

// The features of a scene that both renderers sample with random numbers of their own (radiosity,
// photons, focal blur, jittered area lights, crand, rainbow jitter): there the pictures can agree only on a
// statistical bar, never pixel for pixel.
std::vector<std::string> sampled_features(const SceneDesc& scene);
// Renders every frame of the plan (a single picture when it is not animated) to POV-Ray's frame
// file names made from request.output_path, each frame parsed anew with its clock; stops at the
// first frame that fails and returns its ExitCode.
int render_animation(const RenderRequest& request, const FramePlan& plan);
// Parses and builds only, printing diagnostics; returns kExitOk or kExitSceneError.
int check_file(const std::string& scene_path, const ParseOptions& options, const GeometryOptions& geometry = {},
               DiagnosticFormat format = DiagnosticFormat::text);

}  // namespace solidray

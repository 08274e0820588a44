#include "render/session.h"
#include "render/function_patterns.h"

#include "render/cli.h"
#include "render/image_io.h"
#include "render/json.h"
#include "render/merge.h"
#include "render/progress.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cstdio>
#include <sys/resource.h>
#include <unistd.h>

namespace solidray {
namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// CPU seconds the process has used so far (all threads, user and system).
double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// The largest resident set of the process so far, in bytes.
uint64_t peak_memory() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return uint64_t(usage.ru_maxrss) * 1024;
}

// Writes the files the scene wrote ('#fopen ... write', '#write'), each atomically (a temporary
// file renamed into place), so a file is whole or absent; false after printing why one failed.
bool write_scene_files(const std::vector<WrittenFile>& files) {
  for (const WrittenFile& f : files) {
    const std::string error = write_file_atomically(f.path, f.text);
    if (error.empty()) continue;
    std::fprintf(stderr, "solidray: error: %s\n", error.c_str());
    return false;
  }
  return true;
}

// Where a scene may write: below the current folder and the output image's folder (POV-Ray's
// default I/O restriction lets scenes write in the current folder).
std::vector<std::string> write_folders(const std::string& output_path) {
  std::vector<std::string> folders = {"."};
  if (!output_path.empty()) folders.push_back(fs::absolute(output_path).parent_path().string());
  return folders;
}

// Parses the scene and prints what its #debug and #render directives wrote (on stderr, as POV-Ray
// prints its debug stream) and its diagnostics; the scene is absent when it had errors. The files
// the parse read go to `sources` when it is given. The files the scene wrote are written only
// after a parse without errors (`write_files`; `check` writes none), so an error leaves nothing.
std::optional<SceneDesc> parse_and_report(const std::string& path, const ParseOptions& options,
                                          DiagnosticFormat format,
                                          std::shared_ptr<const SourceManager>* sources = nullptr,
                                          bool write_files = false) {
  ParseResult result = parse_scene_file(path, with_pattern_functions(options));
  if (sources) *sources = result.sources;
  // A phase line on a terminal ("parsing ...") is cleared before anything is printed under it.
  if (isatty(2) && (!result.messages.empty() || !result.diagnostics.empty())) std::fputs("\r\033[K", stderr);
  // #debug (and #render, #statistics) text goes to stderr as POV-Ray prints it on its console,
  // also with --json, whose document alone is on stdout.
  if (!result.messages.empty()) {
    std::fputs(result.messages.c_str(), stderr);
    if (result.messages.back() != '\n') std::fputc('\n', stderr);
  }
  switch (format) {
    case DiagnosticFormat::text:
      if (!result.diagnostics.empty()) std::fputs(result.diagnostics.c_str(), stderr);
      break;
    case DiagnosticFormat::json: {
      static const SourceManager kNoSources;  // a parse always returns its sources; only a guard
      const SourceManager& sources = result.sources ? *result.sources : kNoSources;
      std::fputs(diagnostics_json(path, result.diagnostic_list, sources).c_str(), stdout);
      std::fflush(stdout);
      break;
    }
  }
  if (result.error_count > 0 || !result.scene) return std::nullopt;
  if (write_files && !write_scene_files(result.written_files)) return std::nullopt;
  return std::move(result.scene);
}

std::string format_count(uint64_t n) {
  const std::string digits = std::to_string(n);
  std::string out;
  for (size_t i = 0; i < digits.size(); i++) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

void print_statistics(const RenderScene& rs, const RenderStats& stats, const SessionTimes& t) {
  const SceneDesc& scene = rs.desc;
  const TraceStats& r = stats.trace;
  const uint64_t rays = r.camera_rays + r.shadow_rays + r.reflected_rays + r.refracted_rays + r.transmitted_rays;
  std::fprintf(stderr,
               "solidray statistics\n"
               "  objects        %zu shapes, %zu lights\n"
               "  pixels         %s  samples %s (%.2f per pixel)\n"
               "  rays           camera %s  shadow %s  reflected %s  refracted %s  transmitted %s\n"
               "  max level      %d/%d  adc saves %s\n"
               "  bounding       %s box tests, %s object tests (%.1f and %.2f per ray)\n"
               "  time           parse %.3f s  build %.3f s  render %.3f s (%d threads, %.3f s CPU)  write %.3f s  total %.3f s\n"
               "  peak memory    %.1f MB after parse, %.1f MB after build, %.1f MB at the end\n",
               rs.geometry.shape_materials.size(), scene.lights.size(), format_count(stats.pixels).c_str(),
               format_count(stats.samples).c_str(), stats.pixels ? double(stats.samples) / stats.pixels : 0.0,
               format_count(r.camera_rays).c_str(), format_count(r.shadow_rays).c_str(),
               format_count(r.reflected_rays).c_str(), format_count(r.refracted_rays).c_str(),
               format_count(r.transmitted_rays).c_str(), r.max_level, scene.settings.max_trace_level,
               format_count(r.adc_saves).c_str(), format_count(r.box_tests).c_str(),
               format_count(r.object_tests).c_str(), rays ? double(r.box_tests) / rays : 0.0,
               rays ? double(r.object_tests) / rays : 0.0, t.parse, t.build, t.render, stats.threads, t.render_cpu, t.write, t.total,
               t.peak_after_parse / 1e6, t.peak_after_build / 1e6, t.peak / 1e6);
  if (rs.photons)
    std::fprintf(stderr, "  photons        shot %s  stored %s  gather radius %.4g  spacing %.4g\n",
                 format_count(uint64_t(rs.photons->shot)).c_str(), format_count(rs.photons->surface.size()).c_str(),
                 rs.photons->min_radius, rs.photons->spacing);
}

// The phase line on a terminal: one line, overwritten by the next phase.
void show_phase(const std::string& what) { std::fprintf(stderr, "\r%s ...\033[K", what.c_str()); }

// The rendering progress line: the share of finished work (samples, from the renderer's
// WorkMeter, which counts the anti-aliasing pass too) as a percentage that never goes backwards,
// and the time left at the rate the finished work took, from the current share (it falls when the
// renderer learns that the AA pass has more to do).
ProgressFn render_progress(Clock::time_point start) {
  return [start, shown = -1, best = 0.0, last = -1.0](double fraction) mutable {
    fraction = std::clamp(fraction, 0.0, 1.0);
    best = std::max(best, fraction);
    const int percent = int(best * 100.0);
    const double elapsed = seconds_since(start);
    // A new percentage, or else a tenth of a second since the last line, so the ETA follows.
    if (percent <= shown && elapsed - last < 0.1) return;
    shown = percent;
    last = elapsed;
    std::fprintf(stderr, "\rrendering %3d%%  elapsed %.1f s  eta %.1f s\033[K", percent, elapsed,
                 eta_seconds(elapsed, fraction));
  };
}

}  // namespace

int check_file(const std::string& scene_path, const ParseOptions& options, const GeometryOptions& geometry,
               DiagnosticFormat format) {
  ParseOptions parse = options;
  parse.write_folders = write_folders("");
  std::optional<SceneDesc> scene = parse_and_report(scene_path, parse, format);
  if (!scene) return kExitSceneError;
  make_render_scene(std::move(*scene), geometry);
  return kExitOk;
}

namespace {

// True when the render's buffers fit --max-memory; otherwise says what it needs and false.
bool render_fits_memory(const RenderOptions& options) {
  const uint64_t need = render_memory(options);
  if (need <= options.max_memory) return true;
  const PixelRect area = render_area(options);
  std::fprintf(stderr,
               "solidray: error: a %dx%d picture needs %llu MB for its pixels, more than the limit of %llu MB "
               "(--max-memory MB; or render it in pieces with --tile)\n",
               area.x1 - area.x0, area.y1 - area.y0, (unsigned long long)((need + (1 << 20) - 1) >> 20),
               (unsigned long long)(options.max_memory >> 20));
  return false;
}

}  // namespace

std::vector<std::string> sampled_features(const SceneDesc& scene) {
  std::vector<std::string> features;
  if (scene.settings.radiosity.enabled) features.push_back("radiosity");
  if (scene.settings.photons.enabled) features.push_back("photons");
  if (scene.camera.aperture != 0.0 && scene.camera.blur_samples > 0) features.push_back("focal blur");
  for (const LightDesc& light : scene.lights)
    if (light.area_light && light.jitter) {
      features.push_back("jittered area light");
      break;
    }
  if (scene.uses_crand) features.push_back("crand");
  for (const Rainbow& rainbow : scene.rainbows)
    if (rainbow.jitter > 0.0) {
      features.push_back("rainbow jitter");
      break;
    }
  return features;
}

int render_file(const RenderRequest& request, SessionTimes& times, RenderStats& stats) {
  if (!render_fits_memory(request.render)) return kExitUsage;
  const Clock::time_point start = Clock::now();
  ParseOptions parse = request.parse;
  parse.image_width = request.render.width;
  parse.image_height = request.render.height;
  parse.write_folders = write_folders(request.output_path);
  std::shared_ptr<const SourceManager> sources;
  if (request.progress) show_phase("parsing " + request.scene_path);
  std::optional<SceneDesc> desc = parse_and_report(request.scene_path, parse, request.diagnostics, &sources, true);
  times.parse = seconds_since(start);
  times.peak_after_parse = peak_memory();
  if (!desc) return kExitSceneError;
  std::vector<std::string> sampled = sampled_features(*desc);

  Clock::time_point phase = Clock::now();
  if (request.progress) show_phase("building the scene");
  const RenderScene scene = make_render_scene(std::move(*desc), request.geometry);
  times.build = seconds_since(phase);
  times.peak_after_build = peak_memory();

  phase = Clock::now();
  const double cpu_before = cpu_seconds();
  ProgressFn progress;
  if (request.progress) progress = render_progress(phase);
  Image image = render_image(scene, request.render, stats, progress);
  stats.sampled = std::move(sampled);
  if (request.progress) std::fputs("\r\033[K", stderr);
  times.render = seconds_since(phase);
  // POV-Ray's warning when an isosurface's rays met a larger gradient than its max_gradient.
  for (const CsgLeaf& leaf : scene.geometry.program.leaves)
    if (const auto* iso = std::get_if<IsosurfaceLeaf>(&leaf.geom)) {
      const std::string warning = isosurface_gradient_warning(*iso);
      if (!warning.empty()) std::fprintf(stderr, "solidray: warning: %s\n", warning.c_str());
    }
  times.render_cpu = cpu_seconds() - cpu_before;

  phase = Clock::now();
  const GlobalSettings& settings = scene.desc.settings;
  // POV-Ray 3.7 turns gamma handling off for pre-3.7 scenes and for scenes with no #version.
  const bool legacy = !settings.has_assumed_gamma && (!scene.desc.has_version || scene.desc.version < 3.7);
  working_to_linear(image, legacy ? 0.0 : settings.assumed_gamma);
  std::string error;
  if (rect_area(request.render.region) > 0) {
    // A piece of the picture: it says where it belongs and what it was rendered from.
    PartInfo part;
    part.full_width = request.render.width;
    part.full_height = request.render.height;
    part.region = request.render.region;
    part.frame = int(parse.frame_number);
    part.fingerprint = render_fingerprint(*sources, parse, request.render);
    const ImagePlacement placement{part.full_width, part.full_height, part.region.x0, part.region.y0, part_text(part)};
    error = write_image(image, request.output_path, &placement);
  } else {
    error = write_image(image, request.output_path, nullptr, request.output);
  }
  times.write = seconds_since(phase);
  times.total = seconds_since(start);
  times.peak = peak_memory();
  if (!error.empty()) {
    std::fprintf(stderr, "solidray: error: %s\n", error.c_str());
    return kExitIoError;
  }
  if (request.statistics) print_statistics(scene, stats, times);
  return kExitOk;
}

int render_animation(const RenderRequest& request, const FramePlan& plan) {
  if (!plan.animated) {
    RenderRequest still = request;
    set_frame_values(plan, 0, still.parse);
    SessionTimes times;
    RenderStats stats;
    return render_file(still, times, stats);
  }
  for (int frame = plan.first; frame <= plan.last; frame++) {
    RenderRequest one = request;
    set_frame_values(plan, frame, one.parse);
    one.output_path = frame_output_path(request.output_path, frame, plan.digits);
    if (request.statistics)
      std::fprintf(stderr, "frame %d (%d of %d), clock %.6g\n", frame, frame - plan.first + 1,
                   plan.last - plan.first + 1, one.parse.clock);
    SessionTimes times;
    RenderStats stats;
    // Each frame parses the scene anew, as POV-Ray does; the first failure ends the animation.
    const int status = render_file(one, times, stats);
    if (status != kExitOk) return status;
    if (request.statistics) std::fprintf(stderr, "wrote %s\n", one.output_path.c_str());
  }
  return kExitOk;
}

}  // namespace solidray

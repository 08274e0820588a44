#include "render/cli.h"

#include "render/compare.h"
#include "render/corpus.h"
#include "render/image_io.h"
#include "render/merge.h"
#include "render/pov_options.h"
#include "render/session.h"
#include "render/slurm.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <optional>
#include <strings.h>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace solidray {
namespace {

constexpr const char* kUsage =
    "usage: solidray render SCENE [-o OUT] [--width W] [--height H] [--threads N] [--aa T | --no-aa]\n"
    "                             [--aa-method M] [--aa-depth R] [--jitter F] [--spp N] [--max-depth N]\n"
    "                             [-L DIR]... [-D NAME=VALUE]... [--allow-read DIR]... [--accel bvh|grid|none] [--quiet]\n"
    "                             [--json] [--region X0,Y0,X1,Y1 | --tile I/N] [--frames A:B] [--clock X[:Y]]\n"
    "                             [--subset S:E] [--cyclic] [--alpha] [--bits 8|16] [--format EXT]\n"
    "       solidray render SCENE.pov [FILE.ini[SECTION]]... [POV-Ray switches: +W320 +H240 +A0.3 +Oout.png ...]\n"
    "       solidray check SCENE [-L DIR]... [-D NAME=VALUE]... [--allow-read DIR]... [--accel bvh|grid|none] [--json]\n"
    "       solidray compare SCENE [render options] [--out DIR] [--max-bad-share F] [--min-psnr DB]\n"
    "                              [--min-ssim S [--max-mean-shift L]] [--sampled-bar]\n"
    "       solidray compare --corpus DIR [--out DIR] [--width W] [--height H] [--time-limit S] [--check-only]\n"
    "       solidray merge PART... -o OUT [--quiet]\n"
    "       solidray slurm SCENE [render options] --tiles N [--frames A:B] [--partition P] [--time T]\n"
    "                            [--cpus-per-task C] [--out DIR] [--submit [--wait]] [--resume]\n"
    "       solidray --help | --version\n";

constexpr const char* kHelp =
    "\n"
    "Renders POV-Ray 3.7 scene files (.scene, .pov) with constructive solid geometry.\n"
    "\n"
    "commands:\n"
    "  render    render SCENE to an image (PNG by default; the extension of -o picks the format)\n"
    "  check     parse and build SCENE, print diagnostics; exit 1 on errors\n"
    "  compare   render SCENE with povray and with solidray and write a report\n"
    "  merge     put partial images (--region, --tile) back together into the whole picture\n"
    "  slurm     split a render into tiles and frames as a Slurm job array plus a merge job\n"
    "\n"
    "options:\n"
    "  -o OUT             output image (default: the scene's base name + .png, in this folder)\n"
    "  --width W          image width in pixels (default 800)\n"
    "  --height H         image height in pixels (default 600)\n"
    "  --threads N        worker threads (default: all cores)\n"
    "  --aa T             anti-alias: supersample where neighbours differ by T (POV-Ray's +A T)\n"
    "  --no-aa            no anti-aliasing (the default, as in POV-Ray)\n"
    "  --aa-method M      1: R x R samples where neighbours differ (default); 2: recursive subdivision\n"
    "                     of the pixel corners, R-1 levels (POV-Ray's +AM)\n"
    "  --aa-depth R       R for both methods (default 3, POV-Ray's +R3)\n"
    "  --jitter F         jitter AA samples by up to F/2 of their cell (0..1, POV-Ray's +J F); the\n"
    "                     jitter is a hash of the position, so renders stay bit-identical (default 0)\n"
    "  --spp N            stratified supersampling: N jittered samples in every pixel (instead of --aa)\n"
    "  --max-depth N      override global_settings max_trace_level\n"
    "  -L DIR             add an include folder (searched after the scene's folder)\n"
    "  -D NAME=VALUE      declare NAME before parsing (a float, or else a string)\n"
    "  --allow-read DIR   let #include read below DIR too\n"
    "  --max-memory MB    memory the parse (objects, arrays, strings) and the picture's buffers may\n"
    "                     each use (default 8192); a larger picture is refused before rendering\n"
    "  --accel bvh|grid|none  top-level accelerator: bounding hierarchy (default), regular grid,\n"
    "                     or none (every object on every ray, slow); all give the same image\n"
    "  --quiet            no progress line and no statistics\n"
    "  --json             print the diagnostics as one JSON document on stdout instead of text on\n"
    "                     stderr (check, render and compare; the format is in README.md)\n"
    "  --region X0,Y0,X1,Y1  render only these pixels (half-open, origin top left); the file holds\n"
    "                     them alone and records its place and what it was rendered from\n"
    "  --tile I/N         render tile I (0-based) of N tiles in solidray's fixed layout\n"
    "  --frames A:B       animate frames A to B (POV-Ray's +KFI +KFF); files get the frame number\n"
    "  --clock X:Y        the clock runs from X to Y over the frames (+KI +KF, default 0:1);\n"
    "                     --clock X alone sets the clock of a single picture (+K)\n"
    "  --subset S:E       render frames S to E only (+SF +EF; fractions below 1 are of the frames)\n"
    "  --cyclic           cyclic animation: the last frame stops one step short of the end (+KC)\n"
    "  --alpha            write an alpha channel: the background and the light through transparent\n"
    "                     objects, as POV-Ray's +UA (PNG)\n"
    "  --bits 8|16        bits per colour of a PNG file (POV-Ray's +FN16, Bits_Per_Color)\n"
    "  --format EXT       the output format when -o has no extension (POV-Ray's +F: +FN png, +FE exr)\n"
    "  --name=value       the same as --name value\n"
    "  --tiles N          slurm: tiles per frame (one array task each)\n"
    "  --partition P      slurm: the partition to run in\n"
    "  --time T           slurm: time limit of each task (Slurm's format, e.g. 30:00)\n"
    "  --cpus-per-task C  slurm: cores (render threads) per task (default 1)\n"
    "  --submit           slurm: submit with sbatch (default: write the scripts, print the command)\n"
    "  --wait             slurm: with --submit, follow the jobs; exit 5 if a task or the merge failed\n"
    "  --resume           slurm: submit only the pieces and frames that are not done yet\n"
    "  --out DIR          compare: report folder (default compare-<scene>); slurm: output folder\n"
    "                     (default slurm-<scene>), shared by all nodes\n"
    "  --max-bad-share F  compare: largest share of pixels over 8/255 (default 0.005)\n"
    "  --min-psnr DB      compare: smallest PSNR in dB (default 40)\n"
    "  --min-ssim S       compare: pass on block SSIM >= S and mean colour instead (noise patterns)\n"
    "  --max-mean-shift L compare: with --min-ssim, largest mean channel difference (default 4/255)\n"
    "  --sampled-bar      compare: a scene that samples (radiosity, photons, focal blur, jittered area\n"
    "                     lights, crand, rainbow jitter) passes on SSIM >= 0.95, 1/255 (radiosity 0.9, 4/255)\n"
    "  --corpus DIR       compare: every .pov/.scene below DIR, summarised (default out: compare-corpus)\n"
    "  --time-limit S     corpus: seconds per scene and step (default 60)\n"
    "  --check-only       corpus: parse and build only, no renders\n"
    "\n"
    "POV-Ray's command line works too (README.md has the table): +W +H +A -A +AM +R +J +O +I +L +WT\n"
    "+KFI +KFF +KI +KF +K +SF +EF +KC +SR +ER +SC +EC +UA +F +FN16 +MV3.7 +Q9, display and pause\n"
    "switches (+D -D +P -P +V ...) accepted and ignored, KEY=VALUE (Declare=N=V, Width=320), and INI\n"
    "files: FILE.ini, FILE.ini[SECTION], read with POV-Ray's keys, comments and switches; -D alone is\n"
    "display off, -D NAME=VALUE a declare.\n"
    "\n"
    "exit codes: 0 success, 1 errors in the scene (merge: the parts do not fit), 2 bad command\n"
    "            line, 3 I/O failure, 4 compare: the images differ, 5 slurm: a job failed\n";

struct UsageError {
  std::string message;
  bool located = false;  // the message already says where (an INI file's line)
};

struct Args {
  std::string command;
  std::string scene;
  bool scene_from_ini = false;  // the scene came from an INI file's Input_File_Name
  std::string output;
  std::string format;  // --format (+F): the output's extension when -o has none
  std::string out_dir;
  RenderOptions render;
  OutputOptions output_options;  // --alpha, --bits
  ParseOptions parse;
  GeometryOptions geometry;
  double max_bad_share = 0.005;
  double min_psnr = 40.0;
  double min_ssim = 0.0;
  double max_mean_shift = 4.0;
  bool sampled_bar = false;
  bool quiet = false;
  bool json = false;
  std::string corpus;
  double time_limit = 60.0;
  bool check_only = false;
  // Pieces and frames (render, slurm); resolved against the picture size after parsing.
  std::optional<PixelRect> region;
  std::optional<std::pair<int, int>> tile;
  PovRegion pov_region;
  AnimationOptions animation;
  std::vector<std::string> parts;  // merge
  SlurmRequest slurm;
  std::vector<std::string> passthrough;  // slurm: the render options, as given, for every task
};

int parse_int(const std::string& option, const std::string& text, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < lo || v > hi)
    throw UsageError{"bad value '" + text + "' for " + option + " (expected a whole number from " +
                     std::to_string(lo) + " to " + std::to_string(hi) + ")"};
  return int(v);
}

double parse_double(const std::string& option, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v >= lo && v <= hi))
    throw UsageError{"bad value '" + text + "' for " + option + " (expected a number from " +
                     std::to_string(lo) + " to " + std::to_string(hi) + ")"};
  return v;
}

// --max-memory MB: the limit of the parse's heap growth and of the picture's buffers (each).
void take_max_memory(const std::string& text, Args& args) {
  const size_t bytes = size_t(parse_int("--max-memory", text, 1, 1 << 24)) << 20;
  args.parse.limits.max_memory = bytes;
  args.render.max_memory = bytes;
}

// "A:B" as two numbers; a usage error naming the option when it is not.
std::pair<double, double> parse_pair(const std::string& option, const std::string& text) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) throw UsageError{"bad value '" + text + "' for " + option + " (expected A:B)"};
  return {parse_double(option, text.substr(0, colon), -1e30, 1e30),
          parse_double(option, text.substr(colon + 1), -1e30, 1e30)};
}

int whole(const std::string& option, double v) {
  if (v != std::floor(v) || v < 0 || v > 1e9)
    throw UsageError{"bad value for " + option + " (expected frame numbers from 0)"};
  return int(v);
}

// --region and --tile; false when `a` is neither.
template <typename Value>
bool take_piece_option(const std::string& a, Value value, Args& args) {
  if (a == "--region") {
    const std::string v = value();
    args.region = parse_region(v);
    if (!args.region) throw UsageError{"bad value '" + v + "' for --region (expected X0,Y0,X1,Y1)"};
  } else if (a == "--tile") {
    const std::string v = value();
    args.tile = parse_tile(v);
    if (!args.tile) throw UsageError{"bad value '" + v + "' for --tile (expected I/N)"};
  } else {
    return false;
  }
  return true;
}

// --frames, --clock, --subset, --cyclic; false when `a` is none of them.
template <typename Value>
bool take_animation_option(const std::string& a, Value value, Args& args) {
  AnimationOptions& anim = args.animation;
  if (a == "--frames") {
    const auto [first, last] = parse_pair(a, value());
    anim.initial_frame = whole(a, first);
    anim.final_frame = whole(a, last);
  } else if (a == "--clock") {
    const std::string v = value();
    if (v.find(':') == std::string::npos) {
      anim.clock = parse_double(a, v, -1e30, 1e30);
    } else {
      const auto [from, to] = parse_pair(a, v);
      anim.initial_clock = from;
      anim.final_clock = to;
    }
  } else if (a == "--subset") {
    const auto [from, to] = parse_pair(a, value());
    anim.subset_start = from;
    anim.subset_end = to;
  } else if (a == "--cyclic") {
    anim.cyclic = true;
  } else {
    return false;
  }
  return true;
}

// POV-Ray's switches for partial renders and animation, "+NAMEvalue" (or "-NAMEvalue"): each sets
// what one of solidray's options sets. Longer names come first so that KFI is not read as KF.
struct PovSwitch {
  const char* name;
  void (*apply)(Args&, double);
};
constexpr PovSwitch kPovSwitches[] = {
    {"KFI", [](Args& a, double v) { a.animation.initial_frame = whole("+KFI", v); }},
    {"KFF", [](Args& a, double v) { a.animation.final_frame = whole("+KFF", v); }},
    {"KI", [](Args& a, double v) { a.animation.initial_clock = v; }},
    {"KF", [](Args& a, double v) { a.animation.final_clock = v; }},
    {"K", [](Args& a, double v) { a.animation.clock = v; }},
    {"SF", [](Args& a, double v) { a.animation.subset_start = v; }},
    {"EF", [](Args& a, double v) { a.animation.subset_end = v; }},
    {"SC", [](Args& a, double v) { a.pov_region.start_column = v; }},
    {"EC", [](Args& a, double v) { a.pov_region.end_column = v; }},
    {"SR", [](Args& a, double v) { a.pov_region.start_row = v; }},
    {"ER", [](Args& a, double v) { a.pov_region.end_row = v; }},
};

// One POV-Ray switch; false when `a` is not one of them. +KC / -KC turn cyclic animation on / off.
bool take_pov_switch(const std::string& a, Args& args) {
  if (a.size() < 2 || (a[0] != '+' && a[0] != '-')) return false;
  const std::string body = a.substr(1);
  if (body == "KC" || body == "kc") {
    args.animation.cyclic = a[0] == '+';
    return true;
  }
  for (const PovSwitch& sw : kPovSwitches) {
    const size_t n = std::strlen(sw.name);
    if (body.size() <= n || strncasecmp(body.c_str(), sw.name, n) != 0) continue;
    const std::string text = body.substr(n);
    if (!std::isdigit(static_cast<unsigned char>(text[0])) && text[0] != '.' && text[0] != '-') continue;
    sw.apply(args, parse_double(a.substr(0, n + 1), text, -1e30, 1e30));
    return true;
  }
  return false;
}

// True for POV-Ray's +SF / +EF (the subset of frames).
bool is_subset_switch(const std::string& a) {
  return a.size() > 3 && (a[0] == '+' || a[0] == '-') &&
         (strncasecmp(a.c_str() + 1, "SF", 2) == 0 || strncasecmp(a.c_str() + 1, "EF", 2) == 0);
}

// The slurm command's own options; false when `a` is not one of them.
template <typename Value>
bool take_slurm_option(const std::string& a, Value value, Args& args) {
  SlurmRequest& s = args.slurm;
  if (a == "--tiles") s.tiles = parse_int(a, value(), 1, 1 << 20);
  else if (a == "--partition") s.partition = value();
  else if (a == "--time") s.time_limit = value();
  else if (a == "--cpus-per-task") s.cpus_per_task = parse_int(a, value(), 1, 1024);
  else if (a == "--out") s.out_dir = value();
  else if (a == "--submit") s.submit = true;
  else if (a == "--wait") s.wait = true;
  else if (a == "--resume") s.resume = true;
  else return false;
  return true;
}

// solidray's long options; those that take a value say so (POV-Ray's switches pass their values
// through them, and "did you mean" picks from them).
struct LongOption {
  const char* name;
  bool takes_value;
};
constexpr LongOption kLongOptions[] = {
    {"--width", true}, {"--height", true}, {"--threads", true}, {"--aa", true}, {"--no-aa", false},
    {"--aa-method", true}, {"--aa-depth", true}, {"--jitter", true}, {"--spp", true}, {"--max-depth", true},
    {"--allow-read", true}, {"--max-memory", true}, {"--accel", true}, {"--quiet", false}, {"--json", false}, {"--region", true},
    {"--tile", true}, {"--frames", true}, {"--clock", true}, {"--subset", true}, {"--cyclic", false},
    {"--alpha", false}, {"--no-alpha", false}, {"--bits", true}, {"--format", true}, {"--tiles", true},
    {"--partition", true}, {"--time", true}, {"--cpus-per-task", true}, {"--submit", false}, {"--wait", false},
    {"--resume", false}, {"--out", true}, {"--max-bad-share", true}, {"--min-psnr", true}, {"--min-ssim", true},
    {"--max-mean-shift", true}, {"--corpus", true}, {"--time-limit", true}, {"--check-only", false}, {"--sampled-bar", false},
    {"--help", false},
};

std::vector<std::string> long_option_names(bool valued_only) {
  std::vector<std::string> names;
  for (const LongOption& o : kLongOptions)
    if (o.takes_value || !valued_only) names.push_back(o.name);
  return names;
}

// The arguments after the command as solidray's own options: POV-Ray's switches, KEY=VALUE
// options and INI files expanded (render/pov_options.h), "--name=value" split in two. INI
// warnings are printed here; an INI error is a usage error.
std::vector<SourcedArg> expand_arguments(int argc, char** argv) {
  const PovExpansion expansion = expand_pov_arguments(std::vector<std::string>(argv + 2, argv + argc), long_option_names(true));
  for (const std::string& w : expansion.warnings) std::fprintf(stderr, "%s\n", w.c_str());
  if (!expansion.error.empty())
    throw UsageError{expansion.error_origin.empty() ? expansion.error : expansion.error_origin + ": error: " + expansion.error,
                     !expansion.error_origin.empty()};
  std::vector<SourcedArg> items;
  for (const SourcedArg& a : expansion.args) {
    const size_t eq = a.text.find('=');
    if (a.text.rfind("--", 0) == 0 && eq != std::string::npos) {
      items.push_back({a.text.substr(0, eq), a.origin, a.written});
      items.push_back({a.text.substr(eq + 1), a.origin, a.written});
    } else {
      items.push_back(a);
    }
  }
  return items;
}

// "unknown option" with the nearest known one.
// An option of another command says so instead of suggesting itself.
UsageError unknown_option(const std::string& a, const std::string& command) {
  const std::vector<std::string> names = long_option_names(false);
  if (std::find(names.begin(), names.end(), a) != names.end()) {
    const std::string hint = a == "--out" && command != "compare" ? " (the output image is -o FILE)" : "";
    return UsageError{"option '" + a + "' is not an option of '" + command + "'" + hint};
  }
  std::string near = nearest_name(a, names);
  return UsageError{"unknown option '" + a + "' for '" + command + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)")};
}

// Reads argument `a` (and its value, through `value`) into args. True when a slurm task must get it
// too: the render options, as given (not the scene, --quiet, slurm's own options, the subset).
template <typename Value>
bool take_argument(const std::string& a, Value value, const SourcedArg& item, Args& args) {
  // check takes the render options too (an INI file or POV-Ray switches written for render), and
  // the picture size, which the scene sees as image_width and image_height.
  const bool renders = args.command != "merge";
  const bool pieces = args.command == "render" || args.command == "slurm";
  const bool slurm = args.command == "slurm";
  const bool compare = args.command == "compare";
  // slurm hands its render options on to every task, except the subset (each task renders one
  // frame of it) and the pieces (each task renders one tile).
  if (slurm && take_slurm_option(a, value, args)) return false;
  if (slurm && (a == "-o" || a == "--region" || a == "--tile"))
    throw UsageError{a + " does not go with slurm (it picks the tiles and names the files in --out)"};
  if (slurm && a == "--subset") return !take_animation_option(a, value, args);
  if (slurm && is_subset_switch(a)) return !take_pov_switch(a, args);
  if (args.command == "merge") {
    if (a == "-o") args.output = value();
    else if (a == "--quiet") args.quiet = true;
    else if (!a.empty() && a[0] == '-') throw unknown_option(a, args.command);
    else args.parts.push_back(a);
    return false;
  }
  if (pieces && (take_piece_option(a, value, args) || take_animation_option(a, value, args) || take_pov_switch(a, args)))
    return true;
  if (a == "-L") {
    args.parse.library_paths.push_back(value());
  } else if (a.rfind("-L", 0) == 0 && a.size() > 2) {
    args.parse.library_paths.push_back(a.substr(2));
  } else if (a == "-D") {
    const std::string d = value();
    const size_t eq = d.find('=');
    if (eq == 0 || eq == std::string::npos) throw UsageError{"-D needs NAME=VALUE, got '" + d + "'"};
    if (const std::string why = define_name_error(d.substr(0, eq)); !why.empty()) throw UsageError{why};
    args.parse.defines.emplace_back(d.substr(0, eq), d.substr(eq + 1));
  } else if (a == "--json") {
    args.json = true;
  } else if (a == "--allow-read") {
    args.parse.allow_read.push_back(value());
  } else if (a == "--max-memory") {
    take_max_memory(value(), args);
  } else if (a == "--accel") {
    const std::string v = value();
    if (v == "bvh") args.geometry.accel = Accel::bvh;
    else if (v == "grid") args.geometry.accel = Accel::grid;
    else if (v == "none") args.geometry.accel = Accel::none;
    else throw UsageError{"bad value '" + v + "' for --accel (expected bvh, grid or none)"};
  } else if (renders && a == "-o") {
    args.output = value();
  } else if (renders && a == "--width") {
    args.render.width = parse_int(a, value(), 1, 65536);
  } else if (renders && a == "--height") {
    args.render.height = parse_int(a, value(), 1, 65536);
  } else if (renders && a == "--threads") {
    args.render.threads = parse_int(a, value(), 1, 1024);
  } else if (renders && a == "--aa") {
    args.render.antialias = true;
    args.render.aa_threshold = parse_double(a, value(), 0.0, 3.0);
  } else if (renders && a == "--no-aa") {
    args.render.antialias = false;
  } else if (renders && a == "--spp") {
    args.render.spp = parse_int(a, value(), 1, 4096);
  } else if (renders && a == "--aa-method") {
    args.render.aa_method = parse_int(a, value(), 1, 2);
  } else if (renders && a == "--jitter") {
    args.render.jitter = parse_double(a, value(), 0.0, 1.0);
  } else if (renders && a == "--aa-depth") {
    args.render.aa_depth = parse_int(a, value(), 1, 9);
  } else if (renders && a == "--max-depth") {
    args.render.max_trace_level = parse_int(a, value(), 1, 256);
  } else if (renders && (a == "--alpha" || a == "--no-alpha")) {
    args.output_options.alpha = args.render.alpha = a == "--alpha";
  } else if (renders && a == "--bits") {
    args.output_options.bits = parse_int(a, value(), 8, 16);
    if (args.output_options.bits != 8 && args.output_options.bits != 16)
      throw UsageError{"bad value for --bits (expected 8 or 16)"};
  } else if (renders && a == "--format") {
    args.format = value();
    if (args.format.empty() || args.format.find_first_of("./") != std::string::npos)
      throw UsageError{"bad value '" + args.format + "' for --format (expected an extension such as png or exr)"};
  } else if (renders && a == "--quiet") {
    args.quiet = true;
    return false;
  } else if (compare && a == "--out") {
    args.out_dir = value();
  } else if (compare && a == "--max-bad-share") {
    args.max_bad_share = parse_double(a, value(), 0.0, 1.0);
  } else if (compare && a == "--min-psnr") {
    args.min_psnr = parse_double(a, value(), 0.0, 1000.0);
  } else if (compare && a == "--min-ssim") {
    args.min_ssim = parse_double(a, value(), 0.0, 1.0);
  } else if (compare && a == "--max-mean-shift") {
    args.max_mean_shift = parse_double(a, value(), 0.0, 255.0);
  } else if (compare && a == "--corpus") {
    args.corpus = value();
  } else if (compare && a == "--time-limit") {
    args.time_limit = parse_double(a, value(), 0.1, 86400.0);
  } else if (compare && a == "--check-only") {
    args.check_only = true;
  } else if (compare && a == "--sampled-bar") {
    args.sampled_bar = true;
  } else if (!a.empty() && (a[0] == '-' || a[0] == '+')) {
    throw unknown_option(a, args.command);
  } else {
    // The scene: one on the command line; an INI file's Input_File_Name and the command line's
    // scene replace each other, the last one given wins, as in POV-Ray.
    const bool from_ini = !item.origin.empty();
    if (!args.scene.empty() && !from_ini && !args.scene_from_ini)
      throw UsageError{"unexpected argument '" + a + "' (one scene at a time)"};
    args.scene = a;
    args.scene_from_ini = from_ini;
    return false;
  }
  return true;
}

Args parse_args(int argc, char** argv) {
  Args args;
  if (argc < 2) throw UsageError{"missing command"};
  args.command = argv[1];
  if (args.command != "render" && args.command != "check" && args.command != "compare" && args.command != "merge" &&
      args.command != "slurm") {
    const std::string near = nearest_name(args.command, {"render", "check", "compare", "merge", "slurm"});
    throw UsageError{"unknown command '" + args.command + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)")};
  }
  const std::vector<SourcedArg> items = expand_arguments(argc, argv);
  const bool slurm = args.command == "slurm";
  for (size_t i = 0; i < items.size(); i++) {
    const SourcedArg& item = items[i];
    const std::string& a = item.text;
    const size_t start = i;
    auto value = [&]() -> std::string {
      if (i + 1 >= items.size()) throw UsageError{"option " + a + " needs a value"};
      return items[++i].text;
    };
    try {
      const bool passed = take_argument(a, value, item, args);
      if (slurm && passed)
        for (size_t k = start; k <= i; k++) args.passthrough.push_back(items[k].text);
    } catch (UsageError& e) {
      // An option read from an INI file: say where it was written.
      if (!item.origin.empty() && !e.located)
        e.message = item.origin + ": error: " + e.message + " (from '" + item.written + "')";
      e.located = e.located || !item.origin.empty();
      throw;
    }
  }
  if (args.command == "merge") {
    if (args.parts.empty()) throw UsageError{"merge needs the PART files"};
    if (args.output.empty()) throw UsageError{"merge needs -o OUT"};
    return args;
  }
  if (!args.corpus.empty() && args.json) throw UsageError{"--json does not go with --corpus (it writes summary.json)"};
  if (!args.corpus.empty() && !args.scene.empty())
    throw UsageError{"give either a SCENE or --corpus DIR, not both"};
  if (args.scene.empty() && args.corpus.empty()) throw UsageError{"missing SCENE for '" + args.command + "'"};
  return args;
}

// The image file: -o (+O, Output_File_Name) as given; a folder gets the scene's base name in it and a
// name with no extension gets the format's (--format, +F; PNG by default), as POV-Ray names them.
std::string output_path(const Args& args) {
  namespace fs = std::filesystem;
  const std::string ext = args.format.empty() ? "png" : args.format;
  const std::string base = fs::path(args.scene).stem().string() + "." + ext;
  std::error_code ec;
  if (args.output.empty()) return base;
  if (args.output.back() == '/' || fs::is_directory(args.output, ec)) return (fs::path(args.output) / base).string();
  const std::string given = fs::path(args.output).extension().string();
  if (given.empty()) return args.output + "." + ext;
  if (!args.format.empty() && strcasecmp(given.c_str() + 1, ext.c_str()) != 0)
    throw UsageError{"the output file type (" + ext + ") and the output name '" + args.output + "' disagree"};
  return args.output;
}

// Why the image cannot be written to `path` (its folder is missing or not writable), or "": said
// before rendering, not after.
std::string output_path_error(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  std::error_code ec;
  if (!fs::exists(folder, ec)) return "cannot write '" + path + "': the folder '" + folder.string() + "' does not exist";
  if (!fs::is_directory(folder, ec)) return "cannot write '" + path + "': '" + folder.string() + "' is not a folder";
  if (access(folder.c_str(), W_OK) != 0)
    return "cannot write '" + path + "' in '" + folder.string() + "': " + std::strerror(errno);
  if (fs::is_directory(path, ec)) return "cannot write '" + path + "': it is a folder";
  return "";
}

// The region the options name (--region, --tile or POV-Ray's +SC +EC +SR +ER, one of them),
// checked against the picture; empty when none was given.
PixelRect resolve_region(const Args& args) {
  const int width = args.render.width, height = args.render.height;
  const PovRegion& pov = args.pov_region;
  const bool has_pov = pov.start_column || pov.end_column || pov.start_row || pov.end_row;
  if (int(args.region.has_value()) + int(args.tile.has_value()) + int(has_pov) > 1)
    throw UsageError{"give one of --region, --tile and +SC/+EC/+SR/+ER"};
  if (args.tile) {
    const auto [index, count] = *args.tile;
    if (count < 1 || count > max_tiles(width, height))
      throw UsageError{"--tile " + std::to_string(index) + "/" + std::to_string(count) + ": a " + std::to_string(width) +
                       "x" + std::to_string(height) + " picture has 1 to " +
                       std::to_string(max_tiles(width, height)) + " tiles"};
    if (index < 0 || index >= count)
      throw UsageError{"--tile " + std::to_string(index) + "/" + std::to_string(count) + ": tiles are numbered 0 to " +
                       std::to_string(count - 1)};
    return tile_rect(index, count, width, height);
  }
  if (args.region) {
    const PixelRect& r = *args.region;
    if (r.x0 < 0 || r.y0 < 0 || r.x1 > width || r.y1 > height || r.x1 <= r.x0 || r.y1 <= r.y0)
      throw UsageError{"--region " + describe_rect(r) + " is empty or not inside the " + std::to_string(width) + "x" +
                       std::to_string(height) + " picture (X0,Y0,X1,Y1, half-open)"};
    return r;
  }
  if (has_pov) {
    std::string error;
    const std::optional<PixelRect> r = resolve_pov_region(pov, width, height, error);
    if (!r) throw UsageError{error};
    return *r;
  }
  return {};
}

// The absolute path of this binary.
std::string self_path(const char* argv0) {
  std::error_code ec;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  return ec ? std::filesystem::absolute(argv0).string() : self;
}

// Why the scene file cannot be read, or "".
std::string scene_error(const std::string& scene) {
  std::error_code ec;
  if (std::filesystem::is_directory(scene, ec)) return "it is a folder, not a scene file";
  if (!std::filesystem::exists(scene, ec)) return "no such file";
  if (access(scene.c_str(), R_OK) != 0) return std::strerror(errno);
  if (!std::filesystem::is_regular_file(scene, ec)) return "not a regular file";
  return "";
}

// "try 'solidray render --help'" (the command's, when it is one), a whole line.
std::string help_hint(int argc, char** argv) {
  const std::string command = argc >= 2 ? argv[1] : "";
  const bool known = command == "render" || command == "check" || command == "compare" || command == "merge" ||
                     command == "slurm";
  return "try 'solidray " + (known ? command + " " : std::string()) + "--help'\n";
}

// True for --help and -h.
bool is_help(const char* a) { return std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0; }

}  // namespace

int run_cli(int argc, char** argv) {
  // --help anywhere (solidray --help, solidray render --help) prints the usage and the options.
  if (argc >= 2 && (is_help(argv[1]) || (argc >= 3 && is_help(argv[2])))) {
    std::fputs(kUsage, stdout);
    std::fputs(kHelp, stdout);
    return kExitOk;
  }
  if (argc >= 2 && std::string(argv[1]) == "--version") {
    std::printf("solidray %s\n", SOLIDRAY_VERSION);
    return kExitOk;
  }
  Args args;
  FramePlan plan;
  try {
    args = parse_args(argc, argv);
    if (args.command == "render" || args.command == "slurm") {
      args.render.region = resolve_region(args);
      if (args.command == "slurm" && rect_area(args.render.region) > 0)
        throw UsageError{"+SC/+EC/+SR/+ER do not go with slurm (it renders the whole picture in --tiles)"};
      std::string error;
      const std::optional<FramePlan> p = plan_frames(args.animation, error);
      if (!p) throw UsageError{error};
      plan = *p;
    }
    if (args.command == "slurm" && args.slurm.wait && !args.slurm.submit) throw UsageError{"--wait needs --submit"};
  } catch (const UsageError& e) {
    // One line, and where to read more: the usage would bury the message.
    if (e.located) std::fprintf(stderr, "%s\n", e.message.c_str());
    else std::fprintf(stderr, "solidray: error: %s\n", e.message.c_str());
    std::fputs(help_hint(argc, argv).c_str(), stderr);
    return kExitUsage;
  }
  if (args.command == "merge") {
    MergeRequest merge;
    merge.parts = args.parts;
    merge.output = args.output;
    merge.quiet = args.quiet;
    return merge_parts(merge);
  }
  if (!args.corpus.empty()) {
    CorpusRequest corpus;
    std::error_code ec;
    corpus.self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    if (ec) corpus.self = argv[0];
    corpus.dir = args.corpus;
    corpus.out_dir = args.out_dir.empty() ? "compare-corpus" : args.out_dir;
    corpus.width = args.render.width == RenderOptions{}.width ? 160 : args.render.width;
    corpus.height = args.render.height == RenderOptions{}.height ? 120 : args.render.height;
    corpus.time_limit = args.time_limit;
    corpus.check_only = args.check_only;
    return run_corpus(corpus);
  }
  if (const std::string why = scene_error(args.scene); !why.empty()) {
    std::fprintf(stderr, "solidray: error: cannot read scene '%s': %s\n", args.scene.c_str(), why.c_str());
    return kExitIoError;
  }
  const DiagnosticFormat format = args.json ? DiagnosticFormat::json : DiagnosticFormat::text;
  if (args.command == "check") {
    args.parse.image_width = args.render.width;
    args.parse.image_height = args.render.height;
    return check_file(args.scene, args.parse, args.geometry, format);
  }

  RenderRequest request;
  request.scene_path = args.scene;
  try {
    request.output_path = output_path(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "solidray: error: %s\n%s", e.message.c_str(), help_hint(argc, argv).c_str());
    return kExitUsage;
  }
  request.output = args.output_options;
  request.parse = args.parse;
  request.render = args.render;
  request.geometry = args.geometry;
  request.progress = !args.quiet && isatty(2);
  request.statistics = !args.quiet;
  request.diagnostics = format;
  if (args.command == "compare") {
    CompareRequest compare;
    compare.render = request;
    compare.out_dir = args.out_dir.empty() ? "compare-" + std::filesystem::path(args.scene).stem().string()
                                           : args.out_dir;
    compare.max_bad_share = args.max_bad_share;
    compare.min_psnr = args.min_psnr;
    compare.min_ssim = args.min_ssim;
    compare.max_mean_shift = args.max_mean_shift;
    compare.sampled_bar = args.sampled_bar;
    compare.quiet = args.quiet;
    return run_compare(compare);
  }
  if (rect_area(args.render.region) > 0 && !is_part_format(request.output_path)) {
    std::fprintf(stderr, "solidray: error: a partial image (--region, --tile, +SC/+EC/+SR/+ER) is written as .png or .exr, not '%s'\n%s",
                 request.output_path.c_str(), help_hint(argc, argv).c_str());
    return kExitUsage;
  }
  if (rect_area(args.render.region) > 0 && (request.output.alpha || request.output.bits != 8)) {
    std::fprintf(stderr, "solidray: error: a partial image (--region, --tile, +SC/+EC/+SR/+ER) is written without alpha, in 8 bits per colour\n%s",
                 help_hint(argc, argv).c_str());
    return kExitUsage;
  }
  const std::string extension = std::filesystem::path(request.output_path).extension().string();
  if (strcasecmp(extension.c_str(), ".png") != 0) {
    if (const std::string why = image_module_error(); !why.empty()) {
      std::fprintf(stderr, "solidray: error: cannot write '%s': %s\n", request.output_path.c_str(), why.c_str());
      return kExitIoError;
    }
  }
  if (!is_writable_format(request.output_path)) {
    std::fprintf(stderr,
                 "solidray: error: cannot write '%s': unknown image format '%s' (known: .png, .exr, .hdr, .tif, .jpg, "
                 ".tga, .bmp, .ppm, .pfm and OpenImageIO's other formats)\n%s",
                 request.output_path.c_str(), extension.c_str(), help_hint(argc, argv).c_str());
    return kExitUsage;
  }
  const bool png = strcasecmp(std::filesystem::path(request.output_path).extension().c_str(), ".png") == 0;
  if ((request.output.alpha || request.output.bits == 16) && !png) {
    std::fprintf(stderr, "solidray: error: cannot write '%s': %s is written to PNG files only\n%s",
                 request.output_path.c_str(), request.output.alpha ? "an alpha channel (+UA, --alpha)" : "16 bits per colour (+FN16, --bits 16)",
                 help_hint(argc, argv).c_str());
    return kExitUsage;
  }
  if (args.command == "render") {
    if (const std::string why = output_path_error(request.output_path); !why.empty()) {
      std::fprintf(stderr, "solidray: error: %s\n", why.c_str());
      return kExitIoError;
    }
  }
  if (args.command == "slurm") {
    SlurmRequest slurm = args.slurm;
    slurm.self = self_path(argv[0]);
    slurm.scene = std::filesystem::absolute(args.scene).lexically_normal().string();
    slurm.render_args = args.passthrough;
    slurm.plan = plan;
    slurm.parse = args.parse;
    slurm.render = args.render;
    const std::string out = slurm.out_dir.empty() ? "slurm-" + std::filesystem::path(args.scene).stem().string()
                                                  : slurm.out_dir;
    slurm.out_dir = std::filesystem::absolute(out).lexically_normal().string();
    if (slurm.tiles > max_tiles(args.render.width, args.render.height)) {
      std::fprintf(stderr, "solidray: error: --tiles %d: a %dx%d picture has at most %d tiles\n%s", slurm.tiles,
                   args.render.width, args.render.height, max_tiles(args.render.width, args.render.height), help_hint(argc, argv).c_str());
      return kExitUsage;
    }
    return run_slurm(slurm);
  }
  const int status = render_animation(request, plan);
  if (status == kExitOk && !args.quiet && !plan.animated) std::fprintf(stderr, "wrote %s\n", request.output_path.c_str());
  return status;
}

}  // namespace solidray

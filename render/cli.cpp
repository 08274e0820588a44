#include "render/cli.h"

#include "render/compare.h"
#include "render/corpus.h"
#include "render/image_io.h"
#include "render/session.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace solidray {
namespace {

constexpr const char* kUsage =
    "usage: solidray render SCENE [-o OUT] [--width W] [--height H] [--threads N] [--aa T | --no-aa]\n"
    "                             [--aa-method M] [--aa-depth R] [--jitter F] [--spp N] [--max-depth N]\n"
    "                             [-L DIR]... [-D NAME=VALUE]... [--allow-read DIR]... [--accel bvh|grid|none] [--quiet]\n"
    "                             [--json]\n"
    "       solidray check SCENE [-L DIR]... [-D NAME=VALUE]... [--allow-read DIR]... [--accel bvh|grid|none] [--json]\n"
    "       solidray compare SCENE [render options] [--out DIR] [--max-bad-share F] [--min-psnr DB]\n"
    "                              [--min-ssim S [--max-mean-shift L]]\n"
    "       solidray compare --corpus DIR [--out DIR] [--width W] [--height H] [--time-limit S] [--check-only]\n"
    "       solidray --help | --version\n";

constexpr const char* kHelp =
    "\n"
    "Renders POV-Ray 3.7 scene files (.scene, .pov) with constructive solid geometry.\n"
    "\n"
    "commands:\n"
    "  render    render SCENE to an image (PNG by default; the extension of -o picks the format)\n"
    "  check     parse and build SCENE, print diagnostics; exit 1 on errors\n"
    "  compare   render SCENE with povray and with solidray and write a report\n"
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
    "  --accel bvh|grid|none  top-level accelerator: bounding hierarchy (default), regular grid,\n"
    "                     or none (every object on every ray, slow); all give the same image\n"
    "  --quiet            no progress line and no statistics\n"
    "  --json             print the diagnostics as one JSON document on stdout instead of text on\n"
    "                     stderr (check, render and compare; the format is in README.md)\n"
    "  --out DIR          compare: report folder (default compare-<scene>)\n"
    "  --max-bad-share F  compare: largest share of pixels over 8/255 (default 0.005)\n"
    "  --min-psnr DB      compare: smallest PSNR in dB (default 40)\n"
    "  --min-ssim S       compare: pass on block SSIM >= S and mean colour instead (noise patterns)\n"
    "  --max-mean-shift L compare: with --min-ssim, largest mean channel difference (default 4/255)\n"
    "  --corpus DIR       compare: every .pov/.scene below DIR, summarised (default out: compare-corpus)\n"
    "  --time-limit S     corpus: seconds per scene and step (default 60)\n"
    "  --check-only       corpus: parse and build only, no renders\n"
    "\n"
    "exit codes: 0 success, 1 errors in the scene, 2 bad command line, 3 I/O failure,\n"
    "            4 compare: the images differ\n";

struct UsageError {
  std::string message;
};

struct Args {
  std::string command;
  std::string scene;
  std::string output;
  std::string out_dir;
  RenderOptions render;
  ParseOptions parse;
  GeometryOptions geometry;
  double max_bad_share = 0.005;
  double min_psnr = 40.0;
  double min_ssim = 0.0;
  double max_mean_shift = 4.0;
  bool quiet = false;
  bool json = false;
  std::string corpus;
  double time_limit = 60.0;
  bool check_only = false;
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

Args parse_args(int argc, char** argv) {
  Args args;
  if (argc < 2) throw UsageError{"missing command"};
  args.command = argv[1];
  if (args.command != "render" && args.command != "check" && args.command != "compare")
    throw UsageError{"unknown command '" + args.command + "'"};
  const bool renders = args.command != "check";
  for (int i = 2; i < argc; i++) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError{"option " + a + " needs a value"};
      return argv[++i];
    };
    if (a == "-L") {
      args.parse.library_paths.push_back(value());
    } else if (a.rfind("-L", 0) == 0 && a.size() > 2) {
      args.parse.library_paths.push_back(a.substr(2));
    } else if (a == "-D") {
      const std::string d = value();
      const size_t eq = d.find('=');
      if (eq == 0 || eq == std::string::npos) throw UsageError{"-D needs NAME=VALUE, got '" + d + "'"};
      args.parse.defines.emplace_back(d.substr(0, eq), d.substr(eq + 1));
    } else if (a == "--json") {
      args.json = true;
    } else if (a == "--allow-read") {
      args.parse.allow_read.push_back(value());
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
    } else if (renders && a == "--quiet") {
      args.quiet = true;
    } else if (args.command == "compare" && a == "--out") {
      args.out_dir = value();
    } else if (args.command == "compare" && a == "--max-bad-share") {
      args.max_bad_share = parse_double(a, value(), 0.0, 1.0);
    } else if (args.command == "compare" && a == "--min-psnr") {
      args.min_psnr = parse_double(a, value(), 0.0, 1000.0);
    } else if (args.command == "compare" && a == "--min-ssim") {
      args.min_ssim = parse_double(a, value(), 0.0, 1.0);
    } else if (args.command == "compare" && a == "--max-mean-shift") {
      args.max_mean_shift = parse_double(a, value(), 0.0, 255.0);
    } else if (args.command == "compare" && a == "--corpus") {
      args.corpus = value();
    } else if (args.command == "compare" && a == "--time-limit") {
      args.time_limit = parse_double(a, value(), 0.1, 86400.0);
    } else if (args.command == "compare" && a == "--check-only") {
      args.check_only = true;
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError{"unknown option '" + a + "' for '" + args.command + "'"};
    } else if (args.scene.empty()) {
      args.scene = a;
    } else {
      throw UsageError{"unexpected argument '" + a + "' (one scene at a time)"};
    }
  }
  if (!args.corpus.empty() && args.json) throw UsageError{"--json does not go with --corpus (it writes summary.json)"};
  if (!args.corpus.empty() && !args.scene.empty())
    throw UsageError{"give either a SCENE or --corpus DIR, not both"};
  if (args.scene.empty() && args.corpus.empty()) throw UsageError{"missing SCENE for '" + args.command + "'"};
  return args;
}

std::string default_output(const std::string& scene) {
  return std::filesystem::path(scene).stem().string() + ".png";
}

}  // namespace

int run_cli(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(kUsage, stdout);
    std::fputs(kHelp, stdout);
    return kExitOk;
  }
  if (argc >= 2 && std::string(argv[1]) == "--version") {
    std::printf("solidray %s\n", SOLIDRAY_VERSION);
    return kExitOk;
  }
  Args args;
  try {
    args = parse_args(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "solidray: error: %s\n%s", e.message.c_str(), kUsage);
    return kExitUsage;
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
  if (!std::filesystem::is_regular_file(args.scene)) {
    std::fprintf(stderr, "solidray: error: cannot read scene '%s': no such file\n", args.scene.c_str());
    return kExitIoError;
  }
  const DiagnosticFormat format = args.json ? DiagnosticFormat::json : DiagnosticFormat::text;
  if (args.command == "check") return check_file(args.scene, args.parse, args.geometry, format);

  RenderRequest request;
  request.scene_path = args.scene;
  request.output_path = args.output.empty() ? default_output(args.scene) : args.output;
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
    compare.quiet = args.quiet;
    return run_compare(compare);
  }
  if (!is_writable_format(request.output_path)) {
    std::fprintf(stderr, "solidray: error: cannot write '%s': unknown image format\n%s",
                 request.output_path.c_str(), kUsage);
    return kExitUsage;
  }
  SessionTimes times;
  RenderStats stats;
  const int status = render_file(request, times, stats);
  if (status == kExitOk && !args.quiet) std::fprintf(stderr, "wrote %s\n", request.output_path.c_str());
  return status;
}

}  // namespace solidray

#include "render/compare.h"

#include "render/cli.h"
#include "render/image_io.h"
#include "render/json.h"
#include "render/process.h"
#include "render/report_html.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <fcntl.h>
#include <unistd.h>

namespace solidray {
namespace fs = std::filesystem;

namespace {

// Luminance weights for SSIM (Rec. 709).
double luminance(const glm::vec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// SSIM of one block with the usual constants for a [0,1] range.
double block_ssim(const Image& a, const Image& b, int x0, int y0, int size) {
  constexpr double kC1 = 0.01 * 0.01, kC2 = 0.03 * 0.03;
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  int n = 0;
  for (int y = y0; y < std::min(y0 + size, a.height); y++)
    for (int x = x0; x < std::min(x0 + size, a.width); x++) {
      const double la = luminance(pixel(a, x, y)), lb = luminance(pixel(b, x, y));
      sa += la, sb += lb, saa += la * la, sbb += lb * lb, sab += la * lb;
      n++;
    }
  const double ma = sa / n, mb = sb / n;
  const double va = saa / n - ma * ma, vb = sbb / n - mb * mb, cov = sab / n - ma * mb;
  return ((2 * ma * mb + kC1) * (2 * cov + kC2)) / ((ma * ma + mb * mb + kC1) * (va + vb + kC2));
}

// Seconds in "Parse Time: ... (0.123 seconds)" style lines of POV-Ray's statistics, or -1.
double pov_seconds(const std::string& log, const std::string& label) {
  size_t at = log.find(label);
  if (at == std::string::npos) return -1.0;
  at = log.find('(', at);
  if (at == std::string::npos) return -1.0;
  return std::atof(log.c_str() + at + 1);
}

// The error (of 255) at which the heat map reaches full scale (white).
constexpr int kHeatFullScale = 32;

// The heat map's colour for a channel difference `error` (of 255): black where equal, through red
// to yellow and white at kHeatFullScale and above. The map is written through the sRGB encoder, so
// linear ramps suffice.
glm::vec3 heat_colour(double error) {
  const float e = float(std::min(1.0, error / kHeatFullScale));
  return glm::vec3(std::min(1.0f, 3 * e), std::clamp(3 * e - 1, 0.0f, 1.0f), std::clamp(3 * e - 2, 0.0f, 1.0f));
}

// A heat map of the per-pixel error: each pixel's largest channel difference as heat_colour.
Image diff_heat_map(const Image& a, const Image& b) {
  Image heat = make_image(a.width, a.height);
  for (size_t i = 0; i < a.pixels.size(); i++) {
    const glm::vec3 d = glm::abs(a.pixels[i] - b.pixels[i]);
    heat.pixels[i] = heat_colour(std::round(std::max({d.r, d.g, d.b}) * 255.0f));
  }
  return heat;
}

// The heat map's colour bar: kHeatFullScale + 1 steps of 10 pixels, errors 0 to kHeatFullScale.
Image heat_colour_bar() {
  Image bar = make_image(10 * (kHeatFullScale + 1), 1);
  for (int x = 0; x < bar.width; x++) pixel(bar, x, 0) = heat_colour(x / 10);
  return bar;
}

Image side_by_side(const std::vector<const Image*>& images) {
  const int gap = 4;
  int width = 0, height = 0;
  for (const Image* im : images) width += im->width + gap, height = std::max(height, im->height);
  Image strip = make_image(width - gap, height);
  int x0 = 0;
  for (const Image* im : images) {
    for (int y = 0; y < im->height; y++)
      for (int x = 0; x < im->width; x++) pixel(strip, x0 + x, y) = pixel(*im, x, y);
    x0 += im->width + gap;
  }
  return strip;
}

}  // namespace

ImageMetrics compare_images(const Image& a, const Image& b) {
  ImageMetrics m;
  const size_t n = a.pixels.size();
  double sum = 0.0, sum_sq = 0.0;
  size_t over_8 = 0, over_1 = 0;
  std::vector<ImageMetrics::Worst> all;
  for (size_t i = 0; i < n; i++) {
    double worst = 0.0;
    for (int c = 0; c < 3; c++) {
      const double d = std::abs(double(a.pixels[i][c]) - double(b.pixels[i][c])) * 255.0;
      sum += d;
      sum_sq += d * d;
      worst = std::max(worst, d);
    }
    m.max_error = std::max(m.max_error, worst);
    // Half a level of slack: the files hold whole levels, read back as floats.
    if (worst > 8.5) over_8++;
    if (worst > 1.5) over_1++;
    if (worst > 0.5) all.push_back({int(i % a.width), int(i / a.width), worst});
  }
  m.mean_error = n ? sum / (3.0 * n) : 0.0;
  for (int c = 0; c < 3; c++) {
    double ma = 0.0, mb = 0.0;
    for (size_t i = 0; i < n; i++) ma += a.pixels[i][c], mb += b.pixels[i][c];
    if (n) m.mean_shift = std::max(m.mean_shift, std::abs(ma - mb) / n * 255.0);
  }
  m.rms = n ? std::sqrt(sum_sq / (3.0 * n)) : 0.0;
  m.psnr = m.rms > 0.0 ? 20.0 * std::log10(255.0 / m.rms) : kInfinity;
  m.share_over_8 = n ? double(over_8) / n : 0.0;
  m.share_over_1 = n ? double(over_1) / n : 0.0;
  double ssim_sum = 0.0;
  int blocks = 0;
  for (int y = 0; y < a.height; y += 8)
    for (int x = 0; x < a.width; x += 8) ssim_sum += block_ssim(a, b, x, y, 8), blocks++;
  m.ssim = blocks ? ssim_sum / blocks : 1.0;
  std::stable_sort(all.begin(), all.end(), [](const auto& p, const auto& q) { return p.error > q.error; });
  if (all.size() > 10) all.resize(10);
  m.worst = all;
  return m;
}

namespace {

// POV-Ray's side of a comparison.
struct PovRun {
  double wall = 0.0;               // seconds, the whole process
  std::string log;                 // its console output, with the statistics
  std::vector<std::string> args;   // its command line
  fs::path folder;                 // the folder it ran in
};

// Everything the report files say about one comparison.
struct CompareResult {
  fs::path scene;
  fs::path out_dir;
  ImageMetrics metrics;
  bool pass = false;
  PovRun pov;
  SessionTimes times;  // solidray's
  std::string log;     // what solidray printed on stderr (solidray.log)
  std::string json;    // with --json, the diagnostics document it printed on stdout (solidray.json)
  std::vector<std::string> sampled;  // the scene's sampled features, when --sampled-bar chose the bar
};

// The bar for a scene that samples: block SSIM ≥ 0.9 and a mean colour within 4/255 with
// radiosity (POV-Ray's own renders on 1 and 2 threads are as far apart, see the README), else the
// jitter tests' SSIM ≥ 0.95 and 1/255.
CompareRequest sampled_bar(const CompareRequest& request, const std::vector<std::string>& sampled) {
  CompareRequest bar = request;
  if (!request.sampled_bar || request.min_ssim > 0.0 || sampled.empty()) return bar;
  const bool radiosity = std::find(sampled.begin(), sampled.end(), "radiosity") != sampled.end();
  bar.min_ssim = radiosity ? 0.9 : 0.95;
  bar.max_mean_shift = radiosity ? 4.0 : 1.0;
  return bar;
}

// The povray command line that renders the picture solidray renders for `render`.
std::vector<std::string> povray_arguments(const std::string& povray, const fs::path& scene, const fs::path& image,
                                          const RenderRequest& render) {
  const RenderOptions& ro = render.render;
  std::vector<std::string> args = {povray, "+I" + scene.string(), "+O" + image.string(),
                                   "+W" + std::to_string(ro.width), "+H" + std::to_string(ro.height), "-D",
                                   "+FN8"};
  const int threads = ro.threads > 0 ? ro.threads : 2;
  args.push_back("+WT" + std::to_string(threads));
  if (ro.antialias) {
    char aa[64];
    std::snprintf(aa, sizeof aa, "+A%g", ro.aa_threshold);
    args.push_back(aa);
    args.push_back("+AM" + std::to_string(ro.aa_method));
    args.push_back("+R" + std::to_string(ro.aa_depth));
    if (ro.jitter > 0.0) {
      // POV-Ray jitters by its own table: the samples move alike, not to the same places.
      std::snprintf(aa, sizeof aa, "+J%g", ro.jitter);
      args.push_back(aa);
    } else {
      args.push_back("-J");
    }
  } else {
    args.push_back("-A");
  }
  for (const std::string& dir : render.parse.library_paths) args.push_back("+L" + fs::absolute(dir).string());
  for (const auto& [name, value] : render.parse.defines) args.push_back("Declare=" + name + "=" + value);
  return args;
}

// Renders the scene with povray into out_dir/povray.png (log: povray.log); returns an ExitCode.
int render_with_povray(const std::string& povray, const fs::path& scene, const fs::path& out_dir,
                       const RenderRequest& render, PovRun& run) {
  // POV-Ray's default I/O policy lets it write only below /tmp and the working folder, so it
  // renders into a private temporary folder, run from the scene's own folder.
  char temp_template[] = "/tmp/solidray-compare-XXXXXX";
  const char* temp_dir = mkdtemp(temp_template);
  if (!temp_dir) {
    std::fprintf(stderr, "solidray: error: cannot create a temporary folder\n");
    return kExitIoError;
  }
  const fs::path pov_out = fs::path(temp_dir) / "povray.png";
  if (render.render.max_trace_level >= 0)
    std::fprintf(stderr, "solidray: warning: --max-depth is not passed to povray (it has no such switch)\n");
  run.args = povray_arguments(povray, scene, pov_out, render);
  run.folder = scene.parent_path();
  const ChildResult pov = run_child(run.args, run.folder, out_dir / "povray.log", kInfinity);
  run.wall = pov.seconds;
  run.log = read_file(out_dir / "povray.log");
  std::error_code ec;
  if (pov.exit_code != 0 || !fs::exists(pov_out)) {
    std::fprintf(stderr, "solidray: error: povray failed on '%s' (exit %d); see %s\n", scene.c_str(), pov.exit_code,
                 (out_dir / "povray.log").c_str());
    fs::remove_all(temp_dir, ec);
    return kExitIoError;
  }
  fs::copy_file(pov_out, out_dir / "povray.png", fs::copy_options::overwrite_existing, ec);
  fs::remove_all(temp_dir, ec);
  return kExitOk;
}

// Whether the metrics are within the request's bar.
bool within_bar(const CompareRequest& request, const ImageMetrics& m) {
  return request.min_ssim > 0.0 ? m.ssim >= request.min_ssim && m.mean_shift <= request.max_mean_shift
                                : m.share_over_8 <= request.max_bad_share && m.psnr >= request.min_psnr;
}

// Writes diff.png (the heat map), diff_scale.png (its colour bar) and side_by_side.png; returns an
// ExitCode.
int write_difference_images(const Image& pov_image, const Image& our_image, const fs::path& out_dir) {
  const Image heat = diff_heat_map(pov_image, our_image);
  // The files hold encoded values; undo the encoding the writer applies so they come out unchanged.
  Image pov_linear = pov_image, our_linear = our_image;
  working_to_linear(pov_linear, 0.0);
  working_to_linear(our_linear, 0.0);
  const Image strip = side_by_side({&pov_linear, &our_linear, &heat});
  const Image bar = heat_colour_bar();
  for (const auto& [image, name] : {std::pair{&heat, "diff.png"}, std::pair{&bar, "diff_scale.png"},
                                    std::pair{&strip, "side_by_side.png"}}) {
    const std::string e = write_image(*image, (out_dir / name).string());
    if (!e.empty()) {
      std::fprintf(stderr, "solidray: error: %s\n", e.c_str());
      return kExitIoError;
    }
  }
  return kExitOk;
}

// metrics.json: the numbers of the comparison and both renderers' times.
std::string metrics_json(const CompareRequest& request, const CompareResult& r) {
  const ImageMetrics& m = r.metrics;
  const RenderOptions& ro = request.render.render;
  const double pov_parse = pov_seconds(r.pov.log, "Parse Time:");
  const double pov_trace = pov_seconds(r.pov.log, "Trace Time:");
  const double speed = r.times.total > 0.0 ? r.pov.wall / r.times.total : 0.0;
  const std::string psnr = std::isfinite(m.psnr) ? std::to_string(m.psnr) : "\"inf\"";
  std::ostringstream json;
  json << "{\n  \"scene\": " << json_string(r.scene.string()) << ",\n  \"width\": " << ro.width << ",\n  \"height\": "
       << ro.height << ",\n  \"pass\": " << (r.pass ? "true" : "false") << ",\n  \"mean_error\": " << m.mean_error
       << ",\n  \"max_error\": " << m.max_error << ",\n  \"rms\": " << m.rms << ",\n  \"psnr\": " << psnr
       << ",\n  \"share_over_8\": " << m.share_over_8 << ",\n  \"share_over_1\": " << m.share_over_1
       << ",\n  \"ssim\": " << m.ssim << ",\n  \"mean_shift\": " << m.mean_shift << ",\n  \"bar\": \""
       << (request.min_ssim > 0.0 ? "ssim" : "pixels") << "\",\n  \"sampled\": [";
  for (size_t i = 0; i < r.sampled.size(); i++) json << (i ? ", " : "") << json_string(r.sampled[i]);
  json << "],\n  \"worst\": [";
  for (size_t i = 0; i < m.worst.size(); i++)
    json << (i ? ", " : "") << "{\"x\": " << m.worst[i].x << ", \"y\": " << m.worst[i].y
         << ", \"error\": " << m.worst[i].error << "}";
  json << "],\n  \"povray\": {\"parse_seconds\": " << pov_parse << ", \"trace_seconds\": " << pov_trace
       << ", \"wall_seconds\": " << r.pov.wall << "},\n  \"solidray\": {\"parse_seconds\": " << r.times.parse
       << ", \"render_seconds\": " << r.times.render << ", \"wall_seconds\": " << r.times.total
       << "},\n  \"speed_ratio\": " << speed << "\n}\n";
  return json.str();
}

// A solidray command line that renders what the comparison rendered into `image`.
std::vector<std::string> solidray_arguments(const RenderRequest& render, const fs::path& image) {
  const RenderOptions& ro = render.render;
  std::vector<std::string> args = {"solidray", "render", render.scene_path, "-o", image.string(),
                                   "--width", std::to_string(ro.width), "--height", std::to_string(ro.height)};
  if (ro.threads > 0) args.insert(args.end(), {"--threads", std::to_string(ro.threads)});
  char number[64];
  if (ro.spp > 0) {
    args.insert(args.end(), {"--spp", std::to_string(ro.spp)});
  } else if (ro.antialias) {
    std::snprintf(number, sizeof number, "%g", ro.aa_threshold);
    args.insert(args.end(), {"--aa", number, "--aa-method", std::to_string(ro.aa_method), "--aa-depth",
                             std::to_string(ro.aa_depth)});
    std::snprintf(number, sizeof number, "%g", ro.jitter);
    if (ro.jitter > 0.0) args.insert(args.end(), {"--jitter", number});
  } else {
    args.push_back("--no-aa");
  }
  if (ro.max_trace_level >= 0) args.insert(args.end(), {"--max-depth", std::to_string(ro.max_trace_level)});
  for (const std::string& dir : render.parse.library_paths) args.insert(args.end(), {"-L", dir});
  for (const auto& [name, value] : render.parse.defines) args.insert(args.end(), {"-D", name + "=" + value});
  return args;
}

// The settings both renderers were given, and the bar, for people.
std::vector<TextRow> settings_rows(const CompareRequest& request, const CompareResult& r) {
  const RenderOptions& ro = request.render.render;
  std::string aa = "off";
  if (ro.spp > 0) aa = "solidray only: " + std::to_string(ro.spp) + " stratified samples per pixel";
  else if (ro.antialias)
    aa = "method " + std::to_string(ro.aa_method) + ", threshold " + round_for_people(ro.aa_threshold) + ", depth " +
         std::to_string(ro.aa_depth) + (ro.jitter > 0.0 ? ", jitter " + round_for_people(ro.jitter) : ", no jitter");
  std::vector<TextRow> rows = {
      {"size", std::to_string(ro.width) + " × " + std::to_string(ro.height)},
      {"anti-aliasing", aa},
      {"threads", ro.threads > 0 ? std::to_string(ro.threads) : "solidray: all cores, POV-Ray: 2"},
      {"bar", request.min_ssim > 0.0 ? "block SSIM ≥ " + round_for_people(request.min_ssim) + " and mean colour within " +
                                           round_for_people(request.max_mean_shift) + "/255"
                                     : "at most " + round_for_people(request.max_bad_share * 100) +
                                           " % of pixels over 8/255 and PSNR ≥ " + round_for_people(request.min_psnr) +
                                           " dB"},
      {"povray ran in", r.pov.folder.string()}};
  for (const std::string& dir : request.render.parse.library_paths) rows.push_back({"include folder", dir});
  for (const auto& [name, value] : request.render.parse.defines) rows.push_back({"declared", name + " = " + value});
  if (ro.max_trace_level >= 0) rows.push_back({"max trace level", std::to_string(ro.max_trace_level) + " (solidray only)"});
  return rows;
}

// The metrics against the bar and both renderers' times, rounded for people.
std::vector<TextRow> number_rows(const CompareRequest& request, const CompareResult& r) {
  const ImageMetrics& m = r.metrics;
  const double pov_parse = pov_seconds(r.pov.log, "Parse Time:");
  const double pov_trace = pov_seconds(r.pov.log, "Trace Time:");
  const double speed = r.times.total > 0.0 ? r.pov.wall / r.times.total : 0.0;
  const auto percent = [](double share) { return round_for_people(share * 100, 2) + " %"; };
  const auto seconds = [](double s) { return s < 0 ? std::string("?") : round_for_people(s, 2) + " s"; };
  return {
      {"pixels over 8/255", percent(m.share_over_8) + " (bar " + percent(request.max_bad_share) + ")"},
      {"pixels over 1/255", percent(m.share_over_1)},
      {"PSNR", std::isfinite(m.psnr) ? round_for_people(m.psnr) + " dB (bar " + round_for_people(request.min_psnr) + " dB)"
                                     : "identical"},
      {"largest difference", round_for_people(m.max_error) + "/255"},
      {"mean / RMS difference", round_for_people(m.mean_error, 2) + " / " + round_for_people(m.rms, 2) + " (of 255)"},
      {"block SSIM", round_for_people(m.ssim, 4)},
      {"mean colour shift", round_for_people(m.mean_shift, 2) + "/255"},
      {"POV-Ray time", seconds(r.pov.wall) + " (parse " + seconds(pov_parse) + ", trace " + seconds(pov_trace) + ")"},
      {"solidray time", seconds(r.times.total) + " (parse " + seconds(r.times.parse) + ", render " +
                            seconds(r.times.render) + ")"},
      {"speed (wall clock)", "solidray " + round_for_people(speed, 2) + "× as fast as POV-Ray"}};
}

// What report.html shows, read from the comparison and the files it wrote.
ComparePage compare_page(const CompareRequest& request, const CompareResult& r) {
  ComparePage page;
  page.scene_name = r.scene.filename().string();
  page.scene_path = r.scene.string();
  page.pass = r.pass;
  page.metrics = r.metrics;
  page.width = request.render.render.width;
  page.height = request.render.render.height;
  page.povray_png = read_file(r.out_dir / "povray.png");
  page.solidray_png = read_file(r.out_dir / "solidray.png");
  page.heat_png = read_file(r.out_dir / "diff.png");
  page.scale_png = read_file(r.out_dir / "diff_scale.png");
  page.scale_full = kHeatFullScale;
  page.numbers = number_rows(request, r);
  page.povray_command = r.pov.args;
  page.solidray_command = solidray_arguments(request.render, r.out_dir / "solidray.png");
  page.settings = settings_rows(request, r);
  page.povray_warnings = povray_log_warnings(r.pov.log);
  page.solidray_warnings = solidray_log_warnings(r.log);
  for (const std::string& w : solidray_json_warnings(r.json)) page.solidray_warnings.push_back(w);
  return page;
}

// Runs fn with the output file descriptor `fd` (of `stream`) going to the file `log`, then copies
// what it wrote to the real output and returns fn's result; `text` gets the file's content.
template <typename Fn>
int with_output_logged(int fd, FILE* stream, const fs::path& log, std::string& text, Fn fn) {
  std::fflush(stream);
  const int saved = dup(fd);
  const int file = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (saved < 0 || file < 0) {  // no log then: the render still runs, printing as usual
    if (saved >= 0) close(saved);
    if (file >= 0) close(file);
    return fn();
  }
  dup2(file, fd);
  close(file);
  const int status = fn();
  std::fflush(stream);
  dup2(saved, fd);
  close(saved);
  text = read_file(log);
  std::fputs(text.c_str(), stream);
  std::fflush(stream);
  return status;
}

// The verdict line on stderr, with the worst pixels and the report's path when the images differ.
void print_verdict(const CompareResult& r) {
  const ImageMetrics& m = r.metrics;
  const double speed = r.times.total > 0.0 ? r.pov.wall / r.times.total : 0.0;
  std::fprintf(stderr,
               "%s: %s  over 8/255: %.3f%%  over 1/255: %.3f%%  PSNR: %.2f dB  max: %.0f  SSIM: %.4f  "
               "mean shift: %.2f  povray %.3f s, solidray %.3f s (%.2fx)\n",
               r.scene.filename().c_str(), r.pass ? "match" : "DIFFERS", m.share_over_8 * 100, m.share_over_1 * 100,
               m.psnr, m.max_error, m.ssim, m.mean_shift, r.pov.wall, r.times.total, speed);
  for (size_t i = 0; i < std::min<size_t>(m.worst.size(), r.pass ? 0 : 5); i++)
    std::fprintf(stderr, "  worst pixel (%d, %d): %.0f/255\n", m.worst[i].x, m.worst[i].y, m.worst[i].error);
  if (!r.pass) std::fprintf(stderr, "  report: %s\n", (r.out_dir / "report.html").c_str());
}

}  // namespace

int run_compare(const CompareRequest& request) {
  const std::string povray = find_on_path("povray");
  if (povray.empty()) {
    std::fprintf(stderr,
                 "solidray: error: 'povray' was not found on PATH; comparisons need POV-Ray 3.7.\n"
                 "  install it with: apt-get install povray povray-includes\n");
    return kExitIoError;
  }
  CompareResult r;
  r.scene = fs::absolute(request.render.scene_path);
  r.out_dir = fs::absolute(request.out_dir);
  std::error_code ec;
  fs::create_directories(r.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "solidray: error: cannot create '%s': %s\n", r.out_dir.c_str(), ec.message().c_str());
    return kExitIoError;
  }
  if (const int status = render_with_povray(povray, r.scene, r.out_dir, request.render, r.pov); status != kExitOk)
    return status;

  RenderRequest ours = request.render;
  ours.output_path = (r.out_dir / "solidray.png").string();
  ours.progress = false;
  RenderStats stats;
  // What solidray prints goes to solidray.log too, and with --json its diagnostics document to
  // solidray.json, so that the report lists its warnings either way.
  const auto logged = [&] {
    return with_output_logged(2, stderr, r.out_dir / "solidray.log", r.log, [&] { return render_file(ours, r.times, stats); });
  };
  const int rendered = ours.diagnostics == DiagnosticFormat::json
                           ? with_output_logged(1, stdout, r.out_dir / "solidray.json", r.json, logged)
                           : logged();
  if (rendered != kExitOk) return rendered;

  std::string error;
  const std::optional<Image> pov_image = read_image((r.out_dir / "povray.png").string(), error);
  const std::optional<Image> our_image = read_image(ours.output_path, error);
  if (!pov_image || !our_image) {
    std::fprintf(stderr, "solidray: error: %s\n", error.c_str());
    return kExitIoError;
  }
  if (pov_image->width != our_image->width || pov_image->height != our_image->height) {
    std::fprintf(stderr, "solidray: error: image sizes differ\n");
    return kExitImagesDiffer;
  }
  r.metrics = compare_images(*pov_image, *our_image);
  const CompareRequest bar = sampled_bar(request, stats.sampled);
  if (bar.min_ssim != request.min_ssim) r.sampled = stats.sampled;
  r.pass = within_bar(bar, r.metrics);
  if (const int status = write_difference_images(*pov_image, *our_image, r.out_dir); status != kExitOk) return status;
  std::ofstream(r.out_dir / "metrics.json") << metrics_json(bar, r);
  std::ofstream(r.out_dir / "report.html") << compare_report_html(compare_page(bar, r));
  print_verdict(r);
  return r.pass ? kExitOk : kExitImagesDiffer;
}

}  // namespace solidray

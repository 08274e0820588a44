#include "render/compare.h"

#include "render/cli.h"
#include "render/image_io.h"
#include "render/json.h"
#include "render/process.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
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

std::string base64(const std::string& bytes) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = uint8_t(bytes[i]) << 16 | uint8_t(bytes[i + 1]) << 8 | uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; k--) out += kTable[(v >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = uint8_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= uint8_t(bytes[i + 1]) << 8;
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kTable[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// A heat map of the per-pixel error: black where equal, through red to yellow and white.
Image diff_heat_map(const Image& a, const Image& b) {
  Image heat = make_image(a.width, a.height);
  for (size_t i = 0; i < a.pixels.size(); i++) {
    const glm::vec3 d = glm::abs(a.pixels[i] - b.pixels[i]);
    const float e = std::min(1.0f, std::max({d.r, d.g, d.b}) * 8.0f);  // 32/255 and above: full scale
    // The heat map is written through the sRGB encoder, so decode-friendly linear ramps suffice.
    heat.pixels[i] = glm::vec3(std::min(1.0f, 3 * e), std::clamp(3 * e - 1, 0.0f, 1.0f), std::clamp(3 * e - 2, 0.0f, 1.0f));
  }
  return heat;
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
  double wall = 0.0;  // seconds, the whole process
  std::string log;    // its console output, with the statistics
};

// Everything the report files say about one comparison.
struct CompareResult {
  fs::path scene;
  fs::path out_dir;
  ImageMetrics metrics;
  bool pass = false;
  PovRun pov;
  SessionTimes times;  // solidray's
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
  const ChildResult pov =
      run_child(povray_arguments(povray, scene, pov_out, render), scene.parent_path(), out_dir / "povray.log", kInfinity);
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

// Writes diff.png (the heat map) and side_by_side.png; returns an ExitCode.
int write_difference_images(const Image& pov_image, const Image& our_image, const fs::path& out_dir) {
  const Image heat = diff_heat_map(pov_image, our_image);
  // The files hold encoded values; undo the encoding the writer applies so they come out unchanged.
  Image pov_linear = pov_image, our_linear = our_image;
  working_to_linear(pov_linear, 0.0);
  working_to_linear(our_linear, 0.0);
  const Image strip = side_by_side({&pov_linear, &our_linear, &heat});
  for (const auto& [image, name] : {std::pair{&heat, "diff.png"}, std::pair{&strip, "side_by_side.png"}}) {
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

// report.html: the three images embedded, and the numbers against the bar.
std::string report_html(const CompareRequest& request, const CompareResult& r) {
  const ImageMetrics& m = r.metrics;
  const double pov_parse = pov_seconds(r.pov.log, "Parse Time:");
  const double pov_trace = pov_seconds(r.pov.log, "Trace Time:");
  const double speed = r.times.total > 0.0 ? r.pov.wall / r.times.total : 0.0;
  auto embed = [&](const char* name) { return "data:image/png;base64," + base64(read_file(r.out_dir / name)); };
  const std::string title = r.scene.filename().string();
  std::ostringstream html;
  html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>solidray vs POV-Ray: " << title
       << "</title><style>body{font-family:sans-serif;margin:2em}"
       << "img{image-rendering:pixelated;width:320px;border:1px solid #888;margin-right:8px}"
       << "td,th{padding:2px 10px;text-align:left}.pass{color:#080}.fail{color:#b00}</style></head><body>"
       << "<h1>" << title << ": <span class=\"" << (r.pass ? "pass\">match" : "fail\">differs")
       << "</span></h1><p><figure style=\"display:inline-block\"><img src=\"" << embed("povray.png")
       << "\"><figcaption>POV-Ray</figcaption></figure><figure style=\"display:inline-block\"><img src=\""
       << embed("solidray.png") << "\"><figcaption>solidray</figcaption></figure>"
       << "<figure style=\"display:inline-block\"><img src=\"" << embed("diff.png")
       << "\"><figcaption>difference (full scale at 32/255)</figcaption></figure></p><table>"
       << "<tr><th>pixels over 8/255</th><td>" << m.share_over_8 * 100 << " % (bar " << request.max_bad_share * 100
       << " %)</td></tr><tr><th>pixels over 1/255</th><td>" << m.share_over_1 * 100 << " %</td></tr>"
       << "<tr><th>PSNR</th><td>" << (std::isfinite(m.psnr) ? std::to_string(m.psnr) : "identical")
       << " dB (bar " << request.min_psnr << " dB)</td></tr><tr><th>mean / max / RMS error</th><td>" << m.mean_error
       << " / " << m.max_error << " / " << m.rms << " (of 255)</td></tr><tr><th>block SSIM</th><td>" << m.ssim
       << "</td></tr><tr><th>POV-Ray</th><td>wall " << r.pov.wall << " s, parse " << pov_parse << " s, trace "
       << pov_trace << " s</td></tr><tr><th>solidray</th><td>wall " << r.times.total << " s, parse " << r.times.parse
       << " s, render " << r.times.render << " s</td></tr><tr><th>speed ratio</th><td>" << speed
       << "×</td></tr></table></body></html>\n";
  return html.str();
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
  if (const int status = render_file(ours, r.times, stats); status != kExitOk) return status;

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
  std::ofstream(r.out_dir / "report.html") << report_html(bar, r);
  print_verdict(r);
  return r.pass ? kExitOk : kExitImagesDiffer;
}

}  // namespace solidray

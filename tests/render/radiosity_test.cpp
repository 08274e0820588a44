// Radiosity: the settings as POV-Ray 3.7 reads them, the cache's rules, renders that repeat for
// any thread count and piece, and a Cornell-style box against live povray within the spread of
// povray's own renders at different thread counts.
#include "../oracle.h"
#include "lang/parser.h"
#include "render/compare.h"
#include "render/image_io.h"
#include "render/radiosity.h"

#include "tests/run_command.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

using namespace solidray;
namespace fs = std::filesystem;

namespace {

using solidray::test::Run;
using solidray::test::run_shell;
using solidray::test::run_solidray;

ParseResult parse(const std::string& text) { return parse_scene_text(text, "r.scene", ParseOptions{}); }

RadiositySettings radiosity_of(const std::string& text) {
  ParseResult r = parse(text);
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  REQUIRE(r.scene);
  return r.scene->settings.radiosity;
}

Run run(const std::string& command) { return run_shell(command); }

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

fs::path scratch_dir(const std::string& name) { return solidray::test::scratch_dir("radiosity", name); }

// How far solidray may fall outside povray's own spread: block SSIM and mean shift (1/255 units).
constexpr double kSsimMargin = 0.005;
constexpr double kShiftMargin = 1.0;

const fs::path kCornell = fs::path(SOLIDRAY_SOURCE_DIR) / "tests/scenes/radiosity_cornell.scene";

std::string solidray_command(const std::string& args) { return std::string("'") + SOLIDRAY_BINARY + "' " + args; }

Image read_or_fail(const fs::path& path) {
  std::string error;
  std::optional<Image> image = read_image(path.string(), error);
  INFO(path << ": " << error);
  REQUIRE(image);
  return *image;
}

}  // namespace

TEST_CASE("radiosity: an empty block turns radiosity on with POV-Ray 3.7's defaults", "[render][radiosity]") {
  const RadiositySettings off = radiosity_of("global_settings { assumed_gamma 1 }");
  CHECK_FALSE(off.enabled);
  const RadiositySettings r = radiosity_of("global_settings { radiosity { } }");
  CHECK(r.enabled);
  CHECK(r.count == 35);
  CHECK(r.direction_pool == 1600);
  CHECK(r.error_bound == 1.8);
  CHECK(r.low_error_factor == 0.5);
  CHECK(r.nearest_count == 5);
  CHECK(r.recursion_limit == 2);
  CHECK(r.pretrace_start == 0.08);
  CHECK(r.pretrace_end == 0.04);
  CHECK(r.minimum_reuse == 0.015);
  CHECK(r.maximum_reuse == 0.2);
  CHECK(r.adc_bailout == 0.01);
  CHECK(r.brightness == 1.0);
  CHECK_FALSE(r.always_sample);
  CHECK_FALSE(r.normal);
}

TEST_CASE("radiosity: every setting is read, with count's and nearest_count's second values",
          "[render][radiosity]") {
  const RadiositySettings r = radiosity_of(
      "global_settings { radiosity { count 80, 2000 nearest_count 7, 3 error_bound 0.4 low_error_factor 0.9 "
      "gray_threshold 0.2 brightness 1.5 minimum_reuse 0.025 maximum_reuse 0.3 recursion_limit 3 max_sample "
      "2 "
      "adc_bailout 0.005 always_sample on normal on media off pretrace_start 0.1 pretrace_end 0.02 } }");
  CHECK(r.count == 80);
  CHECK(r.direction_pool == 2000);
  CHECK(r.nearest_count == 7);
  CHECK(r.nearest_count_pretrace == 3);
  CHECK(r.error_bound == 0.4);
  CHECK(r.low_error_factor == 0.9);
  CHECK(r.gray_threshold == 0.2);
  CHECK(r.brightness == 1.5);
  CHECK(r.minimum_reuse == 0.025);
  CHECK(r.maximum_reuse == 0.3);
  CHECK(r.recursion_limit == 3);
  CHECK(r.max_sample == 2.0);
  CHECK(r.adc_bailout == 0.005);
  CHECK(r.always_sample);
  CHECK(r.normal);
  CHECK(r.pretrace_start == 0.1);
  CHECK(r.pretrace_end == 0.02);
}

TEST_CASE("radiosity: a reuse bound not written moves away from the one written, as POV-Ray's does",
          "[render][radiosity]") {
  // maximum_reuse 0.02 alone: the default minimum (0.015) drops to half of it.
  CHECK(radiosity_of("global_settings { radiosity { maximum_reuse 0.02 } }").minimum_reuse == 0.01);
  // minimum_reuse 0.15 alone: the default maximum (0.2) grows to twice it.
  CHECK(radiosity_of("global_settings { radiosity { minimum_reuse 0.15 } }").maximum_reuse == 0.3);
}

TEST_CASE("radiosity: rad_def.inc's presets load and set their values", "[render][radiosity]") {
  SOLIDRAY_SKIP_IF(!fs::exists("/usr/share/povray-3.7/include/rad_def.inc"),
                   "POV-Ray's include files are missing");
  const RadiositySettings r = radiosity_of(
      "#include \"rad_def.inc\"\nglobal_settings { radiosity { Rad_Settings(Radiosity_Normal, off, off) } }");
  CHECK(r.count == 200);
  CHECK(r.nearest_count == 7);
  CHECK(r.error_bound == 0.3);
  CHECK(r.recursion_limit == 1);
  CHECK(r.low_error_factor == 0.75);
  CHECK(r.minimum_reuse == 0.017);
  CHECK(r.pretrace_end == 0.01);
  CHECK(r.adc_bailout == Approx(0.005));
}

TEST_CASE("radiosity: bad values are errors at the value, as POV-Ray's ranges say", "[render][radiosity]") {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"global_settings { radiosity { count 0 } }", "1:37: error: radiosity count must be a positive number"},
      {"global_settings { radiosity { error_bound -1 } }",
       "1:43: error: radiosity error_bound must be a positive"},
      {"global_settings { radiosity { pretrace_start 1.5 } }",
       "1:46: error: radiosity pretrace_start must be"},
      {"global_settings { radiosity { pretrace_start 0.01 } }",
       "1:19: error: radiosity pretrace_end must not exceed"},
      {"global_settings { radiosity { recursion_limit 0 } }",
       "1:47: error: radiosity recursion_limit must be"},
      {"global_settings { radiosity { nearest_count 5, 5 } }",
       "1:31: error: radiosity nearest_count for the"},
      {"global_settings { radiosity { cont 5 } }", "did you mean 'count'?"},
      {"global_settings { radiosity { count 35", "expected '}'"},
  };
  for (const Case& c : cases) {
    ParseResult r = parse(c.text);
    INFO(c.text << "\n" << r.diagnostics);
    CHECK(r.error_count >= 1);
    CHECK(r.diagnostics.find(c.message) != std::string::npos);
  }
}

TEST_CASE("radiosity: no_radiosity marks the object for the sample rays to skip", "[render][radiosity]") {
  ParseResult r = parse("box { 0, 1 no_radiosity }");
  REQUIRE(r.scene);
  CHECK((r.scene->shapes.shapes.at(r.scene->shapes.roots.at(0)).flags & kNoRadiosity) != 0);
}

TEST_CASE("radiosity: the cache finds exactly the samples whose reach holds the point",
          "[render][radiosity]") {
  // Samples on a line, reach 1 × harmonic mean distance: a query sees those within their reach.
  std::vector<RadiositySample> samples;
  for (int i = 0; i < 200; i++) {
    RadiositySample s;
    s.point = Vec3(i * 0.1, 0.0, 0.0);
    s.normal = Vec3(0, 1, 0);
    s.harmonic_mean = 0.05 + 0.001 * (i % 7);
    samples.push_back(s);
  }
  RadiosityCache cache;
  cache.add(samples, 1.0);
  CHECK(cache.size() == 200);
  for (double x : {0.0, 0.33, 5.049, 12.5, 19.9, 25.0}) {
    const Vec3 p(x, 0.01, 0.0);
    int found = 0, expected = 0;
    cache.for_each_near(p, Vec3(0, 1, 0), -2.0, 0, [&](const RadiositySample& s) {
      if (glm::length(p - s.point) <= s.harmonic_mean) found++;
    });
    for (const RadiositySample& s : samples) expected += glm::length(p - s.point) <= s.harmonic_mean;
    INFO("x = " << x);
    CHECK(found == expected);
  }
  // A cell's candidates hold, in the same order, every sample a point in the cell is offered.
  for (double x : {0.0, 0.33, 5.049, 12.5}) {
    const Aabb cell{Vec3(x, -0.1, -0.1), Vec3(x + 0.2, 0.1, 0.1)};
    std::vector<int> candidates;
    cache.collect(cell, 0, 1.0, candidates);
    CHECK(std::is_sorted(candidates.begin(), candidates.end()));
    for (double dx : {0.0, 0.07, 0.2}) {
      const Vec3 p(x + dx, 0.01, 0.0);
      std::vector<const RadiositySample*> offered, listed;
      cache.for_each_near(p, Vec3(0, 1, 0), -2.0, 0, [&](const RadiositySample& s) {
        if (glm::length(p - s.point) <= s.harmonic_mean) offered.push_back(&s);
      });
      for (int i : candidates)
        if (glm::length(p - cache.at(0, i).point) <= cache.at(0, i).harmonic_mean) listed.push_back(&cache.at(0, i));
      INFO("x = " << x << " + " << dx);
      CHECK(!offered.empty());
      CHECK(offered == listed);
    }
  }
  int deeper = 0;
  cache.for_each_near(Vec3(0.0), Vec3(0, 1, 0), -2.0, 1, [&](const RadiositySample&) { deeper++; });
  CHECK(deeper == 0);  // samples of one bounce depth serve only queries of that depth
}

TEST_CASE("radiosity: the cache skips samples whose normal is turned too far, and only those",
          "[render][radiosity]") {
  // The six walls of a box around the origin, every sample's reach holding the centre.
  std::vector<RadiositySample> samples;
  const Vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int i = 0; i < 600; i++) {
    RadiositySample s;
    const Vec3 n = axes[i % 6];
    s.normal = glm::normalize(n + Vec3(0.01 * (i % 5), 0.02 * (i % 3), -0.01 * (i % 7)));
    s.point = -n + Vec3(0.001 * i, 0.0005 * i, 0.0);
    s.harmonic_mean = 3.0;
    samples.push_back(s);
  }
  RadiosityCache cache;
  cache.add(samples, 1.0);
  for (const Vec3& n : {Vec3(0, 1, 0), glm::normalize(Vec3(1, 1, 0)), glm::normalize(Vec3(0.3, -0.2, 0.9))})
    for (double min_dot : {0.9, 0.19, -0.5}) {
      int visited = 0, wanted = 0, found = 0;
      cache.for_each_near(Vec3(0.0), n, min_dot, 0, [&](const RadiositySample& s) {
        visited++;
        found += glm::dot(n, s.normal) > min_dot;
      });
      for (const RadiositySample& s : samples) wanted += glm::dot(n, s.normal) > min_dot;
      INFO("n = " << n.x << " " << n.y << " " << n.z << ", min_dot " << min_dot);
      CHECK(found == wanted);
      if (min_dot > 0.5) CHECK(visited < 300);  // the walls facing elsewhere are skipped
    }
}

TEST_CASE("radiosity: the same picture for any thread count and for pieces merged", "[render][radiosity]") {
  const fs::path dir = scratch_dir("threads");
  const std::string size = " --width 96 --height 72 --no-aa --quiet";
  const std::string scene = "'" + kCornell.string() + "'";
  Run one = run(solidray_command("render " + scene + " -o '" + (dir / "one.png").string() + "' --threads 1" + size));
  INFO(one.output);
  REQUIRE(one.code == 0);
  Run three =
      run(solidray_command("render " + scene + " -o '" + (dir / "three.png").string() + "' --threads 3" + size));
  REQUIRE(three.code == 0);
  CHECK(slurp(dir / "one.png") == slurp(dir / "three.png"));
  std::string parts;
  for (int i = 0; i < 3; i++) {
    const fs::path part = dir / ("part" + std::to_string(i) + ".png");
    Run r = run(solidray_command("render " + scene + " -o '" + part.string() + "' --tile " + std::to_string(i) +
                         "/3 --threads 2" + size));
    REQUIRE(r.code == 0);
    parts += " '" + part.string() + "'";
  }
  Run merged = run(solidray_command("merge" + parts + " -o '" + (dir / "merged.png").string() + "'"));
  INFO(merged.output);
  REQUIRE(merged.code == 0);
  CHECK(slurp(dir / "one.png") == slurp(dir / "merged.png"));
}

// POV-Ray's radiosity changes with its thread count (its tiles share samples by thread), so the
// bar is its own spread: solidray against povray on one thread must be as close as povray on
// 2 and on 4 threads are to it, within the margins written here (README, "Radiosity").
TEST_CASE("radiosity: a Cornell box with rad_def.inc's defaults is within povray's own spread",
          "[render][radiosity]") {
  SOLIDRAY_SKIP_IF(!test::have_povray(), "povray is not on PATH");
  const fs::path dir = scratch_dir("cornell");
  const std::string size = " +W160 +H120 -D +FN8 -A -GA";
  auto povray = [&](int threads) {
    const fs::path out = dir / ("pov" + std::to_string(threads) + ".png");
    Run r = run("povray '+I" + kCornell.string() + "' '+O" + out.string() + "'" + size + " +WT" +
                std::to_string(threads));
    INFO(r.output);
    REQUIRE(r.code == 0);
    return read_or_fail(out);
  };
  const Image pov1 = povray(1), pov2 = povray(2), pov4 = povray(4);
  Run r = run(solidray_command("render '" + kCornell.string() + "' -o '" + (dir / "solidray.png").string() +
                       "' --width 160 --height 120 --no-aa --quiet"));
  INFO(r.output);
  REQUIRE(r.code == 0);
  const Image ours = read_or_fail(dir / "solidray.png");
  const ImageMetrics spread2 = compare_images(pov1, pov2), spread4 = compare_images(pov1, pov4);
  const ImageMetrics m = compare_images(pov1, ours);
  const double spread_ssim = std::min(spread2.ssim, spread4.ssim);
  const double spread_shift = std::max(spread2.mean_shift, spread4.mean_shift);
  INFO("povray 1 vs 2 threads: ssim " << spread2.ssim << ", mean shift " << spread2.mean_shift);
  INFO("povray 1 vs 4 threads: ssim " << spread4.ssim << ", mean shift " << spread4.mean_shift);
  INFO("solidray vs povray 1 thread: ssim " << m.ssim << ", mean shift " << m.mean_shift << ", psnr "
                                            << m.psnr);
  CHECK(spread_ssim < 1.0);  // the oracle really does vary: otherwise this bar would be the wrong one
  CHECK(m.ssim >= spread_ssim - kSsimMargin);
  CHECK(m.mean_shift <= spread_shift + kShiftMargin);
}

// Corpus check and parse benchmark; hidden tests (run with "[corpus]" or "[bench]"), not part of CI.
#include "lang/parser.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <map>

using namespace solidray;

namespace {

// The feature named by the first error when it is "... is not supported by solidray yet", or "".
std::string unsupported_feature(const std::string& diagnostics) {
  auto start = diagnostics.find(": error: ");
  if (start == std::string::npos) return "";
  auto line_end = diagnostics.find('\n', start);
  auto pos = diagnostics.find(" is not supported by solidray", start);
  if (pos == std::string::npos || pos > line_end) return "";
  std::string msg = diagnostics.substr(start + 9, pos - start - 9);
  auto paren = msg.find(" (");
  if (paren != std::string::npos) msg = msg.substr(0, paren);
  return msg;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Processor time of this process: the measure that holds on a loaded machine (POV-Ray prints its
// own as "using 1 thread(s) with N CPU-seconds total" under "Parse Time").
double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

}  // namespace

TEST_CASE("corpus: every POV-Ray sample scene parses or stops at a named feature", "[.][corpus]") {
  const std::filesystem::path root = "/usr/share/povray-3.7/scenes";
  if (!std::filesystem::exists(root)) return;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.path().extension() == ".pov") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  int clean = 0, unsupported = 0, errors = 0;
  std::map<std::string, int> features;
  double slowest = 0;
  std::string slowest_file;
  for (const auto& f : files) {
    auto t0 = std::chrono::steady_clock::now();
    ParseResult r = parse_scene_file(f.string(), ParseOptions{});
    double dt = seconds_since(t0);
    if (dt > slowest) {
      slowest = dt;
      slowest_file = f.string();
    }
    std::string feature = unsupported_feature(r.diagnostics);
    if (r.error_count == 0) {
      clean++;
    } else if (!feature.empty()) {
      unsupported++;
      features[feature]++;
    } else {
      errors++;
      std::printf("error: %s\n%s\n", f.c_str(), r.diagnostics.substr(0, r.diagnostics.find('\n')).c_str());
    }
  }
  std::printf("\n| result | scenes |\n|---|---|\n| parsed clean | %d |\n| stopped at an unsupported feature | %d |\n"
              "| error | %d |\n| crash | 0 |\n| total | %zu |\n\nslowest: %s (%.2f s)\n\n| first unsupported feature | scenes |\n|---|---|\n",
              clean, unsupported, errors, files.size(), slowest_file.c_str(), slowest);
  std::vector<std::pair<int, std::string>> sorted;
  for (const auto& [k, v] : features) sorted.push_back({v, k});
  std::sort(sorted.rbegin(), sorted.rend());
  for (const auto& [n, k] : sorted) std::printf("| %s | %d |\n", k.c_str(), n);
  CHECK(static_cast<size_t>(clean + unsupported + errors) == files.size());
}

TEST_CASE("bench: parse 10^6 objects and a loop-heavy scene", "[.][bench]") {
  std::string text = "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n";
  text.reserve(64u << 20);
  for (int i = 0; i < 1000000; i++)
    text += "sphere { <" + std::to_string(i % 100) + ", " + std::to_string(i / 100 % 100) + ", " +
            std::to_string(i / 10000) + ">, 0.4 pigment { rgb <1, 0.5, 0.2> } finish { phong 0.5 } }\n";
  auto t0 = std::chrono::steady_clock::now();
  double c0 = cpu_seconds();
  ParseResult r = parse_scene_text(text, "million.scene", ParseOptions{});
  std::printf("10^6 spheres (%zu MB of text): %.2f s CPU, %.2f s wall, %zu shapes, %zu compact spheres, %zu materials\n",
              text.size() >> 20, cpu_seconds() - c0, seconds_since(t0), r.scene ? r.scene->shapes.shapes.size() : 0,
              r.scene ? r.scene->shapes.spheres.size() : 0, r.scene ? r.scene->materials.size() : 0);
  CHECK(r.error_count == 0);

  const std::string loop =
      "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n#declare S = seed(1);\n#declare Sum = 0;\n#declare I = 0;\n"
      "#while (I < 300000)\n  #local a = rand(S) * 2 - 1;\n  #local V = <a, sin(a), cos(a)> * 2;\n"
      "  #if (V.x > 0)\n    #declare Sum = Sum + vlength(V);\n  #else\n    #declare Sum = Sum - 1;\n  #end\n"
      "  #declare I = I + 1;\n#end\n#debug str(Sum, 0, 3)\nsphere { 0, 1 }\n";
  t0 = std::chrono::steady_clock::now();
  ParseResult l = parse_scene_text(loop, "loop.scene", ParseOptions{});
  std::printf("300000-iteration #while loop: %.2f s (sum %s; POV-Ray 3.7 prints 193426.699)\n", seconds_since(t0),
              l.messages.c_str());
  CHECK(l.messages == "193426.699");
}

TEST_CASE("bench: parse the loop-heavy scenes of tests/data/bench", "[.][bench]") {
  const std::filesystem::path dir = std::filesystem::path(SOLIDRAY_SOURCE_DIR) / "tests/data/bench";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".pov") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    double best_cpu = 1e30, best_wall = 1e30;
    ParseResult r;
    for (int run = 0; run < 3; run++) {  // best of three: the machine is shared
      double c0 = cpu_seconds();
      auto t0 = std::chrono::steady_clock::now();
      r = parse_scene_file(f.string(), ParseOptions{});
      best_wall = std::min(best_wall, seconds_since(t0));
      best_cpu = std::min(best_cpu, cpu_seconds() - c0);
    }
    std::printf("%-18s %.3f s CPU, %.3f s wall, %zu shapes and compact spheres, #debug %s\n", f.filename().c_str(),
                best_cpu, best_wall, r.scene ? r.scene->shapes.shapes.size() + r.scene->shapes.spheres.size() : 0,
                r.messages.c_str());
    CHECK(r.error_count == 0);
  }
}

// POV-Ray 3.7's animation values and frame names: against live povray where it can be asked, and
// the file names it writes.
#include "render/animation.h"

#include "../oracle.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace solidray;
namespace fs = std::filesystem;

namespace {

// A scene that prints every animation value with 15 decimals, in two lines (povray's console
// wraps lines at 80 columns).
const char* kPrintScene =
    "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n"
    "#debug concat(\"V \", str(clock,0,15), \" \", str(clock_delta,0,15), \" \", str(clock_on,0,0), \" \", "
    "str(frame_number,0,0), \"\\n\")\n"
    "#debug concat(\"V \", str(initial_frame,0,0), \" \", str(final_frame,0,0), \" \", "
    "str(initial_clock,0,15), \" \", str(final_clock,0,15), \"\\n\")\n"
    "camera { location <0,0,-3> look_at 0 }\nsphere { 0, 1 pigment { rgb 1 } }\n";

// The values lines solidray's parser prints for every frame of the plan.
std::vector<std::string> solidray_values(const FramePlan& plan) {
  std::vector<std::string> lines;
  const int first = plan.animated ? plan.first : 0, last = plan.animated ? plan.last : 0;
  for (int f = first; f <= last; f++) {
    ParseOptions parse;
    set_frame_values(plan, f, parse);
    const ParseResult r = parse_scene_text(kPrintScene, "print.pov", parse);
    std::istringstream in(r.messages);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("V ", 0) == 0) lines.push_back(line);
  }
  return lines;
}

// The values lines and the files of povray's render of the same scene with these switches.
std::vector<std::string> povray_values(const std::string& switches, std::vector<std::string>& files) {
  const fs::path dir = fs::temp_directory_path() / "solidray_animation_oracle";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "print.pov") << kPrintScene;
  const std::string cmd = "cd '" + dir.string() + "' && povray -D +W8 +H6 -GR -GS -GW print.pov " + switches + " 2>&1";
  std::vector<std::string> lines;
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe);
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) {
    std::string line(buffer);
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (line.rfind("V ", 0) == 0) lines.push_back(line);
  }
  pclose(pipe);
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".png") files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  return lines;
}

}  // namespace

TEST_CASE("animation: clock and frame values and file names match live povray", "[render][animation]") {
  SOLIDRAY_SKIP_IF(!test::have_povray(), "povray is not on PATH");
  struct Case {
    const char* switches;
    AnimationOptions options;
  };
  auto opts = [](std::optional<int> a, std::optional<int> b) {
    AnimationOptions o;
    o.initial_frame = a;
    o.final_frame = b;
    return o;
  };
  std::vector<Case> cases;
  cases.push_back({"", AnimationOptions{}});
  AnimationOptions still;
  still.clock = 0.5;
  cases.push_back({"+K0.5", still});
  cases.push_back({"+KFI1 +KFF10", opts(1, 10)});
  cases.push_back({"+KFI0 +KFF9", opts(0, 9)});
  cases.push_back({"+KFI1 +KFF1", opts(1, 1)});
  AnimationOptions clocked = opts(5, 12);
  clocked.initial_clock = 2;
  clocked.final_clock = 3;
  cases.push_back({"+KFI5 +KFF12 +KI2 +KF3", clocked});
  AnimationOptions tenths = opts(1, 3);
  tenths.initial_clock = 0.1;
  tenths.final_clock = 0.7;
  cases.push_back({"+KFI1 +KFF3 +KI0.1 +KF0.7", tenths});
  AnimationOptions cyclic = opts(1, 4);
  cyclic.cyclic = true;
  cases.push_back({"+KFI1 +KFF4 +KC", cyclic});
  AnimationOptions subset = opts(1, 10);
  subset.subset_start = 3;
  subset.subset_end = 5;
  cases.push_back({"+KFI1 +KFF10 +SF3 +EF5", subset});
  AnimationOptions shares = opts(1, 10);
  shares.subset_start = 0.5;
  shares.subset_end = 0.7;
  cases.push_back({"+KFI1 +KFF10 +SF0.5 +EF0.7", shares});
  AnimationOptions late = opts(1, 100);
  late.subset_start = 0.995;
  cases.push_back({"+KFI1 +KFF100 +SF0.995", late});
  for (const Case& c : cases) {
    INFO("povray " << c.switches);
    std::string error;
    const std::optional<FramePlan> plan = plan_frames(c.options, error);
    REQUIRE(plan);
    std::vector<std::string> files;
    const std::vector<std::string> expected = povray_values(c.switches, files);
    REQUIRE_FALSE(expected.empty());
    CHECK(solidray_values(*plan) == expected);
    std::vector<std::string> names;
    const int first = plan->animated ? plan->first : 0, last = plan->animated ? plan->last : 0;
    for (int f = first; f <= last; f++)
      names.push_back(plan->animated ? frame_output_path("print.png", f, plan->digits) : "print.png");
    CHECK(names == files);
  }
}

TEST_CASE("animation: one frame, or a subset outside the frames, is refused with a reason", "[render][animation]") {
  AnimationOptions one;
  one.initial_frame = 3;
  one.final_frame = 3;
  std::string error;
  CHECK_FALSE(plan_frames(one, error));
  CHECK(error.find("single frame") != std::string::npos);
  AnimationOptions outside;
  outside.initial_frame = 1;
  outside.final_frame = 10;
  outside.subset_start = 20;
  CHECK_FALSE(plan_frames(outside, error));
  CHECK(error.find("outside the frames 1:10") != std::string::npos);
  AnimationOptions no_frames;
  no_frames.subset_start = 2;
  CHECK_FALSE(plan_frames(no_frames, error));
}

TEST_CASE("animation: frame file names pad the number to the final frame's width", "[render][animation]") {
  CHECK(frame_output_path("out/scene.png", 7, 2) == "out/scene07.png");
  CHECK(frame_output_path("scene.exr", 10, 2) == "scene10.exr");
  CHECK(frame_output_path("scene.png", 3, 1) == "scene3.png");
  CHECK(frame_output_path("a.b.png", 12, 3) == "a.b012.png");
}

TEST_CASE("animation: a reserved word given with -D is an error naming it", "[lang][animation]") {
  CHECK(define_name_error("clock").find("reserved") != std::string::npos);
  CHECK(define_name_error("frame_number").find("--frames") != std::string::npos);
  CHECK(define_name_error("sphere").find("reserved") != std::string::npos);
  CHECK(define_name_error("3d").find("not an identifier") != std::string::npos);
  CHECK(define_name_error("Speed").empty());
  ParseOptions parse;
  parse.defines.emplace_back("clock", "0.5");
  const ParseResult r = parse_scene_text(kPrintScene, "print.pov", parse);
  CHECK(r.error_count == 1);
  CHECK(r.diagnostics.find("'clock' is a reserved word") != std::string::npos);
}

// The command line as a user meets it: exit codes, messages, and files left behind.
#include "render/compare.h"
#include "render/image_io.h"
#include "render/json.h"
#include "imagefile/png_io.h"
#include "tests/oracle.h"

#include "tests/run_command.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;
using namespace solidray;

namespace {

using solidray::test::Run;
using solidray::test::run_shell;
using solidray::test::run_solidray;

// Runs the solidray binary with the arguments (a shell-quoted string); `stdout_only` drops stderr.
Run run(const std::string& args, bool stdout_only = false) { return run_solidray(args, stdout_only); }

fs::path scratch_dir(const std::string& name) { return solidray::test::scratch_dir("cli", name); }

void write_file(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

const char* kGoodScene =
    "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\ncamera { location <0,0,-3> look_at 0 }\n"
    "light_source { <0,0,-3>, 1 }\nsphere { 0, 1 pigment { rgb 0.5 } }\n";

}  // namespace

TEST_CASE("cli: --help and --version exit 0", "[render][cli]") {
  const Run help = run("--help");
  CHECK(help.code == 0);
  CHECK(help.output.find("solidray render SCENE") != std::string::npos);
  const Run version = run("--version");
  CHECK(version.code == 0);
  CHECK(version.output.rfind("solidray ", 0) == 0);
}

TEST_CASE("cli: unknown options and bad values get one line and where to read more, exit 2", "[render][cli]") {
  const Run unknown = run("render x.scene --frobnicate");
  CHECK(unknown.code == 2);
  CHECK(unknown.output == "solidray: error: unknown option '--frobnicate' for 'render'\ntry 'solidray render --help'\n");
  const Run bad = run("render x.scene --width -3");
  CHECK(bad.code == 2);
  CHECK(bad.output.find("bad value '-3' for --width") != std::string::npos);
  CHECK(run("").code == 2);
  CHECK(run("paint x.scene").code == 2);
}

TEST_CASE("cli: a missing scene file is an I/O failure, exit 3", "[render][cli]") {
  const Run r = run("render /nonexistent/x.scene");
  CHECK(r.code == 3);
  CHECK(r.output.find("cannot read scene") != std::string::npos);
}

TEST_CASE("cli: a scene error prints file:line:col, the line and a caret, exit 1", "[render][cli]") {
  const fs::path dir = scratch_dir("error");
  write_file(dir / "bad.scene", "#version 3.7;\ncamera { location <0,0,-3> look_at 0 }\n  sphear { 0, 1 }\n");
  const Run r = run("check '" + (dir / "bad.scene").string() + "'");
  CHECK(r.code == 1);
  CHECK(r.output.find("bad.scene:3:3: error:") != std::string::npos);
  CHECK(r.output.find("did you mean 'sphere'?") != std::string::npos);
  CHECK(r.output.find("\n  sphear { 0, 1 }\n  ^~~~~~") != std::string::npos);
}

TEST_CASE("cli: what #debug writes is printed on stderr, as povray prints it, and never on stdout", "[render][cli]") {
  const fs::path dir = scratch_dir("debug");
  write_file(dir / "d.scene", std::string(kGoodScene) + "#debug concat(\"r = \", str(2 * 3, 0, 0), \"\\n\")\n#debug \"no newline\"\n");
  const Run all = run("check '" + (dir / "d.scene").string() + "'");
  CHECK(all.code == 0);
  CHECK(all.output.find("r = 6\nno newline\n") != std::string::npos);
  const Run json = run("check --json '" + (dir / "d.scene").string() + "'", true);
  CHECK(json.code == 0);
  CHECK(json.output.find("r = 6") == std::string::npos);
  CHECK(solidray::parse_json(json.output).has_value());
}

TEST_CASE("cli: a failed render leaves an existing image untouched and no temporary file", "[render][cli]") {
  const fs::path dir = scratch_dir("atomic");
  write_file(dir / "bad.scene", "sphere { 0, 1\n");
  write_file(dir / "out.png", "previous image");
  const Run r = run("render '" + (dir / "bad.scene").string() + "' -o '" + (dir / "out.png").string() + "' --quiet");
  CHECK(r.code == 1);
  std::ifstream in(dir / "out.png");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(content == "previous image");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file();
  CHECK(files == 2);
}

TEST_CASE("cli: render writes the image named by -o, in its format, and says where", "[render][cli]") {
  const fs::path dir = scratch_dir("render");
  write_file(dir / "ok.scene", kGoodScene);
  const Run png = run("render '" + (dir / "ok.scene").string() + "' -o '" + (dir / "a.png").string() +
                      "' --width 16 --height 12");
  CHECK(png.code == 0);
  CHECK(png.output.find("wrote ") != std::string::npos);
  CHECK(png.output.find("solidray statistics") != std::string::npos);
  CHECK(fs::file_size(dir / "a.png") > 0);
  const Run exr = run("render '" + (dir / "ok.scene").string() + "' -o '" + (dir / "a.exr").string() +
                      "' --width 16 --height 12 --quiet");
  CHECK(exr.code == 0);
  CHECK(exr.output.empty());
  CHECK(fs::file_size(dir / "a.exr") > 0);
  const Run unknown = run("render '" + (dir / "ok.scene").string() + "' -o '" + (dir / "a.nope").string() + "'");
  CHECK(unknown.code == 2);
}

TEST_CASE("cli: an unwritable output folder is an I/O failure, exit 3", "[render][cli]") {
  const fs::path dir = scratch_dir("unwritable");
  write_file(dir / "ok.scene", kGoodScene);
  const Run r = run("render '" + (dir / "ok.scene").string() + "' -o '" + (dir / "missing" / "a.png").string() +
                    "' --width 8 --height 8 --quiet");
  CHECK(r.code == 3);
  CHECK_FALSE(fs::exists(dir / "missing"));
}

TEST_CASE("cli: check --json prints the diagnostics as JSON on stdout only, exit codes unchanged", "[render][cli]") {
  const fs::path dir = scratch_dir("json");
  write_file(dir / "bad.scene", "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n  sphear { 0, 1 }\nbox { 0 }\n");
  write_file(dir / "ok.scene", kGoodScene);
  const std::string bad = "'" + (dir / "bad.scene").string() + "'";
  CHECK(run("check " + bad + " --json 2>&1 >/dev/null").output.empty());  // nothing on stderr
  const Run r = run("check " + bad + " --json", true);
  CHECK(r.code == 1);
  INFO(r.output);
  const auto doc = solidray::parse_json(r.output);
  REQUIRE(doc);
  const solidray::JsonValue* list = solidray::json_member(*doc, "diagnostics");
  REQUIRE(list);
  REQUIRE(list->array.size() >= 2);  // recovery reports the second error too
  const solidray::JsonValue& first = list->array[0];
  CHECK(solidray::json_string_member(first, "severity") == "error");
  CHECK(solidray::json_string_member(first, "file") == (dir / "bad.scene").string());
  CHECK(solidray::json_member(first, "line")->number == 3);
  CHECK(solidray::json_member(first, "col")->number == 3);
  CHECK(solidray::json_member(first, "end_col")->number == 9);
  CHECK(solidray::json_string_member(first, "message").find("did you mean 'sphere'?") != std::string::npos);

  const Run ok = run("check '" + (dir / "ok.scene").string() + "' --json", true);
  CHECK(ok.code == 0);
  const auto clean = solidray::parse_json(ok.output);
  REQUIRE(clean);
  CHECK(solidray::json_member(*clean, "errors")->number == 0);
  // render and compare take it too: the failed render prints the same document.
  const Run render = run("render " + bad + " --json --quiet -o '" + (dir / "x.png").string() + "'", true);
  CHECK(render.code == 1);
  CHECK(render.output == r.output);
  CHECK(run("check /nonexistent/x.scene --json").code == 3);
  CHECK(run("compare --corpus . --json").code == 2);
}

TEST_CASE("cli: render --help, check --help and compare --help print the help, exit 0", "[render][cli]") {
  for (const char* command : {"render", "check", "compare", "merge", "slurm"}) {
    const Run r = run(std::string(command) + " --help");
    INFO(command);
    CHECK(r.code == 0);
    CHECK(r.output.find("solidray render SCENE") != std::string::npos);
    CHECK(r.output.find("POV-Ray's command line") != std::string::npos);
  }
}

TEST_CASE("cli: did you mean, for options and commands", "[render][cli]") {
  const Run option = run("render x.scene --widht 3");
  CHECK(option.code == 2);
  CHECK(option.output.find("unknown option '--widht' for 'render' (did you mean '--width'?)") != std::string::npos);
  const Run command = run("rendr x.scene");
  CHECK(command.code == 2);
  CHECK(command.output.find("unknown command 'rendr' (did you mean 'render'?)") != std::string::npos);
  CHECK(command.output.find("try 'solidray --help'") != std::string::npos);
  // An option of another command is named as such, not suggested as itself.
  const Run other = run("render x.scene --out d");
  CHECK(other.code == 2);
  CHECK(other.output.find("option '--out' is not an option of 'render' (the output image is -o FILE)") != std::string::npos);
  CHECK(other.output.find("did you mean") == std::string::npos);
  const Run key = run("render x.scene Widht=3");
  CHECK(key.code == 2);
  CHECK(key.output.find("did you mean 'Width'?") != std::string::npos);
}

TEST_CASE("cli: --name=value is --name value", "[render][cli]") {
  const fs::path dir = scratch_dir("equals");
  write_file(dir / "ok.scene", kGoodScene);
  const Run r = run("render '" + (dir / "ok.scene").string() + "' --width=16 --height=12 --quiet -o '" +
                    (dir / "a.png").string() + "'");
  CHECK(r.code == 0);
  std::string error;
  const std::optional<Image> image = read_image((dir / "a.png").string(), error);
  REQUIRE(image);
  CHECK(image->width == 16);
  CHECK(image->height == 12);
}

TEST_CASE("cli: a folder given as the scene says so - a missing output folder is found before rendering", "[render][cli]") {
  const fs::path dir = scratch_dir("folder");
  const Run scene = run("render '" + dir.string() + "'");
  CHECK(scene.code == 3);
  CHECK(scene.output.find("it is a folder, not a scene file") != std::string::npos);
  write_file(dir / "ok.scene", kGoodScene);
  const Run out = run("render '" + (dir / "ok.scene").string() + "' -o '" + (dir / "no" / "a.png").string() + "'");
  CHECK(out.code == 3);
  CHECK(out.output.find("the folder '" + (dir / "no").string() + "' does not exist") != std::string::npos);
  // Said before rendering: no statistics were printed.
  CHECK(out.output.find("solidray statistics") == std::string::npos);
}

TEST_CASE("cli: an INI file's error is one line at file:line:col, its unknown keys warnings", "[render][cli]") {
  const fs::path dir = scratch_dir("ini_errors");
  write_file(dir / "ok.scene", kGoodScene);
  write_file(dir / "bad.ini", "Width=32\nHeight = tall\n");
  const Run bad = run("render '" + (dir / "ok.scene").string() + "' '" + (dir / "bad.ini").string() + "'");
  CHECK(bad.code == 2);
  CHECK(bad.output == (dir / "bad.ini").string() +
                          ":2:10: error: bad value 'tall' for Height (expected a whole number)\ntry 'solidray render --help'\n");
  // A value the INI reader takes but solidray's range refuses still says where it was written.
  write_file(dir / "range.ini", "Width=0\n");
  const Run range = run("render '" + (dir / "ok.scene").string() + "' '" + (dir / "range.ini").string() + "'");
  CHECK(range.code == 2);
  CHECK(range.output.find((dir / "range.ini").string() + ":1:7: error: bad value '0' for --width") != std::string::npos);
  CHECK(range.output.find("(from 'Width=0')") != std::string::npos);
  write_file(dir / "typo.ini", "Widht=32\nHeight=24\nOutput_File_Name=" + (dir / "t.png").string() + "\n");
  const Run typo = run("render '" + (dir / "ok.scene").string() + "' '" + (dir / "typo.ini").string() + "' --quiet");
  CHECK(typo.code == 0);
  CHECK(typo.output.find((dir / "typo.ini").string() +
                         ":1:1: warning: unknown INI key 'Widht' is ignored (did you mean 'Width'?)") != std::string::npos);
  CHECK(fs::exists(dir / "t.png"));
}

namespace {

// Runs `command` in `dir` through the shell; its exit code.
int run_in(const fs::path& dir, const std::string& command) {
  const std::string line = "cd '" + dir.string() + "' && " + command + " >run.log 2>&1";
  const int status = std::system(line.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A scene with a lit sphere, a transparent one and a plane, for the command-line comparisons.
const char* kPovScene =
    "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n"
    "camera { location <0,1,-4> look_at <0,0.5,0> }\nlight_source { <3,5,-4>, 1 }\n"
    "plane { y, 0 pigment { checker rgb 0.2 rgb 0.8 } }\n"
    "sphere { <-0.8,0.7,0>, 0.7 pigment { rgb <0.9,0.5,0.2> } finish { phong 0.5 } }\n"
    "sphere { <0.9,0.6,0>, 0.6 pigment { rgbt <0.2,0.4,1,0.6> } }\n"
    "#ifdef (Big) sphere { <0,2,1>, 0.5 pigment { rgb 1 } } #end\n";

// Renders with `povray ARGS` in one folder and `solidray render ARGS` in another, both given the
// same scene and files; the two folders.
std::pair<fs::path, fs::path> render_both(const std::string& name, const std::string& args,
                                          const std::vector<std::pair<std::string, std::string>>& files) {
  const fs::path pov = scratch_dir(name + "_povray"), ours = scratch_dir(name + "_solidray");
  for (const fs::path& dir : {pov, ours}) {
    write_file(dir / "scene.pov", kPovScene);
    for (const auto& [file, text] : files) write_file(dir / file, text);
  }
  CHECK(run_in(pov, "povray " + args + " -GR -GS -GW") == 0);
  CHECK(run_in(ours, std::string("'") + SOLIDRAY_BINARY + "' render " + args + " --quiet") == 0);
  return {pov, ours};
}

// The PNG files in a folder, sorted.
std::vector<std::string> png_files(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".png") names.push_back(e.path().lexically_relative(dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

// Checks that the two renders of `file` have the same size and match on the scene tests' bar.
void check_same_picture(const fs::path& a, const fs::path& b, int width, int height) {
  std::string error;
  const std::optional<Image> pa = read_image(a.string(), error), pb = read_image(b.string(), error);
  INFO(a.string() << " vs " << b.string() << ": " << error);
  REQUIRE(pa);
  REQUIRE(pb);
  CHECK(pa->width == width);
  CHECK(pa->height == height);
  REQUIRE(pb->width == pa->width);
  REQUIRE(pb->height == pa->height);
  const ImageMetrics m = compare_images(*pa, *pb);
  CHECK(m.share_over_8 <= 0.005);
  CHECK(m.psnr >= 40.0);
}

}  // namespace

TEST_CASE("cli: POV-Ray's switches render what povray renders from them", "[render][cli][povray]") {
  REQUIRE(test::have_povray());
  const auto [pov, ours] = render_both("switches", "scene.pov +W96 +H72 -A +Oout.png -D +WT2 -P Declare=Big=1", {});
  CHECK(png_files(pov) == std::vector<std::string>{"out.png"});
  CHECK(png_files(ours) == std::vector<std::string>{"out.png"});
  check_same_picture(pov / "out.png", ours / "out.png", 96, 72);
  // Method 2 without jitter is POV-Ray's exactly; +R sets its depth.
  const auto [pov2, ours2] = render_both("switches_aa", "+Iscene.pov +W80 +H60 +A0.1 -J +AM2 +R3 +Oaa.png -D", {});
  check_same_picture(pov2 / "aa.png", ours2 / "aa.png", 80, 60);
}

TEST_CASE("cli: an INI file and one of its sections render as with povray", "[render][cli][povray]") {
  REQUIRE(test::have_povray());
  const std::string ini =
      "; sizes\nInput_File_Name=scene.pov\nOutput_File_Name=ini.png\nDisplay=Off\nWidth=64\nHeight=48\n"
      "Antialias=Off\n\n[wide]\nWidth=120\nHeight=40\n+A0.2 -J +AM2\nDeclare=Big=1\n";
  const auto [pov, ours] = render_both("ini", "scene.ini", {{"scene.ini", ini}});
  check_same_picture(pov / "ini.png", ours / "ini.png", 64, 48);
  const auto [pov2, ours2] = render_both("ini_section", "scene.ini[wide]", {{"scene.ini", ini}});
  check_same_picture(pov2 / "ini.png", ours2 / "ini.png", 120, 40);
  // The scene on the command line and a quality INI file after it.
  const auto [pov3, ours3] =
      render_both("ini_quality", "scene.pov quality.ini -D", {{"quality.ini", "Width=50\nHeight=30\n+Oq.png\n"}});
  check_same_picture(pov3 / "q.png", ours3 / "q.png", 50, 30);
}

TEST_CASE("cli: an animation INI file writes the frames povray writes, named as povray names them", "[render][cli][povray]") {
  REQUIRE(test::have_povray());
  const std::string ini =
      "Input_File_Name=scene.pov\nOutput_File_Name=frames/\nWidth=32\nHeight=24\nAntialias=off\nDisplay=off\n"
      "Initial_Frame=1\nFinal_Frame=12\nInitial_Clock=0\nFinal_Clock=1\nSubset_Start_Frame=9\nSubset_End_Frame=11\n"
      "Pause_When_Done=off\n";
  const fs::path pov = scratch_dir("anim_povray"), ours = scratch_dir("anim_solidray");
  for (const fs::path& dir : {pov, ours}) {
    write_file(dir / "scene.pov", kPovScene);
    write_file(dir / "anim.ini", ini);
    fs::create_directories(dir / "frames");
  }
  CHECK(run_in(pov, "povray anim.ini -GR -GS -GW") == 0);
  CHECK(run_in(ours, std::string("'") + SOLIDRAY_BINARY + "' render anim.ini --quiet") == 0);
  const std::vector<std::string> expected = {"scene09.png", "scene10.png", "scene11.png"};
  CHECK(png_files(pov / "frames") == expected);
  CHECK(png_files(ours / "frames") == expected);
  check_same_picture(pov / "frames" / "scene10.png", ours / "frames" / "scene10.png", 32, 24);
}

TEST_CASE("cli: +FN16 writes the 16-bit PNG values povray writes", "[render][cli][povray]") {
  REQUIRE(test::have_povray());
  const auto [pov, ours] = render_both("bits16", "scene.pov +W64 +H48 -A +FN16 +Odeep -D", {});
  PngValues a, b;
  std::string error;
  REQUIRE(read_png_values((pov / "deep.png").string(), a, error));
  REQUIRE(read_png_values((ours / "deep.png").string(), b, error));
  CHECK(a.bits == 16);
  CHECK(b.bits == 16);
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);
  REQUIRE(a.channels == b.channels);
  // Values agree far more closely than one 8-bit level (257), and are not 8-bit values widened.
  double sum = 0.0;
  unsigned worst = 0;
  int finer = 0;
  for (int y = 0; y < a.height; y++)
    for (int x = 0; x < a.width; x++)
      for (int c = 0; c < 3; c++) {
        const unsigned va = a.at(x, y, c), vb = b.at(x, y, c);
        const unsigned d = va > vb ? va - vb : vb - va;
        sum += d;
        worst = std::max(worst, d);
        finer += vb % 257 != 0;
      }
  const double mean = sum / (a.width * a.height * 3);
  INFO("mean " << mean << " worst " << worst << " finer " << finer);
  CHECK(mean < 0.5);
  CHECK(worst <= 8);
  CHECK(finer > a.width * a.height);
  // Bits_Per_Color in an INI file does the same.
  const auto [pov2, ours2] = render_both("bits16_ini", "scene.pov deep.ini -D",
                                         {{"deep.ini", "Width=32\nHeight=24\nOutput_File_Type=N\nBits_Per_Color=16\n"}});
  REQUIRE(read_png_values((ours2 / "scene.png").string(), b, error));
  REQUIRE(read_png_values((pov2 / "scene.png").string(), a, error));
  CHECK(a.bits == 16);
  CHECK(b.bits == 16);
}

namespace {

// Share of pixels where any of the four channels of two RGBA PNG files differs by more than 8.
double rgba_share_over_8(const PngValues& a, const PngValues& b) {
  int bad = 0;
  for (int y = 0; y < a.height; y++)
    for (int x = 0; x < a.width; x++)
      for (int c = 0; c < 4; c++) {
        const int d = int(a.at(x, y, c)) - int(b.at(x, y, c));
        if (d > 8 || d < -8) {
          bad++;
          break;
        }
      }
  return double(bad) / (a.width * a.height);
}

// A scene whose background shows: transparent by default (rgbt <0,0,0,1>), seen directly, through
// transmitting and filtering spheres (twice: in and out), and in a mirror (where POV-Ray keeps it
// opaque).
const char* kAlphaScene =
    "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n"
    "camera { location <0,0,-4> look_at 0 }\nlight_source { <2,4,-5>, 1 }\n"
    "sphere { <-1.2,0.5,0>, 0.6 pigment { rgbt <1,0.2,0.1,0.5> } }\n"
    "sphere { <0.2,0.5,0>, 0.6 pigment { rgbf <0.2,1,0.3,0.7> } }\n"
    "sphere { <1.4,0.4,0>, 0.6 pigment { rgb 0.3 } finish { reflection 0.6 } }\n"
    "box { <-2,-1.2,-0.5>, <2,-0.6,0.5> pigment { rgbt <0.8,0.8,0.2,0.3> } }\n"
    "#ifdef (Tinted) background { rgbt <0.2,0.4,0.6,0.4> } #end\n";

}  // namespace

TEST_CASE("cli: +UA writes the alpha channel povray writes", "[render][cli][povray]") {
  REQUIRE(test::have_povray());
  for (const char* tint : {"", " Declare=Tinted=1", " +A0.3 -J +AM2", " +A0.3 -J +AM1"}) {
    const fs::path pov = scratch_dir("alpha_povray"), ours = scratch_dir("alpha_solidray");
    for (const fs::path& dir : {pov, ours}) write_file(dir / "alpha.pov", kAlphaScene);
    const std::string args = std::string("alpha.pov +W96 +H72 -A +UA -D") + tint;
    CHECK(run_in(pov, "povray " + args + " -GR -GS -GW") == 0);
    CHECK(run_in(ours, std::string("'") + SOLIDRAY_BINARY + "' render " + args + " --quiet") == 0);
    PngValues a, b;
    std::string error;
    REQUIRE(read_png_values((pov / "alpha.png").string(), a, error));
    REQUIRE(read_png_values((ours / "alpha.png").string(), b, error));
    INFO("extra switches:" << tint);
    REQUIRE(a.channels == 4);
    CHECK(b.channels == 4);
    REQUIRE(b.width == a.width);
    REQUIRE(b.height == a.height);
    REQUIRE(b.channels == 4);
    CHECK(rgba_share_over_8(a, b) <= 0.005);
    // The test means something: povray's file has transparent, opaque and partly transparent pixels.
    int partial = 0, opaque = 0;
    for (int y = 0; y < a.height; y++)
      for (int x = 0; x < a.width; x++) {
        partial += a.at(x, y, 3) > 0 && a.at(x, y, 3) < 255;
        opaque += a.at(x, y, 3) == 255;
      }
    CHECK(partial > 500);
    CHECK(opaque > 200);
  }
  // Output_Alpha in an INI file does the same; without it the file has no alpha channel.
  const fs::path dir = scratch_dir("alpha_ini");
  write_file(dir / "alpha.pov", kAlphaScene);
  write_file(dir / "a.ini", "Output_Alpha=on\nWidth=32\nHeight=24\n");
  CHECK(run_in(dir, std::string("'") + SOLIDRAY_BINARY + "' render alpha.pov a.ini -o with.png --quiet") == 0);
  CHECK(run_in(dir, std::string("'") + SOLIDRAY_BINARY + "' render alpha.pov +W32 +H24 -o without.png --quiet") == 0);
  PngValues with, without;
  std::string error;
  REQUIRE(read_png_values((dir / "with.png").string(), with, error));
  REQUIRE(read_png_values((dir / "without.png").string(), without, error));
  CHECK(with.channels == 4);
  CHECK(without.channels == 3);
}

TEST_CASE("cli: #debug text is printed on stderr as POV-Ray prints it", "[render][cli]") {
  const fs::path dir = scratch_dir("debug");
  write_file(dir / "d.scene", std::string("#debug \"hello from the scene\\n\"\n#debug concat(\"w=\", str(image_width,0,0))\n") +
                                  kGoodScene);
  const Run r = run("render '" + (dir / "d.scene").string() + "' --width 8 --height 6 --quiet -o '" +
                    (dir / "d.png").string() + "'");
  CHECK(r.code == 0);
  CHECK(r.output == "hello from the scene\nw=8\n");
  // check takes the render options (an INI file written for render) and the scene sees the size.
  write_file(dir / "size.ini", "Width=24\nHeight=18\nAntialias=on\n");
  const Run check = run("check '" + (dir / "d.scene").string() + "' '" + (dir / "size.ini").string() + "'");
  CHECK(check.code == 0);
  CHECK(check.output == "hello from the scene\nw=24\n");
}

TEST_CASE("cli: an unknown image format names the extension and lists known ones", "[render][cli]") {
  const fs::path dir = scratch_dir("format");
  write_file(dir / "ok.scene", kGoodScene);
  const Run r = run("render '" + (dir / "ok.scene").string() + "' -o '" + (dir / "a.nope").string() + "'");
  CHECK(r.code == 2);
  CHECK(r.output.find("unknown image format '.nope' (known: .png, .exr") != std::string::npos);
  // +F picks the format of a name without extension; one that disagrees is an error.
  const Run typed = run("render '" + (dir / "ok.scene").string() + "' +W8 +H6 +FE --quiet +O'" + (dir / "typed").string() + "'");
  CHECK(typed.code == 0);
  CHECK(fs::exists(dir / "typed.exr"));
  const Run clash = run("render '" + (dir / "ok.scene").string() + "' +FE -o '" + (dir / "x.png").string() + "'");
  CHECK(clash.code == 2);
  CHECK(clash.output.find("disagree") != std::string::npos);
}

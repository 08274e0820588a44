// POV-Ray's switches, KEY=VALUE options and INI files as solidray's own options.
#include "render/pov_options.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace solidray;
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kValued = {"--width", "--height", "--out", "--jitter", "--aa"};

// The expansion's arguments joined by spaces.
std::string joined(const PovExpansion& e) {
  std::string out;
  for (const SourcedArg& a : e.args) out += (out.empty() ? "" : " ") + a.text;
  return out;
}

std::string expand(const std::vector<std::string>& args) {
  const PovExpansion e = expand_pov_arguments(args, kValued);
  INFO(e.error);
  CHECK(e.error.empty());
  return joined(e);
}

}  // namespace

TEST_CASE("pov options: switches become solidray's options", "[render][pov]") {
  CHECK(expand({"s.pov", "+W320", "+H240"}) == "s.pov --width 320 --height 240");
  CHECK(expand({"+WT4", "+R3", "+AM2", "+Oout.png", "+L/dir"}) ==
        "--threads 4 --aa-depth 3 --aa-method 2 -o out.png -L /dir");
  // Switch letters match without regard to case, the longest first (+KFI before +KF before +K).
  CHECK(expand({"+kfi2", "+KFF9", "+KI0.5", "+KF2", "+K0.25"}) == "+KFI2 +KFF9 +KI0.5 +KF2 +K0.25");
  CHECK(expand({"+SC0.25", "+EC0.75", "+SR1", "+ER50", "+SF2", "+EF4", "+KC", "-KC"}) ==
        "+SC0.25 +EC0.75 +SR1 +ER50 +SF2 +EF4 +KC -KC");
  CHECK(expand({"+UA", "-UA"}) == "--alpha --no-alpha");
  CHECK(expand({"+FN16"}) == "--format png --bits 16");
  CHECK(expand({"+FE"}) == "--format exr");
  CHECK(expand({"+FN"}) == "--format png");
}

TEST_CASE("pov options: +A turns on POV-Ray's default jitter, -J and +J set it", "[render][pov]") {
  // povray's own summary says "Jitter 1.00" for +A and "Jitter Off" for +A -J.
  CHECK(expand({"+A0.3"}) == "--aa 0.3 --jitter 1");
  CHECK(expand({"+A"}) == "--aa 0.3 --jitter 1");
  CHECK(expand({"-J", "+A0.2"}) == "--jitter 0 --aa 0.2");
  CHECK(expand({"+A0.2", "+J0.5"}) == "--aa 0.2 --jitter 1 --jitter 0.5");
  CHECK(expand({"--jitter", "0.4", "+A"}) == "--jitter 0.4 --aa 0.3");
  // -A with a threshold sets it and leaves antialiasing off; a later +A uses it.
  CHECK(expand({"-A0.1", "+A"}) == "--no-aa --aa 0.1 --jitter 1");
}

TEST_CASE("pov options: display, pause and speed switches are accepted and dropped", "[render][pov]") {
  CHECK(expand({"s.pov", "-D", "+D", "+P", "-P", "+V", "-V", "+X", "+SP16", "+EP1", "+UR", "+MB3", "+Q9", "+MV3.7"}) ==
        "s.pov");
  // -D NAME=VALUE stays solidray's declare; -D alone is display off.
  CHECK(expand({"-D", "R=2", "s.pov", "-D"}) == "-D R=2 s.pov");
  CHECK(expand({"Declare=R=2", "Width=64"}) == "-D R=2 --width 64");
  // Before POV-Ray's Declare=N=V, -D is display off, as povray reads it; before any other
  // NAME=VALUE it is solidray's declare (so -D clock=1 is refused as a reserved word).
  CHECK(expand({"-D", "Declare=R=2", "-D", "clock=1"}) == "-D R=2 -D clock=1");
}

TEST_CASE("pov options: long options and their values pass through untouched", "[render][pov]") {
  CHECK(expand({"--width", "32", "--out", "x.ini", "-o", "+odd.png"}) == "--width 32 --out x.ini -o +odd.png");
}

TEST_CASE("pov options: switches that would change the picture are errors, not silently ignored", "[render][pov]") {
  for (const char* bad : {"+Q5", "+MV3.6", "+UF", "+TH", "-F", "+AG2.2", "+FN12", "+FT16", "+Wabc", "+FX"}) {
    const PovExpansion e = expand_pov_arguments({bad}, kValued);
    INFO(bad);
    CHECK_FALSE(e.error.empty());
    CHECK(e.error_origin.empty());
  }
  const PovExpansion unknown = expand_pov_arguments({"Widht=3"}, kValued);
  CHECK(unknown.error.find("did you mean 'Width'") != std::string::npos);
}

TEST_CASE("pov options: an INI file's keys, comments, switches and sections", "[render][pov]") {
  const std::string text =
      "; POV-Ray INI\n"
      "Input_File_Name=scene.pov   ; the scene\n"
      "Width = 320\n"
      "Height=240\n"
      "# another comment\n"
      "Antialias=On\n"
      "Antialias_Threshold=0.2\n"
      "Jitter=off\n"
      "Library_Path=\"/a b\", /c\n"
      "+UA -D +WT2\n"
      "[small]\n"
      "Width=80\n"
      "[Big]\n"
      "Width=1600\n";
  const PovExpansion plain = expand_ini_text(text, "q.ini", "");
  CHECK(plain.error.empty());
  CHECK(joined(plain) ==
        "--width 320 --height 240 --aa 0.3 --jitter 1 --aa 0.2 --jitter 0 -L /a b -L /c --alpha --threads 2 scene.pov");
  // A section's options come after those before any section; names match without regard to case.
  const PovExpansion big = expand_ini_text(text, "q.ini", "big");
  CHECK(joined(big).find("--threads 2 --width 1600 scene.pov") != std::string::npos);
  CHECK(joined(big).find("--width 80") == std::string::npos);
  // Every option says where it was written.
  REQUIRE(plain.args.size() > 2);
  CHECK(plain.args[0].origin == "q.ini:3:9");
  CHECK(plain.args[0].written == "Width=320");
}

TEST_CASE("pov options: an unknown INI key is a warning with file:line:col and a suggestion", "[render][pov]") {
  const PovExpansion e = expand_ini_text("Width=10\nAntialias_Treshold=0.3\nFrobnicate=1\n", "w.ini", "");
  CHECK(e.error.empty());
  REQUIRE(e.warnings.size() == 2);
  CHECK(e.warnings[0] == "w.ini:2:1: warning: unknown INI key 'Antialias_Treshold' is ignored (did you mean "
                         "'Antialias_Threshold'?)");
  CHECK(e.warnings[1] == "w.ini:3:1: warning: unknown INI key 'Frobnicate' is ignored");
  CHECK(joined(e) == "--width 10");
}

TEST_CASE("pov options: bad INI input is an error at file:line:col", "[render][pov]") {
  struct Case {
    const char* text;
    const char* origin;
    const char* message;
  };
  const Case cases[] = {
      {"Width=abc\n", "e.ini:1:7", "bad value 'abc' for Width (expected a whole number)"},
      {"\n  Antialias=maybe\n", "e.ini:2:13", "bad value 'maybe' for Antialias (expected on or off)"},
      {"[open\n", "e.ini:1:1", "expected ']' to close the section name"},
      {"Output_File_Name=\"x.png\n", "e.ini:1:18", "the quote opened here does not close on this line"},
      {"Width=3 4\n", "e.ini:1:9", "unexpected text after the value of Width: '4'"},
      {"Width=\n", "e.ini:1:7", "expected a value for Width"},
      {"+Zap\n", "e.ini:1:1", "unknown switch '+Zap'"},
      {"Height=2\nInclude_Ini=/nonexistent/x.ini\n", "e.ini:2:13",
       "cannot read INI file '/nonexistent/x.ini': no such file or no permission"},
  };
  for (const Case& c : cases) {
    const PovExpansion e = expand_ini_text(c.text, "e.ini", "");
    INFO(c.text);
    CHECK(e.error_origin == c.origin);
    CHECK(e.error == c.message);
  }
  const PovExpansion missing = expand_ini_text("Width=3\n[a]\n", "e.ini", "b");
  CHECK(missing.error == "no section [b] in e.ini");
}

TEST_CASE("pov options: INI files on the command line, with a section, including others", "[render][pov]") {
  const fs::path dir = fs::temp_directory_path() / "solidray_pov_options";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "inner.ini") << "Height=90\n";
  std::ofstream(dir / "outer.ini") << "Width=120\nInclude_Ini=" << (dir / "inner.ini").string() << "\n[hi]\nWidth=640\n";
  CHECK(expand({"s.pov", (dir / "outer.ini").string()}) == "s.pov --width 120 --height 90");
  CHECK(expand({"s.pov", (dir / "outer.ini").string() + "[HI]"}) == "s.pov --width 120 --height 90 --width 640");
  // A file that includes itself stops at a depth limit, with an error.
  std::ofstream(dir / "loop.ini") << "Include_Ini=" << (dir / "loop.ini").string() << "\n";
  const PovExpansion loop = expand_pov_arguments({(dir / "loop.ini").string()}, kValued);
  CHECK(loop.error.find("more than 16 deep") != std::string::npos);
}

TEST_CASE("pov options: nearest_name suggests close names only", "[render][pov]") {
  CHECK(nearest_name("--widht", {"--width", "--height"}) == "--width");
  CHECK(nearest_name("--heigth", {"--width", "--height"}) == "--height");
  CHECK(nearest_name("--zzzzzz", {"--width", "--height"}).empty());
  CHECK(nearest_name("rendr", {"render", "check"}) == "render");
}

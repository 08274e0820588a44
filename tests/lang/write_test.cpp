// '#fopen ... write'/'append', '#write', '#fclose': the text POV-Ray writes (against live povray),
// the folders a scene may write in, and reading back what the parse wrote.
#include "lang/parser.h"
#include "lang/values.h"

#include "tests/oracle.h"
#include "tests/run_command.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace solidray;
namespace fs = std::filesystem;

namespace {

// A probe scene writing floats over many magnitudes, vectors of 2 to 5 components, strings and
// escapes, with and without the optional commas, into `out`.
std::string write_probe(const std::string& out) {
  return "#fopen F \"" + out + "\" write\n" +
         "#write (F, 0, \"|\", -0.0, \"|\", 1, \"|\", 0.5, \"|\", -2.25, \"|\", 1/3, \"|\", 2/3, \"|\", pi, \"\\n\")\n"
         "#write (F, 1e-5, \"|\", 1e-4, \"|\", 0.0001234567, \"|\", 123456, \"|\", 1234567, \"|\", 999999.5, \"\\n\")\n"
         "#write (F, 1e15, \"|\", -1e20, \"|\", 1e-300, \"|\", 123456789.123, \"|\", 100, \"|\", 1e6, \"\\n\")\n"
         "#write (F, <1, 2>, <1/3, -2, 4.5>, <1, 2, 3, 4>, <0.1, 0.2, 0.3, 0.4, 0.5>, \"\\n\")\n"
         "#write (F \"a\\\"b\\\\c\\td\" 2 \"\\n\" 3, \"\\n\", concat(\"x\", str(1/3, 0, 3)), \"\\n\")\n"
         "#declare S = \"s\";\n#write (F \"|\" -0.5 \"|\" -2 S -3 concat(\"c\", S) -4 \"\\n\")\n"
         "#declare R = seed(7);\n"
         "#for (I, -12, 12)\n"
         "  #write (F, (rand(R) - 0.5) * pow(10, I), \" \", <rand(R), -rand(R), rand(R)> * pow(10, I), \"\\n\")\n"
         "#end\n"
         "#fclose F\n";
}

ParseOptions writing_in(const fs::path& dir) {
  ParseOptions options;
  options.write_folders.push_back(dir.string());
  return options;
}

std::string file_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("#write writes floats, vectors and strings byte for byte as povray does", "[lang][povray]") {
  SOLIDRAY_SKIP_IF(!test::have_povray(), "povray not found on PATH; no comparison with POV-Ray");
  const fs::path dir = test::scratch_dir("write", "format");
  const std::string scene = write_probe((dir / "pov.txt").string());
  std::ofstream(dir / "probe.pov") << scene;
  const test::Run pov = test::run_shell("cd '" + dir.string() + "' && povray +Iprobe.pov +W8 +H8 -D -GA -O-");
  INFO(pov.output);
  REQUIRE(pov.code == 0);
  const std::string expected = file_text(dir / "pov.txt");
  REQUIRE(expected.size() > 500);

  ParseResult ours = parse_scene_text(scene, (dir / "probe.pov").string(), writing_in(dir));
  INFO(ours.diagnostics);
  REQUIRE(ours.error_count == 0);
  REQUIRE(ours.written_files.size() == 1);
  CHECK(ours.written_files[0].path == (dir / "pov.txt").string());
  CHECK(ours.written_files[0].text == expected);
}

TEST_CASE("write_format: %g floats, '<a,b> ' vectors, strings as they are, nothing for a colour", "[lang]") {
  CHECK(write_format(Value{1.0 / 3.0, {}}) == "0.333333");
  CHECK(write_format(Value{1e20, {}}) == "1e+20");
  CHECK(write_format(Value{std::string("a\nb"), {}}) == "a\nb");
  VecValue v;
  v.size = 2;
  v.c = {1, -2.5, 0, 0, 0};
  CHECK(write_format(Value{v, {}}) == "<1,-2.5> ");
  v.color = true;
  CHECK(write_format(Value{v, {}}).empty());
}

TEST_CASE("#fopen write is confined to the write folders, refused by name with its location", "[lang]") {
  const fs::path dir = test::scratch_dir("write", "confine");
  fs::create_directories(dir / "sub");
  fs::create_symlink("/etc", dir / "etc_link");
  const ParseOptions options = writing_in(dir);
  auto first_error = [&](const std::string& name) {
    const std::string scene = "#declare A = 1;\n  #fopen F \"" + name + "\" write\n#write (F, \"x\")\n#fclose F\n";
    return parse_scene_text(scene, (dir / "w.pov").string(), options);
  };
  for (const std::string& name : {std::string("/etc/solidray_probe.txt"), (dir / ".." / "escape.txt").string(),
                                 (dir / "etc_link" / "x.txt").string(), std::string("/tmp/elsewhere.txt")}) {
    const ParseResult r = first_error(name);
    INFO(name << "\n" << r.diagnostics);
    CHECK(r.error_count >= 1);
    CHECK(r.diagnostics.find(":2:12: error: '#fopen' may not write '" + name +
                             "': scenes write only below the current folder and the output image's folder") !=
          std::string::npos);
    CHECK(r.written_files.empty());
  }
  for (const fs::path& ok : {dir / "a.txt", dir / "sub" / "b.txt", dir / "sub" / ".." / "c.txt"}) {
    const ParseResult r = first_error(ok.string());
    INFO(r.diagnostics);
    CHECK(r.error_count == 0);
    REQUIRE(r.written_files.size() == 1);
    CHECK(r.written_files[0].text == "x");
  }
  // Without write folders (a parse that is not a render) a scene may not write at all.
  const ParseResult none = parse_scene_text("#fopen F \"a.txt\" write\n", "n.pov", ParseOptions{});
  CHECK(none.error_count == 1);
  // The parse itself never touches the disk.
  CHECK_FALSE(fs::exists(dir / "a.txt"));
  CHECK_FALSE(fs::exists(dir / "sub" / "b.txt"));
}

TEST_CASE("#fopen append keeps the file's text - what the parse wrote can be read and included again", "[lang]") {
  const fs::path dir = test::scratch_dir("write", "append");
  std::ofstream(dir / "log.txt") << "old\n";
  const std::string log = (dir / "log.txt").string(), data = (dir / "data.txt").string();
  const std::string inc = (dir / "made.inc").string();
  const std::string scene = "#fopen L \"" + log + "\" append\n#write (L, \"new\\n\")\n#fclose L\n" +
                            "#fopen D \"" + data + "\" write\n#write (D, 1.5, \",\", <1,2,3>, \",\\\"s\\\"\")\n#fclose D\n" +
                            "#fopen I \"" + inc + "\" write\n#write (I, \"#declare Made = 42;\")\n#fclose I\n" +
                            "#fopen D \"" + data + "\" read\n#read (D, A, B, C)\n#include \"" + inc + "\"\n" +
                            "#debug concat(str(A, 0, 1), \" \", vstr(3, B, \",\", 0, 0), \" \", C, \" \", str(Made, 0, 0))\n";
  const ParseResult r = parse_scene_text(scene, (dir / "a.pov").string(), writing_in(dir));
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  CHECK(r.messages == "1.5 1,2,3 s 42");
  REQUIRE(r.written_files.size() == 3);
  CHECK(r.written_files[0].text == "old\nnew\n");
  CHECK(r.written_files[1].text == "1.5,<1,2,3> ,\"s\"");  // #read wants strings quoted
  CHECK(file_text(dir / "log.txt") == "old\n");  // unchanged until the caller writes
}

TEST_CASE("#write refuses a file open for reading, a colour, and a file never opened", "[lang]") {
  const fs::path dir = test::scratch_dir("write", "errors");
  std::ofstream(dir / "in.txt") << "1,2\n";
  auto diagnostics = [&](const std::string& scene) {
    return parse_scene_text(scene, (dir / "e.pov").string(), writing_in(dir)).diagnostics;
  };
  CHECK(diagnostics("#fopen R \"in.txt\" read\n#write (R, 1)\n")
            .find("2:9: error: cannot '#write' to 'R': it is open for reading only") != std::string::npos);
  CHECK(diagnostics("#fopen W \"" + (dir / "o.txt").string() + "\" write\n#write (W, rgb <1, 0, 0>)\n")
            .find("2:12: error: '#write' writes strings, floats and vectors, found a colour") != std::string::npos);
  CHECK(diagnostics("#write (Nothing, 1)\n").find("1:9: error: expected a file opened by '#fopen' after '#write'") !=
        std::string::npos);
  CHECK(diagnostics("#fopen W \"" + (dir / "o.txt").string() + "\" write\n#read (W, A)\n")
            .find("2:8: error: cannot '#read' from 'W': it is open for writing") != std::string::npos);
}

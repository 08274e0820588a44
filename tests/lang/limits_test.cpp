// The parse's limits bound what they claim (include depth and cycles, parse work, memory, error
// output), and POV-Ray's warnings come with their place.
#include "lang/parser.h"

// GCC 12's false -Wrestrict for `"literal" + std::string` (GCC bug 105329), as in lang/.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

using namespace solidray;
namespace fs = std::filesystem;

namespace {

ParseResult parse(const std::string& text, ParseOptions options = {}) {
  return parse_scene_text(text, "l.scene", options);
}

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("solidray_limits_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_file(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// Seconds a call takes (for generous "stops within" bounds on hang regressions).
template <typename F>
double seconds(F f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool has(const ParseResult& r, const std::string& text) { return r.diagnostics.find(text) != std::string::npos; }

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) n++;
  return n;
}

}  // namespace

TEST_CASE("includes: a file including itself, also as its last statement, stops naming the cycle", "[lang][limits]") {
  const fs::path dir = scratch_dir("self");
  write_file(dir / "a.pov", "#include \"a.pov\"\n");
  write_file(dir / "b.pov", "#declare X = 1;\n#include \"b.pov\"\n#declare Y = 2;\n");
  for (const char* name : {"a.pov", "b.pov"}) {
    INFO(name);
    ParseResult r;
    const double took = seconds([&] { r = parse_scene_file((dir / name).string(), {}); });
    INFO(r.diagnostics);
    CHECK(took < 30.0);
    CHECK(r.error_count == 1);
    CHECK(has(r, "include cycle: '" + (dir / name).string() + "' -> '" + (dir / name).string() + "'"));
  }
}

TEST_CASE("includes: a cycle through several files stops and lists them", "[lang][limits]") {
  const fs::path dir = scratch_dir("cycle");
  write_file(dir / "a.pov", "#include \"b.inc\"\n");
  write_file(dir / "b.inc", "#declare B = 1;\n#include \"c.inc\"\n");
  write_file(dir / "c.inc", "#include \"b.inc\"\n");
  ParseResult r = parse_scene_file((dir / "a.pov").string(), {});
  INFO(r.diagnostics);
  CHECK(r.error_count == 1);
  CHECK(has(r, "include cycle: '" + (dir / "b.inc").string() + "' -> '" + (dir / "c.inc").string() + "' -> '"));
  // The same file included twice one after the other is no cycle.
  write_file(dir / "twice.pov", "#include \"d.inc\"\n#include \"d.inc\"\n#debug str(D, 0, 0)\n");
  write_file(dir / "d.inc", "#ifndef (D) #declare D = 0; #end\n#declare D = D + 1;\n");
  ParseResult twice = parse_scene_file((dir / "twice.pov").string(), {});
  INFO(twice.diagnostics);
  CHECK(twice.error_count == 0);
  CHECK(twice.messages == "2");
}

TEST_CASE("includes: the depth limit counts includes at the end of a file", "[lang][limits]") {
  const fs::path dir = scratch_dir("chain");
  const auto make_chain = [&](int n) {
    for (int i = 0; i < n; i++)
      write_file(dir / ("f" + std::to_string(i) + ".inc"),
                 i + 1 < n ? "#include \"f" + std::to_string(i + 1) + ".inc\"\n" : "#debug \"bottom\"\n");
  };
  make_chain(70);
  ParseResult deep = parse_scene_file((dir / "f0.inc").string(), {});
  CHECK(has(deep, "include depth limit of 64 reached"));
  fs::remove_all(dir);
  fs::create_directories(dir);
  make_chain(60);
  ParseResult fine = parse_scene_file((dir / "f0.inc").string(), {});
  INFO(fine.diagnostics);
  CHECK(fine.error_count == 0);
  CHECK(fine.messages == "bottom");
  ParseOptions shallow;
  shallow.limits.max_include_depth = 10;
  CHECK(has(parse_scene_file((dir / "f0.inc").string(), shallow), "include depth limit of 10 reached"));
}

TEST_CASE("parse work: a token budget ends runaway loops and long recovery skips", "[lang][limits]") {
  ParseOptions small;
  small.limits.max_tokens = 1'000'000;
  ParseResult loop = parse("#while (1) #end", small);
  CHECK(loop.error_count == 1);
  CHECK(has(loop, "parse work limit of 1000000 tokens reached"));
  // Objects made in a loop without end: the budget stops it long before memory runs out.
  ParseResult objects;
  const double took = seconds([&] { objects = parse("#while (1) sphere { 0, 1 } #end"); });
  CHECK(took < 120.0);
  CHECK(objects.error_count == 1);
  CHECK((has(objects, "parse work limit") || has(objects, "memory limit") || has(objects, "loop limit")));
  // Skipping after an error reads tokens too.
  std::string junk = "sphere { 0, 1 frobnicate }\n";
  for (int i = 0; i < 200'000; i++) junk += "1 2 3 4 5 6 7 8 ";
  ParseResult skip = parse(junk, small);
  CHECK(has(skip, "parse work limit of 1000000 tokens reached"));
  // The default budget leaves an ordinary loop alone.
  ParseResult ok = parse("#declare N = 0; #while (N < 100000) #declare N = N + 1; #end #debug str(N, 0, 0)");
  CHECK(ok.error_count == 0);
  CHECK(ok.messages == "100000");
  CHECK(ok.tokens > 1'000'000);  // a loop's tokens count at every pass
  CHECK(ok.tokens < small.limits.max_tokens * 10);
}

TEST_CASE("parse memory: objects, arrays and strings stop at the memory limit", "[lang][limits]") {
  ParseOptions small;
  small.limits.max_memory = size_t{40} << 20;
  ParseResult objects = parse("#declare I = 0; #while (1) #declare I = I + 1; sphere { I, 1 } #end", small);
  INFO(objects.diagnostics);
  CHECK(objects.error_count == 1);
  CHECK(has(objects, "the parse reached its memory limit of 40 MB"));
  ParseResult array = parse("#declare A = array[4000000];", small);
  INFO(array.diagnostics);
  CHECK(has(array, "an array of "));
  CHECK(has(array, "would take the parse past its memory limit of 40 MB"));
  ParseResult strings = parse("#declare S = array[1000];\n#declare I = 0;\n#declare T = \"xxxxxxxxxxxxxxxx\";\n"
                              "#while (strlen(T) < 100000) #declare T = concat(T, T); #end\n"
                              "#while (1) #declare S[mod(I, 1000)] = concat(T, str(I, 0, 0)); #declare I = I + 1; #end",
                              small);
  INFO(strings.diagnostics);
  CHECK(has(strings, "the parse reached its memory limit of 40 MB"));
}

TEST_CASE("suggestions: 'did you mean' searches stop at their limit", "[lang][limits]") {
  ParseOptions one;
  one.limits.max_suggestions = 1;
  const std::string text = "#declare Radius = 1;\nsphere { 0, Radiux }\nsphere { 0, Radiux }\n";
  ParseResult r = parse(text, one);
  CHECK(r.error_count == 2);
  CHECK(count_of(r.diagnostics, "did you mean 'Radius'") == 1);
  CHECK(count_of(parse(text).diagnostics, "did you mean 'Radius'") == 2);
}

TEST_CASE("arrays: a size too large for an integer is reported as the number it is", "[lang][limits]") {
  ParseResult r = parse("#declare A = array[int(1e300)];");
  INFO(r.diagnostics);
  CHECK(has(r, "array size 1e+300 is out of range"));
  CHECK(!has(r, "-9223372036854775808"));
}

TEST_CASE("warnings: division by zero, infinity and nan from functions, numbers too large", "[lang][limits]") {
  ParseResult r = parse("#declare A = 1/0;\n#declare V = <1,2,3>/0;\n#declare P = pow(0, -1);\n#declare C = 1e400;\n"
                        "#declare M = pow(-8, 1/3);\n#debug concat(str(A,0,1), \" \", str(-1/0,0,1))\n");
  INFO(r.diagnostics);
  CHECK(has(r, "l.scene:1:15: warning: division by zero"));
  CHECK(has(r, "l.scene:2:21: warning: division by zero"));
  CHECK(has(r, "l.scene:3:14: warning: 'pow' gives infinity"));
  CHECK(has(r, "l.scene:4:14: warning: number '1e400' is too large"));
  CHECK(has(r, "l.scene:5:14: warning: 'pow' gives nan"));
  CHECK(r.messages == "inf inf");  // POV-Ray's value for x/0 is +infinity whatever x is
  // In a loop a warning comes once per place, not once per pass.
  ParseResult loop = parse("#for (I, 1, 1000) #declare A = I/0; #end");
  CHECK(loop.warning_count == 2);  // the division, and no #version / assumed_gamma
}

TEST_CASE("warnings and errors on degenerate shapes and cameras, as POV-Ray gives them", "[lang][limits]") {
  ParseResult r = parse("sphere { 0, 0 }\nsphere { 0, -1 }\ntriangle { <0,0,0>, <1,1,1>, <2,2,2> }\n");
  INFO(r.diagnostics);
  CHECK(has(r, "l.scene:1:13: warning: sphere radius 0 is not positive"));
  CHECK(has(r, "l.scene:2:13: warning: sphere radius -1 is not positive"));
  CHECK(has(r, "l.scene:3:1: warning: degenerate triangle"));
  CHECK(r.error_count == 0);
  ParseResult mesh = parse("mesh { }\n");
  CHECK(has(mesh, "l.scene:1:1: error: no triangles in 'mesh'"));
  CHECK(has(parse("mesh { triangle { <0,0,0>, <1,1,1>, <2,2,2> } }\n"), "no triangles in 'mesh'"));
  CHECK(parse("mesh { triangle { <0,0,0>, <1,0,0>, <0,1,0> } }\n").error_count == 0);
  ParseResult camera = parse("camera { location <0,0,-3>\n look_at <0,0,-3> }\n");
  CHECK(has(camera, "l.scene:2:19: error: camera location and look_at point must be different"));
}

TEST_CASE("error output: a long line is quoted as a window, deep macro chains are cut", "[lang][limits]") {
  std::string line = "#declare A = 1 + " + std::string(200'000, ' ') + "frobnicate;";
  ParseResult r = parse(line);
  CHECK(r.error_count == 1);
  CHECK(r.diagnostics.size() < 1000);
  CHECK(has(r, "\n..." + std::string(60, ' ') + "frobnicate;\n"));  // 60 characters before the caret
  ParseResult deep = parse("#macro F(N) #if (N > 0) F(N - 1) #else undeclared_name #end #end F(10000)");
  INFO(deep.diagnostics.substr(0, 2000));
  CHECK(deep.error_count == 1);
  CHECK(count_of(deep.diagnostics, "note: in macro 'F' called here") <= 9);
  CHECK(has(deep, "more nested calls not shown"));
}

TEST_CASE("files outside the allowed folders get the same answer whether or not they exist", "[lang][limits]") {
  const fs::path dir = scratch_dir("outside");
  write_file(dir / "exists.inc", "#declare X = 1;\n");
  const fs::path scene_dir = dir / "scene";
  fs::create_directories(scene_dir);
  write_file(scene_dir / "s.pov", "");
  const auto message = [&](const std::string& name) {
    ParseResult r = parse_scene_text("#include \"" + name + "\"\n", (scene_dir / "s.pov").string(), {});
    std::string d = r.diagnostics;
    d.erase(d.find(name), name.size());
    return d.substr(0, d.find('\n'));
  };
  const std::string existing = message((dir / "exists.inc").string());
  CHECK(existing.find("outside the folders this scene may read") != std::string::npos);
  CHECK(existing == message((dir / "missing.inc").string()));
  CHECK(message("../exists.inc") == message("../missing.inc"));
}

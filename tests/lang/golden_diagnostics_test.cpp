// Golden diagnostics: every tests/data/errors/*.scene carries "// expect error L:C: text" comments;
// the errors the parser reports (in order, with recovery) must be exactly those.
#include "lang/parser.h"
#include "lang/parser_impl.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

using namespace solidray;

namespace {

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("golden diagnostics: each bad scene reports exactly its expected errors", "[lang]") {
  const std::filesystem::path dir = std::filesystem::path(SOLIDRAY_SOURCE_DIR) / "tests" / "data" / "errors";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".scene") continue;
    files++;
    const std::string name = entry.path().filename().string();
    const std::string text = read_all(entry.path());
    std::vector<std::string> expected;
    std::regex expect_re(R"(// expect error (\d+:\d+: .*))");
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      std::smatch m;
      if (std::regex_search(line, m, expect_re)) expected.push_back(name + ":" + m[1].str());
    }
    ParseOptions options;
    options.library_paths.push_back(dir.string());
    ParseResult r = parse_scene_text(text, name, options);
    std::vector<std::string> actual;
    std::istringstream diag(r.diagnostics);
    for (std::string line; std::getline(diag, line);) {
      auto pos = line.find(": error: ");
      if (line.rfind(name + ":", 0) == 0 && pos != std::string::npos)
        actual.push_back(line.substr(0, pos) + ": " + line.substr(pos + 9));
    }
    INFO("file: " << name << "\n" << r.diagnostics);
    CHECK(actual == expected);
    CHECK(r.error_count == static_cast<int>(expected.size()));
    CHECK_FALSE(r.scene.has_value());
  }
  CHECK(files >= 8);
}

TEST_CASE("diagnostics: rendered as file:line:col, source line, caret and tildes", "[lang]") {
  ParseResult r = parse_scene_text("camera { }\n    sphear { <0,0,0>, 1 }\n", "scene.scene", ParseOptions{});
  CHECK(r.diagnostics ==
        "scene.scene:2:5: error: unknown keyword 'sphear'; did you mean 'sphere'?\n"
        "    sphear { <0,0,0>, 1 }\n"
        "    ^~~~~~\n");
}

TEST_CASE("diagnostics: an unclosed block carries a note at its opener", "[lang]") {
  ParseResult r = parse_scene_text("union {\n  sphere { 0, 1 }\ncamera { }\n", "u.scene", ParseOptions{});
  CHECK(r.diagnostics.find("u.scene:3:1: error: expected '}' to close 'union' opened at 1:1, found 'camera'") !=
        std::string::npos);
  CHECK(r.diagnostics.find("u.scene:1:1: note: to close 'union' opened here\nunion {\n^") != std::string::npos);
}

TEST_CASE("diagnostics: errors inside included files show the include chain", "[lang]") {
  const std::string dir = (std::filesystem::temp_directory_path() / "solidray_lang_inc").string();
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/bad.inc") << "#declare A = 1;\nsphere { 0, B }\n";
  std::ofstream(dir + "/main.scene") << "// main\n#include \"bad.inc\"\n";
  ParseResult r = parse_scene_file(dir + "/main.scene", ParseOptions{});
  CHECK(r.error_count == 1);
  CHECK(r.diagnostics.find("in file included from " + dir + "/main.scene:2:1\n" + dir + "/bad.inc:2:13: error: undeclared identifier 'B'") !=
        std::string::npos);
}

TEST_CASE("diagnostics: errors in a macro body name the call site", "[lang]") {
  ParseResult r = parse_scene_text("#macro M(a) sphere { 0, a + Q } #end\nM(1)\n", "m.scene", ParseOptions{});
  CHECK(r.error_count == 1);
  CHECK(r.diagnostics.find("m.scene:2:1: note: in macro 'M' called here") != std::string::npos);
}

TEST_CASE("unsupported features: one error each, naming the feature, once per place", "[lang]") {
  SourceManager sources;
  DiagnosticSink sink;
  ParseOptions options;
  const int id = sources.add("u.scene",
                             "global_settings { subsurface { } }\n"
                             "#declare T = height_field { function 8, 8 { pigment { pavement } } }\n"
                             "#for (I, 1, 50) object { T } sphere { 0, 1 pigment { tiling 27 } } #end\n"
                             "sphere { 0, 1 texture { pavement pigment { color rgb 1 } } }\n");
  Parser parser(sources, sink, options, "");
  CHECK_FALSE(parser.run(id).has_value());
  std::vector<std::string> features;
  for (const Diagnostic& d : sink.all()) {
    CHECK(d.severity == Severity::error);
    features.push_back(d.feature);
  }
  CHECK(features == std::vector<std::string>{"subsurface", "pigment function in a height_field function", "pattern tiling 27",
                                             "texture pattern pavement"});
}

TEST_CASE("unsupported features: listed apart from the error budget, real errors still reported", "[lang]") {
  // 30 unsupported features, more than the 20 errors that stop a parse, then a real error.
  std::string text;
  for (int i = 0; i < 30; i++) text += "height_field { function 8, 8 { pigment { pavement } } }\n";
  ParseResult r = parse_scene_text(text + "sphere { 0, Missing }\n", "b.scene", ParseOptions{});
  CHECK(r.error_count == 31);
  CHECK(r.diagnostics.find("b.scene:31:13: error: undeclared identifier 'Missing'") != std::string::npos);
  CHECK(r.diagnostics.find("too many errors") == std::string::npos);
  // Past 100 of them the rest are not listed, and a real error after them still is.
  text.clear();
  for (int i = 0; i < 150; i++) text += "height_field { function 8, 8 { pigment { pavement } } }\n";
  r = parse_scene_text(text + "sphere { 0, Missing }\n", "c.scene", ParseOptions{});
  CHECK(r.error_count == 101);
  CHECK(r.diagnostics.find("too many unsupported features; the others are not listed") != std::string::npos);
  CHECK(r.diagnostics.find("c.scene:151:13: error: undeclared identifier 'Missing'") != std::string::npos);
}

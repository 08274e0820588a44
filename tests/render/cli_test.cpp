// The command line as a user meets it: exit codes, messages, and files left behind.
#include "render/json.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

struct Run {
  int code = -1;
  std::string output;  // stdout and stderr together, or stdout alone
};

// Runs the solidray binary with the arguments (a shell-quoted string); `stdout_only` drops stderr.
Run run(const std::string& args, bool stdout_only = false) {
  const std::string command = std::string("'") + SOLIDRAY_BINARY + "' " + args + (stdout_only ? " 2>/dev/null" : " 2>&1");
  Run r;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe);
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) r.output.append(buffer, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("solidray_cli_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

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

TEST_CASE("cli: unknown options and bad values get one line and the usage, exit 2", "[render][cli]") {
  const Run unknown = run("render x.scene --frobnicate");
  CHECK(unknown.code == 2);
  CHECK(unknown.output.find("unknown option '--frobnicate'") != std::string::npos);
  CHECK(unknown.output.find("usage:") != std::string::npos);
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

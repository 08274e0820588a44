// The files a scene writes ('#fopen ... write', '#write') as `solidray render` puts them on disk:
// whole after a parse without errors, absent after an error or a signal, never a temporary left.
#include "tests/run_command.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using solidray::test::run_shell;
using solidray::test::run_solidray;
using solidray::test::scratch_dir;

namespace {

constexpr const char* kPicture =
    "camera { location -3 * z look_at 0 } light_source { <1, 1, -1> * 10 rgb 1 } sphere { 0, 1 pigment { rgb 1 } }\n";

std::string file_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The names in `dir` other than `keep` (leftover temporary files show up here).
std::vector<std::string> other_files(const fs::path& dir, std::initializer_list<std::string> keep) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(e.path(), dir).string();
    if (std::find(keep.begin(), keep.end(), name) == keep.end()) names.push_back(name);
  }
  return names;
}

}  // namespace

TEST_CASE("render writes the scene's files in the current and output folders after the parse", "[render]") {
  const fs::path dir = scratch_dir("scene_files", "written");
  fs::create_directories(dir / "out");
  std::ofstream(dir / "w.pov") << "#fopen A \"here.txt\" write\n#write (A, \"one \", 1/4, \"\\n\")\n#fclose A\n"
                                  "#fopen B \"out/there.txt\" write\n#write (B, <1, 2, 3>)\n#fclose B\n"
                               << kPicture;
  const auto r = run_shell("cd '" + dir.string() + "' && '" + SOLIDRAY_BINARY + "' render w.pov --width 8 --height 8 -o out/w.png");
  INFO(r.output);
  CHECK(r.code == 0);
  CHECK(file_text(dir / "here.txt") == "one 0.25\n");
  CHECK(file_text(dir / "out" / "there.txt") == "<1,2,3> ");
  CHECK(other_files(dir, {"w.pov", "here.txt", "out", "out/there.txt", "out/w.png"}).empty());
}

TEST_CASE("a scene's files are written in the output folder from elsewhere, refused outside it", "[render]") {
  const fs::path dir = scratch_dir("scene_files", "outside");
  fs::create_directories(dir / "out");
  fs::create_directories(dir / "run");
  std::ofstream(dir / "ok.pov") << "#fopen A \"" << (dir / "out" / "x.txt").string() << "\" write\n#fclose A\n" << kPicture;
  std::ofstream(dir / "bad.pov") << "#fopen A \"" << (dir / "y.txt").string() << "\" write\n#fclose A\n" << kPicture;
  const std::string run = "cd '" + (dir / "run").string() + "' && '" + SOLIDRAY_BINARY + "' render ";
  const auto ok = run_shell(run + "../ok.pov --width 8 --height 8 -o ../out/ok.png");
  INFO(ok.output);
  CHECK(ok.code == 0);
  CHECK(fs::exists(dir / "out" / "x.txt"));
  const auto bad = run_shell(run + "../bad.pov --width 8 --height 8 -o ../out/bad.png");
  INFO(bad.output);
  CHECK(bad.code == 1);
  CHECK(bad.output.find("bad.pov:1:10: error: '#fopen' may not write '" + (dir / "y.txt").string() + "'") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(dir / "y.txt"));
  CHECK_FALSE(fs::exists(dir / "out" / "bad.png"));
}

TEST_CASE("an error or a signal during the parse leaves no written file and no temporary", "[render]") {
  const fs::path dir = scratch_dir("scene_files", "nothing");
  std::ofstream(dir / "error.pov") << "#fopen A \"a.txt\" write\n#write (A, \"x\")\n#fclose A\nsphere { 0, Undeclared }\n"
                                   << kPicture;
  // Writes, then loops long enough to be stopped in the middle of the parse.
  std::ofstream(dir / "slow.pov") << "#fopen B \"b.txt\" write\n#write (B, \"x\")\n#fclose B\n"
                                     "#declare I = 0; #while (I < 19000000) #declare I = I + 1; #end\n"
                                  << kPicture;
  const std::string run = "cd '" + dir.string() + "' && ";
  const auto error = run_shell(run + "'" + SOLIDRAY_BINARY + "' render error.pov --width 8 --height 8 -o e.png");
  INFO(error.output);
  CHECK(error.code == 1);
  const auto killed = run_shell(run + "timeout -s TERM 1 '" + SOLIDRAY_BINARY + "' render slow.pov --width 8 --height 8 -o s.png");
  INFO(killed.output);
  CHECK(killed.code == 124);  // timeout's code: the process was stopped, not finished
  CHECK(other_files(dir, {"error.pov", "slow.pov"}).empty());
}

// Rendering in pieces as a user does it: --region / --tile / +SR..., then merge, byte for byte
// the one-piece render; merge's refusals; frames from --frames.
#include "tests/run_command.h"

#include <catch2/catch.hpp>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

using solidray::test::Run;
using solidray::test::run_shell;
using solidray::test::run_solidray;

Run run(const std::string& args) { return run_solidray(args); }

fs::path scratch_dir(const std::string& name) { return solidray::test::scratch_dir("pieces", name); }

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// Edges everywhere (AA decisions cross tile borders), a jittered area light, a moving sphere.
const char* kScene =
    "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n"
    "camera { location <0,1,-4> look_at <0,0.5,0> right x*image_width/image_height }\n"
    "light_source { <3,5,-4>, 1 area_light <1,0,0>, <0,0,1>, 3, 3 jitter }\n"
    "plane { y, 0 pigment { checker rgb 1 rgb 0.2 scale 0.37 } }\n"
    "sphere { <-1 + 2*clock, 0.6, 0>, 0.6 pigment { rgb <1,0.4,0.2> } finish { phong 0.6 } }\n";

const char* kSize = " --width 97 --height 61 --quiet";

}  // namespace

TEST_CASE("pieces: tiles merge into the one-piece render byte for byte, with and without AA", "[render][pieces]") {
  const fs::path dir = scratch_dir("tiles");
  std::ofstream(dir / "s.pov") << kScene;
  const std::vector<std::string> settings = {"--no-aa", "--aa 0.3", "--aa 0.1 --jitter 1", "--aa 0.2 --aa-method 2",
                                             "--aa 0.1 --aa-method 2 --jitter 1", "--spp 4"};
  for (const std::string& set : settings) {
    INFO(set);
    const std::string base = q(dir / "s.pov") + kSize + " " + set;
    REQUIRE(run("render " + base + " -o " + q(dir / "whole.png")).code == 0);
    std::string parts;
    for (int i = 0; i < 5; i++) {
      const fs::path part = dir / ("t" + std::to_string(i) + ".png");
      REQUIRE(run("render " + base + " --tile " + std::to_string(i) + "/5 -o " + q(part)).code == 0);
      parts += " " + q(part);
    }
    const Run merged = run("merge" + parts + " -o " + q(dir / "merged.png"));
    REQUIRE(merged.code == 0);
    CHECK(slurp(dir / "merged.png") == slurp(dir / "whole.png"));
  }
}

TEST_CASE("pieces: --region and POV-Ray's +SC +EC +SR +ER pieces merge too, and EXR pieces as EXR", "[render][pieces]") {
  const fs::path dir = scratch_dir("regions");
  std::ofstream(dir / "s.pov") << kScene;
  const std::string base = q(dir / "s.pov") + kSize + " --aa 0.3";
  for (const char* ext : {".png", ".exr"}) {
    INFO(ext);
    const std::string e = ext;
    REQUIRE(run("render " + base + " -o " + q(dir / ("whole" + e))).code == 0);
    // Columns 1..40 and 41..97 of rows 1..30 (1-based inclusive), then the rows below as a region.
    REQUIRE(run("render " + base + " +SC1 +EC40 +SR1 +ER30 -o " + q(dir / ("a" + e))).code == 0);
    REQUIRE(run("render " + base + " +SC41 +EC1.0 +SR1 +ER30 -o " + q(dir / ("b" + e))).code == 0);
    REQUIRE(run("render " + base + " --region 0,30,97,61 -o " + q(dir / ("c" + e))).code == 0);
    const Run merged = run("merge " + q(dir / ("a" + e)) + " " + q(dir / ("b" + e)) + " " + q(dir / ("c" + e)) +
                           " -o " + q(dir / ("merged" + e)));
    REQUIRE(merged.code == 0);
    CHECK(slurp(dir / ("merged" + e)) == slurp(dir / ("whole" + e)));
  }
}

TEST_CASE("pieces: merge refuses gaps, overlaps and pieces of other renders, naming them, exit 1", "[render][pieces]") {
  const fs::path dir = scratch_dir("refuse");
  std::ofstream(dir / "s.pov") << kScene;
  const std::string base = q(dir / "s.pov") + kSize;
  for (int i = 0; i < 4; i++)
    REQUIRE(run("render " + base + " --tile " + std::to_string(i) + "/4 -o " + q(dir / ("t" + std::to_string(i) + ".png")))
                .code == 0);
  REQUIRE(run("render " + base + " --region 40,0,97,30 -o " + q(dir / "wide.png")).code == 0);
  REQUIRE(run("render " + base + " --clock 0.5 --tile 3/4 -o " + q(dir / "other.png")).code == 0);
  REQUIRE(run("render " + base + " -o " + q(dir / "whole.png")).code == 0);
  const std::string t0 = q(dir / "t0.png"), t1 = q(dir / "t1.png"), t2 = q(dir / "t2.png");
  const fs::path out = dir / "out.png";

  const Run gap = run("merge " + t0 + " " + t1 + " " + t2 + " -o " + q(out));
  CHECK(gap.code == 1);
  CHECK(gap.output.find("uncovered (x0,y0,x1,y1): 48,30,97,61") != std::string::npos);
  const Run twice = run("merge " + t0 + " " + t1 + " " + t2 + " " + q(dir / "t3.png") + " " + q(dir / "wide.png") +
                        " -o " + q(out));
  CHECK(twice.code == 1);
  CHECK(twice.output.find("the parts overlap at 40,0,97,30") != std::string::npos);
  const Run other = run("merge " + t0 + " " + t1 + " " + t2 + " " + q(dir / "other.png") + " -o " + q(out));
  CHECK(other.code == 1);
  CHECK(other.output.find("different scenes or settings") != std::string::npos);
  const Run whole = run("merge " + q(dir / "whole.png") + " -o " + q(out));
  CHECK(whole.code == 1);
  CHECK(whole.output.find("is not a partial image") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  // The four tiles do merge.
  CHECK(run("merge " + t0 + " " + t1 + " " + t2 + " " + q(dir / "t3.png") + " -o " + q(out)).code == 0);
  CHECK(slurp(out) == slurp(dir / "whole.png"));
}

TEST_CASE("pieces: bad regions and tiles are command-line errors, exit 2", "[render][pieces]") {
  const fs::path dir = scratch_dir("bad");
  std::ofstream(dir / "s.pov") << kScene;
  const std::string base = "render " + q(dir / "s.pov") + kSize + " -o " + q(dir / "x.png");
  CHECK(run(base + " --region 0,0,98,10").output.find("not inside the 97x61 picture") != std::string::npos);
  CHECK(run(base + " --tile 4/4").output.find("numbered 0 to 3") != std::string::npos);
  CHECK(run(base + " --tile 0/4 --region 0,0,5,5").code == 2);
  CHECK(run(base + " +SR70").code == 2);
  CHECK(run("render " + q(dir / "s.pov") + kSize + " --tile 0/4 -o " + q(dir / "x.jpg")).code == 2);
  const Run reserved = run(base + " -D clock=3");
  CHECK(reserved.code == 2);
  CHECK(reserved.output.find("'clock' is a reserved word") != std::string::npos);
}

TEST_CASE("pieces: a render killed before it finishes leaves no piece", "[render][pieces]") {
  const fs::path dir = scratch_dir("killed");
  std::ofstream(dir / "s.pov") << kScene;
  const fs::path part = dir / "t0.png";
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    execl(SOLIDRAY_BINARY, SOLIDRAY_BINARY, "render", (dir / "s.pov").c_str(), "--width", "1600", "--height", "1200",
          "--aa", "0.0", "--threads", "1", "--quiet", "--tile", "0/2", "-o", part.c_str(), (char*)nullptr);
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  CHECK_FALSE(fs::exists(part));
}

TEST_CASE("pieces: --frames renders every frame under POV-Ray's names, each parsed with its clock", "[render][pieces]") {
  const fs::path dir = scratch_dir("frames");
  std::ofstream(dir / "s.pov") << kScene;
  const Run r = run("render " + q(dir / "s.pov") + kSize + " --frames 1:10 --subset 9:10 -o " + q(dir / "f.png"));
  REQUIRE(r.code == 0);
  CHECK(fs::exists(dir / "f09.png"));
  CHECK(fs::exists(dir / "f10.png"));
  CHECK_FALSE(fs::exists(dir / "f08.png"));
  // Frame 10 is clock 1: the same picture as --clock 1.
  REQUIRE(run("render " + q(dir / "s.pov") + kSize + " --clock 1 -o " + q(dir / "c1.png")).code == 0);
  CHECK(slurp(dir / "f10.png") == slurp(dir / "c1.png"));
  CHECK(slurp(dir / "f09.png") != slurp(dir / "f10.png"));
}

TEST_CASE("pieces: slurm without --submit writes the scripts and prints the sbatch commands", "[render][pieces]") {
  const fs::path dir = scratch_dir("slurm_dry");
  std::ofstream(dir / "s.pov") << kScene;
  const std::string base = "slurm " + q(dir / "s.pov") + " --width 97 --height 61 --out " + q(dir / "out");
  const Run dry = run(base + " --tiles 4 --frames 1:10 --subset 2:4");
  REQUIRE(dry.code == 0);
  CHECK(dry.output.find("12 pieces to render (4 tiles x 3 frames)") != std::string::npos);
  CHECK(dry.output.find("sbatch --parsable --array=0-11") != std::string::npos);
  CHECK(dry.output.find("--dependency=afterok") != std::string::npos);
  const std::string render = slurp(dir / "out" / "slurm" / "render.sbatch");
  CHECK(render.find("frame=$(( 2 + piece / tiles ))") != std::string::npos);
  CHECK(render.find("--subset \"$frame:$frame\" --tile \"$tile/$tiles\"") != std::string::npos);
  CHECK(render.find("'--subset'") == std::string::npos);  // the user's subset is not handed on
  const std::string merge = slurp(dir / "out" / "slurm" / "merge.sbatch");
  CHECK(merge.find("tile-3-of-4/s04.png' -o '" + (dir / "out" / "s04.png").string() + "'") != std::string::npos);
  CHECK(run(base + " --tiles 4 --wait").code == 2);
  CHECK(run(base + " --tile 0/4").code == 2);
  CHECK(run(base + " +SR10").code == 2);
  // More pieces than Slurm's default MaxArraySize: arrays of at most 1000 tasks, with offsets.
  const Run many = run(base + " --tiles 5500");
  CHECK(many.code == 0);
  CHECK(many.output.find("--array=0-999 ") != std::string::npos);
  CHECK(many.output.find("--array=0-499 '" + (dir / "out" / "slurm" / "render.sbatch").string() + "' 5000") !=
        std::string::npos);
  CHECK(run(base + " --tiles 6000").code == 2);  // more tiles than pixels
}

TEST_CASE("pieces: slurm --resume keeps finished pieces of the same render and redoes the rest", "[render][pieces]") {
  const fs::path dir = scratch_dir("slurm_resume");
  std::ofstream(dir / "s.pov") << kScene;
  const fs::path parts = dir / "out" / "parts";
  for (int i = 0; i < 3; i++) {
    const fs::path tile_dir = parts / ("tile-" + std::to_string(i) + "-of-4");
    fs::create_directories(tile_dir);
    // Tile 2 is of another render (another clock): it does not count as done.
    REQUIRE(run("render " + q(dir / "s.pov") + kSize + (i == 2 ? " --clock 0.3" : "") + " --tile " + std::to_string(i) +
                "/4 -o " + q(tile_dir / "s.png"))
                .code == 0);
  }
  const Run r = run("slurm " + q(dir / "s.pov") + " --width 97 --height 61 --tiles 4 --out " + q(dir / "out") + " --resume");
  REQUIRE(r.code == 0);
  CHECK(r.output.find("2 pieces to render") != std::string::npos);
  CHECK(r.output.find("--array=2-3 ") != std::string::npos);
}

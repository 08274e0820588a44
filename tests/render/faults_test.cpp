// Faults that lose nothing: signals during the image write, pictures too large for memory, and
// running out of memory, as the solidray binary meets them.
#include "tests/run_command.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <spawn.h>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace fs = std::filesystem;

namespace {

using solidray::test::Run;
using solidray::test::run_shell;
using solidray::test::run_solidray;

std::string binary() { return std::string("'") + SOLIDRAY_BINARY + "'"; }

fs::path scratch_dir(const std::string& name) { return solidray::test::scratch_dir("faults", name); }

const char* kScene =
    "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\ncamera { location <0,0,-3> look_at 0 }\n"
    "light_source { <0,0,-3>, 1 }\nsphere { 0, 1 pigment { rgb 0.5 } }\n";

// Fine noise over the whole picture: cheap to trace, slow to compress, so the write takes a while.
const char* kNoisyScene =
    "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\ncamera { location <0,0,-3> look_at 0 }\n"
    "background { rgb 0 }\nplane { z, 0 pigment { bozo scale 0.0005 } finish { ambient 1 diffuse 0 } }\n";

// The names in `dir` other than `keep`.
std::vector<std::string> files_in(const fs::path& dir, const std::string& keep) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != keep) names.push_back(e.path().filename().string());
  return names;
}

}  // namespace

TEST_CASE("faults: SIGINT and SIGTERM during the image write leave neither the image nor a temporary file",
          "[render][faults]") {
  for (const int sig : {SIGINT, SIGTERM}) {
    INFO("signal " << sig);
    const fs::path dir = scratch_dir("signal" + std::to_string(sig));
    std::ofstream(dir / "noisy.pov") << kNoisyScene;
    const std::string scene = (dir / "noisy.pov").string(), out = (dir / "noisy.png").string();
    const char* argv[] = {SOLIDRAY_BINARY, "render", scene.c_str(), "-o", out.c_str(), "--width", "1600",
                          "--height", "1600", "--threads", "2", "--quiet", nullptr};
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    REQUIRE(posix_spawn(&pid, SOLIDRAY_BINARY, &actions, nullptr, const_cast<char**>(argv), environ) == 0);
    posix_spawn_file_actions_destroy(&actions);
    // The temporary file appears when the write begins; the signal comes while it is written.
    const std::string temp = ".noisy.tmp" + std::to_string(pid) + ".png";
    bool seen = false;
    int status = 0;
    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start < std::chrono::seconds(300)) {
      if (fs::exists(dir / temp)) {
        seen = true;
        kill(pid, sig);
        break;
      }
      if (waitpid(pid, &status, WNOHANG) == pid) break;
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    if (!seen) kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    REQUIRE(seen);  // otherwise the write was never caught in progress and nothing was tested
    CHECK(WIFSIGNALED(status));
    if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == sig);  // it still dies of the signal
    CHECK(files_in(dir, "noisy.pov").empty());
  }
}

TEST_CASE("faults: a picture whose buffers pass --max-memory is refused before rendering", "[render][faults]") {
  const fs::path dir = scratch_dir("size");
  std::ofstream(dir / "a.pov") << kScene;
  const std::string scene = (dir / "a.pov").string(), out = (dir / "a.png").string();
  const Run huge = run_shell(binary() + " render '" + scene + "' -o '" + out + "' --width 65536 --height 65536");
  CHECK(huge.code == 2);
  CHECK(huge.output.find("a 65536x65536 picture needs 98304 MB") != std::string::npos);
  CHECK(huge.output.find("limit of 8192 MB") != std::string::npos);
  const Run big = run_shell(binary() + " render '" + scene + "' -o '" + out + "' --width 30000 --height 30000 --aa 0.3");
  CHECK(big.code == 2);
  CHECK(big.output.find("30000x30000") != std::string::npos);
  const Run small_limit =
      run_shell(binary() + " render '" + scene + "' -o '" + out + "' --width 2000 --height 2000 --max-memory 64");
  CHECK(small_limit.code == 2);
  CHECK(small_limit.output.find("limit of 64 MB (--max-memory") != std::string::npos);
  CHECK(!fs::exists(out));
  const Run fits =
      run_shell(binary() + " render '" + scene + "' -o '" + out + "' --width 64 --height 48 --max-memory 64 --quiet");
  CHECK(fits.code == 0);
  CHECK(fs::exists(out));
}

TEST_CASE("faults: running out of memory is an error with exit 3, not an abort", "[render][faults]") {
  const fs::path dir = scratch_dir("oom");
  std::ofstream(dir / "a.pov") << kScene;
  // A limit on the address space makes the picture's allocation fail (the check is lifted).
  const Run r = run_shell("ulimit -v 1000000; " + binary() + " render '" + (dir / "a.pov").string() + "' -o '" +
                          (dir / "a.png").string() + "' --width 20000 --height 20000 --max-memory 100000 --threads 1");
  CHECK(r.code == 3);
  CHECK(r.output.find("out of memory") != std::string::npos);
}

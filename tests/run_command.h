// Running commands from tests: a shell line's exit code and output, the solidray binary with
// arguments, and a fresh scratch folder per test.
#pragma once

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace solidray::test {

struct Run {
  int code = -1;       // the exit code, -1 when the command died of a signal
  std::string output;  // stdout and stderr together, or stdout alone
};

// Runs `command` (a shell line) and collects its exit code and output; `stdout_only` drops stderr.
inline Run run_shell(const std::string& command, bool stdout_only = false) {
  Run r;
  FILE* pipe = popen((command + (stdout_only ? " 2>/dev/null" : " 2>&1")).c_str(), "r");
  REQUIRE(pipe);
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) r.output.append(buffer, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Runs the solidray binary with the arguments (a shell-quoted string).
inline Run run_solidray(const std::string& args, bool stdout_only = false) {
  return run_shell(std::string("'") + SOLIDRAY_BINARY + "' " + args, stdout_only);
}

// An empty folder of the temporary directory, solidray_<prefix>_<name>.
inline std::filesystem::path scratch_dir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("solidray_" + prefix + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace solidray::test

// Child processes for comparisons: run a program with its output in a log file, in a folder,
// with a time limit.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace solidray {

// How a child process ended.
struct ChildResult {
  int exit_code = -1;  // -1 when it could not start, was killed by a signal or hit the limit
  int signal = 0;      // the signal that ended it, 0 if none
  bool timed_out = false;
  double seconds = 0.0;  // wall time
};

// Runs argv (argv[0] a path) in folder `cwd` (empty: this one) with stderr into `log` and stdout
// into `out` (empty: into `log` too); after `limit` seconds the child and everything it started are
// killed (no limit: infinity).
ChildResult run_child(const std::vector<std::string>& argv, const std::filesystem::path& cwd,
                      const std::filesystem::path& log, double limit, const std::filesystem::path& out = {});
// The full path of `name` in the folders of $PATH; "" when it is in none.
std::string find_on_path(const std::string& name);
// The whole content of a file (a child's log, an image to embed), byte for byte; "" when it
// cannot be read.
std::string read_file(const std::filesystem::path& path);
// A word quoted for a POSIX shell: in single quotes, each ' written as '\''.
std::string shell_quote(const std::string& word);

}  // namespace solidray

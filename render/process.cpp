#include "render/process.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace solidray {
namespace fs = std::filesystem;

ChildResult run_child(const std::vector<std::string>& argv, const fs::path& cwd, const fs::path& log, double limit,
                      const fs::path& out) {
  ChildResult result;
  const auto start = std::chrono::steady_clock::now();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return result;
  if (pid == 0) {
    setpgid(0, 0);  // its own group, so that a timeout also ends the povray it started
    // A child started by a child (the povray of a corpus scene's compare) is in a group of its
    // own too, which the timeout's kill does not reach: it dies with its parent instead.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before the line above
    FILE* err_file = std::fopen(log.c_str(), "w");
    if (err_file) dup2(fileno(err_file), 2);
    FILE* out_file = out.empty() ? nullptr : std::fopen(out.c_str(), "w");
    if (!out_file) out_file = err_file;  // never the parent's stdout
    if (out_file) dup2(fileno(out_file), 1);
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) _exit(127);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  // Without a real limit, wait without polling, so that the measured time is exact.
  const bool poll = limit < 1e8;
  while (true) {
    const pid_t done = waitpid(pid, &status, poll ? WNOHANG : 0);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (done == pid) break;
    if (done < 0) return result;  // lost the child: no status to report
    if (result.seconds > limit) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      result.timed_out = true;
      return result;
    }
    usleep(20000);
  }
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir) / name;
    if (!dir.empty() && access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string shell_quote(const std::string& word) {
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace solidray

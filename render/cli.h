// The solidray command line: render, check, compare, merge, slurm.
#pragma once

namespace solidray {

// Exit codes of the command line.
enum ExitCode : int {
  kExitOk = 0,
  kExitSceneError = 1,
  kExitUsage = 2,
  kExitIoError = 3,
  kExitImagesDiffer = 4,
  kExitJobsFailed = 5,
};

// Runs the command line and returns the process exit code.
int run_cli(int argc, char** argv);

}  // namespace solidray

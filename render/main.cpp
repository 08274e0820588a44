#include "render/cli.h"

#include <cstdio>
#include <new>

int main(int argc, char** argv) {
  // Running out of memory is reported like any other failure, never an abort; the limits
  // (--max-memory) are meant to refuse such work before it starts.
  try {
    return solidray::run_cli(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fputs("solidray: error: out of memory (the scene or the picture needs more than this machine "
               "gives; see --max-memory)\n", stderr);
    return solidray::kExitIoError;
  }
}

// Tests whose oracle lies outside the repository (`povray`, POV-Ray's include files) and that cannot
// test anything without it. They end as skipped, never as passed: Catch2 2 has no SKIP, so they
// print kSkipMarker, which CTest's SKIP_REGULAR_EXPRESSION turns into "skipped" (tests/CMakeLists.txt),
// and `tools/dev test` (the CI) fails on any skipped test.
#pragma once

#include <catch2/catch.hpp>
#include <cstdlib>

namespace solidray::test {

// The text CTest looks for in a test's output to report it as skipped.
constexpr const char* kSkipMarker = "SOLIDRAY-SKIP:";

// True when `povray` is on PATH.
inline bool have_povray() { return std::system("command -v povray >/dev/null 2>&1") == 0; }

}  // namespace solidray::test

// Ends the test case as skipped, saying why, when `condition` holds.
#define SOLIDRAY_SKIP_IF(condition, why)                 \
  do {                                                   \
    if (condition) {                                     \
      WARN(::solidray::test::kSkipMarker << " " << why); \
      return;                                            \
    }                                                    \
  } while (0)

// Probe scenes: povray runs a scene whose #debug lines print values, and a test compares them
// line by line with what solidray prints for the same scene.
#pragma once

#include "tests/run_command.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace solidray::test {

// What povray prints (stdout and stderr) for `scene`, written to `path` first, at 2×2 pixels.
inline std::string run_povray_probe(const std::string& scene, const std::string& path) {
  std::ofstream(path) << scene;
  return run_shell("povray +I" + path + " +O/dev/null +W2 +H2 -D -GR -GS -GW").output;
}

// The words of a probe line, "," separating numbers too.
inline std::vector<std::string> probe_words(std::string line) {
  for (char& c : line)
    if (c == ',') c = ' ';
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// True when two probe lines say the same: the same words, numbers within abs + rel·|b|.
inline bool same_probe_line(const std::string& a, const std::string& b, double abs, double rel) {
  const std::vector<std::string> wa = probe_words(a), wb = probe_words(b);
  if (wa.size() != wb.size()) return false;
  for (size_t i = 0; i < wa.size(); i++) {
    char* end_a = nullptr;
    char* end_b = nullptr;
    const double x = std::strtod(wa[i].c_str(), &end_a), y = std::strtod(wb[i].c_str(), &end_b);
    const bool numbers = *end_a == 0 && *end_b == 0 && !wa[i].empty() && !wb[i].empty();
    if (numbers ? std::abs(x - y) > abs + rel * std::abs(y) : wa[i] != wb[i]) return false;
  }
  return true;
}

}  // namespace solidray::test

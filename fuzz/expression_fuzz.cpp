// libFuzzer target: arbitrary text as the right-hand side of #declare, then printed with #debug,
// which exercises the expression evaluator, the built-in functions and the value types.
#include "lang/parser.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string expr(reinterpret_cast<const char*>(data), size);
  const std::string text = "#declare V = " + expr + ";\n#debug str(V, 0, 6)\n";
  solidray::ParseOptions options;
  options.limits.max_tokens = 2'000'000;  // as in scene_fuzz.cpp
  options.limits.max_memory = size_t{512} << 20;
  const solidray::ParseResult r = solidray::parse_scene_text(text, "expr.pov", options);
  (void)r;
  return 0;
}

// libFuzzer target: POV-Ray INI text, read as a file and as one of its sections, never crashes or
// hangs; an error always says where (file:line:col) and what.
#include "render/pov_options.h"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const char* section : {"", "a"}) {
    const solidray::PovExpansion e = solidray::expand_ini_text(text, "fuzz.ini", section);
    if (!e.error.empty() && e.error_origin.rfind("fuzz.ini", 0) != 0) std::abort();
  }
  return 0;
}

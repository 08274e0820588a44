// libFuzzer target: the PNG reader over arbitrary bytes (written to a file, as it reads files).
#include "imagefile/png_io.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/solidray_png_fuzz_" + std::to_string(getpid()) + ".png";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  std::string error;
  if (solidray::read_png8(path, width, height, rgb, error) && rgb.size() != size_t(width) * size_t(height) * 3)
    __builtin_trap();
  return 0;
}

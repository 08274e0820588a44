// The OpenImageIO module (imagefile/oiio_module.cpp), loaded with dlopen on first use: linking
// OpenImageIO into the binary costs ~0.4 s at every start, and most renders write only PNG.
#pragma once

#include <string>

namespace solidray {

// The module's entry points; `error` says why it could not be loaded (the pointers are then null).
struct OiioModule {
  // 1 when OpenImageIO has a writer for the path's extension.
  int (*can_write)(const char* path) = nullptr;
  // Writes RGB pixels (float or uint8) with an optional placement; 1 on success.
  int (*write)(const char*, int, int, int, const void*, int, int, int, int, const char*, char*, int) = nullptr;
  // Reads RGB floats and the placement; the buffer is freed with free_pixels.
  int (*read)(const char*, int*, int*, float**, int*, int*, char*, int, char*, int) = nullptr;
  // Reads every channel as stored for a scene: size, channel count, alpha channel index (-1 none),
  // bits per sample (8, 16, 32 for integers; 0 for float formats) and floats in [0,1] for
  // integer formats; refuses images over max_pixels before reading them. 1 on success.
  int (*decode)(const char* path, long long max_pixels, int* width, int* height, int* channels, int* alpha,
                int* bits, float** pixels, char* error, int error_size) = nullptr;
  void (*free_pixels)(float*) = nullptr;
  std::string error;
};

// The module, loaded once ($SOLIDRAY_MODULE_DIR, beside the executable, or ../lib/solidray).
const OiioModule& oiio_module();

}  // namespace solidray

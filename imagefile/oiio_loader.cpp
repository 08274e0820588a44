#include "imagefile/oiio_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

namespace solidray {
namespace fs = std::filesystem;

constexpr const char* kModuleName = "libsolidray_oiio.so";

// Looks for the module in $SOLIDRAY_MODULE_DIR when it is set (the tests, which are not beside
// it), beside the executable (the build folder), then in ../lib/solidray (an install). No build
// folder is compiled in, so a copy or an install works anywhere.
const OiioModule& oiio_module() {
  static OiioModule module;
  static std::once_flag once;
  std::call_once(once, [] {
    std::vector<fs::path> candidates;
    if (const char* dir = std::getenv("SOLIDRAY_MODULE_DIR"); dir && *dir) candidates.push_back(fs::path(dir) / kModuleName);
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      candidates.push_back(exe.parent_path() / kModuleName);
      candidates.push_back(exe.parent_path().parent_path() / "lib" / "solidray" / kModuleName);
    }
    void* handle = nullptr;
    for (const fs::path& candidate : candidates)
      if ((handle = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL))) break;
    if (!handle) {
      module.error = "formats other than PNG need the OpenImageIO module " + std::string(kModuleName) + ", which is in none of";
      for (size_t i = 0; i < candidates.size(); i++) module.error += (i ? ", " : " ") + candidates[i].parent_path().string();
      module.error += " (build it, or install solidray with cmake --install)";
      return;
    }
    module.can_write = reinterpret_cast<int (*)(const char*)>(dlsym(handle, "solidray_oiio_can_write"));
    module.write = reinterpret_cast<decltype(module.write)>(dlsym(handle, "solidray_oiio_write"));
    module.read = reinterpret_cast<decltype(module.read)>(dlsym(handle, "solidray_oiio_read"));
    module.decode = reinterpret_cast<decltype(module.decode)>(dlsym(handle, "solidray_oiio_decode"));
    module.free_pixels = reinterpret_cast<void (*)(float*)>(dlsym(handle, "solidray_oiio_free"));
    if (!module.can_write || !module.write || !module.read || !module.decode || !module.free_pixels)
      module.error = "libsolidray_oiio.so lacks its entry points";
  });
  return module;
}

}  // namespace solidray

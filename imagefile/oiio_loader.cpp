#include "imagefile/oiio_loader.h"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <vector>

namespace solidray {
namespace fs = std::filesystem;

const OiioModule& oiio_module() {
  static OiioModule module;
  static std::once_flag once;
  std::call_once(once, [] {
    std::vector<fs::path> candidates;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back(exe.parent_path() / "libsolidray_oiio.so");
    candidates.push_back(fs::path(SOLIDRAY_MODULE_DIR) / "libsolidray_oiio.so");
    void* handle = nullptr;
    for (const fs::path& candidate : candidates)
      if ((handle = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL))) break;
    if (!handle) {
      module.error = "the OpenImageIO module libsolidray_oiio.so was not found beside the solidray binary";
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

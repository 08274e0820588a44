#include "render/image_io.h"

#include "render/png_io.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <mutex>

namespace solidray {
namespace fs = std::filesystem;

namespace {

bool is_float_format(const std::string& ext) { return ext == ".exr" || ext == ".hdr" || ext == ".pfm"; }

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// The OpenImageIO module's entry points (render/oiio_module.cpp), loaded on first use.
struct OiioModule {
  int (*can_write)(const char*) = nullptr;
  int (*write)(const char*, int, int, int, const void*, char*, int) = nullptr;
  int (*read)(const char*, int*, int*, float**, char*, int) = nullptr;
  void (*free_pixels)(float*) = nullptr;
  std::string error;  // why it could not be loaded
};

// Looks for the module beside the executable, then in the build folder it was built in.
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
    module.write = reinterpret_cast<int (*)(const char*, int, int, int, const void*, char*, int)>(
        dlsym(handle, "solidray_oiio_write"));
    module.read = reinterpret_cast<int (*)(const char*, int*, int*, float**, char*, int)>(
        dlsym(handle, "solidray_oiio_read"));
    module.free_pixels = reinterpret_cast<void (*)(float*)>(dlsym(handle, "solidray_oiio_free"));
    if (!module.can_write || !module.write || !module.read || !module.free_pixels)
      module.error = "libsolidray_oiio.so lacks its entry points";
  });
  return module;
}

// Writes the image to exactly this path in the format of `ext`; returns an error or "".
std::string write_direct(const Image& image, const std::string& path, const std::string& ext) {
  if (is_float_format(ext)) {
    const OiioModule& oiio = oiio_module();
    if (!oiio.error.empty()) return oiio.error;
    char error[512] = "";
    return oiio.write(path.c_str(), image.width, image.height, 1, image.pixels.data(), error, sizeof error) ? ""
                                                                                                        : error;
  }
  std::vector<uint8_t> bytes(image.pixels.size() * 3);
  for (size_t i = 0; i < image.pixels.size(); i++)
    for (int c = 0; c < 3; c++) bytes[i * 3 + c] = encode_srgb8(image.pixels[i][c]);
  if (ext == ".png") return write_png8(path, image.width, image.height, bytes);
  const OiioModule& oiio = oiio_module();
  if (!oiio.error.empty()) return oiio.error;
  char error[512] = "";
  return oiio.write(path.c_str(), image.width, image.height, 0, bytes.data(), error, sizeof error) ? "" : error;
}

}  // namespace

bool is_writable_format(const std::string& path) {
  if (lower_extension(path) == ".png") return true;
  const OiioModule& oiio = oiio_module();
  return oiio.error.empty() && oiio.can_write(path.c_str());
}

std::string write_image(const Image& image, const std::string& path) {
  const std::string ext = lower_extension(path);
  const fs::path target(path);
  // Same folder (so that rename is atomic), same extension (the writer picks the format by it).
  std::string temp_name = ".";
  temp_name += target.stem().string();
  temp_name += ".tmp";
  temp_name += std::to_string(getpid());
  temp_name += ext;
  const fs::path temp = target.parent_path() / temp_name;
  std::string error = write_direct(image, temp.string(), ext);
  std::error_code ec;
  if (error.empty()) {
    fs::rename(temp, target, ec);
    if (!ec) return "";
    error = ec.message();
  }
  fs::remove(temp, ec);
  return "cannot write '" + path + "': " + error;
}

std::optional<Image> read_image(const std::string& path, std::string& error) {
  if (lower_extension(path) == ".png") {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;
    if (!read_png8(path, width, height, rgb, error)) return std::nullopt;
    Image image = make_image(width, height);
    for (size_t i = 0; i < image.pixels.size(); i++)
      for (int c = 0; c < 3; c++) image.pixels[i][c] = rgb[i * 3 + c] / 255.0f;
    return image;
  }
  const OiioModule& oiio = oiio_module();
  if (!oiio.error.empty()) {
    error = oiio.error;
    return std::nullopt;
  }
  int width = 0, height = 0;
  float* pixels = nullptr;
  char message[512] = "";
  if (!oiio.read(path.c_str(), &width, &height, &pixels, message, sizeof message)) {
    error = "cannot read '" + path + "': " + message;
    return std::nullopt;
  }
  Image image = make_image(width, height);
  std::copy(pixels, pixels + size_t(width) * height * 3, &image.pixels[0].r);
  oiio.free_pixels(pixels);
  return image;
}

}  // namespace solidray

#include "render/image_io.h"

#include "imagefile/oiio_loader.h"
#include "imagefile/png_io.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>

namespace solidray {
namespace fs = std::filesystem;

namespace {

bool is_float_format(const std::string& ext) { return ext == ".exr" || ext == ".hdr" || ext == ".pfm"; }

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

constexpr const char* kPartKey = "solidray:part";

// Writes pixels to exactly this path: PNG through libpng, the rest through OpenImageIO; a
// placement goes into the file as its text chunk or data window. Returns an error or "".
std::string write_pixels(const std::string& path, const std::string& ext, int width, int height,
                         const std::vector<uint8_t>* bytes, const float* floats,
                         const ImagePlacement* placement) {
  if (bytes && ext == ".png") {
    PngText text;
    if (placement) text.emplace_back(kPartKey, placement->part);
    return write_png8(path, width, height, *bytes, text);
  }
  const bool is_float = !bytes;
  const void* pixels = bytes ? static_cast<const void*>(bytes->data()) : static_cast<const void*>(floats);
  const OiioModule& oiio = oiio_module();
  if (!oiio.error.empty()) return oiio.error;
  char error[512] = "";
  const ImagePlacement none;
  const ImagePlacement& p = placement ? *placement : none;
  return oiio.write(path.c_str(), width, height, is_float ? 1 : 0, pixels, p.x, p.y, p.full_width, p.full_height,
                    p.part.c_str(), error, sizeof error)
             ? ""
             : error;
}

// The temporary file being written, for the handler of SIGINT and SIGTERM. A signal handler may
// only call async-signal-safe functions and read what is already in memory, so the name sits in
// a static buffer (the one mutable global of the program, for that reason). Writes happen on the
// main thread, one at a time.
char g_temp_path[4096];
volatile sig_atomic_t g_temp_active = 0;

void remove_temp_and_die(int sig) {
  if (g_temp_active) unlink(g_temp_path);
  // Die of the same signal, as if it had not been caught (the shell sees the usual status).
  signal(sig, SIG_DFL);
  raise(sig);
}

// While alive, SIGINT and SIGTERM remove the temporary file `temp` before the process ends; the
// handlers in force before come back afterwards. (SIGKILL cannot be caught: it leaves the
// temporary file, never a partial output.)
class TempFileGuard {
 public:
  explicit TempFileGuard(const std::string& temp) {
    if (temp.size() >= sizeof g_temp_path) return;  // too long to remember: left as before
    std::memcpy(g_temp_path, temp.c_str(), temp.size() + 1);
    g_temp_active = 1;
    struct sigaction action {};
    action.sa_handler = remove_temp_and_die;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
    installed_ = true;
  }
  ~TempFileGuard() {
    if (!installed_) return;
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    g_temp_active = 0;
  }
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
  bool installed_ = false;
};

// Runs write(temp) on a temporary name beside `path` and renames it to `path`: the rename is
// atomic, so readers (and a merge) see the whole file or none, even if this process is killed;
// SIGINT and SIGTERM during the write also remove the temporary file.
template <typename Write>
std::string write_atomically(const std::string& path, Write write) {
  const std::string ext = lower_extension(path);
  const fs::path target(path);
  // Same folder (so that rename is atomic), same extension (the writer picks the format by it).
  std::string temp_name = ".";
  temp_name += target.stem().string();
  temp_name += ".tmp";
  temp_name += std::to_string(getpid());
  temp_name += ext;
  const fs::path temp = target.parent_path() / temp_name;
  const TempFileGuard guard(temp.string());
  std::string error = write(temp.string(), ext);
  std::error_code ec;
  if (error.empty()) {
    fs::rename(temp, target, ec);
    if (!ec) return "";
    error = ec.message();
  }
  fs::remove(temp, ec);
  return "cannot write '" + path + "': " + error;
}

}  // namespace

std::string write_file_atomically(const std::string& path, const std::string& bytes) {
  return write_atomically(path, [&](const std::string& temp, const std::string&) -> std::string {
    std::FILE* out = std::fopen(temp.c_str(), "wb");
    if (!out) return std::strerror(errno);
    const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), out) == bytes.size();
    const int write_errno = errno;
    if (std::fclose(out) != 0 || !wrote) return std::strerror(wrote ? errno : write_errno);
    return "";
  });
}

std::string image_module_error() { return oiio_module().error; }

bool is_writable_format(const std::string& path) {
  if (lower_extension(path) == ".png") return true;
  const OiioModule& oiio = oiio_module();
  return oiio.error.empty() && oiio.can_write(path.c_str());
}

bool is_part_format(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".png" || ext == ".exr";
}

// The PNG file values of an image with alpha or 16 bits per colour: POV-Ray's sRGB encoding of the
// (not premultiplied) colour, the alpha value linear, floor(a * max + 0.5); 16-bit values big-endian.
std::vector<uint8_t> png_values(const Image& image, const OutputOptions& output) {
  const int channels = output.alpha ? 4 : 3;
  const size_t size = output.bits == 16 ? 2 : 1;
  std::vector<uint8_t> data(image.pixels.size() * channels * size);
  auto put = [&](size_t at, unsigned value) {
    if (size == 2) {
      data[at * 2] = uint8_t(value >> 8);
      data[at * 2 + 1] = uint8_t(value & 255);
    } else {
      data[at] = uint8_t(value);
    }
  };
  const double max_value = output.bits == 16 ? 65535.0 : 255.0;
  for (size_t i = 0; i < image.pixels.size(); i++) {
    for (int c = 0; c < 3; c++) {
      const double v = image.pixels[i][c];
      put(i * channels + c, output.bits == 16 ? encode_srgb16(v) : encode_srgb8(v));
    }
    if (output.alpha) {
      const double a = image.alpha.empty() ? 1.0 : std::clamp(double(image.alpha[i]), 0.0, 1.0);
      put(i * channels + 3, unsigned(std::floor(a * max_value + 0.5)));
    }
  }
  return data;
}

std::string write_image(const Image& image, const std::string& path, const ImagePlacement* placement,
                        const OutputOptions& output) {
  return write_atomically(path, [&](const std::string& temp, const std::string& ext) -> std::string {
    if (placement && !is_part_format(path)) return "a partial image must be a .png or .exr file";
    if (output.alpha || output.bits == 16) {
      if (ext != ".png") return "alpha and 16 bits per colour are written to PNG files only";
      if (placement) return "a partial image is written without alpha, in 8 bits per colour";
      return write_png(temp, image.width, image.height, output.alpha ? 4 : 3, output.bits, png_values(image, output));
    }
    if (is_float_format(ext)) {
      return write_pixels(temp, ext, image.width, image.height, nullptr, &image.pixels[0].r, placement);
    }
    std::vector<uint8_t> bytes(image.pixels.size() * 3);
    for (size_t i = 0; i < image.pixels.size(); i++)
      for (int c = 0; c < 3; c++) bytes[i * 3 + c] = encode_srgb8(image.pixels[i][c]);
    return write_pixels(temp, ext, image.width, image.height, &bytes, nullptr, placement);
  });
}

std::string write_stored_image(const StoredImage& image, const std::string& path) {
  return write_atomically(path, [&](const std::string& temp, const std::string& ext) -> std::string {
    if (ext != (image.is_float ? ".exr" : ".png"))
      return std::string("merged ") + (image.is_float ? "EXR" : "PNG") + " parts must be written as a " +
             (image.is_float ? ".exr" : ".png") + " file";
    return write_pixels(temp, ext, image.width, image.height, image.is_float ? nullptr : &image.bytes,
                        image.is_float ? image.floats.data() : nullptr, image.placement ? &*image.placement : nullptr);
  });
}

// The placement text of a partial image (its full size and place come from the text, see merge.h).
std::optional<ImagePlacement> placement_from(const std::string& part, int x, int y) {
  if (part.empty()) return std::nullopt;
  ImagePlacement p;
  p.x = x;
  p.y = y;
  p.part = part;
  return p;
}

std::optional<StoredImage> read_stored_image(const std::string& path, std::string& error) {
  StoredImage image;
  const std::string ext = lower_extension(path);
  if (ext == ".png") {
    PngText text;
    if (!read_png8(path, image.width, image.height, image.bytes, error, &text)) return std::nullopt;
    for (const auto& [key, value] : text)
      if (key == kPartKey) image.placement = placement_from(value, -1, -1);
    return image;
  }
  if (ext != ".exr") {
    error = "cannot read '" + path + "' as a part: a partial image is a .png or .exr file";
    return std::nullopt;
  }
  const OiioModule& oiio = oiio_module();
  if (!oiio.error.empty()) {
    error = oiio.error;
    return std::nullopt;
  }
  float* pixels = nullptr;
  int x = 0, y = 0;
  char part[1024] = "", message[512] = "";
  if (!oiio.read(path.c_str(), &image.width, &image.height, &pixels, &x, &y, part, sizeof part, message,
                 sizeof message)) {
    error = "cannot read '" + path + "': " + message;
    return std::nullopt;
  }
  image.is_float = true;
  image.floats.assign(pixels, pixels + size_t(image.width) * image.height * 3);
  oiio.free_pixels(pixels);
  image.placement = placement_from(part, x, y);
  return image;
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
  int x = 0, y = 0;
  char part[8] = "", message[512] = "";
  if (!oiio.read(path.c_str(), &width, &height, &pixels, &x, &y, part, sizeof part, message, sizeof message)) {
    error = "cannot read '" + path + "': " + message;
    return std::nullopt;
  }
  Image image = make_image(width, height);
  std::copy(pixels, pixels + size_t(width) * height * 3, &image.pixels[0].r);
  oiio.free_pixels(pixels);
  return image;
}

}  // namespace solidray

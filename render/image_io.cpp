#include "render/image_io.h"

#include "imagefile/oiio_loader.h"
#include "imagefile/png_io.h"

#include <unistd.h>

#include <algorithm>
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

// Runs write(temp) on a temporary name beside `path` and renames it to `path`: the rename is
// atomic, so readers (and a merge) see the whole file or none, even if this process is killed.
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

bool is_writable_format(const std::string& path) {
  if (lower_extension(path) == ".png") return true;
  const OiioModule& oiio = oiio_module();
  return oiio.error.empty() && oiio.can_write(path.c_str());
}

bool is_part_format(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".png" || ext == ".exr";
}

std::string write_image(const Image& image, const std::string& path, const ImagePlacement* placement) {
  return write_atomically(path, [&](const std::string& temp, const std::string& ext) -> std::string {
    if (placement && !is_part_format(path)) return "a partial image must be a .png or .exr file";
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

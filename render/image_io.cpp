#include "render/image_io.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <filesystem>
#include <unistd.h>

namespace solidray {
namespace {

bool is_float_format(const std::string& ext) { return ext == ".exr" || ext == ".hdr" || ext == ".pfm"; }

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

bool is_writable_format(const std::string& path) {
  auto out = OIIO::ImageOutput::create(path);
  return bool(out);
}

std::string write_image(const Image& image, const std::string& path) {
  namespace fs = std::filesystem;
  const std::string ext = lower_extension(path);
  const fs::path target(path);
  // Same folder (so rename is atomic), same extension (OIIO picks the format from it).
  std::string temp_name = ".";
  temp_name += target.stem().string();
  temp_name += ".tmp";
  temp_name += std::to_string(getpid());
  temp_name += ext;
  const fs::path temp = target.parent_path() / temp_name;
  auto out = OIIO::ImageOutput::create(temp.string());
  if (!out) return "cannot write '" + path + "': unknown image format '" + ext + "'";

  const bool linear = is_float_format(ext);
  OIIO::ImageSpec spec(image.width, image.height, 3, linear ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", linear ? "linear" : "sRGB");
  spec.attribute("Software", "solidray");
  if (!out->open(temp.string(), spec)) return "cannot write '" + path + "': " + out->geterror();

  bool ok;
  if (linear) {
    ok = out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  } else {
    std::vector<uint8_t> bytes(image.pixels.size() * 3);
    for (size_t i = 0; i < image.pixels.size(); i++)
      for (int c = 0; c < 3; c++) bytes[i * 3 + c] = encode_srgb8(image.pixels[i][c]);
    ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
  }
  std::string error = ok ? "" : out->geterror();
  if (!out->close() && ok) {
    ok = false;
    error = out->geterror();
  }
  std::error_code ec;
  if (ok) {
    fs::rename(temp, target, ec);
    if (!ec) return "";
    error = ec.message();
  }
  fs::remove(temp, ec);
  return "cannot write '" + path + "': " + error;
}

std::optional<Image> read_image(const std::string& path, std::string& error) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    error = "cannot read '" + path + "': " + OIIO::geterror();
    return std::nullopt;
  }
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> data(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data())) {
    error = "cannot read '" + path + "': " + in->geterror();
    return std::nullopt;
  }
  Image image = make_image(spec.width, spec.height);
  for (size_t i = 0; i < image.pixels.size(); i++)
    for (int c = 0; c < 3; c++) image.pixels[i][c] = data[i * spec.nchannels + std::min(c, spec.nchannels - 1)];
  return image;
}

}  // namespace solidray

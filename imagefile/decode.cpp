#include "imagefile/decode.h"

#include "imagefile/oiio_loader.h"
#include "imagefile/png_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

namespace solidray {

namespace {

constexpr std::array<std::string_view, size_t(ImageFileType::count)> kKeywords = {
    "gif", "tga", "iff", "ppm", "pgm", "png", "jpeg", "tiff", "bmp", "exr", "hdr", "sys"};
static_assert(kKeywords.size() == size_t(ImageFileType::count), "one keyword per ImageFileType");

// A value's whole decoding: the file's curve, then into the working space (POV-Ray's
// TranscodingGammaCurve(working, file)); neutral when both are absent.
struct Transcode {
  std::optional<GammaCurve> file;
  std::optional<double> working;
  bool neutral() const { return (!file || (!file->srgb && file->power == 1.0)) && (!working || *working == 1.0); }
  float operator()(float v) const {
    if (file) v = decode_gamma(*file, v);
    if (working && *working != 1.0) v = std::pow(v, 1.0f / float(*working));
    return v;
  }
};

// The file gamma POV-Ray 3.7 assumes for a type when the file itself says nothing (png.cpp,
// jpeg.cpp, gif.cpp, targa.cpp: sRGB; ppm/pgm/tiff: none unless given; exr/hdr: linear unless
// overridden).
std::optional<GammaCurve> default_file_gamma(ImageFileType type, const ImageReadOptions& o) {
  switch (type) {
    case ImageFileType::png:
    case ImageFileType::jpeg:
    case ImageFileType::gif:
    case ImageFileType::tga:
    case ImageFileType::iff:
    case ImageFileType::bmp:
    case ImageFileType::sys:
      return o.default_gamma ? *o.default_gamma : GammaCurve{true, 1.0};
    case ImageFileType::ppm:
    case ImageFileType::pgm:
    case ImageFileType::tiff:
      return o.default_gamma;
    case ImageFileType::exr:
    case ImageFileType::hdr:
      return o.gamma_override ? o.default_gamma : std::nullopt;
    case ImageFileType::count:
      break;
  }
  return std::nullopt;
}

// Whether POV-Ray stores this type's alpha premultiplied (TIFF and OpenEXR say so; the rest not),
// unless the `premultiplied` keyword says otherwise.
bool file_is_premultiplied(ImageFileType type, const ImageReadOptions& o) {
  if (o.premultiplied) return *o.premultiplied;
  return type == ImageFileType::tiff || type == ImageFileType::exr;
}

// Straight (not premultiplied) colour from premultiplied samples, as POV's fetch undoes it.
void unpremultiply(float* px) {
  if (px[3] > 1e-10f)
    for (int c = 0; c < 3; c++) px[c] /= px[3];
}

// A PNG under POV-Ray's png.cpp rules: palettes and grey images of up to 8 bits become colour
// tables (grey ones re-quantized to 8 bits through POV's grey conversion), the rest are decoded.
std::optional<DecodedImage> decode_png(const std::string& path, const ImageReadOptions& o, std::string& error) {
  PngNative png;
  if (!read_png_native(path, kMaxScenePixels, png, error)) return std::nullopt;
  Transcode tr;
  if (o.gamma_correct) {
    tr.working = o.working_gamma;
    if (o.gamma_override) tr.file = o.default_gamma;
    else if (png.has_srgb) tr.file = GammaCurve{true, 1.0};
    else if (png.has_gama && png.gama > 0.0) tr.file = GammaCurve{false, 1.0 / png.gama};
    else tr.file = default_file_gamma(ImageFileType::png, o);
  }
  const bool premul = o.premultiplied.value_or(false);
  DecodedImage img;
  img.width = png.width;
  img.height = png.height;
  const size_t n = size_t(png.width) * png.height;
  if (png.color_type == 3) {
    img.indexed = true;
    img.indices.resize(n);
    for (size_t i = 0; i < n; i++) img.indices[i] = uint8_t(png.samples[i]);
    const size_t count = png.palette.size() / 3;
    img.palette.resize(std::max<size_t>(count, 256));
    for (size_t i = 0; i < count; i++) {
      PaletteEntry& e = img.palette[i];
      e.r = tr(png.palette[3 * i] / 255.0f);
      e.g = tr(png.palette[3 * i + 1] / 255.0f);
      e.b = tr(png.palette[3 * i + 2] / 255.0f);
      if (i < png.palette_alpha.size()) {
        e.transmit = 1.0f - png.palette_alpha[i] / 255.0f;
        img.has_alpha = true;
      }
    }
    return img;
  }
  const bool colour = (png.color_type & 2) != 0;
  const bool alpha = (png.color_type & 4) != 0;
  const int max = png.bit_depth == 16 ? 65535 : png.bit_depth == 8 ? 255 : (1 << png.bit_depth) - 1;
  img.grayscale = !colour;
  img.has_alpha = alpha;
  img.max_value = png.bit_depth == 16 ? 65535 : 255;
  img.rgba.resize(4 * n);
  const int ch = png.channels;
  for (size_t i = 0; i < n; i++) {
    const uint16_t* s = &png.samples[i * ch];
    float* px = &img.rgba[4 * i];
    if (!colour && png.bit_depth <= 8 && !alpha) {
      // POV keeps these as an 8-bit grey image filled from a decoded colour table: the grey value
      // is re-quantized by truncation after its RGB-to-grey sum, in single precision.
      const float v = tr(float(s[0]) / float(max));
      const float grey = v * 0.297f + v * 0.589f + v * 0.114f;
      px[0] = px[1] = px[2] = float(uint8_t(grey * 255.0f)) / 255.0f;
      px[3] = 1.0f;
      continue;
    }
    if (colour) {
      for (int c = 0; c < 3; c++) px[c] = tr(float(s[c]) / float(max));
    } else {
      px[0] = px[1] = px[2] = tr(float(s[0]) / float(max));
    }
    px[3] = alpha ? float(s[colour ? 3 : 1]) / float(max) : 1.0f;
    if (alpha && premul) unpremultiply(px);
  }
  return img;
}

// Any other format through the OpenImageIO module (palettes arrive expanded to colours).
std::optional<DecodedImage> decode_oiio(const std::string& path, ImageFileType type, const ImageReadOptions& o,
                                        std::string& error) {
  const OiioModule& oiio = oiio_module();
  if (!oiio.error.empty()) {
    error = "cannot read '" + path + "': " + oiio.error;
    return std::nullopt;
  }
  int width = 0, height = 0, channels = 0, alpha = -1, bits = 0;
  float* pixels = nullptr;
  char message[512] = "";
  if (!oiio.decode(path.c_str(), (long long)kMaxScenePixels, &width, &height, &channels, &alpha, &bits, &pixels,
                   message, sizeof message)) {
    error = "cannot read '" + path + "': " + message;
    return std::nullopt;
  }
  Transcode tr;
  if (o.gamma_correct) {
    tr.working = o.working_gamma;
    tr.file = default_file_gamma(type, o);
  }
  DecodedImage img;
  img.width = width;
  img.height = height;
  img.max_value = bits > 8 ? 65535 : 255;
  const bool colour = channels >= 3;
  img.grayscale = !colour && bits != 0 && type != ImageFileType::tiff;
  // OpenImageIO's GIF reader names channel 4 of 4 as alpha: trust only an index in range.
  if (alpha >= channels) alpha = -1;
  if (alpha < 0 && (channels == 2 || channels == 4)) alpha = channels - 1;
  img.has_alpha = alpha >= 0;
  const bool premul = file_is_premultiplied(type, o);
  const size_t n = size_t(width) * height;
  img.rgba.resize(4 * n);
  for (size_t i = 0; i < n; i++) {
    const float* s = pixels + i * channels;
    float* px = &img.rgba[4 * i];
    for (int c = 0; c < 3; c++) px[c] = tr(s[colour ? c : 0]);
    px[3] = alpha >= 0 ? s[alpha] : 1.0f;
    if (alpha >= 0 && premul) unpremultiply(px);
  }
  oiio.free_pixels(pixels);
  return img;
}

}  // namespace

std::string_view image_file_keyword(ImageFileType type) { return kKeywords[size_t(type)]; }

std::optional<ImageFileType> image_file_type_named(std::string_view keyword) {
  for (size_t i = 0; i < kKeywords.size(); i++)
    if (kKeywords[i] == keyword) return ImageFileType(i);
  return std::nullopt;
}

std::optional<ImageFileType> image_file_type_of_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".jpg" || ext == ".jpeg") return ImageFileType::jpeg;
  if (ext == ".tif" || ext == ".tiff") return ImageFileType::tiff;
  if (ext.size() > 1) {
    const auto t = image_file_type_named(std::string_view(ext).substr(1));
    if (t && *t != ImageFileType::sys) return t;
  }
  return std::nullopt;
}

float decode_gamma(const GammaCurve& curve, float x) {
  if (curve.srgb) return x < 0.04045f ? x / 12.92f : std::pow((x + 0.055f) / 1.055f, 2.4f);
  return curve.power == 1.0 ? x : std::pow(x, float(curve.power));
}

std::optional<DecodedImage> decode_image(const std::string& path, ImageFileType type, const ImageReadOptions& options,
                                         std::string& error) {
  if (type == ImageFileType::png) return decode_png(path, options, error);
  if (type == ImageFileType::sys || type == ImageFileType::iff) {
    error = "cannot read '" + path + "': solidray does not read '" + std::string(image_file_keyword(type)) +
            "' image files";
    return std::nullopt;
  }
  return decode_oiio(path, type, options, error);
}

}  // namespace solidray

// Image files through OpenImageIO: atomic writes, and reads for comparisons.
#pragma once

#include "render/image.h"

#include <optional>
#include <string>

namespace solidray {

// Where a partial image belongs: its place in a full_width × full_height picture and `part`, the
// text that says what it was rendered from (render/merge.h). PNG files keep the text in a tEXt
// chunk "solidray:part"; EXR files keep the place as their data window and the text as the
// attribute "solidray:part".
struct ImagePlacement {
  int full_width = 0;
  int full_height = 0;
  int x = 0;
  int y = 0;
  std::string part;
};

// An image file's pixels as stored: 8-bit RGB values, or linear float RGB for float formats.
struct StoredImage {
  int width = 0;
  int height = 0;
  bool is_float = false;
  std::vector<uint8_t> bytes;  // 8-bit formats
  std::vector<float> floats;   // float formats
  std::optional<ImagePlacement> placement;  // a partial image's place (full size from `part`)
};

// How the image file is written beyond its format: an alpha channel (POV-Ray's +UA, Output_Alpha)
// and the bits per colour of a PNG file (+FN16, Bits_Per_Color).
struct OutputOptions {
  bool alpha = false;
  int bits = 8;  // 8 or 16, PNG only
};

// Writes the image to path, choosing the format from the extension. 8-bit formats (PNG, JPEG,
// TIFF, ...) get POV-Ray's sRGB encoding; float formats (EXR, HDR) keep linear values. The file is
// written to a temporary name in the same folder and renamed, so a failure never leaves a partial
// file. With a placement (PNG and EXR only) the file says where it belongs. Returns an error
// message, empty on success. `output` asks for alpha (from image.alpha) and 16 bits (PNG only).
std::string write_image(const Image& image, const std::string& path, const ImagePlacement* placement = nullptr,
                        const OutputOptions& output = {});
// Writes stored pixels as they are (PNG for 8 bits, EXR for floats), atomically as write_image.
std::string write_stored_image(const StoredImage& image, const std::string& path);
// Writes `bytes` to path atomically as write_image does (a temporary file beside it, renamed; a
// signal meanwhile removes it). Returns an error message with the reason, empty on success.
std::string write_file_atomically(const std::string& path, const std::string& bytes);
// Reads a PNG or EXR file's pixels as stored and its placement if it has one.
std::optional<StoredImage> read_stored_image(const std::string& path, std::string& error);
// Reads an image as stored (8-bit values scaled to [0,1], no decoding); nullopt and error on failure.
std::optional<Image> read_image(const std::string& path, std::string& error);
// Why the OpenImageIO module (every format but PNG) cannot be used, or "" when it can.
std::string image_module_error();
// True when OpenImageIO can write files with this path's extension.
bool is_writable_format(const std::string& path);
// True for the formats a partial image can be written in (.png, .exr).
bool is_part_format(const std::string& path);

}  // namespace solidray

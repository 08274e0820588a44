// Image files through OpenImageIO: atomic writes, and reads for comparisons.
#pragma once

#include "render/image.h"

#include <optional>
#include <string>

namespace solidray {

// Writes the image to path, choosing the format from the extension. 8-bit formats (PNG, JPEG,
// TIFF, ...) get POV-Ray's sRGB encoding; float formats (EXR, HDR) keep linear values. The file is
// written to a temporary name in the same folder and renamed, so a failure never leaves a partial
// file. Returns an error message, empty on success.
std::string write_image(const Image& image, const std::string& path);
// Reads an image as stored (8-bit values scaled to [0,1], no decoding); nullopt and error on failure.
std::optional<Image> read_image(const std::string& path, std::string& error);
// True when OpenImageIO can write files with this path's extension.
bool is_writable_format(const std::string& path);

}  // namespace solidray

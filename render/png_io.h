// PNG files through libpng, kept apart from OpenImageIO so that the common case does not pay
// OpenImageIO's start-up cost (it loads ~260 shared libraries).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace solidray {

// Writes 8-bit RGB rows (top first) as a PNG tagged sRGB, as POV-Ray 3.7 does. Returns an error
// message, empty on success.
std::string write_png8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);
// Reads a PNG as 8-bit RGB (grey expanded, alpha dropped, 16-bit reduced); error on failure.
bool read_png8(const std::string& path, int& width, int& height, std::vector<uint8_t>& rgb, std::string& error);

}  // namespace solidray

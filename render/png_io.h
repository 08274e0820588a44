// PNG files through libpng, kept apart from OpenImageIO so that the common case does not pay
// OpenImageIO's start-up cost (it loads ~260 shared libraries).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace solidray {

// PNG text chunks: keyword and text.
using PngText = std::vector<std::pair<std::string, std::string>>;

// Writes 8-bit RGB rows (top first) as a PNG tagged sRGB, as POV-Ray 3.7 does, with a "Software"
// text chunk and then `text`. Returns an error message, empty on success.
std::string write_png8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb,
                       const PngText& text = {});
// Reads a PNG as 8-bit RGB (grey expanded, alpha dropped, 16-bit reduced), and its text chunks
// before the pixels into `text` when given; error on failure.
bool read_png8(const std::string& path, int& width, int& height, std::vector<uint8_t>& rgb, std::string& error,
               PngText* text = nullptr);

}  // namespace solidray

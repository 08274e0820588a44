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
// Writes rows of `channels` values (3 RGB, 4 RGBA; alpha not premultiplied) of `bits` bits (8, or
// 16 as big-endian byte pairs, as PNG stores them), tagged sRGB like write_png8.
std::string write_png(const std::string& path, int width, int height, int channels, int bits,
                      const std::vector<uint8_t>& data, const PngText& text = {});
// Reads a PNG as 8-bit RGB (grey expanded, alpha dropped, 16-bit reduced), and its text chunks
// before the pixels into `text` when given; error on failure.
bool read_png8(const std::string& path, int& width, int& height, std::vector<uint8_t>& rgb, std::string& error,
               PngText* text = nullptr);

// A PNG as stored, for scenes (imagefile/decode.cpp applies POV-Ray's rules to it).
struct PngNative {
  int width = 0;
  int height = 0;
  int bit_depth = 8;      // of the samples as stored: 1, 2, 4, 8 or 16
  int color_type = 0;     // PNG's: 0 grey, 2 RGB, 3 palette, 4 grey+alpha, 6 RGBA
  int channels = 1;       // samples per pixel in `samples` (1 for palette and grey)
  bool has_srgb = false;  // an sRGB chunk
  bool has_gama = false;  // a gAMA chunk ...
  double gama = 0.0;      // ... and its encoding gamma (1/2.2 for a 2.2 file)
  std::vector<uint16_t> samples;          // row-major, top first; palette images hold indices
  std::vector<uint8_t> palette;           // RGB triples of a palette image
  std::vector<uint8_t> palette_alpha;     // its tRNS entries (may be shorter than the palette)
  bool grey_has_trns = false;             // a grey image with a tRNS chunk
};
// Reads a PNG's samples as stored (low bit depths unpacked to one sample per value) and its
// colour information; refuses images of more than max_pixels before allocating; error on failure.
bool read_png_native(const std::string& path, uint64_t max_pixels, PngNative& out, std::string& error);

// A PNG file's values as stored: RGB or RGBA (grey expanded), 8 or 16 bits, 16-bit values
// big-endian as in the file; no gamma decoding, no premultiplication.
struct PngValues {
  int width = 0;
  int height = 0;
  int channels = 3;
  int bits = 8;
  std::vector<uint8_t> data;
  // Channel c of pixel (x, y).
  unsigned at(int x, int y, int c) const {
    const size_t i = (size_t(y) * width + x) * channels + c;
    return bits == 16 ? unsigned(data[i * 2]) << 8 | data[i * 2 + 1] : data[i];
  }
};
// Reads a PNG file's values as stored; false and error on failure.
bool read_png_values(const std::string& path, PngValues& values, std::string& error);

}  // namespace solidray

#include "imagefile/png_io.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace solidray {
namespace {

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<FILE, FileCloser>;

// libpng reports errors through a callback that must not return; it longjmps back to the
// setjmp in the caller after recording the message here.
struct ErrorState {
  std::string message;
};

void on_error(png_structp png, png_const_charp message) {
  static_cast<ErrorState*>(png_get_error_ptr(png))->message = message;
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

}  // namespace

// Writes the PNG with these text chunks; setjmp lives here, in a frame that owns no object with a
// destructor, so that libpng's longjmp skips none.
static std::string write_png_with_text(const std::string& path, int width, int height, int channels, int bits,
                                       const std::vector<uint8_t>& data, png_text* chunks, int chunk_count) {
  File file(std::fopen(path.c_str(), "wb"));
  if (!file) return "cannot open for writing";
  ErrorState state;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return "out of memory";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return state.message.empty() ? "libpng failed" : state.message;
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, width, height, bits, channels == 4 ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_set_text(png, info, chunks, chunk_count);
  png_write_info(png, info);
  const size_t row_bytes = size_t(width) * channels * (bits / 8);
  for (int y = 0; y < height; y++) png_write_row(png, data.data() + size_t(y) * row_bytes);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(file.get()) != 0 || std::ferror(file.get())) return "write failed";
  FILE* raw = file.release();
  return std::fclose(raw) == 0 ? "" : "write failed";
}

std::string write_png8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb,
                       const PngText& extra) {
  return write_png(path, width, height, 3, 8, rgb, extra);
}

std::string write_png(const std::string& path, int width, int height, int channels, int bits,
                      const std::vector<uint8_t>& data, const PngText& extra) {
  std::vector<png_text> chunks(1 + extra.size());
  chunks[0].compression = PNG_TEXT_COMPRESSION_NONE;
  chunks[0].key = const_cast<char*>("Software");
  chunks[0].text = const_cast<char*>("solidray");
  for (size_t i = 0; i < extra.size(); i++) {
    chunks[i + 1].compression = PNG_TEXT_COMPRESSION_NONE;
    chunks[i + 1].key = const_cast<char*>(extra[i].first.c_str());
    chunks[i + 1].text = const_cast<char*>(extra[i].second.c_str());
  }
  return write_png_with_text(path, width, height, channels, bits, data, chunks.data(), int(chunks.size()));
}

// The largest image read (2^28 pixels, 768 MB of RGB): a damaged or hostile header cannot make
// the reader ask for more memory than that.
constexpr uint64_t kMaxReadPixels = uint64_t(1) << 28;

namespace {

// What libpng turns the stored samples into before handing out rows.
enum class PngRows {
  kAsStored,  // samples as stored, low bit depths unpacked to one byte per sample
  kRgb8,      // 8-bit RGB: palette and grey expanded, alpha dropped, 16 bits reduced
  kValues,    // RGB or RGBA of 8 or 16 bits: palette and grey expanded, nothing else
};

// A PNG file read by read_png_file: the header as stored and the rows as `PngRows` made them.
struct PngFile {
  int width = 0;
  int height = 0;
  int stored_bit_depth = 8;
  int color_type = 0;
  int channels = 1;      // of the rows
  int row_bit_depth = 8;  // of the rows
  size_t row_bytes = 0;
  bool has_srgb = false;
  bool has_gama = false;
  double gama = 0.0;
  std::vector<uint8_t> palette;        // RGB triples
  std::vector<uint8_t> palette_alpha;  // tRNS of a palette image
  bool grey_has_trns = false;
  std::vector<uint8_t> bytes;          // the rows, top first, row_bytes each
};

void read_header(png_structp png, png_infop info, PngFile& out) {
  out.width = int(png_get_image_width(png, info));
  out.height = int(png_get_image_height(png, info));
  out.stored_bit_depth = png_get_bit_depth(png, info);
  out.color_type = png_get_color_type(png, info);
  out.has_srgb = png_get_valid(png, info, PNG_INFO_sRGB) != 0;
  out.has_gama = png_get_valid(png, info, PNG_INFO_gAMA) != 0;
  if (out.has_gama) png_get_gAMA(png, info, &out.gama);
  if (out.color_type == PNG_COLOR_TYPE_PALETTE) {
    png_colorp palette = nullptr;
    int count = 0;
    png_get_PLTE(png, info, &palette, &count);
    for (int i = 0; i < count; i++) out.palette.insert(out.palette.end(), {palette[i].red, palette[i].green, palette[i].blue});
  }
  if (png_get_valid(png, info, PNG_INFO_tRNS)) {
    png_bytep trans = nullptr;
    int count = 0;
    png_get_tRNS(png, info, &trans, &count, nullptr);
    if (out.color_type == PNG_COLOR_TYPE_PALETTE && trans) out.palette_alpha.assign(trans, trans + count);
    if ((out.color_type & PNG_COLOR_MASK_COLOR) == 0) out.grey_has_trns = true;
  }
}

// True when every chunk's declared length fits in what the file holds after it (up to IEND);
// leaves the file at its start.
bool chunks_fit(FILE* f) {
  if (std::fseek(f, 0, SEEK_END) != 0) return false;
  const long size = std::ftell(f);
  long at = 8;  // after the signature
  while (at + 8 <= size) {
    unsigned char head[8];
    if (std::fseek(f, at, SEEK_SET) != 0 || std::fread(head, 1, 8, f) != 8) break;
    const uint32_t length = uint32_t(head[0]) << 24 | uint32_t(head[1]) << 16 | uint32_t(head[2]) << 8 | head[3];
    if (uint64_t(length) + 12 > uint64_t(size - at)) {
      std::rewind(f);
      return false;
    }
    if (std::memcmp(head + 4, "IEND", 4) == 0) break;
    at += long(length) + 12;
  }
  std::rewind(f);
  return true;
}

void set_transforms(png_structp png, PngRows rows, int stored_bit_depth) {
  switch (rows) {
    case PngRows::kAsStored:
      if (stored_bit_depth < 8) png_set_packing(png);  // one sample per byte, values unscaled
      break;
    case PngRows::kRgb8:
      png_set_expand(png);
      png_set_strip_16(png);
      png_set_strip_alpha(png);
      png_set_gray_to_rgb(png);
      break;
    case PngRows::kValues:
      png_set_expand(png);
      png_set_gray_to_rgb(png);
      break;
  }
  png_set_interlace_handling(png);
}

// The one libpng reader: header, transforms, rows, text chunks (when `text` is given). setjmp
// lives in this frame, whose objects are all made before it; refuses more than max_pixels
// pixels before allocating.
bool read_png_file(const std::string& path, uint64_t max_pixels, PngRows rows_wanted, PngFile& out,
                   PngText* text, std::string& error) {
  File file(std::fopen(path.c_str(), "rb"));
  if (!file) {
    error = "cannot open '" + path + "'";
    return false;
  }
  // libpng reads an ancillary chunk whole, so a damaged length would ask for gigabytes (a 4 kB
  // fuzzed file asked for 2.1 GB): every chunk must fit in the file.
  if (!chunks_fit(file.get())) {
    error = "cannot read '" + path + "': a chunk is longer than the file (damaged or truncated)";
    return false;
  }
  ErrorState state;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    error = "out of memory";
    return false;
  }
  // Declared before setjmp: libpng's errors longjmp back here, past anything made after it.
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    error = "cannot read '" + path + "': " + state.message;
    return false;
  }
  png_init_io(png, file.get());
  png_read_info(png, info);
  if (text) {
    png_textp chunks = nullptr;
    const int count = png_get_text(png, info, &chunks, nullptr);
    for (int i = 0; i < count; i++) text->emplace_back(chunks[i].key, chunks[i].text ? chunks[i].text : "");
  }
  read_header(png, info, out);
  if (uint64_t(out.width) * uint64_t(out.height) > max_pixels) {
    png_destroy_read_struct(&png, &info, nullptr);
    error = "cannot read '" + path + "': " + std::to_string(out.width) + "x" + std::to_string(out.height) +
            " pixels is more than the " + std::to_string(max_pixels) + " solidray reads";
    return false;
  }
  set_transforms(png, rows_wanted, out.stored_bit_depth);
  png_read_update_info(png, info);
  out.channels = png_get_channels(png, info);
  out.row_bit_depth = png_get_bit_depth(png, info);
  out.row_bytes = png_get_rowbytes(png, info);
  out.bytes.assign(out.row_bytes * out.height, 0);
  rows.resize(out.height);
  for (int y = 0; y < out.height; y++) rows[y] = out.bytes.data() + out.row_bytes * y;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

bool read_png8(const std::string& path, int& width, int& height, std::vector<uint8_t>& rgb, std::string& error,
               PngText* text) {
  PngFile file;
  if (!read_png_file(path, kMaxReadPixels, PngRows::kRgb8, file, text, error)) return false;
  width = file.width;
  height = file.height;
  rgb = std::move(file.bytes);
  return true;
}

bool read_png_native(const std::string& path, uint64_t max_pixels, PngNative& out, std::string& error) {
  PngFile file;
  if (!read_png_file(path, max_pixels, PngRows::kAsStored, file, nullptr, error)) return false;
  out.width = file.width;
  out.height = file.height;
  out.bit_depth = file.stored_bit_depth;
  out.color_type = file.color_type;
  out.channels = file.channels;
  out.has_srgb = file.has_srgb;
  out.has_gama = file.has_gama;
  out.gama = file.gama;
  out.palette = std::move(file.palette);
  out.palette_alpha = std::move(file.palette_alpha);
  out.grey_has_trns = file.grey_has_trns;
  const size_t per_row = size_t(out.width) * out.channels;
  out.samples.resize(per_row * out.height);
  const bool wide = out.bit_depth == 16;
  for (int y = 0; y < out.height; y++) {
    const uint8_t* row = file.bytes.data() + file.row_bytes * y;
    for (size_t i = 0; i < per_row; i++)
      out.samples[y * per_row + i] = wide ? uint16_t(row[2 * i] << 8 | row[2 * i + 1]) : uint16_t(row[i]);
  }
  return true;
}

bool read_png_values(const std::string& path, PngValues& values, std::string& error) {
  PngFile file;
  if (!read_png_file(path, kMaxReadPixels, PngRows::kValues, file, nullptr, error)) return false;
  values.width = file.width;
  values.height = file.height;
  values.channels = file.channels;
  values.bits = file.row_bit_depth;
  values.data = std::move(file.bytes);
  return true;
}

}  // namespace solidray

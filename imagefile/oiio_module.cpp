// The OpenImageIO side of image_io, built as a module that is loaded only when a format other
// than PNG is asked for: linking OpenImageIO into the binary costs ~0.4 s at every start.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

namespace {

// Copies a message into the caller's buffer.
void set_error(char* error, int size, const std::string& message) {
  if (size <= 0) return;
  std::strncpy(error, message.c_str(), size_t(size) - 1);
  error[size - 1] = '\0';
}

}  // namespace

extern "C" {

// 1 when OpenImageIO has a writer for the path's extension.
int solidray_oiio_can_write(const char* path) { return OIIO::ImageOutput::create(path) ? 1 : 0; }

// Writes RGB pixels, float (linear) or uint8 (encoded); 1 on success. With a `part` text the
// pixels are the window at (x, y) of a full_width × full_height picture (the EXR data window) and
// the text is stored as the attribute "solidray:part".
int solidray_oiio_write(const char* path, int width, int height, int is_float, const void* pixels, int x, int y,
                        int full_width, int full_height, const char* part, char* error, int error_size) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return set_error(error, error_size, "unknown image format"), 0;
  const OIIO::TypeDesc type = is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(width, height, 3, type);
  spec.attribute("oiio:ColorSpace", is_float ? "linear" : "sRGB");
  spec.attribute("Software", "solidray");
  // No time stamp: the same render gives the same file, and a merge the one-piece render's bytes.
  spec.attribute("DateTime", "");
  if (part && *part) {
    spec.x = x;
    spec.y = y;
    spec.full_x = 0;
    spec.full_y = 0;
    spec.full_width = full_width;
    spec.full_height = full_height;
    spec.attribute("solidray:part", part);
  }
  if (!out->open(path, spec) || !out->write_image(type, pixels)) {
    set_error(error, error_size, out->geterror());
    out->close();
    return 0;
  }
  if (!out->close()) return set_error(error, error_size, out->geterror()), 0;
  return 1;
}

// Reads an image as float RGB into a buffer the caller frees with solidray_oiio_free; 1 on success.
// Its data window's origin goes to (x, y) and the "solidray:part" attribute, if any, to `part`.
int solidray_oiio_read(const char* path, int* width, int* height, float** pixels, int* x, int* y, char* part,
                       int part_size, char* error, int error_size) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return set_error(error, error_size, OIIO::geterror()), 0;
  const OIIO::ImageSpec& spec = in->spec();
  *x = spec.x;
  *y = spec.y;
  set_error(part, part_size, spec.get_string_attribute("solidray:part"));
  std::vector<float> data(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data()))
    return set_error(error, error_size, in->geterror()), 0;
  *width = spec.width;
  *height = spec.height;
  *pixels = new float[size_t(spec.width) * spec.height * 3];
  for (size_t i = 0; i < size_t(spec.width) * spec.height; i++)
    for (int c = 0; c < 3; c++) (*pixels)[i * 3 + c] = data[i * spec.nchannels + std::min(c, spec.nchannels - 1)];
  return 1;
}

// Reads every channel of the first subimage for a scene (imagefile/decode.cpp): integer formats
// as floats in [0,1] with their bits per sample, float formats (bits 0) as stored. The size is
// checked against max_pixels before any pixel buffer is allocated.
int solidray_oiio_decode(const char* path, long long max_pixels, int* width, int* height, int* channels, int* alpha,
                         int* bits, float** pixels, char* error, int error_size) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return set_error(error, error_size, OIIO::geterror()), 0;
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    return set_error(error, error_size, "the image has no pixels"), 0;
  if ((long long)spec.width * spec.height > max_pixels)
    return set_error(error, error_size,
                     std::to_string(spec.width) + "x" + std::to_string(spec.height) + " pixels is more than the " +
                         std::to_string(max_pixels) + " solidray reads"),
           0;
  const OIIO::TypeDesc::BASETYPE base = OIIO::TypeDesc::BASETYPE(spec.format.basetype);
  *bits = base == OIIO::TypeDesc::UINT8 || base == OIIO::TypeDesc::INT8 ? 8
          : base == OIIO::TypeDesc::UINT16 || base == OIIO::TypeDesc::INT16 ? 16
          : base == OIIO::TypeDesc::UINT32 || base == OIIO::TypeDesc::INT32 ? 32
                                                                             : 0;
  // A declared bit depth below the container's (a PGM with maxval 4095) still scales to [0,1].
  const int declared = spec.get_int_attribute("oiio:BitsPerSample", 0);
  if (*bits == 16 && declared > 8 && declared < 16) *bits = 16;
  const size_t count = size_t(spec.width) * spec.height * spec.nchannels;
  std::vector<float> data(count);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data()))
    return set_error(error, error_size, in->geterror()), 0;
  *width = spec.width;
  *height = spec.height;
  *channels = spec.nchannels;
  *alpha = spec.alpha_channel;
  *pixels = new float[count];
  std::copy(data.begin(), data.end(), *pixels);
  return 1;
}

// Frees a buffer from solidray_oiio_read or solidray_oiio_decode.
void solidray_oiio_free(float* pixels) { delete[] pixels; }
}

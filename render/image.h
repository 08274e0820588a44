// A linear-light RGB image and the encodings used to store it.
#pragma once

#include "geometry/math.h"

#include <cstdint>
#include <vector>

namespace solidray {

// Row-major RGB pixels, top row first, linear working-space values.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<glm::vec3> pixels;
  std::vector<float> alpha;  // per pixel, 0 transparent .. 1 opaque, colours not premultiplied; empty: opaque
};

// A black image of the given size.
Image make_image(int width, int height);
// Pixel (x, y), (0,0) the top-left corner.
inline glm::vec3& pixel(Image& image, int x, int y) { return image.pixels[size_t(y) * image.width + x]; }
inline const glm::vec3& pixel(const Image& image, int x, int y) { return image.pixels[size_t(y) * image.width + x]; }

// Working-space values to linear light: x^gamma (POV-Ray's assumed_gamma); gamma 0 means the
// pre-3.7 rule, no gamma handling, so the file gets the working values as they are.
void working_to_linear(Image& image, double gamma);
// The sRGB transfer function applied to a linear value in [0, 1].
double srgb_encode(double linear);
// POV-Ray 3.7's 8-bit sRGB file value: floor(sRGB(clip(x)) * 255 + 0.5).
uint8_t encode_srgb8(double linear);
// The 16-bit file value by the same rule: floor(sRGB(clip(x)) * 65535 + 0.5).
uint16_t encode_srgb16(double linear);

}  // namespace solidray

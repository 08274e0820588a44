#include "render/image.h"

#include <algorithm>
#include <cmath>

namespace solidray {

Image make_image(int width, int height) {
  Image image;
  image.width = width;
  image.height = height;
  image.pixels.assign(size_t(width) * height, glm::vec3(0.0f));
  return image;
}

double srgb_encode(double x) {
  if (x <= 0.0031308) return 12.92 * x;
  return 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}

uint8_t encode_srgb8(double linear) {
  const double clipped = std::clamp(linear, 0.0, 1.0);
  return uint8_t(std::floor(srgb_encode(clipped) * 255.0 + 0.5));
}

}  // namespace solidray

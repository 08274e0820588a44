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

void working_to_linear(Image& image, double gamma) {
  if (gamma == 1.0) return;
  for (glm::vec3& p : image.pixels)
    for (int c = 0; c < 3; c++) {
      const double x = std::max(0.0f, p[c]);
      if (gamma > 0.0) {
        p[c] = float(std::pow(x, gamma));
      } else {
        // Undo the sRGB encoding the writer will apply (values above 1 stay above 1: clipped there).
        p[c] = float(x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
      }
    }
}

double srgb_encode(double x) {
  if (x <= 0.0031308) return 12.92 * x;
  return 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}

uint8_t encode_srgb8(double linear) {
  const double clipped = std::clamp(linear, 0.0, 1.0);
  return uint8_t(std::floor(srgb_encode(clipped) * 255.0 + 0.5));
}

uint16_t encode_srgb16(double linear) {
  const double clipped = std::clamp(linear, 0.0, 1.0);
  return uint16_t(std::floor(srgb_encode(clipped) * 65535.0 + 0.5));
}

}  // namespace solidray

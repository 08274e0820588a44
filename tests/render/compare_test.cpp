#include "render/compare.h"

#include <catch2/catch.hpp>

using namespace solidray;

namespace {

Image grey(int w, int h, float v) {
  Image image = make_image(w, h);
  for (glm::vec3& p : image.pixels) p = glm::vec3(v);
  return image;
}

}  // namespace

TEST_CASE("compare: identical images have no error and infinite PSNR", "[render]") {
  const Image a = grey(16, 16, 0.5f);
  const ImageMetrics m = compare_images(a, a);
  CHECK(m.max_error == 0.0);
  CHECK(m.share_over_1 == 0.0);
  CHECK(m.share_over_8 == 0.0);
  CHECK(std::isinf(m.psnr));
  CHECK(m.ssim == Approx(1.0));
  CHECK(m.worst.empty());
}

TEST_CASE("compare: one pixel off by 10 levels counts over 8/255 and is the worst", "[render]") {
  const Image a = grey(10, 10, 100 / 255.0f);
  Image b = a;
  pixel(b, 3, 7).g = 110 / 255.0f;
  const ImageMetrics m = compare_images(a, b);
  CHECK(m.max_error == Approx(10.0));
  CHECK(m.share_over_8 == Approx(0.01));
  CHECK(m.share_over_1 == Approx(0.01));
  REQUIRE(m.worst.size() == 1);
  CHECK(m.worst[0].x == 3);
  CHECK(m.worst[0].y == 7);
  // RMS over all 300 channel values: sqrt(100 / 300).
  CHECK(m.rms == Approx(std::sqrt(100.0 / 300.0)));
  CHECK(m.psnr == Approx(20.0 * std::log10(255.0 / m.rms)));
}

TEST_CASE("compare: a one-level difference is not over 1/255", "[render]") {
  const Image a = grey(4, 4, 50 / 255.0f);
  const Image b = grey(4, 4, 51 / 255.0f);
  const ImageMetrics m = compare_images(a, b);
  CHECK(m.share_over_1 == 0.0);
  CHECK(m.max_error == Approx(1.0));
}

TEST_CASE("compare: structure loss lowers block SSIM", "[render]") {
  Image a = make_image(16, 16), b = make_image(16, 16);
  for (int y = 0; y < 16; y++)
    for (int x = 0; x < 16; x++) pixel(a, x, y) = glm::vec3(((x + y) % 2) ? 1.0f : 0.0f);
  for (glm::vec3& p : b.pixels) p = glm::vec3(0.5f);
  CHECK(compare_images(a, b).ssim < 0.1);
}

// Scene images decoded as POV-Ray 3.7 decodes them: sRGB PNGs to linear light, the `gamma`
// override, PNG's gAMA chunk, 16-bit grey, palettes with their tRNS transparency, formats read
// through OpenImageIO with their own default gammas, and the refusal of huge images.
#include "imagefile/decode.h"

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace solidray;

namespace {

const std::string kImages = std::string(SOLIDRAY_SOURCE_DIR) + "/tests/scenes/images/";

DecodedImage decode(const std::string& name, ImageFileType type, const ImageReadOptions& o) {
  std::string error;
  auto img = decode_image(kImages + name, type, o, error);
  INFO(error);
  REQUIRE(img);
  return *img;
}

ImageReadOptions linear_scene() {
  ImageReadOptions o;
  o.gamma_correct = true;
  o.working_gamma = 1.0;
  return o;
}

// The test pictures' colour at (x, y) (tools/images/make_test_images.py).
int red_of(int x) { return x * 255 / 7; }

float srgb(float v) { return v < 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }

}  // namespace

TEST_CASE("decode: an 8-bit PNG is sRGB-decoded to linear under assumed_gamma 1", "[imagefile]") {
  const DecodedImage img = decode("rgb8.png", ImageFileType::png, linear_scene());
  REQUIRE(img.width == 8);
  REQUIRE(img.height == 6);
  CHECK_FALSE(img.indexed);
  CHECK(img.max_value == 255);
  for (int x = 0; x < 8; x++) CHECK(img.rgba[4 * x] == Approx(srgb(red_of(x) / 255.0f)));
}

TEST_CASE("decode: without gamma correction a PNG keeps its stored values", "[imagefile]") {
  const DecodedImage img = decode("rgb8.png", ImageFileType::png, ImageReadOptions{});
  for (int x = 0; x < 8; x++) CHECK(img.rgba[4 * x] == Approx(red_of(x) / 255.0));
}

TEST_CASE("decode: the gamma keyword overrides the file's gamma", "[imagefile]") {
  ImageReadOptions o = linear_scene();
  o.gamma_override = true;
  o.default_gamma = GammaCurve{false, 2.2};
  const DecodedImage img = decode("rgb8.png", ImageFileType::png, o);
  CHECK(img.rgba[4 * 3] == Approx(std::pow(red_of(3) / 255.0, 2.2)).epsilon(1e-5));
  // Into a working gamma of 2.2 the same values come back.
  o.working_gamma = 2.2;
  const DecodedImage same = decode("rgb8.png", ImageFileType::png, o);
  CHECK(same.rgba[4 * 3] == Approx(red_of(3) / 255.0).epsilon(1e-5));
}

TEST_CASE("decode: a PNG's gAMA chunk gives its decoding gamma", "[imagefile]") {
  const DecodedImage img = decode("gamma22.png", ImageFileType::png, linear_scene());
  CHECK(img.rgba[4 * 3] == Approx(std::pow(red_of(3) / 255.0, 1.0 / 0.45455)).epsilon(1e-5));
}

TEST_CASE("decode: 16-bit grey keeps every bit and gets no sRGB as data", "[imagefile]") {
  const DecodedImage img = decode("gray16.png", ImageFileType::png, ImageReadOptions{});
  CHECK(img.grayscale);
  CHECK(img.max_value == 65535);
  for (int x = 0; x < 8; x++) CHECK(img.rgba[4 * x] == float(x * 8191 % 65536) / 65535.0f);
}

TEST_CASE("decode: a palette PNG keeps its indices, colours and tRNS transparency", "[imagefile]") {
  const DecodedImage img = decode("palette.png", ImageFileType::png, linear_scene());
  REQUIRE(img.indexed);
  CHECK(img.has_alpha);
  CHECK(img.palette.size() == 256);
  CHECK(img.indices[0] == 0);
  CHECK(img.indices[1] == 1);
  CHECK(img.indices[8] == 1);  // row 1 starts one index further
  CHECK(img.palette[0].r == 1.0f);
  CHECK(img.palette[1].g == 1.0f);
  CHECK(img.palette[1].transmit == Approx(1.0 - 128.0 / 255.0));
  CHECK(img.palette[3].transmit == 1.0f);
  CHECK(img.palette[4].transmit == 0.0f);  // past the tRNS entries: opaque
  CHECK(img.palette[4].r == Approx(srgb(20 / 255.0f)));
}

TEST_CASE("decode: 8-bit grey PNGs are re-quantized through POV-Ray's grey sum", "[imagefile]") {
  const DecodedImage img = decode("gray8.png", ImageFileType::png, ImageReadOptions{});
  CHECK(img.grayscale);
  // Stored value 32 at (1, 0): 32 * (0.297f + 0.589f + 0.114f) truncated at 8 bits.
  const float v = 32 / 255.0f;
  const float grey = v * 0.297f + v * 0.589f + v * 0.114f;
  CHECK(img.rgba[4] == float(int(grey * 255.0f)) / 255.0f);
}

TEST_CASE("decode: PPM gets no gamma, JPEG and TGA get sRGB, EXR stays linear", "[imagefile]") {
  const DecodedImage ppm = decode("rgb8.ppm", ImageFileType::ppm, linear_scene());
  CHECK(ppm.rgba[4 * 3] == Approx(red_of(3) / 255.0).epsilon(1e-6));
  const DecodedImage tga = decode("rgb8.tga", ImageFileType::tga, linear_scene());
  CHECK(tga.rgba[4 * 3] == Approx(srgb(red_of(3) / 255.0f)).epsilon(1e-6));
  const DecodedImage exr = decode("rgb8.exr", ImageFileType::exr, linear_scene());
  const DecodedImage png = decode("rgb8.png", ImageFileType::png, ImageReadOptions{});
  CHECK(exr.rgba[4 * 3] == Approx(png.rgba[4 * 3]).epsilon(1e-3));  // oiiotool wrote the stored values
}

TEST_CASE("decode: an image bigger than the limit is refused before its pixels are read", "[imagefile]") {
  // A PNG header claiming 100000 x 100000 pixels and nothing else.
  const std::string path = "/tmp/solidray_huge_" + std::to_string(::getpid()) + ".png";
  const unsigned char header[] = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x01, 0x86,
      0xa0, 0x00, 0x01, 0x86, 0xa0, 0x08, 0x02, 0x00, 0x00, 0x00, 0x27, 0x30, 0x9c, 0x9f, 0x00, 0x00, 0x00, 0x00, 0x49,
      0x44, 0x41, 0x54, 0x35, 0xaf, 0x06, 0x1e, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f);
  std::fwrite(header, 1, sizeof header, f);
  std::fclose(f);
  std::string error;
  const auto img = decode_image(path, ImageFileType::png, ImageReadOptions{}, error);
  std::remove(path.c_str());
  CHECK_FALSE(img);
  CHECK(error.find("more than") != std::string::npos);
}

TEST_CASE("decode: a missing file is an error naming it", "[imagefile]") {
  std::string error;
  CHECK_FALSE(decode_image(kImages + "nope.png", ImageFileType::png, ImageReadOptions{}, error));
  CHECK(error.find("nope.png") != std::string::npos);
}

TEST_CASE("decode: file types from keywords and extensions", "[imagefile]") {
  CHECK(image_file_type_named("tiff") == ImageFileType::tiff);
  CHECK(image_file_type_of_path("a/b.JPG") == ImageFileType::jpeg);
  CHECK(image_file_type_of_path("x.exr") == ImageFileType::exr);
  CHECK_FALSE(image_file_type_of_path("noext"));
}

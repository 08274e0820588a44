#include "render/image.h"
#include "render/image_io.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace solidray;
namespace fs = std::filesystem;

TEST_CASE("image: 8-bit sRGB values match POV-Ray 3.7's encoding", "[render]") {
  CHECK(encode_srgb8(0.0) == 0);
  CHECK(encode_srgb8(1.0) == 255);
  CHECK(encode_srgb8(2.0) == 255);    // clipped
  CHECK(encode_srgb8(-1.0) == 0);     // clipped
  CHECK(encode_srgb8(0.35) == 160);   // measured on povray 3.7.0.10
  CHECK(encode_srgb8(0.3) == 149);    // measured on povray 3.7.0.10 (3/10 AA edge pixel)
  CHECK(encode_srgb8(0.85) == 237);   // measured on povray 3.7.0.10
  CHECK(encode_srgb8(0.002) == 7);    // linear toe: floor(0.002 * 12.92 * 255 + 0.5) = floor(7.09)
}

TEST_CASE("image: the sRGB curve is continuous at its knee", "[render]") {
  CHECK(srgb_encode(0.0031308) == Approx(0.0031308 * 12.92).epsilon(1e-4));
  CHECK(srgb_encode(0.0031309) == Approx(srgb_encode(0.0031308)).epsilon(1e-4));
}

TEST_CASE("image_io: PNG round trip keeps the encoded values and leaves no temporary file", "[render]") {
  const fs::path dir = fs::temp_directory_path() / "solidray_image_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  Image image = make_image(3, 2);
  pixel(image, 0, 0) = {1.0f, 0.0f, 0.35f};
  pixel(image, 2, 1) = {0.5f, 0.5f, 0.5f};
  const std::string path = (dir / "out.png").string();
  REQUIRE(write_image(image, path).empty());
  std::string error;
  const auto back = read_image(path, error);
  REQUIRE(back);
  CHECK(back->width == 3);
  CHECK(back->height == 2);
  CHECK(pixel(*back, 0, 0).r * 255.0f == Approx(255.0f));
  CHECK(pixel(*back, 0, 0).b * 255.0f == Approx(160.0f));
  CHECK(pixel(*back, 2, 1).g * 255.0f == Approx(188.0f));
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file();
  CHECK(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("image_io: a failed write leaves nothing behind and says why", "[render]") {
  const fs::path dir = fs::temp_directory_path() / "solidray_no_such_dir" / "deeper";
  const std::string error = write_image(make_image(2, 2), (dir / "x.png").string());
  CHECK_FALSE(error.empty());
  CHECK_FALSE(fs::exists(dir / "x.png"));
}

TEST_CASE("image_io: EXR keeps linear float values", "[render]") {
  const fs::path path = fs::temp_directory_path() / "solidray_image_test.exr";
  Image image = make_image(1, 1);
  pixel(image, 0, 0) = {2.5f, 0.25f, 0.0f};
  REQUIRE(write_image(image, path.string()).empty());
  std::string error;
  const auto back = read_image(path.string(), error);
  REQUIRE(back);
  CHECK(pixel(*back, 0, 0).r == Approx(2.5f));
  CHECK(pixel(*back, 0, 0).g == Approx(0.25f));
  fs::remove(path);
}

#include "render/camera.h"
#include "render/chi_square.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace solidray;

TEST_CASE("camera: default POV-Ray camera looks down +z with right 1.33 and up 1", "[render]") {
  const Camera cam = make_camera(CameraDesc{});
  CHECK(cam.direction == Vec3(0, 0, 1));
  CHECK(cam.right == Vec3(1.33, 0, 0));
  CHECK(cam.up == Vec3(0, 1, 0));
}

TEST_CASE("camera: ray through a pixel centre, not its corner", "[render]") {
  const Camera cam = make_camera(CameraDesc{});
  // A 2x2 image: pixel (0,0) is centred at x0 = 0.25 - 0.5 = -0.25, y0 = 0.5 - 0.25 = 0.25.
  Ray ray;
  REQUIRE(camera_ray(cam, 0.5, 0.5, 2, 2, ray));
  const Vec3 expected = glm::normalize(Vec3(-0.25 * 1.33, 0.25, 1.0));
  CHECK(ray.dir.x == Approx(expected.x));
  CHECK(ray.dir.y == Approx(expected.y));
  CHECK(ray.dir.z == Approx(expected.z));
}

TEST_CASE("camera: look_at keeps lengths and turns the frame", "[render]") {
  CameraDesc desc;
  desc.location = {0, 0, 0};
  desc.look_at = {1, 0, 0};
  desc.has_look_at = true;
  const Camera cam = make_camera(desc);
  CHECK(cam.direction.x == Approx(1.0));
  // Left-handed, y up: looking along +x, right points to -z.
  CHECK(cam.right.z == Approx(-1.33));
  CHECK(cam.up.y == Approx(1.0));
}

TEST_CASE("camera: angle sets the direction length from the right vector", "[render]") {
  CameraDesc desc;
  desc.angle = 90.0;
  desc.has_angle = true;
  const Camera cam = make_camera(desc);
  CHECK(glm::length(cam.direction) == Approx(0.5 * 1.33));
}

TEST_CASE("camera: right = -x makes a right-handed view and look_at keeps it", "[render]") {
  CameraDesc desc;
  desc.right = {-1.33, 0, 0};
  desc.location = {0, 0, -5};
  desc.look_at = {0, 0, 0};
  desc.has_look_at = true;
  const Camera cam = make_camera(desc);
  CHECK(cam.right.x == Approx(-1.33));
}

TEST_CASE("camera: orthographic rays are parallel and start on the image plane", "[render]") {
  CameraDesc desc;
  desc.kind = CameraKind::orthographic;
  desc.location = {0, 0, -10};
  desc.look_at = {0, 0, 0};
  desc.has_look_at = true;
  const Camera cam = make_camera(desc);
  Ray a, b;
  REQUIRE(camera_ray(cam, 0.5, 0.5, 4, 4, a));
  REQUIRE(camera_ray(cam, 3.5, 3.5, 4, 4, b));
  CHECK(a.dir == b.dir);
  CHECK(a.origin != b.origin);
}

TEST_CASE("camera: fisheye sees nothing outside its circle and looks ahead at the centre", "[render]") {
  CameraDesc desc;
  desc.kind = CameraKind::fisheye;
  desc.angle = 180.0;
  desc.right = {1, 0, 0};
  const Camera cam = make_camera(desc);
  Ray ray;
  CHECK_FALSE(camera_ray(cam, 0.5, 0.5, 10, 10, ray));  // the corner
  REQUIRE(camera_ray(cam, 5.0, 5.0, 10, 10, ray));
  CHECK(ray.dir.z == Approx(1.0));
  // Half-way to the rim of a 180 degree fisheye is 45 degrees off axis.
  REQUIRE(camera_ray(cam, 7.5, 5.0, 10, 10, ray));
  CHECK(std::acos(ray.dir.z) == Approx(glm::radians(45.0)));
  CHECK(ray.dir.x > 0.0);
}

TEST_CASE("camera: panoramic spans 180 degrees horizontally", "[render]") {
  CameraDesc desc;
  desc.kind = CameraKind::panoramic;
  const Camera cam = make_camera(desc);
  Ray left, right;
  REQUIRE(camera_ray(cam, 0.0, 300.0, 800, 600, left));
  REQUIRE(camera_ray(cam, 800.0, 300.0, 800, 600, right));
  CHECK(left.dir.x == Approx(-1.0));
  CHECK(right.dir.x == Approx(1.0));
}

TEST_CASE("focal blur: chdtri inverts the chi-square tail", "[render]") {
  // Two degrees of freedom: the tail is exp(-x/2), so x = -2 ln y.
  CHECK(inverse_chi_square_complement(2.0, 0.9) == Approx(-2.0 * std::log(0.9)).epsilon(1e-9));
  CHECK(inverse_chi_square_complement(2.0, 0.05) == Approx(-2.0 * std::log(0.05)).epsilon(1e-9));
  // Tabled quantiles: chi-square(1) 10 % point 0.01579, chi-square(10) median 9.342.
  CHECK(inverse_chi_square_complement(1.0, 0.9) == Approx(0.015791).epsilon(1e-4));
  CHECK(inverse_chi_square_complement(10.0, 0.5) == Approx(9.34182).epsilon(1e-5));
  CHECK(inverse_chi_square_complement(30.0, 0.95) == Approx(18.4927).epsilon(1e-5));
}

TEST_CASE("focal blur: lens grids, rounds and thresholds follow POV-Ray's rules", "[render]") {
  CameraDesc desc;
  desc.aperture = 0.5;
  desc.location = {0, 0, -5};
  desc.look_at = {0, 0, 0};
  desc.has_look_at = true;
  for (int n : {1, 3, 4, 6, 7, 12, 19, 25, 37, 40, 100}) {
    desc.blur_samples = n;
    const Camera cam = make_camera(desc);
    REQUIRE(cam.blur);
    const FocalBlur& b = *cam.blur;
    INFO("blur_samples " << n);
    REQUIRE(int(b.grid.size()) == n);
    for (const glm::dvec2& v : b.grid) CHECK(glm::dot(v, v) <= 0.25 + 1e-12);  // inside the aperture
    // The hex grids' rounds add up to the grid; the others trace 4 a round.
    int sum = 0;
    for (int r : b.rounds) sum += r;
    CHECK(sum == (n >= 37 ? 37 : n >= 19 ? 19 : n >= 7 ? 7 : 0));
    const bool exact_hex = n == 7 || n == 19 || n == 37;
    if (!exact_hex) CHECK(b.max_jitter == Approx(0.5 / std::sqrt(double(n))));
    // No two lens positions coincide.
    for (size_t i = 0; i < b.grid.size(); i++)
      for (size_t j = i + 1; j < b.grid.size(); j++) CHECK(glm::length(b.grid[i] - b.grid[j]) > 1e-6);
    if (n > 1) {
      // Thresholds grow with the sample count and reach `variance` at max - 1 samples.
      CHECK(b.threshold[size_t(n - 2)] == Approx(desc.variance));
      for (int i = 1; i < n; i++) CHECK(b.threshold[size_t(i)] > b.threshold[size_t(i - 1)]);
    }
  }
  // The hex grid of 7: a centre and six neighbours one spacing away.
  desc.blur_samples = 7;
  const FocalBlur b = *make_camera(desc).blur;
  CHECK(glm::length(b.grid[0]) == Approx(0.0).margin(1e-12));
  for (int i = 1; i < 7; i++) CHECK(glm::length(b.grid[size_t(i)]) == Approx(0.5 / std::sqrt(3.0)));
  CHECK(b.max_jitter == Approx(0.25 / std::sqrt(3.0)));
  // Without aperture or samples there is no blur.
  desc.aperture = 0.0;
  CHECK_FALSE(make_camera(desc).blur);
}

TEST_CASE("focal blur: rays from every lens point meet on the focal plane", "[render]") {
  CameraDesc desc;
  desc.location = {0, 1, -5};
  desc.look_at = {0, 1, 0};
  desc.has_look_at = true;
  desc.aperture = 0.8;
  desc.blur_samples = 19;
  desc.focal_point = Vec3(0.3, 2, 3);
  const Camera cam = make_camera(desc);
  // POV-Ray's focal plane is perpendicular to the view, |focal_point - location| ahead.
  const double plane_z = -5.0 + glm::length(*desc.focal_point - desc.location);
  Ray centre;
  REQUIRE(camera_ray(cam, 13.0, 7.0, 40, 30, centre));
  const Vec3 target = centre.origin + centre.dir * ((plane_z - centre.origin.z) / centre.dir.z);
  for (const glm::dvec2& lens : cam.blur->grid) {
    Ray ray;
    REQUIRE(camera_ray(cam, 13.0, 7.0, 40, 30, ray, &lens));
    CHECK(glm::length(ray.dir) == Approx(1.0));
    CHECK(glm::length(ray.origin - cam.location) <= 0.4 + 1e-9);  // on the aperture
    const Vec3 at = ray.origin + ray.dir * ((plane_z - ray.origin.z) / ray.dir.z);
    CHECK(glm::length(at - target) == Approx(0.0).margin(1e-9));
  }
  // Without focal_point the focal plane is the image plane: |direction| ahead.
  desc.focal_point.reset();
  const Camera plain = make_camera(desc);
  CHECK(plain.blur->focal_scale == Approx(1.0));
}

TEST_CASE("camera normal: bends ray directions by the pattern at the image point", "[render]") {
  CameraDesc desc;
  const Camera straight = make_camera(desc);
  NormalDesc n;
  n.pattern.kind = PatternKind::bumps;
  n.amount = 0.5;
  desc.normal = n;
  const Camera bent = make_camera(desc);
  int changed = 0;
  for (int i = 0; i < 8; i++) {
    Ray a, b;
    REQUIRE(camera_ray(straight, i + 0.5, 3.5, 8, 8, a));
    REQUIRE(camera_ray(bent, i + 0.5, 3.5, 8, 8, b));
    CHECK(glm::length(b.dir) == Approx(1.0));
    CHECK(a.origin == b.origin);
    if (glm::length(a.dir - b.dir) > 1e-6) changed++;
  }
  CHECK(changed >= 6);
}

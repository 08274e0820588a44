#include "render/camera.h"

#include <catch2/catch.hpp>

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

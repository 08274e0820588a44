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
  const Ray ray = camera_ray(cam, 0.5, 0.5, 2, 2);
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
  const Ray a = camera_ray(cam, 0.5, 0.5, 4, 4), b = camera_ray(cam, 3.5, 3.5, 4, 4);
  CHECK(a.dir == b.dir);
  CHECK(a.origin != b.origin);
}

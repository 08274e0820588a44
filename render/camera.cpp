#include "render/camera.h"

#include <cmath>

namespace solidray {

// POV-Ray's EPSILON, used to detect a degenerate sky × direction.
constexpr double kCameraEpsilon = 1e-10;

Camera make_camera(const CameraDesc& desc) {
  Camera cam;
  cam.kind = desc.kind;
  cam.location = desc.location;
  cam.direction = desc.direction;
  cam.right = desc.right;
  cam.up = desc.up;

  if (desc.has_angle && desc.angle > 0.0 && desc.angle < 180.0) {
    const double half = glm::radians(desc.angle) / 2.0;
    cam.direction = glm::normalize(cam.direction) * (0.5 * glm::length(cam.right) / std::tan(half));
  }

  if (desc.has_look_at) {
    const double direction_length = glm::length(cam.direction);
    const double up_length = glm::length(cam.up);
    const double right_length = glm::length(cam.right);
    // The sign of (up × direction)·right records whether the user asked for a left- or
    // right-handed frame (right = -x flips it); look_at keeps that choice.
    const double handedness = glm::dot(glm::cross(cam.up, cam.direction), cam.right);
    Vec3 dir = desc.look_at - cam.location;
    if (glm::dot(dir, dir) >= kCameraEpsilon) {
      dir = glm::normalize(dir);
      Vec3 right = glm::cross(desc.sky, dir);
      if (glm::all(glm::lessThan(glm::abs(right), Vec3(kCameraEpsilon)))) right = cam.right;
      right = glm::normalize(right);
      cam.up = glm::cross(dir, right) * up_length;
      cam.direction = dir * direction_length;
      cam.right = right * (handedness > 0.0 ? right_length : -right_length);
    }
  }

  if (cam.kind == CameraKind::orthographic && ((!desc.has_up && !desc.has_right) || desc.has_angle)) {
    // Without explicit up/right (or with an angle) an orthographic view is as wide at the
    // look_at distance as the perspective one would be.
    const double scale = glm::length(desc.look_at - desc.location) / glm::length(cam.direction);
    if (std::isfinite(scale) && scale > 0.0) {
      cam.right *= scale;
      cam.up *= scale;
    }
  }

  const Mat4& m = desc.transform.m;
  cam.location = apply_point(m, cam.location);
  cam.direction = apply_vector(m, cam.direction);
  cam.right = apply_vector(m, cam.right);
  cam.up = apply_vector(m, cam.up);
  return cam;
}

Ray camera_ray(const Camera& cam, double px, double py, int width, int height) {
  const double x0 = px / width - 0.5;
  const double y0 = 0.5 - py / height;
  if (cam.kind == CameraKind::orthographic)
    return {cam.location + x0 * cam.right + y0 * cam.up, glm::normalize(cam.direction)};
  return {cam.location, glm::normalize(cam.direction + x0 * cam.right + y0 * cam.up)};
}

}  // namespace solidray

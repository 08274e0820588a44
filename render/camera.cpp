#include "render/camera.h"

#include <cmath>

namespace solidray {

// POV-Ray's EPSILON, used to detect a degenerate sky × direction.
constexpr double kCameraEpsilon = 1e-10;

Camera make_camera(const CameraDesc& desc) {
  Camera cam;
  cam.kind = desc.kind;
  cam.angle = desc.angle;
  cam.h_angle = desc.h_angle;
  cam.v_angle = desc.v_angle;
  cam.location = desc.location;
  cam.direction = desc.direction;
  cam.right = desc.right;
  cam.up = desc.up;

  const bool planar = desc.kind == CameraKind::perspective || desc.kind == CameraKind::orthographic;
  if (planar && desc.has_angle && desc.angle > 0.0 && desc.angle < 180.0) {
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

bool camera_ray(const Camera& cam, double px, double py, int width, int height, Ray& ray) {
  // Image position in [-0.5, 0.5], y up.
  double x0 = px / width - 0.5;
  double y0 = 0.5 - py / height;
  ray.origin = cam.location;
  // The angular projections use unit axes and POV-Ray's aspect ratio of their lengths.
  const double right_length = glm::length(cam.right), up_length = glm::length(cam.up);
  const Vec3 r = cam.right / right_length, u = cam.up / up_length, d = glm::normalize(cam.direction);
  switch (cam.kind) {
    case CameraKind::perspective:
      ray.dir = cam.direction + x0 * cam.right + y0 * cam.up;
      break;
    case CameraKind::orthographic:
      ray.origin = cam.location + x0 * cam.right + y0 * cam.up;
      ray.dir = cam.direction;
      break;
    case CameraKind::fisheye:
    case CameraKind::omnimax: {
      x0 *= 2.0, y0 *= 2.0;
      if (cam.kind == CameraKind::fisheye) {
        x0 *= right_length, y0 *= up_length;
      } else {
        const double aspect = right_length / up_length;
        if (aspect > 1.0) {
          if (aspect > 1.283458) {
            x0 *= aspect / 1.283458;
            y0 = (y0 - 1.0) / 1.283458 + 1.0;
          } else {
            y0 = (y0 - 1.0) / aspect + 1.0;
          }
        } else {
          y0 /= aspect;
        }
      }
      const double rad = std::sqrt(x0 * x0 + y0 * y0);
      if (rad > 1.0) return false;
      const double phi = rad == 0.0 ? 0.0 : (x0 < 0.0 ? kPi - std::asin(y0 / rad) : std::asin(y0 / rad));
      const double theta = cam.kind == CameraKind::fisheye
                               ? rad * glm::radians(cam.angle) / 2.0
                               : 1.411269 * rad - 0.09439 * std::pow(rad, 3) + 0.25674 * std::pow(rad, 5);
      if (cam.kind == CameraKind::omnimax && std::sin(phi) * std::sin(theta) < std::tan(glm::radians(135.0)) * std::cos(theta))
        return false;
      ray.dir = std::cos(phi) * std::sin(theta) * r + std::sin(phi) * std::sin(theta) * u + std::cos(theta) * d;
      break;
    }
    case CameraKind::ultra_wide_angle: {
      const double ax = x0 * glm::radians(cam.angle), ay = y0 * glm::radians(cam.angle) * (up_length / right_length);
      ray.dir = std::sin(ax) * r + std::sin(ay) * u + std::cos(ax) * std::cos(ay) * d;
      break;
    }
    case CameraKind::panoramic: {
      const double ax = (1.0 - (x0 + 0.5)) * kPi, ay = kPi * y0;
      const double ty = std::abs(kPi / 2.0 - std::abs(ay)) < 1e-10 ? (ay > 0.0 ? 2e10 : -2e10) : std::tan(ay);
      ray.dir = std::cos(ax) * cam.right + ty * cam.up + std::sin(ax) * cam.direction;
      break;
    }
    case CameraKind::spherical: {
      // Latitude about right, then longitude about up (POV's axis rotations).
      const double lat = y0 * glm::radians(cam.v_angle), lon = x0 * glm::radians(cam.h_angle);
      const Vec3 v = glm::cos(-lat) * cam.direction + glm::sin(-lat) * glm::cross(r, cam.direction) +
                     (1.0 - glm::cos(-lat)) * glm::dot(r, cam.direction) * r;
      ray.dir = glm::cos(lon) * v + glm::sin(lon) * glm::cross(u, v) + (1.0 - glm::cos(lon)) * glm::dot(u, v) * u;
      break;
    }
    case CameraKind::cylinder1:
      ray.dir = std::sin(x0 * glm::radians(cam.angle)) * r + y0 * up_length * u + std::cos(x0 * glm::radians(cam.angle)) * d;
      break;
    case CameraKind::cylinder2:
      ray.dir = x0 * right_length * r + std::sin(y0 * glm::radians(cam.angle)) * u + std::cos(y0 * glm::radians(cam.angle)) * d;
      break;
    case CameraKind::cylinder3:
      ray.dir = std::sin(x0 * glm::radians(cam.angle)) * r + std::cos(x0 * glm::radians(cam.angle)) * d;
      ray.origin = cam.location + y0 * up_length * u;
      break;
    case CameraKind::cylinder4:
      ray.dir = std::sin(y0 * glm::radians(cam.angle)) * u + std::cos(y0 * glm::radians(cam.angle)) * d;
      ray.origin = cam.location + x0 * right_length * r;
      break;
  }
  ray.dir = glm::normalize(ray.dir);
  return true;
}

}  // namespace solidray

// Camera ray generation the way POV-Ray 3.7 sets up and fires its camera.
#pragma once

#include "lang/scene.h"

namespace solidray {

// The camera after POV-Ray's modifier rules: rays start at location and go through
// direction + x0·right + y0·up with x0, y0 in [-0.5, 0.5].
struct Camera {
  CameraKind kind = CameraKind::perspective;
  double angle = 90.0;  // field of view of the angular projections, degrees
  double h_angle = 360.0, v_angle = 180.0;
  double aspect = 1.33;  // POV-Ray's per-projection ratio of the right and up lengths
  Vec3 location{0.0};
  Vec3 direction{0.0, 0.0, 1.0};
  Vec3 right{1.33, 0.0, 0.0};
  Vec3 up{0.0, 1.0, 0.0};
};

// Applies angle, then look_at (with sky and POV's handedness rule), then the orthographic
// rescale, then the camera transforms — POV-Ray's fixed order whatever the order in the file.
Camera make_camera(const CameraDesc& desc);
// World-space ray through image position (px, py) in pixels, (0,0) the top-left corner;
// pixel (i, j) is sampled at its centre (i + 0.5, j + 0.5). False where the projection has no
// ray (outside a fisheye's circle); POV-Ray leaves such pixels black.
bool camera_ray(const Camera& camera, double px, double py, int width, int height, Ray& ray);

}  // namespace solidray

// Camera ray generation the way POV-Ray 3.7 sets up and fires its camera.
#pragma once

#include "lang/scene.h"

#include <optional>
#include <vector>

namespace solidray {

// Focal blur as POV-Ray 3.7 sets it up (TracePixel::FocalBlurData), with lens positions of our
// own making: POV-Ray's rules for how many, in which rounds, and when to stop.
struct FocalBlur {
  double radius = 0.0;  // half the aperture
  int samples_max = 0, samples_min = 0;
  std::vector<glm::dvec2> grid;   // lens positions in [-0.5, 0.5]², in the order traced
  std::vector<int> rounds;        // samples traced before each confidence test; after them 4 a round
  std::vector<double> threshold;  // [n - 1]: the variance of the mean below which n samples do
  double max_jitter = 0.0;        // each lens position moves by up to this much per axis
  Vec3 x_perp{1.0, 0.0, 0.0}, y_perp{0.0, 1.0, 0.0};  // the lens axes
  double focal_scale = 1.0;       // focal distance / |direction|
};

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
  std::optional<FocalBlur> blur;             // aperture and blur_samples given
  std::optional<NormalDesc> normal;          // camera normal { }
  std::vector<NormalDesc> normal_pool;       // what its normal_map entries index
  // mesh_camera: its meshes, how far along the face normal rays start (location z), whether they
  // go against the normals (direction z < 0), the face count of meshes 0..k together, and for
  // distribution 3 POV-Ray's 10 x 10 cells of uv space with the faces of the first mesh whose uv
  // box reaches each, ascending.
  std::shared_ptr<const MeshCameraDesc> mesh;
  double mesh_offset = 0.0;
  bool mesh_reverse = false;
  std::vector<int> mesh_face_ends;
  std::vector<std::vector<int>> mesh_uv_cells;
};

// Applies angle, then look_at (with sky and POV's handedness rule), then the orthographic
// rescale, then the camera transforms — POV-Ray's fixed order whatever the order in the file.
// `normal_pool` is the scene's (SceneDesc::normal_pool), for a camera normal's normal_map.
Camera make_camera(const CameraDesc& desc, const std::vector<NormalDesc>& normal_pool = {});
// World-space ray through image position (px, py) in pixels, (0,0) the top-left corner;
// pixel (i, j) is sampled at its centre (i + 0.5, j + 0.5). False where the projection has no
// ray (outside a fisheye's circle); POV-Ray leaves such pixels black. `lens`: with focal blur,
// the point of the aperture the ray starts from, in aperture radii (POV's JitterCameraRay).
bool camera_ray(const Camera& camera, double px, double py, int width, int height, Ray& ray,
                const glm::dvec2* lens = nullptr);
// A mesh_camera's ray `number` (below rays_per_pixel) for image position (px, py), as POV-Ray
// 3.7's CreateCameraRay makes it; false where no face gives one (POV-Ray then traces nothing).
bool mesh_camera_ray(const Camera& camera, double px, double py, int width, int height, int number, Ray& ray);

}  // namespace solidray

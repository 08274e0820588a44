// The scene description the parser builds and the renderer consumes: camera, lights, materials
// and geometry, all with POV-Ray 3.7's defaults.
#pragma once

#include "geometry/shapes.h"

#include <string>
#include <vector>

namespace solidray {

// A POV-Ray colour: rgb plus filter (coloured transparency) and transmit (plain transparency).
struct Color {
  Vec3 rgb{0.0};
  double filter = 0.0;
  double transmit = 0.0;
};

// pigment { ... }; a solid colour for now (patterns extend this). Default: black.
struct Pigment {
  Color color;
};

// finish { ... } with POV-Ray 3.7 defaults.
struct Finish {
  Vec3 ambient{0.1};
  Vec3 emission{0.0};
  double diffuse = 0.6;
  double brilliance = 1.0;
  double phong = 0.0;
  double phong_size = 40.0;
  double specular = 0.0;
  double roughness = 0.05;
  double metallic = 0.0;
  Vec3 reflection_min{0.0};
  Vec3 reflection_max{0.0};
  double reflection_falloff = 1.0;
  double reflection_exponent = 1.0;
  double reflection_metallic = 0.0;
  bool fresnel = false;
  bool conserve_energy = false;
};

// interior { ... }: index of refraction and fading inside the object.
struct Interior {
  double ior = 1.0;
  double fade_distance = 0.0;
  double fade_power = 0.0;
  Vec3 fade_color{0.0};
};

// One texture layer.
struct Texture {
  Pigment pigment;
  Finish finish;
};

// What an object's surface and inside look like: layered textures (first = top) and an interior.
struct Material {
  std::vector<Texture> layers{Texture{}};
  Interior interior;
};

enum class CameraKind { perspective, orthographic };

// camera { ... } as written; render/camera.h turns it into ray-generation vectors.
struct CameraDesc {
  CameraKind kind = CameraKind::perspective;
  Vec3 location{0.0, 0.0, 0.0};
  Vec3 direction{0.0, 0.0, 1.0};
  Vec3 right{1.33, 0.0, 0.0};
  Vec3 up{0.0, 1.0, 0.0};
  Vec3 sky{0.0, 1.0, 0.0};
  Vec3 look_at{0.0, 0.0, 1.0};
  double angle = 0.0;  // degrees; used when has_angle
  bool has_angle = false;
  bool has_look_at = false;
  bool has_up = false;
  bool has_right = false;
  Transform transform;  // camera transforms, applied last
};

enum class LightKind { point, spotlight, parallel };

// light_source { ... }.
struct LightDesc {
  LightKind kind = LightKind::point;
  Vec3 position{0.0};
  Vec3 color{1.0};
  Vec3 point_at{0.0, 0.0, 1.0};
  double radius = 30.0;    // spotlight, degrees
  double falloff = 45.0;   // spotlight, degrees
  double tightness = 0.0;  // spotlight
  double fade_distance = 0.0;
  double fade_power = 0.0;
  bool shadowless = false;
};

// global_settings { ... }.
struct GlobalSettings {
  double assumed_gamma = 1.0;
  int max_trace_level = 5;
  double adc_bailout = 1.0 / 255.0;
  Vec3 ambient_light{1.0};
  bool has_assumed_gamma = false;  // false: not written (a pre-3.7 scene then gets no gamma handling)
};

// The whole scene.
struct SceneDesc {
  CameraDesc camera;
  std::vector<LightDesc> lights;
  std::vector<Material> materials;  // Shape::material indexes this
  ShapeSet shapes;
  Color background{Vec3(0.0), 0.0, 1.0};  // POV default rgbt <0,0,0,1>: black when composited
  GlobalSettings settings;
  double version = 3.7;
  bool has_version = false;  // false: no #version; with no assumed_gamma POV-Ray 3.7 then turns gamma off
};

}  // namespace solidray

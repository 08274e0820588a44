// The scene description the parser builds and the renderer consumes: camera, lights, materials
// and geometry, all with POV-Ray 3.7's defaults.
#pragma once

#include "geometry/shapes.h"
#include "lang/media.h"
#include "lang/pattern.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace solidray {

// pigment { ... }: a solid colour or a pattern with its colour map (lang/pattern.h).
using Pigment = PigmentDesc;

// finish { ... } with POV-Ray 3.7 defaults.
struct Finish {
  Vec3 ambient{0.1};
  Vec3 emission{0.0};
  double diffuse = 0.6;
  // `diffuse A, B`: B lights the side facing away from a light (POV-Ray 3.7's backside
  // illumination), by |N·L|^brilliance, with no highlights. 0: none.
  double diffuse_back = 0.0;
  // The values as written, before `diffuse albedo` scaled them by (brilliance + 1) / 2: radiosity
  // uses these (POV-Ray's RawDiffuse and RawDiffuseBack).
  double raw_diffuse = 0.6;
  double raw_diffuse_back = 0.0;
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
  // irid { amount [thickness F] [turbulence F] }: thin-film interference tinting direct light
  // and reflections (POV-Ray's ComputeIridColour).
  double irid = 0.0;
  double irid_thickness = 0.0;
  double irid_turbulence = 0.0;
  // crand C: each light's diffuse intensity less a random share of up to C (POV-Ray draws from a
  // per-thread random sequence; solidray hashes the point and the light, so threads cannot change it).
  double crand = 0.0;
};

// interior { ... }: index of refraction and fading inside the object.
struct Interior {
  double ior = 1.0;
  double fade_distance = 0.0;
  double fade_power = 0.0;
  Vec3 fade_color{0.0};
  // POV-Ray's fake caustics: `caustics C` stored as 45·C (POV's scale); shadow rays through the
  // surface are brightened by 1 + |N·D|^caustics. 0: none.
  double caustics = 0.0;
  // POV-Ray's dispersion: refraction split into dispersion_samples wavelength bands, the index
  // of refraction times dispersion^(-(λ - 555 nm) / 350 nm) for each (1: none).
  double dispersion = 1.0;
  int dispersion_samples = 7;
  std::vector<MediaDesc> media;  // media { } blocks, added together (lang/media.h)
};

// One texture layer.
struct Texture {
  Pigment pigment;
  Finish finish;
  std::shared_ptr<const NormalDesc> normal;  // a normal { } perturbing the shading normal, or null
};

// Index value meaning "no texture".
constexpr int kNoTexture = -1;

// The depth of texture_map entries render/trace.cpp shades: the top texture at depth 0, its
// entries at 1, theirs at 2 ... below kMaxTextureNesting. So at most kMaxTextureNesting - 1
// patterned textures (texture_map, texture lists) may enclose one another; the parser refuses more.
constexpr int kMaxTextureNesting = 16;

// One `texture_map` entry (or one texture of a `checker texture{A} texture{B}` list): at pattern
// value `value`, the texture `SceneDesc::texture_pool[texture]`.
struct TextureMapEntry {
  double value = 0.0;
  int texture = kNoTexture;
};

// What an object's surface and inside look like: layered textures (first = top) and an interior.
// A patterned texture (`texture { gradient x texture_map { ... } }`) has a pattern and a map
// instead of layers; POV-Ray shades each neighbouring entry in full (lights, reflection,
// refraction) and mixes the two results by the pattern value. It cannot be layered.
struct Material {
  std::vector<Texture> layers{Texture{}};  // plain texture: used when texture_map is empty
  std::shared_ptr<PatternDesc> pattern;    // patterned texture: the pattern choosing the entries
                                           // (null for a plain one: most materials of a big scene)
  std::vector<TextureMapEntry> texture_map;  // non-empty: a patterned texture
  Interior interior;                       // unused for the textures in SceneDesc::texture_pool
  bool hollow = false;                     // the object is `hollow` (POV-Ray keeps it in the
                                           // interior): fog goes on inside it
  bool double_illuminate = false;          // lit from both sides (POV-Ray's double_illuminate)
  int interior_texture = kNoTexture;       // texture_pool index used where a ray meets the surface
                                           // from inside (interior_texture { }); kNoTexture: none
  int light_group = 0;                     // the innermost light_group the object is in (0: none):
                                           // that group's lights light it
  bool global_lights = true;               // lit by the global lights (false in a light_group
                                           // unless the outermost group says global_lights on)
};

enum class CameraKind {
  perspective,
  orthographic,
  fisheye,
  ultra_wide_angle,
  omnimax,
  panoramic,
  spherical,
  cylinder1,  // cylinder 1: vertical axis
  cylinder2,  // cylinder 2: horizontal axis
  cylinder3,  // cylinder 3: vertical axis, parallel rays across
  cylinder4,  // cylinder 4: horizontal axis, parallel rays up
};

// One mesh of a mesh_camera: its faces in POV-Ray's order (a mesh's degenerate triangles
// dropped, as POV-Ray drops them) and its transform.
struct MeshCameraMesh {
  std::shared_ptr<const Mesh> mesh;  // shared with the object it came from (no copy per use)
  std::vector<int> faces;            // indices into mesh->faces when some were dropped; empty: all
  Transform transform;               // world_from_object
};

// mesh_camera { rays_per_pixel, distribution_type [, max_distance] mesh { } ... [smooth] }:
// POV-Ray 3.7's camera whose rays start on mesh faces (render/camera.cpp says how).
struct MeshCameraDesc {
  int rays_per_pixel = 1;
  int distribution = 0;  // 0 to 3
  bool smooth = false;   // distribution 3: the vertex normals interpolated
  std::vector<MeshCameraMesh> meshes;
};

// camera { ... } as written; render/camera.h turns it into ray-generation vectors.
struct CameraDesc {
  CameraKind kind = CameraKind::perspective;
  Vec3 location{0.0, 0.0, 0.0};
  Vec3 direction{0.0, 0.0, 1.0};
  Vec3 right{1.33, 0.0, 0.0};
  Vec3 up{0.0, 1.0, 0.0};
  Vec3 sky{0.0, 1.0, 0.0};
  Vec3 look_at{0.0, 0.0, 1.0};
  double angle = 90.0;     // degrees; POV-Ray's default for the non-perspective projections
  double h_angle = 360.0;  // spherical: horizontal and vertical field of view
  double v_angle = 180.0;
  bool has_angle = false;
  bool has_look_at = false;
  bool has_up = false;
  bool has_right = false;
  Transform transform;  // camera transforms, applied last
  // Focal blur: on when aperture != 0 and blur_samples > 0 (POV-Ray's defaults below).
  double aperture = 0.0;
  int blur_samples = 0;      // the most samples per pixel
  int blur_samples_min = 0;  // the fewest before the confidence test may stop them
  double confidence = 0.9;
  double variance = 1.0 / 10000.0;
  std::optional<Vec3> focal_point;  // unset: the focal plane is the image plane
  std::optional<NormalDesc> normal;  // camera normal { }: perturbs the ray directions
  std::shared_ptr<const MeshCameraDesc> mesh_camera;  // set: a mesh_camera (the kind is not used)
};

enum class LightKind { point, spotlight, cylinder };

// light_source { ... }. The `spotlight` keyword sets radius 30, falloff 45 (degrees) and
// `cylinder` sets radius 0.75, falloff 1 (units), tightness 0 and parallel, as in POV-Ray.
struct LightDesc {
  LightKind kind = LightKind::point;
  Vec3 position{0.0};
  Vec3 color{1.0};
  Vec3 point_at{0.0, 0.0, 1.0};
  double radius = 30.0;
  double falloff = 45.0;
  double tightness = 0.0;
  bool parallel = false;
  double fade_distance = 0.0;
  double fade_power = 0.0;
  bool shadowless = false;
  // area_light <axis1>, <axis2>, size1, size2 [adaptive N] [jitter] [circular] [orient]
  bool area_light = false;
  Vec3 area_axis1{0.0, 0.0, 1.0};
  Vec3 area_axis2{0.0, 1.0, 0.0};
  int area_size1 = 1;
  int area_size2 = 1;
  int adaptive = 100;  // POV-Ray's default: the full grid
  bool jitter = false;  // each grid sample moves by up to ±½ cell, by a hash of point and sample
  bool circular = false;
  bool orient = false;
  bool area_illumination = false;
  int group = 0;  // the light_group it lights (0: a global light, which lights every object)
  bool media_interaction = true;   // the light scatters in media toward the eye
  bool media_attenuation = false;  // media between the light and a point dim it (atmosphere)
  uint32_t photon_flags = 0;  // light_source { photons { ... } }: LightPhotonFlags
  // projected_through { OBJ }: the light reaches only points whose ray to it meets the object, and
  // only what lies before that meeting shadows it (POV-Ray's Projected_Through_Object); or null.
  std::shared_ptr<const CompiledObject> projected_through;
  Transform projected_transform;  // world_from_object of that object: the light's transforms after it
};

// The items of a light's photons { } block (POV-Ray's PH_* flags of a light).
enum LightPhotonFlags : uint32_t {
  kLightPhotonRefractOn = 1u << 0,
  kLightPhotonRefractOff = 1u << 1,
  kLightPhotonReflectOn = 1u << 2,
  kLightPhotonReflectOff = 1u << 3,
  kLightPhotonAreaLight = 1u << 4,  // shoot from every area-light grid point
};

// global_settings { ... }.
// global_settings { radiosity { ... } }: POV-Ray 3.7's radiosity, its defaults (radiosity.h).
struct RadiositySettings {
  bool enabled = false;
  double brightness = 1.0;
  int count = 35;                // sample rays per gather at the top bounce
  int direction_pool = 1600;     // count's second value: the length of the direction sequence
  double error_bound = 1.8;
  double gray_threshold = 0.0;
  double low_error_factor = 0.5;  // error_bound is scaled by it during the pretrace
  double minimum_reuse = 0.015;
  double maximum_reuse = 0.2;
  int nearest_count = 5;
  int nearest_count_pretrace = 0;  // nearest_count's second value (adaptive pretrace); 0: off
  int recursion_limit = 2;
  double max_sample = -1.0;  // <= 0: no limit on a sample ray's brightness
  double adc_bailout = 0.01;
  bool normal = false;  // gather about the perturbed normal
  bool media = false;
  double pretrace_start = 0.08;
  double pretrace_end = 0.04;
  bool always_sample = false;
};

// global_settings { photons { ... } }: POV-Ray 3.7's photon map settings, its defaults (parse.cpp).
struct PhotonSettings {
  bool enabled = false;
  double spacing = 1.0;        // surface separation of photons at a distance of 1 unit
  int count = 0;               // > 0: spacing is derived from an estimate of the photons shot
  int gather_min = 20;
  int gather_max = 100;
  double jitter = 0.4;
  int max_trace_level = -1;    // -1: global_settings' max_trace_level
  double adc_bailout = -1.0;   // < 0: global_settings' adc_bailout
  double autostop = 0.5;
  double expand_tolerance = 0.2;
  int expand_min = 35;
  double radius = -1.0;        // gather radius; <= 0: estimated from the map
  double radius_multiplier = 1.0;
  int media_steps = 0;         // media photons: 0 off (solidray stores none)
  std::string save_file;       // written below the output folder
  std::string load_file;
};

// One photon target object: which shape (a compact sphere's index in ShapeSet::spheres when
// `sphere`) and its `target` spacing multiplier.
struct PhotonTargetDesc {
  bool sphere = false;
  int index = -1;
  double spacing = 1.0;
};

struct GlobalSettings {
  double assumed_gamma = 1.0;
  bool has_assumed_gamma = false;  // without it, #version < 3.7 scenes get no gamma handling
  int max_trace_level = 5;
  double adc_bailout = 1.0 / 255.0;
  Vec3 ambient_light{1.0};
  int noise_generator = 2;   // for every pattern that does not name its own
  int number_of_waves = 10;  // waves and ripples
  Vec3 irid_wavelength{0.70, 0.52, 0.48};  // POV-Ray 3.7's default (scene.cpp)
  RadiositySettings radiosity;
  PhotonSettings photons;
};

// sky_sphere { pigment ... [emission C] transforms }: pigments on the unit sphere of directions,
// the last one written on top, seen by every ray that hits nothing.
struct SkySphere {
  std::vector<PigmentDesc> pigments;
  Vec3 emission{1.0};
  Transform transform;
};

// fog { [fog_type 1|2] distance D color C [fog_offset F] [fog_alt F] [up V] }: constant fog, or
// ground fog (type 2) whose density falls off above fog_offset along `up`.
struct Fog {
  int type = 1;
  double distance = 0.0;
  Color color;
  double offset = 0.0;
  double alt = 1.0;
  Vec3 up{0.0, 1.0, 0.0};
  bool has_turbulence = false;  // turbulence, octaves, omega or lambda was written
  Turbulence turbulence;        // its amount scales the point where the turbulence is sampled
  double turb_depth = 0.5;      // how much of the fog the turbulence may remove
};

// rainbow { }: POV-Ray's rainbow with the values its parser derives (angles in radians).
struct Rainbow {
  Vec3 antisolar{0.0, 0.0, 1.0};  // `direction`, normalised: the centre of the bow
  Vec3 up{0.0, 1.0, 0.0};         // made perpendicular to antisolar
  Vec3 right{1.0, 0.0, 0.0};      // up × antisolar
  double angle = 0.0;             // the inner edge: `angle` - `width` / 2
  double width = 0.0;             // 0: no rainbow
  double distance = 1e7;          // the colour fades in as exp(-depth / distance) falls
  double jitter = 0.0;            // random spread of the colour-map index
  double arc_angle = 180.0;       // half of `arc_angle`; the default 180 (not converted) covers all
  double falloff_angle = 180.0;   // half of `falloff_angle`
  double falloff_width = 0.0;     // arc_angle - falloff_angle
  std::vector<ColorMapEntry> color_map;  // indexed 0 at the inner edge to 1 at the outer; empty: none
};

// The whole scene.
struct SceneDesc {
  CameraDesc camera;
  std::vector<LightDesc> lights;
  std::vector<Material> materials;  // Shape::material indexes this
  ShapeSet shapes;
  std::vector<PigmentDesc> pigment_pool;  // the pigments that pigment_map entries name
  std::vector<NormalDesc> normal_pool;    // the normals that normal_map entries name
  std::vector<Material> texture_pool;     // the textures that texture_map entries name
  // The materials of the multi-textured shapes (blobs with component textures, meshes with
  // texture lists), sorted by shape; kNoMaterial in `materials`: the shape's own.
  struct PartMaterials {
    int shape = kNoShape;
    std::vector<int> materials;  // by TextureWeight::part
    // Seen from inside, an interior_texture replaces the parts (POV-Ray's meshes; its blobs
    // blend their component textures on both sides).
    bool interior_texture_first = false;
  };
  std::vector<PartMaterials> part_materials;
  Color background{Vec3(0.0), 0.0, 1.0};
  std::optional<SkySphere> sky_sphere;
  std::vector<Fog> fogs;  // POV default rgbt <0,0,0,1>: black when composited
  std::vector<Rainbow> rainbows;  // in file order
  std::vector<MediaDesc> atmosphere;  // the scene-wide media (top-level media { })
  std::vector<PhotonTargetDesc> photon_targets;  // objects with photons { target }, in file order
  GlobalSettings settings;
  double version = 3.7;
  bool has_version = false;  // false: no #version; with no assumed_gamma POV-Ray 3.7 then turns gamma off
  bool uses_crand = false;   // some finish has crand > 0 (see sampled_features in render/session.h)
};

}  // namespace solidray

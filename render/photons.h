// Photon mapping as POV-Ray 3.7 does it (its lighting/photons.cpp, photonshootingtask.cpp,
// photonestimationtask.cpp): before the render, every light shoots photons at every photon
// target's bounding sphere on a fixed angular grid set by `spacing`; the photons that leave a
// target by refraction or reflection are stored where they land, in a kd-tree; the render then
// gathers the photons around each lit point and adds their light like that of a light source.
//
// Deterministic: the light-target pairs are shot in file order, and POV-Ray's random numbers
// (the start angle of each ring, the jitter, the sample photons of the radius estimate) are
// hashes of where they are used, so every render of a scene stores the same photons in the same
// order, whatever the thread count or tile order.
#pragma once

#include "geometry/math.h"
#include "lang/scene.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace solidray {

struct RenderScene;

// One stored photon: where it landed, the light it carries and the unit direction back towards
// where it came from.
struct Photon {
  Vec3 point{0.0};
  glm::vec3 color{0.0f};
  glm::vec3 from{0.0f};
};

// A gathered photon: its (flattened) squared distance and its index in the map.
using GatheredPhoton = std::pair<double, int>;

// Photons in a balanced kd-tree over one flat array (the median of each range is its node, split
// along the range's widest axis). Built once, then read-only.
class PhotonMap {
 public:
  PhotonMap() = default;
  // Builds the tree over the photons (reordering them).
  explicit PhotonMap(std::vector<Photon> photons);
  size_t size() const { return photons_.size(); }
  const Photon& operator[](int i) const { return photons_[size_t(i)]; }
  // POV-Ray's gatherPhotons: up to `max_count` photons within `radius` of p into `out` (a max
  // heap, unordered). With a normal the distance is flattened (d² grows by 16·|n·v|·d², so the
  // search region is a disc along the surface). Returns the radius used: `radius`, or when more
  // than max_count photons lie within it, that of the farthest one kept.
  double gather(const Vec3& p, double radius, int max_count, const Vec3* normal, std::vector<GatheredPhoton>& out) const;

 private:
  std::vector<Photon> photons_;  // tree order: range [lo, hi] has its node at (lo + hi) / 2
  std::vector<uint8_t> axis_;    // split axis of each node
  void build(int lo, int hi);
};

// The surface photon map and its gather radii (POV-Ray's setGatherOptions).
struct PhotonMaps {
  PhotonMap surface;
  double min_radius = 0.0;   // first gather radius
  double radius_step = 0.0;  // added on the expanding gather
  int64_t shot = 0;          // photons shot
  double spacing = 1.0;      // the global spacing used (after `count`'s estimate)
};

// What render/photons.cpp knows about the shapes: their photon flags (ShapeFlags' kPhoton* bits
// of the shape and its ancestors) and which photon target each belongs to.
struct PhotonTarget {
  Aabb box;             // POV-Ray's bounding box of the target, world space
  double spacing = 1.0;  // its `target` multiplier
  uint32_t flags = 0;
};
struct PhotonShapes {
  std::vector<uint32_t> flags;  // by Hit::shape
  std::vector<int> target;      // by Hit::shape: index into targets, or -1
  std::vector<PhotonTarget> targets;
};

// Reads the photon flags of every shape of the scene (before its geometry is built).
PhotonShapes photon_shapes_of(const SceneDesc& desc);

// Shoots the photons of a prepared scene and builds its maps (scene.photons is not read).
PhotonMaps shoot_photons(const RenderScene& scene);

// POV-Ray's gatherPhotonsAdaptive: gathers at the first radius, and once more at a larger one
// when too few were found, keeping the larger gather while the density stays about the same.
// Returns the radius of the gather kept in `out`.
double gather_photons(const PhotonMaps& maps, const PhotonSettings& settings, const Vec3& p, const Vec3& normal,
                      std::vector<GatheredPhoton>& out);

// The shading inputs of one texture layer that photon light needs.
struct PhotonSurface {
  const Finish* finish = nullptr;
  Vec3 pigment{0.0};
  Vec3 point{0.0};
  Vec3 raw_normal{0.0};    // geometric normal facing the ray
  Vec3 layer_normal{0.0};  // the layer's (perturbed) normal
  Vec3 eye_dir{0.0};       // direction of the ray that hit
  double opacity = 1.0;
  bool double_illuminate = false;
  bool highlights = true;  // false for radiosity rays
};

// POV-Ray's ComputePhotonDiffuseLight: diffuse, phong and specular light of the photons around
// the point, divided by the gathered disc's area. `scratch` is reused memory.
Vec3 photon_light(const PhotonMaps& maps, const PhotonSettings& settings, const PhotonSurface& s,
                  std::vector<GatheredPhoton>& scratch);

// POV-Ray's rule in ComputeShadowColour: a transparent blocker that photons were shot through
// (a target refracting them for this light) casts full shadow, as its light arrives by photons.
bool photon_blocks_shadow(const PhotonShapes& shapes, int blocker_shape, uint32_t light_photon_flags);

}  // namespace solidray

// Participating media along a ray segment, as POV-Ray 3.7 samples them (its MediaFunction):
// lit and unlit intervals, methods 1, 2 (regular, with a confidence test for extra samples) and
// 3 (adaptive, recursive), absorption, emission and light scattered toward the eye.
#pragma once

#include "lang/scene.h"

#include <cstdint>
#include <vector>

namespace solidray {

// What the integrator asks the tracer for at a sample point: the light reaching p from light
// `light` after shadows (TestShadow), and the unit direction from p toward it. Returns false
// when no light arrives (out of a spotlight's cone, or in full shadow).
class MediaLights {
 public:
  virtual bool light_at(int light, const Vec3& p, Vec3& to_light, Vec3& colour) = 0;

 protected:
  ~MediaLights() = default;
};

// One stretch of a ray through media: from origin along the unit direction dir for `depth`.
// Shadow rays only lose light (extinction); other rays also gain emission and scattered light.
struct MediaSegment {
  Vec3 origin{0.0};
  Vec3 dir{0.0, 0.0, 1.0};
  double depth = 0.0;
  bool shadow = false;
};

// One sampling interval of the segment (POV's MediaInterval), in world distance.
struct MediaInterval {
  bool lit = false;
  int samples = 0;
  double s0 = 0.0, s1 = 0.0, ds = 0.0;
  Vec3 od{0.0};   // summed optical depth
  Vec3 te{0.0};   // summed emission
  Vec3 te2{0.0};  // summed squared emission (methods 1 and 2: the variance test)
};

// Reused memory for one level of media evaluation (one per thread for camera-side rays, one
// for the shadow rays their samples send): no allocation per ray once grown.
struct MediaScratch {
  std::vector<const MediaDesc*> media;
  std::vector<int> lights;               // light indices that interact with media
  std::vector<double> light_s0, light_s1;  // the part of the segment each lights (same order)
  std::vector<double> sorted_s0, sorted_s1;
  struct Lit {
    bool lit;
    double s0, s1;
  };
  std::vector<Lit> lit;
  std::vector<MediaInterval> intervals;
  std::vector<double> thresholds;  // the variance thresholds of the confidence test ...
  const MediaDesc* threshold_media = nullptr;  // ... of this medium
  uint64_t random = 0;             // state of the jitter / method 1 random numbers
};

// What lies at the end of a segment, seen through the media: `colour` attenuated plus the
// light the media add. `transmittance` is multiplied by the greyscale of the attenuation, as
// POV-Ray keeps an alpha channel. `lights` may be null for shadow segments.
Vec3 apply_media(const std::vector<const MediaDesc*>& media, const MediaSegment& segment, const SceneDesc& scene,
                 MediaLights* lights, MediaScratch& scratch, const Vec3& colour, double& transmittance);

// The density_file pattern at a point (POV's density_pattern): 0 outside the unit cube; inside,
// the voxel there (interpolate 0), trilinear (1) or tricubic (2) interpolation that wraps
// around the grid as POV-Ray's does.
double density_file_value(const DensityFile& file, int interpolate, const Vec3& p);

// The variance thresholds of POV-Ray's confidence test for a medium (Media::PostProcess): one
// per sample count 1..max_samples, from the inverse chi-square distribution.
std::vector<double> media_sample_thresholds(const MediaDesc& media);


}  // namespace solidray

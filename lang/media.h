// media { }: POV-Ray 3.7's participating media, as the parser describes it (render/media.h
// integrates it along rays). Plain values with POV-Ray's defaults.
#pragma once

#include "lang/pattern.h"

#include <vector>

namespace solidray {

// scattering { type, colour ... }: how a medium scatters light toward the eye (POV's types 1-5).
enum class ScatteringType { isotropic = 1, mie_hazy = 2, mie_murky = 3, rayleigh = 4, henyey_greenstein = 5 };

// One media { } block, with the defaults of scenes of version 3.5 and later (method 3, one
// interval, 10 samples); Parser::parse_media applies the older defaults for earlier versions.
struct MediaDesc {
  int method = 3;         // 1: random samples, 2: stratified (jitter), 3: adaptive (POV-Ray 3.5+)
  int intervals = 1;
  int min_samples = 10;   // `samples min, max`
  int max_samples = 10;
  double jitter = 0.0;
  double aa_threshold = 0.1;
  int aa_level = 3;
  double confidence = 0.9;        // methods 1 and 2: extra samples until the variance is small
  double variance = 1.0 / 128.0;
  double ratio = 0.9;             // share of the intervals given to lit parts of the ray
  Vec3 absorption{0.0};
  Vec3 emission{0.0};
  Vec3 scattering{0.0};
  ScatteringType type = ScatteringType::isotropic;
  double eccentricity = 0.0;  // type 5 only
  double extinction = 1.0;    // how much scattering also removes light (POV's sc_ext)
  // density { } blocks, multiplied together; empty: density 1 everywhere.
  std::vector<PigmentDesc> density;
};

// The extinction coefficient of a medium: absorption plus the scattering that `extinction` counts.
inline Vec3 media_extinction(const MediaDesc& m) { return m.absorption + m.extinction * m.scattering; }

}  // namespace solidray

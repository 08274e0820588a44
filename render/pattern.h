// Evaluation of POV-Ray 3.7 patterns, pigments and normal perturbations described in lang/pattern.h.
// All inputs are world-space points and normals; the pattern's own transform maps them into
// pattern space. Functions are pure and thread-safe.
#pragma once

#include <vector>

#include "geometry/math.h"
#include "lang/pattern.h"

namespace solidray {

// The surface a pattern is evaluated on, for the patterns that read it (slope): the hit point and
// the normal facing the ray, both in world space (POV-Ray's IPoint and PNormal).
struct SurfacePoint {
  Vec3 point{0.0};
  Vec3 normal{0.0, 1.0, 0.0};
};

// Pattern value at a world point, after POV's order: transforms and warp{} blocks (last written
// first), classic turbulence, pattern, frequency/phase, wave type. Usually in [0,1]; the colour-list
// patterns give entry indices (checker/brick 0-1, hexagon 0-2, square 0-3, triangular/cubic 0-5).
double pattern_value(const PatternDesc& pattern, const Vec3& world_point);
// The world point mapped into pattern space (transforms, warps, classic turbulence).
Vec3 pattern_point(const PatternDesc& pattern, const Vec3& world_point);
// Pattern value at a point already in (warped) pattern space; `surface` is the surface being
// shaded, or null off surfaces (media, functions), where slope is 0 as in POV-Ray.
double pattern_value_local(const PatternDesc& pattern, const Vec3& pattern_point,
                           const SurfacePoint* surface = nullptr);

// Where a pattern value falls in a map (POV's Search_Blend_Map): blend entry `prev` into `cur`
// with weight `weight` of `cur`; prev == cur (weight 1) outside the map or on an entry.
struct MapSpan {
  int prev = 0;
  int cur = 0;
  double weight = 1.0;
};

// Span of `value` in any map whose entries have a `.value` in ascending order (colour, pigment,
// texture maps); the map must not be empty.
template <class Entry>
MapSpan map_span(const std::vector<Entry>& map, double value) {
  // POV stores map entry values in single precision; rounding them the same way keeps sharp
  // edges (two entries at one value) exactly where POV puts them.
  auto at = [&](int i) { return static_cast<double>(static_cast<float>(map[i].value)); };
  const int last = static_cast<int>(map.size()) - 1;
  if (value >= at(last)) return {last, last, 1.0};
  int cur = 0, prev = 0;
  while (value > at(cur)) prev = cur++;
  if (value == at(cur) || prev == cur) return {cur, cur, 1.0};
  return {prev, cur, (value - at(prev)) / (at(cur) - at(prev))};
}

// Colour looked up in a colour map by value, interpolating rgb, filter and transmit as POV does.
Color color_map_lookup(const std::vector<ColorMapEntry>& map, double value);
// Pigment colour at a world point; pigment_map entries index `pool`.
Color evaluate_pigment(const PigmentDesc& pigment, const std::vector<PigmentDesc>& pool,
                       const Vec3& world_point, const SurfacePoint* surface = nullptr);

// True when any colour the pigment can produce has filter or transmit (POV's HAS_FILTER): the
// tracer may treat the surface as opaque for shadows and transmission otherwise.
bool pigment_has_filter(const PigmentDesc& pigment, const std::vector<PigmentDesc>& pool);

// A normal carried into a pattern's space (POV's Warp_Normal: through its transforms, then
// normalised), and back out of it (UnWarp_Normal). Layer normals inside texture_map entries pass
// through every enclosing patterned texture this way.
Vec3 warp_normal_into(const PatternDesc& pattern, const Vec3& n);
Vec3 unwarp_normal_from(const PatternDesc& pattern, const Vec3& n);

// Perturbed unit normal at a world point, given the unit world normal `n` already flipped to face
// the incoming ray (POV perturbs after flipping; it skips normals below quality 8).
Vec3 perturb_normal(const NormalDesc& normal, const Vec3& world_point, const Vec3& n);
// The same with `normal_map` entries indexing `pool`.
Vec3 perturb_normal(const NormalDesc& normal, const std::vector<NormalDesc>& pool, const Vec3& world_point,
                    const Vec3& n, const SurfacePoint* surface = nullptr);

}  // namespace solidray

// POV-Ray's multi-textured solids, as shading sees them: how much each texture of a blob's
// components or of a mesh's faces weighs at a hit. Asked at shading time only; tracing never
// computes any of it.
#pragma once

#include "geometry/scene_geometry.h"

#include <vector>

namespace solidray {

// One texture's share of a hit: `part` indexes the object's texture list (a blob's component, a
// mesh's texture_list entry) or is kOwnTexture for the object's own texture.
struct TextureWeight {
  int part = 0;
  double weight = 0.0;
};
constexpr int kOwnTexture = -1;

// Appends the weights of the hit's textures to `out`, as POV-Ray's Determine_Textures: for a
// blob, one per field piece (a sphere, or a cylinder's body or cap) that reaches the point, by
// its share of the summed |field|; for a mesh face with a texture per corner, the barycentric
// weights of its corners (as POV-Ray computes them); for a face with one texture, that one.
// Appends nothing when the hit's solid is neither.
void texture_weights(const SceneGeometry& geo, const Hit& hit, std::vector<TextureWeight>& out);

// POV-Ray's weight of corner p1 of triangle p1 p2 p3 at point p of its plane (1 - the ratio of
// |p - p1| to the distance from p1 through p to the opposite edge), with POV-Ray's fallbacks
// where its 2-D determinants vanish.
double corner_weight(const Vec3& p, const Vec3& p1, const Vec3& p2, const Vec3& p3);

}  // namespace solidray

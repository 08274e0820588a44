// POV-Ray 3.7's `tiling N` pattern: tilings of the x-z plane whose value is 0 at a tile's centre
// and rises to its edges (with two kinds of tile, one kind in [0, 0.5], the other in [0.5, 1]).
#pragma once

#include "lang/scene.h"

namespace solidray {

// The value of tiling `n` (1 squares, 2 hexagons, 3 triangles, 4 lozenges, 5 rhombi) at p (its x
// and z), in [0, 1]; lang/patterns.cpp accepts only the numbers evaluated here.
double tiling_value(int n, const Vec3& p);

}  // namespace solidray

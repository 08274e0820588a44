// Exact geometric predicates (CGAL behind our own types; CGAL headers stay in predicates.cpp).
#pragma once

#include "geometry/math.h"

namespace solidray {

// Where a point lies relative to a closed 2-D polygon.
enum class PolygonSide { inside, boundary, outside };

// Classifies q against the polygon pts[0 .. n) (closed implicitly, last point to first) with
// CGAL's exact predicates (bounded_side_2, Exact_predicates_inexact_constructions_kernel).
PolygonSide polygon_side(const Vec2* pts, int n, const Vec2& q);

}  // namespace solidray

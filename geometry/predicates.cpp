// The only file that includes CGAL: its headers are slow to compile, so they stay behind the
// small interface of predicates.h.
#include "geometry/predicates.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <vector>

namespace solidray {
namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;
}  // namespace

PolygonSide polygon_side(const Vec2* pts, int n, const Vec2& q) {
  if (n < 3) return PolygonSide::outside;
  // A small on-stack buffer covers nearly all polygons; larger ones use the heap once.
  constexpr int kLocal = 64;
  Point local[kLocal];
  std::vector<Point> heap;
  Point* poly = local;
  if (n > kLocal) {
    heap.resize(n);
    poly = heap.data();
  }
  for (int i = 0; i < n; i++) poly[i] = Point(pts[i].x, pts[i].y);
  // The free function with exact orientation predicates: Polygon_2::bounded_side() asserts
  // simplicity, which POV-Ray's polygons do not promise.
  switch (CGAL::bounded_side_2(poly, poly + n, Point(q.x, q.y), Kernel())) {
    case CGAL::ON_BOUNDED_SIDE: return PolygonSide::inside;
    case CGAL::ON_BOUNDARY: return PolygonSide::boundary;
    default: return PolygonSide::outside;
  }
}

}  // namespace solidray

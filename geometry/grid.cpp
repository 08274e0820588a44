#include "geometry/grid.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// Item boxes are grown by this share of a cell (plus a few ulps of the coordinates) before they
// are put in cells. The traversal computes cell indices and boundary crossings in floating point;
// the growth makes every rounded step land in a cell that still lists each item whose box the
// exact ray meets there, and a ray through a cell corner may skip the corner cell.
constexpr double kCellPad = 1e-4;

// Cells per axis for about `target` cells in proportion to the extents. An axis too thin for one
// cell gets one, and the others share the target (a flat layer of objects is a 2-D grid).
void choose_resolution(const Vec3& extent, double target, int max_axis, int res[3]) {
  bool fixed[3] = {false, false, false};
  for (int a = 0; a < 3; a++) res[a] = 1;
  for (int round = 0; round < 4; round++) {
    double volume = 1.0;
    int free_axes = 0;
    for (int a = 0; a < 3; a++)
      if (!fixed[a]) volume *= extent[a], free_axes++;
    if (free_axes == 0 || !(volume > 0.0)) {
      // Some free axis has no extent: fix it and share the cells among the rest.
      bool any = false;
      for (int a = 0; a < 3; a++)
        if (!fixed[a] && !(extent[a] > 0.0)) fixed[a] = true, any = true;
      if (!any) break;
      continue;
    }
    double fixed_cells = 1.0;
    for (int a = 0; a < 3; a++)
      if (fixed[a]) fixed_cells *= res[a];
    const double per_unit = std::pow(target / fixed_cells / volume, 1.0 / free_axes);
    bool changed = false;
    for (int a = 0; a < 3; a++) {
      if (fixed[a]) continue;
      const double n = extent[a] * per_unit;
      if (n < 1.0) {
        res[a] = 1;
        fixed[a] = changed = true;
      } else {
        res[a] = int(std::min(std::round(n), double(max_axis)));
      }
    }
    if (!changed) break;
  }
}

// The cell range [lo, hi] of a grown box along one axis.
void cell_range(const Grid& g, const Aabb& b, int a, int& lo, int& hi) {
  const double k0 = std::floor((b.lo[a] - g.pad[a] - g.bounds.lo[a]) * g.inv_cell_size[a]);
  const double k1 = std::floor((b.hi[a] + g.pad[a] - g.bounds.lo[a]) * g.inv_cell_size[a]);
  lo = int(std::clamp(k0, 0.0, double(g.res[a] - 1)));
  hi = int(std::clamp(k1, 0.0, double(g.res[a] - 1)));
}

bool usable(const Aabb& b) { return !is_empty(b) && !is_unbounded(b); }

// Sets resolution, cell size and padding of a grid over `bounds` (the items' union).
void set_cells(Grid& g, const Aabb& bounds, const int res[3]) {
  const Vec3 extent = bounds.hi - bounds.lo;
  const double scale = std::max({std::abs(bounds.lo.x), std::abs(bounds.lo.y), std::abs(bounds.lo.z),
                                 std::abs(bounds.hi.x), std::abs(bounds.hi.y), std::abs(bounds.hi.z)});
  for (int a = 0; a < 3; a++) {
    g.res[a] = res[a];
    // An axis without extent still needs a cell of some size: a tiny share of the largest extent.
    const double size = std::max(extent[a] / res[a], 1e-6 * std::max({extent.x, extent.y, extent.z, 1e-300}));
    g.pad[a] = kCellPad * size + 16.0 * std::numeric_limits<double>::epsilon() * scale;
    g.bounds.lo[a] = bounds.lo[a] - g.pad[a];
    g.bounds.hi[a] = bounds.hi[a] + g.pad[a];
    g.cell_size[a] = (g.bounds.hi[a] - g.bounds.lo[a]) / res[a];
    g.inv_cell_size[a] = 1.0 / g.cell_size[a];
  }
}

}  // namespace

Grid make_grid(const std::vector<Aabb>& boxes, const GridSettings& settings) {
  Grid g;
  g.item_count = int(boxes.size());
  Aabb bounds;
  int n = 0;
  for (const Aabb& b : boxes)
    if (usable(b)) bounds = merge(bounds, b), n++;
  if (n == 0) return g;

  int res[3];
  const int max_axis = std::max(settings.max_axis_cells, 1);
  double target = std::clamp(settings.cells_per_item * n, 1.0, double(std::max(settings.max_cells, 1)));
  while (true) {
    choose_resolution(bounds.hi - bounds.lo, target, max_axis, res);
    set_cells(g, bounds, res);
    double refs = 0.0;
    for (const Aabb& b : boxes) {
      if (!usable(b)) continue;
      double covered = 1.0;
      for (int a = 0; a < 3; a++) {
        int lo, hi;
        cell_range(g, b, a, lo, hi);
        covered *= hi - lo + 1;
      }
      refs += covered;
    }
    // Rounding per axis can overshoot the cell cap; large overlapping boxes would be listed in
    // very many cells. Either way, a coarser grid.
    const double cells = double(g.res[0]) * g.res[1] * g.res[2];
    if (target <= 1.0 || (cells <= settings.max_cells && refs <= settings.max_refs_per_item * n)) break;
    target = std::max(1.0, target / (cells > settings.max_cells ? 2.0 : 8.0));
  }

  // Two passes over flat arrays: count the references per cell, then fill them in item order
  // (so each cell's list is sorted and the build is deterministic).
  const size_t cells = size_t(g.res[0]) * g.res[1] * g.res[2];
  g.cell_start.assign(cells + 1, 0);
  auto for_cells = [&](const Aabb& b, auto&& f) {
    int lo[3], hi[3];
    for (int a = 0; a < 3; a++) cell_range(g, b, a, lo[a], hi[a]);
    for (int z = lo[2]; z <= hi[2]; z++)
      for (int y = lo[1]; y <= hi[1]; y++)
        for (int x = lo[0]; x <= hi[0]; x++) f((size_t(z) * g.res[1] + y) * g.res[0] + x);
  };
  for (const Aabb& b : boxes)
    if (usable(b)) for_cells(b, [&](size_t c) { g.cell_start[c + 1]++; });
  for (size_t c = 0; c < cells; c++) g.cell_start[c + 1] += g.cell_start[c];
  g.items.resize(g.cell_start[cells]);
  std::vector<uint32_t> fill(g.cell_start.begin(), g.cell_start.end() - 1);
  for (int i = 0; i < int(boxes.size()); i++)
    if (usable(boxes[i])) for_cells(boxes[i], [&](size_t c) { g.items[fill[c]++] = i; });
  return g;
}

}  // namespace solidray

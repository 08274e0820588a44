// Regular grid over boxes: a uniform subdivision of the boxes' bound whose cells list the items
// whose boxes overlap them, traversed cell by cell along the ray with a 3-D DDA (Amanatides and
// Woo 1987). The second top-level accelerator next to the BVH (`--accel grid`). Items are indices
// into the caller's own arrays, as in bvh.h.
#pragma once

#include "geometry/math.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace solidray {

// What the builder may do.
struct GridSettings {
  double cells_per_item = 4.0;      // λ: the grid aims at λ·N cells, split in proportion to the extents
  int max_axis_cells = 512;         // resolution cap per axis
  int max_cells = 1 << 24;          // resolution cap in total
  double max_refs_per_item = 32.0;  // coarser grid while the cell lists would hold more references
};

// A built grid: cells in x-fastest order; cell c lists items[cell_start[c] .. cell_start[c+1]).
// Empty (no cells) when built from no finite box.
struct Grid {
  Aabb bounds;             // all item boxes, padded by `pad`
  int res[3] = {0, 0, 0};  // cells per axis
  Vec3 cell_size{0.0};
  Vec3 inv_cell_size{0.0};
  Vec3 pad{0.0};  // item boxes are grown by this before they are put in cells
  std::vector<uint32_t> cell_start;
  std::vector<int> items;
  int item_count = 0;  // items are in [0, item_count): the size a mailbox needs
};

// Builds a grid over the boxes (item i has box boxes[i]); empty and unbounded boxes are left out.
Grid make_grid(const std::vector<Aabb>& boxes, const GridSettings& settings = {});

// Per-thread memory of grid traversals: the last ray each item was visited by, so an item that
// spans several cells is visited once per ray (mailboxing).
struct GridMailbox {
  std::vector<uint32_t> last_ray;
  uint32_t ray = 0;
};

// Visits the items of the cells the ray crosses within [t_min, t_max], nearest cell first, each
// item once. `visit(item, t_max)` may lower t_max (closest hit) and returns true to stop (any
// hit). The walk ends after the cell that contains t_max: an item not met yet has no surface
// nearer than that. Returns true when a visit asked to stop.
template <class Visit>
bool traverse_grid(const Grid& grid, const Ray& ray, double t_min, double& t_max, GridMailbox& mailbox,
                   Visit&& visit);

// ---- implementation of the template ----

namespace detail {
// A fresh mailbox stamp for one ray (sizing or clearing the mailbox when needed).
inline uint32_t next_mailbox_ray(GridMailbox& m, int item_count) {
  if (int(m.last_ray.size()) != item_count || m.ray == std::numeric_limits<uint32_t>::max()) {
    m.last_ray.assign(size_t(item_count), 0);
    m.ray = 0;
  }
  return ++m.ray;
}
}  // namespace detail

template <class Visit>
bool traverse_grid(const Grid& grid, const Ray& ray, double t_min, double& t_max, GridMailbox& mailbox,
                   Visit&& visit) {
  if (grid.cell_start.empty()) return false;
  // The ray's parameter interval inside the grid. The grid is padded beyond every item box, so
  // no rounding here can cut off a surface.
  double t0 = t_min, t1 = t_max;
  double inv[3];
  for (int a = 0; a < 3; a++) {
    const double o = ray.origin[a], d = ray.dir[a];
    inv[a] = 1.0 / d;
    if (std::isinf(inv[a])) {
      // Parallel to the slabs (or so nearly that 1/d overflows): inside them or never.
      if (o < grid.bounds.lo[a] || o > grid.bounds.hi[a]) return false;
      inv[a] = 0.0;
      continue;
    }
    double tn = (grid.bounds.lo[a] - o) * inv[a];
    double tf = (grid.bounds.hi[a] - o) * inv[a];
    if (tn > tf) std::swap(tn, tf);
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
  }
  if (!(t0 <= t1)) return false;
  // The start cell, and per axis the step and the parameter of the next cell boundary.
  int cell[3], step[3];
  double t_next[3];
  for (int a = 0; a < 3; a++) {
    const double o = ray.origin[a], d = ray.dir[a];
    const double p = inv[a] == 0.0 ? o : o + d * t0;
    const double k = std::floor((p - grid.bounds.lo[a]) * grid.inv_cell_size[a]);
    cell[a] = k < 0.0 ? 0 : k >= grid.res[a] ? grid.res[a] - 1 : int(k);
    if (inv[a] == 0.0) {
      step[a] = 0;
      t_next[a] = kInfinity;
    } else {
      step[a] = d > 0.0 ? 1 : -1;
      // Each boundary from its own index, not by adding up steps: no drift along long rays.
      t_next[a] = (grid.bounds.lo[a] + (cell[a] + (d > 0.0)) * grid.cell_size[a] - o) * inv[a];
    }
  }
  const uint32_t stamp = detail::next_mailbox_ray(mailbox, grid.item_count);
  while (true) {
    int a = t_next[0] < t_next[1] ? 0 : 1;
    if (t_next[2] < t_next[a]) a = 2;
    const double t_exit = t_next[a];
    const size_t c = (size_t(cell[2]) * grid.res[1] + cell[1]) * grid.res[0] + cell[0];
    for (uint32_t i = grid.cell_start[c]; i < grid.cell_start[c + 1]; i++) {
      const int item = grid.items[i];
      if (mailbox.last_ray[item] == stamp) continue;
      mailbox.last_ray[item] = stamp;
      if (visit(item, t_max)) return true;
    }
    // The nearest surface found so far (or the end of the ray) lies in this cell or before it.
    if (t_max <= t_exit) return false;
    cell[a] += step[a];
    if (cell[a] < 0 || cell[a] >= grid.res[a]) return false;
    t_next[a] = (grid.bounds.lo[a] + (cell[a] + (step[a] > 0)) * grid.cell_size[a] - ray.origin[a]) * inv[a];
  }
}

}  // namespace solidray

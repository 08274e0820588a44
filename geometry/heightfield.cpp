// height_field: POV-Ray 3.7's grid of triangles over the unit square (hfield.cpp), its inside
// test and its crossings, found by walking the cells the ray passes over. The work is done in
// POV-Ray's raw grid space: x in [0, width-1], z in [0, depth-1], y the heights 0..65535.
#include "geometry/primitives.h"

#include <algorithm>
#include <cmath>

namespace solidray {

namespace {

constexpr double kHeightScale = 65536.0;  // raw heights per unit of y (POV-Ray's bounding corner)
constexpr double kBoxOffset = 0.001;      // POV-Ray's HFIELD_OFFSET around the heights

// The raw grid space of a height field: object coordinates scaled by these.
Vec3 grid_scale(const HeightFieldGrid& g) { return Vec3(g.width - 1, kHeightScale, g.depth - 1); }

double height(const HeightFieldGrid& g, int x, int z) { return g.heights[size_t(z) * g.width + x]; }

// POV-Ray's add_single_normal: the upward unit normal of the triangle (x0,z0)-(x1,z1)-(x2,z2)
// added to n, when all three vertices are on the grid.
int add_triangle_normal(const HeightFieldGrid& g, int x0, int z0, int x1, int z1, int x2, int z2, Vec3& n) {
  const int xs = g.width - 1, zs = g.depth - 1;
  for (int v : {x0, x1, x2})
    if (v < 0 || v > xs) return 0;
  for (int v : {z0, z1, z2})
    if (v < 0 || v > zs) return 0;
  const Vec3 v0(x0, height(g, x0, z0), z0), v1(x1, height(g, x1, z1), z1), v2(x2, height(g, x2, z2), z2);
  Vec3 t = glm::cross(v2 - v0, v1 - v0);
  const double len = glm::length(t);
  t = std::fabs(len) > 1e-10 ? t / len : Vec3(0.0, 1.0, 0.0);
  if (t.y < 0.0) t = -t;
  n += t;
  return 1;
}

// The vertex normals of a smooth height field as POV-Ray stores them: the normalised sum of the
// four triangles around the vertex, quantized to shorts.
std::vector<Vec3> vertex_normals(const HeightFieldGrid& g) {
  std::vector<Vec3> out(size_t(g.width) * g.depth);
  for (int i = 0; i < g.depth; i++)
    for (int j = 0; j < g.width; j++) {
      Vec3 n(0.0);
      add_triangle_normal(g, j, i, j + 1, i, j, i + 1, n);
      add_triangle_normal(g, j, i, j, i + 1, j - 1, i, n);
      add_triangle_normal(g, j, i, j - 1, i, j, i - 1, n);
      add_triangle_normal(g, j, i, j, i - 1, j + 1, i, n);
      const double len = glm::length(n);
      n = len > 1e-10 ? n / len : Vec3(0.0, 1.0, 0.0);
      for (int c = 0; c < 3; c++) n[c] = double(short(32767 * n[c])) / 32767.0;
      out[size_t(i) * g.width + j] = n;
    }
  return out;
}

// The plane of one triangle of a cell in raw space: y = h0 + hx (x - x0) + hz (z - z0).
struct CellPlane {
  double x0, z0, h0, hx, hz;
  bool upper;
};

CellPlane cell_plane(const HeightFieldGrid& g, int ix, int iz, bool upper) {
  if (!upper) {
    const double y1 = height(g, ix, iz), y2 = height(g, ix + 1, iz), y3 = height(g, ix, iz + 1);
    return {double(ix), double(iz), y1, y2 - y1, y3 - y1, false};
  }
  const double y4 = height(g, ix + 1, iz + 1), y3 = height(g, ix, iz + 1), y2 = height(g, ix + 1, iz);
  return {double(ix + 1), double(iz + 1), y4, y4 - y3, y4 - y2, true};
}

// The raw-space upward normal of a triangle plane (POV-Ray's (y1-y2, 1, y1-y3) form).
Vec3 plane_normal(const CellPlane& p) { return Vec3(-p.hx, 1.0, -p.hz); }

// A crossing found while walking: raw-space normal, cell and place in it.
struct WalkHit {
  double t;
  Vec3 raw_normal;
  bool visible;
  int cell;
  double u, v;
};

// Walks the cells under the ray line (raw space) from the square's entry to t_hi, calling
// visit(WalkHit) for each change of the inside state in order; visit returns true to stop.
// Returns the inside state at t = -inf.
template <class Visit>
bool walk(const HeightFieldGrid& g, const Vec3& o, const Vec3& d, double t_hi, Visit&& visit) {
  const double xmax = g.width - 1, zmax = g.depth - 1;
  double t0 = -kInfinity, t1 = kInfinity;
  Vec3 n0(0.0), n1(0.0);  // outward normals of the sides where the ray enters and leaves
  for (int a : {0, 2}) {
    const double hi = a == 0 ? xmax : zmax;
    if (d[a] == 0.0) {
      if (o[a] < 0.0 || o[a] >= hi) return false;
      continue;
    }
    double ta = (0.0 - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    Vec3 na(0.0), nb(0.0);
    na[a] = -1.0;
    nb[a] = 1.0;
    if (ta > tb) std::swap(ta, tb), std::swap(na, nb);
    if (ta > t0) t0 = ta, n0 = na;
    if (tb < t1) t1 = tb, n1 = nb;
  }
  if (t0 >= t1) return false;
  const bool vertical = d.x == 0.0 && d.z == 0.0;
  const double floor = g.floor;
  // The inside below the surface (raised to the floor) at a point of cell (ix, iz).
  auto inside_at = [&](const CellPlane& p, const Vec3& q) {
    return q.y < floor || q.y < p.h0 + p.hx * (q.x - p.x0) + p.hz * (q.z - p.z0);
  };
  const Vec3 start = vertical ? o : o + d * t0;
  int ix = std::clamp(int(std::floor(start.x)), 0, g.width - 2);
  int iz = std::clamp(int(std::floor(start.z)), 0, g.depth - 2);
  const bool starts_inside = vertical && d.y > 0.0;
  bool in = starts_inside;
  if (!vertical) {
    // Entering the square: inside at once where the ray is under the surface (an open side).
    const Vec3 q = o + d * t0;
    if (inside_at(cell_plane(g, ix, iz, (q.x - ix) + (q.z - iz) > 1.0), q)) {
      in = true;
      if (visit(WalkHit{t0, n0, false, iz * (g.width - 1) + ix, 0.0, 0.0})) return starts_inside;
    }
  }
  double ta = t0;
  const int sx = d.x > 0 ? 1 : -1, sz = d.z > 0 ? 1 : -1;
  while (ta < t_hi) {
    // The end of this cell along the ray.
    double tx = kInfinity, tz = kInfinity;
    if (d.x != 0.0) tx = (ix + (sx > 0 ? 1 : 0) - o.x) / d.x;
    if (d.z != 0.0) tz = (iz + (sz > 0 ? 1 : 0) - o.z) / d.z;
    const double tb = std::min({tx, tz, t1});
    const int cell = iz * (g.width - 1) + ix;
    // Skip cells the ray passes wholly above or below (no change of state there).
    const double ya = o.y + d.y * ta, yb = o.y + d.y * tb;
    const double ylo = std::min(ya, yb), yhi = std::max(ya, yb);
    const bool skip = !vertical && (ylo > g.cell_hi[cell] || yhi < g.cell_lo[cell]);
    if (!skip) {
      // The diagonal u + v = 1 may split the cell's stretch in two triangles.
      const double dd = d.x + d.z;
      double tm = dd != 0.0 ? (1.0 + ix + iz - o.x - o.z) / dd : kInfinity;
      if (!(tm > ta && tm < tb)) tm = tb;
      for (int part = 0; part < 2; part++) {
        const double a = part == 0 ? ta : tm, b = part == 0 ? tm : tb;
        if (!(b > a) && !vertical) continue;
        const double mid = vertical ? 0.0 : 0.5 * (a + b);
        const Vec3 qm = o + d * mid;
        const bool upper = (qm.x - ix) + (qm.z - iz) > 1.0;
        const CellPlane p = cell_plane(g, ix, iz, upper);
        // g1 = y - plane, g2 = y - floor along the ray: linear in t.
        const double g1o = o.y - (p.h0 + p.hx * (o.x - p.x0) + p.hz * (o.z - p.z0));
        const double g1d = d.y - (p.hx * d.x + p.hz * d.z);
        const double g2o = o.y - floor, g2d = d.y;
        double roots[2];
        bool surface[2];
        int count = 0;
        const double lo = vertical ? -kInfinity : a, hi = vertical ? kInfinity : b;
        if (g1d != 0.0) {
          const double r = -g1o / g1d;
          if (r >= lo && r < hi && g2o + g2d * r > 0.0) roots[count] = r, surface[count++] = true;
        }
        if (g2d != 0.0) {
          const double r = -g2o / g2d;
          if (r >= lo && r < hi && g1o + g1d * r > 0.0) roots[count] = r, surface[count++] = false;
        }
        if (count == 2 && roots[1] < roots[0]) std::swap(roots[0], roots[1]), std::swap(surface[0], surface[1]);
        for (int k = 0; k < count; k++) {
          if (roots[k] >= t_hi) break;
          in = !in;
          const Vec3 q = o + d * roots[k];
          const Vec3 n = surface[k] ? plane_normal(p) : Vec3(0.0, 1.0, 0.0);
          if (visit(WalkHit{roots[k], n, surface[k], cell, q.x - ix, q.z - iz})) return starts_inside;
        }
        if (vertical) return starts_inside;
      }
    }
    if (tb >= t1) {
      // Leaving the square.
      if (in && tb < t_hi) visit(WalkHit{tb, n1, false, cell, 0.0, 0.0});
      return starts_inside;
    }
    if (tx <= tz) ix += sx;
    else iz += sz;
    if (tx == tz) iz += sz;
    if (ix < 0 || iz < 0 || ix > g.width - 2 || iz > g.depth - 2) {
      if (in && tb < t_hi) visit(WalkHit{tb, n1, false, cell, 0.0, 0.0});
      return starts_inside;
    }
    ta = tb;
  }
  return starts_inside;
}

// A walk hit as a crossing in object space (normals scaled back by the grid scale).
Crossing to_crossing(const HeightFieldGrid& g, const WalkHit& h) {
  Crossing c;
  c.t = h.t;
  c.normal = h.raw_normal * grid_scale(g);
  c.visible = h.visible;
  c.face = h.cell;
  c.u = float(h.u);
  c.v = float(h.v);
  return c;
}

}  // namespace

Prepared<PreparedHeightField> prepare(const HeightField& h, const Transform& world, PrepareContext&) {
  auto g = std::make_shared<HeightFieldGrid>();
  g->width = h.width;
  g->depth = h.depth;
  g->smooth = h.smooth;
  const size_t n = size_t(h.width) * h.depth;
  g->heights.resize(n);
  double lo = 65535.0, hi = 0.0;
  for (size_t i = 0; i < n && h.heights; i++) {
    g->heights[i] = (*h.heights)[i];
    lo = std::min(lo, g->heights[i]);
    hi = std::max(hi, g->heights[i]);
  }
  g->floor = std::max(lo, kHeightScale * h.water_level) - kBoxOffset;
  g->ceiling = hi + kBoxOffset;
  const int cells_x = std::max(h.width - 1, 0), cells_z = std::max(h.depth - 1, 0);
  g->cell_lo.resize(size_t(cells_x) * cells_z);
  g->cell_hi.resize(g->cell_lo.size());
  for (int z = 0; z < cells_z; z++)
    for (int x = 0; x < cells_x; x++) {
      const double c[4] = {height(*g, x, z), height(*g, x + 1, z), height(*g, x, z + 1), height(*g, x + 1, z + 1)};
      const size_t i = size_t(z) * cells_x + x;
      // Raised to the floor (the inside's surface there) and widened a little for rounding.
      g->cell_lo[i] = float(std::max(*std::min_element(c, c + 4), g->floor) - 1.0);
      g->cell_hi[i] = float(std::max(*std::max_element(c, c + 4), g->floor) + 1.0);
    }
  if (h.smooth) g->normals = vertex_normals(*g);
  PreparedHeightField p;
  p.grid = g;
  // Smooth normals are normalised in world space before they are blended, as POV-Ray does.
  const glm::dmat3 world_n = glm::transpose(glm::dmat3(world.inv));
  glm::dmat3 scale(1.0);
  for (int c = 0; c < 3; c++) scale[c][c] = grid_scale(*g)[c];
  p.normal_to_world = world_n * scale;
  p.world_to_object_n = glm::transpose(glm::dmat3(world.m));
  return {p, false};
}

SolidRules solid_rules(const PreparedHeightField&) { return {.inside_beyond_box = true}; }

Aabb bounds(const PreparedHeightField& h) {
  return Aabb{Vec3(0.0, h.grid->floor / kHeightScale, 0.0), Vec3(1.0, h.grid->ceiling / kHeightScale, 1.0)};
}

bool inside(const Vec3& p, const PreparedHeightField& h) {
  // POV-Ray's test, except that a triangle reaching below the floor counts the floor where it is
  // higher than the triangle (POV-Ray raises the triangle's corners to the floor instead); the two
  // agree everywhere but on triangles cut by water_level, and this way the inside ends exactly at
  // the surface POV-Ray draws.
  const HeightFieldGrid& g = *h.grid;
  const Vec3 q = p * grid_scale(g);
  // Written so that a NaN coordinate is outside.
  if (!(q.x >= 0.0 && q.x < g.width - 1 && q.z >= 0.0 && q.z < g.depth - 1)) return false;
  if (q.y >= g.ceiling) return false;
  if (q.y < g.floor) return true;
  const int px = int(q.x), pz = int(q.z);
  const CellPlane plane = cell_plane(g, px, pz, (q.x - px) + (q.z - pz) >= 1.0);
  return q.y < plane.h0 + plane.hx * (q.x - plane.x0) + plane.hz * (q.z - plane.z0);
}

void line_crossings(const Ray& ray, const PreparedHeightField& h, double, double t_hi, CrossingList& out) {
  out.items.clear();
  const HeightFieldGrid& g = *h.grid;
  const Vec3 s = grid_scale(g);
  out.starts_inside = walk(g, ray.origin * s, ray.dir * s, t_hi, [&](const WalkHit& hit) {
    out.items.push_back(to_crossing(g, hit));
    return false;
  });
}

std::optional<Crossing> first_crossing(const Ray& ray, const PreparedHeightField& h, double t_lo, double t_hi,
                                       bool) {
  const HeightFieldGrid& g = *h.grid;
  const Vec3 s = grid_scale(g);
  std::optional<Crossing> found;
  walk(g, ray.origin * s, ray.dir * s, t_hi, [&](const WalkHit& hit) {
    if (!hit.visible || hit.t <= t_lo) return false;
    found = to_crossing(g, hit);
    return true;
  });
  return found;
}

Vec3 shading_normal(const PreparedHeightField& h, int face, double u, double v) {
  const HeightFieldGrid& g = *h.grid;
  const int cells_x = g.width - 1;
  const int ix = face % cells_x, iz = face / cells_x;
  if (!g.smooth) return plane_normal(cell_plane(g, ix, iz, u + v > 1.0)) * grid_scale(g);
  // POV-Ray blends the corners' world-space unit normals bilinearly.
  auto corner = [&](int x, int z) { return glm::normalize(h.normal_to_world * g.normals[size_t(z) * g.width + x]); };
  const Vec3 blended = (1.0 - v) * ((1.0 - u) * corner(ix, iz) + u * corner(ix + 1, iz)) +
                       v * ((1.0 - u) * corner(ix, iz + 1) + u * corner(ix + 1, iz + 1));
  return h.world_to_object_n * blended;
}

}  // namespace solidray

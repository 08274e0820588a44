// parametric: the surface (x(u,v), y(u,v), z(u,v)) found along each ray the way POV-Ray 3.7 finds
// it. The uv rectangle is cut in halves (the longer side first) while the ranges the three
// functions can take over a piece (their corner values widened by max_gradient, less accuracy)
// still meet the ray's stretch inside the container; a piece whose t range is shorter than
// accuracy is a hit at the low end of the last axis's t range. Written from POV-Ray's algorithm
// (its stack of 32 pieces, its quirks: the accuracy subtracted from every value, the t range
// taken from the last axis the ray is not parallel to); no inside, one hit per ray.
#include "geometry/primitives.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "func/function.h"

namespace solidray {

namespace {

constexpr double kEpsilon = 1e-10;           // POV-Ray's EPSILON: a direction component this small is parallel
constexpr double kDepthTolerance = 1e-6;     // POV-Ray's box test: a container exit nearer than this is missed
constexpr int kMaxPieces = 32;               // POV-Ray's stack of uv pieces
constexpr int64_t kMaxSector = 10'000'000;   // POV-Ray's cap on the precompute node number

double value_at(const CompiledFunction& f, double u, double v) {
  const double args[3] = {u, v, 0.0};
  return evaluate(f, args);
}

// POV-Ray's bound of a function along an edge of length `dx` with end values a and b: the two
// values widened by what max_gradient allows beyond the straight line between them.
void edge_range(double dx, double a, double b, double max_gradient, double& lo, double& hi) {
  const double widen = std::max(0.0, max_gradient * (dx - std::fabs(a - b) / max_gradient) / 2);
  hi = std::max(a, b) + widen;
  lo = std::min(a, b) - widen;
}

// The range of f over the uv rectangle, from its four corners (POV-Ray subtracts accuracy from
// every value, as if it were a threshold).
void function_range(const CompiledFunction& f, const Parametric& par, double u0, double v0, double u1, double v1,
                    double& lo, double& hi) {
  const double f00 = value_at(f, u0, v0) - par.accuracy, f01 = value_at(f, u0, v1) - par.accuracy;
  const double f10 = value_at(f, u1, v0) - par.accuracy, f11 = value_at(f, u1, v1) - par.accuracy;
  double lo0, hi0, lo1, hi1, unused;
  edge_range(v1 - v0, f00, f01, par.max_gradient, lo0, hi0);
  edge_range(v1 - v0, f10, f11, par.max_gradient, lo1, hi1);
  edge_range(u1 - u0, hi0, hi1, par.max_gradient, unused, hi);
  edge_range(u1 - u0, lo0, lo1, par.max_gradient, lo, unused);
}

// Fills node `node` of the precompute tree over the rectangle, its halves first.
void fill_tables(const Parametric& par, ParametricTables& t, int node, int first_leaf, double u0, double v0,
                 double u1, double v1) {
  if (node >= first_leaf) {
    for (int a = 0; a < 3; a++)
      if (par.precompute[a]) function_range(*par.functions[a], par, u0, v0, u1, v1, t.lo[a][node], t.hi[a][node]);
    return;
  }
  if (u1 - u0 < v1 - v0) {
    const double mid = (v0 + v1) / 2.0;
    fill_tables(par, t, 2 * node, first_leaf, u0, v0, u1, mid);
    fill_tables(par, t, 2 * node + 1, first_leaf, u0, mid, u1, v1);
  } else {
    const double mid = (u0 + u1) / 2.0;
    fill_tables(par, t, 2 * node, first_leaf, u0, v0, mid, v1);
    fill_tables(par, t, 2 * node + 1, first_leaf, mid, v0, u1, v1);
  }
  for (int a = 0; a < 3; a++) {
    if (!par.precompute[a]) continue;
    t.hi[a][node] = std::max(t.hi[a][2 * node], t.hi[a][2 * node + 1]);
    t.lo[a][node] = std::min(t.lo[a][2 * node], t.lo[a][2 * node + 1]);
  }
}

// The container's stretch of the whole ray line as POV-Ray's box and sphere tests give it (the
// entry may lie behind the origin).
bool container_stretch(const Ray& ray, const Parametric& par, double& t1, double& t2) {
  const std::optional<Span> s = par.sphere_container ? intersect_span(ray, Sphere{par.sphere_center, par.sphere_radius})
                                                     : intersect_span(ray, Box{par.box_lo, par.box_hi});
  if (!s || s->exit.t < kDepthTolerance) return false;
  t1 = s->enter.t;
  t2 = s->exit.t;
  return true;
}

// One piece of the uv rectangle on the search stack, with its precompute node.
struct Piece {
  double u0, u1, v0, v1;
  int64_t sector;
};

// The search of one ray: the nearest t (and the piece's low uv corner) or nothing.
struct Search {
  const ParametricLeaf& leaf;
  Vec3 p, d;
  double depth1 = 0.0, depth2 = 0.0;
  double best = HUGE_VAL, best_u = 0.0, best_v = 0.0;

  // The range of function `a` over the piece: the precomputed one when the tree has its node.
  void range(int a, const Piece& q, double& lo, double& hi) const {
    const ParametricTables* t = leaf.tables.get();
    if (t && !t->lo[a].empty() && q.sector < static_cast<int64_t>(t->lo[a].size())) {
      lo = t->lo[a][q.sector];
      hi = t->hi[a][q.sector];
      return;
    }
    function_range(*leaf.par.functions[a], leaf.par, q.u0, q.v0, q.u1, q.v1, lo, hi);
  }

  // Whether the piece may hold the hit; its t range (`t_pot`, the last axis's entry) and the
  // longest axis's t length.
  bool may_hold(const Piece& q, double& t_pot, double& t_len) const {
    double t_min[3], t_max[3];
    bool parallel[3];
    t_len = 0.0;
    for (int a = 0; a < 3; a++) {
      double lo, hi;
      range(a, q, lo, hi);
      parallel[a] = std::fabs(d[a]) < kEpsilon;
      if (parallel[a]) {
        if (hi < p[a] || lo > p[a]) return false;
        continue;
      }
      t_min[a] = (hi - p[a]) / d[a];
      t_max[a] = (lo - p[a]) / d[a];
      if (t_min[a] > t_max[a]) std::swap(t_min[a], t_max[a]);
      if (t_min[a] > depth2 || t_max[a] < depth1) return false;
      t_pot = t_min[a];
      if (t_pot > best) return false;
      // POV-Ray compares each axis with the earlier ones (not z with itself).
      for (int b = 0; b < a; b++)
        if (!parallel[b] && (t_min[a] > t_max[b] || t_max[a] < t_min[b])) return false;
      t_len = std::max(t_len, t_max[a] - t_min[a]);
    }
    return true;
  }

  void run() {
    const Parametric& par = leaf.par;
    Piece stack[kMaxPieces];
    int top = 0;
    stack[0] = Piece{par.u_lo, par.u_hi, par.v_lo, par.v_hi, 1};
    while (top >= 0) {
      Piece& q = stack[top];
      double len = q.u1 - q.u0;
      bool split_v = false;
      if (q.v1 - q.v0 > len) {
        len = q.v1 - q.v0;
        split_v = true;
      }
      double t_pot = 0.0, t_len = 0.0;
      if (!may_hold(q, t_pot, t_len)) {
        top--;
        continue;
      }
      len = std::min(len, t_len);
      // POV-Ray's stack holds 32 pieces; a piece that would need more is taken as it is.
      if (len < par.accuracy || top + 1 >= kMaxPieces) {
        if (best > t_pot && t_pot > depth1) {
          best = t_pot;
          best_u = q.u0;
          best_v = q.v0;
        }
        top--;
        continue;
      }
      // The lower half goes on top (searched first), the upper half stays below.
      q.sector = std::min(q.sector * 2, kMaxSector);
      Piece lower = q;
      q.sector++;
      if (split_v) {
        lower.v1 = q.v0 = (q.v0 + q.v1) / 2.0;
      } else {
        lower.u1 = q.u0 = (q.u0 + q.u1) / 2.0;
      }
      stack[++top] = lower;
    }
  }
};

// POV-Ray's normal: the cross product of the forward differences over accuracy in u and in v.
Vec3 uv_normal(const Parametric& par, double u, double v) {
  Vec3 du, dv;
  for (int a = 0; a < 3; a++) {
    const CompiledFunction& f = *par.functions[a];
    const double f0 = value_at(f, u, v);
    du[a] = value_at(f, u + par.accuracy, v) - f0;
    dv[a] = value_at(f, u, v + par.accuracy) - f0;
  }
  const Vec3 n = glm::cross(du, dv);
  return n == Vec3(0.0) ? Vec3(1, 0, 0) : n;
}

}  // namespace

Prepared<ParametricLeaf> prepare(const Parametric& par, const Transform&, PrepareContext& ctx) {
  ParametricLeaf leaf{par, nullptr};
  const bool any = par.precompute[0] || par.precompute[1] || par.precompute[2];
  if (any && par.precompute_depth >= 1 && !ctx.bounds_only) {
    auto t = std::make_shared<ParametricTables>();
    const size_t nodes = size_t{1} << par.precompute_depth;
    for (int a = 0; a < 3; a++) {
      if (!par.precompute[a]) continue;
      t->lo[a].assign(nodes, 0.0);
      t->hi[a].assign(nodes, 0.0);
    }
    fill_tables(par, *t, 1, 1 << (par.precompute_depth - 1), par.u_lo, par.v_lo, par.u_hi, par.v_hi);
    leaf.tables = std::move(t);
  }
  return {std::move(leaf), false};
}

SolidRules solid_rules(const ParametricLeaf&) {
  SolidRules r;
  r.has_inside = false;  // POV-Ray's Inside is always false, inverted or not
  r.patch = true;        // POV-Ray flags it as a patch object
  return r;
}

Aabb bounds(const ParametricLeaf& leaf) {
  const Parametric& par = leaf.par;
  if (par.sphere_container) return {par.sphere_center - Vec3(par.sphere_radius), par.sphere_center + Vec3(par.sphere_radius)};
  return {par.box_lo, par.box_hi};
}

bool inside(const Vec3&, const ParametricLeaf&) { return false; }

void line_crossings(const Ray& ray, const ParametricLeaf& leaf, double, double, CrossingList& out) {
  out.starts_inside = false;
  out.items.clear();
  Search s{leaf, ray.origin, ray.dir};
  if (!container_stretch(ray, leaf.par, s.depth1, s.depth2)) return;
  if (s.depth1 == s.depth2) s.depth1 = 0.0;
  s.depth1 += 4 * leaf.par.accuracy;
  if (s.depth1 > s.depth2) return;
  s.run();
  if (!(s.best < s.depth2)) return;
  Crossing c;
  c.t = s.best;
  c.normal = uv_normal(leaf.par, s.best_u, s.best_v);
  c.toggles = false;
  c.u = static_cast<float>(s.best_u);
  c.v = static_cast<float>(s.best_v);
  out.items.push_back(c);
}

}  // namespace solidray

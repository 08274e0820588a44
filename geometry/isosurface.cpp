// isosurface: the surface of a compiled function inside its container, found along each ray the
// way POV-Ray 3.7 finds it (R. Suzuki's method: the ray's stretch inside the container is halved
// until the function's values at its ends, less what the maximum gradient allows between them,
// rule a root in or out). Written from POV-Ray's algorithm; the steps and tolerances are its own
// (5 accuracies past a root, the 4 accuracies × max_gradient "on the surface" test).
#include "geometry/primitives.h"

#include <atomic>
#include <cmath>
#include <cstdio>

#include "func/function.h"

namespace solidray {

struct IsosurfaceStats {
  std::atomic<double> gradient{0.0};      // the largest gradient any ray met
  std::atomic<double> max_gradient{1.1};  // the max_gradient in use (evaluate raises it)
};

namespace {

constexpr double kBoundHuge = 2.0e10;  // POV-Ray's BOUND_HUGE: the far end of an unbounded stretch

// Raises an atomic maximum (lock-free; rays rarely raise it once it has settled).
void raise(std::atomic<double>& a, double v) {
  double old = a.load(std::memory_order_relaxed);
  while (v > old && !a.compare_exchange_weak(old, v, std::memory_order_relaxed)) {
  }
}

double function_at(const Isosurface& iso, const Vec3& p) {
  const double args[3] = {p.x, p.y, p.z};
  return evaluate(*iso.function, args);
}

// The outward normal at a point of the surface: POV-Ray's forward differences over `accuracy`
// (the four values computed side by side).
Vec3 gradient_normal(const Isosurface& iso, const Vec3& p) {
  static_assert(kFnLanes >= 4);
  const Vec3 q[4] = {p, p + Vec3(iso.accuracy, 0, 0), p + Vec3(0, iso.accuracy, 0), p + Vec3(0, 0, iso.accuracy)};
  double xs[4], ys[4], zs[4], f[4];
  for (int i = 0; i < 4; i++) {
    xs[i] = q[i].x;
    ys[i] = q[i].y;
    zs[i] = q[i].z;
  }
  evaluate_lanes(*iso.function, 4, xs, ys, zs, f);
  Vec3 n(f[1] - f[0], f[2] - f[0], f[3] - f[0]);
  if (n == Vec3(0.0)) n = Vec3(1, 0, 0);
  return glm::normalize(n);
}

// The container's stretch of the ray: entry (clamped to 0) and exit, with their normals.
struct ContainerSpan {
  double t1 = 0.0, t2 = 0.0;
  Vec3 n1{0.0}, n2{0.0};  // zero where the ray starts inside (no wall there)
};

std::optional<ContainerSpan> container_span(const Ray& ray, const Isosurface& iso) {
  const std::optional<Span> s = iso.sphere_container ? intersect_span(ray, Sphere{iso.sphere_center, iso.sphere_radius})
                                                      : intersect_span(ray, Box{iso.box_lo, iso.box_hi});
  if (!s || s->exit.t < 0.0) return std::nullopt;
  ContainerSpan c{s->enter.t, s->exit.t, s->enter.normal, s->exit.normal};
  if (c.t1 < 0.0) {
    c.t1 = 0.0;
    c.n1 = Vec3(0.0);
  }
  if (iso.sphere_container) {
    c.n1 /= iso.sphere_radius;
    c.n2 /= iso.sphere_radius;
  }
  return c;
}

// One ray's search, and the crossings it finds in order.
struct Solver {
  const Isosurface& iso;
  IsosurfaceStats& stats;
  Vec3 p0, d;        // the ray (object space; t as along the world ray)
  double vlength;    // |d|
  double maxg;       // the max_gradient this ray uses
  double gradient = 0.0;
  int inv3 = 1;      // -1 while the search looks for the surface out of the inside
  CrossingList& out;
  bool state = false;
  bool root_normals = true;  // false: roots get no normal here (first_crossing computes the one it returns)
  uint64_t roots = 0;        // bit i: crossing i is a root of the function (not a wall of the container)

  // The function less the threshold at t. The search asks again for the values at the ends of the
  // container's stretch (as POV-Ray's does); the last two answers are kept for that.
  double memo_t[2] = {NAN, NAN}, memo_v[2] = {0.0, 0.0};
  int memo_next = 0;
  double value(double t) {
    if (t == memo_t[0]) return memo_v[0];
    if (t == memo_t[1]) return memo_v[1];
    const double v = function_at(iso, p0 + t * d) - iso.threshold;
    memo_t[memo_next] = t;
    memo_v[memo_next] = v;
    memo_next ^= 1;
    return v;
  }
  double signed_value(double t) { return inv3 * value(t); }

  // The state becomes `inside` at t: a crossing when it changes or a surface is listed there.
  void set_state(double t, bool inside, bool visible, const Vec3& normal) {
    if (inside == state && !visible) return;
    Crossing c{t, normal};
    c.toggles = inside != state;
    c.visible = visible;
    out.items.push_back(c);
    state = inside;
  }

  struct End {
    double t, f;
  };
  // POV-Ray's recursive halving: the first root in (a, b] where the function (signed) goes below 0.
  std::optional<double> find_root_r(End a, End b, double dt, double t21, double len) {
    const double slope = std::fabs((b.f - a.f) * len);
    if (gradient < slope) gradient = slope;
    if (iso.evaluate && maxg < slope * iso.eval[1]) {
      maxg = slope * iso.eval[1] * iso.eval[1];
      dt = maxg * vlength * t21;
    }
    if (t21 < iso.accuracy) {
      if (b.f < 0) return b.t;
      return std::nullopt;
    }
    if (a.f + b.f - dt >= 0) return std::nullopt;  // the gradient bound rules a root out
    t21 *= 0.5;
    dt *= 0.5;
    const End mid{a.t + t21, signed_value(a.t + t21)};
    if (auto r = find_root_r(a, mid, dt, t21, len * 2.0)) return r;
    return find_root_r(mid, b, dt, t21, len * 2.0);
  }

  // One search over [t1, t2]; an open isosurface first turns the sign so the search starts
  // outside.
  std::optional<double> find_root(double t1, double t2) {
    End a{t1, signed_value(t1)};
    if (iso.open && a.f < 0.0) {
      inv3 = -inv3;
      a.f = -a.f;
    }
    const End b{t2, signed_value(t2)};
    const double oldmg = maxg;
    const double t21 = t2 - t1;
    if (iso.evaluate && oldmg > iso.eval[0]) maxg = oldmg * iso.eval[2];
    const double dt = maxg * vlength * t21;
    return find_root_r(a, b, dt, t21, 1.0 / (vlength * t21));
  }

  // The whole ray: the first `visible` surfaces listed, sign changes up to `total` searched.
  void run(const Ray& ray, int visible, int total) {
    out.items.clear();
    out.starts_inside = false;
    const std::optional<ContainerSpan> span = container_span(ray, iso);
    if (!span) return;
    double t1 = span->t1, t2 = span->t2;
    const double acc = iso.accuracy;
    const bool starts_in_container = !(t1 > acc);
    state = starts_in_container && value(0.0) <= 0.0;
    out.starts_inside = state;
    int itrace = 0;
    bool exit_listed = false;
    if (!iso.open) {
      const double f1 = value(t1);
      if (!starts_in_container) {
        if (f1 < 0.0) {  // the ray meets the container's wall where the inside reaches it
          set_state(t1, true, true, span->n1);
          itrace++;
          inv3 = -1;
        }
      } else {
        if (f1 < maxg * acc * 4.0) {
          t1 = acc * 5.0;
          if (value(t1) < 0) inv3 = -1;
        }
        exit_listed = value(t2) < 0.0;
      }
    }
    const double tmax = std::min(t2, kBoundHuge);
    double tmin = std::min(tmax, t1);
    if (tmax - tmin < acc) {
      set_state(tmax, false, false, Vec3(0.0));
      return;
    }
    if (tmin < acc && inv3 == 1 && std::fabs(value(tmin)) < maxg * acc * 4.0) {
      tmin = acc * 5.0;
      if (value(tmin) < 0) inv3 = -1;
    }
    for (; itrace < total; itrace++) {
      const std::optional<double> root = find_root(tmin, tmax);
      set_state(tmin, inv3 == -1, false, d);
      if (!root) break;
      if (out.items.size() < 64) roots |= uint64_t{1} << out.items.size();
      set_state(*root, inv3 != -1, itrace < visible, root_normals ? gradient_normal(iso, p0 + *root * d) : Vec3(0.0));
      tmin = *root + acc * 5.0;
      if (tmax - tmin < acc) break;
      inv3 = -inv3;
    }
    set_state(tmax, false, exit_listed, span->n2);
  }
};

Solver make_solver(const Ray& ray, const IsosurfaceLeaf& leaf, CrossingList& out) {
  const double vlength = glm::length(ray.dir);
  return Solver{leaf.iso, *leaf.stats, ray.origin, ray.dir, vlength, leaf.stats->max_gradient.load(std::memory_order_relaxed),
                0.0, 1, out, false, true, 0};
}

void finish(const Solver& s) {
  raise(s.stats.gradient, s.gradient);
  if (s.iso.evaluate) raise(s.stats.max_gradient, s.maxg);
}

}  // namespace

Prepared<IsosurfaceLeaf> prepare(const Isosurface& iso, const Transform&, PrepareContext&) {
  IsosurfaceLeaf leaf{iso, std::make_shared<IsosurfaceStats>()};
  leaf.stats->max_gradient.store(iso.max_gradient);
  return {leaf, false};
}

SolidRules solid_rules(const IsosurfaceLeaf&) {
  SolidRules r;
  r.surface_inside = true;  // f = threshold counts as inside, and so do the box container's walls
  return r;
}

Aabb bounds(const IsosurfaceLeaf& leaf) {
  const Isosurface& iso = leaf.iso;
  if (iso.sphere_container) return {iso.sphere_center - Vec3(iso.sphere_radius), iso.sphere_center + Vec3(iso.sphere_radius)};
  return {iso.box_lo, iso.box_hi};
}

bool inside(const Vec3& p, const IsosurfaceLeaf& leaf) {
  const Isosurface& iso = leaf.iso;
  if (iso.sphere_container) {
    const Vec3 o = iso.sphere_center - p;
    if (glm::dot(o, o) > iso.sphere_radius * iso.sphere_radius) return false;
  } else {
    for (int a = 0; a < 3; a++)
      if (p[a] < iso.box_lo[a] || p[a] > iso.box_hi[a]) return false;
  }
  return function_at(iso, p) - iso.threshold <= 0.0;
}

void line_crossings(const Ray& ray, const IsosurfaceLeaf& leaf, double, double, CrossingList& out) {
  Solver s = make_solver(ray, leaf, out);
  s.run(ray, leaf.iso.max_trace, kIsosurfaceMaxTrace);
  finish(s);
}

std::optional<Crossing> first_crossing(const Ray& ray, const IsosurfaceLeaf& leaf, double t_lo, double t_hi, bool any_hit,
                                       CrossingList& scratch) {
  // The normal (4 evaluations of the function) only of the root returned, and none for shadow rays.
  Solver s = make_solver(ray, leaf, scratch);
  s.root_normals = false;
  s.run(ray, leaf.iso.max_trace, leaf.iso.max_trace);
  finish(s);
  for (size_t i = 0; i < scratch.items.size(); i++) {
    Crossing c = scratch.items[i];
    if (!c.visible || !(c.t > t_lo && c.t < t_hi)) continue;
    const bool root = i < 64 && (s.roots >> i & 1);
    if (root && !any_hit) c.normal = gradient_normal(leaf.iso, ray.origin + c.t * ray.dir);
    return c;
  }
  return std::nullopt;
}

double isosurface_found_gradient(const IsosurfaceLeaf& leaf) { return leaf.stats->gradient.load(); }

std::string isosurface_gradient_warning(const IsosurfaceLeaf& leaf) {
  if (leaf.iso.evaluate) return "";
  const double found = leaf.stats->gradient.load(), set = leaf.stats->max_gradient.load();
  constexpr double kEpsilon = 1e-10;
  if (found <= kEpsilon || set <= kEpsilon) return "";
  const double diff = set - found, prop = std::fabs(set / found);
  char buf[400];
  if ((prop <= 0.9 && diff <= -0.5) || ((prop <= 0.95 || diff <= -0.1) && set < 10.0)) {
    std::snprintf(buf, sizeof buf,
                  "The maximum gradient found was %0.3f, but max_gradient of the isosurface was set to %0.3f. "
                  "The isosurface may contain holes! Adjust max_gradient to get a proper rendering of the isosurface.",
                  static_cast<float>(found), static_cast<float>(set));
    return buf;
  }
  if (diff >= 10.0 || (prop >= 1.1 && diff >= 0.5)) {
    std::snprintf(buf, sizeof buf,
                  "The maximum gradient found was %0.3f, but max_gradient of the isosurface was set to %0.3f. "
                  "Adjust max_gradient to get a faster rendering of the isosurface.",
                  static_cast<float>(found), static_cast<float>(set));
    return buf;
  }
  return "";
}

}  // namespace solidray

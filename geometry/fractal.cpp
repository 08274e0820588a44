// Julia fractals: the 3-D slice (w from the slice hyperplane) of the filled Julia set of
// z -> f(z) + c over quaternions or hypercomplex numbers. A ray is traced as POV-Ray traces it
// (fractal.cpp, quatern.cpp, hcmplx.cpp in POV-Ray 3.7), since the marcher decides which thin
// parts are seen: from the bounding sphere it steps by the distance estimate (never less than
// 1 / precision) until the inside state changes, then bisects down to 1e-7. Its quirks are kept
// where they change pictures: the hypercomplex "cube" iterates z² (with its own step estimate),
// the inside test of the hypercomplex functions starts from z = y, and the normals come from
// POV-Ray's derivative recurrences (for the functions, f rather than f').
#include "geometry/primitives.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// POV-Ray's tolerances: the marcher's (fractal.cpp), the step estimate's (hcmplx.cpp), EPSILON.
constexpr double kMarchTolerance = 1e-7;
constexpr double kStepTolerance = 1e-8;
constexpr double kPovEpsilon = 1e-10;
// The hypercomplex step estimate is trusted only below this many times the precision step.
constexpr double kStepTrust = 30.0;

using Cmplx = Vec2;

// ---- complex functions, as POV-Ray defines them (branches and special cases included) ----

Cmplx c_mul(const Cmplx& a, const Cmplx& b) { return {a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x}; }
// a / b; a zero b leaves the result 0 (POV-Ray leaves it unset).
Cmplx c_div(const Cmplx& a, const Cmplx& b) {
  const double mod = b.x * b.x + b.y * b.y;
  if (mod == 0.0) return Cmplx(0.0);
  const double bx = b.x / mod, by = -b.y / mod;
  return {a.x * bx - a.y * by, a.x * by + a.y * bx};
}
Cmplx c_ln(const Cmplx& z) { return {std::log(std::sqrt(z.x * z.x + z.y * z.y)), std::atan2(z.y, z.x)}; }
// The principal square root from the modulus' fourth root and half the angle.
Cmplx c_sqrt(const Cmplx& z) {
  if (z.x == 0.0 && z.y == 0.0) return Cmplx(0.0);
  const double mag = std::sqrt(std::sqrt(z.x * z.x + z.y * z.y)), theta = std::atan2(z.y, z.x) / 2.0;
  return {mag * std::cos(theta), mag * std::sin(theta)};
}
Cmplx c_atanh(const Cmplx& z) {
  if (z.x == 0.0) return {0.0, std::atan(z.y)};
  if (std::abs(z.x) == 1.0 && z.y == 0.0) return Cmplx(0.0);  // a pole; POV-Ray leaves it unset
  if (std::abs(z.x) < 1.0 && z.y == 0.0) return {std::log((1.0 + z.x) / (1.0 - z.x)) / 2.0, 0.0};
  return 0.5 * c_ln(c_div({1.0 + z.x, z.y}, {1.0 - z.x, -z.y}));
}
Cmplx c_atan(const Cmplx& z) {
  if (z.x == 0.0 && z.y == 0.0) return Cmplx(0.0);
  if (z.y == 0.0) return {std::atan(z.x), 0.0};
  if (z.x == 0.0) {
    const Cmplx t = c_atanh({z.y, 0.0});
    return {-t.y, t.x};
  }
  const Cmplx iz{-z.y, z.x};
  const Cmplx l = c_ln(c_div({1.0 - iz.x, -iz.y}, {1.0 + iz.x, iz.y}));
  return {-l.y * 0.5, 0.5 * l.x};
}

Cmplx complex_function(FractalFunction f, const Cmplx& z, const Vec2& exponent) {
  switch (f) {
    case FractalFunction::exp: return std::exp(z.x) * Cmplx(std::cos(z.y), std::sin(z.y));
    case FractalFunction::ln: return c_ln(z);
    case FractalFunction::sin: return {std::sin(z.x) * std::cosh(z.y), std::cos(z.x) * std::sinh(z.y)};
    case FractalFunction::cos: return {std::cos(z.x) * std::cosh(z.y), -std::sin(z.x) * std::sinh(z.y)};
    case FractalFunction::sinh: return {std::sinh(z.x) * std::cos(z.y), std::cosh(z.x) * std::sin(z.y)};
    case FractalFunction::cosh: return {std::cosh(z.x) * std::cos(z.y), std::sinh(z.x) * std::sin(z.y)};
    case FractalFunction::tan: {
      const double denom = std::cos(2.0 * z.x) + std::cosh(2.0 * z.y);
      return denom == 0.0 ? Cmplx(0.0) : Cmplx(std::sin(2.0 * z.x) / denom, std::sinh(2.0 * z.y) / denom);
    }
    case FractalFunction::tanh: {
      const double denom = std::cosh(2.0 * z.x) + std::cos(2.0 * z.y);
      return denom == 0.0 ? Cmplx(0.0) : Cmplx(std::sinh(2.0 * z.x) / denom, std::sin(2.0 * z.y) / denom);
    }
    case FractalFunction::asin: {  // -i ln(i z + sqrt(1 - z²))
      const Cmplx zz = c_mul(z, z);
      const Cmplx l = c_ln(c_sqrt({1.0 - zz.x, -zz.y}) + Cmplx(-z.y, z.x));
      return {l.y, -l.x};
    }
    case FractalFunction::acos: {  // -i ln(z + sqrt(z² - 1))
      const Cmplx zz = c_mul(z, z);
      const Cmplx l = c_ln(c_sqrt({zz.x - 1.0, zz.y}) + z);
      return {l.y, -l.x};
    }
    case FractalFunction::asinh: {
      const Cmplx zz = c_mul(z, z);
      return c_ln(c_sqrt({zz.x + 1.0, zz.y}) + z);
    }
    case FractalFunction::acosh: {
      const Cmplx zz = c_mul(z, z);
      return c_ln(c_sqrt({zz.x - 1.0, zz.y}) + z);
    }
    case FractalFunction::atan: return c_atan(z);
    case FractalFunction::atanh: return c_atanh(z);
    case FractalFunction::pwr: {
      if (z.x == 0.0 && z.y == 0.0) return Cmplx(0.0);
      const Cmplx t = c_mul(c_ln(z), exponent);
      const double e = t.x < -690.0 ? 0.0 : std::exp(t.x);
      return {e * std::cos(t.y), e * std::sin(t.y)};
    }
    case FractalFunction::sqr:
    case FractalFunction::cube:
    case FractalFunction::reciprocal:
    case FractalFunction::count: break;  // not complex functions (iterated in hypercomplex form)
  }
  return z;
}

// ---- hypercomplex arithmetic ----

// The hypercomplex product (commutative).
Vec4 h_mul(const Vec4& a, const Vec4& b) {
  return {a.x * b.x - a.y * b.y - a.z * b.z + a.w * b.w, a.y * b.x + a.x * b.y - a.w * b.z - a.z * b.w,
          a.z * b.x - a.w * b.y + a.x * b.z - a.y * b.w, a.w * b.x + a.z * b.y + a.y * b.z + a.x * b.w};
}
Vec4 h_sqr(const Vec4& a) {
  return {a.x * a.x - a.y * a.y - a.z * a.z + a.w * a.w, 2.0 * (a.x * a.y - a.z * a.w),
          2.0 * (a.z * a.x - a.w * a.y), 2.0 * (a.w * a.x + a.z * a.y)};
}
// 1 / a; where it has none, 0 (POV-Ray leaves it unset).
Vec4 h_reciprocal(const Vec4& a) {
  const double det = ((a.x - a.w) * (a.x - a.w) + (a.y + a.z) * (a.y + a.z)) *
                     ((a.x + a.w) * (a.x + a.w) + (a.y - a.z) * (a.y - a.z));
  if (det == 0.0) return Vec4(0.0);
  const double mod = a.x * a.x + a.y * a.y + a.z * a.z + a.w * a.w, m = a.x * a.w - a.y * a.z;
  return {(a.x * mod - 2 * a.w * m) / det, (-a.y * mod - 2 * a.z * m) / det, (-a.z * mod - 2 * a.y * m) / det,
          (a.w * mod - 2 * a.x * m) / det};
}
// A complex function on a hypercomplex number through its two complex (duplex) parts.
Vec4 h_function(const PreparedFractal& f, const Vec4& a) {
  const Cmplx ra = complex_function(f.f.function, {a.x - a.w, a.y + a.z}, f.f.exponent);
  const Cmplx rb = complex_function(f.f.function, {a.x + a.w, a.y - a.z}, f.f.exponent);
  return {0.5 * (ra.x + rb.x), 0.5 * (ra.y + rb.y), 0.5 * (ra.y - rb.y), 0.5 * (rb.x - ra.x)};
}

// ---- the iterations ----

// The orbit of the last iteration (POV-Ray's iteration stack), in caller memory: point i at
// v[4i .. 4i + 3].
struct Orbit {
  double* v;
  Vec4 operator[](int i) const { return {v[4 * i], v[4 * i + 1], v[4 * i + 2], v[4 * i + 3]}; }
  void set(int i, const Vec4& z) {
    v[4 * i] = z.x, v[4 * i + 1] = z.y, v[4 * i + 2] = z.z, v[4 * i + 3] = z.w;
  }
};

double sum4(const Vec4& a, const Vec4& b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }

bool quaternion(const PreparedFractal& f) { return f.f.algebra == FractalAlgebra::quaternion; }
bool cube(const PreparedFractal& f) { return f.f.function == FractalFunction::cube; }

// The fourth coordinate of a point of the slice.
double slice_w(const JuliaFractal& f, const Vec3& p) {
  return (f.slice_distance - f.slice.x * p.x - f.slice.y * p.y - f.slice.z * p.z) / f.slice.w;
}

// |z|² summed as POV-Ray sums it for each kind, and whether it escapes.
bool escapes(const PreparedFractal& f, const Vec4& z, double& norm) {
  if (quaternion(f)) norm = (z.y * z.y + z.z * z.z + z.w * z.w) + z.x * z.x;
  else if (f.f.function == FractalFunction::sqr) norm = (z.x * z.x + z.w * z.w) + (z.y * z.y + z.z * z.z);
  else norm = z.x * z.x + z.y * z.y + z.z * z.z + z.w * z.w;
  return norm > f.exit_value;
}

// One step z -> f(z) + c.
Vec4 step(const PreparedFractal& f, const Vec4& z) {
  const Vec4& c = f.f.julia;
  if (quaternion(f)) {
    const double d = z.y * z.y + z.z * z.z + z.w * z.w, x2 = z.x * z.x;
    if (cube(f)) {
      const double t = 3.0 * x2 - d;
      return {z.x * (x2 - 3.0 * d) + c.x, z.y * t + c.y, z.z * t + c.z, z.w * t + c.w};
    }
    const double x = 2.0 * z.x;
    return {x2 - d + c.x, x * z.y + c.y, x * z.z + c.z, x * z.w + c.w};
  }
  switch (f.f.function) {
    case FractalFunction::sqr: {
      const double xw = z.x * z.x + z.w * z.w, yz = z.y * z.y + z.z * z.z;
      return Vec4(xw - yz, 2.0 * (z.x * z.y - z.z * z.w), 2.0 * (z.x * z.z - z.w * z.y), 2.0 * (z.x * z.w + z.y * z.z)) +
             c;
    }
    case FractalFunction::cube: return h_sqr(z) + c;  // POV-Ray's hypercomplex cube squares
    case FractalFunction::reciprocal: return h_reciprocal(z) + c;
    case FractalFunction::exp:
    case FractalFunction::ln:
    case FractalFunction::sin:
    case FractalFunction::asin:
    case FractalFunction::cos:
    case FractalFunction::acos:
    case FractalFunction::tan:
    case FractalFunction::atan:
    case FractalFunction::sinh:
    case FractalFunction::asinh:
    case FractalFunction::cosh:
    case FractalFunction::acosh:
    case FractalFunction::tanh:
    case FractalFunction::atanh:
    case FractalFunction::pwr:
    case FractalFunction::count: break;
  }
  return h_function(f, z) + c;
}

// POV-Ray's iteration (the inside test): true when the orbit stays bounded; the orbit goes to
// `orbit` (max_iteration + 1 points) when given. The hypercomplex functions start from z = y.
bool iterate(const PreparedFractal& f, const Vec3& p, Orbit* orbit) {
  const bool func = !quaternion(f) && f.f.function != FractalFunction::sqr && f.f.function != FractalFunction::cube &&
                    f.f.function != FractalFunction::reciprocal;
  const Vec3 q{p.x, p.y, func ? p.y : p.z};
  Vec4 z(q, slice_w(f.f, q));
  if (orbit) orbit->set(0, z);
  for (int i = 1; i <= f.f.max_iteration; i++) {
    double norm;
    if (escapes(f, z, norm)) return false;
    z = step(f, z);
    if (orbit) orbit->set(i, z);
  }
  return true;
}

// The normal from the orbit's first n_max + 1 points (POV-Ray's Normal_Calc_* recurrences).
Vec3 orbit_normal(const PreparedFractal& f, int n_max, const Orbit& orbit) {
  if (quaternion(f)) {
    // Three rows of the derivative carried along the orbit.
    Vec4 n[3] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
    for (int i = 1; i <= n_max; i++) {
      const Vec4 z = orbit[i - 1];
      for (Vec4& r : n) {
        if (cube(f)) {
          const double t = z.y * z.y + z.z * z.z + z.w * z.w, x2 = z.x * z.x;
          const double x3 = x2 - t, x4 = 3.0 * x2 - t;
          const double d = 2.0 * (r.y * z.y + r.z * z.z + r.w * z.w), d2 = 6.0 * z.x * r.x - d;
          r = {(r.x * x3 - z.x * d) * 3.0, r.y * x4 + z.y * d2, r.z * x4 + z.z * d2, r.w * x4 + z.w * d2};
        } else {
          r = {r.x * z.x - r.y * z.y - r.z * z.z - r.w * z.w, r.x * z.y + z.x * r.y, r.x * z.z + z.x * r.z,
               r.x * z.w + z.x * r.w};
        }
      }
    }
    const Vec4 z = orbit[n_max];
    return {sum4(n[0], z), sum4(n[1], z), sum4(n[2], z)};
  }
  Vec4 a = orbit[0];
  double scale = 2.0;
  for (int i = 1; i < n_max; i++) {
    if (f.f.function == FractalFunction::sqr) a = h_mul(orbit[i], a), scale *= 2.0;
    else if (f.f.function == FractalFunction::cube) a = h_mul(orbit[i], a);
    else if (f.f.function == FractalFunction::reciprocal) a = h_mul(a, -h_sqr(h_reciprocal(orbit[i])));
    else a = h_mul(h_function(f, orbit[i]), a);  // f itself, not f' (as POV-Ray)
  }
  const Vec4 n = orbit[n_max] * (f.f.function == FractalFunction::sqr ? scale : 1.0);
  return {a.x * n.x + a.y * n.y + a.z * n.z + a.w * n.w, -a.y * n.x + a.x * n.y - a.w * n.z + a.z * n.w,
          -a.z * n.x - a.w * n.y + a.x * n.z + a.y * n.w};
}

// POV-Ray's iteration with a distance estimate (D_Iteration_*): true when the orbit stays
// bounded, and in `dist` how far the marcher may step from p along `dir`.
bool iterate_estimate(const PreparedFractal& f, const Vec3& p, const Vec3& dir, double& dist, Orbit& orbit) {
  Vec4 z(p, slice_w(f.f, p));
  orbit.set(0, z);
  for (int i = 1; i <= f.f.max_iteration; i++) {
    double norm;
    if (escapes(f, z, norm)) {
      if (quaternion(f)) {
        // G / |G'| from the product of the orbit, G'(z) = 2^i (or 3^i) times it.
        Vec4 a = orbit[0];
        double scale = cube(f) ? 1.0 / 3.0 : 0.5;
        for (int j = 1; j < i; j++) {
          const Vec4& b = orbit[j];
          a = {a.x * b.x - a.y * b.y - a.z * b.z - a.w * b.w, a.x * b.y + a.y * b.x + a.w * b.z - a.z * b.w,
               a.x * b.z + a.z * b.x + a.y * b.w - a.w * b.y, a.x * b.w + a.w * b.x + a.z * b.y - a.y * b.z};
          scale /= cube(f) ? 3.0 : 2.0;
        }
        dist = scale * std::sqrt(norm / sum4(a, a)) * std::log(norm);
        return false;
      }
      // A Newton step on |z|² along the ray, trusted only when it is moderate.
      double s = glm::dot(orbit_normal(f, i - 1, orbit), dir);
      dist = f.f.precision;
      if (s < -kStepTolerance) {
        s *= -2.0;
        if (norm > f.f.precision * s && norm < kStepTrust * f.f.precision * s) dist = norm / s;
      }
      return false;
    }
    z = step(f, z);
    orbit.set(i, z);
  }
  dist = f.f.precision;
  return true;
}

// Where a unit-speed line from `origin` along `dir` is inside a sphere of squared radius r2 at
// the origin (POV-Ray's Sphere::Intersect, which also refuses spheres behind the origin).
bool sphere_span(const Vec3& origin, const Vec3& dir, double r2, double& t0, double& t1) {
  const Vec3 oc = -origin;
  const double oc2 = glm::dot(oc, oc), closest = glm::dot(oc, dir);
  if (oc2 >= r2 && closest < kPovEpsilon) return false;
  const double half2 = r2 - oc2 + closest * closest;
  if (!(half2 > kPovEpsilon)) return false;
  const double half = std::sqrt(half2);
  t0 = closest - half;
  t1 = closest + half;
  return true;
}

// Where a march starts and ends: the inside state at its start, and where the ray leaves the
// bounding sphere (-inf for a ray that misses it).
struct MarchEnds {
  bool starts_inside = false;
  double exit = -kInfinity;
};

// The marcher. Calls found(t, normal) for each crossing, in order, with t along the ray; stops
// when found returns true.
template <class Found>
MarchEnds march(const Ray& ray, const PreparedFractal& f, std::vector<double>& memory, Found&& found) {
  // The direction as POV-Ray makes it: kept when the fractal has no transform, else scaled by
  // the reciprocal of its length unless that is exactly 1 (the march is rounding-sensitive: a
  // point on the bounding sphere escapes or not by one ulp, so the same rounding is kept).
  Vec3 dir = ray.dir;
  double len = 1.0;
  if (f.transformed) {
    const double len2 = glm::dot(dir, dir);
    if (len2 == 0.0) return {};
    if (len2 != 1.0) {
      len = 1.0 / std::sqrt(len2);
      dir *= len;
    }
  }
  double depth, depth_max;
  if (!sphere_span(ray.origin, dir, f.radius * f.radius, depth, depth_max) || depth_max < kMarchTolerance) return {};
  depth = std::max(depth, kMarchTolerance);
  MarchEnds ends{false, depth_max * len};
  memory.resize(4 * size_t(f.f.max_iteration + 1));
  Orbit orbit{memory.data()};
  Vec3 next = ray.origin + depth * dir;
  double dist, dist_next = 0.0;
  bool current = iterate_estimate(f, next, dir, dist, orbit);
  if (current) {  // starting inside: step off the surface the ray may have left
    next += 2.0 * kMarchTolerance * dir;
    depth += 2.0 * kMarchTolerance;
    if (depth > depth_max) return {true, ends.exit};
    current = iterate_estimate(f, next, dir, dist, orbit);
  }
  ends.starts_inside = current;
  bool last = false;
  while (depth < depth_max) {
    // Step until the state changes, keeping the last point before the change.
    Vec3 p;
    bool next_state;
    for (;;) {
      dist = std::max(dist, f.f.precision);
      depth += dist;
      if (depth > depth_max) return ends;
      p = next;
      next += dist * dir;
      next_state = iterate_estimate(f, next, dir, dist_next, orbit);
      if (next_state != current) {
        depth -= dist;
        break;
      }
      dist = dist_next;
    }
    // Bisect down to the tolerance, keeping p on the starting side.
    while (dist > kMarchTolerance) {
      dist *= 0.5;
      const Vec3 mid = p + dist * dir;
      last = iterate(f, mid, &orbit);
      if (last == current) {
        p = mid;
        depth += dist;
        if (depth > depth_max) return ends;
      }
    }
    // The normal from the orbit of the point just inside.
    if (!current) {
      p += dist * dir;
      depth += dist;
      iterate(f, p, &orbit);
    } else if (last != current) {
      iterate(f, p, &orbit);
    }
    if (found(depth * len, orbit_normal(f, f.f.max_iteration, orbit))) return ends;
    // Go on from the point past the change (POV-Ray also keeps its depth there).
    depth = glm::dot(next - ray.origin, dir);
    dist = dist_next;
    current = next_state;
  }
  return ends;
}

}  // namespace

Prepared<PreparedFractal> prepare(const JuliaFractal& j, const Transform& world, PrepareContext&) {
  PreparedFractal f{j};
  f.transformed = !is_identity(world);
  if (j.algebra == FractalAlgebra::quaternion) {
    f.radius = std::min(2.0, 1.0 + glm::length(j.julia) + kMarchTolerance);
    f.exit_value = f.radius * f.radius + kMarchTolerance;
  } else {
    f.radius = 4.0;
    f.exit_value = 16.0;
  }
  return {f, false};
}

SolidRules solid_rules(const PreparedFractal&) { return {}; }
Aabb bounds(const PreparedFractal& f) { return {Vec3(-f.radius), Vec3(f.radius)}; }
bool inside(const Vec3& p, const PreparedFractal& f) { return iterate(f, p, nullptr); }

void line_crossings(const Ray& ray, const PreparedFractal& f, double t_lo, double t_hi, CrossingList& out) {
  out.items.clear();
  bool state = false;
  int count = 0;
  const MarchEnds ends = march(ray, f, out.values, [&](double t, const Vec3& n) {
    if (t >= t_hi) return true;
    count++;
    if (t <= t_lo) state = !state;
    else out.items.push_back(Crossing{t, n});
    return false;
  });
  out.starts_inside = ends.starts_inside != state;
  // A set reaching the bounding sphere is left there without a crossing the marcher sees (nor
  // does POV-Ray, which tests points instead): the state changes with no visible surface.
  if (ends.starts_inside != (count % 2 == 1) && ends.exit < t_hi) {
    Crossing leave{ends.exit, ray.dir};
    leave.visible = false;
    if (ends.exit <= t_lo) out.starts_inside = !out.starts_inside;
    else out.items.push_back(leave);
  }
}

std::optional<Crossing> first_crossing(const Ray& ray, const PreparedFractal& f, double t_lo, double t_hi, bool,
                                       CrossingList& scratch) {
  // Outside CSG POV-Ray stops at the first crossing found, even one too near to count.
  std::optional<Crossing> first;
  march(ray, f, scratch.values, [&](double t, const Vec3& n) {
    if (t > t_lo && t < t_hi) first = Crossing{t, n};
    return true;
  });
  return first;
}

}  // namespace solidray

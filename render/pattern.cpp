#include "render/pattern.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "func/function.h"
#include "lang/compiled_object.h"
#include "render/fractals.h"
#include "render/image_map.h"
#include "render/media.h"
#include "render/noise.h"
#include "render/tiling.h"

namespace solidray {
namespace {

// POV-Ray's EPSILON, used by several patterns to nudge lattice boundaries.
constexpr double kEpsilon = 1e-10;

// v rounded to single precision, as POV stores frequency, phase, exponent and agate_turb.
double single(double v) { return static_cast<double>(static_cast<float>(v)); }

// An integer-valued double as an int with the same low bits (exact below 2^31, where POV's own
// int casts are defined), so parity and the 12-bit hashes stay right for far-away points.
int low_bits(double v) {
  if (!std::isfinite(v)) return 0;
  return std::fabs(v) < 2147483647.0 ? static_cast<int>(v)
                                     : static_cast<int>(static_cast<long long>(std::fmod(v, 4096.0)));
}

// Fraction of v in [0,1), computed the way POV's brick does (truncate, then wrap negatives).
double brick_frac(double v) {
  double f = v - std::trunc(v);
  if (f < 0.0) f += 1.0;
  return f;
}

double brick(const Vec3& p, const PatternDesc& d) {
  // POV stores the mortar 2*EPSILON thinner than written, in single precision (where the
  // EPSILON vanishes for ordinary widths), and shifts the lattice by it.
  const double mortar = static_cast<double>(static_cast<float>(d.mortar - 2.0 * kEpsilon));
  const Vec3 q = p + Vec3(kEpsilon + mortar);
  const Vec3 size = d.brick_size;
  const Vec3 m = Vec3(mortar) / size;
  // Horizontal mortar layers.
  if (brick_frac(q.y / size.y) <= m.y) return 0.0;
  // Which course (odd/even) decides the offset of the vertical joints.
  const bool upper = brick_frac(q.y / size.y * 0.5) > 0.5;
  if (!upper && brick_frac(q.x / size.x) <= m.x) return 0.0;
  if (upper && brick_frac(q.x / size.x + 0.5) <= m.x) return 0.0;
  if (upper && brick_frac(q.z / size.z) <= m.z) return 0.0;
  if (!upper && brick_frac(q.z / size.z + 0.5) <= m.z) return 0.0;
  return 1.0;
}

double checker(const Vec3& p) {
  const int v =
      low_bits(std::floor(p.x + kEpsilon) + std::floor(p.y + kEpsilon) + std::floor(p.z + kEpsilon));
  return (v & 1) ? 1.0 : 0.0;
}

double cells(const Vec3& p) {
  const int h = hash3d(low_bits(std::floor(p.x + kEpsilon)), low_bits(std::floor(p.y + kEpsilon)),
                       low_bits(std::floor(p.z + kEpsilon)));
  return std::min(pattern_random(static_cast<std::uint32_t>(h)), 1.0);
}

// The 81 cube offsets within a "3D knight move" of a cell: POV's set, the 27 inner cubes first
// so that the 54 outer ones can usually be skipped.
const std::array<glm::ivec3, 81>& crackle_offsets() {
  static const std::array<glm::ivec3, 81> table = [] {
    std::array<glm::ivec3, 81> t{};
    int n = 0;
    for (int pass = 0; pass < 2; pass++)
      for (int x = -2; x <= 2; x++)
        for (int y = -2; y <= 2; y++)
          for (int z = -2; z <= 2; z++) {
            const int twos = (std::abs(x) == 2) + (std::abs(y) == 2) + (std::abs(z) == 2);
            if (twos == pass) t[n++] = {x, y, z};
          }
    return t;
  }();
  return table;
}

// The random feature point of the unit cube with corner c (one per cube, POV's IntPickInCube).
Vec3 cube_point(const Vec3& c) {
  const auto seed = static_cast<std::uint32_t>(hash3d(low_bits(c.x), low_bits(c.y), low_bits(c.z)));
  return c + Vec3(pattern_random(seed), pattern_random(seed + 1), pattern_random(seed + 2));
}

double crackle(const Vec3& p, const PatternDesc& d) {
  // Distances to the three nearest feature points, under the chosen metric.
  const double metric = d.crackle_metric;
  auto dist = [&](const Vec3& v) {
    const Vec3 a = glm::abs(v);
    if (metric == 2.0) return glm::dot(v, v);
    if (metric == 1.0) return a.x + a.y + a.z;
    return std::pow(a.x, metric) + std::pow(a.y, metric) + std::pow(a.z, metric);
  };
  // floor(x - EPSILON), not a mirrored floor, so there is no seam at the origin.
  const Vec3 cell(std::floor(p.x - kEpsilon), std::floor(p.y - kEpsilon), std::floor(p.z - kEpsilon));
  double m1 = kInfinity, m2 = kInfinity, m3 = kInfinity;
  Vec3 nearest(0.0);
  // Only distances up to the last one that counts matter: m3 if form.z is used, else m2 (or m1).
  const bool need3 = d.crackle_form.z != 0.0, need2 = need3 || d.crackle_form.y != 0.0 || d.crackle_solid;
  const auto& offsets = crackle_offsets();
  for (size_t k = 0; k < offsets.size(); k++) {
    const Vec3 c = cell + Vec3(offsets[k]);
    if (k >= 27) {
      // An outer cube whose nearest possible point is no closer than the bound cannot change
      // the result (POV's comparisons are strict), so skipping it is exact.
      const Vec3 gap = glm::max(glm::max(c - p, p - (c + 1.0)), Vec3(0.0));
      const double bound = need3 ? m3 : need2 ? m2 : m1;
      if (dist(gap) >= bound) continue;
    }
    const Vec3 q = cube_point(c);
    const double s = dist(q - p);
    if (s < m1) {
      m3 = m2;
      m2 = m1;
      m1 = s;
      nearest = q;
    } else if (s < m2) {
      m3 = m2;
      m2 = s;
    } else if (s < m3) {
      m3 = s;
    }
  }
  if (d.crackle_offset != 0.0) {
    const double add = metric == 2.0   ? d.crackle_offset * d.crackle_offset
                       : metric == 1.0 ? d.crackle_offset
                                       : std::pow(d.crackle_offset, metric);
    m1 += add;
    m2 += add;
    m3 += add;
  }
  double v;
  const Vec3 f = d.crackle_form;
  if (d.crackle_solid) {
    v = noise(nearest, d.noise_generator);
  } else if (metric == 2.0) {
    v = f.x * std::sqrt(m1) + f.y * std::sqrt(m2) + f.z * std::sqrt(m3);
  } else if (metric == 1.0) {
    v = f.x * m1 + f.y * m2 + f.z * m3;
  } else {
    v = f.x * std::pow(m1, 1.0 / metric) + f.y * std::pow(m2, 1.0 / metric) +
        f.z * std::pow(m3, 1.0 / metric);
  }
  return std::clamp(v, 0.0, 1.0);
}

double granite(const Vec3& p, int gen) {
  double sum = 0.0, freq = 1.0;
  for (int i = 0; i < 6; i++, freq *= 2.0) {
    const double n = noise(p * (4.0 * freq), gen);
    const double t = gen == 1 ? std::fabs(0.5 - n) : std::min(std::fabs(1.0 - 2.0 * n), 0.5);
    sum += t / freq;
  }
  return sum;
}

double hexagon(const Vec3& p) {
  // POV maps the plane onto a 6x6 grid of half-width, sqrt(3)/2-high blocks; z < 0 is shifted by
  // one grid height (not mirrored) and x is mirrored. Values 0, 1, 2 name the three hexagons.
  constexpr double kXFactor = 0.5, kZFactor = 0.866025404;
  const double x = std::fabs(p.x);
  const double z = p.z < 0.0 ? 5.196152424 - std::fabs(p.z) : p.z;
  double xs = x / kXFactor, zs = z / kZFactor;
  xs -= std::floor(xs / 6.0) * 6.0;
  zs -= std::floor(zs / 6.0) * 6.0;
  const int xm = static_cast<int>(std::floor(xs)) % 6;
  const int zm = static_cast<int>(std::floor(zs)) % 6;
  switch (xm) {
    case 0:
    case 5:
      return (zm == 0 || zm == 5) ? 0.0 : (zm <= 2) ? 1.0 : 2.0;
    case 2:
    case 3:
      return (zm <= 1) ? 2.0 : (zm <= 3) ? 0.0 : 1.0;
    default: {
      // Blocks cut diagonally by a hexagon edge; flip the negatively sloped ones.
      double xl = xs - xm;
      const double zl = zs - zm;
      if ((xm + zm) % 2 == 1) xl = 1.0 - xl;
      if (xl == 0.0) xl = 0.0001;
      const bool below = zl / xl < 1.0;
      const int r = zm % 3;  // 0/3, 1/4, 2/5 behave alike
      if (below) return r == 0 ? 0.0 : r == 2 ? 1.0 : 2.0;
      return r == 0 ? 2.0 : r == 2 ? 0.0 : 1.0;
    }
  }
}

double radial(const Vec3& p) {
  if (std::fabs(p.x) < 0.001 && std::fabs(p.z) < 0.001) return 0.25;
  return 0.25 + (std::atan2(p.x, p.z) + kPi) / (2.0 * kPi);
}

// Angle about the z axis in [0, 2pi), measured POV's way (from -y, through +x).
double spiral_phi(double x, double y, double rad) {
  if (rad == 0.0) return 0.0;
  return x < 0.0 ? 1.5 * kPi - std::asin(y / rad) : 0.5 * kPi + std::asin(y / rad);
}

// Turbulence added by marble and the spirals: turbulence.x times the fractal noise sum.
double turb_term(const PatternDesc& d, const Vec3& p) {
  return d.has_turbulence ? d.turbulence.amount.x * turbulence(p, d.turbulence, d.noise_generator) : 0.0;
}

double spiral(const Vec3& p, const PatternDesc& d, bool second) {
  const double turb = turb_term(d, p);
  const double rad = std::sqrt(p.x * p.x + p.y * p.y);
  const double phi = spiral_phi(p.x, p.y, rad);
  const double v = p.z + rad + d.arms * phi / (2.0 * kPi) + turb;
  return second ? triangle_wave(rad) + triangle_wave(v) : v;
}

double ripples(const Vec3& p, const PatternDesc& d) {
  const int n = std::max(d.number_of_waves, 1);
  double sum = 0.0;
  for (int i = 0; i < n; i++) {
    double len = glm::length(p - wave_source(i));
    if (len == 0.0) len = 1.0;
    sum += cycloidal(len * single(d.frequency) + single(d.phase));
  }
  return 0.5 * (1.0 + sum / n);
}

double waves(const Vec3& p, const PatternDesc& d) {
  const int n = std::max(d.number_of_waves, 1);
  double sum = 0.0;
  for (int i = 0; i < n; i++) {
    double len = glm::length(p - wave_source(i));
    if (len == 0.0) len = 1.0;
    const double f = wave_frequency(i);
    sum += cycloidal(len * single(d.frequency) * f + single(d.phase)) / f;
  }
  return 0.2 * (2.5 + sum / n);
}

double wood(const Vec3& p, const PatternDesc& d) {
  Vec3 q(p.x, p.y, 0.0);
  if (d.has_turbulence) {
    // Wood bends its rings with the vector turbulence rather than warping the point.
    const Vec3 t = dturbulence(p, d.turbulence);
    q.x += cycloidal((p.x + t.x) * d.turbulence.amount.x);
    q.y += cycloidal((p.y + t.y) * d.turbulence.amount.y);
  }
  return glm::length(q);
}

double wrinkles(const Vec3& p, int gen) {
  auto octave = [gen](const Vec3& q) {
    const double n = noise(q, gen);
    return gen > 1 ? std::clamp(2.0 * n - 0.5, 0.0, 1.0) : n;
  };
  double value = octave(p), lambda = 2.0, omega = 0.5;
  for (int i = 1; i < 10; i++, lambda *= 2.0, omega *= 0.5) value += omega * octave(p * lambda);
  return value / 2.0;
}

double agate(const Vec3& p, const PatternDesc& d) {
  const double turb = single(d.agate_turb) * turbulence(p, d.turbulence, d.noise_generator);
  double v = 0.5 * (cycloidal(1.3 * turb + 1.1 * p.z) + 1.0);
  if (v < 0.0) return 0.0;
  return std::pow(std::min(1.0, v), 0.77);
}

// POV's mirrored floor: floor(x) for x >= 0, one less than floor(x) at negative integers.
double pov_floor(double x) { return x >= 0.0 ? std::floor(x) : -std::floor(-x) - 1.0; }

// Offset of p from the centre of its unit cell, scaled by POV's quilting cubic of its length.
Vec3 quilt_offset(const Vec3& p, const PatternDesc& d) {
  const Vec3 v(p.x - pov_floor(p.x) - 0.5, p.y - pov_floor(p.y) - 0.5, p.z - pov_floor(p.z) - 0.5);
  const double t = glm::length(v), it = 1.0 - t;
  // Bezier-like cubic from 0 to 1 with inner controls control0/control1, normalised by 1/sqrt(3/4).
  const double c =
      (t * t * t + 3.0 * t * it * it * d.quilt_control0 + 3.0 * t * t * it * d.quilt_control1) * 1.154700538;
  return v * c;
}

// POV's triangular tiling of the xz plane: six triangles around each vertex, values 0..5.
double triangular(const Vec3& p) {
  constexpr double kSqrt3 = 1.7320508075688772935, kSqrt3Half = 0.86602540378443864676;
  double xs = p.x - 3.0 * std::floor(p.x / 3.0);
  double zs = p.z - kSqrt3 * std::floor(p.z / kSqrt3);
  // Fold onto one unit column, mirroring the upper half row.
  const double a = std::floor(xs);
  xs -= a;
  const bool upper = zs >= kSqrt3Half;
  if (upper) zs = kSqrt3 - zs;
  double answer = 1.0;
  const double k = 1.0 - xs;
  if (xs != 0.0 && k != 0.0) {
    const int sel = (zs / xs < kSqrt3 ? 1 : 0) + (zs / k < kSqrt3 ? 2 : 0);
    answer = sel == 3 ? 0.0 : sel == 2 ? 1.0 : sel == 1 ? 3.0 : 0.0;  // sel 0 is a single point
  }
  answer = (static_cast<int>(answer) & 1) ? std::fmod(answer + 2.0 * a, 6.0)
                                          : std::fmod(6.0 + answer - 2.0 * a, 6.0);
  return upper ? 5.0 - answer : answer;
}

// POV's density ramp for planar/spherical/cylindrical/boxed: 1 at the centre, 0 from distance 1
// on, and 1 again for negative input (never happens for distances).
double density_ramp(double r) { return r < 0.0 ? 1.0 : r > 1.0 ? 0.0 : 1.0 - r; }

Color pigment_at(const PigmentDesc& pig, const std::vector<PigmentDesc>& pool, const Vec3& point, int depth,
                 const SurfacePoint* surface = nullptr);

// POV-Ray's slope pattern: the slope of the surface normal against the direction (or towards a
// point), 0 facing away to 1 facing along it, through its range, mixed with the pattern-space
// point's altitude along the second direction; wrapped into [0, 1) except that 1 stays just below.
double slope_value(const SlopeDesc& s, const Vec3& p, const SurfacePoint* surface) {
  if (!surface) return 0.0;
  double v = s.point_at ? glm::dot(surface->normal, glm::normalize(s.direction - surface->point))
                        : glm::dot(surface->normal, s.direction);
  v = std::asin(std::clamp(v, -1.0, 1.0)) / kPi * 2.0;
  v = (v + 1.0) * 0.5;
  if (s.range != 0.0) v = (v - s.low) / s.range;
  if (s.altitude_weight == 0.0) {
    if (v == 1.0) return v - kEpsilon;
    return v < 0.0 ? 1.0 + std::fmod(v, 1.0) : std::fmod(v, 1.0);
  }
  double a = glm::dot(p, s.altitude);
  if (s.altitude_range != 0.0) a = (a - s.altitude_low) / s.altitude_range;
  const double mixed = s.slope_weight * v + s.altitude_weight * a;
  // 1 is a common exact value: POV-Ray keeps it at the top of the map instead of wrapping it.
  if (mixed - 1.0 < kEpsilon && mixed >= 1.0) return mixed - kEpsilon;
  return mixed < 0.0 ? 1.0 + std::fmod(mixed, 1.0) : std::fmod(mixed, 1.0);
}

// The pattern function proper, before frequency, phase and wave type.
double raw_value(const PatternDesc& d, const Vec3& p) {
  const int gen = d.noise_generator;
  switch (d.kind) {
    case PatternKind::solid:
      return 0.0;
    case PatternKind::agate:
      return agate(p, d);
    case PatternKind::bozo:
    case PatternKind::spotted:
    case PatternKind::bumps:
      return noise(p, gen);
    case PatternKind::brick:
      return brick(p, d);
    case PatternKind::cells:
      return cells(p);
    case PatternKind::checker:
      return checker(p);
    case PatternKind::crackle:
      return crackle(p, d);
    case PatternKind::dents: {
      const double n = noise(p, gen);
      return n * n * n;
    }
    case PatternKind::gradient: {
      const double v = glm::dot(p, d.gradient);
      return v > 1.0 ? std::fmod(v, 1.0) : v;
    }
    case PatternKind::granite:
      return granite(p, gen);
    case PatternKind::hexagon:
      return hexagon(p);
    case PatternKind::leopard: {
      const double s = (std::sin(p.x) + std::sin(p.y) + std::sin(p.z)) / 3.0;
      return s * s;
    }
    case PatternKind::marble:
      return p.x + turb_term(d, p);
    case PatternKind::onion:
      return std::fmod(glm::length(p), 1.0);
    case PatternKind::radial:
      return radial(p);
    case PatternKind::ripples:
      return ripples(p, d);
    case PatternKind::spiral1:
      return spiral(p, d, false);
    case PatternKind::spiral2:
      return spiral(p, d, true);
    case PatternKind::waves:
      return waves(p, d);
    case PatternKind::wood:
      return wood(p, d);
    case PatternKind::wrinkles:
      return wrinkles(p, gen);
    case PatternKind::planar:
      return density_ramp(std::fabs(p.y));
    case PatternKind::spherical:
      return density_ramp(glm::length(p));
    case PatternKind::cylindrical:
      return density_ramp(std::sqrt(p.x * p.x + p.z * p.z));
    case PatternKind::boxed:
      return density_ramp(std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}));
    case PatternKind::quilted: {
      const Vec3 q = glm::abs(quilt_offset(p, d));
      return (q.x + q.y + q.z) / 3.0;
    }
    case PatternKind::average:
      return 0.0;  // averages blend their map entries instead
    case PatternKind::facets:
      return 0.0;  // normal-only in POV-Ray
    case PatternKind::square: {
      const bool odd_x = low_bits(std::floor(p.x)) & 1, odd_z = low_bits(std::floor(p.z)) & 1;
      return odd_x ? (odd_z ? 2.0 : 3.0) : (odd_z ? 1.0 : 0.0);
    }
    case PatternKind::triangular:
      return triangular(p);
    case PatternKind::cubic: {
      const Vec3 a = glm::abs(p);
      if (p.x >= 0 && p.x >= a.y && p.x >= a.z) return 0.0;
      if (p.y >= 0 && p.y >= a.x && p.y >= a.z) return 1.0;
      if (p.z >= 0 && p.z >= a.x && p.z >= a.y) return 2.0;
      if (p.x < 0 && p.x <= -a.y && p.x <= -a.z) return 3.0;
      if (p.y < 0 && p.y <= -a.x && p.y <= -a.z) return 4.0;
      return 5.0;
    }
    case PatternKind::function: {
      // POV-Ray's function pattern wraps values above 1 (not those below 0).
      const double args[3] = {p.x, p.y, p.z};
      const double v = evaluate(*d.function, args);
      return v > 1.0 ? std::fmod(v, 1.0) : v;
    }
    case PatternKind::image_map:
    case PatternKind::bump_map:
      return 0.0;  // colours and normals of their own (pigment_at, special_normal)
    case PatternKind::image_pattern:
      return d.image ? image_pattern_value(*d.image, p) : 0.0;
    case PatternKind::density_file:
      return d.density_file ? density_file_value(*d.density_file, d.density_interpolate, p) : 0.0;
    case PatternKind::pigment_pattern: {
      // POV-Ray's pigment_pattern: the pigment's greyscale (0.297 R + 0.589 G + 0.114 B).
      if (!d.pigment) return 0.0;
      const Vec3 c = pigment_at(d.pigment->pigment, d.pigment->pool, p, 0).rgb;
      return 0.297 * c.r + 0.589 * c.g + 0.114 * c.b;
    }
    case PatternKind::mandel:
    case PatternKind::julia:
    case PatternKind::magnet:
      return fractal_value(d.kind, d.fractal, p);
    case PatternKind::slope:
      return 0.0;  // needs the surface (slope_value, from pattern_value_local)
    case PatternKind::object:
      return d.object && compiled_inside(*d.object, p) ? 1.0 : 0.0;
    case PatternKind::tiling:
      return tiling_value(d.tiling, p);
    case PatternKind::count:
      return 0.0;  // not a pattern
  }
  return 0.0;
}

Color lerp_color(const Color& a, const Color& b, double f) {
  return {a.rgb + f * (b.rgb - a.rgb), a.filter + f * (b.filter - a.filter),
          a.transmit + f * (b.transmit - a.transmit)};
}

const std::vector<ColorMapEntry>& cached_default_map(PatternKind kind) {
  // One constant default map per pattern kind, built once.
  static const auto maps = [] {
    std::array<std::vector<ColorMapEntry>, kPatternKindCount> m;
    for (size_t k = 0; k < m.size(); k++) m[k] = default_color_map(static_cast<PatternKind>(k));
    return m;
  }();
  return maps[static_cast<size_t>(kind)];
}

// The kind whose default colour map a pattern uses: POV-Ray gives its mandel map to the exponent-2
// mandel only (higher exponents, julia and magnet use the gray map).
PatternKind map_kind(const PatternDesc& d) {
  return d.kind == PatternKind::mandel && d.fractal.exponent != 2 ? PatternKind::julia : d.kind;
}

Color pigment_at(const PigmentDesc& pig, const std::vector<PigmentDesc>& pool, const Vec3& point, int depth,
                 const SurfacePoint* surface) {
  if (pig.pattern.kind == PatternKind::solid) return pig.color;
  const Vec3 tp = pattern_point(pig.pattern, point);
  if (pig.pattern.kind == PatternKind::image_map)
    return pig.pattern.image ? image_map_color(*pig.pattern.image, tp) : Color{};
  if (pig.pattern.kind == PatternKind::average) {
    // Weighted mean of the entries (POV accumulates the weights in single precision).
    Color sum{Vec3(0.0), 0.0, 0.0};
    float total = 0.0f;
    for (const PigmentMapEntry& e : pig.pigment_map) {
      const float w = static_cast<float>(e.value);
      const Color c = (e.pigment >= 0 && e.pigment < static_cast<int>(pool.size()) && depth <= 64)
                          ? pigment_at(pool[e.pigment], pool, tp, depth + 1, surface)
                          : Color{};
      sum = {sum.rgb + double(w) * c.rgb, sum.filter + w * c.filter, sum.transmit + w * c.transmit};
      total += w;
    }
    if (total == 0.0f) return Color{};
    return {sum.rgb / double(total), sum.filter / total, sum.transmit / total};
  }
  const double value = pattern_value_local(pig.pattern, tp, surface);
  if (pig.pigment_map.empty()) {
    return color_map_lookup(pig.color_map.empty() ? cached_default_map(map_kind(pig.pattern)) : pig.color_map,
                            value);
  }
  // Sub-pigments see the point in this pigment's pattern space, as in POV-Ray.
  auto sub = [&](int index) {
    if (index < 0 || index >= static_cast<int>(pool.size()) || depth > 64) return Color{};
    return pigment_at(pool[index], pool, tp, depth + 1, surface);
  };
  const MapSpan span = map_span(pig.pigment_map, value);
  const Color c = sub(pig.pigment_map[span.cur].pigment);
  if (span.prev == span.cur) return c;
  return lerp_color(sub(pig.pigment_map[span.prev].pigment), c, span.weight);
}

// The four sample directions of POV's numeric pattern normals (a regular tetrahedron).
constexpr Vec3 kPyramid[4] = {{0.942809041, -0.333333333, 0.0},
                              {-0.471404521, -0.333333333, 0.816496581},
                              {-0.471404521, -0.333333333, -0.816496581},
                              {0.0, 1.0, 0.0}};

// POV's facets normal (bump_size is not used): the nearest random cell point to the scaled
// normal (or, with `coords`, to the point) becomes the normal, or perturbs it by vector noise.
Vec3 facets(const Vec3& p, const Vec3& normal, const PatternDesc& d) {
  const Vec3 n = glm::normalize(normal);
  const double scale = d.facets_size < 1e-6 ? 1e6 : 1.0 / d.facets_size;
  const Vec3 tv = (d.facets_coords != 0.0 ? p : n) * scale;
  const double metric = d.facets_metric;
  auto dist = [metric](const Vec3& v) {
    if (metric == 2.0) return glm::dot(v, v);
    if (metric == 1.0) return v.x + v.y + v.z;  // POV sums without abs() here
    return std::pow(std::fabs(v.x), metric) + std::pow(std::fabs(v.y), metric) +
           std::pow(std::fabs(v.z), metric);
  };
  double best = kInfinity;
  Vec3 nearest(0.0);
  // POV's candidate order: x, then y, then z from -2 to 2, within a 3D knight move.
  for (int x = -2; x <= 2; x++)
    for (int y = -2; y <= 2; y++)
      for (int z = -2; z <= 2; z++) {
        if ((std::abs(x) == 2) + (std::abs(y) == 2) + (std::abs(z) == 2) > 1) continue;
        const Vec3 sv = tv + Vec3(x, y, z);
        const Vec3 q = cube_point(glm::floor(sv - Vec3(kEpsilon)));
        const double s = dist(q - tv);
        if (s < best) {
          best = s;
          nearest = q;
        }
      }
  if (d.facets_coords == 0.0) return nearest;
  Vec3 pert = dnoise(nearest);
  pert -= n * glm::dot(pert, n);
  return n + d.facets_coords * pert;
}

// Displacement of the pattern-space normal by the special normal forms; false for other kinds.
bool special_normal(const NormalDesc& nd, const Vec3& p, Vec3& n) {
  const PatternDesc& d = nd.pattern;
  const double amount = single(nd.amount);  // POV keeps bump_size in single precision
  switch (d.kind) {
    case PatternKind::bumps:
      n += amount * dnoise(p);
      return true;
    case PatternKind::dents: {
      const double v = noise(p, d.noise_generator);
      n += (v * v * v * amount) * dnoise(p);
      return true;
    }
    case PatternKind::ripples:
    case PatternKind::waves: {
      const int count = std::max(d.number_of_waves, 1);
      const bool is_waves = d.kind == PatternKind::waves;
      for (int i = 0; i < count; i++) {
        const Vec3 v = p - wave_source(i);
        double len = glm::length(v);
        if (len == 0.0) len = 1.0;
        const double f = is_waves ? wave_frequency(i) : 1.0;
        const double s = cycloidal(len * single(d.frequency) * f + single(d.phase)) * amount / f;
        n += (s / (len * count)) * v;
      }
      return true;
    }
    case PatternKind::wrinkles: {
      Vec3 sum(0.0);
      double scale = 1.0;
      for (int i = 0; i < 10; i++, scale *= 2.0) sum += glm::abs(dnoise(p * scale) / scale);
      n += amount * sum;
      return true;
    }
    case PatternKind::quilted:
      n += amount * quilt_offset(p, d);
      return true;
    case PatternKind::facets:
      n = facets(p, n, d);
      return true;
    case PatternKind::bump_map:
      if (d.image) n = bump_map_normal(*d.image, amount, p, n);
      return true;
    case PatternKind::solid:
    case PatternKind::agate:
    case PatternKind::bozo:
    case PatternKind::brick:
    case PatternKind::cells:
    case PatternKind::checker:
    case PatternKind::crackle:
    case PatternKind::gradient:
    case PatternKind::granite:
    case PatternKind::hexagon:
    case PatternKind::leopard:
    case PatternKind::marble:
    case PatternKind::onion:
    case PatternKind::radial:
    case PatternKind::spiral1:
    case PatternKind::spiral2:
    case PatternKind::spotted:
    case PatternKind::wood:
    case PatternKind::planar:
    case PatternKind::spherical:
    case PatternKind::cylindrical:
    case PatternKind::boxed:
    case PatternKind::average:
    case PatternKind::square:
    case PatternKind::triangular:
    case PatternKind::cubic:
    case PatternKind::function:
    case PatternKind::image_map:
    case PatternKind::image_pattern:
    case PatternKind::density_file:
    case PatternKind::pigment_pattern:
    case PatternKind::mandel:
    case PatternKind::julia:
    case PatternKind::magnet:
    case PatternKind::slope:
    case PatternKind::object:
    case PatternKind::tiling:
    case PatternKind::count:
      return false;  // differentiated numerically
  }
  return false;
}

// POV's black hole warp: points within the radius are pulled towards (inverse: pushed from) the
// centre by strength * (1 - distance/radius)^falloff, optionally on a jittered repeating grid.
Vec3 black_hole(const WarpDesc& w, const Vec3& p) {
  Vec3 centre = w.hole_center;
  if (w.hole_repeat != Vec3(0.0)) {
    glm::dvec3 block(0.0);
    for (int a = 0; a < 3; a++)
      if (w.hole_repeat[a] >= kEpsilon) block[a] = std::floor(p[a] / w.hole_repeat[a]);
    if (w.hole_uncertainty != Vec3(0.0)) {
      // The same block always gets the same jitter (POV's warp random table equals the pattern one).
      const auto seed =
          static_cast<std::uint32_t>(hash3d(low_bits(block.x), low_bits(block.y), low_bits(block.z)));
      centre +=
          Vec3(pattern_random(seed), pattern_random(seed + 1), pattern_random(seed + 2)) * w.hole_uncertainty;
    }
    centre += w.hole_repeat * block;
  }
  const Vec3 delta = p - centre;
  const double len = glm::length(delta);
  if (len >= w.hole_radius) return p;
  const double t = (w.hole_radius - len) / w.hole_radius;
  const double strength = std::min(1.0, std::pow(t, w.hole_falloff) * w.hole_strength);
  return p + delta * (w.hole_inverse ? -strength : strength);
}

// Angle of (x, z) from +x, turning towards +z, in [0, 2pi), as POV's mapping warps measure it.
double azimuth(double x, double z, double len) {
  if (z == 0.0) return x > 0 ? 0.0 : kPi;
  const double theta = std::acos(x / len);
  return z < 0.0 ? 2.0 * kPi - theta : theta;
}

// Mapping-warp result (u, v, distance) laid along the warp's orientation (default +z).
Vec3 orient(const Vec3& o, double x, double y, double z) {
  if (o == Vec3(0.0, 0.0, 1.0)) return {x, y, z};
  return {o.x * z + o.y * x + o.z * x, o.x * y - o.y * z + o.z * y, -o.x * x + o.y * y + o.z * z};
}

// POV's cylindrical, spherical, toroidal, planar and cubic warps: the point becomes
// (around, up or along, distance) coordinates, scaled by distance^dist_exp.
Vec3 mapping_warp(const WarpDesc& w, const Vec3& p) {
  auto stretch = [&w](double d) {
    return w.map_dist_exp == 1.0 ? d : w.map_dist_exp != 0.0 ? std::pow(d, w.map_dist_exp) : 1.0;
  };
  switch (w.kind) {
    case WarpKind::cylindrical: {
      const double len = std::sqrt(p.x * p.x + p.z * p.z);
      if (len == 0.0) return p;
      return orient(w.map_orientation, azimuth(p.x, p.z, len) / (2.0 * kPi) * stretch(len), p.y, len);
    }
    case WarpKind::spherical: {
      const double dist = glm::length(p);
      if (dist == 0.0) return p;
      const Vec3 u = p / dist;
      const double len = std::sqrt(u.x * u.x + u.z * u.z);
      const double theta = len == 0.0 ? 0.0 : azimuth(u.x, u.z, len) / (2.0 * kPi);
      const double phi = 0.5 + std::asin(u.y) / kPi;
      return orient(w.map_orientation, theta * stretch(dist), phi * stretch(dist), dist);
    }
    case WarpKind::toroidal: {
      const double len = std::sqrt(p.x * p.x + p.z * p.z);
      if (len == 0.0) return p;
      const double theta = azimuth(p.x, p.z, len) / (2.0 * kPi);  // POV negates twice
      const double x = len - w.map_major_radius;
      const double r = std::sqrt(x * x + p.y * p.y);
      double phi = r == 0.0 ? 0.0 : std::acos(-x / r);
      if (p.y > 0.0) phi = 2.0 * kPi - phi;
      phi /= 2.0 * kPi;
      return orient(w.map_orientation, theta * stretch(r), phi * stretch(r), r);
    }
    case WarpKind::planar:
      return orient(w.map_orientation, p.x, p.y, w.map_offset);
    case WarpKind::cubic: {
      // Unfolds the six faces of a cube onto a 4x3 cross in [0,1]^2, depth in z.
      const Vec3 a = glm::abs(p);
      if (a == Vec3(0.0)) return p;
      if (p.x >= 0 && p.x >= a.y && p.x >= a.z)
        return {0.75 - 0.25 * (p.z / p.x + 1.0) / 2.0, 1.0 / 3.0 + (1.0 / 3.0) * (p.y / p.x + 1.0) / 2.0,
                p.x};
      if (p.y >= 0 && p.y >= a.x && p.y >= a.z)
        return {0.25 + 0.25 * (p.x / p.y + 1.0) / 2.0, 1.0 - (1.0 / 3.0) * (p.z / p.y + 1.0) / 2.0, p.y};
      if (p.z >= 0 && p.z >= a.x && p.z >= a.y)
        return {0.25 + 0.25 * (p.x / p.z + 1.0) / 2.0, 1.0 / 3.0 + (1.0 / 3.0) * (p.y / p.z + 1.0) / 2.0,
                p.z};
      if (p.x < 0 && p.x <= -a.y && p.x <= -a.z)
        return {0.25 * (p.z / a.x + 1.0) / 2.0, 1.0 / 3.0 + (1.0 / 3.0) * (p.y / a.x + 1.0) / 2.0, a.x};
      if (p.y < 0 && p.y <= -a.x && p.y <= -a.z)
        return {0.25 + 0.25 * (p.x / a.y + 1.0) / 2.0, (1.0 / 3.0) * (p.z / a.y + 1.0) / 2.0, a.y};
      return {1.0 - 0.25 * (p.x / a.z + 1.0) / 2.0, 1.0 / 3.0 + (1.0 / 3.0) * (p.y / a.z + 1.0) / 2.0, a.z};
    }
    case WarpKind::transform:
    case WarpKind::turbulence:
    case WarpKind::repeat:
    case WarpKind::black_hole:
      return p;  // not mapping warps (apply_warp handles them)
  }
  return p;
}

// One warp stage applied to a point on its way into pattern space.
Vec3 apply_warp(const WarpDesc& w, const Vec3& p) {
  switch (w.kind) {
    case WarpKind::transform:
      return apply_point(w.transform.inv, p);
    case WarpKind::turbulence:
      return p + dturbulence(p, w.turbulence) * w.turbulence.amount;
    case WarpKind::repeat: {
      // Tile along one axis; odd tiles are mirrored by `flip` and every tile shifted by `offset`.
      const int a = w.repeat_axis;
      const float block =
          static_cast<float>(std::floor(p[a] / w.repeat_width));  // POV keeps it in single precision
      Vec3 r = p;
      r[a] = p[a] - block * w.repeat_width;
      if (std::fmod(block, 2.0) != 0.0) {  // odd tile
        r *= w.repeat_flip;
        if (w.repeat_flip[a] < 0) r[a] = w.repeat_width + r[a];
      }
      return r + static_cast<double>(block) * w.repeat_offset;
    }
    case WarpKind::black_hole:
      return black_hole(w, p);
    case WarpKind::cylindrical:
    case WarpKind::spherical:
    case WarpKind::toroidal:
    case WarpKind::planar:
    case WarpKind::cubic:
      return mapping_warp(w, p);
  }
  return p;
}

// Normal into pattern space (POV's Warp_Normal): through every transform, outermost first.
Vec3 warp_normal(const PatternDesc& d, Vec3 n) {
  n = glm::transpose(glm::dmat3(d.transform.m)) * n;
  for (auto w = d.warps.rbegin(); w != d.warps.rend(); ++w)
    if (w->kind == WarpKind::transform) n = glm::transpose(glm::dmat3(w->transform.m)) * n;
  return n;
}

// Normal back out of pattern space (POV's UnWarp_Normal), innermost transform first.
Vec3 unwarp_normal(const PatternDesc& d, Vec3 n) {
  for (const WarpDesc& w : d.warps)
    if (w.kind == WarpKind::transform) n = glm::transpose(glm::dmat3(w.transform.inv)) * n;
  return glm::transpose(glm::dmat3(d.transform.inv)) * n;
}

// POV's slope_map: the pattern value becomes a height through a cubic Hermite spline between the
// entries' (height, slope) pairs.
double slope_map_value(const std::vector<SlopeMapEntry>& map, double value) {
  if (map.empty()) return value;
  const MapSpan span = map_span(map, value);
  const SlopeMapEntry& a = map[span.prev];
  const SlopeMapEntry& b = map[span.cur];
  if (span.prev == span.cur) return b.height;
  const double t = span.weight, t2 = t * t, t3 = t2 * t;
  return t3 * (a.slope + b.slope + 2.0 * (a.height - b.height)) -
         t2 * (2.0 * a.slope + b.slope + 3.0 * (a.height - b.height)) + t * a.slope + a.height;
}

Vec3 unit_or(const Vec3& v, const Vec3& fallback) {
  const double len = glm::length(v);
  return len > 0.0 ? v / len : fallback;
}

// Perturbed unit normal; `point` and `n` are in the space of whatever contains this normal (world
// space at the top, the parent's pattern space inside a normal_map), and so is the result.
Vec3 perturb_at(const NormalDesc& nd, const std::vector<NormalDesc>& pool, const Vec3& point, const Vec3& n,
                int depth, const SurfacePoint* surface) {
  const PatternDesc& d = nd.pattern;
  if (d.kind == PatternKind::solid) return n;
  // Into pattern space: normals map with the transpose of world_from_pattern.
  Vec3 pn = glm::normalize(warp_normal(d, n));
  const Vec3 tp = pattern_point(d, point);
  auto sub = [&](int index) {
    if (index < 0 || index >= static_cast<int>(pool.size()) || depth > 64) return pn;
    return perturb_at(pool[index], pool, tp, pn, depth + 1, surface);
  };
  if (d.kind == PatternKind::average) {
    // Weighted mean of the entries' normals, each perturbed from the same pattern-space normal.
    Vec3 sum(0.0);
    float total = 0.0f;
    for (const NormalMapEntry& e : nd.normal_map) {
      sum += double(static_cast<float>(e.value)) * sub(e.normal);
      total += static_cast<float>(e.value);
    }
    if (total != 0.0f) pn = sum / double(total);
  } else if (!nd.normal_map.empty()) {
    // Blend the two neighbouring entries' normals, each perturbed in this pattern's space.
    const MapSpan span = map_span(nd.normal_map, pattern_value_local(d, tp, surface));
    const Vec3 cur = sub(nd.normal_map[span.cur].normal);
    pn = span.prev == span.cur
             ? cur
             : (1.0 - span.weight) * sub(nd.normal_map[span.prev].normal) + span.weight * cur;
  } else if (!special_normal(nd, tp, pn)) {
    // Numeric form: sample the pattern at four tetrahedral offsets around the warped point.
    const double delta = single(nd.delta);
    const double amount = single(nd.amount) * -5.0 * (0.02 / delta);
    for (const Vec3& v : kPyramid) {
      pn += (slope_map_value(nd.slope_map, pattern_value_local(d, tp + delta * v, surface)) * amount) * v;
    }
  }
  return unit_or(unwarp_normal(d, unit_or(pn, pn)), n);
}

}  // namespace

Vec3 pattern_point(const PatternDesc& d, const Vec3& world_point) {
  // POV keeps warps as a list applied from the last written to the first: the outer transforms,
  // then each warp{} block and transform stage backwards, then the classic turbulence.
  Vec3 p = apply_point(d.transform.inv, world_point);
  for (auto w = d.warps.rbegin(); w != d.warps.rend(); ++w) p = apply_warp(*w, p);
  // Classic turbulence is a warp after the transforms, except for marble and wood, which use it
  // inside the pattern. (Agate and the spirals use it both ways, as in POV-Ray.)
  const bool warp = d.has_turbulence && d.kind != PatternKind::marble && d.kind != PatternKind::wood &&
                    d.turbulence.amount != Vec3(0.0);
  if (warp) p += dturbulence(p, d.turbulence) * d.turbulence.amount;
  return p;
}

double pattern_value_local(const PatternDesc& d, const Vec3& p, const SurfacePoint* surface) {
  double v = d.kind == PatternKind::slope ? slope_value(d.slope, p, surface) : raw_value(d, p);
  // POV wraps with 1.00001 rather than 1, so a ramp reaches its last colour before repeating.
  if (d.frequency != 0.0) v = std::fmod(v * single(d.frequency) + single(d.phase), 1.00001);
  if (v < 0.0) v -= std::floor(v);
  switch (d.wave) {
    case WaveType::ramp:
      break;
    case WaveType::sine:
      v = (1.0 + cycloidal(v)) * 0.5;
      break;
    case WaveType::triangle:
      v = triangle_wave(v);
      break;
    case WaveType::scallop:
      v = std::fabs(cycloidal(v * 0.5));
      break;
    case WaveType::cubic:
      v = v * v * (3.0 - 2.0 * v);
      break;
    case WaveType::poly:
      v = std::pow(v, single(d.exponent));
      break;
  }
  return v;
}

double pattern_value(const PatternDesc& d, const Vec3& world_point) {
  return pattern_value_local(d, pattern_point(d, world_point));
}

Color color_map_lookup(const std::vector<ColorMapEntry>& map, double value) {
  if (map.empty()) return Color{};
  const MapSpan span = map_span(map, value);
  if (span.prev == span.cur) return map[span.cur].color;
  return lerp_color(map[span.prev].color, map[span.cur].color, span.weight);
}

Color evaluate_pigment(const PigmentDesc& pigment, const std::vector<PigmentDesc>& pool,
                       const Vec3& world_point, const SurfacePoint* surface) {
  return pigment_at(pigment, pool, world_point, 0, surface);
}

bool pigment_has_filter(const PigmentDesc& pigment, const std::vector<PigmentDesc>& pool) {
  constexpr double kFilterEpsilon = 1e-10;  // POV's EPSILON test on |filter| and |transmit|
  auto clear = [](const Color& c) {
    return std::fabs(c.filter) > kFilterEpsilon || std::fabs(c.transmit) > kFilterEpsilon;
  };
  // Walk the pigment tree iteratively; the depth cap guards against cyclic pools.
  std::vector<std::pair<const PigmentDesc*, int>> todo{{&pigment, 0}};
  while (!todo.empty()) {
    const auto [pig, depth] = todo.back();
    todo.pop_back();
    if (pig->pattern.kind == PatternKind::solid) {
      if (clear(pig->color)) return true;
      continue;
    }
    if (pig->pattern.kind == PatternKind::image_map) {
      if (pig->pattern.image && image_map_has_filter(*pig->pattern.image)) return true;
      continue;
    }
    if (pig->pigment_map.empty()) {
      const auto& map = pig->color_map.empty() ? cached_default_map(map_kind(pig->pattern)) : pig->color_map;
      for (const ColorMapEntry& e : map)
        if (clear(e.color)) return true;
      continue;
    }
    for (const PigmentMapEntry& e : pig->pigment_map)
      if (e.pigment >= 0 && e.pigment < static_cast<int>(pool.size()) && depth < 64)
        todo.push_back({&pool[e.pigment], depth + 1});
  }
  return false;
}

Vec3 warp_normal_into(const PatternDesc& pattern, const Vec3& n) {
  return unit_or(warp_normal(pattern, n), n);
}

Vec3 unwarp_normal_from(const PatternDesc& pattern, const Vec3& n) {
  return unit_or(unwarp_normal(pattern, n), n);
}

Vec3 perturb_normal(const NormalDesc& nd, const Vec3& world_point, const Vec3& n) {
  return perturb_normal(nd, {}, world_point, n);
}

Vec3 perturb_normal(const NormalDesc& nd, const std::vector<NormalDesc>& pool, const Vec3& world_point,
                    const Vec3& n, const SurfacePoint* surface) {
  return perturb_at(nd, pool, world_point, n, 0, surface);
}

}  // namespace solidray

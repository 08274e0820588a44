#include "render/noise.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace solidray {
namespace {

// POV-Ray's lattice noise (generators 1 and 2) sums, over the 8 corners of the unit cell, a
// smoothstep weight times a linear function c + g.(p - corner). The coefficients come from a
// table of 267 numbers indexed by a hashed corner. The table was measured from the installed
// povray by tools/noise/derive.py (probe scenes, least squares, see tools/noise/README.md); the
// hash is the 4096-entry permutation POV builds with its LCG, confirmed by the same fit.
constexpr int kValueCount = 267;
constexpr double kLatticeValues[kValueCount] = {
#include "render/noise_table.inc"
};

// The LCG POV-Ray uses to build its tables (state kept as 32-bit two's complement).
struct Lcg {
  std::uint32_t state;
  // Next 15-bit value, as POV's `(next_rand >> 16) & 0x7FFF`.
  int next() {
    state = state * 1812433253u + 12345u;
    return static_cast<int>((state >> 16) & 0x7FFF);
  }
};

struct Tables {
  std::array<int, 8192> hash{};        // permutation of 0..4095, stored twice
  std::vector<double> pattern_random;  // 32768 uniform [0,1) values
  // Perlin noise (generator 3): permutation and unit gradients, both fully LCG-generated.
  std::array<int, 2 * 2049> perm{};
  std::array<Vec3, 2 * 2049> grad{};
};

Tables build_tables() {
  Tables t;
  for (int i = 0; i < 4096; i++) t.hash[i] = i;
  Lcg lcg{0};
  for (int i = 4095; i >= 0; i--) std::swap(t.hash[i], t.hash[lcg.next() % 4096]);
  for (int i = 0; i < 4096; i++) t.hash[4096 + i] = t.hash[i];

  // boost's uniform_real over mt19937 (default seed) maps each 32-bit output u to u / 2^32
  // (checked against povray's cells pattern by tools/noise/derive.py).
  std::mt19937 mt;
  t.pattern_random.resize(32768);
  for (double& v : t.pattern_random) v = static_cast<double>(mt()) / 4294967296.0;

  constexpr int n = 2048;
  Lcg g{1};
  for (int i = 0; i < n; i++) {
    Vec3 v;
    double len2;
    do {
      for (int j = 0; j < 3; j++) v[j] = static_cast<double>((g.next() % (n << 1)) - n) / n;
      len2 = glm::dot(v, v);
    } while (len2 > 1.0 || len2 < 1.0e-5);
    t.grad[i] = v * (1.0 / std::sqrt(len2));  // POV scales by the reciprocal
  }
  for (int i = 0; i < n; i++) t.perm[i] = i;
  for (int i = n; i > 0; i -= 2) {
    const int k = t.perm[i];
    const int j = g.next() % n;
    t.perm[i] = t.perm[j];
    t.perm[j] = k;
  }
  for (int i = 0; i < n + 2; i++) {
    t.perm[n + i] = t.perm[i];
    t.grad[n + i] = t.grad[i];
  }
  return t;
}

const Tables& tables() {
  static const Tables t = build_tables();  // constant after construction (thread-safe init)
  return t;
}

// Integer cell and fraction along one axis, exactly as POV computes them (its "range fix").
struct Axis {
  int index;    // lattice index modulo 4096
  double frac;  // position inside the cell
};

Axis lattice_axis(double x) {
  constexpr double kEpsilon = 1e-10;
  // tmp is POV's (int) cast done in double, and only its value modulo 4096 is kept, so points
  // beyond the int range (where POV's cast is undefined) still get a well-defined cell.
  if (!std::isfinite(x)) return {0, 0.0};
  const double tmp = std::trunc(x >= 0 ? x : x - (1 - kEpsilon));
  // fmod(tmp, 4096) has tmp's residue modulo 4096, which is all the mask keeps: where tmp fits
  // an integer the integer itself gives the same index, without the division.
  const long long low =
      std::abs(tmp) < 4.0e18 ? static_cast<long long>(tmp) : static_cast<long long>(std::fmod(tmp, 4096.0));
  return {static_cast<int>((low + 10000) & 0xFFF), x - tmp};
}

double scurve(double a) { return a * a * (3.0 - 2.0 * a); }

// POV keeps turbulence's lambda and omega in single precision; the octaves multiply those.
double single(double v) { return static_cast<double>(static_cast<float>(v)); }

// Everything the 8 corners of a cell share: hashes of the four (x,y) columns and the weights.
struct Cell {
  Axis ax, ay, az;
  double sx, sy, sz;
  int h[4];  // columns (ix,iy), (ix+1,iy), (ix,iy+1), (ix+1,iy+1)
};

Cell make_cell(const Tables& t, const Vec3& p) {
  Cell c;
  c.ax = lattice_axis(p.x);
  c.ay = lattice_axis(p.y);
  c.az = lattice_axis(p.z);
  c.sx = scurve(c.ax.frac);
  c.sy = scurve(c.ay.frac);
  c.sz = scurve(c.az.frac);
  for (int k = 0; k < 4; k++) {
    const int dx = k & 1, dy = k >> 1;
    c.h[k] = t.hash[t.hash[c.ax.index + dx] ^ (c.ay.index + dy)];
  }
  return c;
}

// Offset into the value table for corner column k at z layer dz.
int corner_index(const Tables& t, const Cell& c, int k, int dz) {
  return t.hash[c.h[k] ^ (c.az.index + dz)] & 0xFF;
}

// The linear corner term c + g.d with coefficients starting at kLatticeValues[m].
double corner_term(int m, const Vec3& d) {
  const double* v = kLatticeValues + m;
  return 0.5 * v[0] + v[1] * d.x + v[2] * d.y + v[3] * d.z;
}

// Raw lattice sum, roughly in [-1.05, 1].
double lattice_noise(const Vec3& p) {
  const Tables& t = tables();
  const Cell c = make_cell(t, p);
  double sum = 0.0;
  for (int dz = 0; dz < 2; dz++) {
    for (int k = 0; k < 4; k++) {
      const int dx = k & 1, dy = k >> 1;
      const double w = (dx ? c.sx : 1 - c.sx) * (dy ? c.sy : 1 - c.sy) * (dz ? c.sz : 1 - c.sz);
      const Vec3 d{c.ax.frac - dx, c.ay.frac - dy, c.az.frac - dz};
      sum += w * corner_term(corner_index(t, c, k, dz), d);
    }
  }
  return sum;
}

// Perlin's gradient noise, as POV's generator 3 builds it, roughly in [-0.62, 0.62].
double solid_noise(const Vec3& p) {
  const Tables& t = tables();
  int b0[3], b1[3];
  double r0[3], r1[3];
  for (int a = 0; a < 3; a++) {
    const double v = p[a] + 10000000.023157213;  // POV's rollover offset
    const double it = std::isfinite(v) ? std::floor(v) : 0.0;
    // As in lattice_axis: the integer's residue is fmod's where it fits.
    const long long whole =
        std::abs(it) < 4.0e18 ? static_cast<long long>(it) : static_cast<long long>(std::fmod(it, 2048.0));
    b0[a] = static_cast<int>(whole & 2047);
    b1[a] = (b0[a] + 1) & 2047;
    r0[a] = std::isfinite(v) ? v - it : 0.0;
    r1[a] = r0[a] - 1.0;
  }
  const int i = t.perm[b0[0]], j = t.perm[b1[0]];
  const int b00 = t.perm[i + b0[1]], b10 = t.perm[j + b0[1]];
  const int b01 = t.perm[i + b1[1]], b11 = t.perm[j + b1[1]];
  const double sx = scurve(r0[0]), sy = scurve(r0[1]), sz = scurve(r0[2]);
  auto at = [&](int b, double rx, double ry, double rz) { return glm::dot(t.grad[b], Vec3(rx, ry, rz)); };
  auto lerp = [](double s, double a, double b) { return a + s * (b - a); };
  const double c =
      lerp(sy, lerp(sx, at(b00 + b0[2], r0[0], r0[1], r0[2]), at(b10 + b0[2], r1[0], r0[1], r0[2])),
           lerp(sx, at(b01 + b0[2], r0[0], r1[1], r0[2]), at(b11 + b0[2], r1[0], r1[1], r0[2])));
  const double d =
      lerp(sy, lerp(sx, at(b00 + b1[2], r0[0], r0[1], r1[2]), at(b10 + b1[2], r1[0], r0[1], r1[2])),
           lerp(sx, at(b01 + b1[2], r0[0], r1[1], r1[2]), at(b11 + b1[2], r1[0], r1[1], r1[2])));
  return lerp(sz, c, d);
}

}  // namespace

double noise(const Vec3& p, int generator) {
  double sum;
  if (generator == 3) {
    // POV's bias correction for the Perlin variant.
    sum = 0.5 * (1.59 * solid_noise(p) + 0.985);
  } else if (generator == 2) {
    // POV's measured range of the raw sum, [-1.05242, 0.988997], mapped onto [0,1].
    sum = (lattice_noise(p) + 1.05242) * 0.48985582;
  } else {
    sum = lattice_noise(p) + 0.5;
  }
  return std::clamp(sum, 0.0, 1.0);
}

Vec3 dnoise(const Vec3& p) {
  // Same cell and weights as the scalar noise; component a uses the table 4a entries further on.
  // POV visits the corners in a loop around the cell (columns 0,1,3,2 at z, then back 2,3,1,0 at
  // z+1); summing in its order keeps the result equal to the last bit.
  constexpr int kColumnOrder[2][4] = {{0, 1, 3, 2}, {2, 3, 1, 0}};
  const Tables& t = tables();
  const Cell c = make_cell(t, p);
  Vec3 result(0.0);
  for (int dz = 0; dz < 2; dz++) {
    for (const int k : kColumnOrder[dz]) {
      const int dx = k & 1, dy = k >> 1;
      const double w = (dx ? c.sx : 1 - c.sx) * (dy ? c.sy : 1 - c.sy) * (dz ? c.sz : 1 - c.sz);
      const Vec3 d{c.ax.frac - dx, c.ay.frac - dy, c.az.frac - dz};
      const int m = corner_index(t, c, k, dz);
      for (int a = 0; a < 3; a++) result[a] += w * corner_term(m + 4 * a, d);
    }
  }
  return result;
}

double turbulence(const Vec3& p, const Turbulence& t, int generator) {
  // Generators 2 and 3 stretch each octave to 2n-0.5 (only the first is clipped), as POV does.
  const bool stretch = generator > 1;
  double value = stretch ? std::clamp(2.0 * noise(p, generator) - 0.5, 0.0, 1.0) : noise(p, generator);
  const double lambda = single(t.lambda), omega = single(t.omega);
  double l = lambda, o = omega;
  for (int i = 2; i <= t.octaves; i++) {
    const double n = noise(p * l, generator);
    value += o * (stretch ? 2.0 * n - 0.5 : n);
    if (i < t.octaves) {
      l *= lambda;
      o *= omega;
    }
  }
  return value;
}

Vec3 dturbulence(const Vec3& p, const Turbulence& t) {
  Vec3 result = dnoise(p);
  const double lambda = single(t.lambda), omega = single(t.omega);
  double l = lambda, o = omega;
  for (int i = 2; i <= t.octaves; i++) {
    result += o * dnoise(p * l);
    if (i < t.octaves) {
      l *= lambda;
      o *= omega;
    }
  }
  return result;
}

double cycloidal(double v) {
  // POV takes the fraction first (keeping sin's argument small), odd-symmetric for v < 0.
  if (v >= 0.0) return std::sin((v - std::floor(v)) * 2.0 * kPi);
  return -std::sin((-(v + std::floor(-v))) * 2.0 * kPi);
}

double triangle_wave(double v) {
  const double offset = v >= 0.0 ? v - std::floor(v) : v + 1.0 + std::floor(std::fabs(v));
  return offset >= 0.5 ? 2.0 * (1.0 - offset) : 2.0 * offset;
}

int hash3d(int x, int y, int z) {
  const Tables& t = tables();
  return t.hash[t.hash[t.hash[x & 0xFFF] ^ (y & 0xFFF)] ^ (z & 0xFFF)];
}

double pattern_random(std::uint32_t i) { return tables().pattern_random[i % 32768]; }

namespace {

constexpr int kWaveTableSize = 64;

Vec3 compute_wave_source(int i) {
  // POV places source i at the direction of the vector noise at <i,0,0>.
  const Vec3 d = dnoise(Vec3(static_cast<double>(i), 0.0, 0.0));
  const double len = glm::length(d);
  return len > 0.0 ? d / len : Vec3(1.0, 0.0, 0.0);
}

double compute_wave_frequency(int i) {
  // POV draws these from its LCG seeded with -560851967.
  Lcg lcg{static_cast<std::uint32_t>(-560851967)};
  int v = 0;
  for (int k = 0; k <= i; k++) v = lcg.next();
  return v * 0.000030518509476 + 0.01;
}

struct WaveTable {
  std::array<Vec3, kWaveTableSize> source;
  std::array<double, kWaveTableSize> frequency;
};

const WaveTable& wave_table() {
  static const WaveTable t = [] {
    WaveTable w;
    for (int i = 0; i < kWaveTableSize; i++) {
      w.source[i] = compute_wave_source(i);
      w.frequency[i] = compute_wave_frequency(i);
    }
    return w;
  }();
  return t;
}

}  // namespace

Vec3 wave_source(int i) { return i < kWaveTableSize ? wave_table().source[i] : compute_wave_source(i); }

double wave_frequency(int i) {
  return i < kWaveTableSize ? wave_table().frequency[i] : compute_wave_frequency(i);
}

}  // namespace solidray

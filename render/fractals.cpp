// The fractal patterns of POV-Ray 3.7 (mandel, julia, magnet), written from the iterations its
// documentation and source describe. Each step is written with the same operations in the same
// order as POV-Ray's, so the escape step, and with it the pattern value, is the same bit for bit.
#include "render/fractals.h"

#include <array>
#include <cmath>

namespace solidray {

namespace {

constexpr int kMaxExponent = 33;

// The real and imaginary parts of (a + bi)^n expand as sum_k C(n,k) a^(n-k) (ib)^k; the table holds
// C(n,k) times the sign of i^k's non-zero part (+ for k = 0, 1; - for k = 2, 3; and so on).
struct SignedBinomials {
  std::array<std::array<double, kMaxExponent + 1>, kMaxExponent + 1> c{};
  SignedBinomials() {
    for (int n = 0; n <= kMaxExponent; n++) {
      c[n][0] = 1.0;
      for (int k = 1; k <= n; k++) c[n][k] = k == n ? 1.0 : c[n - 1][k - 1] + c[n - 1][k];
    }
    for (int n = 0; n <= kMaxExponent; n++)
      for (int k = 0; k <= n; k++)
        if (k & 2) c[n][k] = -c[n][k];
  }
};

const SignedBinomials& binomials() {
  static const SignedBinomials kTable;
  return kTable;
}

// The iteration state: z = a + bi with a² and b² (the quadratic forms reuse them).
struct Z {
  double a, b, a2, b2;
};

// z ← z² + c, z³ + c, z⁴ + c, or z^n + c for n = 5..33; returns |z|².
double power_step(Z& z, int n, double cr, double ci) {
  switch (n) {
    case 2:
      z.b = 2.0 * z.a * z.b + ci;
      z.a = z.a2 - z.b2 + cr;
      break;
    case 3:
      z.b = 3.0 * z.a2 * z.b - z.b2 * z.b + ci;
      z.a = z.a2 * z.a - 3.0 * z.a * z.b2 + cr;
      break;
    case 4:
      z.b = 4.0 * (z.a2 * z.a * z.b - z.a * z.b2 * z.b) + ci;
      z.a = z.a2 * z.a2 - 6.0 * z.a2 * z.b2 + z.b2 * z.b2 + cr;
      break;
    default: {
      // POV-Ray's general exponent tracks no squares: |z|² is a·a + b·b.
      const auto& c = binomials().c[n];
      double re = std::pow(z.a, n);
      for (int k = 2; k <= n; k += 2) re += c[k] * std::pow(z.a, n - k) * std::pow(z.b, k);
      double im = 0.0;
      for (int k = 1; k <= n; k += 2) im += c[k] * std::pow(z.a, n - k) * std::pow(z.b, k);
      z.a = re + cr;
      z.b = im + ci;
      return z.a * z.a + z.b * z.b;
    }
  }
  z.a2 = z.a * z.a;
  z.b2 = z.b * z.b;
  return z.a2 + z.b2;
}

// z ← (t1 / t2)² for complex t1 and t2, the last step of both magnet formulas; returns |z|².
double set_squared_quotient(Z& z, double t1r, double t1i, double t2r, double t2i) {
  const double d = t2r * t2r + t2i * t2i;
  const double qa = (t1r * t2r + t1i * t2i) / d;
  const double qb = (t1i * t2r - t1r * t2i) / d;
  const double qb2 = qb * qb;
  z.b = 2 * qa * qb;
  z.a = qa * qa - qb2;
  z.a2 = z.a * z.a;
  z.b2 = z.b * z.b;
  return z.a2 + z.b2;
}

// z ← ((z² + c - 1) / (2z + c - 2))²  (magnet type 1); returns |z|².
double magnet1_step(Z& z, double cr, double ci) {
  const double t1r = z.a2 - z.b2 + cr - 1;
  const double t1i = 2 * z.a * z.b + ci;
  const double t2r = 2 * z.a + cr - 2;
  const double t2i = 2 * z.b + ci;
  return set_squared_quotient(z, t1r, t1i, t2r, t2i);
}

// The constants of magnet type 2 for c: c - 1 and c - 2 (real parts) and (c - 1)(c - 2).
struct Magnet2 {
  double c1r, c2r, c1c2r, c1c2i;
  Magnet2(double cr, double ci)
      : c1r(cr - 1), c2r(cr - 2), c1c2r(c1r * c2r - ci * ci), c1c2i((c1r + c2r) * ci) {}
};

// z ← ((z³ + 3(c-1)z + (c-1)(c-2)) / (3z² + 3(c-2)z + (c-1)(c-2) + 1))²  (magnet type 2).
double magnet2_step(Z& z, const Magnet2& m, double ci) {
  const double a = z.a, b = z.b, a2 = z.a2, b2 = z.b2;
  const double t1r = a2 * a - 3 * a * b2 + 3 * (a * m.c1r - b * ci) + m.c1c2r;
  const double t1i = 3 * a2 * b - b2 * b + 3 * (a * ci + b * m.c1r) + m.c1c2i;
  const double t2r = 3 * (a2 - b2) + 3 * (a * m.c2r - b * ci) + m.c1c2r + 1;
  const double t2i = 6 * a * b + 3 * (a * ci + b * m.c2r) + m.c1c2i;
  return set_squared_quotient(z, t1r, t1i, t2r, t2i);
}

// POV-Ray's colouring of a point that escaped at step `step` (counted from 0) at z = a + bi.
double exterior_value(const FractalDesc& f, int step, double a, double b) {
  const double k = f.exterior_factor;
  switch (f.exterior_type) {
    case 0: return k;
    case 1: return static_cast<double>(step) / static_cast<double>(f.iterations);
    case 2: return a * k;
    case 3: return b * k;
    case 4: return a * a * k;
    case 5: return b * b * k;
    case 6: return std::sqrt(a * a + b * b) * k;
    // The parser keeps the moduli at 1 or more.
    case 7: return static_cast<double>(static_cast<unsigned>(step) % static_cast<unsigned>(k)) / k;
    case 8: return static_cast<double>(static_cast<unsigned>(step) % static_cast<unsigned>(1 + k)) / k;
    default: return 0.0;  // the parser allows 0 to 8 only
  }
}

// POV-Ray's colouring of a point that did not escape: z = a + bi after the last step, mindist2
// the smallest |z|² met on the way.
double interior_value(const FractalDesc& f, double a, double b, double mindist2) {
  const double k = f.interior_factor;
  switch (f.interior_type) {
    case 0: return k;
    case 1: return std::sqrt(mindist2) * k;
    case 2: return a * k;
    case 3: return b * k;
    case 4: return a * a * k;
    case 5: return b * b * k;
    case 6: return a * a + b * b * k;  // sic: POV-Ray 3.7 scales b² only
    default: return 0.0;  // the parser allows 0 to 6 only
  }
}

}  // namespace

double fractal_value(PatternKind kind, const FractalDesc& f, const Vec3& p) {
  const double x = p.x, y = p.y;
  const bool magnet = kind == PatternKind::magnet;
  // The Mandelbrot forms iterate from z = 0 (magnet) or z = c (mandel) with c the point; the Julia
  // forms from z = the point with the fixed c.
  const double cr = f.julia_form ? f.c_re : x, ci = f.julia_form ? f.c_im : y;
  Z z = magnet && !f.julia_form ? Z{0, 0, 0, 0} : Z{x, y, x * x, y * y};
  double mindist2 = magnet && !f.julia_form ? 10000.0 : z.a2 + z.b2;
  const Magnet2 m2(cr, ci);
  for (int step = 0; step < f.iterations; step++) {
    double dist2;
    bool escaped;
    if (magnet) {
      dist2 = f.magnet_type == 1 ? magnet1_step(z, cr, ci) : magnet2_step(z, m2, ci);
      const double d1 = z.a - 1;
      escaped = dist2 > 10000.0 || d1 * d1 + z.b2 < 1 / 10000.0;
    } else {
      dist2 = power_step(z, f.exponent, cr, ci);
      escaped = dist2 > 4.0;
    }
    if (dist2 < mindist2) mindist2 = dist2;
    if (escaped) return exterior_value(f, step, z.a, z.b);
  }
  return interior_value(f, z.a, z.b, mindist2);
}

}  // namespace solidray

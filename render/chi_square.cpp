#include "render/chi_square.h"

#include <cmath>

namespace solidray {
namespace {

// Regularised lower incomplete gamma P(a, x) (series) and upper Q(a, x) (continued fraction).
double gamma_q(double a, double x) {
  if (x <= 0.0) return 1.0;
  const double log_front = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 500; n++) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-15) break;
    }
    return 1.0 - sum * std::exp(log_front);
  }
  // Lentz's continued fraction for Q.
  double b = x + 1.0 - a, c = 1e300, d = 1.0 / b, h = d;
  for (int i = 1; i < 500; i++) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::abs(c) < 1e-300) c = 1e-300;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return std::exp(log_front) * h;
}

}  // namespace

double inverse_chi_square_complement(double df, double y) {
  if (y <= 0.0) return 1e7;  // POV-Ray's MAX_DISTANCE
  if (y >= 1.0) return 0.0;
  // Q(df/2, x/2) falls from 1 to 0 as x grows: bisect.
  double lo = 0.0, hi = 1.0;
  while (gamma_q(0.5 * df, 0.5 * hi) > y && hi < 1e6) hi *= 2.0;
  for (int i = 0; i < 200; i++) {
    const double mid = 0.5 * (lo + hi);
    if (gamma_q(0.5 * df, 0.5 * mid) > y) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace solidray

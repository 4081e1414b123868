// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/chi_squared.h"

#include <cmath>
#include <stdexcept>

namespace mbfuse {
namespace {

// Regularised lower incomplete gamma P(a, x): series for x < a + 1, continued fraction otherwise
// (Press et al., Numerical Recipes, 3rd ed., Sec. 6.2).
double RegularizedGammaP(double a, double x) {
  if (x <= 0.0) {
    return 0.0;
  }
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) {
        break;
      }
    }
    return sum * std::exp(log_prefactor);
  }
  // Lentz's method for the continued fraction of Q(a, x).
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    d = std::abs(d) < kTiny ? kTiny : d;
    c = b + an / c;
    c = std::abs(c) < kTiny ? kTiny : c;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) {
      break;
    }
  }
  return 1.0 - std::exp(log_prefactor) * h;
}

}  // namespace

double ChiSquaredCdf(int dof, double x) { return RegularizedGammaP(0.5 * dof, 0.5 * x); }

double ChiSquaredQuantile(int dof, double p) {
  if (dof < 1) {
    throw std::invalid_argument("ChiSquaredQuantile: dof must be >= 1");
  }
  if (!(p > 0.0 && p < 1.0)) {
    throw std::invalid_argument("ChiSquaredQuantile: p must be in (0, 1)");
  }
  // The CDF is monotonic: bracket, then bisect (deterministic and plenty fast for set-up use).
  double lo = 0.0;
  double hi = dof + 10.0;
  while (ChiSquaredCdf(dof, hi) < p) {
    hi *= 2.0;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquaredCdf(dof, mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace mbfuse

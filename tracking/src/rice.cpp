#include "trackgrasp/tracking/rice.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include "trackgrasp/tracking/kaiser.hpp"

namespace trackgrasp::tracking {

double laguerre_half_neg(double x) {
  // e^{−x/2} I_ν(x/2) is the scaled Bessel function: no overflow even for x = 1250 (ρ = 50).
  const double y = 0.5 * x;
  return (1.0 + x) * bessel_i0_scaled(y) + x * bessel_i1_scaled(y);
}

double rice_mean(double s0, double sigma) {
  if (!(sigma > 0.0)) return s0;
  const double x = s0 * s0 / (2.0 * sigma * sigma);
  return sigma * std::sqrt(0.5 * std::numbers::pi) * laguerre_half_neg(x);
}

double rice_second_moment(double s0, double sigma) { return s0 * s0 + 2.0 * sigma * sigma; }

double rice_density(double s, double s0, double sigma) {
  if (s < 0.0) return 0.0;
  const double v = sigma * sigma;
  const double z = s * s0 / v;
  // exp(−(s² + s0²)/2v) I0(z) = exp(−(s − s0)²/2v) · e^{−z} I0(z).
  return s / v * std::exp(-(s - s0) * (s - s0) / (2.0 * v)) * bessel_i0_scaled(z);
}

double rice_moment_ratio(double rho) {
  const double l = laguerre_half_neg(0.5 * rho * rho);
  return 2.0 * (rho * rho + 2.0) / (std::numbers::pi * l * l);
}

RiceInverter::RiceInverter(int table_size) {
  const int n = std::max(table_size, 2);
  rho_.resize(static_cast<std::size_t>(n));
  g_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double rho = kRhoMax * i / (n - 1);
    rho_[static_cast<std::size_t>(i)] = rho;
    g_[static_cast<std::size_t>(i)] = rice_moment_ratio(rho);
  }
  g_[0] = 4.0 / std::numbers::pi;  // exact
  tail_offset_ = (2.0 - g_.back()) / (g_.back() - 1.0) - kRhoMax * kRhoMax;
}

double RiceInverter::rho_from_ratio(double g) const {
  if (!(g < g_.front())) return 0.0;  // g ≥ 4/π, or NaN
  if (!(g > g_.back())) {
    if (g == g_.back()) return kRhoMax;
    // Beyond the table: the large-ρ expansion E[s]/σ = ρ + 1/(2ρ) + O(ρ⁻³) gives
    // (2 − g)/(g − 1) = ρ² + 1/2 + O(ρ⁻²); tail_offset_ (≈ 1/2) makes it continuous at ρ = 50.
    if (!(g > 1.0)) return 1e8;  // s2 = s1²: no spread at all (a finite stand-in for ∞)
    const double rho2 = (2.0 - g) / (g - 1.0) - tail_offset_;
    return std::min(1e8, std::max(kRhoMax, std::sqrt(std::max(rho2, 0.0))));
  }
  // g_ is decreasing: first index with g_[i] < g.
  const auto it = std::upper_bound(g_.begin(), g_.end(), g, std::greater<double>());
  const std::size_t hi = static_cast<std::size_t>(it - g_.begin());
  std::size_t lo = hi - 1;
  double a = rho_[lo], b = rho_[hi];
  double fa = g_[lo] - g, fb = g_[hi] - g;  // fa ≥ 0 > fb
  // Illinois (safeguarded regula falsi) on the exact g: stays in the bracket, superlinear.
  if (fa == 0.0) return a;  // g is a table entry
  double x = a;
  int side = 0;
  for (int iter = 0; iter < 100; ++iter) {
    x = (a * fb - b * fa) / (fb - fa);
    if (!(x > a && x < b)) x = 0.5 * (a + b);
    const double fx = rice_moment_ratio(x) - g;
    if (fx == 0.0) break;
    if (fx > 0.0) {  // same side as a
      a = x;
      fa = fx;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = x;
      fb = fx;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
    if (b - a < 1e-15 * std::max(1.0, b)) break;
  }
  return x;
}

RiceEstimate RiceInverter::invert(double s1, double s2) const {
  RiceEstimate e;
  if (!std::isfinite(s1) || !std::isfinite(s2)) return e;
  if (!(s1 > 0.0) || !(s2 > 0.0)) {
    e.clamped_zero = true;
    e.sigma = std::sqrt(std::max(s2, 0.0) / 2.0);
    return e;
  }
  const double g = s2 / (s1 * s1);
  e.rho = rho_from_ratio(g);
  e.clamped_zero = (e.rho == 0.0);
  if (e.rho >= 1e8) {  // no spread: s is deterministic
    e.s0 = s1;
    e.sigma = 0.0;
    return e;
  }
  e.sigma = std::sqrt(s2 / (e.rho * e.rho + 2.0));
  e.s0 = e.rho * e.sigma;
  return e;
}

const RiceInverter& rice_inverter() {
  static const RiceInverter kInverter;  // immutable after construction (thread-safe init)
  return kInverter;
}

}  // namespace trackgrasp::tracking

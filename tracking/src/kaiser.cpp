#include "trackgrasp/tracking/kaiser.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::tracking {
namespace {

// Below this |x| the power series (all terms positive, no cancellation) is used; above it the
// asymptotic expansion's smallest term is below 1e−30, so both are at full double precision.
constexpr double kSeriesLimit = 20.0;

// Σ_k (x²/4)^k / (k! (k+ν)!) for ν = 0 or 1 (without the (x/2)^ν factor).
double bessel_series(double x, int nu) {
  const double q = 0.25 * x * x;
  double term = 1.0;  // 1/(0! ν!) with ν ≤ 1
  double sum = term;
  for (int k = 1; k < 500; ++k) {
    term *= q / (static_cast<double>(k) * static_cast<double>(k + nu));
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum;
}

// e^{−x} I_ν(x) for x ≥ kSeriesLimit: (2πx)^{−1/2} Σ_k (−1)^k a_k(ν) / x^k,
// a_k = a_{k−1} (4ν² − (2k − 1)²) / (8k).
double bessel_asymptotic_scaled(double x, int nu) {
  const double mu = 4.0 * nu * nu;
  double term = 1.0;
  double sum = 1.0;
  for (int k = 1; k < 60; ++k) {
    const double odd = 2.0 * k - 1.0;
    const double next = -term * (mu - odd * odd) / (8.0 * k * x);
    if (std::abs(next) >= std::abs(term)) break;  // the series starts to diverge
    term = next;
    sum += term;
    if (std::abs(term) < 1e-17 * std::abs(sum)) break;
  }
  return sum / std::sqrt(2.0 * std::numbers::pi * x);
}

}  // namespace

double bessel_i0(double x) { return bessel_series(x, 0); }

double bessel_i0_scaled(double x) {
  const double a = std::abs(x);
  if (a <= kSeriesLimit) return bessel_series(a, 0) * std::exp(-a);
  return bessel_asymptotic_scaled(a, 0);
}

double bessel_i1_scaled(double x) {
  const double a = std::abs(x);
  const double v = (a <= kSeriesLimit) ? 0.5 * a * bessel_series(a, 1) * std::exp(-a)
                                       : bessel_asymptotic_scaled(a, 1);
  return x < 0.0 ? -v : v;
}

double kaiser_beta(double a) {
  if (a > 50.0) return 0.1102 * (a - 8.7);
  if (a >= 21.0) return 0.5842 * std::pow(a - 21.0, 0.4) + 0.07886 * (a - 21.0);
  return 0.0;
}

KaiserDesign kaiser_design(double attenuation_db, double transition_cycles_per_sample) {
  if (!(attenuation_db > 8.0 && attenuation_db < 300.0))
    throw core::Error(
        "kaiser_design", "attenuation_db",
        "a stopband attenuation in (8, 300) dB, got " + std::to_string(attenuation_db));
  if (!(transition_cycles_per_sample > 0.0 && transition_cycles_per_sample <= 0.5))
    throw core::Error("kaiser_design", "transition_width",
                      "a transition width in (0, 0.5] cycles/sample, got " +
                          std::to_string(transition_cycles_per_sample));
  KaiserDesign d;
  d.beta = kaiser_beta(attenuation_db);
  const double delta_omega_rad = 2.0 * std::numbers::pi * transition_cycles_per_sample;
  d.order_exact = (attenuation_db - 8.0) / (2.285 * delta_omega_rad);
  // Truncation, not ceil: the only rounding that gives the M = 30 (N = 30.65).
  d.taps = std::max(1, static_cast<int>(std::floor(d.order_exact)));
  if (d.taps > 100000)
    throw core::Error("kaiser_design", "transition_width", "a window of at most 100000 taps");
  return d;
}

std::vector<double> kaiser_window(int taps, double beta) {
  if (taps < 1) throw core::Error("kaiser_window", "taps", "at least 1");
  if (!(beta >= 0.0 && beta < 700.0))
    throw core::Error("kaiser_window", "beta", "a shape parameter in [0, 700)");
  std::vector<double> w(static_cast<std::size_t>(taps), 1.0);
  if (taps == 1) return w;
  const double half = 0.5 * (taps - 1);
  double sum = 0.0;
  for (int n = 0; n < taps; ++n) {
    // r computed from the centre so that w[n] and w[M−1−n] are bit-identical.
    const double r = std::abs(n - half) / half;
    const double v = bessel_i0(beta * std::sqrt(std::max(0.0, 1.0 - r * r)));
    w[static_cast<std::size_t>(n)] = v;
  }
  // I0(β) cancels in the normalisation; sum symmetrically so that the result stays symmetric.
  for (double v : w) sum += v;
  for (double& v : w) v /= sum;
  return w;
}

KaiserMovingAverage::KaiserMovingAverage(const KaiserDesign& design)
    : weights_(kaiser_window(design.taps, design.beta)),
      values_(weights_.size(), 0.0),
      times_(weights_.size(), 0) {}

void KaiserMovingAverage::push(double x, core::Ticks t) {
  values_[head_] = x;
  times_[head_] = t;
  head_ = (head_ + 1) % weights_.size();
  if (count_ < weights_.size()) ++count_;
}

void KaiserMovingAverage::reset() {
  head_ = 0;
  count_ = 0;
}

double KaiserMovingAverage::mean() const {
  if (count_ == 0) return 0.0;
  const std::size_t m = weights_.size();
  double sum = 0.0, wsum = 0.0;
  // age 0 = newest sample = weight w[M−1].
  for (std::size_t age = 0; age < count_; ++age) {
    const double w = weights_[m - 1 - age];
    sum += w * values_[(head_ + m - 1 - age) % m];
    wsum += w;
  }
  return sum / wsum;
}

double KaiserMovingAverage::mean_time_s() const {
  if (count_ == 0) return 0.0;
  const std::size_t m = weights_.size();
  const core::Ticks newest = times_[(head_ + m - 1) % m];
  double sum = 0.0, wsum = 0.0;
  for (std::size_t age = 0; age < count_; ++age) {
    const double w = weights_[m - 1 - age];
    sum += w * core::ticks_to_seconds(times_[(head_ + m - 1 - age) % m] - newest);
    wsum += w;
  }
  return sum / wsum;
}

}  // namespace trackgrasp::tracking

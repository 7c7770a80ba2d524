#pragma once
// Kaiser window design and the normalised moving average built on it (DESIGN §6).
//
//     const KaiserDesign d = kaiser_design(30.0, 0.05);   // d.taps == 30, d.beta ≈ 2.1166
//     KaiserMovingAverage avg(d);                          // weights sum to 1
//     avg.push(x, t);  avg.mean();  avg.mean_time_s();     // weighted mean and its instant
//
// Equations (Kaiser's empirical design formulas):
//   β = 0.1102 (A − 8.7)                          for A > 50 dB
//   β = 0.5842 (A − 21)^0.4 + 0.07886 (A − 21)    for 21 ≤ A ≤ 50 dB
//   β = 0                                          for A < 21 dB
//   N = (A − 8) / (2.285 Δω),  Δω = 2π Δf  [rad/sample]
//   w[n] = I0(β √(1 − r²)) / I0(β),  r = (2n − (M − 1)) / (M − 1),  n = 0 … M − 1
// Convention (the one that reproduces the M = 30 for A = 30 dB, "Δω = 0.05"): the
// transition width is given as Δf in cycles per sample (a fraction of the sampling rate, i.e.
// of 2π rad), so Δω = 0.1π rad, N = 22 / (2.285 · 0.1π) = 30.65, and the window length is
// M = ⌊N⌋ = 30 taps (group delay (M − 1)/2 = 14.5 samples). The other readings give
// ⌈N⌉ = 62 taps (Δω as a fraction of π) or 193 (Δω in rad); see docs/tracking.md.
#include <cstddef>
#include <vector>

#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::tracking {

/// Modified Bessel function of the first kind, order 0, by its power series
/// I0(x) = Σ_k ((x/2)^k / k!)². Accurate to a few ulp for |x| ≤ 700 (beyond, it overflows).
double bessel_i0(double x);
/// e^{−|x|} I0(x) and e^{−|x|} I1(x): power series for |x| ≤ 20, Hankel's asymptotic expansion
/// beyond; finite for every finite x. I1 is odd, I0 even.
double bessel_i0_scaled(double x);
double bessel_i1_scaled(double x);

struct KaiserDesign {
  int taps = 1;              ///< window length M
  double beta = 0.0;         ///< shape parameter β
  double order_exact = 0.0;  ///< N before truncation to an integer
};

/// Design from stopband attenuation A (dB, > 8) and transition width Δf (cycles/sample,
/// in (0, 0.5]). Throws core::Error("kaiser_design", field, ...) on a bad argument.
KaiserDesign kaiser_design(double attenuation_db, double transition_cycles_per_sample);
/// Kaiser's β for attenuation A dB (formula above).
double kaiser_beta(double attenuation_db);
/// The M weights w[0..M−1], symmetric, normalised to sum to 1. M ≥ 1, β ≥ 0.
std::vector<double> kaiser_window(int taps, double beta);

/// Weighted moving average over the last M samples with the Kaiser weights; the newest sample
/// takes weight w[M−1]. Before M samples have arrived (cold start, after reset) the newest n
/// samples take w[M−n..M−1] renormalised, so mean() is always a convex combination of samples.
/// mean_time_s() is the same combination of the sample instants: the instant the mean refers to
/// (newest − (M − 1)/2 samples once full, since w is symmetric). Allocates only in the
/// constructor.
class KaiserMovingAverage {
 public:
  explicit KaiserMovingAverage(const KaiserDesign& design);
  void push(double x, core::Ticks t);
  void reset();
  std::size_t size() const { return count_; }
  std::size_t capacity() const { return weights_.size(); }
  double mean() const;         ///< 0 when empty
  double mean_time_s() const;  ///< seconds relative to the newest sample (≤ 0); 0 when empty
  const std::vector<double>& weights() const { return weights_; }

 private:
  std::vector<double> weights_;
  std::vector<double> values_;
  std::vector<core::Ticks> times_;
  std::size_t head_ = 0;  // index of the next slot to write
  std::size_t count_ = 0;
};

}  // namespace trackgrasp::tracking

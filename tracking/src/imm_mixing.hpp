#pragma once
// Private: the interacting-multiple-model bookkeeping for two models sharing a state space
// (Blom & Bar-Shalom 1988), used by `imm` (5-D planar state) and by `best`'s 1-D arc-length
// tracker. The models themselves (prediction, update, likelihood) stay with their owners.
//
// Markov chain: each model stays with probability p_stay per 1/60 s cycle; for an interval T
// the symmetric two-state chain of rate λ = (1 − p_stay)·60 /s switches with probability
// s = (1 − e^{−2λT})/2 (0 at T = 0, about 1 − p_stay at one cycle, ½ for long gaps).
// Mixing: c̄_j = Σ_i p_ij μ_i, μ_i|j = p_ij μ_i / c̄_j, mixed mean and covariance with the
// spread term. Posterior: μ_j ∝ c̄_j L_j from log-likelihoods (no underflow after a long gap),
// floored so that no model dies out.
#include <algorithm>
#include <array>
#include <cmath>

namespace trackgrasp::tracking::detail {

inline double imm_rate_per_s(double p_stay) { return (1.0 - p_stay) * 60.0; }

template <class Vec, class Mat>
struct TwoModelMix {
  std::array<Vec, 2> x0;
  std::array<Mat, 2> P0;
  std::array<double, 2> cbar;
};

template <class Vec, class Mat>
TwoModelMix<Vec, Mat> mix_two_models(const std::array<Vec, 2>& x, const std::array<Mat, 2>& P,
                                     const std::array<double, 2>& mu, double rate_per_s, double T) {
  const double s = 0.5 * (1.0 - std::exp(-2.0 * rate_per_s * T));
  const double pij[2][2] = {{1.0 - s, s}, {s, 1.0 - s}};
  TwoModelMix<Vec, Mat> m;
  for (int j = 0; j < 2; ++j) {
    m.cbar[j] = pij[0][j] * mu[0] + pij[1][j] * mu[1];
    const double w0 = pij[0][j] * mu[0] / m.cbar[j];
    const double w1 = pij[1][j] * mu[1] / m.cbar[j];
    m.x0[j] = w0 * x[0] + w1 * x[1];
    const Vec d0 = x[0] - m.x0[j];
    const Vec d1 = x[1] - m.x0[j];
    m.P0[j] = w0 * (P[0] + d0 * d0.transpose()) + w1 * (P[1] + d1 * d1.transpose());
  }
  return m;
}

inline constexpr double kImmProbabilityFloor = 1e-9;

/// μ_j ∝ c̄_j exp(log_l_j), normalised, each at least kImmProbabilityFloor.
inline std::array<double, 2> posterior_two_models(const std::array<double, 2>& cbar,
                                                  const std::array<double, 2>& log_l) {
  const double lmax = std::max(log_l[0], log_l[1]);
  std::array<double, 2> mu{};
  double total = 0.0;
  for (int j = 0; j < 2; ++j) {
    mu[j] = cbar[j] * std::exp(log_l[j] - lmax);
    total += mu[j];
  }
  for (int j = 0; j < 2; ++j) mu[j] = std::max(mu[j] / total, kImmProbabilityFloor);
  total = mu[0] + mu[1];
  for (int j = 0; j < 2; ++j) mu[j] /= total;
  return mu;
}

}  // namespace trackgrasp::tracking::detail

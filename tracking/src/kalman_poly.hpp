#pragma once
// Private: a linear Kalman filter for a polynomial motion model of order N (N = 2: constant
// velocity, N = 3: constant acceleration) driven by white noise in its N-th derivative, run on
// D independent axes that share one covariance.
//
// State per axis x = (p, ṗ, …, p^(N−1)); over T seconds
//   F_ij = T^(j−i) / (j−i)!                                   (j ≥ i, else 0)
//   Q_ij = q T^(2N−1−i−j) / ((N−1−i)! (N−1−j)! (2N−1−i−j))   (continuous white noise of
//          spectral density q in the N-th derivative, integrated exactly over T; for N = 2:
//          q [T³/3, T²/2; T²/2, T], for N = 3: q [T⁵/20, T⁴/8, T³/6; …; T³/6, T²/2, T])
//   z = p + w, w ~ N(0, r²) on each axis, H = (1, 0, …, 0).
// The axes are independent with the same F, Q, H and R and are measured at the same instants,
// so their covariances are identical: one N×N matrix serves all D axes and an update costs one
// N×N Joseph step. Everything is fixed-size: no allocation.
#include <Eigen/Core>
#include <cmath>

namespace trackgrasp::tracking::detail {

template <int N, int D>
class PolyKalman {
 public:
  using State = Eigen::Matrix<double, N, D>;  // column d = axis d's (p, ṗ, …)
  using Cov = Eigen::Matrix<double, N, N>;
  using Meas = Eigen::Matrix<double, 1, D>;

  PolyKalman(double q, double r_m) : q_(q), r2_(r_m * r_m) {}

  /// Cold start from one measurement: p = z, higher derivatives 0 with standard deviations
  /// `sigma0[k]` (k ≥ 1); p's is r.
  void start(const Meas& z, const Eigen::Matrix<double, N, 1>& sigma0) {
    x_.setZero();
    x_.row(0) = z;
    P_.setZero();
    P_(0, 0) = r2_;
    for (int k = 1; k < N; ++k) P_(k, k) = sigma0(k) * sigma0(k);
  }

  static Cov transition(double T) {
    Cov F = Cov::Zero();
    for (int i = 0; i < N; ++i) {
      double c = 1.0;
      for (int j = i; j < N; ++j) {
        F(i, j) = c;
        c *= T / static_cast<double>(j - i + 1);
      }
    }
    return F;
  }

  Cov process_noise(double T) const {
    Cov Q;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        const int e = 2 * N - 1 - i - j;
        Q(i, j) = q_ * std::pow(T, e) /
                  (factorial(N - 1 - i) * factorial(N - 1 - j) * static_cast<double>(e));
      }
    }
    return Q;
  }

  /// Time update by T ≥ 0 seconds.
  void advance(double T) {
    if (T <= 0.0) return;
    const Cov F = transition(T);
    x_ = F * x_;
    P_ = F * P_ * F.transpose() + process_noise(T);
  }

  /// Measurement update (Joseph form, symmetrised: stays positive semi-definite). Returns the
  /// log-likelihood of the innovation, Σ_axes log N(ν; 0, S) (for model probabilities).
  double correct(const Meas& z) {
    const double S = P_(0, 0) + r2_;
    const Eigen::Matrix<double, N, 1> K = P_.col(0) / S;
    const Meas innovation = z - x_.row(0);
    constexpr double kLog2Pi = 1.8378770664093453;
    const double log_l = -0.5 * (innovation.squaredNorm() / S + D * (kLog2Pi + std::log(S)));
    x_ += K * innovation;
    Cov A = Cov::Identity();
    A.col(0) -= K;
    P_ = A * P_ * A.transpose() + (r2_ * K) * K.transpose();
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    return log_l;
  }

  /// Replaces state and covariance (IMM mixing).
  void set(const State& x, const Cov& P) {
    x_ = x;
    P_ = P;
  }
  /// Changes the measurement noise (a filter that estimates its own noise level).
  void set_measurement_sigma(double r_m) { r2_ = r_m * r_m; }

  /// The state extrapolated by τ seconds (any sign), without changing the filter.
  State extrapolated(double tau) const { return transition(tau) * x_; }

  const State& state() const { return x_; }
  const Cov& covariance() const { return P_; }

 private:
  static double factorial(int n) {
    double f = 1.0;
    for (int k = 2; k <= n; ++k) f *= k;
    return f;
  }

  double q_;
  double r2_;
  State x_ = State::Zero();
  Cov P_ = Cov::Zero();
};

}  // namespace trackgrasp::tracking::detail

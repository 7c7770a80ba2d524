// The fixed-gain α-β-γ estimator (alpha_beta_gamma.hpp; equations there).
#include "trackgrasp/core/alpha_beta_gamma.hpp"

namespace trackgrasp::core {

AbgGains abg_gains_from_theta(double theta) {
  const double u = 1.0 - theta;
  return {1.0 - theta * theta * theta, 1.5 * u * u * (1.0 + theta), u * u * u};
}

AlphaBetaGamma::AlphaBetaGamma(double theta, double max_gap_s)
    : gains_(abg_gains_from_theta(theta)), max_gap_s_(max_gap_s) {}

void AlphaBetaGamma::update(Ticks t, const Vec3& z) {
  if (n_ > 0 && ticks_to_seconds(t - t_last_) > max_gap_s_) n_ = 0;
  if (n_ == 0) {
    p_ = z;
    v_.setZero();
    a_.setZero();
    t_last_ = t;
    n_ = 1;
    return;
  }
  const double T = ticks_to_seconds(t - t_last_);
  if (T <= 0.0) {  // a second measurement of the same instant: position only
    p_ += gains_.alpha * (z - p_);
    return;
  }
  if (n_ == 1) {  // two-point start
    v_ = (z - p_) / T;
    p_ = z;
  } else {
    const Vec3 p_pred = p_ + v_ * T + a_ * (0.5 * T * T);
    const Vec3 v_pred = v_ + a_ * T;
    const Vec3 e = z - p_pred;
    p_ = p_pred + gains_.alpha * e;
    v_ = v_pred + (gains_.beta / T) * e;
    a_ += (gains_.gamma / (T * T)) * e;
  }
  t_last_ = t;
  n_ = n_ < 2 ? n_ + 1 : 2;
}

Vec3 AlphaBetaGamma::position_at(Ticks t) const {
  const double tau = ticks_to_seconds(t - t_last_);
  return p_ + v_ * tau + a_ * (0.5 * tau * tau);
}

Vec3 AlphaBetaGamma::velocity_at(Ticks t) const {
  const double tau = ticks_to_seconds(t - t_last_);
  return v_ + a_ * tau;
}

}  // namespace trackgrasp::core

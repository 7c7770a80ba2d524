// `ctrv`: constant turn rate and velocity (coordinated turn) extended Kalman filter in the XY
// plane, with z by a 1-D constant-velocity Kalman filter (DESIGN §6, baselines).
//
// Model. State s = (x, y, v, ψ, ω): position (m), signed speed (m/s), heading of the body axis
// (rad), turn rate (rad/s). Over T seconds (S, C from ctrv_filter.hpp, exact at ω → 0):
//   x' = x + v (cos ψ S − sin ψ C),   y' = y + v (sin ψ S + cos ψ C),
//   v' = v + w_v,   ψ' = ψ + ω T,   ω' = ω + w_ω.
// Process noise: white along-track acceleration of density q_a (m²/s³) and white yaw
// acceleration of density q_w (rad²/s³), integrated exactly for the (p, v) and (ψ, ω) chains:
//   Q_pp = q_a T³/3 u uᵀ, Q_pv = q_a T²/2 u, Q_vv = q_a T (u = (cos ψ, sin ψ)),
//   Q_ψψ = q_w T³/3, Q_ψω = q_w T²/2, Q_ωω = q_w T.
// Measurement z = (x, y) + w, w ~ N(0, r_m² I): linear, Joseph-form update.
// The EKF linearises f with the Jacobian at the current estimate (closed form, series at small
// ωT). z: PolyKalman<2, 1> with density q_z (m²/s³) and the same r_m.
//
// Output at t_future: s propagated by τ = t_future − t_last (same f); v_W = v (cos ψ', sin ψ');
// heading = atan2(vy, vx), i.e. ψ' when v ≥ 0 and ψ' + π when the filter runs with v < 0;
// curvature = ω / |v| (the signed curvature of the path actually travelled; 0 below
// kMinSpeedMps).
//
// Reversals: v is signed, so a train that stops and backs up passes v through 0 with ψ kept;
// the filter never needs to flip ψ by π (which an EKF cannot do by a small correction).
//
// Delays compensated: the filter's own lag, and every delay the caller adds to the horizon, by
// integrating the turn model forward (an arc, not a tangent line). Nothing implicitly.
//
// Start and gaps: the first measurement is held (output: that position, zero velocity); the
// second, at T > 0, initialises v = |Δp|/T, ψ = atan2(Δp), ω = 0 with σ_v² = 2 r_m²/T² +
// (0.1 m/s)², σ_ψ = π/2, σ_ω = 1 rad/s. (One-point starts with v = 0 leave ψ unobservable in
// the linearisation.) A second measurement of the same instant averages (start) or is a plain
// update. No measurement: nothing changes. A gap longer than kMaxCoastS restarts the filter.
#include "ctrv_filter.hpp"

#include <Eigen/Core>
#include <numbers>

#include "filters_internal.hpp"
#include "kalman_poly.hpp"
#include "planar_start.hpp"

namespace trackgrasp::tracking {
namespace {

using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
enum : int { kX = 0, kY, kV, kPsi, kW };

struct CtrvParams {
  double q_a = 0.01;
  double q_w = 0.5;
  double q_z = 0.01;
  double r_m = 0.003;
};

/// s propagated by T; `F` (if given) receives the Jacobian ∂f/∂s.
Vec5 ctrv_propagate(const Vec5& s, double T, Mat5* F) {
  const auto c = detail::turn_coefficients(s(kW), T);
  const double cp = std::cos(s(kPsi));
  const double sp = std::sin(s(kPsi));
  const double v = s(kV);
  const double ex = cp * c.S - sp * c.C;  // ∂x'/∂v
  const double ey = sp * c.S + cp * c.C;  // ∂y'/∂v
  Vec5 out = s;
  out(kX) += v * ex;
  out(kY) += v * ey;
  out(kPsi) = s(kPsi) + s(kW) * T;
  if (F) {
    F->setIdentity();
    (*F)(kX, kV) = ex;
    (*F)(kY, kV) = ey;
    (*F)(kX, kPsi) = -v * ey;
    (*F)(kY, kPsi) = v * ex;
    (*F)(kX, kW) = v * (cp * c.dS - sp * c.dC);
    (*F)(kY, kW) = v * (sp * c.dS + cp * c.dC);
    (*F)(kPsi, kW) = T;
  }
  return out;
}

class CtrvFilter final : public TrackingFilter {
 public:
  explicit CtrvFilter(const CtrvParams& p) : p_(p), start_(p.q_z, p.r_m) {}

  std::string_view name() const override { return "ctrv"; }

  void reset() override { start_.reset(); }

  void update(core::Ticks t, const std::optional<core::Vec3>& z) override {
    double T = 0.0;
    switch (start_.begin(name(), t, z, T)) {
      case detail::PlanarStart::Step::kSkip:
        return;
      case detail::PlanarStart::Step::kInitialise: {
        const auto s0 = start_.two_point_start(z->head<2>(), T, p_.r_m);
        s_ << s0.p.x(), s0.p.y(), s0.v.norm(), std::atan2(s0.v.y(), s0.v.x()), 0.0;
        P_.setZero();
        P_(kX, kX) = P_(kY, kY) = s0.var_p;
        P_(kV, kV) = s0.var_v;
        P_(kPsi, kPsi) = 0.25 * std::numbers::pi * std::numbers::pi;
        P_(kW, kW) = 1.0;
        start_.running(t);
        return;
      }
      case detail::PlanarStart::Step::kRun:
        break;
    }
    if (T > 0.0) {
      Mat5 F;
      const Vec5 s_pred = ctrv_propagate(s_, T, &F);
      P_ = F * P_ * F.transpose() + process_noise(s_(kPsi), T);
      s_ = s_pred;
    }
    // Linear update, H = [I₂ 0].
    const Eigen::Matrix2d S =
        P_.topLeftCorner<2, 2>() + p_.r_m * p_.r_m * Eigen::Matrix2d::Identity();
    const Eigen::Matrix<double, 5, 2> K = P_.leftCols<2>() * S.inverse();
    s_ += K * (z->head<2>() - s_.head<2>());
    s_(kPsi) = detail::wrap_angle(s_(kPsi));
    Mat5 A = Mat5::Identity();
    A.leftCols<2>() -= K;
    P_ = A * P_ * A.transpose() + (p_.r_m * p_.r_m) * K * K.transpose();
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    start_.running(t);
  }

  FilterOutput predict(core::Ticks t_future) const override {
    FilterOutput out;
    double tau = 0.0;
    Eigen::Vector2d zs;
    if (!start_.begin_predict(t_future, out, tau, zs)) return out;
    const Vec5 s = ctrv_propagate(s_, tau, nullptr);
    out.p_W << s(kX), s(kY), zs(0);
    out.v_W << s(kV) * std::cos(s(kPsi)), s(kV) * std::sin(s(kPsi)), zs(1);
    out.heading_rad = std::atan2(out.v_W.y(), out.v_W.x());
    const double speed = std::abs(s(kV));
    out.curvature_1pm = speed < detail::kMinSpeedMps ? 0.0 : s(kW) / speed;
    return out;
  }

 private:
  Mat5 process_noise(double psi, double T) const {
    Mat5 Q = Mat5::Zero();
    const Eigen::Vector2d u(std::cos(psi), std::sin(psi));
    const double T2 = T * T;
    const double T3 = T2 * T;
    Q.topLeftCorner<2, 2>() = (p_.q_a * T3 / 3.0) * u * u.transpose();
    Q.block<2, 1>(0, kV) = (p_.q_a * T2 / 2.0) * u;
    Q.block<1, 2>(kV, 0) = (p_.q_a * T2 / 2.0) * u.transpose();
    Q(kV, kV) = p_.q_a * T;
    Q(kPsi, kPsi) = p_.q_w * T3 / 3.0;
    Q(kPsi, kW) = Q(kW, kPsi) = p_.q_w * T2 / 2.0;
    Q(kW, kW) = p_.q_w * T;
    return Q;
  }

  CtrvParams p_;
  detail::PlanarStart start_;  // cold start, altitude filter, time of the last measurement
  Vec5 s_ = Vec5::Zero();
  Mat5 P_ = Mat5::Zero();
};

}  // namespace

std::unique_ptr<TrackingFilter> make_ctrv_filter(const FilterParams& params) {
  detail::ParamReader r("ctrv", params);
  CtrvParams p;
  p.q_a = r.get("q_a", p.q_a, 0.0, 1e6, true);
  p.q_w = r.get("q_w", p.q_w, 0.0, 1e6, true);
  p.q_z = r.get("q_z", p.q_z, 0.0, 1e6, true);
  p.r_m = r.get("r_m", p.r_m, 0.0, 10.0, true);
  r.finish();
  return std::make_unique<CtrvFilter>(p);
}

}  // namespace trackgrasp::tracking

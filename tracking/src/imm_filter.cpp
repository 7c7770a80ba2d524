// `imm`: interacting multiple models, constant velocity + coordinated turn, in the XY plane;
// z by a 1-D constant-velocity Kalman filter (DESIGN §6, baselines).
//
// Common state space. Both models run on c = (x, y, vx, vy, ω) (Cartesian velocity, turn
// rate), so that mixing is plain averaging: no angle to wrap and no singularity at v = 0
// (which polar (v, ψ) has, and which a reversal crosses). The mapping to the `ctrv` state is
// vx = v cos ψ, vy = v sin ψ (v = ±|v_xy|, ψ = atan2(vy, vx) for v ≥ 0); the CT model's motion
// is exactly CTRV's (constant speed, constant turn rate); only its noise is put differently.
//   CV:  x' = x + vx T, y' = y + vy T, (vx, vy)' = (vx, vy) + w, ω' = 0 (CV does not turn;
//        the ω it hands to the mixing is 0 with σ² = q_w0 T), white acceleration of density
//        q_cv (m²/s³) per axis, Q = q_cv [T³/3, T²/2; T²/2, T] per axis.
//   CT:  (x, y)' = (x, y) + [S, −C; C, S] (vx, vy),  (vx, vy)' = R(ωT) (vx, vy),  ω' = ω + w_ω,
//        S, C from ctrv_filter.hpp (series at small ωT), EKF Jacobian in closed form; white
//        acceleration of density q_a per axis and white yaw acceleration of density q_w
//        (Q_ωω = q_w T).
//   Measurement (x, y) + N(0, r_m² I) for both.
// Markov chain, mixing and posterior: imm_mixing.hpp (p_stay per 1/60 s cycle). Cycle: mix;
// each model predicts and updates; μ_j ∝ c̄_j L_j with L_j the Gaussian likelihood of the
// innovation. Without a measurement only the
// mixing and prediction run (μ_j = c̄_j).
//
// Output at t_future: each model's state propagated by τ (no further mixing), combined
// Σ μ_j c_j; heading = atan2(vy, vx); curvature = ω̄ / |v_xy| with ω̄ = Σ μ_j ω_j (the CV
// model's ω is 0), 0 below kMinSpeedMps.
//
// Delays compensated: the filter's own lag and every delay the caller adds to the horizon, by
// propagating both models forward. Nothing implicitly.
//
// Start and gaps: the first measurement is held; the second (T > 0) sets v = Δp/T, ω = 0 in
// both models, σ_v² = 2 r_m²/T² + (0.1 m/s)², σ_ω = 1 rad/s, μ = (½, ½). A gap longer than
// kMaxCoastS restarts the filter.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <numbers>

#include "ctrv_filter.hpp"
#include "filters_internal.hpp"
#include "imm_mixing.hpp"
#include "kalman_poly.hpp"
#include "planar_start.hpp"

namespace trackgrasp::tracking {
namespace {

using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
enum : int { kX = 0, kY, kVx, kVy, kW };
enum : int { kCv = 0, kCt = 1 };

struct ImmParams {
  double q_cv = 0.05;
  double q_a = 0.01;
  double q_w = 0.5;
  double q_z = 0.01;
  double r_m = 0.003;
  double p_stay = 0.98;
};

constexpr double kQw0 = 1e-6;  // CV model's ω diffusion (keeps its covariance regular)

Vec5 propagate(int model, const Vec5& c, double T, Mat5* F) {
  Vec5 out = c;
  if (F) F->setIdentity();
  if (model == kCv) {
    out(kX) += c(kVx) * T;
    out(kY) += c(kVy) * T;
    out(kW) = 0.0;
    if (F) {
      (*F)(kX, kVx) = T;
      (*F)(kY, kVy) = T;
      (*F)(kW, kW) = 0.0;
    }
    return out;
  }
  const auto k = detail::turn_coefficients(c(kW), T);
  const double vx = c(kVx), vy = c(kVy);
  out(kX) += k.S * vx - k.C * vy;
  out(kY) += k.C * vx + k.S * vy;
  out(kVx) = k.cos_a * vx - k.sin_a * vy;
  out(kVy) = k.sin_a * vx + k.cos_a * vy;
  if (F) {
    (*F)(kX, kVx) = k.S;
    (*F)(kX, kVy) = -k.C;
    (*F)(kY, kVx) = k.C;
    (*F)(kY, kVy) = k.S;
    (*F)(kVx, kVx) = k.cos_a;
    (*F)(kVx, kVy) = -k.sin_a;
    (*F)(kVy, kVx) = k.sin_a;
    (*F)(kVy, kVy) = k.cos_a;
    (*F)(kX, kW) = k.dS * vx - k.dC * vy;
    (*F)(kY, kW) = k.dC * vx + k.dS * vy;
    (*F)(kVx, kW) = T * (-k.sin_a * vx - k.cos_a * vy);
    (*F)(kVy, kW) = T * (k.cos_a * vx - k.sin_a * vy);
  }
  return out;
}

class ImmFilter final : public TrackingFilter {
 public:
  explicit ImmFilter(const ImmParams& p)
      : p_(p), start_(p.q_z, p.r_m), rate_per_s_(detail::imm_rate_per_s(p.p_stay)) {}

  std::string_view name() const override { return "imm"; }

  void reset() override { start_.reset(); }

  void update(core::Ticks t, const std::optional<core::Vec3>& z) override {
    double T = 0.0;
    switch (start_.begin(name(), t, z, T)) {
      case detail::PlanarStart::Step::kSkip:
        return;
      case detail::PlanarStart::Step::kInitialise: {
        const auto s0 = start_.two_point_start(z->head<2>(), T, p_.r_m);
        for (int j = 0; j < 2; ++j) {
          c_[j] << s0.p.x(), s0.p.y(), s0.v.x(), s0.v.y(), 0.0;
          P_[j].setZero();
          P_[j](kX, kX) = P_[j](kY, kY) = s0.var_p;
          P_[j](kVx, kVx) = P_[j](kVy, kVy) = s0.var_v;
          P_[j](kW, kW) = 1.0;
          mu_[j] = 0.5;
        }
        start_.running(t);
        return;
      }
      case detail::PlanarStart::Step::kRun:
        break;
    }
    const Eigen::Vector2d m = z->head<2>();
    // Mixing.
    const auto mix = detail::mix_two_models(c_, P_, mu_, rate_per_s_, T);
    const auto& c0 = mix.x0;
    const auto& P0 = mix.P0;
    // Per-model predict and update, log-likelihoods.
    std::array<double, 2> log_l{};
    const double r2 = p_.r_m * p_.r_m;
    for (int j = 0; j < 2; ++j) {
      Mat5 F;
      c_[j] = propagate(j, c0[j], T, &F);
      P_[j] = F * P0[j] * F.transpose() + process_noise(j, T);
      const Eigen::Matrix2d S = P_[j].topLeftCorner<2, 2>() + r2 * Eigen::Matrix2d::Identity();
      const Eigen::LLT<Eigen::Matrix2d> llt(S);
      const Eigen::Vector2d nu = m - c_[j].head<2>();
      const Eigen::Vector2d w = llt.matrixL().solve(nu);
      const double log_det = 2.0 * std::log(llt.matrixL()(0, 0) * llt.matrixL()(1, 1));
      log_l[j] = -0.5 * (w.squaredNorm() + log_det) - std::log(2.0 * std::numbers::pi);
      const Eigen::Matrix<double, 5, 2> K =
          P_[j].leftCols<2>() * llt.solve(Eigen::Matrix2d::Identity());
      c_[j] += K * nu;
      Mat5 A = Mat5::Identity();
      A.leftCols<2>() -= K;
      P_[j] = A * P_[j] * A.transpose() + r2 * K * K.transpose();
      P_[j] = 0.5 * (P_[j] + P_[j].transpose()).eval();
    }
    mu_ = detail::posterior_two_models(mix.cbar, log_l);
    start_.running(t);
  }

  FilterOutput predict(core::Ticks t_future) const override {
    FilterOutput out;
    double tau = 0.0;
    Eigen::Vector2d zs;
    if (!start_.begin_predict(t_future, out, tau, zs)) return out;
    Vec5 c = Vec5::Zero();
    for (int j = 0; j < 2; ++j) c += mu_[j] * propagate(j, c_[j], tau, nullptr);
    out.p_W << c(kX), c(kY), zs(0);
    out.v_W << c(kVx), c(kVy), zs(1);
    out.heading_rad = std::atan2(c(kVy), c(kVx));
    const double speed = std::hypot(c(kVx), c(kVy));
    out.curvature_1pm = speed < detail::kMinSpeedMps ? 0.0 : c(kW) / speed;
    return out;
  }

  /// Model probabilities (CV, CT), for diagnosis.
  std::array<double, 2> model_probabilities() const { return mu_; }

 private:
  Mat5 process_noise(int model, double T) const {
    const double q = model == kCv ? p_.q_cv : p_.q_a;
    const double T2 = T * T;
    Mat5 Q = Mat5::Zero();
    for (int a = 0; a < 2; ++a) {
      Q(kX + a, kX + a) = q * T2 * T / 3.0;
      Q(kX + a, kVx + a) = Q(kVx + a, kX + a) = q * T2 / 2.0;
      Q(kVx + a, kVx + a) = q * T;
    }
    Q(kW, kW) = (model == kCv ? kQw0 : p_.q_w) * T;
    return Q;
  }

  ImmParams p_;
  detail::PlanarStart start_;  // cold start, altitude filter, time of the last measurement
  double rate_per_s_;
  std::array<Vec5, 2> c_{Vec5::Zero(), Vec5::Zero()};
  std::array<Mat5, 2> P_{Mat5::Zero(), Mat5::Zero()};
  std::array<double, 2> mu_{0.5, 0.5};
};

}  // namespace

std::unique_ptr<TrackingFilter> make_imm_filter(const FilterParams& params) {
  detail::ParamReader r("imm", params);
  ImmParams p;
  p.q_cv = r.get("q_cv", p.q_cv, 0.0, 1e6, true);
  p.q_a = r.get("q_a", p.q_a, 0.0, 1e6, true);
  p.q_w = r.get("q_w", p.q_w, 0.0, 1e6, true);
  p.q_z = r.get("q_z", p.q_z, 0.0, 1e6, true);
  p.r_m = r.get("r_m", p.r_m, 0.0, 10.0, true);
  p.p_stay = r.get("p_stay", p.p_stay, 0.5, 1.0, false, true);
  r.finish();
  return std::make_unique<ImmFilter>(p);
}

}  // namespace trackgrasp::tracking

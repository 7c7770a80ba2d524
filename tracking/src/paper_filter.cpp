#include "trackgrasp/tracking/paper_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "abg_filter.hpp"
#include "filters_internal.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::tracking {
namespace {

using core::Vec2;
using core::Vec3;

// A gap between measurements longer than this many mean periods breaks the chain of steps:
// one s spanning two periods would be a sample of a different Rice distribution.
constexpr double kGapPeriods = 1.5;
// Below this step (m) a direction carries no information (stopped, or a reversal's turn).
constexpr double kMinStepM = 1e-9;

double wrap_angle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace

PaperFilter::PaperFilter(const PaperFilterConfig& config)
    : config_(config),
      design_(kaiser_design(config.attenuation_db, config.transition_cycles_per_sample)),
      s_avg_(design_),
      s2_avg_(design_),
      phi_avg_(design_),
      dt_avg_(design_),
      hx_avg_(design_),
      hy_avg_(design_),
      px_avg_(design_),
      py_avg_(design_) {
  const detail::AbgGains g = detail::abg_gains_from_theta(config.z_theta);
  z_alpha_ = g.alpha;
  z_beta_ = g.beta;
  z_gamma_ = g.gamma;
}

void PaperFilter::reset() {
  for (KaiserMovingAverage* a :
       {&s_avg_, &s2_avg_, &phi_avg_, &dt_avg_, &hx_avg_, &hy_avg_, &px_avg_, &py_avg_})
    a->reset();
  has_time_ = false;
  initialised_ = false;
  has_step_ = false;
  step_prev_.setZero();
  z_ = vz_ = az_ = 0.0;
  diag_ = PaperFilterDiagnostics{};
}

void PaperFilter::start(core::Ticks t, const Vec3& p_W) {
  const core::Ticks t_keep = t_last_;
  const bool has_time = has_time_;
  reset();
  has_time_ = has_time;
  t_last_ = t_keep;
  initialised_ = true;
  t_meas_ = t;
  ref_xy_ = p_W.head<2>();
  z_ = p_W.z();
  px_avg_.push(p_W.x(), t);
  py_avg_.push(p_W.y(), t);
}

void PaperFilter::update_z(double dt_s, double z) {
  const double zp = z_ + vz_ * dt_s + 0.5 * az_ * dt_s * dt_s;
  const double vp = vz_ + az_ * dt_s;
  const double e = z - zp;
  z_ = zp + z_alpha_ * e;
  vz_ = vp + z_beta_ / dt_s * e;
  az_ = az_ + z_gamma_ / (dt_s * dt_s) * e;
}

void PaperFilter::push_step(double s, core::Ticks t_mid, double dt_s) {
  s_avg_.push(s, t_mid);
  s2_avg_.push(s * s, t_mid);
  dt_avg_.push(dt_s, t_mid);
  t_last_step_ = t_mid;
}

void PaperFilter::push_bending(const Vec2& step_prev, const Vec2& step, core::Ticks t_vertex) {
  // φ = π − ∠P(k−1)P(k)P(k+1): the exterior angle, signed by the turn (> 0 counter-clockwise).
  const double cross = step_prev.x() * step.y() - step_prev.y() * step.x();
  phi_avg_.push(std::atan2(cross, step_prev.dot(step)), t_vertex);
}

void PaperFilter::refresh_diagnostics() {
  diag_.has_steps = s_avg_.size() > 0;
  if (!diag_.has_steps) return;
  diag_.s1_m = s_avg_.mean();
  diag_.s2_m2 = s2_avg_.mean();
  const RiceEstimate e = rice_inverter().invert(diag_.s1_m, diag_.s2_m2);
  diag_.s0_m = e.s0;
  diag_.sigma_step_m = e.sigma;
  diag_.sigma_meas_m =
      config_.reading == PaperFilterConfig::Reading::kChord ? e.sigma / std::sqrt(2.0) : e.sigma;
  diag_.rice_clamped = e.clamped_zero;
  diag_.phi0_rad = phi_avg_.mean();
  diag_.period_s = dt_avg_.mean();
}

void PaperFilter::update(core::Ticks t, const std::optional<Vec3>& p_W) {
  detail::check_update(name(), t_last_, has_time_, t, p_W);
  has_time_ = true;
  t_last_ = t;
  if (!p_W) return;  // coast: predict() extrapolates from the newest state
  const double dt_s = detail::seconds_between(t_meas_, t);
  if (!initialised_ || dt_s > detail::kMaxCoastS) {
    start(t, *p_W);
    return;
  }
  if (t == t_meas_) return;  // a second measurement of the same instant: ignored

  update_z(dt_s, p_W->z());
  const Vec2 q = p_W->head<2>();
  const bool gap = dt_avg_.size() > 0 && dt_s > kGapPeriods * dt_avg_.mean();
  const core::Ticks t_mid = t_meas_ + (t - t_meas_) / 2;
  t_meas_ = t;
  if (config_.reading == PaperFilterConfig::Reading::kChord) {
    px_avg_.push(q.x(), t);
    py_avg_.push(q.y(), t);
    if (!gap) {
      const Vec2 step = q - ref_xy_;  // chord Q(k) → Q(k+1)
      const double s = step.norm();
      push_step(s, t_mid, dt_s);
      if (s > kMinStepM) {
        hx_avg_.push(step.x() / s, t_mid);
        hy_avg_.push(step.y() / s, t_mid);
        if (has_step_) push_bending(step_prev_, step, t_mid - (t - t_mid));
        step_prev_ = step;
        has_step_ = true;
      }
    } else {
      has_step_ = false;
    }
    ref_xy_ = q;
  } else {
    if (gap) {
      ref_xy_ = q;  // re-anchor: no step spans the gap
      has_step_ = false;
    } else {
      const Vec2 d = q - ref_xy_;  // Q(k+1) − P(k), P(k) the own estimate
      const double s = d.norm();
      push_step(s, t_mid, dt_s);
      refresh_diagnostics();
      if (s > kMinStepM) {
        const Vec2 step = (diag_.s0_m / s) * d;  // P(k+1) = P(k) + s0 · unit(Q(k+1) − P(k))
        if (step.norm() > kMinStepM) {
          if (has_step_) push_bending(step_prev_, step, t_mid - (t - t_mid));
          step_prev_ = step;
          has_step_ = true;
        }
        ref_xy_ += step;
      }
    }
  }
  refresh_diagnostics();
}

FilterOutput PaperFilter::predict(core::Ticks t_future) const {
  FilterOutput out;
  if (!initialised_) return out;
  out.initialised = true;

  const double dtz = detail::seconds_between(t_meas_, t_future);
  out.p_W.z() = z_ + vz_ * dtz + 0.5 * az_ * dtz * dtz;
  out.v_W.z() = vz_ + az_ * dtz;

  if (!diag_.has_steps || !(diag_.period_s > 0.0)) {
    out.p_W.head<2>() = ref_xy_;  // cold start: one point, no motion yet
    return out;
  }
  const double T = diag_.period_s;
  const double s0 = diag_.s0_m;
  const double phi0 = diag_.phi0_rad;

  Vec2 p0;       // start vertex of the walk
  double t_p_s;  // its instant, seconds relative to t_future (≤ 0 normally)
  double psi_t;  // tangent heading at p0
  if (config_.reading == PaperFilterConfig::Reading::kChord) {
    p0 = Vec2(px_avg_.mean(), py_avg_.mean());
    // Window means refer to the weighted mean instant of their samples: (M − 1)/2 periods
    // before the newest one once the window is full (its group delay), less while filling.
    t_p_s = detail::seconds_between(t_future, t_meas_) + px_avg_.mean_time_s();
    const double hx = hx_avg_.mean(), hy = hy_avg_.mean();
    const double psi_mean = std::atan2(hy, hx);  // at the mean instant of the step samples
    const double t_h_s = detail::seconds_between(t_future, t_last_step_) + hx_avg_.mean_time_s();
    psi_t = psi_mean + (t_p_s - t_h_s) / T * phi0;
  } else {
    p0 = ref_xy_;
    t_p_s = detail::seconds_between(t_future, t_meas_);
    if (step_prev_.squaredNorm() == 0.0) {  // no step direction yet: nowhere to walk
      out.p_W.head<2>() = ref_xy_;
      return out;
    }
    // The last step's direction survives a gap (has_step_ only gates the next φ sample).
    psi_t = std::atan2(step_prev_.y(), step_prev_.x()) + 0.5 * phi0;
  }
  const double n = -t_p_s / T;  // steps to walk
  const double half_sin = std::sin(0.5 * phi0);
  const double chord_factor =
      std::abs(half_sin) < 1e-12 ? n : std::sin(0.5 * n * phi0) / half_sin;  // → n as φ0 → 0
  const double psi_mid = psi_t + 0.5 * n * phi0;
  const double psi_end = psi_t + n * phi0;
  out.p_W.x() = p0.x() + s0 * chord_factor * std::cos(psi_mid);
  out.p_W.y() = p0.y() + s0 * chord_factor * std::sin(psi_mid);
  const double v = s0 / T;
  out.v_W.x() = v * std::cos(psi_end);
  out.v_W.y() = v * std::sin(psi_end);
  out.heading_rad = wrap_angle(psi_end);
  // κ = tan(φ0)/s0 (the paper); no curvature without motion.
  const double kappa = std::tan(phi0) / s0;
  out.curvature_1pm = (v < detail::kMinSpeedMps || !std::isfinite(kappa)) ? 0.0 : kappa;
  if (!out.p_W.allFinite() || !out.v_W.allFinite()) {  // defensive: never hand out NaN
    out.p_W.head<2>() = ref_xy_;
    out.v_W.head<2>().setZero();
    out.curvature_1pm = 0.0;
  }
  return out;
}

std::unique_ptr<TrackingFilter> make_paper_filter(const FilterParams& params) {
  detail::ParamReader r("paper", params);
  PaperFilterConfig c;
  const double reading = r.get("reading", 1.0, 0.0, 1.0);
  if (reading != 0.0 && reading != 1.0)
    throw core::Error(
        "--param", "reading",
        "0 (literal) or 1 (chord) for filter 'paper', got " + std::to_string(reading));
  c.reading =
      reading == 0.0 ? PaperFilterConfig::Reading::kLiteral : PaperFilterConfig::Reading::kChord;
  c.attenuation_db = r.get("attenuation_db", 30.0, 21.0, 120.0);
  c.transition_cycles_per_sample = r.get("transition_width", 0.05, 0.0, 0.5, true, false);
  c.z_theta = r.get("z_theta", 0.8, 0.0, 1.0, true, true);
  r.finish();
  return std::make_unique<PaperFilter>(c);
}

}  // namespace trackgrasp::tracking

// `abg`: fixed-gain α-β-γ filter per Cartesian axis — the paper's previous method (DESIGN §6,
// baselines).
//
// Model, independently on x, y and z (state p, v, a; T = time since the last update, s):
//   predict   p⁻ = p + v T + a T²/2,   v⁻ = v + a T,   a⁻ = a
//   update    ε = z − p⁻,   p = p⁻ + α ε,   v = v⁻ + (β/T) ε,   a = a⁻ + (γ/T²) ε
//   output at t_future (τ = t_future − t_last):  p + v τ + a τ²/2,  v + a τ;
//   heading = atan2(vy, vx), curvature = (vx ay − vy ax)/|v_xy|³ of the predicted v, a.
// Gains from the fading-memory parameter θ (Morrison's fading-memory polynomial filter of
// degree 2; Brookner, "Tracking and Kalman Filtering Made Easy", 1998, Table 7.2-2, g-h-k with
// k = γ/2; Kalata's tracking index gives the same family's critically damped case):
//   α = 1 − θ³,  β = 1.5 (1 − θ)² (1 + θ),  γ = (1 − θ)³.
// Check: with K = (α, β/T, γ/T²) the closed error loop (I − K H) F has the characteristic
// polynomial (z − θ)³ — all three poles at θ (critically damped, memory ≈ 1/(1 − θ) samples);
// its trace, second invariant and determinant are 3θ, 3θ², θ³ to 1e-12.
// tests/tracking/baseline_filters_test.cpp pins this. Note on conventions: Bar-Shalom et al.
// (2001, §6.5) write the acceleration gain as γ/(2T²); in theirs the same filter has
// γ_BS = 2 (1 − θ)³.
// Fixed gains are designed for a constant T; with a varying T the same α, β, γ are applied with
// the actual T (the loop stays critically damped in samples).
//
// Delays compensated: the filter's own lag (a steady-state type-3 loop: no bias on a constant
// acceleration) and every delay the caller adds to the horizon (vision latency + link + servo +
// look-ahead), by extrapolating the polynomial to t_future. Nothing is compensated implicitly.
//
// Start and gaps: the first measurement sets p (v = a = 0); the second sets v from the
// two-point difference; from the third on the fixed gains apply. A second measurement at the
// same instant (T = 0) corrects p only (α ε). No measurement: nothing changes (predict()
// extrapolates from the last update). A gap longer than kMaxCoastS restarts the filter.
#include "abg_filter.hpp"

#include "filters_internal.hpp"

namespace trackgrasp::tracking {
namespace detail {

AbgGains abg_gains_from_theta(double theta) {
  const double u = 1.0 - theta;
  return {1.0 - theta * theta * theta, 1.5 * u * u * (1.0 + theta), u * u * u};
}

}  // namespace detail

namespace {

class AbgFilter final : public TrackingFilter {
 public:
  explicit AbgFilter(double theta) : gains_(detail::abg_gains_from_theta(theta)) {}

  std::string_view name() const override { return "abg"; }

  void reset() override { n_ = 0; }

  void update(core::Ticks t, const std::optional<core::Vec3>& z) override {
    detail::check_update(name(), t_last_, n_ > 0, t, z);
    if (!z) return;
    if (n_ > 0 && detail::seconds_between(t_last_, t) > detail::kMaxCoastS) n_ = 0;
    if (n_ == 0) {
      p_ = *z;
      v_.setZero();
      a_.setZero();
      t_last_ = t;
      n_ = 1;
      return;
    }
    const double T = detail::seconds_between(t_last_, t);
    if (T <= 0.0) {  // a second measurement of the same instant: position only
      p_ += gains_.alpha * (*z - p_);
      return;
    }
    if (n_ == 1) {  // two-point start
      v_ = (*z - p_) / T;
      p_ = *z;
    } else {
      const core::Vec3 p_pred = p_ + v_ * T + a_ * (0.5 * T * T);
      const core::Vec3 v_pred = v_ + a_ * T;
      const core::Vec3 e = *z - p_pred;
      p_ = p_pred + gains_.alpha * e;
      v_ = v_pred + (gains_.beta / T) * e;
      a_ += (gains_.gamma / (T * T)) * e;
    }
    t_last_ = t;
    n_ = n_ < 2 ? n_ + 1 : 2;
  }

  FilterOutput predict(core::Ticks t_future) const override {
    FilterOutput out;
    if (n_ == 0) return out;
    const double tau = detail::seconds_between(t_last_, t_future);
    out.initialised = true;
    out.p_W = p_ + v_ * tau + a_ * (0.5 * tau * tau);
    out.v_W = v_ + a_ * tau;
    detail::set_heading_and_curvature(out, a_);
    return out;
  }

 private:
  detail::AbgGains gains_;
  int n_ = 0;  // measurements used since the (re)start, saturating at 2
  core::Ticks t_last_ = 0;
  core::Vec3 p_ = core::Vec3::Zero();
  core::Vec3 v_ = core::Vec3::Zero();
  core::Vec3 a_ = core::Vec3::Zero();
};

}  // namespace

std::unique_ptr<TrackingFilter> make_abg_filter(const FilterParams& params) {
  detail::ParamReader r("abg", params);
  const double theta = r.get("theta", 0.9, 0.0, 1.0, true, true);
  r.finish();
  return std::make_unique<AbgFilter>(theta);
}

}  // namespace trackgrasp::tracking

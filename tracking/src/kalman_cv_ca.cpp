// `cv`, `ca`: constant-velocity and constant-acceleration linear Kalman filters in Cartesian
// coordinates (DESIGN §6, baselines).
//
// Model (kalman_poly.hpp), each of x, y, z independently, T = time since the last update:
//   cv  state (p, v):     p' = p + v T,              v' = v + w_v,
//       Q = q [T³/3, T²/2; T²/2, T]            q: white-acceleration density, m²/s³
//   ca  state (p, v, a):  p' = p + v T + a T²/2,     v' = v + a T,   a' = a + w_a,
//       Q = q [T⁵/20, T⁴/8, T³/6; T⁴/8, T³/3, T²/2; T³/6, T²/2, T]   q: white-jerk density, m²/s⁵
//   z = p + w,  w ~ N(0, r_m²) per axis.
// Output at t_future (τ = t_future − t_last): F(τ) x — p + v τ (+ a τ²/2), v (+ a τ);
// heading = atan2(vy, vx); curvature = 0 for cv (a straight-line model), and
// (vx ay − vy ax)/|v_xy|³ of the predicted v, a for ca.
//
// Defaults, for a 10–30 cm/s train measured with a few mm of noise at 60 Hz: r_m = 3 mm; cv
// q = 0.01 m²/s³, ca q = 0.05 m²/s⁵ (hand-tuned on the 0.35 s prediction of a 0.2 m/s, r = 0.3 m
// circle with σ = 5 mm; larger q follows the 0.13 m/s² centripetal step at a junction faster
// but passes more noise into a 0.35 s extrapolation).
//
// Delays compensated: the filter's own lag (the estimate is the state at the last measurement
// time; no lag on a constant velocity (cv) or acceleration (ca)) and every delay the caller adds
// to the horizon, by extrapolating the model. Nothing is compensated implicitly.
//
// Start and gaps: the first measurement sets p (σ = r_m) with v = 0 (σ 0.5 m/s) and a = 0
// (σ 1 m/s²); the Kalman gain then does the rest. A second measurement at the same instant is a
// plain second update (T = 0: no time update). No measurement: nothing changes; predict()
// extrapolates. A gap longer than kMaxCoastS restarts the filter.
#include "filters_internal.hpp"
#include "kalman_poly.hpp"

namespace trackgrasp::tracking {
namespace {

constexpr double kSigmaV0Mps = 0.5;   // cold-start velocity σ: faster than any train speed
constexpr double kSigmaA0Mps2 = 1.0;  // cold-start acceleration σ

template <int N>
class PolyKalmanFilter final : public TrackingFilter {
 public:
  PolyKalmanFilter(std::string_view name, double q, double r_m) : name_(name), kf_(q, r_m) {}

  std::string_view name() const override { return name_; }

  void reset() override { initialised_ = false; }

  void update(core::Ticks t, const std::optional<core::Vec3>& z) override {
    detail::check_update(name(), t_last_, initialised_, t, z);
    if (!z) return;
    const Eigen::Matrix<double, 1, 3> zr = z->transpose();
    if (initialised_ && detail::seconds_between(t_last_, t) > detail::kMaxCoastS) {
      initialised_ = false;
    }
    if (!initialised_) {
      Eigen::Matrix<double, N, 1> sigma0;
      sigma0(0) = 0.0;
      sigma0(1) = kSigmaV0Mps;
      if constexpr (N > 2) sigma0(2) = kSigmaA0Mps2;
      kf_.start(zr, sigma0);
      initialised_ = true;
    } else {
      kf_.advance(detail::seconds_between(t_last_, t));
      kf_.correct(zr);
    }
    t_last_ = t;
  }

  FilterOutput predict(core::Ticks t_future) const override {
    FilterOutput out;
    if (!initialised_) return out;
    const auto x = kf_.extrapolated(detail::seconds_between(t_last_, t_future));
    out.initialised = true;
    out.p_W = x.row(0).transpose();
    out.v_W = x.row(1).transpose();
    core::Vec3 a = core::Vec3::Zero();
    if constexpr (N > 2) a = x.row(2).transpose();
    detail::set_heading_and_curvature(out, a);
    return out;
  }

 private:
  std::string_view name_;
  detail::PolyKalman<N, 3> kf_;
  bool initialised_ = false;
  core::Ticks t_last_ = 0;
};

}  // namespace

std::unique_ptr<TrackingFilter> make_cv_filter(const FilterParams& params) {
  detail::ParamReader r("cv", params);
  const double q = r.get("q", 0.01, 0.0, 1e6, true);
  const double r_m = r.get("r_m", 0.003, 0.0, 10.0, true);
  r.finish();
  return std::make_unique<PolyKalmanFilter<2>>("cv", q, r_m);
}

std::unique_ptr<TrackingFilter> make_ca_filter(const FilterParams& params) {
  detail::ParamReader r("ca", params);
  const double q = r.get("q", 0.05, 0.0, 1e6, true);
  const double r_m = r.get("r_m", 0.003, 0.0, 10.0, true);
  r.finish();
  return std::make_unique<PolyKalmanFilter<3>>("ca", q, r_m);
}

}  // namespace trackgrasp::tracking

#pragma once
// Private to tracking/: the first-sight predictor `local` (issue 22), exposed so that `best`
// can run it as its inner predictor.
//
// Model. Over a window of the newest measurements the train follows a planar curve given by
// its curvature along arc length — the paper's own local model, one order up: heading
// θ(s) = θ0 + κ0·s + ½κ1·s² (a clothoid piece: straights, arcs and eased junctions are all
// special cases), position p(s) = p0 + ∫₀ˢ (cos θ, sin θ) du, and the arc length run by time
// s(τ) = v0·τ + ½a·τ² (τ = t − t_ref ≤ 0, t_ref the newest measurement). The seven unknowns
// q = (x0, y0, θ0, κ0, κ1, v0, a) are the weighted least-squares fit to the window's points
// (Gauss–Newton, warm-started from the previous cycle's fit carried forward), with weak priors
// that pull κ1 and a towards 0 (a clothoid or an acceleration must be seen, not guessed). The
// height is a straight line z0 + vz·τ over the same window.
//
// Window: the newest points covering window_m of path, but at least min_window_s and at most
// max_window_s of time (a slow train gets more points, a fast one a path no longer than the
// local model holds).
//
// Uncertainty. σ̂² = RSS / (2N − 7), the fit's own residual (measurement noise plus whatever the
// model does not explain: a junction inside the window shows up here), and the parameters'
// covariance Σ = σ̂² (JᵀJ + Λ)⁻¹. A prediction τ ahead carries its 1-σ cross-track uncertainty
// √(nᵀ J_p Σ J_pᵀ n) (J_p the predicted point's sensitivity to q, n the path's normal there).
//
// Cost: one Gauss–Newton step per measurement over ≤ kMaxPoints points on an arc-length grid
// of ≤ kMaxGrid nodes; no allocation after construction.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "filters_internal.hpp"
#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::tracking::detail {

struct LocalPathParams {
  double window_m = 0.2;             // arc length of the fit window, m
  double min_window_s = 0.5;         // the window spans at least this long, s
  double max_window_s = 2.5;         // and at most this long, s
  double r_m = 0.003;                // noise guess before the first fit, m
  double curvature_rate_sigma = 30;  // prior σ of κ1 about 0, 1/m²
  /// LocalBank only: > 0 adds a second set of windows whose κ1 prior σ is this (1/m²), so that
  /// nearly-arc members (a small curvature_rate_sigma: a steady heading on arcs and straights)
  /// and clothoid members (a curvature that keeps changing) are scored side by side. 0: none.
  double clothoid_rate_sigma = 0.0;
  /// > 0: the junction cut. A two-sided CUSUM of each measurement's cross-track innovation
  /// (in units of the fit's σ̂) past this threshold marks a junction — a step in curvature —
  /// and the window starts there (at least 0.2 s of points) until it would anyway, so that the
  /// fit forgets the piece before the junction at once instead of over window_m. 0: off.
  double junction_sigmas = 0.0;
  double accel_sigma = 0.2;         // prior σ of a about 0, m/s²
  double max_curvature_1pm = 15.0;  // predictions never bend harder than this, 1/m
};

class LocalPathFilter final : public TrackingFilter {
 public:
  static constexpr int kParams = 7;  // x0, y0, θ0, κ0, κ1, v0, a
  using ParamVector = Eigen::Matrix<double, kParams, 1>;
  using ParamMatrix = Eigen::Matrix<double, kParams, kParams>;

  explicit LocalPathFilter(const LocalPathParams& p);
  std::string_view name() const override { return "local"; }
  void update(core::Ticks t, const std::optional<core::Vec3>& p_W) override;
  FilterOutput predict(core::Ticks t_future) const override;
  void reset() override;

  /// The fit's residual RMS σ̂ (m) and the number of points in its window (0: no fit yet).
  double sigma_m() const { return sigma_; }
  int window_points() const { return fit_points_; }

 private:
  struct Sample {
    double tau = 0.0;  // s, relative to t_ref (≤ 0), refreshed before each fit
    core::Ticks t = 0;
    core::Vec3 p = core::Vec3::Zero();
  };
  /// The cumulative integrals of the curve from s = 0 at one arc length.
  struct CurvePoint {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();   // ∫ (cos θ, sin θ) du
    Eigen::Vector2d n1 = Eigen::Vector2d::Zero();  // ∫ u·(−sin θ, cos θ) du   (∂p/∂κ0)
    Eigen::Vector2d n2 = Eigen::Vector2d::Zero();  // ∫ ½u²·(−sin θ, cos θ) du (∂p/∂κ1)
    double theta = 0.0;
  };
  void push(core::Ticks t, const core::Vec3& p);
  void watch_for_junction(core::Ticks t, const core::Vec3& z);
  std::size_t window_begin() const;
  /// value(sample) = a + b·τ over the window from `first` (least squares): {a, b}.
  template <class Get>
  auto fit_line(std::size_t first, Get value) const;
  void start_line_fit(std::size_t first);
  void carry_forward(core::Ticks t_new);
  void gauss_newton_step(std::size_t first);
  void fit_height(std::size_t first);
  void build_grid(std::size_t first);
  CurvePoint grid_at(double s) const;
  /// The curve from s = 0 to s by direct integration (predictions; curvature clamped).
  CurvePoint integrate_to(double s, bool clamp) const;
  double arc_at(double tau) const { return q_(5) * tau + 0.5 * q_(6) * tau * tau; }

  LocalPathParams p_;
  std::vector<Sample> ring_;  // oldest first; capacity kMaxPoints (oldest dropped)
  std::vector<CurvePoint> grid_;
  double grid_s0_ = 0.0, grid_h_ = 0.0;
  std::size_t grid_zero_ = 0;
  bool has_last_ = false, fitted_ = false;
  core::Ticks t_last_ = 0, t_ref_ = 0;
  ParamVector q_ = ParamVector::Zero();
  ParamMatrix cov_ = ParamMatrix::Zero();
  double z0_ = 0.0, vz_ = 0.0;
  double sigma_ = 0.0;
  int fit_points_ = 0;
  // The junction cut: the two CUSUMs, the ticks they started from, the last junction's tick.
  double cusum_pos_ = 0.0, cusum_neg_ = 0.0;
  core::Ticks pos_start_ = 0, neg_start_ = 0;
  core::Ticks t_cut_ = 0;
  bool has_cut_ = false;
};

/// `local` itself: three LocalPathFilters whose windows are ½, 1 and 2 times the parameters'
/// (window_m and min_window_s), six with clothoid_rate_sigma > 0 (the same three windows again
/// with κ1's prior σ = clothoid_rate_sigma), self-scored like `best`'s two predictors — every
/// measurement scores the predictions each made kScoreHorizonS earlier for its instant
/// (exponential averages of the squared error and of its cross-track part) — and blended by
/// inverse MSE.
/// A short window follows a bend's entry sooner, a long one averages more noise on a steady
/// stretch; the scores choose. The output's sigma_cross_m is the blend's own scored
/// cross-track error at that horizon less the measurement noise (σ̂): what the predictor has
/// actually achieved over the last second or so, junctions included. −1 until each window
/// has kMinScores scores.
class LocalBank final : public TrackingFilter {
 public:
  static constexpr int kWindows = 3;
  static constexpr int kMaxMembers = 2 * kWindows;
  explicit LocalBank(const LocalPathParams& p);
  std::string_view name() const override { return "local"; }
  void update(core::Ticks t, const std::optional<core::Vec3>& p_W) override;
  FilterOutput predict(core::Ticks t_future) const override;
  void reset() override;

 private:
  struct Pending {
    core::Ticks t_target = 0;
    core::Vec3 p = core::Vec3::Zero();
    double heading_rad = 0.0;
  };
  struct Member {
    LocalPathFilter filter;
    std::array<Pending, 64> pending{};
    std::size_t head = 0, count = 0;
    double mse = 0.0, mse_cross = 0.0;
    int scores = 0;
  };
  void score(Member& m, core::Ticks t, const core::Vec3& z);
  std::array<double, kMaxMembers> weights() const;
  std::span<Member> members() { return {members_.data(), count_}; }
  std::span<const Member> members() const { return {members_.data(), count_}; }

  LocalPathParams p_;
  std::array<Member, kMaxMembers> members_;
  std::size_t count_ = kWindows;  // members in use: kWindows, or kMaxMembers with clothoids
};

/// The `local` parameters from a FilterParams map (prefix "" for `local` itself, "local_" when
/// `best` forwards them); reads through the caller's ParamReader.
LocalPathParams read_local_params(ParamReader& r, const std::string& prefix);

}  // namespace trackgrasp::tracking::detail

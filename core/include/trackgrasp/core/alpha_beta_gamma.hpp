#pragma once
// A fixed-gain α-β-γ estimator of a point in 3-D: the paper's previous tracking method (DESIGN
// §6, tracking's `abg` baseline wraps it) and the trajectory generator's gap filler over host
// packets (DESIGN §7, control's TrajectoryTask). Both modules use this one; it lives in core
// because neither may include the other.
//
// Usage:
//     core::AlphaBetaGamma f(0.9);          // θ, the fading-memory parameter
//     f.update(t, z);                       // ticks non-decreasing, z finite (the caller's check)
//     const core::Vec3 p = f.position_at(t + core::seconds_to_ticks(0.35));
//
// Model, independently on x, y and z (state p, v, a; T = time since the last update, s):
//   predict   p⁻ = p + v T + a T²/2,   v⁻ = v + a T,   a⁻ = a
//   update    ε = z − p⁻,   p = p⁻ + α ε,   v = v⁻ + (β/T) ε,   a = a⁻ + (γ/T²) ε
//   output at t_future (τ = t_future − t_last):  p + v τ + a τ²/2,  v + a τ.
// Gains from θ (Morrison's fading-memory polynomial filter of degree 2; Brookner, "Tracking and
// Kalman Filtering Made Easy", 1998, Table 7.2-2, g-h-k with k = γ/2):
//   α = 1 − θ³,  β = 1.5 (1 − θ)² (1 + θ),  γ = (1 − θ)³
// — all three poles of the closed error loop at θ (critically damped, memory ≈ 1/(1 − θ)
// samples; tests/tracking/baseline_filters_test.cpp pins it). Bar-Shalom et al. (2001, §6.5)
// write the acceleration gain as γ/(2T²): in theirs the same filter has γ_BS = 2 (1 − θ)³.
// With a varying T the same α, β, γ are applied with the actual T.
//
// Start and gaps: the first measurement sets p (v = a = 0); the second sets v from the
// two-point difference; from the third on the fixed gains apply. A second measurement at the
// same instant (T = 0) corrects p only (α ε). A gap longer than max_gap_s restarts it.
// Nothing allocates.
#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::core {

/// Gains of the update  p += α ε,  v += (β/T) ε,  a += (γ/T²) ε  (ε = z − predicted p).
struct AbgGains {
  double alpha = 0.0;
  double beta = 0.0;
  double gamma = 0.0;
};

/// Fading-memory (critically damped) gains for θ ∈ (0, 1), as above.
AbgGains abg_gains_from_theta(double theta);

class AlphaBetaGamma {
 public:
  /// θ ∈ (0, 1) (not checked here: the callers' parameter readers do); max_gap_s > 0.
  explicit AlphaBetaGamma(double theta, double max_gap_s = 2.0);
  void reset() { n_ = 0; }
  /// One measurement z (finite) at tick t (≥ the last update's tick).
  void update(Ticks t, const Vec3& z);
  /// False before the first measurement (and after reset()).
  bool initialised() const { return n_ > 0; }
  Ticks last_update_tick() const { return t_last_; }
  /// The polynomial extrapolated to tick t (any side of the last update); only once initialised.
  Vec3 position_at(Ticks t) const;
  Vec3 velocity_at(Ticks t) const;
  const Vec3& acceleration() const { return a_; }

 private:
  AbgGains gains_;
  double max_gap_s_;
  int n_ = 0;  // measurements used since the (re)start, saturating at 2
  Ticks t_last_ = 0;
  Vec3 p_ = Vec3::Zero();
  Vec3 v_ = Vec3::Zero();
  Vec3 a_ = Vec3::Zero();
};

}  // namespace trackgrasp::core

#pragma once
// The paper's arc-length/bending filter (DESIGN §6, issue 4 item 1), behind TrackingFilter:
// make_filter("paper", ...) builds one. Construct PaperFilter directly to read its
// diagnostics (the recovered arc length and Rice fit that filter-eval plots, Figs. 7, 9, 13).
//
// Per measurement Q(k+1) (XY plane of motion; z separately):
//   s(k)  = ‖Q(k+1) − P(k)‖                         arc length of one step (Rice(s0, σ'))
//   φ(k)  = π − ∠P(k−1) P(k) P(k+1)                 bending, signed (> 0 turning left)
//   s1 = ⟨s⟩, s2 = ⟨s²⟩, φ0 = ⟨φ⟩, T = ⟨Δt⟩         Kaiser moving averages (kaiser.hpp)
//   (s0, σ') = RiceInverter::invert(s1, s2)          (rice.hpp)
//   v = s0/T,  κ = tan(φ0)/s0
// Prediction walks the arc: from a start vertex p with tangent heading ψ, step j (1-based)
// advances s0 along ψ + (j − ½) φ0. n steps sum in closed form to
//   p + s0 · e^{i(ψ + n φ0/2)} · sin(n φ0/2)/sin(φ0/2),  tangent heading ψ + n φ0,
// which extends to the fractional n = (t_future − t_p)/T the horizon needs.
//
// The two readings of P(k) (param `reading`):
//   0 literal — P(k) is the filter's own previous estimate; the estimate advances by s0
//     towards the new measurement, P(k+1) = P(k) + s0 · (Q(k+1) − P(k))/‖Q(k+1) − P(k)‖;
//     the walk starts at P(k+1), now. Its along-track error loop is linearly unstable
//     (docs/tracking.md, "Paper filter"; test LiteralReadingErrorLoopHasARootOutsideTheUnitCircle).
//   1 chord (default) — P(k) is the previous measurement Q(k), so s is a chord between two
//     noisy points: σ' = √2 σ. The walk starts at the window-averaged position, which refers
//     to the instant (M − 1)/2 samples before the newest measurement (the window's group
//     delay), so n includes that delay.
// z: fixed-gain α-β-γ, fading-memory gains from `z_theta` (abg_filter.hpp).
//
// Timing contract: update(t, Q) uses Q at once; predict(t) is pure. A second measurement of
// the same instant is ignored. A gap longer than 1.5 T breaks the chain of steps (no s or φ
// spans it; the averages keep their samples); a gap longer than detail::kMaxCoastS restarts.
#include <memory>
#include <optional>

#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/tracking/filter.hpp"
#include "trackgrasp/tracking/kaiser.hpp"
#include "trackgrasp/tracking/rice.hpp"

namespace trackgrasp::tracking {

struct PaperFilterConfig {
  enum class Reading { kLiteral = 0, kChord = 1 };
  Reading reading = Reading::kChord;
  double attenuation_db = 30.0;                // Kaiser A
  double transition_cycles_per_sample = 0.05;  // Kaiser Δf (kaiser.hpp for the convention)
  double z_theta = 0.8;                        // fading-memory parameter of the z filter
};

/// What the filter currently believes, for tests and plots (Fig. 13: recovered arc length).
struct PaperFilterDiagnostics {
  bool has_steps = false;     // at least one s sample
  double s1_m = 0.0;          // ⟨s⟩
  double s2_m2 = 0.0;         // ⟨s²⟩
  double s0_m = 0.0;          // recovered arc length per step
  double sigma_step_m = 0.0;  // σ' of s
  double sigma_meas_m = 0.0;  // per-axis measurement noise implied (σ'/√2 in the chord reading)
  double phi0_rad = 0.0;      // ⟨φ⟩
  double period_s = 0.0;      // ⟨Δt⟩
  bool rice_clamped = false;  // g ≥ 4/π: s0 = 0
};

class PaperFilter final : public TrackingFilter {
 public:
  explicit PaperFilter(const PaperFilterConfig& config);
  std::string_view name() const override { return "paper"; }
  void update(core::Ticks t, const std::optional<core::Vec3>& p_W) override;
  FilterOutput predict(core::Ticks t_future) const override;
  void reset() override;

  const PaperFilterDiagnostics& diagnostics() const { return diag_; }
  const KaiserDesign& design() const { return design_; }

 private:
  void start(core::Ticks t, const core::Vec3& p_W);
  void update_z(double dt_s, double z);
  void push_step(double s, core::Ticks t_mid, double dt_s);
  void push_bending(const core::Vec2& step_prev, const core::Vec2& step, core::Ticks t_vertex);
  void refresh_diagnostics();

  PaperFilterConfig config_;
  KaiserDesign design_;
  double z_alpha_ = 0.0, z_beta_ = 0.0, z_gamma_ = 0.0;

  KaiserMovingAverage s_avg_, s2_avg_, phi_avg_, dt_avg_;
  KaiserMovingAverage hx_avg_, hy_avg_;  // unit step directions (chord reading's heading)
  KaiserMovingAverage px_avg_, py_avg_;  // measured positions (chord reading's start)
  core::Ticks t_last_step_ = 0;          // instant of the newest s sample (chord midpoint)

  bool has_time_ = false;
  core::Ticks t_last_ = 0;
  bool initialised_ = false;
  core::Ticks t_meas_ = 0;   // newest measurement used
  core::Vec2 ref_xy_{0, 0};  // P(k): previous measurement (chord) or estimate (literal)
  bool has_step_ = false;    // step_prev_ is valid (φ needs two consecutive steps)
  core::Vec2 step_prev_{0, 0};
  double z_ = 0.0, vz_ = 0.0, az_ = 0.0;

  PaperFilterDiagnostics diag_;
};

/// Params: reading (0 literal, 1 chord; default 1), attenuation_db (21..120, default 30),
/// transition_width (cycles/sample, (0, 0.5], default 0.05), z_theta ((0, 1), default 0.8).
std::unique_ptr<TrackingFilter> make_paper_filter(const FilterParams& params);

}  // namespace trackgrasp::tracking

// `abg`: fixed-gain α-β-γ filter per Cartesian axis — the paper's previous method (DESIGN §6,
// baselines).
//
// The estimator (its model, fading-memory gains from θ and their derivation, start and gaps):
// core/alpha_beta_gamma.hpp, shared with the trajectory generator's gap filler. Here: the
// filter interface around it — time order and finiteness checked (check_update), a gap longer
// than kMaxCoastS restarts it, heading = atan2(vy, vx) and curvature = (vx ay − vy ax)/|v_xy|³
// of the predicted v and a.
//
// Delays compensated: the filter's own lag (a steady-state type-3 loop: no bias on a constant
// acceleration) and every delay the caller adds to the horizon (vision latency + link + servo +
// look-ahead), by extrapolating the polynomial to t_future. Nothing is compensated implicitly.
//
// No measurement: nothing changes (predict() extrapolates from the last update).
#include "abg_filter.hpp"

#include "filters_internal.hpp"

namespace trackgrasp::tracking {

namespace {

class AbgFilter final : public TrackingFilter {
 public:
  explicit AbgFilter(double theta) : abg_(theta, detail::kMaxCoastS) {}

  std::string_view name() const override { return "abg"; }

  void reset() override { abg_.reset(); }

  void update(core::Ticks t, const std::optional<core::Vec3>& z) override {
    detail::check_update(name(), abg_.last_update_tick(), abg_.initialised(), t, z);
    if (z) abg_.update(t, *z);
  }

  FilterOutput predict(core::Ticks t_future) const override {
    FilterOutput out;
    if (!abg_.initialised()) return out;
    out.initialised = true;
    out.p_W = abg_.position_at(t_future);
    out.v_W = abg_.velocity_at(t_future);
    detail::set_heading_and_curvature(out, abg_.acceleration());
    return out;
  }

 private:
  core::AlphaBetaGamma abg_;
};

}  // namespace

std::unique_ptr<TrackingFilter> make_abg_filter(const FilterParams& params) {
  detail::ParamReader r("abg", params);
  const double theta = r.get("theta", 0.9, 0.0, 1.0, true, true);
  r.finish();
  return std::make_unique<AbgFilter>(theta);
}

}  // namespace trackgrasp::tracking

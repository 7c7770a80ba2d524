// The host's bias calibration (host.hpp, HostParams::bias_synthesis; docs/render_vision.md):
// a synthetic train run along the filter's forecast through the SyntheticScene, and the map of
// where its point triangulates against where it was put.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "trackgrasp/host/host.hpp"

namespace trackgrasp::host {

using core::Ticks;
using core::Vec3;

namespace {
// The synthetic lap (at most Host::kMaxCalibrationCycles) is not run for a train slower than
// kMinCalibrationMps (its forecast says little about the path).
constexpr double kMinCalibrationMps = 0.03;
// The forecast is a lap when it comes back within this of its start after half the distance;
// if not, the calibration is tried again this much later.
constexpr double kLapClosedM = 0.05;
constexpr double kCalibrationRetryM = 0.25;
constexpr double kMaxBiasM = 0.08;  // a synthetic point farther off its train saw something else
}  // namespace

void Host::maybe_calibrate(Ticks t, bool measured, const tracking::FilterOutput& est) {
  if (!p_.bias_synthesis || calibrated_) return;
  // The path tracked: the estimated speed over the cycles with a measurement (the estimate's
  // own steps jitter, and their sum runs ahead of the train).
  if (measured && est.initialised && measurements_ >= p_.warmup_measurements)
    tracked_m_ += est.v_W.head<2>().norm() * core::ticks_to_seconds(core::kTicksPerCycle);
  if (tracked_m_ < next_calibration_m_) return;
  calibrate_bias(t);
  // What the filter learned from the uncorrected measurements gives way to the corrected ones.
  if (calibrated_) filter_->measurements_recalibrated();
}

bool Host::forecast_lap(Ticks t, std::size_t cycles) {
  // The train where the filter forecasts it k cycles on, facing the way it forecasts it to
  // move (for `best`: the learned path walked at the estimated speed): a train that runs
  // smoothly, as the real one does, not the jitter of the corrections.
  synth_puts_.clear();
  synth_headings_.clear();
  double run_m = 0.0, turn_rad = 0.0;
  bool closed = false, came_back = false;
  for (std::size_t k = 0; k < cycles; ++k) {
    const tracking::FilterOutput f =
        filter_->predict(t + static_cast<Ticks>(k) * core::kTicksPerCycle);
    Vec3 put = f.p_W;
    if (p_.altitude_from_track) put.z() = p_.rail_top_z_m;
    if (k > 0) {
      run_m += (put - synth_puts_.back()).head<2>().norm();
      turn_rad += std::remainder(f.heading_rad - synth_headings_.back(), 2.0 * std::numbers::pi);
    }
    synth_puts_.push_back(put);
    synth_headings_.push_back(f.heading_rad);
    // The first return to the start, half the distance on: a lap if the heading turned once
    // round on the way (a forecast circling on the spot also comes back, turning many times).
    if (!came_back && run_m >= 0.5 * p_.bias_calibration_m &&
        (put - synth_puts_.front()).head<2>().norm() <= kLapClosedM) {
      came_back = true;
      closed = std::abs(std::abs(turn_rad) - 2.0 * std::numbers::pi) <= 0.25 * std::numbers::pi;
    }
  }
  return closed;
}

void Host::calibrate_bias(Ticks t) {
  const double cycle_s = core::ticks_to_seconds(core::kTicksPerCycle);
  const double speed = filter_->predict(t).v_W.head<2>().norm();
  if (!(speed >= kMinCalibrationMps)) return;  // a standing train: later
  // The lap, and the PIPE's latency for its last readouts to come out.
  const std::size_t cycles =
      std::min(kMaxCalibrationCycles,
               static_cast<std::size_t>(std::ceil(p_.bias_calibration_m / speed / cycle_s)) +
                   static_cast<std::size_t>(p_.latency_cycles) + 2);
  // Only a forecast that comes round to where it began, turning once, is a lap of the path:
  // before a path-learning filter has closed its lap (or with one that learns no path) it runs
  // off the track or circles, and a map of that would be a map of places the train never
  // passes. Try again a little later.
  if (!forecast_lap(t, cycles)) {
    next_calibration_m_ = tracked_m_ + kCalibrationRetryM;
    return;
  }
  calibrated_ = true;
  const Ticks base = synth_tick_;
  for (std::size_t k = 0; k < cycles; ++k) {
    const Vec3& put = synth_puts_[k];
    const double heading = synth_headings_[k];
    const std::optional<SyntheticScene::Readout> sc =
        scene_->cycle(synth_tick_, put, heading, TrainPrediction{centre_over_rail(put), heading});
    synth_tick_ += core::kTicksPerCycle;
    if (!sc || !sc->uv[0] || !sc->uv[1]) continue;
    // The measurement's middle frame; the frames either side must be of the lap too.
    const std::int64_t m = (sc->measurement_tick - base) / core::kTicksPerCycle;
    if (m < 1 || m + 1 > static_cast<std::int64_t>(k)) continue;
    const RailTopPoint r = rail_top_point(*sc->uv[0], *sc->uv[1]);
    if (!r.p_W) continue;
    const Vec3& at = synth_puts_[static_cast<std::size_t>(m)];
    if ((*r.p_W - at).norm() <= kMaxBiasM) bias_map_->add(at, *r.p_W - at);
  }
}

}  // namespace trackgrasp::host

// The host of the loop (vision_host.hpp).
#include "vision_host.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/tracking/triangulation.hpp"

namespace trackgrasp::sim::detail {

using core::Ticks;
using core::Vec3;

namespace {
// The host sends nothing until its filter has ArmRunConfig::warmup_measurements (30 by
// default): a filter's first predictions 0.35 s ahead come from a two-point velocity and put
// the set point metres off (measured: 0.3 m under the table at t = 0.3 s).
// kRender: the search window follows the filter once it has this many measurements, and is
// dropped (the whole image again: re-acquisition) after this many cycles without a readout.
constexpr int kWindowAfterMeasurements = 10;
constexpr int kLostCycles = 10;
constexpr int kMaxGatedInARow = 30;  // 0.5 s of measurements off the track: lost
// The gate works from this many measurements on (a young filter's prediction is rough, but an
// outlier among the first measurements spoils its start).
constexpr int kGateAfterMeasurements = 10;
// The bias calibration's synthetic lap: at most a minute of cycles (bias_calibration_m at
// kMinCalibrationMps and more), and not for a train slower than that (its forecast says little
// about the path).
constexpr std::size_t kMaxCalibrationCycles = 3600;
constexpr double kMinCalibrationMps = 0.03;
// The forecast is a lap when it comes back within this of its start after half the distance
// (the default oval's lap: 1.54 m); if not, the calibration is tried again this much later.
constexpr double kLapClosedM = 0.05;
constexpr double kCalibrationRetryM = 0.25;
}  // namespace

VisionHost::VisionHost(const ArmRunConfig& c, const world::OvalTrack&)
    : c_(c),
      rig_(c.rig ? *c.rig : render::default_rig(c.world)),
      filter_(tracking::make_filter(c.filter, c.filter_params)),
      delay_(static_cast<std::size_t>(c.latency_cycles) + 1),
      tool_ring_(static_cast<std::size_t>(c.latency_cycles) + 64, Vec3::Zero()),
      window_ring_(static_cast<std::size_t>(c.latency_cycles) + 64),
      rng_(c.seed ^ 0x9e3779b97f4a7c15ULL),
      fault_rng_(c.seed ^ 0xd1b54a32d192ed03ULL) {
  if (c.vision == HostVision::kRender) {
    source_ = std::make_unique<RenderCentroidSource>(c.world, rig_, c.render, c.render_vision);
    if (!c.dump_dir.empty())
      source_->set_stage_dump(c.dump_dir, c.dump_first_cycle, c.dump_last_cycle);
    if (c.bias_synthesis) {
      // The host's model of the scene: the same PIPE program and window, but its own sensor
      // noise (it cannot know the real frames' noise) and no ego render (the arm that matters
      // is still: a moving arm near the train drops the measurement, sim.arm_coast_m).
      RenderVisionParams v = c.render_vision;
      v.sensor.seed ^= 0x5eed5eed5eedULL;
      v.ego_render = false;
      synth_ = std::make_unique<RenderCentroidSource>(c.world, rig_, c.render, v);
      synth_puts_.reserve(kMaxCalibrationCycles);
      synth_headings_.reserve(kMaxCalibrationCycles);
      next_calibration_m_ = c.bias_calibrate_after_m;
      bias_map_ = std::make_unique<BiasMap>(c.world.table, c.bias_cell_m);
    }
  }
}

Vec3 VisionHost::centre_over_rail(const Vec3& rail_top_W) const {
  return rail_top_W + Vec3(0, 0, 0.5 * c_.world.train.height_m);
}

Vec3 VisionHost::rail_under_centre(const Vec3& centre_W) const {
  return centre_W - Vec3(0, 0, 0.5 * c_.world.train.height_m);
}

void VisionHost::calibrate_bias(Ticks t, const world::WorldState& now) {
  const double cycle_s = core::ticks_to_seconds(core::kTicksPerCycle);
  const double speed = filter_->predict(t).v_W.head<2>().norm();
  if (!(speed >= kMinCalibrationMps)) return;  // a standing train: later
  // The lap, and the PIPE's latency for its last readouts to come out.
  const std::size_t cycles =
      std::min(kMaxCalibrationCycles,
               static_cast<std::size_t>(std::ceil(c_.bias_calibration_m / speed / cycle_s)) +
                   static_cast<std::size_t>(c_.latency_cycles) + 2);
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
    if (c_.altitude_from_track) put.z() = c_.world.track.centre_W.z();
    if (k > 0) {
      run_m += (put - synth_puts_.back()).head<2>().norm();
      turn_rad += std::remainder(f.heading_rad - synth_headings_.back(), 2.0 * std::numbers::pi);
    }
    synth_puts_.push_back(put);
    synth_headings_.push_back(f.heading_rad);
    // The first return to the start, half the distance on: a lap if the heading turned once
    // round on the way (a forecast circling on the spot also comes back, turning many times).
    if (!came_back && run_m >= 0.5 * c_.bias_calibration_m &&
        (put - synth_puts_.front()).head<2>().norm() <= kLapClosedM) {
      came_back = true;
      closed = std::abs(std::abs(turn_rad) - 2.0 * std::numbers::pi) <= 0.25 * std::numbers::pi;
    }
  }
  // Only a forecast that comes round to where it began, turning once, is a lap of the path:
  // before `best` has closed its lap (or with a filter that learns no path) it runs off the
  // track or circles (at 10 cm/s, seed 1: a 5 cm circle), and a map of that would be a map of
  // places the train never passes. Try again a little later.
  if (!closed) {
    next_calibration_m_ = tracked_m_ + kCalibrationRetryM;
    return;
  }
  calibrated_ = true;
  const Ticks base = synth_tick_;
  world::WorldState w = now;
  for (std::size_t k = 0; k < cycles; ++k) {
    const Vec3& put = synth_puts_[k];
    const double heading = synth_headings_[k];
    w.train.X_WTrain = world::train_pose(put, heading);
    const std::optional<StereoCentroids> sc =
        synth_->cycle(synth_tick_, w, TrainPrediction{centre_over_rail(put), heading});
    synth_tick_ += core::kTicksPerCycle;
    if (!sc || !sc->uv[0] || !sc->uv[1]) continue;
    // The measurement's middle frame; the frames either side must be of the lap too.
    const std::int64_t m = (sc->measurement_tick - base) / core::kTicksPerCycle;
    if (m < 1 || m + 1 > static_cast<std::int64_t>(k)) continue;
    const RailTopPoint r = rail_top_point(*sc->uv[0], *sc->uv[1]);
    if (!r.p_W) continue;
    const Vec3& at = synth_puts_[static_cast<std::size_t>(m)];
    // A synthetic point far off its train saw something else: not a bias.
    constexpr double kMaxBiasM = 0.08;
    if ((*r.p_W - at).norm() <= kMaxBiasM) bias_map_->add(at, *r.p_W - at);
  }
}

VisionHost::RailTopPoint VisionHost::rail_top_point(const core::Vec2& uv0,
                                                    const core::Vec2& uv1) const {
  RailTopPoint r;
  const tracking::Triangulation tri =
      tracking::triangulate(rig_, uv0, uv1, tracking::TriangulationMethod::kMidpoint);
  if (!tri.ok()) return r;
  r.ray_gap_m = tri.ray_gap_m;
  r.gap_rejected = c_.ray_gap_max_m > 0.0 && tri.ray_gap_m > c_.ray_gap_max_m;
  // The centroid sits at the train's centre; the schema wants the rail top under it.
  if (!r.gap_rejected) r.p_W = rail_under_centre(tri.p_W);
  return r;
}

std::optional<TrainPrediction> VisionHost::search_window(Ticks t) const {
  if (measurements_ < kWindowAfterMeasurements || cycles_without_readout_ >= kLostCycles)
    return std::nullopt;
  const tracking::FilterOutput p = filter_->predict(t);
  if (!p.initialised) return std::nullopt;
  return TrainPrediction{centre_over_rail(p.p_W), p.heading_rad};
}

std::optional<CentroidPair> VisionHost::rendered_centroids(
    Ticks t, const world::WorldState& now, const std::optional<TrainPrediction>& window) {
  const std::optional<StereoCentroids> sc = source_->cycle(t, now, window);
  if (!sc) return std::nullopt;
  CentroidPair pair;
  // Time-stamped at the mean capture time of the two frames the PIPE differenced.
  pair.capture_tick = sc->measurement_tick;
  pair.uv = sc->uv;
  return pair;
}

void VisionHost::inject_faults(CentroidPair& pair) {
  const FaultParams& f = c_.faults;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (f.frame_drop_probability > 0.0 && u(fault_rng_) < f.frame_drop_probability) {
    pair.uv = {};
    ++frames_dropped_;
    return;
  }
  if (f.distractor_weight > 0.0 && f.distractor.contains(pair.capture_tick)) {
    const double s = core::ticks_to_seconds(pair.capture_tick) * f.distractor_speed_mps;
    const double a = s / f.distractor_radius_m;
    const Vec3 p =
        f.distractor_centre_W + f.distractor_radius_m * Vec3(std::cos(a), std::sin(a), 0.0);
    // Its motion energy reaches the histogram only through the search window the host gave
    // the PIPE for that frame (the render mode's capsule, vision.window_*): within
    // window_radius_m of the segment centre ± window_half_length_m along the heading.
    const std::int64_t cycle = pair.capture_tick / core::kTicksPerCycle;
    const std::optional<TrainPrediction>& w =
        window_ring_[static_cast<std::size_t>(cycle % std::ssize(window_ring_))];
    const RenderVisionParams& rv = c_.render_vision;
    bool inside = true;
    if (w && rv.window_radius_m > 0.0) {
      const Vec3 axis(std::cos(w->heading_rad), std::sin(w->heading_rad), 0.0);
      const double along =
          std::clamp((p - w->p_W).dot(axis), -rv.window_half_length_m, rv.window_half_length_m);
      inside = (p - (w->p_W + along * axis)).norm() <= rv.window_radius_m;
    }
    if (inside) {
      ++distractor_cycles_;
      for (int i = 0; i < 2; ++i) {
        auto& uv = pair.uv[static_cast<std::size_t>(i)];
        core::Vec2 d;
        if (uv && rig_.cameras[static_cast<std::size_t>(i)].project(p, d, true))
          *uv = (1.0 - f.distractor_weight) * *uv + f.distractor_weight * d;
      }
    }
  }
  if (f.outlier_probability > 0.0)
    for (int i = 0; i < 2; ++i) {
      auto& uv = pair.uv[static_cast<std::size_t>(i)];
      if (uv && u(fault_rng_) < f.outlier_probability) {
        const core::PinholeCamera& cam = rig_.cameras[static_cast<std::size_t>(i)];
        *uv = core::Vec2(u(fault_rng_) * (cam.width - 1), u(fault_rng_) * (cam.height - 1));
        ++outliers_;
      }
    }
}

bool VisionHost::occluded(Ticks capture, int camera) const {
  for (const Dropout& d : c_.dropouts) {
    if (d.camera >= 0 && d.camera != camera) continue;
    const Ticks a = core::seconds_to_ticks(d.start_s);
    if (capture >= a && capture < a + core::seconds_to_ticks(d.duration_s)) return true;
  }
  return false;
}

std::optional<CentroidPair> VisionHost::model_centroids(Ticks t, const world::WorldState& now) {
  CentroidPair cap;
  cap.capture_tick = t;
  const Vec3 centre = now.train.X_WTrain * Vec3(0, 0, 0.5 * c_.world.train.height_m);
  std::normal_distribution<double> n(0.0, c_.pixel_noise_px);
  for (int i = 0; i < 2; ++i) {
    const core::PinholeCamera& cam = rig_.cameras[static_cast<std::size_t>(i)];
    core::Vec2 uv;
    if (cam.project(centre, uv, true)) {
      // Two statements, not Vec2(n(rng_), n(rng_)): the order in which function arguments are
      // evaluated is unspecified (GCC right to left, clang left to right), so one seed gave
      // two runs. The order kept is GCC's (v first), so existing results stay bit for bit.
      const double dv = n(rng_);
      const double du = n(rng_);
      uv += core::Vec2(du, dv);
      if (uv.x() >= 0 && uv.y() >= 0 && uv.x() < cam.width && uv.y() < cam.height)
        cap.uv[static_cast<std::size_t>(i)] = uv;
    }
  }
  delay_[static_cast<std::size_t>(count_ % delay_.size())] = cap;
  ++count_;
  if (count_ < delay_.size()) return std::nullopt;  // the first result is still in the pipe
  return delay_[static_cast<std::size_t>(count_ % delay_.size())];
}

std::optional<control::SetpointPacket> VisionHost::cycle(Ticks t, const world::WorldState& now,
                                                         std::uint16_t seq) {
  log_ = HostCycleLog{};
  const std::int64_t cycle_no = t / core::kTicksPerCycle;
  tool_ring_[static_cast<std::size_t>(cycle_no % std::ssize(tool_ring_))] =
      now.arm.X_WT.translation();
  ++cycles_;
  std::optional<TrainPrediction>& window =
      window_ring_[static_cast<std::size_t>(cycle_no % std::ssize(window_ring_))];
  window = search_window(t);
  std::optional<CentroidPair> pair =
      source_ ? rendered_centroids(t, now, window) : model_centroids(t, now);
  if (!pair) return std::nullopt;
  inject_faults(*pair);
  for (int i = 0; i < 2; ++i)
    if (occluded(pair->capture_tick, i)) pair->uv[static_cast<std::size_t>(i)].reset();
  log_.readout = true;
  log_.capture_tick = pair->capture_tick;
  log_.uv = pair->uv;
  // The filter's prediction for the capture instant, before this measurement: the bias map's
  // place and the three gates below test the measurement against it (predict has no side
  // effect; computed once).
  const tracking::FilterOutput prior = filter_->predict(pair->capture_tick);
  std::optional<Vec3> m;
  if (pair->uv[0] && pair->uv[1]) {
    const RailTopPoint r = rail_top_point(*pair->uv[0], *pair->uv[1]);
    log_.ray_gap_m = r.ray_gap_m;
    if (r.gap_rejected) {
      ++ray_gap_rejected_;
      log_.dropped = "ray_gap";
    }
    m = r.p_W;
    // The calibrated error of a point measured there (none before the calibration).
    if (m && calibrated_ && prior.initialised)
      if (const std::optional<Vec3> b = bias_map_->at(prior.p_W)) {
        *m -= *b;
        log_.bias_valid = true;
        log_.bias_W = *b;
        ++bias_corrected_;
      }
  }
  // The tool over the measurement's frames (I0 at capture_tick − 1 cycle .. I2 at + 1 cycle
  // of the measurement tick), for the arm coast; none before the ring holds them.
  const std::int64_t k = pair->capture_tick / core::kTicksPerCycle;
  const std::int64_t n = std::ssize(tool_ring_);
  const bool tool_known = k - 1 >= 0 && cycle_no - (k - 1) < n && k + 1 <= cycle_no;
  const auto tool_at = [&](std::int64_t cycle) -> const Vec3& {
    return tool_ring_[static_cast<std::size_t>(cycle % n)];
  };
  bool arm_coasted = false;
  // Arm-proximity coast: while the tool moves within arm_coast_m (horizontally) of the
  // filter's train in any of those frames, the arm is in the train's image — its motion
  // energy, its shadow, the gripper hiding the train — and the measurement is not trusted: the
  // filter coasts on what it has learned (the window stays where it predicts). A still arm
  // makes no motion energy: parked beside the track it leaves the measurements alone.
  constexpr double kStillM = 0.5e-3;  // tool travel over the two frames' 2 cycles
  if (m && tool_known && c_.arm_coast_m > 0.0 && measurements_ >= c_.warmup_measurements &&
      (tool_at(k + 1) - tool_at(k - 1)).norm() > kStillM && prior.initialised) {
    double nearest = std::numeric_limits<double>::infinity();
    for (std::int64_t j = k - 1; j <= k + 1; ++j)
      nearest = std::min(nearest, (tool_at(j) - prior.p_W).head<2>().norm());
    if (nearest < c_.arm_coast_m) {
      m.reset();
      arm_coasted = true;
      ++arm_coasted_;
      log_.dropped = "arm";
    }
  }
  // Validation gate: once the filter is warm, a measurement farther than gate_m from its
  // prediction for the capture instant is an outlier (spurious motion, the arm) and is not
  // given to the filter; after kMaxGatedInARow of them the track is deemed lost: the filter
  // restarts from the measurements (re-acquisition; `best` keeps its learned path).
  if (m && c_.gate_m > 0.0 && measurements_ >= kGateAfterMeasurements) {
    if (prior.initialised && (*m - prior.p_W).head<2>().norm() > c_.gate_m) {
      ++gated_;
      if (++gated_in_a_row_ < kMaxGatedInARow) {
        m.reset();
        log_.dropped = "gate";
      } else {
        filter_->reacquire();
        measurements_ = 0;
        ++reacquisitions_;
        gated_in_a_row_ = 0;
      }
    } else {
      gated_in_a_row_ = 0;
    }
  }
  // A measurement dropped for the arm is not a lost train: the window stays.
  cycles_without_readout_ = m || arm_coasted ? 0 : cycles_without_readout_ + 1;
  // With altitude_from_track the filter tracks in the track's plane: its height is the train's
  // centre over the rail top, known from the setup, not the triangulated one (σ 13 mm at
  // 10 cm/s in the render mode), whose noise `best` learned into its path as vertical jitter —
  // a lap 12–16 % too long, unevenly, and a coast that ran ahead or behind by up to 0.1 m in
  // 2 s (offline coasts cut into parked render runs, docs/render_vision.md).
  std::optional<Vec3> m_filter = m;
  if (m_filter && c_.altitude_from_track) m_filter->z() = c_.world.track.centre_W.z();
  filter_->update(pair->capture_tick, m_filter);
  log_.measurement_W = m;
  if (m) ++measurements_;
  const tracking::FilterOutput est = filter_->predict(pair->capture_tick);
  if (est.initialised) {
    log_.estimate_valid = true;
    log_.estimate_p_W = est.p_W;
    log_.estimate_v_W = est.v_W;
  }
  if (synth_ && !calibrated_) {
    // The path tracked: the estimated speed over the cycles with a measurement (the
    // estimate's own steps jitter: at 10 cm/s their sum ran 38 % ahead of the train).
    if (m && est.initialised && measurements_ >= c_.warmup_measurements)
      tracked_m_ += est.v_W.head<2>().norm() * core::ticks_to_seconds(core::kTicksPerCycle);
    if (tracked_m_ >= next_calibration_m_) {
      calibrate_bias(t, now);
      // What the filter learned from the uncorrected measurements gives way: without this the
      // path on the straight nearest the cameras kept 9 of its 11 mm of offset over the 2 m
      // before the grasp (20 cm/s; closure cross median 7.9 → 4.9 mm, seeds 1–10).
      if (calibrated_) filter_->measurements_recalibrated();
    }
  }
  if (measurements_ < c_.warmup_measurements) return std::nullopt;
  const tracking::FilterOutput out = filter_->predict(
      pair->capture_tick + core::seconds_to_ticks(c_.control.trajectory.host_horizon_s));
  if (!out.initialised) return std::nullopt;
  control::SetpointPacket p;
  p.seq = seq;
  p.capture_tick = pair->capture_tick;
  p.p_W = out.p_W;
  p.v_W = out.v_W;
  if (c_.hold_altitude && est.initialised) {
    // The train runs on the table: its height does not change, so the packet carries the
    // filtered height at capture and no vertical speed — extrapolating a noisy vz over the
    // horizon moved the hover by ±10 cm with rendered measurements.
    // With altitude_from_track the height is the track's rail top, known from the setup.
    p.p_W.z() = c_.altitude_from_track ? c_.world.track.centre_W.z() : est.p_W.z();
    p.v_W.z() = 0.0;
  }
  // Nothing the host tracks is under the table top: an estimate below it is the filter's
  // error (the paper filter sent −5.5 cm at 20 cm/s, seed 41; the hover followed it down to
  // the tool floor, and the servos' lag took the jaw tips under the table).
  const double table_top = c_.world.table.centre_W.z();
  if (p.p_W.z() < table_top) {
    p.p_W.z() = table_top;
    p.v_W.z() = std::max(0.0, p.v_W.z());
    ++below_table_;
  }
  p.heading_rad = out.heading_rad;
  p.curvature_1pm = out.curvature_1pm;
  log_.sent = true;
  log_.predicted_W = p.p_W;
  log_.predicted_heading_rad = p.heading_rad;
  return p;
}

}  // namespace trackgrasp::sim::detail

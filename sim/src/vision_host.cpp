// The host of the loop (vision_host.hpp).
#include "vision_host.hpp"

#include <algorithm>
#include <limits>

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
      synth_ring_.resize(window_ring_.size());
    }
  }
}

void VisionHost::synthesize_bias(Ticks t, const world::WorldState& now,
                                 const std::optional<TrainPrediction>& window) {
  const std::int64_t n = std::ssize(synth_ring_);
  const std::int64_t cycle_no = t / core::kTicksPerCycle;
  std::optional<Vec3>& put = synth_ring_[static_cast<std::size_t>(cycle_no % n)];
  world::WorldState w = now;
  const double half_height = 0.5 * c_.world.train.height_m;
  const tracking::FilterOutput f = filter_->predict(t);
  if (window && f.initialised) {
    // The train where the host predicts it for this frame, on the rail top (world.cpp's frame:
    // x along the track, z up). Not the prediction itself: that moves by each measurement's
    // correction, a few mm a cycle against the train's 2–5 mm, and a train that jitters makes
    // other motion energy than one running smoothly (its bias along the track was off by up
    // to +19 mm on the straights). The synthetic train runs at the predicted velocity and is
    // pulled onto the prediction with a time constant of kFollowCycles. It faces the way the
    // filter says it moves: a heading smoothed by the follower lagged 13–35° in the bends,
    // and a turned train has another outline and shadow (its cross-track bias followed it).
    constexpr double kFollowCycles = 20.0;
    constexpr double kSnapM = 0.05;  // farther off (a re-acquisition): put it there
    Vec3 target = window->p_W - Vec3(0, 0, half_height);
    if (c_.altitude_from_track) target.z() = c_.world.track.centre_W.z();
    if (!synth_on_track_ || (synth_p_W_ - target).norm() > kSnapM) {
      synth_p_W_ = target;
    } else {
      synth_p_W_ += Vec3(f.v_W.x(), f.v_W.y(), 0.0) * core::ticks_to_seconds(core::kTicksPerCycle);
      synth_p_W_ += (target - synth_p_W_) / kFollowCycles;
    }
    synth_on_track_ = true;
    w.train.X_WTrain = world::train_pose(synth_p_W_, std::atan2(f.v_W.y(), f.v_W.x()));
    put = synth_p_W_;
  } else {
    // No prediction yet: no train in the synthetic scene (far below the table, out of view).
    w.train.X_WTrain = core::make_pose(core::Mat3::Identity(), Vec3(0, 0, -100.0));
    put.reset();
    synth_on_track_ = false;
  }
  const std::optional<StereoCentroids> sc = synth_->cycle(t, w, window);
  if (!sc || !sc->uv[0] || !sc->uv[1]) return;
  // The synthetic train must have been in all three frames of that measurement.
  const std::int64_t k = sc->measurement_tick / core::kTicksPerCycle;
  if (cycle_no - (k - 1) >= n) return;
  for (std::int64_t j = k - 1; j <= k + 1; ++j)
    if (!synth_ring_[static_cast<std::size_t>(j % n)]) return;
  const RailTopPoint r = rail_top_point(*sc->uv[0], *sc->uv[1]);
  if (!r.p_W) return;
  const Vec3 b = *r.p_W - *synth_ring_[static_cast<std::size_t>(k % n)];
  // A synthetic point far off its train saw something else (the predicted train jumped, the
  // window cut it): not a bias.
  constexpr double kMaxBiasM = 0.08;
  if (b.norm() > kMaxBiasM) return;
  const double a = 1.0 / c_.bias_smoothing_cycles;
  bias_W_ = bias_valid_ ? Vec3(bias_W_ + a * (b - bias_W_)) : b;
  bias_valid_ = true;
  bias_tick_ = sc->measurement_tick;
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
  if (!r.gap_rejected) r.p_W = tri.p_W - Vec3(0, 0, 0.5 * c_.world.train.height_m);
  return r;
}

std::optional<TrainPrediction> VisionHost::search_window(Ticks t) const {
  if (measurements_ < kWindowAfterMeasurements || cycles_without_readout_ >= kLostCycles)
    return std::nullopt;
  const tracking::FilterOutput p = filter_->predict(t);
  if (!p.initialised) return std::nullopt;
  return TrainPrediction{p.p_W + Vec3(0, 0, 0.5 * c_.world.train.height_m), p.heading_rad};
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
  if (synth_) synthesize_bias(t, now, window);
  if (!pair) return std::nullopt;
  inject_faults(*pair);
  for (int i = 0; i < 2; ++i)
    if (occluded(pair->capture_tick, i)) pair->uv[static_cast<std::size_t>(i)].reset();
  log_.readout = true;
  log_.capture_tick = pair->capture_tick;
  log_.uv = pair->uv;
  std::optional<Vec3> m;
  if (pair->uv[0] && pair->uv[1]) {
    const RailTopPoint r = rail_top_point(*pair->uv[0], *pair->uv[1]);
    log_.ray_gap_m = r.ray_gap_m;
    if (r.gap_rejected) {
      ++ray_gap_rejected_;
      log_.dropped = "ray_gap";
    }
    m = r.p_W;
    // The synthesis' bias, if its latest sample is of these frames or at most a few cycles
    // older (a synthetic readout can be missing where the real one is not).
    constexpr std::int64_t kBiasMaxAgeCycles = 10;
    if (m && bias_valid_ &&
        pair->capture_tick - bias_tick_ <= kBiasMaxAgeCycles * core::kTicksPerCycle) {
      *m -= bias_W_;
      log_.bias_valid = true;
      log_.bias_W = bias_W_;
      ++bias_corrected_;
    }
  }
  // The tool over the measurement's frames (I0 at capture_tick − 1 cycle .. I2 at + 1 cycle
  // of the measurement tick), for the two ego gates; none before the ring holds them.
  const std::int64_t k = pair->capture_tick / core::kTicksPerCycle;
  const std::int64_t n = std::ssize(tool_ring_);
  const bool tool_known = k - 1 >= 0 && cycle_no - (k - 1) < n && k + 1 <= cycle_no;
  const auto tool_at = [&](std::int64_t cycle) -> const Vec3& {
    return tool_ring_[static_cast<std::size_t>(cycle % n)];
  };
  // The filter's prediction for the capture instant, before this measurement: the three gates
  // below test the measurement against it (predict has no side effect; computed once).
  const tracking::FilterOutput prior = filter_->predict(pair->capture_tick);
  // Ego-motion gate (kRender): the tool's velocity over those frames against the filter's.
  bool ego_gated = false;
  if (m && source_ && tool_known && c_.ego_gate_mps > 0.0 &&
      measurements_ >= c_.warmup_measurements) {
    const Vec3 v_tool =
        (tool_at(k + 1) - tool_at(k - 1)) / (2.0 * core::ticks_to_seconds(core::kTicksPerCycle));
    if (prior.initialised &&
        (v_tool - Vec3(prior.v_W.x(), prior.v_W.y(), 0.0)).norm() > c_.ego_gate_mps) {
      m.reset();
      ego_gated = true;
      ++ego_gated_;
      log_.dropped = "ego";
    }
  }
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
      ego_gated = true;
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
  // An ego-gated measurement is not a lost train: the window stays.
  cycles_without_readout_ = m || ego_gated ? 0 : cycles_without_readout_ + 1;
  // With altitude_from_track the filter tracks in the track's plane: its height is the train's
  // centre over the rail top, known from the setup, not the triangulated one (σ 13 mm at
  // 10 cm/s in the render mode), whose noise `best` learned into its path as vertical jitter —
  // a lap 12–16 % too long, unevenly, and a coast that ran ahead or behind by up to 0.1 m in
  // 2 s (offline coasts cut into parked render runs, docs/render_vision.md).
  std::optional<Vec3> m_filter = m;
  if (m_filter && c_.altitude_from_track)
    m_filter->z() = c_.world.track.centre_W.z() + 0.5 * c_.world.train.height_m;
  filter_->update(pair->capture_tick, m_filter);
  log_.measurement_W = m;
  if (m) ++measurements_;
  const tracking::FilterOutput est = filter_->predict(pair->capture_tick);
  if (est.initialised) {
    log_.estimate_valid = true;
    log_.estimate_p_W = est.p_W;
    log_.estimate_v_W = est.v_W;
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

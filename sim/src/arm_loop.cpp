// The closed loop's blocks (arm_loop.hpp).
#include "arm_loop.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/sim/grasp_contact.hpp"

namespace trackgrasp::sim::detail {

using core::Ticks;
using core::Vec3;

core::Pose train_at(const ArmRunConfig& c, const world::Track& track, Ticks tick) {
  return world::world_state_at(c.world, track, tick, world::ArmState{}).train.X_WTrain;
}

namespace {

double rms(double sum2, std::size_t n) {
  return n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0;
}

}  // namespace

// ---- host ----

host::HostParams host_params(const ArmRunConfig& c, const core::StereoRig& rig) {
  host::HostParams p;
  p.rig = rig;
  p.X_WS = c.world.X_WS;
  p.gripper_length_m = c.world.gripper_length_m;
  p.train_height_m = c.world.train.height_m;
  p.table = {c.world.table.centre_W, c.world.table.size_x_m, c.world.table.size_y_m};
  p.rail_top_z_m = c.world.track.centre_W.z();
  p.latency_cycles = c.latency_cycles;
  p.filter = c.filter;
  p.filter_params = c.filter_params;
  p.host_horizon_s = c.control.trajectory.host_horizon_s;
  p.gate_m = c.gate_m;
  p.ray_gap_max_m = c.ray_gap_max_m;
  p.arm_coast_m = c.arm_coast_m;
  p.hold_altitude = c.hold_altitude;
  p.altitude_from_track = c.altitude_from_track;
  p.height_error_along_sight = c.altitude_sight_share;
  p.warmup_measurements = c.warmup_measurements;
  p.bias_synthesis = (c.bias_synthesis || c.bias_model) && c.vision == HostVision::kRender;
  p.bias_calibrate_after_m = c.bias_calibrate_after_m;
  p.bias_calibration_m = c.bias_calibration_m;
  p.bias_cell_m = c.bias_cell_m;
  return p;
}

host::TrainModelSceneParams train_model_params(const ArmRunConfig& c, const core::StereoRig& rig) {
  host::TrainModelSceneParams m;
  m.rig = rig;
  m.length_m = c.world.train.length_m;
  m.width_m = c.world.train.width_m;
  m.height_m = c.world.train.height_m;
  m.pipe = c.render_vision.pipe;
  m.min_pixels = c.render_vision.min_pixels;
  m.texture_cell_m = c.bias_model_texture_m;
  m.samples_per_axis = c.bias_model_samples;
  return m;
}

HostBlock::HostBlock(const ArmRunConfig& c, const world::Track& track)
    : c_(c), track_(track), rng_(c.seed), true_rig_(true_rig_of(c)), rig_(true_rig_) {
  if (c.vision == HostVision::kPerfect) return;
  // The cameras (the simulated world) see through the true rig; the host triangulates with its
  // own calibration of them unless the true_rig oracle is on.
  if (!c.uses_true_rig()) {
    // The cameras' sensor model, as every frame, with the calibration session's own noise:
    // one session per rig, so every run of a scenario gets the same rig.
    render::RenderParams board_views = c.render;
    board_views.sensor = c.render_vision.sensor;
    board_views.sensor.seed = 0x9e3779b97f4a7c15ULL ^ c.host_calibration.seed;
    calibration_ = calibrate_host_rig_cached(c.world, true_rig_, board_views, c.host_calibration);
    rig_ = calibration_->rig;
  }
  const host::HostParams p = host_params(c, rig_);
  cameras_ = std::make_unique<CameraVision>(c, true_rig_, rig_);
  host::SyntheticScene* scene = nullptr;
  if (p.bias_synthesis && c.bias_synthesis) {
    synthetic_lap_ = std::make_unique<SyntheticLap>(c, true_rig_);
    scene = synthetic_lap_.get();
  } else if (p.bias_synthesis) {
    bias_model_ = std::make_unique<host::TrainModelScene>(train_model_params(c, rig_));
    scene = bias_model_.get();
  }
  if (scene) {
    timed_scene_ = std::make_unique<TimedScene>(*scene);
    scene = timed_scene_.get();
  }
  host_ = std::make_unique<host::Host>(p, scene);
}

std::optional<host::SyntheticScene::Readout> TimedScene::cycle(
    core::Ticks t, const core::Vec3& put_W, double heading_rad,
    const host::TrainPrediction& window) {
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<Readout> r = scene_.cycle(t, put_W, heading_rad, window);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::optional<control::SetpointPacket> HostBlock::cycle(Ticks t, const world::WorldState& now,
                                                        const control::JointVector& q_encoders,
                                                        std::uint16_t seq) {
  if (host_) {
    const std::optional<TrainPrediction> window = host_->search_window(t);
    if (synthetic_lap_) synthetic_lap_->set_world(now);
    auto packet = host_->cycle(t, cameras_->cycle(t, now, window), q_encoders, seq);
    if (!first_measurement_ && host_->last().measurement_W)
      first_measurement_ = host_->last().capture_tick;
    return packet;
  }
  if (t < c_.latency_cycles * core::kTicksPerCycle) return std::nullopt;
  const control::SetpointPacket packet = perfect_packet(t, seq);
  if (!first_measurement_) first_measurement_ = packet.capture_tick;
  return packet;
}

control::SetpointPacket HostBlock::perfect_packet(Ticks now, std::uint16_t seq) {
  const Ticks capture = now - c_.latency_cycles * core::kTicksPerCycle;
  const Ticks target = capture + core::seconds_to_ticks(c_.control.trajectory.host_horizon_s);
  const world::WorldState w = world::world_state_at(c_.world, track_, target, world::ArmState{});
  const world::TrackPoint& tp = w.train.track_point;
  std::normal_distribution<double> n(0.0, 1.0);
  control::SetpointPacket p;
  p.seq = seq;
  p.capture_tick = capture;
  p.p_W = w.train.X_WTrain.translation();
  if (c_.host_noise_m > 0.0) {
    // Sequenced draws (y, then x): argument evaluation order is unspecified, and one seed must
    // give one run with every compiler.
    const double ny = n(rng_);
    const double nx = n(rng_);
    p.p_W += c_.host_noise_m * Vec3(nx, ny, 0.0);
  }
  p.v_W = w.train.speed_mps * Vec3(std::cos(tp.heading_rad), std::sin(tp.heading_rad), 0.0);
  // Heading is the direction of motion: a train backing up moves along −tangent.
  p.heading_rad = w.train.speed_mps >= 0.0 ? tp.heading_rad : tp.heading_rad + std::numbers::pi;
  p.curvature_1pm = w.train.speed_mps >= 0.0 ? tp.curvature_1pm : -tp.curvature_1pm;
  return p;
}

// ---- line ----

LineBlock::LineBlock(const ArmRunConfig& c, control::SharedLink& link)
    : c_(c), link_(link), fault_rng_(mix_seed(0xfa017, c.seed)) {}

void LineBlock::send(Ticks t, const control::SetpointPacket& packet) {
  control::PacketBytes bytes = control::encode_packet(packet);
  const LinkBurst* burst = nullptr;
  for (const LinkBurst& lb : c_.faults.link_bursts)
    if (TimeWindow{lb.start_s, lb.duration_s}.contains(t)) burst = &lb;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (burst && u(fault_rng_) < burst->drop_probability) {
    ++dropped_;  // lost on the line
    return;
  }
  if (burst && u(fault_rng_) < burst->corrupt_probability) {
    bytes[static_cast<std::size_t>(u(fault_rng_) * (bytes.size() - 1))] ^= 0x5a;
    ++corrupted_;
  }
  const Ticks delay = burst ? core::seconds_to_ticks(burst->extra_latency_s) : 0;
  if (delay > 0)
    held_.push(t + delay, bytes);
  else
    link_.send(t, bytes);
}

void LineBlock::release_due(Ticks t) {
  held_.release_until(t, [&](Ticks due, const control::PacketBytes& b) { link_.send(due, b); });
}

// ---- plant ----

PlantBlock::PlantBlock(const ArmRunConfig& c, const control::TransformEquation& eq,
                       const StartPose& start)
    : servo(c.control.servo, start.q, 0),
      gripper(c.control.gripper, 0),
      safety(c.world, eq),
      eq_(eq) {}

void PlantBlock::advance_to(Ticks t) {
  while (servo.now() + servo.step_ticks() <= t) {
    servo.advance_to(servo.now() + servo.step_ticks());
    safety.check(servo.now(), servo.q(), servo.qd(), servo.qdd());
  }
}

core::Pose PlantBlock::tool_pose() const { return eq_.X_WT(control::puma560_fk(servo.q())); }

// ---- trajectory ----

namespace {
control::JointCommand start_command(const StartPose& start) {
  control::JointCommand cmd;
  cmd.q = start.q;
  cmd.X_WT = start.X_WT;
  return cmd;
}
}  // namespace

TrajectoryBlock::TrajectoryBlock(const ArmRunConfig& c, const control::TransformEquation& eq,
                                 const StartPose& start, control::SharedLink& link)
    : c_(c),
      reader_(link, mailbox_),
      planner_(c.control.grasp, start.X_WT),
      task_(trajectory_params_for(c), eq, mailbox_, planner_, start.q),
      // Per joint: a half turn of q6 forced by its limit (the jaws follow the train lap after
      // lap) must not slow the other joints (scaling all of them made the tool lag and swing
      // across the train during TRACK).
      limiter_(start.q, control::RateLimitMode::kScaleArmClampRoll),
      command_(0, c.control.trajectory.period_ticks(), start_command(start)) {}

void TrajectoryBlock::poll(Ticks t) {
  bool stalled = false;  // a stalled reader: the packets wait on the line
  for (const TimeWindow& w : c_.faults.stalls) stalled = stalled || w.contains(t);
  if (!stalled) reader_.poll(t);
}

void TrajectoryBlock::step(Ticks t, const core::Pose& X_WT_measured, PlantBlock& plant) {
  const Ticks period = c_.control.trajectory.period_ticks();
  planner_.set_measured_tool(X_WT_measured);
  command_.sample(t, task_.step(t));
  const control::RateLimitedCommand& shaped = limiter_.shape(command_.value().q, period);
  plant.servo.set_command(shaped.q, shaped.qd_radps);
  const control::GraspSchemaOutput& so = planner_.last();
  const bool closing = plant.gripper.state() == control::GripperState::kClosing ||
                       plant.gripper.state() == control::GripperState::kClosed;
  if (so.gripper == control::GripperCommand::kClose && !closing)
    plant.gripper.command_close(t, c_.world.train.width_m);
  if (so.gripper == control::GripperCommand::kOpen && closing) plant.gripper.command_open(t);
}

// ---- observers ----

ToolError tool_error(const core::Pose& X_WT, const core::Pose& X_WTrain, double grasp_height_m) {
  const Vec3 grasp = X_WTrain * Vec3(0, 0, grasp_height_m);
  const Vec3 d = X_WT.translation() - grasp;
  ToolError e;
  e.along_mm = 1e3 * d.dot(X_WTrain.linear().col(0));
  e.cross_mm = 1e3 * d.dot(X_WTrain.linear().col(1));
  e.vertical_mm = 1e3 * d.dot(X_WTrain.linear().col(2));
  e.norm_mm = 1e3 * d.norm();
  return e;
}

ContactObserver::ContactObserver(const ArmRunConfig& c, ArmSummary& summary)
    : c_(c), sum_(summary) {}

void ContactObserver::observe(Ticks t, const core::Pose& X_WT, const core::Pose& X_WTrain,
                              const control::Gripper& gripper, const ToolError& e) {
  using core::shortest_text;
  constexpr double kLiftCheckM = 0.05;  // DESIGN §8: lifted when it rose this much
  const double table_z = c_.world.table.centre_W.z();
  const double t_s = core::ticks_to_seconds(t);
  if (sum_.failure_reason.empty()) {
    if (gripper.state() == control::GripperState::kOpen &&
        fingers_touch_train(X_WT, gripper.opening_m(), X_WTrain, c_.world.train)) {
      sum_.failure_reason =
          "a finger hit the train before the jaws closed (t = " + shortest_text(t_s) + " s)";
    } else if (X_WT.translation().z() < table_z) {
      sum_.failure_reason = "tool into the table (t = " + shortest_text(t_s) + " s)";
    }
  }
  if (held_ && !sum_.lifted && X_WT.translation().z() >= closure_z_ + kLiftCheckM)
    sum_.lifted = true;
  const bool closed_now = gripper.state() == control::GripperState::kClosed;
  if (closed_now && !was_closed_ && !sum_.closed) {
    sum_.closed = true;
    closure_z_ = X_WT.translation().z();
    const ClosureCheck check =
        check_closure(X_WT, X_WTrain, c_.world.train, c_.control.gripper.open_width_m, table_z);
    if (sum_.failure_reason.empty()) {
      if (check.ok)
        held_ = true;
      else
        sum_.failure_reason = check.reason;
    }
    sum_.time_of_closure_s = t_s;
    sum_.closure_cross_mm = e.cross_mm;
    sum_.closure_along_mm = e.along_mm;
    sum_.closure_vertical_mm = e.vertical_mm;
    sum_.closure_3d_mm = e.norm_mm;
    sum_.closure_jaw_error_deg = jaw_error_deg(X_WT, X_WTrain);
  }
  was_closed_ = closed_now;
}

void TransitionObserver::observe(const control::GraspSchema& schema, ArmRunResult& out) {
  const auto& log = schema.log();
  ArmSummary& sum = out.summary;
  for (; logged_ < log.size(); ++logged_) {
    const control::GraspTransition& tr = log[logged_];
    out.transitions.push_back({core::ticks_to_seconds(tr.tick), control::to_string(tr.from),
                               control::to_string(tr.to), tr.reason});
    if (tr.to == control::GraspState::kIntercept && !sum.intercepted) {
      sum.intercepted = true;
      sum.time_to_intercept_s = core::ticks_to_seconds(tr.tick);
    }
    if (tr.to == control::GraspState::kDone) sum.schema_done = true;
  }
}

MetricsObserver::MetricsObserver(const ArmRunConfig& c, const world::Track& track)
    : c_(c), track_(track) {}

MetricsObserver::PacketError MetricsObserver::on_packet(const control::SetpointPacket& packet) {
  const Ticks target =
      packet.capture_tick + core::seconds_to_ticks(c_.control.trajectory.host_horizon_s);
  const core::Pose X = train_at(c_, track_, target);
  const double psi = std::atan2(X.linear()(1, 0), X.linear()(0, 0));
  const double heading_error = std::remainder(packet.heading_rad - psi, std::numbers::pi);
  if (target >= 2 * core::kTicksPerSecond) {
    const Vec3 e = packet.p_W - X.translation();
    hp2_ += e.squaredNorm();
    hc2_ += std::pow(e.dot(X.linear().col(1)), 2);
    hh2_ += std::pow(heading_error, 2);
    ++n_hp_;
    if (in_track_) {
      hpt2_ += e.squaredNorm();
      ++n_hpt_;
    }
  }
  return {heading_error, (packet.p_W - X.translation()).norm()};
}

void MetricsObserver::on_row(control::GraspState state, int stable_count, const ToolError& e,
                             ArmSummary& sum) {
  in_track_ = state == control::GraspState::kTrack;
  // TRACK once the arm has settled on the hover (the schema's stable count runs): the
  // approach from the start pose is not tracking.
  if (state != control::GraspState::kTrack || stable_count <= 0) return;
  tc2_ += e.cross_mm * e.cross_mm;
  ta2_ += e.along_mm * e.along_mm;
  // 3-D against the hover point (the grasp point + the safety height) TRACK aims at.
  const double d3 =
      std::hypot(e.cross_mm, e.along_mm, e.vertical_mm - 1e3 * c_.control.grasp.safety_height_m);
  t32_ += d3 * d3;
  sum.track_cross_max_mm = std::max(sum.track_cross_max_mm, std::abs(e.cross_mm));
  sum.track_along_max_mm = std::max(sum.track_along_max_mm, std::abs(e.along_mm));
  sum.track_3d_max_mm = std::max(sum.track_3d_max_mm, d3);
  ++n_track_;
}

void MetricsObserver::finish(ArmSummary& sum) const {
  sum.host_prediction_rms_mm = 1e3 * rms(hp2_, n_hp_);
  sum.host_prediction_cross_rms_mm = 1e3 * rms(hc2_, n_hp_);
  sum.host_prediction_track_rms_mm = 1e3 * rms(hpt2_, n_hpt_);
  sum.host_heading_rms_deg = rms(hh2_, n_hp_) * 180.0 / std::numbers::pi;
  sum.track_cross_rms_mm = rms(tc2_, n_track_);
  sum.track_along_rms_mm = rms(ta2_, n_track_);
  sum.track_3d_rms_mm = rms(t32_, n_track_);
}

namespace {
/// The host's side of a row: its readout, measurement, estimate and packet this cycle.
void fill_host_columns(const ArmRunConfig& c, const world::Track& track, const RowInputs& in,
                       ArmRow& row) {
  const host::HostCycleLog& h = in.host->host()->last();
  row.capture_t_s = core::ticks_to_seconds(h.capture_tick);
  for (std::size_t i = 0; i < 2; ++i)
    if (h.uv[i]) {
      row.uv_px[2 * i] = h.uv[i]->x();
      row.uv_px[2 * i + 1] = h.uv[i]->y();
    }
  row.truth_at_capture_W = train_at(c, track, h.capture_tick).translation();
  if (h.measurement_W) {
    row.measured = true;
    row.measured_W = *h.measurement_W;
  }
  row.estimate_valid = h.estimate_valid;
  row.estimate_W = h.estimate_p_W;
  row.estimate_v_W = h.estimate_v_W;
  row.sent = h.sent;
  row.host_prediction_W = h.predicted_W;
  row.host_prediction_t_s = row.capture_t_s + c.control.trajectory.host_horizon_s;
  row.host_prediction_heading_rad = h.predicted_heading_rad;
  row.ray_gap_m = h.ray_gap_m;
  row.host_dropped = h.dropped;
  row.bias_valid = h.bias_valid;
  row.bias_W = h.bias_W;
  if (h.sent && in.packet_error) {
    row.host_heading_error_deg = in.packet_error->heading_rad * 180.0 / std::numbers::pi;
    row.host_prediction_error_mm = 1e3 * in.packet_error->position_m;
  }
}
}  // namespace

ArmRow make_row(const ArmRunConfig& c, const world::Track& track, const RowInputs& in) {
  ArmRow row;
  row.t_s = core::ticks_to_seconds(in.t);
  row.state = control::to_string(in.schema->state);
  row.train_W = in.X_WTrain.translation();
  row.train_q_W = Eigen::Quaterniond(in.X_WTrain.linear());
  row.predicted_W = in.command->object.p_W;
  row.commanded_tool_W = in.command->X_WT.translation();
  row.actual_tool_W = in.X_WT_actual.translation();
  row.actual_tool_q_W = Eigen::Quaterniond(in.X_WT_actual.linear());
  row.residual_m = in.command->object.residual_m;
  if (in.host->host() && in.host->host()->last().readout) fill_host_columns(c, track, in, row);
  row.along_mm = in.error.along_mm;
  row.cross_mm = in.error.cross_mm;
  row.vertical_mm = in.error.vertical_mm;
  row.jaw_error_deg = jaw_error_deg(in.X_WT_actual, in.X_WTrain);
  row.cmd_jaw_error_deg = jaw_error_deg(in.command->X_WT, in.X_WTrain);
  row.jaw_opening_m = in.plant->gripper.opening_m();
  row.q_actual = in.plant->servo.q();
  row.q_commanded = in.command->q;
  return row;
}

void collect_counters(const HostBlock& host, const LineBlock& line, control::SharedLink& link,
                      const TrajectoryBlock& trajectory, const PlantBlock& plant, ArmSummary& sum) {
  sum.safety = plant.safety.counts();
  if (const host::Host* h = host.host()) {
    const host::HostCounters& n = h->counters();
    sum.measurements_gated = n.gated;
    sum.ray_gap_rejected = n.ray_gap_rejected;
    sum.arm_coasted = n.arm_coasted;
    sum.bias_corrected = n.bias_corrected;
    sum.packets_below_table = n.packets_below_table;
    sum.reacquisitions = n.reacquisitions;
  }
  if (const CameraVision* v = host.cameras()) {
    sum.outliers = v->outliers();
    sum.frames_dropped = v->frames_dropped();
    sum.distractor_cycles = v->distractor_cycles();
    if (v->render_source()) sum.dumped_cycles = v->render_source()->dumped_cycles();
  }
  sum.burst_dropped = line.burst_dropped();
  sum.burst_corrupted = line.burst_corrupted();
  const control::SerialLink& l = link.unsafe_link();
  sum.packets_sent = l.sent();
  sum.packets_dropped = l.dropped();
  sum.packets_corrupted = l.corrupted();
  sum.packets_in_flight = l.in_flight() + line.held();
  const control::PacketReceiver& rx = trajectory.reader().receiver();
  sum.packets_accepted = rx.accepted();
  sum.packets_lost =
      l.sent() + line.held() + sum.burst_dropped - sum.packets_accepted - sum.packets_in_flight;
  sum.packets_rejected = rx.rejected_corrupt() + rx.rejected_out_of_order();
  const control::TrajectoryTask& task = trajectory.task();
  sum.ik_failures = task.ik_failures();
  sum.ik_branch_refusals = task.branch_refusals();
  sum.floor_clamps = task.floor_clamps();
  sum.workspace_clamps = task.workspace_clamps();
  sum.shaped_workspace_clamps = task.shaped_workspace_clamps();
  sum.joint_scaled_steps = task.joint_scaled_steps();
  sum.joint_braked_steps = task.braked_steps();
  sum.q6_limit_half_turns = task.limit_half_turns();
  sum.q6_requested_half_turns = task.requested_half_turns();
  sum.q6_limit_holds = task.limit_holds();
  for (const control::GraspTransition& tr : trajectory.planner().schema().log())
    if (tr.from == control::GraspState::kTrack && tr.to == control::GraspState::kTrack)
      ++sum.intercepts_refused;
  sum.servo_clipped = static_cast<std::uint64_t>(plant.servo.clipped_commands());
  sum.rate_limited = static_cast<std::uint64_t>(trajectory.limiter().limited_commands());
}

}  // namespace trackgrasp::sim::detail

// `trackgrasp arm` (arm_run.hpp): host → link → trajectory generator → servos → gripper.
#include "trackgrasp/sim/arm_run.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <random>

#include "plot_scripts.hpp"
#include "trackgrasp/control/jaw_alignment.hpp"
#include "trackgrasp/control/schema_planner.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/sim/grasp_contact.hpp"
#include "trackgrasp/tracking/triangulation.hpp"

namespace trackgrasp::sim {
namespace {

using core::Ticks;
using core::Vec3;

constexpr double kToolFloorMarginM = 0.005;  // the tips stay this far above the table
// The vision host sends nothing until its filter has this many measurements: a filter's first
// predictions 0.35 s ahead come from a two-point velocity and put the set point metres off
// (measured: 0.3 m under the table at t = 0.3 s).
constexpr int kHostWarmupMeasurements = 30;

double rms(double sum2, std::size_t n) {
  return n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0;
}

/// The host's packet for vision cycle k: the truth at capture + horizon, capture = now − latency.
control::SetpointPacket host_packet(const ArmRunConfig& c, const world::OvalTrack& track, Ticks now,
                                    std::uint16_t seq, std::mt19937_64& rng) {
  const Ticks capture = now - c.latency_cycles * core::kTicksPerCycle;
  const Ticks target = capture + core::seconds_to_ticks(c.control.trajectory.host_horizon_s);
  const world::WorldState w = world::world_state_at(c.world, track, target, world::ArmState{});
  const world::TrackPoint& tp = w.train.track_point;
  std::normal_distribution<double> n(0.0, 1.0);
  control::SetpointPacket p;
  p.seq = seq;
  p.capture_tick = capture;
  p.p_W = w.train.X_WTrain.translation();
  if (c.host_noise_m > 0.0) p.p_W += c.host_noise_m * Vec3(n(rng), n(rng), 0.0);
  p.v_W = w.train.speed_mps * Vec3(std::cos(tp.heading_rad), std::sin(tp.heading_rad), 0.0);
  // Heading is the direction of motion: a train backing up moves along −tangent.
  p.heading_rad = w.train.speed_mps >= 0.0 ? tp.heading_rad : tp.heading_rad + std::numbers::pi;
  p.curvature_1pm = w.train.speed_mps >= 0.0 ? tp.curvature_1pm : -tp.curvature_1pm;
  return p;
}

/// The host in the vision-model mode: see HostVision::kModel.
class ModelVisionHost {
 public:
  ModelVisionHost(const ArmRunConfig& c, const world::OvalTrack& track)
      : c_(c),
        track_(track),
        rig_(render::default_rig(c.world)),
        filter_(tracking::make_filter(c.filter, c.filter_params)),
        delay_(static_cast<std::size_t>(c.latency_cycles) + 1),
        rng_(c.seed ^ 0x9e3779b97f4a7c15ULL) {}

  /// Vision cycle at tick t: capture now, deliver the measurement captured latency ago to
  /// the filter, and return the packet of its prediction (none until the filter has one).
  std::optional<control::SetpointPacket> cycle(Ticks t, std::uint16_t seq) {
    const world::WorldState w = world::world_state_at(c_.world, track_, t, world::ArmState{});
    Capture cap;
    cap.t = t;
    const Vec3 centre = w.train.X_WTrain * Vec3(0, 0, 0.5 * c_.world.train.height_m);
    std::normal_distribution<double> n(0.0, c_.pixel_noise_px);
    for (int i = 0; i < 2; ++i) {
      const core::PinholeCamera& cam = rig_.cameras[static_cast<std::size_t>(i)];
      core::Vec2 uv;
      if (cam.project(centre, uv, true)) {
        uv += core::Vec2(n(rng_), n(rng_));
        if (uv.x() >= 0 && uv.y() >= 0 && uv.x() < cam.width && uv.y() < cam.height)
          cap.uv[static_cast<std::size_t>(i)] = uv;
      }
    }
    delay_[static_cast<std::size_t>(count_ % delay_.size())] = cap;
    ++count_;
    if (count_ < delay_.size()) return std::nullopt;  // the first result is still in the pipe
    const Capture& old = delay_[static_cast<std::size_t>(count_ % delay_.size())];
    const tracking::Triangulation tri =
        tracking::triangulate(rig_, old.uv[0], old.uv[1], tracking::TriangulationMethod::kMidpoint);
    std::optional<Vec3> m;
    // The centroid sits at the train's centre; the schema wants the rail top under it.
    if (tri.ok()) m = tri.p_W - Vec3(0, 0, 0.5 * c_.world.train.height_m);
    filter_->update(old.t, m);
    last_measurement_ = m;
    if (m) ++measurements_;
    if (measurements_ < kHostWarmupMeasurements) return std::nullopt;
    const tracking::FilterOutput out =
        filter_->predict(old.t + core::seconds_to_ticks(c_.control.trajectory.host_horizon_s));
    if (!out.initialised) return std::nullopt;
    control::SetpointPacket p;
    p.seq = seq;
    p.capture_tick = old.t;
    p.p_W = out.p_W;
    p.v_W = out.v_W;
    p.heading_rad = out.heading_rad;
    p.curvature_1pm = out.curvature_1pm;
    return p;
  }
  const std::optional<Vec3>& last_measurement() const { return last_measurement_; }

 private:
  struct Capture {
    Ticks t = 0;
    std::array<std::optional<core::Vec2>, 2> uv;
  };
  const ArmRunConfig& c_;
  const world::OvalTrack& track_;
  core::StereoRig rig_;
  std::unique_ptr<tracking::TrackingFilter> filter_;
  std::vector<Capture> delay_;  // ring of latency + 1 captures
  std::uint64_t count_ = 0;
  std::mt19937_64 rng_;
  std::optional<Vec3> last_measurement_;
  int measurements_ = 0;
};

}  // namespace

void ArmRunConfig::validate() const {
  control.validate();
  if (!(duration_s > 0.0 && duration_s <= 3600.0))
    throw core::Error("arm", "duration_s", "a duration in (0, 3600] s");
  if (latency_cycles < 0 || latency_cycles > 600)
    throw core::Error("arm", "latency_cycles", "0 to 600 vision cycles");
  if (!(host_noise_m >= 0.0 && host_noise_m <= 0.1))
    throw core::Error("arm", "host_noise_m", "a noise σ in [0, 0.1] m");
  if (!(pixel_noise_px >= 0.0 && pixel_noise_px <= 50.0))
    throw core::Error("arm", "pixel_noise_px", "a noise σ in [0, 50] px");
  tracking::make_filter(filter, filter_params);  // throws for an unknown filter or parameter
}

ArmRunResult run_arm(const ArmRunConfig& c) {
  c.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  const world::OvalTrack track(c.world.track);
  const control::TransformEquation eq =
      control::TransformEquation::with_gripper(c.world.X_WS, c.world.gripper_length_m);

  // Start: the open gripper hovering above the train's start, jaws across the track — of the
  // two tool orientations that do that (x_T along or against the heading: the jaws are
  // symmetric), the one whose q6 lies nearest the middle of its range, so that following the
  // train does not soon run q6 into a limit (which forces a half turn of the wrist).
  const world::WorldState w0 = world::world_state_at(c.world, track, 0, world::ArmState{});
  const Vec3 p_start = w0.train.X_WTrain.translation() +
                       Vec3(0, 0, c.control.grasp.grasp_height_m + c.control.grasp.safety_height_m);
  control::JointVector seed{};
  std::copy(render::kHoverPoseQ.begin(), render::kHoverPoseQ.end(), seed.begin());
  core::Pose X_WT_start = core::Pose::Identity();
  control::IkChoice start;
  start.status = control::IkStatus::kNoSolutionWithinLimits;
  for (const double turn : {0.0, std::numbers::pi}) {
    const core::Pose X = core::make_pose(
        control::R_WT_down_jaws_across(w0.train.track_point.heading_rad + turn), p_start);
    const control::IkChoice pick = control::ik_for_tool(eq, X, seed);
    if (pick.status != control::IkStatus::kOk) continue;
    const double mid =
        0.5 * (control::kPuma560Joints[5].min_rad + control::kPuma560Joints[5].max_rad);
    if (start.status != control::IkStatus::kOk ||
        std::abs(pick.q[5] - mid) < std::abs(start.q[5] - mid)) {
      start = pick;
      X_WT_start = X;
    }
  }
  if (start.status != control::IkStatus::kOk)
    throw core::Error("arm", "start",
                      "a reachable hover pose above the train's start (IK: " +
                          std::string(control::to_string(start.status)) + ")");
  // Then, of the jaw-across equivalents q6 + kπ, the one with the most room in the direction
  // the jaws will turn: the track runs counter-clockwise, so a train going forwards turns the
  // heading counter-clockwise, which turns q6 down (the tool points down). From mid-range q6
  // reached its limit after 0.7 laps, often in the middle of the first grasp (20 cm/s: q6 at
  // −266° in 7 of 14 failures over seeds 1–30); from the top of its range it lasts 1.4 laps.
  {
    const control::JointLimits& lim = control::kPuma560Joints[5];
    constexpr double kStartMarginRad = 0.1;  // off the limit: the servo's braking room
    const double q6 = start.q[5];
    const double k = w0.train.speed_mps >= 0.0
                         ? std::floor((lim.max_rad - kStartMarginRad - q6) / std::numbers::pi)
                         : std::ceil((lim.min_rad + kStartMarginRad - q6) / std::numbers::pi);
    if (c.start_q6_most_room) {
      start.q[5] = q6 + k * std::numbers::pi;
      // R_WT(q6 + kπ) = R_WT(q6)·Rz(kπ): x_T turns by kπ, the jaws close along the same line.
      X_WT_start.linear() =
          X_WT_start.linear() * Eigen::AngleAxisd(k * std::numbers::pi, Vec3::UnitZ()).matrix();
    }
  }

  control::SharedLink link(c.control.link);
  control::SetpointMailbox mailbox;
  control::SetpointReader reader(link, mailbox);
  control::GraspSchemaPlanner planner(c.control.grasp, X_WT_start);
  control::TrajectoryGeneratorParams tg = c.control.trajectory;
  tg.min_tool_z_m = c.world.table.centre_W.z() + kToolFloorMarginM;  // never into the table
  control::TrajectoryTask task(tg, eq, mailbox, planner, start.q);
  control::JointServo servo(c.control.servo, start.q, 0);
  // Per joint: a half turn of q6 forced by its limit (the jaws follow the train lap after lap)
  // must not slow the other joints: scaling all of them (kScaleAll) made the tool lag and
  // swing 9 cm across during TRACK in --vision model runs, and a finger hit the train.
  control::CommandRateLimiter limiter(start.q, control::RateLimitMode::kPerJoint);
  control::Gripper gripper(c.control.gripper, 0);
  std::mt19937_64 rng(c.seed);
  std::optional<ModelVisionHost> vision;
  if (c.vision == HostVision::kModel) vision.emplace(c, track);

  using core::shortest_text;
  ArmRunResult out;
  ArmSummary& sum = out.summary;
  const Ticks period = c.control.trajectory.period_ticks();
  const Ticks end = core::seconds_to_ticks(c.duration_s);
  std::uint16_t seq = 0;
  std::size_t logged = 0;
  double tc2 = 0, ta2 = 0;
  std::size_t n_track = 0;
  bool was_closed = false;
  bool held = false;  // the jaws closed on the train (check_closure passed)
  double closure_z = 0.0;
  constexpr double kLiftCheckM = 0.05;  // DESIGN §8: lifted when it rose this much
  const double table_z = c.world.table.centre_W.z();
  // Two event streams on integer ticks — vision cycles (1/60 s) and trajectory periods
  // (20 ms) — which meet only every 0.1 s; the servo is integrated up to each event first.
  Ticks next_vision = 0, next_period = 0;
  const Ticks horizon = core::seconds_to_ticks(c.control.trajectory.host_horizon_s);
  double hp2 = 0.0, hc2 = 0.0;
  std::size_t n_hp = 0;
  while (true) {
    const Ticks t = std::min(next_vision, next_period);
    if (t > end) break;
    servo.advance_to(t);
    if (t == next_vision) {
      next_vision += core::kTicksPerCycle;
      std::optional<control::SetpointPacket> packet;
      if (vision) {
        packet = vision->cycle(t, seq);
      } else if (t >= c.latency_cycles * core::kTicksPerCycle) {
        packet = host_packet(c, track, t, seq, rng);
      }
      if (packet) {
        link.send(t, control::encode_packet(*packet));
        ++seq;
        const Ticks target = packet->capture_tick + horizon;
        if (target >= 2 * core::kTicksPerSecond) {
          const core::Pose X =
              world::world_state_at(c.world, track, target, world::ArmState{}).train.X_WTrain;
          const Vec3 e = packet->p_W - X.translation();
          hp2 += e.squaredNorm();
          hc2 += std::pow(e.dot(X.linear().col(1)), 2);
          ++n_hp;
        }
      }
    }
    reader.poll(t);
    if (t == next_period) {
      next_period += period;
      const core::Pose X_WT_actual = eq.X_WT(control::puma560_fk(servo.q()));
      planner.set_measured_tool(X_WT_actual);
      const control::JointCommand& cmd = task.step(t);
      const control::RateLimitedCommand& shaped = limiter.shape(cmd.q, period);
      servo.set_command(shaped.q, shaped.qd_radps);
      const control::GraspSchemaOutput& so = planner.last();
      const bool closing = gripper.state() == control::GripperState::kClosing ||
                           gripper.state() == control::GripperState::kClosed;
      if (so.gripper == control::GripperCommand::kClose && !closing)
        gripper.command_close(t, c.world.train.width_m);
      if (so.gripper == control::GripperCommand::kOpen && closing) gripper.command_open(t);
      gripper.advance_to(t);

      // The row: where the actual tool is against the true grasp point.
      const world::WorldState w = world::world_state_at(c.world, track, t, world::ArmState{});
      const core::Pose& X_WTrain = w.train.X_WTrain;
      const Vec3 grasp = X_WTrain * Vec3(0, 0, c.control.grasp.grasp_height_m);
      const Vec3 d = X_WT_actual.translation() - grasp;
      ArmRow row;
      row.t_s = core::ticks_to_seconds(t);
      row.state = control::to_string(so.state);
      row.train_W = X_WTrain.translation();
      row.predicted_W = cmd.object.p_W;
      row.commanded_tool_W = cmd.X_WT.translation();
      row.actual_tool_W = X_WT_actual.translation();
      row.residual_m = cmd.object.residual_m;
      if (vision && vision->last_measurement()) {
        row.measured = true;
        row.measured_W = *vision->last_measurement();
      }
      row.along_mm = 1e3 * d.dot(X_WTrain.linear().col(0));
      row.cross_mm = 1e3 * d.dot(X_WTrain.linear().col(1));
      row.vertical_mm = 1e3 * d.dot(X_WTrain.linear().col(2));
      row.jaw_error_deg = jaw_error_deg(X_WT_actual, X_WTrain);
      row.cmd_jaw_error_deg = jaw_error_deg(cmd.X_WT, X_WTrain);
      row.jaw_opening_m = gripper.opening_m();
      row.q_actual = servo.q();
      row.q_commanded = cmd.q;
      // TRACK once the arm has settled on the hover (the schema's stable count runs): the
      // approach from the start pose is not tracking.
      if (so.state == control::GraspState::kTrack && so.stable_count > 0) {
        tc2 += row.cross_mm * row.cross_mm;
        ta2 += row.along_mm * row.along_mm;
        sum.track_cross_max_mm = std::max(sum.track_cross_max_mm, std::abs(row.cross_mm));
        ++n_track;
      }
      // Contact (DESIGN §8): a finger touching the train while the jaws are still open knocks
      // it off; the tips must never go below the table.
      if (sum.failure_reason.empty()) {
        if (gripper.state() == control::GripperState::kOpen &&
            fingers_touch_train(X_WT_actual, gripper.opening_m(), X_WTrain, c.world.train)) {
          sum.failure_reason =
              "a finger hit the train before the jaws closed (t = " + shortest_text(row.t_s) +
              " s)";
        } else if (X_WT_actual.translation().z() < table_z) {
          sum.failure_reason = "tool into the table (t = " + shortest_text(row.t_s) + " s)";
        }
      }
      if (held && !sum.lifted && X_WT_actual.translation().z() >= closure_z + kLiftCheckM)
        sum.lifted = true;
      const bool closed_now = gripper.state() == control::GripperState::kClosed;
      if (closed_now && !was_closed && !sum.closed) {
        sum.closed = true;
        closure_z = X_WT_actual.translation().z();
        const ClosureCheck check = check_closure(X_WT_actual, X_WTrain, c.world.train,
                                                 c.control.gripper.open_width_m, table_z);
        if (sum.failure_reason.empty()) {
          if (check.ok)
            held = true;
          else
            sum.failure_reason = check.reason;
        }
        sum.time_of_closure_s = row.t_s;
        sum.closure_cross_mm = row.cross_mm;
        sum.closure_along_mm = row.along_mm;
        sum.closure_vertical_mm = row.vertical_mm;
        sum.closure_jaw_error_deg = row.jaw_error_deg;
      }
      was_closed = closed_now;
      out.rows.push_back(row);
      const auto& log = planner.schema().log();
      for (; logged < log.size(); ++logged) {
        const control::GraspTransition& tr = log[logged];
        out.transitions.push_back({core::ticks_to_seconds(tr.tick), control::to_string(tr.from),
                                   control::to_string(tr.to), tr.reason});
        if (tr.to == control::GraspState::kIntercept && !sum.intercepted) {
          sum.intercepted = true;
          sum.time_to_intercept_s = core::ticks_to_seconds(tr.tick);
        }
        if (tr.to == control::GraspState::kDone) sum.schema_done = true;
      }
    }
  }
  sum.success = sum.failure_reason.empty() && held && sum.lifted;
  if (sum.failure_reason.empty() && !sum.success)
    sum.failure_reason = !sum.intercepted ? "tracking never became stable"
                         : !sum.closed    ? "the jaws never closed"
                                          : "not lifted 0.05 m before the run ended";
  sum.host_prediction_rms_mm = 1e3 * rms(hp2, n_hp);
  sum.host_prediction_cross_rms_mm = 1e3 * rms(hc2, n_hp);
  sum.track_cross_rms_mm = rms(tc2, n_track);
  sum.track_along_rms_mm = rms(ta2, n_track);
  const control::SerialLink& l = link.unsafe_link();
  sum.packets_sent = l.sent();
  sum.packets_dropped = l.dropped();
  sum.packets_corrupted = l.corrupted();
  sum.packets_in_flight = l.in_flight();
  sum.packets_accepted = reader.receiver().accepted();
  sum.packets_rejected =
      reader.receiver().rejected_corrupt() + reader.receiver().rejected_out_of_order();
  sum.ik_failures = task.ik_failures();
  sum.floor_clamps = task.floor_clamps();
  sum.q6_limit_half_turns = task.limit_half_turns();
  sum.q6_requested_half_turns = task.requested_half_turns();
  sum.q6_limit_holds = task.limit_holds();
  for (const control::GraspTransition& tr : planner.schema().log())
    if (tr.from == control::GraspState::kTrack && tr.to == control::GraspState::kTrack)
      ++sum.intercepts_refused;
  sum.servo_clipped = static_cast<std::uint64_t>(servo.clipped_commands());
  sum.rate_limited = static_cast<std::uint64_t>(limiter.limited_commands());
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  sum.sim_over_wall = wall > 0.0 ? c.duration_s / wall : 0.0;
  return out;
}

std::vector<std::filesystem::path> write_arm_run(const ArmRunResult& r,
                                                 const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw core::Error(dir.string(), "--out", "a directory that can be created");
  using core::shortest_text;
  {
    core::AtomicFile f(dir / "arm_timeseries.csv");
    auto& os = f.stream();
    os << "t_s,state,train_x_m,train_y_m,train_z_m,meas_x_m,meas_y_m,meas_z_m,pred_x_m,pred_y_m,"
          "pred_z_m,residual_m,"
          "cmd_x_m,cmd_y_m,cmd_z_m,tool_x_m,tool_y_m,tool_z_m,cross_mm,along_mm,vertical_mm,"
          "jaw_error_deg,jaw_opening_m,q1,q2,q3,q4,q5,q6,cmd_jaw_error_deg,"
          "qc1,qc2,qc3,qc4,qc5,qc6\n";
    for (const ArmRow& row : r.rows) {
      os << shortest_text(row.t_s) << ',' << row.state;
      for (int i = 0; i < 3; ++i) os << ',' << shortest_text(row.train_W[i]);
      for (int i = 0; i < 3; ++i)
        os << ',' << (row.measured ? shortest_text(row.measured_W[i]) : "");
      for (int i = 0; i < 3; ++i) os << ',' << shortest_text(row.predicted_W[i]);
      os << ',' << shortest_text(row.residual_m);
      for (const Vec3* v : {&row.commanded_tool_W, &row.actual_tool_W})
        for (int i = 0; i < 3; ++i) os << ',' << shortest_text((*v)[i]);
      for (const double v :
           {row.cross_mm, row.along_mm, row.vertical_mm, row.jaw_error_deg, row.jaw_opening_m})
        os << ',' << shortest_text(v);
      for (const double q : row.q_actual) os << ',' << shortest_text(q);
      os << ',' << shortest_text(row.cmd_jaw_error_deg);
      for (const double q : row.q_commanded) os << ',' << shortest_text(q);
      os << '\n';
    }
    f.commit();
  }
  {
    core::AtomicFile f(dir / "transitions.csv");
    f.stream() << "t_s,from,to,reason\n";
    for (const auto& tr : r.transitions)
      f.stream() << shortest_text(tr.t_s) << ',' << tr.from << ',' << tr.to << ",\"" << tr.reason
                 << "\"\n";
    f.commit();
  }
  {
    const ArmSummary& s = r.summary;
    nlohmann::ordered_json j;
    j["success"] = s.success;
    j["failure_reason"] = s.failure_reason;
    j["schema_done"] = s.schema_done;
    j["intercepted"] = s.intercepted;
    j["closed"] = s.closed;
    j["lifted"] = s.lifted;
    j["time_to_intercept_s"] = s.time_to_intercept_s;
    j["time_of_closure_s"] = s.time_of_closure_s;
    j["closure_cross_mm"] = s.closure_cross_mm;
    j["closure_along_mm"] = s.closure_along_mm;
    j["closure_vertical_mm"] = s.closure_vertical_mm;
    j["closure_jaw_error_deg"] = s.closure_jaw_error_deg;
    j["host_prediction_rms_mm"] = s.host_prediction_rms_mm;
    j["host_prediction_cross_rms_mm"] = s.host_prediction_cross_rms_mm;
    j["track_cross_rms_mm"] = s.track_cross_rms_mm;
    j["track_cross_max_mm"] = s.track_cross_max_mm;
    j["track_along_rms_mm"] = s.track_along_rms_mm;
    j["packets"] = {{"sent", s.packets_sent},           {"dropped", s.packets_dropped},
                    {"corrupted", s.packets_corrupted}, {"accepted", s.packets_accepted},
                    {"rejected", s.packets_rejected},   {"in_flight_at_end", s.packets_in_flight}};
    j["ik_failures"] = s.ik_failures;
    j["floor_clamps"] = s.floor_clamps;
    j["q6_half_turns"] = {{"at_limit", s.q6_limit_half_turns},
                          {"requested", s.q6_requested_half_turns},
                          {"held_at_limit_periods", s.q6_limit_holds},
                          {"intercepts_refused", s.intercepts_refused}};
    j["servo_clipped_commands"] = s.servo_clipped;
    j["rate_limited_commands"] = s.rate_limited;
    core::AtomicFile f(dir / "summary.json");
    f.stream() << j.dump(2) << '\n';
    f.commit();
  }
  std::vector<std::filesystem::path> pngs;
  for (const char* plot : {"arm_setpoints_xyz", "arm_xy"}) {
    const std::filesystem::path png = dir / (std::string(plot) + ".png");
    if (detail::run_plot(plot, dir, "datafile='arm_timeseries.csv'", png)) pngs.push_back(png);
  }
  return pngs;
}

}  // namespace trackgrasp::sim

// `trackgrasp arm` (arm_run.hpp): host → link → trajectory generator → servos → gripper.
#include "trackgrasp/sim/arm_run.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <random>

#include "loop_view.hpp"
#include "plot_scripts.hpp"
#include "trackgrasp/control/jaw_alignment.hpp"
#include "trackgrasp/control/schema_planner.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/world/arm_geometry.hpp"
#include "trackgrasp/sim/grasp_contact.hpp"
#include "trackgrasp/sim/safety.hpp"
#include "trackgrasp/tracking/triangulation.hpp"
#include "vision_host.hpp"

namespace trackgrasp::sim {
namespace {

using core::Ticks;
using core::Vec3;

// The tips' targets stay this far above the table: the grasp puts them at rail top + 0.03 m
// (0.04 m over the table); 5 mm let the joint-space path between rate-limited commands dip
// the tips under the table when a diverged estimate drove the target to the floor.
constexpr double kToolFloorMarginM = 0.025;
constexpr double kReachFraction = 0.95;  // of the stretched arm: the reach clamp (0.833 m)
// The inner reach clamp: with the tool pointing down at the hover height, joint 3 reaches its
// folded limit 0.34 m from axis 1 (measured); the track's nearest point is 0.43 m out.
constexpr double kMinToolRadiusM = 0.36;

/// SplitMix64: the run's seed mixed into a component's own seed, so that one `seed` varies
/// every random source of a run (vision noise, the link) and components stay independent.
std::uint64_t mix_seed(std::uint64_t component, std::uint64_t run) {
  std::uint64_t z = component + 0x9e3779b97f4a7c15ULL * (run + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// printf into a std::string (error messages with numbers).
template <typename... Args>
std::string format_text(const char* fmt, Args... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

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
  if (c.host_noise_m > 0.0) {
    // Sequenced draws (y, then x: GCC's order of the former Vec3(n(rng), n(rng), 0)):
    // argument evaluation order is unspecified, and clang's differs (vision_host.cpp).
    const double ny = n(rng);
    const double nx = n(rng);
    p.p_W += c.host_noise_m * Vec3(nx, ny, 0.0);
  }
  p.v_W = w.train.speed_mps * Vec3(std::cos(tp.heading_rad), std::sin(tp.heading_rad), 0.0);
  // Heading is the direction of motion: a train backing up moves along −tangent.
  p.heading_rad = w.train.speed_mps >= 0.0 ? tp.heading_rad : tp.heading_rad + std::numbers::pi;
  p.curvature_1pm = w.train.speed_mps >= 0.0 ? tp.curvature_1pm : -tp.curvature_1pm;
  return p;
}

}  // namespace

bool TimeWindow::contains(Ticks t) const {
  const Ticks a = core::seconds_to_ticks(start_s);
  return t >= a && t < a + core::seconds_to_ticks(duration_s);
}

bool FaultParams::any() const {
  return outlier_probability > 0 || frame_drop_probability > 0 || distractor_weight > 0 ||
         !link_bursts.empty() || !stalls.empty();
}

void ArmRunConfig::validate() const {
  control.validate();
  if (!(duration_s > 0.0 && duration_s <= 3600.0))
    throw core::Error("arm", "duration_s", "a duration in (0, 3600] s");
  if (latency_cycles < 0 || latency_cycles > 600)
    throw core::Error("arm", "latency_cycles", "0 to 600 vision cycles");
  if (!(host_noise_m >= 0.0 && host_noise_m <= 0.1))
    throw core::Error("arm", "host_noise_m", "a noise σ in [0, 0.1] m");
  if (!(gate_m >= 0.0 && gate_m <= 10.0))
    throw core::Error("arm", "gate_m", "a gate in [0, 10] m (0: none)");
  if (warmup_measurements < 1 || warmup_measurements > 6000)
    throw core::Error("arm", "warmup_measurements", "an integer in [1, 6000]");
  if (!(arm_coast_m >= 0.0 && arm_coast_m <= 10.0))
    throw core::Error("arm", "arm_coast_m", "a distance in [0, 10] m (0: none)");
  if (start_tool_W && !start_tool_W->allFinite())
    throw core::Error("arm", "start_tool_W", "a finite point [x, y, z] in W");
  if (!(pixel_noise_px >= 0.0 && pixel_noise_px <= 50.0))
    throw core::Error("arm", "pixel_noise_px", "a noise σ in [0, 50] px");
  tracking::make_filter(filter, filter_params);  // throws for an unknown filter or parameter
  const auto window = [](const TimeWindow& w, const std::string& key) {
    if (!(std::isfinite(w.start_s) && w.start_s >= 0.0))
      throw core::Error("arm", key + ".start_s", "a start time ≥ 0 s");
    if (!(w.duration_s > 0.0 && w.duration_s <= 3600.0))
      throw core::Error("arm", key + ".duration_s", "a duration in (0, 3600] s");
  };
  const auto fraction = [](double v, const std::string& key) {
    if (!(v >= 0.0 && v <= 1.0)) throw core::Error("arm", key, "a probability in [0, 1]");
  };
  fraction(faults.outlier_probability, "faults.outlier_probability");
  fraction(faults.frame_drop_probability, "faults.frame_drop_probability");
  fraction(faults.distractor_weight, "faults.distractor.weight");
  if (faults.distractor_weight > 0.0) window(faults.distractor, "faults.distractor");
  if (!(faults.distractor_radius_m > 0.0 && faults.distractor_radius_m < 10.0))
    throw core::Error("arm", "faults.distractor.radius_m", "a radius in (0, 10) m");
  if (!(std::isfinite(faults.distractor_speed_mps) && std::abs(faults.distractor_speed_mps) < 10))
    throw core::Error("arm", "faults.distractor.speed_mps", "a speed below 10 m/s");
  for (std::size_t i = 0; i < faults.link_bursts.size(); ++i) {
    const LinkBurst& b = faults.link_bursts[i];
    const std::string key = "faults.link_bursts[" + std::to_string(i) + "]";
    window({b.start_s, b.duration_s}, key);
    fraction(b.drop_probability, key + ".drop_probability");
    fraction(b.corrupt_probability, key + ".corrupt_probability");
    if (!(b.extra_latency_s >= 0.0 && b.extra_latency_s <= 10.0))
      throw core::Error("arm", key + ".extra_latency_s", "a delay in [0, 10] s");
  }
  for (std::size_t i = 0; i < faults.stalls.size(); ++i)
    window(faults.stalls[i], "faults.stalls[" + std::to_string(i) + "]");
  for (std::size_t i = 0; i < dropouts.size(); ++i) {
    const Dropout& d = dropouts[i];
    const std::string key = "dropouts[" + std::to_string(i) + "]";
    if (!(std::isfinite(d.start_s) && d.start_s >= 0.0))
      throw core::Error("arm", key + ".start_s", "a start time ≥ 0 s");
    if (!(d.duration_s > 0.0 && d.duration_s <= 3600.0))
      throw core::Error("arm", key + ".duration_s", "a duration in (0, 3600] s");
    if (d.camera < -1 || d.camera > 1)
      throw core::Error("arm", key + ".camera", "0, 1 or both (−1)");
  }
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
  const Vec3 p_start =
      c.start_tool_W
          ? *c.start_tool_W
          : w0.train.X_WTrain.translation() +
                Vec3(0, 0, c.control.grasp.grasp_height_m + c.control.grasp.safety_height_m);
  control::JointVector seed{};
  std::copy(world::kHoverPoseQ.begin(), world::kHoverPoseQ.end(), seed.begin());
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
    throw core::Error(
        "arm", "start",
        std::string(c.start_tool_W ? "a reachable start pose at start_tool_W"
                                   : "a reachable hover pose above the train's start") +
            " (IK: " + std::string(control::to_string(start.status)) + ")");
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

  control::SerialLinkParams link_params = c.control.link;
  link_params.seed = mix_seed(link_params.seed, c.seed);
  control::SharedLink link(link_params);
  control::SetpointMailbox mailbox;
  control::SetpointReader reader(link, mailbox);
  control::GraspSchemaPlanner planner(c.control.grasp, X_WT_start);
  control::TrajectoryGeneratorParams tg = c.control.trajectory;
  tg.min_tool_z_m = c.world.table.centre_W.z() + kToolFloorMarginM;  // never into the table
  // Targets stay over the table (the safety box, safety.hpp, is the table grown by 0.1 m).
  tg.min_tool_x_m = c.world.table.centre_W.x() - 0.5 * c.world.table.size_x_m;
  tg.max_tool_x_m = c.world.table.centre_W.x() + 0.5 * c.world.table.size_x_m;
  tg.min_tool_y_m = c.world.table.centre_W.y() - 0.5 * c.world.table.size_y_m;
  tg.max_tool_y_m = c.world.table.centre_W.y() + 0.5 * c.world.table.size_y_m;
  // ... and inside the arm's reach, away from the stretched elbow (the tool points down, so
  // the wrist centre is right above it: the stretched arm plus the shoulder offset d3).
  tg.max_tool_radius_m = kReachFraction * std::hypot(control::puma560_stretched_reach_m(),
                                                     control::kPuma560ShoulderOffsetM);
  tg.min_tool_radius_m = kMinToolRadiusM;
  if (c.start_tool_W) {  // a start outside the targets' workspace would be clamped, i.e. moved
    Vec3 p = *c.start_tool_W;
    if (control::clamp_to_workspace(tg, c.world.X_WS.translation().head<2>(), p) ||
        p.z() < tg.min_tool_z_m)
      throw core::Error(
          "arm", "start_tool_W",
          format_text("a point of the tool's workspace: over the table (x %.3g..%.3g, y %.3g..%.3g "
                      "m), z >= %.3g m, %.3g..%.3g m from axis 1",
                      tg.min_tool_x_m, tg.max_tool_x_m, tg.min_tool_y_m, tg.max_tool_y_m,
                      tg.min_tool_z_m, tg.min_tool_radius_m, tg.max_tool_radius_m));
  }
  control::TrajectoryTask task(tg, eq, mailbox, planner, start.q);
  control::JointServo servo(c.control.servo, start.q, 0);
  // Per joint: a half turn of q6 forced by its limit (the jaws follow the train lap after lap)
  // must not slow the other joints: scaling all of them (kScaleAll) made the tool lag and
  // swing 9 cm across during TRACK in --vision model runs, and a finger hit the train.
  control::CommandRateLimiter limiter(start.q, control::RateLimitMode::kScaleArmClampRoll);
  control::Gripper gripper(c.control.gripper, 0);
  SafetyMonitor safety(c.world, eq);
  std::mt19937_64 rng(c.seed);
  std::mt19937_64 fault_rng(mix_seed(0xfa017, c.seed));        // link bursts (own stream)
  std::deque<std::pair<Ticks, control::PacketBytes>> delayed;  // FIFO: delays are per burst
  std::optional<detail::VisionHost> vision;
  if (c.vision != HostVision::kPerfect) vision.emplace(c, track);
  const core::StereoRig rig = c.rig ? *c.rig : render::default_rig(c.world);
  std::optional<detail::LoopView> view;
  if (!c.video_path.empty() || c.view) view.emplace(c, track, rig);
  // The arm as the world sees it (cameras, contact) is needed only where something draws it.
  const bool need_arm_state = view.has_value() || c.vision == HostVision::kRender;

  using core::shortest_text;
  ArmRunResult out;
  ArmSummary& sum = out.summary;
  const Ticks period = c.control.trajectory.period_ticks();
  const Ticks end = core::seconds_to_ticks(c.duration_s);
  out.rows.reserve(static_cast<std::size_t>(end / core::kTicksPerCycle) + 1);
  std::uint16_t seq = 0;
  std::size_t logged = 0;
  double tc2 = 0, ta2 = 0, t32 = 0;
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
  double hp2 = 0.0, hc2 = 0.0, hh2 = 0.0;
  std::size_t n_hp = 0;
  const auto train_at = [&](Ticks tick) {
    return world::world_state_at(c.world, track, tick, world::ArmState{}).train.X_WTrain;
  };
  control::JointCommand last_cmd;  // held between trajectory periods (for the rows)
  last_cmd.q = start.q;
  last_cmd.X_WT = X_WT_start;
  while (true) {
    const Ticks t = std::min(next_vision, next_period);
    if (t > end) break;
    const bool vision_tick = t == next_vision;
    // The servo step by step up to t, each step's state checked against the invariants.
    while (servo.now() + servo.step_ticks() <= t) {
      servo.advance_to(servo.now() + servo.step_ticks());
      safety.check(servo.now(), servo.q(), servo.qd(), servo.qdd());
    }
    const core::Pose X_WT_actual = eq.X_WT(control::puma560_fk(servo.q()));
    const core::Pose X_WTrain = train_at(t);
    world::WorldState now;
    // This cycle's packet's heading against the train's axis at the instant it is for, as an
    // axis (mod π: what the jaws need); for the row and the RMS.
    std::optional<double> packet_heading_error_rad;
    if (vision_tick) {
      next_vision += core::kTicksPerCycle;
      if (need_arm_state) {
        const world::ArmState arm =
            world::arm_state_from_links(c.world.X_WS, control::puma560_link_poses(servo.q()),
                                        c.world.gripper_length_m, servo.q(), gripper.opening_m());
        now = world::world_state_at(c.world, track, t, arm);
      } else {
        now.train.X_WTrain = X_WTrain;
        now.arm.X_WT = X_WT_actual;  // the host's arm-proximity coast needs the tool alone
      }
      std::optional<control::SetpointPacket> packet;
      if (vision) {
        packet = vision->cycle(t, now, seq);
      } else if (t >= c.latency_cycles * core::kTicksPerCycle) {
        packet = host_packet(c, track, t, seq, rng);
      }
      if (packet) {
        control::PacketBytes bytes = control::encode_packet(*packet);
        const LinkBurst* burst = nullptr;
        for (const LinkBurst& lb : c.faults.link_bursts)
          if (TimeWindow{lb.start_s, lb.duration_s}.contains(t)) burst = &lb;
        std::uniform_real_distribution<double> u(0.0, 1.0);
        if (burst && u(fault_rng) < burst->drop_probability) {
          ++sum.burst_dropped;  // lost on the line
        } else {
          if (burst && u(fault_rng) < burst->corrupt_probability) {
            bytes[static_cast<std::size_t>(u(fault_rng) * (bytes.size() - 1))] ^= 0x5a;
            ++sum.burst_corrupted;
          }
          const Ticks delay = burst ? core::seconds_to_ticks(burst->extra_latency_s) : 0;
          if (delay > 0)
            delayed.push_back({t + delay, bytes});
          else
            link.send(t, bytes);
        }
        ++seq;
        const Ticks target = packet->capture_tick + horizon;
        const core::Pose X = train_at(target);
        const double psi = std::atan2(X.linear()(1, 0), X.linear()(0, 0));
        packet_heading_error_rad = std::remainder(packet->heading_rad - psi, std::numbers::pi);
        if (target >= 2 * core::kTicksPerSecond) {
          const Vec3 e = packet->p_W - X.translation();
          hp2 += e.squaredNorm();
          hc2 += std::pow(e.dot(X.linear().col(1)), 2);
          hh2 += std::pow(*packet_heading_error_rad, 2);
          ++n_hp;
        }
      }
    }
    // Packets held back by a delay burst go on the line when their delay is over.
    while (!delayed.empty() && delayed.front().first <= t) {
      link.send(delayed.front().first, delayed.front().second);
      delayed.pop_front();
    }
    bool stalled = false;  // a stalled reader: the packets wait on the line
    for (const TimeWindow& w : c.faults.stalls) stalled = stalled || w.contains(t);
    if (!stalled) reader.poll(t);
    if (t == next_period) {
      next_period += period;
      planner.set_measured_tool(X_WT_actual);
      last_cmd = task.step(t);
      const control::RateLimitedCommand& shaped = limiter.shape(last_cmd.q, period);
      servo.set_command(shaped.q, shaped.qd_radps);
      const control::GraspSchemaOutput& so = planner.last();
      const bool closing = gripper.state() == control::GripperState::kClosing ||
                           gripper.state() == control::GripperState::kClosed;
      if (so.gripper == control::GripperCommand::kClose && !closing)
        gripper.command_close(t, c.world.train.width_m);
      if (so.gripper == control::GripperCommand::kOpen && closing) gripper.command_open(t);
    }
    gripper.advance_to(t);

    // Where the actual tool is against the true grasp point.
    const Vec3 grasp = X_WTrain * Vec3(0, 0, c.control.grasp.grasp_height_m);
    const Vec3 d = X_WT_actual.translation() - grasp;
    const double along_mm = 1e3 * d.dot(X_WTrain.linear().col(0));
    const double cross_mm = 1e3 * d.dot(X_WTrain.linear().col(1));
    const double vertical_mm = 1e3 * d.dot(X_WTrain.linear().col(2));
    const double t_s = core::ticks_to_seconds(t);
    // Contact (DESIGN §8), at every event: a finger touching the train while the jaws are
    // still open knocks it off; the tips must never go below the table.
    if (sum.failure_reason.empty()) {
      if (gripper.state() == control::GripperState::kOpen &&
          fingers_touch_train(X_WT_actual, gripper.opening_m(), X_WTrain, c.world.train)) {
        sum.failure_reason =
            "a finger hit the train before the jaws closed (t = " + shortest_text(t_s) + " s)";
      } else if (X_WT_actual.translation().z() < table_z) {
        sum.failure_reason = "tool into the table (t = " + shortest_text(t_s) + " s)";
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
      sum.time_of_closure_s = t_s;
      sum.closure_cross_mm = cross_mm;
      sum.closure_along_mm = along_mm;
      sum.closure_vertical_mm = vertical_mm;
      sum.closure_3d_mm = 1e3 * d.norm();
      sum.closure_jaw_error_deg = jaw_error_deg(X_WT_actual, X_WTrain);
    }
    was_closed = closed_now;

    const control::GraspSchemaOutput& so = planner.last();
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
    if (!vision_tick) continue;

    // The row of this vision cycle (reads state only).
    ArmRow row;
    row.t_s = t_s;
    row.state = control::to_string(so.state);
    row.train_W = X_WTrain.translation();
    row.predicted_W = last_cmd.object.p_W;
    row.commanded_tool_W = last_cmd.X_WT.translation();
    row.actual_tool_W = X_WT_actual.translation();
    row.residual_m = last_cmd.object.residual_m;
    if (vision && vision->last().readout) {
      const detail::HostCycleLog& h = vision->last();
      row.capture_t_s = core::ticks_to_seconds(h.capture_tick);
      for (int i = 0; i < 2; ++i)
        if (h.uv[static_cast<std::size_t>(i)]) {
          row.uv_px[static_cast<std::size_t>(2 * i)] = h.uv[static_cast<std::size_t>(i)]->x();
          row.uv_px[static_cast<std::size_t>(2 * i + 1)] = h.uv[static_cast<std::size_t>(i)]->y();
        }
      row.truth_at_capture_W = train_at(h.capture_tick).translation();
      if (h.measurement_W) {
        row.measured = true;
        row.measured_W = *h.measurement_W;
      }
      row.estimate_valid = h.estimate_valid;
      row.estimate_W = h.estimate_p_W;
      row.estimate_v_W = h.estimate_v_W;
      row.sent = h.sent;
      row.host_prediction_W = h.predicted_W;
      row.ray_gap_m = h.ray_gap_m;
      row.host_dropped = h.dropped;
      row.bias_valid = h.bias_valid;
      row.bias_W = h.bias_W;
      if (h.sent && packet_heading_error_rad)
        row.host_heading_error_deg = *packet_heading_error_rad * 180.0 / std::numbers::pi;
    }
    row.along_mm = along_mm;
    row.cross_mm = cross_mm;
    row.vertical_mm = vertical_mm;
    row.jaw_error_deg = jaw_error_deg(X_WT_actual, X_WTrain);
    row.cmd_jaw_error_deg = jaw_error_deg(last_cmd.X_WT, X_WTrain);
    row.jaw_opening_m = gripper.opening_m();
    row.q_actual = servo.q();
    row.q_commanded = last_cmd.q;
    // TRACK once the arm has settled on the hover (the schema's stable count runs): the
    // approach from the start pose is not tracking.
    if (so.state == control::GraspState::kTrack && so.stable_count > 0) {
      tc2 += cross_mm * cross_mm;
      ta2 += along_mm * along_mm;
      // 3-D against the hover point (the grasp point + the safety height) TRACK aims at.
      const double d3 =
          std::hypot(cross_mm, along_mm, vertical_mm - 1e3 * c.control.grasp.safety_height_m);
      t32 += d3 * d3;
      sum.track_cross_max_mm = std::max(sum.track_cross_max_mm, std::abs(cross_mm));
      sum.track_along_max_mm = std::max(sum.track_along_max_mm, std::abs(along_mm));
      sum.track_3d_max_mm = std::max(sum.track_3d_max_mm, d3);
      ++n_track;
    }
    if (view) {
      std::array<core::ConstImageView<std::uint8_t>, 2> frames;
      const RenderCentroidSource* src = vision ? vision->render_source() : nullptr;
      if (src) frames = {src->frame(0), src->frame(1)};
      view->cycle(t, now, vision ? &vision->last() : nullptr, row.state, row.commanded_tool_W,
                  src ? &frames : nullptr);
    }
    out.rows.push_back(std::move(row));
  }
  if (view) view->finish();
  sum.success = sum.failure_reason.empty() && held && sum.lifted;
  if (sum.failure_reason.empty() && !sum.success)
    sum.failure_reason = !sum.intercepted ? "tracking never became stable"
                         : !sum.closed    ? "the jaws never closed"
                                          : "not lifted 0.05 m before the run ended";
  sum.host_prediction_rms_mm = 1e3 * rms(hp2, n_hp);
  sum.host_prediction_cross_rms_mm = 1e3 * rms(hc2, n_hp);
  sum.host_heading_rms_deg = rms(hh2, n_hp) * 180.0 / std::numbers::pi;
  sum.track_cross_rms_mm = rms(tc2, n_track);
  sum.track_along_rms_mm = rms(ta2, n_track);
  sum.track_3d_rms_mm = rms(t32, n_track);
  sum.safety = safety.counts();
  if (vision) {
    sum.outliers = vision->outliers();
    sum.frames_dropped = vision->frames_dropped();
    sum.measurements_gated = vision->gated();
    sum.ray_gap_rejected = vision->ray_gap_rejected();
    sum.arm_coasted = vision->arm_coasted();
    sum.bias_corrected = vision->bias_corrected();
    sum.packets_below_table = vision->packets_below_table();
    sum.distractor_cycles = vision->distractor_cycles();
    if (vision->render_source()) sum.dumped_cycles = vision->render_source()->dumped_cycles();
    sum.reacquisitions = vision->reacquisitions();
  }
  const control::SerialLink& l = link.unsafe_link();
  sum.packets_sent = l.sent();
  sum.packets_dropped = l.dropped();
  sum.packets_corrupted = l.corrupted();
  sum.packets_in_flight = l.in_flight() + delayed.size();
  sum.packets_accepted = reader.receiver().accepted();
  sum.packets_lost =
      l.sent() + delayed.size() + sum.burst_dropped - sum.packets_accepted - sum.packets_in_flight;
  sum.packets_rejected =
      reader.receiver().rejected_corrupt() + reader.receiver().rejected_out_of_order();
  sum.ik_failures = task.ik_failures();
  sum.ik_branch_refusals = task.branch_refusals();
  sum.floor_clamps = task.floor_clamps();
  sum.workspace_clamps = task.workspace_clamps();
  sum.shaped_workspace_clamps = task.shaped_workspace_clamps();
  sum.joint_scaled_steps = task.joint_scaled_steps();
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
    core::AtomicFile f(dir / "timeseries.csv");
    auto& os = f.stream();
    os << "t_s,state,train_x_m,train_y_m,train_z_m,capture_t_s,u0_px,v0_px,u1_px,v1_px,"
          "meas_x_m,meas_y_m,meas_z_m,truth_capture_x_m,truth_capture_y_m,truth_capture_z_m,"
          "est_x_m,est_y_m,est_z_m,est_vx_mps,est_vy_mps,est_vz_mps,"
          "host_pred_x_m,host_pred_y_m,host_pred_z_m,tg_pred_x_m,tg_pred_y_m,tg_pred_z_m,"
          "residual_m,cmd_x_m,cmd_y_m,cmd_z_m,tool_x_m,tool_y_m,tool_z_m,cross_mm,along_mm,"
          "vertical_mm,jaw_error_deg,jaw_opening_m,q1,q2,q3,q4,q5,q6,"
          "meas_step_m,est_step_m,true_step_m,cmd_jaw_error_deg,qc1,qc2,qc3,qc4,qc5,qc6,"
          "host_heading_error_deg,ray_gap_mm,host_dropped,bias_x_mm,bias_y_mm,bias_z_mm\n";
    const auto vec = [&](bool valid, const Vec3& v) {
      for (int i = 0; i < 3; ++i) os << ',' << (valid ? shortest_text(v[i]) : "");
    };
    const ArmRow* prev = nullptr;  // the previous row with a readout (for the steps)
    for (const ArmRow& row : r.rows) {
      const bool readout = row.capture_t_s >= 0.0;
      os << shortest_text(row.t_s) << ',' << row.state;
      vec(true, row.train_W);
      os << ',' << (readout ? shortest_text(row.capture_t_s) : "");
      for (const double uv : row.uv_px) os << ',' << (uv >= 0.0 ? shortest_text(uv) : "");
      vec(row.measured, row.measured_W);
      vec(readout, row.truth_at_capture_W);
      vec(row.estimate_valid, row.estimate_W);
      vec(row.estimate_valid, row.estimate_v_W);
      vec(row.sent, row.host_prediction_W);
      vec(true, row.predicted_W);
      os << ',' << shortest_text(row.residual_m);
      vec(true, row.commanded_tool_W);
      vec(true, row.actual_tool_W);
      for (const double v :
           {row.cross_mm, row.along_mm, row.vertical_mm, row.jaw_error_deg, row.jaw_opening_m})
        os << ',' << shortest_text(v);
      for (const double q : row.q_actual) os << ',' << shortest_text(q);
      // Fig. 13: the XY chord between consecutive measurements, the filter's speed × one cycle,
      // the true chord — all per vision cycle at the capture instant.
      const bool step = readout && prev != nullptr;
      os << ','
         << (step && row.measured && prev->measured
                 ? shortest_text((row.measured_W - prev->measured_W).head<2>().norm())
                 : "");
      os << ','
         << (row.estimate_valid ? shortest_text(row.estimate_v_W.head<2>().norm() *
                                                core::ticks_to_seconds(core::kTicksPerCycle))
                                : "");
      os << ','
         << (step ? shortest_text(
                        (row.truth_at_capture_W - prev->truth_at_capture_W).head<2>().norm())
                  : "");
      os << ',' << shortest_text(row.cmd_jaw_error_deg);
      for (const double q : row.q_commanded) os << ',' << shortest_text(q);
      os << ',' << (row.sent ? shortest_text(row.host_heading_error_deg) : "");
      os << ',' << (row.ray_gap_m >= 0.0 ? shortest_text(1e3 * row.ray_gap_m) : "");
      os << ',' << row.host_dropped;
      vec(row.bias_valid, 1e3 * row.bias_W);
      os << '\n';
      if (readout) prev = &row;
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
    j["host_heading_rms_deg"] = s.host_heading_rms_deg;
    j["closure_3d_mm"] = s.closure_3d_mm;
    j["time_to_stable_tracking_s"] = s.time_to_intercept_s;
    j["track"] = {{"cross_rms_mm", s.track_cross_rms_mm}, {"cross_max_mm", s.track_cross_max_mm},
                  {"along_rms_mm", s.track_along_rms_mm}, {"along_max_mm", s.track_along_max_mm},
                  {"3d_rms_mm", s.track_3d_rms_mm},       {"3d_max_mm", s.track_3d_max_mm}};
    j["packets_lost"] = s.packets_lost;
    j["faults"] = {{"burst_dropped", s.burst_dropped},
                   {"burst_corrupted", s.burst_corrupted},
                   {"outliers", s.outliers},
                   {"frames_dropped", s.frames_dropped},
                   {"distractor_cycles", s.distractor_cycles}};
    j["host"] = {{"measurements_gated", s.measurements_gated},
                 {"ray_gap_rejected", s.ray_gap_rejected},
                 {"arm_coasted", s.arm_coasted},
                 {"bias_corrected", s.bias_corrected},
                 {"packets_below_table", s.packets_below_table},
                 {"reacquisitions", s.reacquisitions}};
    j["packets"] = {{"sent", s.packets_sent},           {"dropped", s.packets_dropped},
                    {"corrupted", s.packets_corrupted}, {"accepted", s.packets_accepted},
                    {"rejected", s.packets_rejected},   {"in_flight_at_end", s.packets_in_flight}};
    j["safety"] = {{"servo_steps_checked", s.safety.steps_checked},
                   {"violations", s.safety.violations()},
                   {"joint_limit", s.safety.joint_limit},
                   {"speed_limit", s.safety.speed_limit},
                   {"accel_limit", s.safety.accel_limit},
                   {"tool_below_table", s.safety.tool_below_table},
                   {"outside_workspace", s.safety.outside_workspace},
                   {"first", s.safety.first}};
    j["ik_failures"] = s.ik_failures;
    j["ik_branch_refusals"] = s.ik_branch_refusals;
    j["floor_clamps"] = s.floor_clamps;
    j["workspace_clamps"] = s.workspace_clamps;
    j["shaped_workspace_clamps"] = s.shaped_workspace_clamps;
    j["joint_scaled_steps"] = s.joint_scaled_steps;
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
  const std::pair<const char*, const char*> plots[] = {{"loop_arc_length", "arc_length.png"},
                                                       {"setpoints_xyz", "setpoints_xyz.png"},
                                                       {"track_xy", "track_xy.png"}};
  for (const auto& [script, name] : plots) {
    const std::filesystem::path png = dir / name;
    if (detail::run_plot(script, dir, "datafile='timeseries.csv'", png)) pngs.push_back(png);
  }
  return pngs;
}

std::string run_report(const ArmRunResult& r, double duration_s) {
  const ArmSummary& s = r.summary;
  std::string o;
  char line[512];
  const auto add = [&](auto... args) {
    std::snprintf(line, sizeof line, args...);
    o += line;
  };
  add("%.1f s simulated (%.0fx real time), %zu vision cycles, %zu transitions\n", duration_s,
      s.sim_over_wall, r.rows.size(), r.transitions.size());
  for (const auto& tr : r.transitions)
    add("  %7.3f s  %-9s -> %-9s  %s\n", tr.t_s, tr.from.c_str(), tr.to.c_str(), tr.reason.c_str());
  add("host predictions (capture + horizon): RMS %.2f mm, cross-track %.2f mm\n",
      s.host_prediction_rms_mm, s.host_prediction_cross_rms_mm);
  add("TRACK: cross-track RMS %.2f mm (max %.2f), along-track RMS %.2f mm, 3-D RMS %.2f mm\n",
      s.track_cross_rms_mm, s.track_cross_max_mm, s.track_along_rms_mm, s.track_3d_rms_mm);
  if (s.closed)
    add("closure at %.3f s: cross %.2f mm, along %.2f mm, vertical %.2f mm, jaws %.2f deg\n",
        s.time_of_closure_s, s.closure_cross_mm, s.closure_along_mm, s.closure_vertical_mm,
        s.closure_jaw_error_deg);
  add("%s%s\n", s.success ? "SUCCESS: grasped and lifted" : "FAILURE: ",
      s.success ? "" : s.failure_reason.c_str());
  add("%s; packets sent %llu, dropped %llu, corrupted %llu, rejected %llu\n",
      s.schema_done ? "schema done" : (s.closed ? "jaws closed" : "no closure"),
      static_cast<unsigned long long>(s.packets_sent),
      static_cast<unsigned long long>(s.packets_dropped),
      static_cast<unsigned long long>(s.packets_corrupted),
      static_cast<unsigned long long>(s.packets_rejected));
  return o;
}

}  // namespace trackgrasp::sim

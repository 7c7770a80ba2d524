// The trajectory generator's two tasks and its threaded mode (trajectory_generator.hpp).
#include "trackgrasp/control/trajectory_generator.hpp"

#include <pthread.h>
#include <sched.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "trackgrasp/control/jaw_alignment.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {
constexpr double kPi = std::numbers::pi;
// The largest move of a joint 1–3 one period may command, in seconds of its top speed (step():
// a shaped step needs at most 0.016 s).
constexpr double kMaxBranchStepS = 0.1;
// How far outside the targets' box or reach ring the shaped point may be before it is clamped
// back, metres: its braking holds it to a fraction of a millimetre (tool_shaper_test); 1 mm
// beyond the reach ring (95 % of the stretched arm) is as far from the singular elbow.
constexpr double kShapedSideToleranceM = 1e-3;

// ToolJointMap at the joints q: the wrist centre's Jacobian in W over joints 1–3 by forward
// differences (three FK calls), inverted with a little damping (λ = 1e-4 m/rad) so that a
// singular arm gives huge but finite joint rates (the shaped motion then all but stops in that
// direction) rather than NaN.
ToolJointMap joint_map(const TransformEquation& eq, const JointVector& q, double fraction) {
  constexpr double kStep = 1e-7, kDamping = 1e-4;
  const core::Mat3& R_WS = eq.X_WS().linear();
  const core::Vec3 p0 = puma560_fk(q).translation();
  core::Mat3 J;
  for (int i = 0; i < 3; ++i) {
    JointVector dq = q;
    dq[static_cast<std::size_t>(i)] += kStep;
    J.col(i) = R_WS * (puma560_fk(dq).translation() - p0) / kStep;
  }
  ToolJointMap m;
  m.dq_dx =
      (J.transpose() * J + kDamping * kDamping * core::Mat3::Identity()).inverse() * J.transpose();
  for (int i = 0; i < 3; ++i) {
    m.speed_max_radps(i) = fraction * kPuma560Joints[static_cast<std::size_t>(i)].max_speed_radps;
    m.accel_max_radps2(i) = fraction * kPuma560Joints[static_cast<std::size_t>(i)].max_accel_radps2;
  }
  return m;
}

// The wrist's room at the last command's q6 (WristRoom), with z_up the tool's z axis · z_W.
WristRoom wrist_room_at(double q6, double z_up) {
  const JointLimits& q6_lim = kPuma560Joints[5];
  WristRoom room;
  room.valid = std::abs(z_up) >= 0.5;
  room.q6_rad = q6;
  const double below = std::max(0.0, q6 - q6_lim.min_rad);
  const double above = std::max(0.0, q6_lim.max_rad - q6);
  room.heading_ccw_rad = z_up < 0.0 ? below : above;
  room.heading_cw_rad = z_up < 0.0 ? above : below;
  return room;
}

// The jaws' q6 for a solved pose (step()): what the command and the counters become.
struct JawChoice {
  bool ok = false;               // jaw_q6_from_tool found one; else q6 stays the IK's
  double q6_rad = 0.0;           // the command
  double turned_rad = 0.0;       // the equivalent taken, before any clamp: k·π from the IK's
  int requested_half_turns = 0;  // the planner's half turns that fit
  bool limit_hold = false, limit_half_turn = false;
};

JawChoice choose_jaws(const core::Mat3& R, double ik_q6, double previous_q6, const WristRoom& room,
                      double z_up, const JawPolicy& policy) {
  const JointLimits& q6_lim = kPuma560Joints[5];
  JawChoice out;
  // The parallel jaws are symmetric under a half turn about z_T: of q6 and q6 ± π, take the
  // one nearest the current command inside the limits (the IK only knows q6 ± 2π), so the
  // wrist never spins half a turn to reach a pose the gripper already has.
  // Half turns the planner asks for (to give the heading room before a grasp) move the
  // reference by π away from the limit the heading runs towards, as many as fit: two where
  // they fit (q6's 532° hold two and a half turn more), so that the room then lasts a lap.
  double reference = previous_q6;
  if (policy.half_turn_for_heading != 0 && room.valid) {
    const double flip = (z_up < 0.0 ? 1.0 : -1.0) * policy.half_turn_for_heading * kPi;
    while (reference + flip >= q6_lim.min_rad && reference + flip <= q6_lim.max_rad) {
      reference += flip;
      ++out.requested_half_turns;
    }
  }
  const JawAlignment jaw = jaw_q6_from_tool(std::atan2(R(1, 0), R(0, 0)), R, ik_q6, reference);
  if (jaw.status != JawAlignStatus::kOk) return out;
  out.ok = true;
  out.q6_rad = jaw.q6_rad;
  out.turned_rad = jaw.q6_rad;
  if (jaw.limit_forced && !policy.allow_limit_half_turn) {
    // No half turn now (the fingers are around the train): the nearest equivalent, held at
    // the limit; the jaws lag the heading rather than swing through it.
    out.turned_rad = jaw.q6_rad + std::round((reference - jaw.q6_rad) / kPi) * kPi;
    out.q6_rad = std::clamp(out.turned_rad, q6_lim.min_rad, q6_lim.max_rad);
    out.limit_hold = true;
  } else if (jaw.limit_forced) {
    out.limit_half_turn = true;
  }
  return out;
}
}  // namespace

void TrajectoryGeneratorParams::validate() const {
  const double ms = period_s * 1000.0;
  if (!(ms >= 5.0 && ms <= 100.0) || std::abs(ms - std::round(ms)) > 1e-9)
    throw core::Error("trajectory", "period_s", "a whole number of milliseconds in [5, 100] ms");
  if (!(host_horizon_s >= 0.0 && host_horizon_s <= 5.0))
    throw core::Error("trajectory", "host_horizon_s", "a horizon in [0, 5] s");
  if (!(abg_theta > 0.0 && abg_theta < 1.0))
    throw core::Error("trajectory", "abg_theta", "a fading-memory parameter in (0, 1)");
  if (!(max_extrapolation_s > 0.0 && max_extrapolation_s <= 10.0))
    throw core::Error("trajectory", "max_extrapolation_s", "a time in (0, 10] s");
  if (!(heading_alpha > 0.0 && heading_alpha <= 1.0))
    throw core::Error("trajectory", "heading_alpha", "a smoothing gain in (0, 1]");
  if (!std::isfinite(min_tool_z_m))
    throw core::Error("trajectory", "min_tool_z_m", "a finite height in metres");
  if (!(max_tool_z_m > min_tool_z_m))
    throw core::Error("trajectory", "max_tool_z_m", "a height above min_tool_z_m in metres");
  if (!(min_tool_x_m < max_tool_x_m) || !(min_tool_y_m < max_tool_y_m))
    throw core::Error("trajectory", "min_tool_x_m", "a workspace box with min < max in x and y");
  if (!(max_tool_radius_m > 0.0))
    throw core::Error("trajectory", "max_tool_radius_m", "a reach radius > 0 m");
  if (!(min_tool_radius_m >= 0.0 && min_tool_radius_m < max_tool_radius_m))
    throw core::Error("trajectory", "min_tool_radius_m", "a radius in [0, max_tool_radius_m) m");
  tool.validate();
}

core::Ticks TrajectoryGeneratorParams::period_ticks() const {
  return core::seconds_to_ticks(period_s);
}

// --- mailbox, link, reader ---

void SetpointMailbox::post(const SetpointPacket& p) {
  std::lock_guard lock(mutex_);
  latest_ = p;
  fresh_ = true;
  ++posted_;
}

bool SetpointMailbox::take(SetpointPacket& out) {
  std::lock_guard lock(mutex_);
  if (!fresh_) return false;
  out = latest_;
  fresh_ = false;
  return true;
}

std::uint64_t SetpointMailbox::posted() const {
  std::lock_guard lock(mutex_);
  return posted_;
}

void SharedLink::send(core::Ticks t, const PacketBytes& bytes) {
  std::lock_guard lock(mutex_);
  link_.send(t, bytes);
}

void SetpointReader::poll(core::Ticks now) {
  link_.deliver_until(now, [this](const PacketBytes& bytes) {
    if (receiver_.accept(bytes)) mailbox_.post(receiver_.latest());
  });
}

bool arm_joints_jump(const JointVector& from, const JointVector& to, double max_s) {
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(to[i] - from[i]) <= max_s * kPuma560Joints[i].max_speed_radps)) return true;
  return false;
}

// --- trajectory task ---

TrajectoryTask::TrajectoryTask(const TrajectoryGeneratorParams& params,
                               const TransformEquation& equation, SetpointMailbox& mailbox,
                               ToolPlanner& planner, const JointVector& q_start)
    : p_(params),
      eq_(equation),
      mailbox_(mailbox),
      planner_(planner),
      abg_(params.abg_theta),
      shaper_(params.tool) {
  p_.validate();
  shaper_.reset(eq_.X_WT(puma560_fk(q_start)).translation());
  shaper_.set_workspace(tool_workspace(p_, eq_.X_WS().translation().head<2>()));
  last_.q = q_start;
  q_prev_ = q_prev2_ = q_start;
}

double TrajectoryTask::followable_accel_radps2(std::size_t i) const {
  return p_.tool.joint_fraction * kPuma560Joints[i].max_accel_radps2;
}

double TrajectoryTask::joint_accel_ratio(const JointVector& q) const {
  const double dt2 = p_.period_s * p_.period_s;
  double worst = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    const double qdd = (q[i] - 2.0 * q_prev_[i] + q_prev2_[i]) / dt2;
    worst = std::max(worst, std::abs(qdd) / followable_accel_radps2(i));
  }
  return worst;
}

IkChoice TrajectoryTask::followable_ik(const JointVector& seed) {
  IkChoice full = ik_for_tool(eq_, last_.X_WT, seed);
  if (!p_.tool.enabled() || !ik_status_has_joints(full.status) || joint_accel_ratio(full.q) <= 1.0)
    return full;
  // Where the shaper's map of tool to joint motion curves (near the stretched elbow, a tool
  // path along the reach), a step within the map's bounds still asks joint 3 to reverse faster
  // than it can: it then overshoots by tenths of a radian and the tool leaves the path by
  // centimetres (30 cm/s, seed 1: the jaw tips 5 cm under a 12 cm hover). The step's
  // acceleration is scaled back (ToolMotionShaper::scale_last_step): the largest s ∈ [0, 1]
  // whose joints follow, by bisection; the coast (s = 0) where none does.
  ++joint_scaled_steps_;
  const core::Vec3 shaped = shaper_.position(), coast = shaper_.coast_point();
  if (!(coast.z() >= p_.min_tool_z_m)) return full;  // never under the floor the shaper kept
  core::Pose X = last_.X_WT;
  const auto solve = [&](double s) {
    X.translation() = coast + s * (shaped - coast);
    return ik_for_tool(eq_, X, seed);
  };
  const auto follows = [&](const IkChoice& c) {
    return ik_status_has_joints(c.status) && joint_accel_ratio(c.q) <= 1.0;
  };
  constexpr int kBisections = 6;  // s to 1/64
  double lo = 0.0, hi = 1.0;
  IkChoice best = solve(0.0);
  if (!ik_status_has_joints(best.status)) return full;
  if (!follows(best)) return braked_step(best);
  for (int k = 0; k < kBisections; ++k) {
    const double mid = 0.5 * (lo + hi);
    IkChoice c = solve(mid);
    if (follows(c)) {
      lo = mid;
      best = c;
    } else {
      hi = mid;
    }
  }
  shaper_.scale_last_step(lo);
  last_.X_WT.translation() = shaper_.position();
  return best;
}

IkChoice TrajectoryTask::braked_step(IkChoice coast) {
  // Not even the coast step follows: the shaped path grazes the stretched elbow, where a
  // Cartesian motion reverses joint 3 within a period (8–11x its acceleration limit). Handed
  // on as it was, the rate limiter reversed joint 3 within its limit instead, the arm fell
  // 0.4 rad behind the command while the task planned on from its own, and the jaw tips
  // dived from a 12 cm hover under the table (render mode, first_sight, 20 cm/s, seed 49;
  // the ladder's rungs 1 and 3 at 30 cm/s, seeds 82 and 89). Here joints 1–3 move towards the
  // coast step's as far as their acceleration limits allow (joint_fraction of them) and the
  // shaped point restarts at rest where they take the tool: the command stays one the servos
  // follow. (Restarted with the braked motion's speed instead, the shaped point carried it out
  // of the workspace.) Joints 4–6 are the coast step's; joints 1–3 stay within their ranges.
  ++braked_steps_;
  const double dt2 = p_.period_s * p_.period_s;
  for (std::size_t i = 0; i < 3; ++i) {
    const double step = q_prev_[i] - q_prev2_[i];  // the last period's motion, rad
    const double dstep = dt2 * followable_accel_radps2(i);
    const double q = q_prev_[i] + step + std::clamp(coast.q[i] - q_prev_[i] - step, -dstep, dstep);
    coast.q[i] = std::clamp(q, kPuma560Joints[i].min_rad, kPuma560Joints[i].max_rad);
  }
  shaper_.reset(eq_.X_WT(puma560_fk(coast.q)).translation());
  last_.X_WT.translation() = shaper_.position();
  return coast;
}

ObjectEstimate TrajectoryTask::estimate_at(core::Ticks t) const {
  ObjectEstimate e;
  e.t = t;
  if (!has_packet_) return e;
  e.valid = true;
  e.extrapolated_s = core::ticks_to_seconds(e.t - newest_t_);
  e.stale = e.extrapolated_s > p_.max_extrapolation_s;
  // Heading: the packet's, turned by its curvature over the distance run since its instant.
  const double speed = newest_.v_W.head<2>().norm();
  e.heading_rad = heading_rad_ + newest_.curvature_1pm * speed * e.extrapolated_s;
  // Velocity: the host's (its filter's, consistent with the heading and curvature it sent),
  // turned with the heading. The α-β-γ's own velocity is a difference of noisy packet
  // positions and carried that noise, the vertical included, into the open-loop intercept
  // (`trackgrasp arm --vision model`: the intercept frame drifted by centimetres in z).
  const double turn = e.heading_rad - newest_.heading_rad;
  e.v_W = Eigen::AngleAxisd(turn, core::Vec3::UnitZ()) * newest_.v_W;
  // Position: the α-β-γ. Over a gap its constant-acceleration model runs away with the
  // packets' noise (a 1 s reader stall: the estimate fell 8 cm in 0.5 s and took the hover
  // with it), and so does its velocity (5 cm more over the rest of the second), so beyond
  // kGapAccelerationS past the newest packet's instant the estimate moves on in a straight
  // line with the host's velocity as it is there: no turning on (a packet from a bend's exit
  // would turn it 1.3 rad in a second at 20 cm/s), so the error stays the chord's.
  constexpr double kGapAccelerationS = 0.1;
  if (e.extrapolated_s <= kGapAccelerationS) {
    e.p_W = abg_.position_at(e.t);
  } else {
    const core::Vec3 knee = abg_.position_at(newest_t_ + core::seconds_to_ticks(kGapAccelerationS));
    const double gap = e.extrapolated_s - kGapAccelerationS;
    const double knee_heading = heading_rad_ + newest_.curvature_1pm * speed * kGapAccelerationS;
    e.p_W = knee + Eigen::AngleAxisd(knee_heading - newest_.heading_rad, core::Vec3::UnitZ()) *
                       newest_.v_W * gap;
  }
  e.curvature_1pm = newest_.curvature_1pm;
  e.seq = newest_.seq;
  e.residual_m = residual_m_;
  return e;
}

ToolWorkspace tool_workspace(const TrajectoryGeneratorParams& params,
                             const Eigen::Vector2d& axis1_W) {
  ToolWorkspace w;
  w.floor_z = params.min_tool_z_m;
  w.ceiling_z = params.max_tool_z_m;
  w.x_min = params.min_tool_x_m;
  w.x_max = params.max_tool_x_m;
  w.y_min = params.min_tool_y_m;
  w.y_max = params.max_tool_y_m;
  w.axis_xy = axis1_W;
  w.r_min = params.min_tool_radius_m;
  w.r_max = params.max_tool_radius_m;
  return w;
}

bool clamp_to_workspace(const TrajectoryGeneratorParams& params, const Eigen::Vector2d& axis1_W,
                        core::Vec3& p) {
  ToolWorkspace w = tool_workspace(params, axis1_W);
  w.floor_z = -std::numeric_limits<double>::infinity();  // the floor is clamped on its own
  return move_into_workspace(w, p).clamp.sides;
}

void TrajectoryTask::take_newest_packet() {
  SetpointPacket p;
  if (!mailbox_.take(p)) return;
  const core::Ticks t_ref = p.capture_tick + core::seconds_to_ticks(p_.host_horizon_s);
  if (has_packet_ && t_ref <= newest_t_) return;  // an instant the filter has passed already
  if (has_packet_) {
    const core::Vec3 miss = p.p_W - abg_.position_at(t_ref);
    const core::Vec3 across(-std::sin(p.heading_rad), std::cos(p.heading_rad), 0.0);
    residual_m_ = std::abs(miss.dot(across));
  }
  abg_.update(t_ref, p.p_W);
  if (!has_packet_ || p_.heading_alpha >= 1.0) {
    heading_rad_ = p.heading_rad;
  } else {
    const double dt = core::ticks_to_seconds(t_ref - newest_t_);
    const double predicted =
        heading_rad_ + newest_.curvature_1pm * newest_.v_W.head<2>().norm() * dt;
    heading_rad_ = std::remainder(
        predicted + p_.heading_alpha * std::remainder(p.heading_rad - predicted, 2.0 * kPi),
        2.0 * kPi);
  }
  newest_ = p;
  newest_t_ = t_ref;
  has_packet_ = true;
  ++used_;
}

const JointCommand& TrajectoryTask::step(core::Ticks t) {
  take_newest_packet();
  last_.t = t;
  last_.object = estimate_at(t);
  // The wrist's room, from the last command: q6's distance to each limit, read as how far the
  // jaws' heading may still turn each way (R_WT(q6 + δ) = R_WT(q6)·Rz(δ) turns the heading by
  // δ·(z_T · z_W)). Meaningless unless the approach is near vertical.
  const double z_up = eq_.X_WT(puma560_fk(last_.q)).linear()(2, 2);
  const WristRoom room = wrist_room_at(last_.q[5], z_up);
  planner_.set_wrist_room(room);
  last_.X_WT = planner_.tool_target(t, last_.object);
  const JawPolicy policy = planner_.jaw_policy();
  if (last_.X_WT.translation().z() < p_.min_tool_z_m) {  // never into the table
    last_.X_WT.translation().z() = p_.min_tool_z_m;
    ++floor_clamps_;
  }
  core::Vec3 target = last_.X_WT.translation();
  if (clamp_to_workspace(p_, eq_.X_WS().translation().head<2>(), target)) {
    last_.X_WT.translation() = target;  // never off the table, never out of reach
    ++workspace_clamps_;
  }
  last_.X_WT_planned = last_.X_WT;
  // The tool point moves towards the target within its speed and acceleration limits
  // (tool_shaper.hpp); the orientation is the planner's (q6 has its own rate limit).
  const ToolJointMap joints = joint_map(eq_, last_.q, p_.tool.joint_fraction);
  last_.X_WT.translation() = shaper_.step(last_.X_WT.translation(), p_.period_s, &joints);
  const ToolWorkspaceClamp clamp = shaper_.clamp_to_workspace(kShapedSideToleranceM);
  if (clamp.floor || clamp.sides) last_.X_WT.translation() = shaper_.position();
  floor_clamps_ += clamp.floor;
  shaped_workspace_clamps_ += clamp.sides;
  // The IK is seeded with the joints of the pose it solves (q6 without the jaws' half turn
  // taken below), so that its branch choice is not swayed by that half turn.
  const double previous_q6 = last_.q[5];
  JointVector seed = last_.q;
  seed[5] -= jaw_half_turns_;
  const IkChoice c = followable_ik(seed);
  last_.status = c.status;
  // The nearest solution may be on another branch (arm, elbow) when the current branch has
  // none: at the edge of the reach, after a host estimate ran away and came back, the elbow-up
  // solution went beyond q3's limit and the nearest one left was the other arm, 2.8 rad away
  // on joint 1 — commanded, the servos swung the arm through the workspace (tool 1.3 m up;
  // render mode, 10 cm/s, seed 1). A tracking step never needs that: a shaped step moves
  // joints 1–3 by at most 0.016 s of their top speed. Farther than kMaxBranchStepS is refused
  // and the last command held, like a pose with no solution. (Without the shaper the targets
  // themselves may jump, and the servos are left to it: no check.)
  const bool branch_jump = ik_status_has_joints(c.status) && p_.tool.enabled() &&
                           arm_joints_jump(last_.q, c.q, kMaxBranchStepS);
  if (branch_jump) ++branch_refusals_;  // and an ik_failure, below
  if (ik_status_has_joints(c.status) && !branch_jump) {
    last_.q = c.q;
    const JawChoice jaw = choose_jaws(last_.X_WT.linear(), c.q[5], previous_q6, room, z_up, policy);
    requested_half_turns_ += jaw.requested_half_turns;
    if (jaw.ok) {
      limit_holds_ += jaw.limit_hold;
      limit_half_turns_ += jaw.limit_half_turn;
      last_.q[5] = jaw.q6_rad;
      jaw_half_turns_ = jaw.turned_rad - c.q[5];  // a multiple of π
    }
  } else {
    ++ik_failures_;  // hold the last command: the arm stops rather than jumps
    // ... and the shaped point with it: left to move on, it drifted away from the held arm
    // until every later target was a branch jump (render mode: the arm froze for 23 s).
    shaper_.reset(eq_.X_WT(puma560_fk(last_.q)).translation());
  }
  q_prev2_ = q_prev_;
  q_prev_ = last_.q;
  return last_;
}

// --- threaded mode ---

namespace {

bool request_fifo_priority(std::thread& t, int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  return pthread_setschedparam(t.native_handle(), SCHED_FIFO, &sp) == 0;
}

}  // namespace

ThreadedTrajectoryGenerator::ThreadedTrajectoryGenerator(SetpointReader& reader,
                                                         TrajectoryTask& task, int reader_poll_ms)
    : reader_(reader), task_(task), poll_ms_(reader_poll_ms) {
  if (reader_poll_ms < 1 || reader_poll_ms > 100)
    throw core::Error("trajectory", "reader_poll_ms", "1 to 100 ms");
}

ThreadedTrajectoryGenerator::~ThreadedTrajectoryGenerator() { stop(); }

core::Ticks ThreadedTrajectoryGenerator::now() const {
  const auto dt = std::chrono::steady_clock::now() - t0_;
  return std::chrono::duration_cast<std::chrono::microseconds>(dt).count() *
         core::kTicksPerMicrosecond;
}

void ThreadedTrajectoryGenerator::start() {
  if (running_.exchange(true)) return;
  t0_ = std::chrono::steady_clock::now();
  reader_thread_ = std::thread([this] {
    while (running_.load()) {
      reader_.poll(now());
      std::this_thread::sleep_for(std::chrono::milliseconds(poll_ms_));
    }
  });
  trajectory_thread_ = std::thread([this] {
    const core::Ticks period = task_.params().period_ticks();
    const auto step = std::chrono::microseconds(period / core::kTicksPerMicrosecond);
    auto next = t0_;
    core::Ticks tick = 0;
    while (running_.load()) {
      std::this_thread::sleep_until(next);
      if (!running_.load()) break;
      // The scheduled tick, not the wake-up time: the commands' ticks stay on the period grid.
      const JointCommand& c = task_.step(tick);
      {
        std::lock_guard lock(command_mutex_);
        command_ = c;
      }
      periods_.fetch_add(1);
      next += step;
      tick += period;
    }
  });
  // Trajectory above reader, as in 1993; both stay at normal priority where not permitted.
  const bool a = request_fifo_priority(trajectory_thread_, 20);
  const bool b = request_fifo_priority(reader_thread_, 10);
  rt_granted_.store(a && b);
}

void ThreadedTrajectoryGenerator::stop() {
  if (!running_.exchange(false)) return;
  if (reader_thread_.joinable()) reader_thread_.join();
  if (trajectory_thread_.joinable()) trajectory_thread_.join();
}

JointCommand ThreadedTrajectoryGenerator::latest_command() const {
  std::lock_guard lock(command_mutex_);
  return command_;
}

}  // namespace trackgrasp::control

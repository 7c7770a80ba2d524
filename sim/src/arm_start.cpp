// The closed loop's set-up (arm_start.hpp).
#include "arm_start.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "trackgrasp/control/jaw_alignment.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/mix64.hpp"
#include "trackgrasp/world/arm_geometry.hpp"

namespace trackgrasp::sim::detail {
namespace {

using core::Vec3;

// The tips' targets stay this far above the table: the grasp puts them at rail top + 0.03 m
// (0.04 m over the table); the joint-space path between rate-limited commands dips below the
// straight line between targets.
constexpr double kToolFloorMarginM = 0.025;
// ... and no higher than this over the table: every grasp's pose is lower (the hover 0.08 m over
// the rail top, a park 0.3 m up), and higher up the jaws-down pose leaves the arm's reach over
// the far side of the workspace (wrist centre 0.2 m above the tips, 0.31 m shoulder: at 0.5 m
// and 0.83 m out, 0.87 m from the shoulder), where the IK's best effort is not the target (a
// host whose height ran up to 1 m in the render mode put the tool 0.12 m over the safety box).
constexpr double kToolCeilingM = 0.5;
constexpr double kReachFraction = 0.95;  // of the stretched arm: the reach clamp (0.833 m)

/// printf into a std::string (error messages with numbers).
template <typename... Args>
std::string format_text(const char* fmt, Args... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

/// Of the two tool orientations over p_start that point down with the jaws across the
/// heading, the reachable one whose q6 lies nearest the middle of its range.
control::IkChoice jaws_across_nearest_mid_q6(const control::TransformEquation& eq,
                                             const Vec3& p_start, double heading_rad,
                                             core::Pose& X_WT) {
  control::JointVector seed{};
  std::copy(world::kHoverPoseQ.begin(), world::kHoverPoseQ.end(), seed.begin());
  control::IkChoice start;
  start.status = control::IkStatus::kNoSolutionWithinLimits;
  for (const double turn : {0.0, std::numbers::pi}) {
    const core::Pose X =
        core::make_pose(control::R_WT_down_jaws_across(heading_rad + turn), p_start);
    const control::IkChoice pick = control::ik_for_tool(eq, X, seed);
    if (pick.status != control::IkStatus::kOk) continue;
    const double mid =
        0.5 * (control::kPuma560Joints[5].min_rad + control::kPuma560Joints[5].max_rad);
    if (start.status != control::IkStatus::kOk ||
        std::abs(pick.q[5] - mid) < std::abs(start.q[5] - mid)) {
      start = pick;
      X_WT = X;
    }
  }
  return start;
}

/// The jaw-across equivalent q6 + kπ with the most room in the direction the jaws will turn:
/// the track runs counter-clockwise, so a train going forwards turns the heading counter-
/// clockwise, which turns q6 down (the tool points down); from the top of its range q6 lasts
/// the longest before a limit forces a half turn of the wrist.
void most_q6_room(double train_speed_mps, StartPose& s) {
  const control::JointLimits& lim = control::kPuma560Joints[5];
  constexpr double kStartMarginRad = 0.1;  // off the limit: the servo's braking room
  const double q6 = s.q[5];
  const double k = train_speed_mps >= 0.0
                       ? std::floor((lim.max_rad - kStartMarginRad - q6) / std::numbers::pi)
                       : std::ceil((lim.min_rad + kStartMarginRad - q6) / std::numbers::pi);
  s.q[5] = q6 + k * std::numbers::pi;
  // R_WT(q6 + kπ) = R_WT(q6)·Rz(kπ): x_T turns by kπ, the jaws close along the same line.
  s.X_WT.linear() =
      s.X_WT.linear() * Eigen::AngleAxisd(k * std::numbers::pi, Vec3::UnitZ()).matrix();
}

}  // namespace

std::uint64_t mix_seed(std::uint64_t component, std::uint64_t run) {
  return core::mix64(component + 0x9e3779b97f4a7c15ULL * (run + 1));
}

StartPose choose_start_pose(const ArmRunConfig& c, const world::Track& track,
                            const control::TransformEquation& eq) {
  const world::WorldState w0 = world::world_state_at(c.world, track, 0, world::ArmState{});
  const Vec3 p_start =
      c.start_tool_W
          ? *c.start_tool_W
          : w0.train.X_WTrain.translation() +
                Vec3(0, 0, c.control.grasp.grasp_height_m + c.control.grasp.safety_height_m);
  StartPose s;
  const control::IkChoice start =
      jaws_across_nearest_mid_q6(eq, p_start, w0.train.track_point.heading_rad, s.X_WT);
  if (start.status != control::IkStatus::kOk)
    throw core::Error(
        "arm", "start",
        std::string(c.start_tool_W ? "a reachable start pose at start_tool_W"
                                   : "a reachable hover pose above the train's start") +
            " (IK: " + std::string(control::to_string(start.status)) + ")");
  s.q = start.q;
  if (c.start_q6_most_room) most_q6_room(w0.train.speed_mps, s);
  return s;
}

control::TrajectoryGeneratorParams trajectory_params_for(const ArmRunConfig& c) {
  control::TrajectoryGeneratorParams tg = c.control.trajectory;
  tg.min_tool_z_m = c.world.table.centre_W.z() + kToolFloorMarginM;  // never into the table
  tg.max_tool_z_m = c.world.table.centre_W.z() + kToolCeilingM;
  // Targets stay over the table (the safety box, safety.hpp, is the table grown by 0.1 m) and
  // inside the arm's reach, away from the stretched elbow (the tool points down, so the wrist
  // centre is right above it: the stretched arm plus the shoulder offset d3) — the region a
  // random track is drawn in (world::tool_reach_region).
  const world::PlanarRegion reach = world::tool_reach_region(c.world);
  tg.min_tool_x_m = reach.x_min;
  tg.max_tool_x_m = reach.x_max;
  tg.min_tool_y_m = reach.y_min;
  tg.max_tool_y_m = reach.y_max;
  tg.max_tool_radius_m = kReachFraction * std::hypot(control::puma560_stretched_reach_m(),
                                                     control::kPuma560ShoulderOffsetM);
  tg.min_tool_radius_m = reach.min_radius_m;
  if (c.start_tool_W) {  // a start outside the targets' workspace would be clamped, i.e. moved
    Vec3 p = *c.start_tool_W;
    if (control::clamp_to_workspace(tg, c.world.X_WS.translation().head<2>(), p) ||
        p.z() < tg.min_tool_z_m)
      throw core::Error(
          "arm", "start_tool_W",
          format_text("a point of the tool's workspace: over the table (x %.3g..%.3g, y %.3g..%.3g "
                      "m), z %.3g..%.3g m, %.3g..%.3g m from axis 1",
                      tg.min_tool_x_m, tg.max_tool_x_m, tg.min_tool_y_m, tg.max_tool_y_m,
                      tg.min_tool_z_m, tg.max_tool_z_m, tg.min_tool_radius_m,
                      tg.max_tool_radius_m));
  }
  return tg;
}

void check_track_in_reach(const ArmRunConfig& c, const world::Track& track) {
  const control::TrajectoryGeneratorParams tg = trajectory_params_for(c);
  const Vec3 axis1 = c.world.X_WS.translation();
  for (double s = 0.0;; s = std::min(s + 0.01, track.length_m())) {
    const Vec3 p = track.at(s).p_W + Vec3(0, 0, c.control.grasp.grasp_height_m);
    const double r = std::hypot(p.x() - axis1.x(), p.y() - axis1.y());
    const bool ok = p.x() >= tg.min_tool_x_m && p.x() <= tg.max_tool_x_m &&
                    p.y() >= tg.min_tool_y_m && p.y() <= tg.max_tool_y_m &&
                    r >= tg.min_tool_radius_m && r <= tg.max_tool_radius_m;
    if (!ok)
      throw core::Error(
          "world.track", format_text("s = %.2f m", s),
          format_text("a track in the arm's reach with the jaws down: over the table, %.3g..%.3g "
                      "m from axis 1 (this point: %.3g m, at x %.3g, y %.3g)",
                      tg.min_tool_radius_m, tg.max_tool_radius_m, r, p.x(), p.y()));
    if (s >= track.length_m()) return;
  }
}

}  // namespace trackgrasp::sim::detail

#pragma once
// The closed loop's set-up (private to sim/): the arm's start pose and the tool workspace the
// trajectory generator keeps its targets in, both from the scenario (ArmRunConfig) alone.
#include "trackgrasp/control/ik.hpp"
#include "trackgrasp/control/trajectory_generator.hpp"
#include "trackgrasp/control/transform_equation.hpp"
#include "trackgrasp/sim/arm_run.hpp"

namespace trackgrasp::sim::detail {

/// The arm at t = 0: its joints and its tool pose (W).
struct StartPose {
  control::JointVector q{};
  core::Pose X_WT = core::Pose::Identity();
};

/// The open gripper hovering above the train's start (or at config.start_tool_W), pointing
/// down, jaws across the track: of the two tool orientations that do that, the one whose q6 is
/// nearest mid-range; then, with start_q6_most_room, the jaw-across equivalent q6 + kπ with the
/// most room in the direction the train turns the jaws. Throws core::Error("arm", "start", …)
/// when no such pose is reachable.
StartPose choose_start_pose(const ArmRunConfig& config, const world::Track& track,
                            const control::TransformEquation& eq);

/// The trajectory generator's parameters with the tool workspace of this world: the tips'
/// targets above the table by a margin, over the table's box, inside the reach ring (0.95 of
/// the stretched arm) and outside the folded-joint-3 radius. Throws core::Error("arm",
/// "start_tool_W", …) when a start_tool_W lies outside that workspace.
control::TrajectoryGeneratorParams trajectory_params_for(const ArmRunConfig& config);

/// Every point of the track (1 cm sampling), its grasp point above the rail top, lies in the
/// tool workspace of trajectory_params_for: over the table and within the reach ring. Throws
/// core::Error("world.track", "s = … m", …) naming the first arc length out of reach.
void check_track_in_reach(const ArmRunConfig& config, const world::Track& track);

/// SplitMix64: the run's seed mixed into a component's own seed, so that one `seed` varies
/// every random source of a run (vision noise, the link) and components stay independent.
std::uint64_t mix_seed(std::uint64_t component, std::uint64_t run);

}  // namespace trackgrasp::sim::detail

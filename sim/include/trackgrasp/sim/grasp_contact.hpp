#pragma once
// The grasp contact of DESIGN §8: when is a train between the jaws, and when did a finger hit
// it before the jaws closed (which knocks it off the track and ends the run as a failure).
//
// Geometry. The train is the box of world::TrainParams in its own frame (x along the track,
// z up, origin on the rail top): x ∈ [−L/2, L/2], y ∈ [−W/2, W/2], z ∈ [0, H]. Each finger is a
// box in the tool frame T (origin between the jaw tips, z_T the approach direction, the jaws
// closing along ±y_T): x ∈ [−w/2, w/2], |y| ∈ [g/2, g/2 + t], z ∈ [−ℓ, 0] (it reaches up from
// the tips), with g the jaw opening. Overlap is tested on the finger's axis-aligned bounding
// box in the train frame — exact when the jaws are aligned with the train, conservative
// (reports contact a little early) when they are turned.
#include <string>

#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim {

struct FingerGeometry {
  double thickness_m = 0.01;  // across the jaw (along y_T)
  double width_m = 0.02;      // along x_T
  double length_m = 0.05;     // up from the tips (along −z_T)
};

/// True when a finger box of the gripper at X_WT, jaws `opening_m` apart, overlaps the train
/// box at X_WTrain.
bool fingers_touch_train(const core::Pose& X_WT, double opening_m, const core::Pose& X_WTrain,
                         const world::TrainParams& train, const FingerGeometry& fingers = {});

struct ClosureCheck {
  bool ok = false;
  std::string reason;  // why not (empty when ok)
};

/// DESIGN §8 at jaw closure: the train's axis between the jaws (|cross| within the clearance
/// (open − W)/2), the jaws aligned with it within `max_jaw_error_deg`, the tips below the
/// train's top and above the table.
ClosureCheck check_closure(const core::Pose& X_WT, const core::Pose& X_WTrain,
                           const world::TrainParams& train, double open_width_m, double table_z_m,
                           double max_jaw_error_deg = 5.0);

/// The angle between the tool's x_T and the train's x in the table plane, modulo 180° (the
/// jaws are symmetric), in degrees.
double jaw_error_deg(const core::Pose& X_WT, const core::Pose& X_WTrain);

}  // namespace trackgrasp::sim

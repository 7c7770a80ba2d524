#pragma once
// The position equation of the paper's Fig. 12 (RCCL; Paul, "Robot Manipulators", 1981), in
// monogram notation (X_AB = pose of frame B in frame A, core/geometry.hpp):
//
//     X_WS · X_ST6 · X_T6T = X_WO · X_OG
//
//   W   the world (world/world.hpp)           S   the shoulder, the PUMA's DH base frame
//   T6  the last link frame (wrist centre)    T   the tool: between the jaw tips
//   O   the moving object (the train)         G   the grasp frame on it: where T must be
//
// Solved for the arm's unknown every trajectory tick (PUMA560.md's T6 = BASE⁻¹·OBJ·GRASP·TOOL⁻¹):
//
//     X_ST6 = X_WS⁻¹ · X_WO · X_OG · X_T6T⁻¹
//
// X_WS and X_T6T are fixed by the configuration (world.X_WS, and X_T6T = Tz(gripper_length_m));
// X_WO is "functionally defined": the caller evaluates it at each tick from the latest
// prediction, which is what lets the arm follow the moving train; X_OG is the motion's target
// relative to the object (a hover pose during TRACK, X_OA·D(r) of a Drive during INTERCEPT —
// drive.hpp). The inverses of the fixed edges are computed once, so a tick is three products.
//
//     const TransformEquation eq = TransformEquation::with_gripper(params.X_WS, 0.15);
//     const IkChoice pick = ik_for_grasp(eq, X_WO_now, X_OG, q_now);   // one tick
#include "trackgrasp/control/ik.hpp"
#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::control {

class TransformEquation {
 public:
  /// Throws core::Error when either pose is not finite or its rotation is not orthonormal.
  TransformEquation(const core::Pose& X_WS, const core::Pose& X_T6T);
  /// X_T6T = Tz(gripper_length_m) (world/world.hpp's tool). Throws core::Error naming
  /// "gripper_length_m" unless 0 ≤ length ≤ 1 m.
  static TransformEquation with_gripper(const core::Pose& X_WS, double gripper_length_m);

  /// X_ST6 = X_WS⁻¹ · X_WO · X_OG · X_T6T⁻¹.
  core::Pose solve_X_ST6(const core::Pose& X_WO, const core::Pose& X_OG) const;
  /// The same for a tool pose already in the world (X_WT = X_WO · X_OG).
  core::Pose X_ST6_for_tool(const core::Pose& X_WT) const;
  /// Forward: X_WT = X_WS · X_ST6 · X_T6T.
  core::Pose X_WT(const core::Pose& X_ST6) const;
  /// max |(X_WS · X_ST6 · X_T6T − X_WO · X_OG)ᵢⱼ| over the 3x4 part (m for the translation).
  double residual(const core::Pose& X_ST6, const core::Pose& X_WO, const core::Pose& X_OG) const;

  const core::Pose& X_WS() const { return X_WS_; }
  const core::Pose& X_T6T() const { return X_T6T_; }

 private:
  core::Pose X_WS_, X_SW_;    // and its inverse
  core::Pose X_T6T_, X_TT6_;  // and its inverse
};

/// The joints for a world-frame tool pose: X_ST6_for_tool, then puma560_ik_nearest.
IkChoice ik_for_tool(const TransformEquation& eq, const core::Pose& X_WT,
                     const JointVector& q_current, const IkOptions& options = {});

/// One trajectory tick: X_ST6 = solve_X_ST6(X_WO, X_OG), then puma560_ik_nearest.
IkChoice ik_for_grasp(const TransformEquation& eq, const core::Pose& X_WO, const core::Pose& X_OG,
                      const JointVector& q_current, const IkOptions& options = {});

}  // namespace trackgrasp::control

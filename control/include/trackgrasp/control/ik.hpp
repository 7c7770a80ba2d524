#pragma once
// Analytic inverse kinematics of the PUMA 560 (DESIGN §7, ../shared/PUMA560.md): every solution
// with its branch flags, and the choice of the in-limits one nearest the current joints.
//
//     const IkSolutions all = puma560_ik(X_ST6, q_now);         // up to 8; no allocation
//     const IkChoice pick = puma560_select_nearest(all, q_now);
//     if (ik_status_has_joints(pick.status)) command(pick.q);   // otherwise pick.q == q_now
//     // Both steps in one call: puma560_ik_nearest(X_ST6, q_now).
//     // From a world-frame tool pose: transform_equation.hpp (ik_for_tool, ik_for_grasp).
//
// The closed form (Paul & Zhang 1986, as in Corke's ikine560; the derivation, the tolerances
// and the choices made where the sources are silent are in docs/control.md) splits the arm at the
// wrist centre p = p_ST6 (a4 = a5 = a6 = d5 = d6 = 0, so the T6 origin is the wrist centre):
//   q1     ρ² = px² + py² = r² + d3², r = ±√(ρ² − d3²) (the arm branch), q1 = atan2(py, px) +
//          atan2(d3, r); r is then the wrist centre's horizontal coordinate in the arm plane.
//   q2, q3 the planar two-link problem in the arm plane (r, pz): upper arm a2, forearm
//          l = √(a3² + d4²) at β = atan2(d4, a3) from link 3's x axis; φ = q3 + β = ±acos((r² +
//          pz² − a2² − l²)/(2·a2·l)) (the elbow branch), q2 = atan2(pz, r) − atan2(l·sin φ, a2 +
//          l·cos φ), and q3 from the elbow-to-wrist direction so that p is met exactly.
//   q4..q6 R_36 = R_S3ᵀ·R_ST6 = Rz(q4)·Ry(−q5)·Rz(q6): q5 = ∓atan2(‖(M13, M23)‖, M33) (the
//          wrist branch), q4 from (M13, M23), and q6 from what remains of the rotation once q4
//          and q5 are fixed (which keeps the product exact near the wrist singularity).
//
// Branch flags, geometric (the conventions of Corke's ikine560 for this DH table):
//   arm    kRight: r > 0, the upper arm reaches towards the wrist centre, the shoulder offset d3
//          on the robot's right (−y_S at q1 = 0, as in every nominal pose); kLeft: r < 0, the arm
//          turned round, reaching back over the shoulder.
//   elbow  kUp: the elbow lies above the line from the shoulder to the wrist centre in the arm
//          plane; kDown: below it.
//   wrist  kNoFlip: q5 ≤ 0 (Corke's n4 = +1, q4 = atan2(M23, M13)), which is the branch with
//          q4 ≈ 0 when the gripper points down over the table; kFlip: q5 > 0, i.e. (q4 + π, −q5,
//          q6 + π) of the other. At the wrist singularity (q5 = 0) the one solution is kNoFlip.
//
// Every joint is wrapped into its limits where a multiple of 2π allows it; for joint 6 (range
// 532° > 2π) the representative nearest the current q6 is taken. Nothing returned is ever NaN or
// infinite: acos/asin arguments are clamped once their input is within a tolerance of a reach
// boundary, and beyond it the pose's status says why there is no solution.
#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::control {

enum class Arm : std::uint8_t { kRight, kLeft };
enum class Elbow : std::uint8_t { kUp, kDown };
enum class Wrist : std::uint8_t { kNoFlip, kFlip };

/// What became of one pose (IkSolutions::status) or one choice (IkChoice::status).
enum class IkStatus : std::uint8_t {
  kOk,
  /// ρ < d3: the wrist centre is inside the cylinder of radius d3 about axis 1. No solution.
  kOutOfReachInsideShoulderCylinder,
  /// The wrist centre is farther than a2 + l from the shoulder in the arm plane. No solution.
  kOutOfReachBeyondStretchedArm,
  /// The wrist centre is nearer than |l − a2| = 0.48 mm to the shoulder in the arm plane: even
  /// the fully folded arm (outside the q3 limits anyway) stays that far out. No solution.
  kOutOfReachFoldedArm,
  /// ρ = d3 (the wrist centre on the shoulder cylinder): the left and right arms merge. The
  /// solutions are those of the right arm only (up to 4) and are exact.
  kSingularShoulder,
  /// The arm fully stretched (or folded): elbow up and down merge (up to 4 solutions, flagged
  /// kUp). A wrist centre within IkOptions::reach_tol_m beyond the boundary is put on it.
  kSingularElbow,
  /// Choice only: the chosen solution has q5 = 0, so only q4 + q6 is defined; q4 was kept at its
  /// current value and the whole rotation about the approach axis went into q6.
  kSingularWrist,
  /// Choice only: there are solutions, but none lies within the joint limits.
  kNoSolutionWithinLimits,
  /// The pose or the current joints are not finite. No solution.
  kInvalidInput,
};

/// "ok", "out_of_reach_inside_shoulder_cylinder", … (the enumerator without k, in snake case).
std::string_view to_string(IkStatus status);
std::string_view to_string(Arm arm);
std::string_view to_string(Elbow elbow);
std::string_view to_string(Wrist wrist);

/// True for the statuses whose IkChoice::q is a solution to command: kOk and the singular ones.
constexpr bool ik_status_has_joints(IkStatus s) {
  return s == IkStatus::kOk || s == IkStatus::kSingularShoulder || s == IkStatus::kSingularElbow ||
         s == IkStatus::kSingularWrist;
}

struct IkOptions {
  /// A wrist centre within this distance of a reach boundary (shoulder cylinder, stretched or
  /// folded arm) is put on it and reported singular; farther out it is out of reach. The
  /// clamped solution's position error is at most this, well inside the 1e-9 m round trip.
  double reach_tol_m = 1e-10;
  /// |sin q5| at or below this is the wrist singularity (q4 kept, rotation error ≤ this).
  double wrist_singular_tol = 1e-10;
  /// Joint weights of the nearest choice, d² = Σ (w_i·Δq_i)². The default 1/max speed makes
  /// each term a time, so "nearest" is "quickest to reach" for joints moving together.
  JointVector weight = {
      1.0 / kPuma560Joints[0].max_speed_radps, 1.0 / kPuma560Joints[1].max_speed_radps,
      1.0 / kPuma560Joints[2].max_speed_radps, 1.0 / kPuma560Joints[3].max_speed_radps,
      1.0 / kPuma560Joints[4].max_speed_radps, 1.0 / kPuma560Joints[5].max_speed_radps};
};

struct IkSolution {
  JointVector q = {0, 0, 0, 0, 0, 0};  // rad, wrapped into the limits where 2π allows
  Arm arm = Arm::kRight;
  Elbow elbow = Elbow::kUp;
  Wrist wrist = Wrist::kNoFlip;
  bool wrist_singular = false;       // q5 = 0: q4 is the current q4 (clamped into its limits)
  std::uint8_t limits_violated = 0;  // bit i set: q[i] lies outside joint i+1's limits
  bool within_limits() const { return limits_violated == 0; }
};

/// All solutions of one pose, without allocation.
struct IkSolutions {
  /// kOk, an out-of-reach status (count 0), kSingularShoulder, kSingularElbow (the shoulder
  /// one first when both apply) or kInvalidInput (count 0).
  IkStatus status = IkStatus::kOk;
  int count = 0;
  std::array<IkSolution, 8> solution;
  std::span<const IkSolution> view() const { return {solution.data(), std::size_t(count)}; }
};

/// Every solution for X_ST6 (T6 in the shoulder frame S; see transform_equation.hpp for world
/// and tool frames). q_current gives q4 at the wrist singularity and the representative of q6;
/// it does not otherwise change the solutions. Distinct solutions only: 8 for a regular pose,
/// fewer at a singularity (right arm only at the shoulder, elbow up only at the elbow, one
/// wrist solution at the wrist). Order: arm, then elbow, then wrist (right/up/noflip first).
IkSolutions puma560_ik(const core::Pose& X_ST6, const JointVector& q_current,
                       const IkOptions& options = {});

/// The solution the arm should go to from q_current.
struct IkChoice {
  JointVector q = {0, 0, 0, 0, 0, 0};  // the choice; q_current when !ik_status_has_joints(status)
  IkStatus status = IkStatus::kOk;
  int index = -1;           // into IkSolutions::solution; −1 when none was chosen
  int n_solutions = 0;      // IkSolutions::count (in limits or not)
  int n_within_limits = 0;  // how many of them lie within the joint limits
  double distance = 0.0;    // √Σ (w_i·Δq_i)² from q_current (s with the default weights)
};

/// The in-limits solution nearest q_current in the weighted distance; each joint is compared
/// through the representative (q + 2πk) nearest q_current's inside the limits, so a q_current
/// given outside them (qn's q3 = π) is read as its in-limits equivalent. Ties keep the earlier
/// solution. The status: `all`'s when it has no solution; kNoSolutionWithinLimits; the pose's
/// singular status; kSingularWrist when the chosen solution is wrist-singular; else kOk.
/// A non-finite q_current entry is returned as 0 (never NaN).
IkChoice puma560_select_nearest(const IkSolutions& all, const JointVector& q_current,
                                const IkOptions& options = {});

/// puma560_select_nearest(puma560_ik(X_ST6, q_current), q_current).
IkChoice puma560_ik_nearest(const core::Pose& X_ST6, const JointVector& q_current,
                            const IkOptions& options = {});

/// q + 2πk inside joint i's limits nearest `reference` when one exists, else q + 2πk nearest
/// `reference`. `inside` (optional) tells which case it was.
double wrap_into_limits(double q_rad, int joint, double reference_rad, bool* inside = nullptr);

}  // namespace trackgrasp::control

#pragma once
// RCCL's Drive transform (Paul, "Robot Manipulators", 1981, ch. 5; PUMA560.md): a straight
// Cartesian line from pose A to pose B, both given in one frame F.
//
//     X_FT(r) = X_FA · D(r),   r ∈ [0, 1],   D(0) = I,   D(1) = X_AB = X_FA⁻¹ · X_FB
//     D(r) = Tr(r) · Ra(r) · Ro(r)
//       Tr(r)  translation by r·(x, y, z), (x, y, z) = (n_A, o_A, a_A)·(p_B − p_A): Δp in A
//       Ra(r)  rotation by r·θ about k = (−sin ψ, cos ψ, 0) (in A): turns a_A towards a_B
//       Ro(r)  rotation by r·φ about the approach (z) axis: the twist
//     ψ = atan2(o_A·a_B, n_A·a_B),  θ = atan2(√((n_A·a_B)² + (o_A·a_B)²), a_A·a_B),
//     φ from Ra(1)⁻¹ · R_AB = Rz(φ)
//
// (n, o, a are the x, y, z columns of a rotation.) The tool origin moves on the straight
// segment at p_A + r·(p_B − p_A) and the approach vector a(r) turns about the fixed axis k at
// the constant rate θ per unit r; the twist about the moving approach adds r·φ. (The whole
// rotation is therefore not one fixed-axis rotation unless the twist is zero; docs/control.md.)
// φ is computed from the residual rotation instead of Paul's closed form: the same angle,
// and A·D(1) = B holds to rounding even where ψ is undefined (θ = 0 or π).
//
// In a moving frame (RCCL's motion relative to a functionally defined transform): give A and B
// in the object's frame O and the line is fixed to the object, followed while it moves:
//
//     const DriveMotion drive(X_OA, X_OG);              // X_OA: where the tool started, in O
//     X_WT = drive.X_WT_in_moving_frame(X_WO_now, r);   // = X_WO(t) · X_OA · D(r(t))
//     // → TransformEquation::solve_X_ST6(X_WO_now, drive.X_FT(r)) in the position equation
//
// r(t) (how fast the line is run) is the caller's. A non-finite r is read as 0, and r is
// clamped into [0, 1], so nothing returned is NaN.
#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::control {

class DriveMotion {
 public:
  /// Throws core::Error when either pose is not finite.
  DriveMotion(const core::Pose& X_FA, const core::Pose& X_FB);

  /// D(r), the motion relative to A.
  core::Pose D(double r) const;
  /// X_FA · D(r): the tool in F.
  core::Pose X_FT(double r) const;
  /// X_WF · X_FA · D(r): the tool in W while F moves (X_WF at this tick).
  core::Pose X_WT_in_moving_frame(const core::Pose& X_WF, double r) const;

  const core::Vec3& p_A_AB() const { return p_A_AB_; }  // (x, y, z): p_B − p_A in A
  double psi_rad() const { return psi_; }
  double theta_rad() const { return theta_; }
  double phi_rad() const { return phi_; }
  /// k in A: the fixed axis the approach vector turns about.
  core::Vec3 k_A() const;
  const core::Pose& X_FA() const { return X_FA_; }

 private:
  core::Pose X_FA_;
  core::Vec3 p_A_AB_;
  double psi_ = 0.0, theta_ = 0.0, phi_ = 0.0;
};

}  // namespace trackgrasp::control

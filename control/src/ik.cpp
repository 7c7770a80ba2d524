// PUMA 560 closed-form inverse kinematics (ik.hpp; derivation in docs/control.md).
#include "trackgrasp/control/ik.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Vec3;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Joint values exactly on a limit (FK of a nominal pose, a value read back from a CSV) must
// count as inside it despite the last bit of rounding in the 2π shifts.
constexpr double kLimitTolRad = 1e-12;

bool inside_limits(double q, int joint) {
  const JointLimits& l = kPuma560Joints[static_cast<std::size_t>(joint)];
  return q >= l.min_rad - kLimitTolRad && q <= l.max_rad + kLimitTolRad;
}

bool all_finite(const core::Pose& X) { return X.matrix().allFinite(); }

bool all_finite(const JointVector& q) {
  return std::all_of(q.begin(), q.end(), [](double v) { return std::isfinite(v); });
}

// Each joint of q_current as its in-limits representative when it has one (ik.hpp).
JointVector canonical_reference(const JointVector& q_current) {
  JointVector ref;
  for (int i = 0; i < 6; ++i) {
    const double c = std::isfinite(q_current[i]) ? q_current[i] : 0.0;
    ref[i] = wrap_into_limits(c, i, c);
  }
  return ref;
}

// The wrist-centre geometry shared by all solutions of one pose (ik.hpp's q1..q3 equations).
struct ArmGeometry {
  double d3, a2, a3, d4;
  double l;     // elbow to wrist centre, √(a3² + d4²)
  double beta;  // that vector's angle from link 3's x axis, atan2(d4, a3)
};

const ArmGeometry& arm_geometry() {
  static const ArmGeometry g = [] {
    ArmGeometry a;
    a.d3 = kPuma560Dh[2].d_m;
    a.a2 = kPuma560Dh[1].a_m;
    a.a3 = kPuma560Dh[2].a_m;
    a.d4 = kPuma560Dh[3].d_m;
    a.l = std::hypot(a.a3, a.d4);
    a.beta = std::atan2(a.d4, a.a3);
    return a;
  }();
  return g;
}

// R_S3 = Rz(q1)·Rx(π/2)·Rz(q2 + q3)·Rx(−π/2) (α2 = 0, so q2 and q3 add). With x1 = (c1, s1, 0),
// y1 = (0, 0, 1), z1 = (s1, −c1, 0): x3 = c23·x1 + s23·y1, y3 = −z1, z3 = −s23·x1 + c23·y1.
Mat3 rotation_s3(double q1, double q23) {
  const double c1 = std::cos(q1), s1 = std::sin(q1);
  const double c23 = std::cos(q23), s23 = std::sin(q23);
  Mat3 R;
  R << c23 * c1, -s1, -s23 * c1,  //
      c23 * s1, c1, -s23 * s1,    //
      s23, 0.0, c23;
  return R;
}

// q6 once q4 and q5 are fixed: M = Rz(q4)·Ry(−q5)·Rz(q6), so M's first column is
// c6·P₀ + s6·P₁ with P = Rz(q4)·Ry(−q5). Taking q6 from the residual (not from M31, M32 / s5)
// absorbs any error in q4, which atan2(M23, M13) has when s5 is small: the product stays exact.
double q6_from_residual(const Mat3& M, double q4, double q5) {
  const double c4 = std::cos(q4), s4 = std::sin(q4);
  const double cb = std::cos(q5), sb = -std::sin(q5);  // b = −q5
  const Vec3 P0(c4 * cb, s4 * cb, -sb);
  const Vec3 P1(-s4, c4, 0.0);
  return std::atan2(P1.dot(M.col(0)), P0.dot(M.col(0)));
}

void wrap_and_check_limits(IkSolution& s, const JointVector& ref) {
  s.limits_violated = 0;
  for (int i = 0; i < 6; ++i) {
    bool inside = false;
    s.q[i] = wrap_into_limits(s.q[i], i, ref[i], &inside);
    if (!inside) s.limits_violated |= static_cast<std::uint8_t>(1u << i);
  }
}

// The wrist centre's reach (ik.hpp's q1..q3 equations): the shoulder's horizontal distance
// against the offset d3, the shoulder-to-wrist distance against the stretched and folded arm.
struct ArmReach {
  IkStatus status = IkStatus::kOk;  // an out-of-reach status: no solution
  bool shoulder_singular = false;   // r = 0: both arm branches give the same q1
  bool elbow_singular = false;      // stretched or folded: both elbows the same
  double r_abs = 0.0;               // |r|, the arm plane's horizontal coordinate
  double phi_abs = 0.0;             // |φ|, the elbow's angle from the stretched arm
};

ArmReach arm_reach(const Vec3& p, double tol) {
  const ArmGeometry& g = arm_geometry();
  ArmReach a;
  // Shoulder: the horizontal distance from axis 1 against the offset d3.
  const double rho = std::hypot(p.x(), p.y());
  if (rho < g.d3 - tol) {
    a.status = IkStatus::kOutOfReachInsideShoulderCylinder;
    return a;
  }
  if (rho <= g.d3 + tol) {
    a.shoulder_singular = true;
  } else {
    a.r_abs = std::sqrt((rho - g.d3) * (rho + g.d3));
  }

  // Elbow: the shoulder-to-wrist distance in the arm plane against the stretched/folded arm.
  const double w = std::hypot(a.r_abs, p.z());
  const double w_max = g.a2 + g.l, w_min = std::abs(g.l - g.a2);
  if (w > w_max + tol) {
    a.status = IkStatus::kOutOfReachBeyondStretchedArm;
    return a;
  }
  if (w < w_min - tol) {
    a.status = IkStatus::kOutOfReachFoldedArm;
    return a;
  }
  double cos_phi = (w * w - g.a2 * g.a2 - g.l * g.l) / (2.0 * g.a2 * g.l);
  if (w >= w_max - tol) {
    cos_phi = 1.0;  // stretched; within tol beyond it, put on it
    a.elbow_singular = true;
  } else if (w <= w_min + tol) {
    cos_phi = -1.0;  // folded
    a.elbow_singular = true;
  }
  a.phi_abs = std::acos(std::clamp(cos_phi, -1.0, 1.0));
  return a;
}

// One arm/elbow branch of the solutions: q1..q3 and the flags.
struct ArmBranch {
  Arm arm;
  Elbow elbow;
  double q1, q2, q3;
};

// The wrist solutions (q4..q6) of a branch whose R_36 is M, appended to out: one at a wrist
// singularity, else the no-flip and the flip solution.
void add_wrist_solutions(IkSolutions& out, const ArmBranch& b, const Mat3& M,
                         const JointVector& ref, const IkOptions& options) {
  const Arm arm = b.arm;
  const Elbow elbow = b.elbow;
  const double q1 = b.q1, q2 = b.q2, q3 = b.q3;
  const double s5_abs = std::hypot(M(0, 2), M(1, 2));
  if (s5_abs <= options.wrist_singular_tol) {
    // q5 = 0 (or π): only q4 ± q6 is defined. Keep q4 where it is (PUMA560.md), take q5 from
    // Rz(−q4)·M = Ry(−q5)·Rz(q6) and put the rest into q6.
    IkSolution& s = out.solution[static_cast<std::size_t>(out.count++)];
    const JointLimits& l4 = kPuma560Joints[3];
    const double q4 = std::clamp(ref[3], l4.min_rad, l4.max_rad);
    const double c4 = std::cos(q4), s4 = std::sin(q4);
    const double m02 = c4 * M(0, 2) + s4 * M(1, 2);  // (Rz(−q4)·M)(0, 2) = sin(−q5)
    const double q5 = -std::atan2(m02, M(2, 2));
    s.q = {q1, q2, q3, q4, q5, q6_from_residual(M, q4, q5)};
    s.arm = arm;
    s.elbow = elbow;
    s.wrist = Wrist::kNoFlip;
    s.wrist_singular = true;
    wrap_and_check_limits(s, ref);
    return;
  }
  // No flip (Corke's n4 = +1): q5 < 0, so M13 = −c4·s5 and M23 = −s4·s5 give (c4, s4) along
  // (M13, M23).
  const double q5 = -std::atan2(s5_abs, M(2, 2));
  const double q4 = std::atan2(M(1, 2), M(0, 2));
  const double q6 = q6_from_residual(M, q4, q5);
  for (int iw = 0; iw < 2; ++iw) {
    IkSolution& s = out.solution[static_cast<std::size_t>(out.count++)];
    s.q = iw == 0 ? JointVector{q1, q2, q3, q4, q5, q6}
                  : JointVector{q1, q2, q3, q4 + std::numbers::pi, -q5, q6 + std::numbers::pi};
    s.arm = arm;
    s.elbow = elbow;
    s.wrist = iw == 0 ? Wrist::kNoFlip : Wrist::kFlip;
    s.wrist_singular = false;
    wrap_and_check_limits(s, ref);
  }
}

}  // namespace

std::string_view to_string(IkStatus status) {
  switch (status) {
    case IkStatus::kOk:
      return "ok";
    case IkStatus::kOutOfReachInsideShoulderCylinder:
      return "out_of_reach_inside_shoulder_cylinder";
    case IkStatus::kOutOfReachBeyondStretchedArm:
      return "out_of_reach_beyond_stretched_arm";
    case IkStatus::kOutOfReachFoldedArm:
      return "out_of_reach_folded_arm";
    case IkStatus::kSingularShoulder:
      return "singular_shoulder";
    case IkStatus::kSingularElbow:
      return "singular_elbow";
    case IkStatus::kSingularWrist:
      return "singular_wrist";
    case IkStatus::kNoSolutionWithinLimits:
      return "no_solution_within_limits";
    case IkStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

std::string_view to_string(Arm arm) { return arm == Arm::kRight ? "right" : "left"; }
std::string_view to_string(Elbow elbow) { return elbow == Elbow::kUp ? "up" : "down"; }
std::string_view to_string(Wrist wrist) { return wrist == Wrist::kNoFlip ? "noflip" : "flip"; }

double wrap_into_limits(double q_rad, int joint, double reference_rad, bool* inside) {
  // The representative nearest the reference, then its neighbours: with every range below 4π
  // (the widest, q6, spans 532°) one of the three is inside whenever any is.
  const double base = q_rad - kTwoPi * std::round((q_rad - reference_rad) / kTwoPi);
  double best = base;
  bool found = false;
  for (const double cand : {base, base - kTwoPi, base + kTwoPi}) {
    if (!inside_limits(cand, joint)) continue;
    if (!found || std::abs(cand - reference_rad) < std::abs(best - reference_rad)) best = cand;
    found = true;
  }
  if (inside != nullptr) *inside = found;
  return best;
}

IkSolutions puma560_ik(const core::Pose& X_ST6, const JointVector& q_current,
                       const IkOptions& options) {
  IkSolutions out;
  if (!all_finite(X_ST6) || !all_finite(q_current)) {
    out.status = IkStatus::kInvalidInput;
    return out;
  }
  const ArmGeometry& g = arm_geometry();
  const JointVector ref = canonical_reference(q_current);
  const Vec3 p = X_ST6.translation();
  const Mat3& R = X_ST6.linear();
  const ArmReach reach = arm_reach(p, options.reach_tol_m);
  if (reach.status != IkStatus::kOk) {
    out.status = reach.status;
    return out;
  }
  out.status = reach.shoulder_singular ? IkStatus::kSingularShoulder
               : reach.elbow_singular  ? IkStatus::kSingularElbow
                                       : IkStatus::kOk;

  const double theta = std::atan2(p.y(), p.x());  // ρ ≥ d3 − tol > 0 here
  const int n_arms = reach.shoulder_singular ? 1 : 2;
  const int n_elbows = reach.elbow_singular ? 1 : 2;
  for (int ia = 0; ia < n_arms; ++ia) {
    const Arm arm = ia == 0 ? Arm::kRight : Arm::kLeft;
    const double sign_r = arm == Arm::kRight ? 1.0 : -1.0;
    const double q1 = theta + std::atan2(g.d3, sign_r * reach.r_abs);
    // The arm plane's horizontal coordinate from q1 itself (Corke's V114), consistent to the
    // last bit with the q1 that FK will use.
    const double r = p.x() * std::cos(q1) + p.y() * std::sin(q1);
    for (int ie = 0; ie < n_elbows; ++ie) {
      const Elbow elbow = ie == 0 ? Elbow::kUp : Elbow::kDown;
      // Elbow up = above the shoulder-wrist line; for the right arm (r > 0) that is φ < 0, and
      // the left arm sees the plane from behind, so the sign turns round.
      const double phi = (elbow == Elbow::kUp ? -sign_r : sign_r) * reach.phi_abs;
      const double q2 =
          std::atan2(p.z(), r) - std::atan2(g.l * std::sin(phi), g.a2 + g.l * std::cos(phi));
      // q3 from the elbow-to-wrist direction rather than φ − β: exact in position even where
      // acos is ill-conditioned (near the stretched arm) or the pose was clamped onto it.
      const double gamma = std::atan2(p.z() - g.a2 * std::sin(q2), r - g.a2 * std::cos(q2));
      const double q3 = gamma - q2 - g.beta;
      const Mat3 M = rotation_s3(q1, q2 + q3).transpose() * R;  // R_36
      add_wrist_solutions(out, ArmBranch{arm, elbow, q1, q2, q3}, M, ref, options);
    }
  }
  return out;
}

IkChoice puma560_select_nearest(const IkSolutions& all, const JointVector& q_current,
                                const IkOptions& options) {
  IkChoice c;
  for (int i = 0; i < 6; ++i) c.q[i] = std::isfinite(q_current[i]) ? q_current[i] : 0.0;
  c.n_solutions = all.count;
  if (all.count == 0) {
    c.status = all.status == IkStatus::kOk ? IkStatus::kNoSolutionWithinLimits : all.status;
    return c;
  }
  const JointVector ref = canonical_reference(q_current);
  double best_d2 = std::numeric_limits<double>::infinity();
  JointVector best_q{};
  for (int k = 0; k < all.count; ++k) {
    const IkSolution& s = all.solution[static_cast<std::size_t>(k)];
    // Re-wrapped against this q_current (the solutions may come from another one).
    JointVector q;
    bool ok = true;
    double d2 = 0.0;
    for (int i = 0; i < 6; ++i) {
      bool inside = false;
      q[i] = wrap_into_limits(s.q[i], i, ref[i], &inside);
      ok = ok && inside;
      const double e = options.weight[i] * (q[i] - ref[i]);
      d2 += e * e;
    }
    if (!ok) continue;
    ++c.n_within_limits;
    if (d2 < best_d2) {
      best_d2 = d2;
      best_q = q;
      c.index = k;
    }
  }
  if (c.index < 0) {
    c.status = IkStatus::kNoSolutionWithinLimits;
    return c;
  }
  c.q = best_q;
  c.distance = std::sqrt(best_d2);
  if (all.status != IkStatus::kOk) {
    c.status = all.status;
  } else if (all.solution[static_cast<std::size_t>(c.index)].wrist_singular) {
    c.status = IkStatus::kSingularWrist;
  } else {
    c.status = IkStatus::kOk;
  }
  return c;
}

IkChoice puma560_ik_nearest(const core::Pose& X_ST6, const JointVector& q_current,
                            const IkOptions& options) {
  return puma560_select_nearest(puma560_ik(X_ST6, q_current, options), q_current, options);
}

}  // namespace trackgrasp::control

// The PUMA 560's closed-form inverse kinematics (control/ik.hpp) against its forward kinematics.
#include "trackgrasp/control/ik.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Pose;
using core::Vec3;

// PUMA560.md: a correct IK round-trips to about 1e-12; the issue asks for 1e-9 (m and the
// rotation's entries, which are unitless direction cosines).
constexpr double kRoundTripTol = 1e-9;
// Joint angles are only as good as atan2 of quantities of size s5 (the wrist) and the reach
// margin (the elbow) allow; away from both, 1e-7 rad is generous.
constexpr double kJointTol = 1e-7;
constexpr std::uint32_t kSeed = 20240607;

const double kD3 = kPuma560Dh[2].d_m;
const double kA2 = kPuma560Dh[1].a_m;
const double kA3 = kPuma560Dh[2].a_m;
const double kD4 = kPuma560Dh[3].d_m;
const double kBeta = std::atan2(kD4, kA3);

JointVector random_q(std::mt19937& rng) {
  JointVector q;
  for (std::size_t i = 0; i < 6; ++i) {
    std::uniform_real_distribution<double> d(kPuma560Joints[i].min_rad, kPuma560Joints[i].max_rad);
    q[i] = d(rng);
  }
  return q;
}

double pose_error(const Pose& A, const Pose& B) {
  return (A.matrix() - B.matrix()).topRows<3>().cwiseAbs().maxCoeff();
}

double angle_diff(double a, double b) { return std::remainder(a - b, 2.0 * std::numbers::pi); }

double joint_diff(const JointVector& a, const JointVector& b) {
  double m = 0.0;
  for (int i = 0; i < 6; ++i) m = std::max(m, std::abs(angle_diff(a[i], b[i])));
  return m;
}

bool finite(const JointVector& q) {
  return std::all_of(q.begin(), q.end(), [](double v) { return std::isfinite(v); });
}

// The branch flags of q from their geometric definitions (ik.hpp), independent of the solver:
// r is the wrist centre's coordinate along the arm plane's horizontal x1, and the elbow is up
// when it lies above the shoulder-wrist line seen with the wrist ahead.
struct Flags {
  Arm arm;
  Elbow elbow;
  Wrist wrist;
};
Flags flags_of(const JointVector& q) {
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double c23 = std::cos(q[1] + q[2]), s23 = std::sin(q[1] + q[2]);
  const double r = kA2 * c2 + kA3 * c23 - kD4 * s23;
  const double z = kA2 * s2 + kA3 * s23 + kD4 * c23;
  const double cross = r * (kA2 * s2) - z * (kA2 * c2);  // (r, z) × elbow
  Flags f;
  f.arm = r > 0 ? Arm::kRight : Arm::kLeft;
  f.elbow = (r > 0 ? cross : -cross) > 0 ? Elbow::kUp : Elbow::kDown;
  f.wrist = std::remainder(q[4], 2.0 * std::numbers::pi) > 0 ? Wrist::kFlip : Wrist::kNoFlip;
  return f;
}

void expect_all_round_trip(const IkSolutions& all, const Pose& X, const std::string& what) {
  for (int k = 0; k < all.count; ++k) {
    const IkSolution& s = all.solution[static_cast<std::size_t>(k)];
    EXPECT_TRUE(finite(s.q)) << what << ", solution " << k;
    EXPECT_LT(pose_error(puma560_fk(s.q), X), kRoundTripTol) << what << ", solution " << k;
  }
}

TEST(Puma560InverseKinematics, EverySolutionOf2000RandomPosesRoundTripsThroughFk) {
  std::mt19937 rng(kSeed);
  int regular = 0;
  for (int n = 0; n < 2000; ++n) {
    const JointVector q = random_q(rng);
    const Pose X = puma560_fk(q);
    const IkSolutions all = puma560_ik(X, q);
    SCOPED_TRACE("seed " + std::to_string(kSeed) + ", sample " + std::to_string(n));
    ASSERT_GT(all.count, 0) << to_string(all.status);
    expect_all_round_trip(all, X, "random");
    if (all.status != IkStatus::kOk || std::abs(std::sin(q[4])) < 1e-6) continue;
    ++regular;
    EXPECT_EQ(all.count, 8);
    // The generating q is one of them, with the flags its geometry says.
    int found = -1;
    for (int k = 0; k < all.count; ++k)
      if (joint_diff(all.solution[static_cast<std::size_t>(k)].q, q) < kJointTol) found = k;
    ASSERT_GE(found, 0) << "q not among the solutions";
    const IkSolution& s = all.solution[static_cast<std::size_t>(found)];
    const Flags f = flags_of(q);
    EXPECT_EQ(s.arm, f.arm);
    EXPECT_EQ(s.elbow, f.elbow);
    EXPECT_EQ(s.wrist, f.wrist);
    EXPECT_TRUE(s.within_limits());
    // All 8 are distinct and carry all 8 flag combinations.
    int combos = 0;
    for (int k = 0; k < all.count; ++k) {
      const IkSolution& a = all.solution[static_cast<std::size_t>(k)];
      combos |= 1 << (4 * int(a.arm) + 2 * int(a.elbow) + int(a.wrist));
      const Flags g = flags_of(a.q);
      EXPECT_EQ(a.arm, g.arm) << "solution " << k;
      EXPECT_EQ(a.elbow, g.elbow) << "solution " << k;
      EXPECT_EQ(a.wrist, g.wrist) << "solution " << k;
      for (int j = 0; j < k; ++j)
        EXPECT_GT(joint_diff(a.q, all.solution[static_cast<std::size_t>(j)].q), 1e-6);
    }
    EXPECT_EQ(combos, 0xff);
    // Seeded with q itself, the choice is q.
    const IkChoice c = puma560_select_nearest(all, q);
    EXPECT_EQ(c.status, IkStatus::kOk);
    EXPECT_EQ(c.index, found);
    EXPECT_LT(joint_diff(c.q, q), kJointTol);
    EXPECT_LT(c.distance, kJointTol);
  }
  EXPECT_GT(regular, 1990);  // nearly all random poses are regular
}

TEST(Puma560InverseKinematics, WristSingularNominalPosesKeepTheCurrentQ4) {
  // qz, qr and qs have q5 = 0 (PUMA560.md): only q4 + q6 is defined.
  for (const JointVector& nominal : {kPuma560Qz, kPuma560Qr, kPuma560Qs}) {
    const Pose X = puma560_fk(nominal);
    JointVector current = nominal;
    current[3] = 0.3;  // the wrist's q4 now
    const IkSolutions all = puma560_ik(X, current);
    expect_all_round_trip(all, X, "nominal");
    const IkChoice c = puma560_select_nearest(all, current);
    EXPECT_EQ(c.status, IkStatus::kSingularWrist);
    ASSERT_GE(c.index, 0);
    EXPECT_TRUE(all.solution[static_cast<std::size_t>(c.index)].wrist_singular);
    EXPECT_NEAR(c.q[3], 0.3, 1e-15) << "q4 kept";
    EXPECT_NEAR(c.q[3] + c.q[5], 0.0, 1e-12) << "the rotation about the approach went into q6";
    EXPECT_NEAR(c.q[4], 0.0, 1e-12);
    EXPECT_LT(joint_diff({c.q[0], c.q[1], c.q[2], 0, 0, 0},
                         {nominal[0], nominal[1], nominal[2], 0, 0, 0}),
              kJointTol);
    EXPECT_LT(pose_error(puma560_fk(c.q), X), kRoundTripTol);
  }
}

TEST(Puma560InverseKinematics, StretchedArmIsElbowSingularWithOneElbowPerArm) {
  // Fully stretched: q3 = −β puts the elbow-to-wrist vector along link 2 (puma560_test).
  const JointVector q = {0.2, 0.3, -kBeta, 0.1, 0.5, 0.2};
  const Pose X = puma560_fk(q);
  const IkSolutions all = puma560_ik(X, q);
  EXPECT_EQ(all.status, IkStatus::kSingularElbow);
  EXPECT_EQ(all.count, 4);  // 2 arms x 1 elbow x 2 wrists
  expect_all_round_trip(all, X, "stretched");
  const IkChoice c = puma560_select_nearest(all, q);
  EXPECT_EQ(c.status, IkStatus::kSingularElbow);
  EXPECT_LT(joint_diff(c.q, q), kJointTol);

  // Just beyond the stretched arm, within reach_tol_m: put on the boundary, still singular.
  Pose X_far = X;
  const Vec3 p = X.translation();
  const Vec3 dir(p.x() - kD3 * std::sin(0.2), p.y() + kD3 * std::cos(0.2), p.z());  // in plane
  X_far.translation() = p + 0.5e-10 * dir.normalized();
  const IkSolutions near_all = puma560_ik(X_far, q);
  EXPECT_EQ(near_all.status, IkStatus::kSingularElbow);
  expect_all_round_trip(near_all, X_far, "just beyond");
  // 1 µm beyond: out of reach.
  X_far.translation() = p + 1e-6 * dir.normalized();
  EXPECT_EQ(puma560_ik(X_far, q).status, IkStatus::kOutOfReachBeyondStretchedArm);
}

TEST(Puma560InverseKinematics, WristCentreOnTheShoulderCylinderIsShoulderSingular) {
  // ρ = d3: r = 0 in the arm plane, the two arms merge (PUMA560.md). Any height within reach.
  const double q1 = 0.4;
  Pose X = core::make_pose(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix(),
                           Vec3(kD3 * std::sin(q1), -kD3 * std::cos(q1), 0.5));
  const IkSolutions all = puma560_ik(X, kPuma560Qz);
  EXPECT_EQ(all.status, IkStatus::kSingularShoulder);
  EXPECT_EQ(all.count, 4);  // the right arm's 2 elbows x 2 wrists
  expect_all_round_trip(all, X, "shoulder");
  for (int k = 0; k < all.count; ++k) {
    EXPECT_EQ(all.solution[static_cast<std::size_t>(k)].arm, Arm::kRight);
    EXPECT_NEAR(all.solution[static_cast<std::size_t>(k)].q[0], q1, 1e-12);
  }
  const IkChoice c = puma560_select_nearest(all, kPuma560Qz);
  EXPECT_EQ(c.status, IkStatus::kSingularShoulder);
  EXPECT_LT(pose_error(puma560_fk(c.q), X), kRoundTripTol);
}

TEST(Puma560InverseKinematics, UnreachablePosesReturnTheirStatusAndNoSolution) {
  const Mat3 R = Eigen::AngleAxisd(2.0, Vec3::UnitY()).toRotationMatrix();
  const JointVector current = {0.1, 0.2, -0.3, 0.4, 0.5, 0.6};
  struct Case {
    Vec3 p;
    IkStatus status;
  };
  for (const Case& k : {
           Case{Vec3(0.05, 0.02, 0.3), IkStatus::kOutOfReachInsideShoulderCylinder},
           Case{Vec3(0.0, 0.1500, -0.2), IkStatus::kOutOfReachInsideShoulderCylinder},
           Case{Vec3(1.0, 0.0, 0.2), IkStatus::kOutOfReachBeyondStretchedArm},
           Case{Vec3(0.3, -0.3, 0.8), IkStatus::kOutOfReachBeyondStretchedArm},
           // On the cylinder and level with the shoulder: within 0.48 mm of it in the plane.
           Case{Vec3(0.0, -kD3, 1e-4), IkStatus::kOutOfReachFoldedArm},
       }) {
    const IkSolutions all = puma560_ik(core::make_pose(R, k.p), current);
    EXPECT_EQ(all.status, k.status) << k.p.transpose();
    EXPECT_EQ(all.count, 0);
    const IkChoice c = puma560_select_nearest(all, current);
    EXPECT_EQ(c.status, k.status);
    EXPECT_FALSE(ik_status_has_joints(c.status));
    EXPECT_EQ(c.q, current) << "hold where it is";
    EXPECT_EQ(c.index, -1);
  }
}

TEST(Puma560InverseKinematics, NoSolutionWithinTheLimitsIsReportedAndHolds) {
  // A pose of a q outside the limits (q2 = −97°: the upper arm pointing down below −45°) that
  // no q inside them reaches: every one of its 8 solutions breaks q2's or q5's limits. (Found by
  // a search over random joint vectors; the wrist centre is low and near, (0.30, −0.27, −0.41).)
  const JointVector current = kPuma560Qz;
  const Pose X = puma560_fk({-0.355, -1.699, 0.216, 2.601, -0.269, -0.435});
  const IkSolutions all = puma560_ik(X, current);
  ASSERT_GT(all.count, 0) << to_string(all.status);
  expect_all_round_trip(all, X, "outside the limits");
  for (int k = 0; k < all.count; ++k)
    EXPECT_FALSE(all.solution[static_cast<std::size_t>(k)].within_limits()) << k;
  const IkChoice c = puma560_select_nearest(all, current);
  EXPECT_EQ(c.status, IkStatus::kNoSolutionWithinLimits);
  EXPECT_EQ(c.n_within_limits, 0);
  EXPECT_EQ(c.n_solutions, all.count);
  EXPECT_EQ(c.q, current);
}

TEST(Puma560InverseKinematics, NeverReturnsNanForAnyPoseOrInput) {
  std::mt19937 rng(kSeed + 1);
  std::uniform_real_distribution<double> pos(-1.2, 1.2);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int n = 0; n < 20000; ++n) {
    const Eigen::Quaterniond qr(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    // Positions everywhere, and some exactly on the special surfaces.
    Vec3 p(pos(rng), pos(rng), pos(rng));
    if (n % 7 == 0) p.head<2>() *= kD3 / p.head<2>().norm();
    if (n % 11 == 0) p.setZero();
    if (n % 13 == 0) p = Vec3(0, 0, pos(rng));  // on axis 1
    const IkChoice c =
        puma560_ik_nearest(core::make_pose(qr.normalized().toRotationMatrix(), p), random_q(rng));
    ASSERT_TRUE(finite(c.q)) << "seed " << kSeed + 1 << ", sample " << n;
    ASSERT_TRUE(std::isfinite(c.distance));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Pose bad = puma560_fk(kPuma560Qn);
  bad.translation().x() = nan;
  const IkChoice c = puma560_ik_nearest(bad, kPuma560Qz);
  EXPECT_EQ(c.status, IkStatus::kInvalidInput);
  EXPECT_TRUE(finite(c.q));
  const IkChoice d = puma560_ik_nearest(puma560_fk(kPuma560Qz), {nan, 0, 0, 0, 0, 0});
  EXPECT_EQ(d.status, IkStatus::kInvalidInput);
  EXPECT_TRUE(finite(d.q));
}

TEST(Puma560InverseKinematics, ASeedOutsideTheLimitsIsReadAsItsInLimitsEquivalent) {
  // qn has q3 = π, outside q3's limits; −π is the same joint position and inside them.
  const IkChoice c = puma560_ik_nearest(puma560_fk(kPuma560Qn), kPuma560Qn);
  EXPECT_EQ(c.status, IkStatus::kOk);
  EXPECT_NEAR(c.q[2], -std::numbers::pi, 1e-9);
  EXPECT_LT(joint_diff(c.q, kPuma560Qn), kJointTol);
  EXPECT_LT(c.distance, kJointTol);
}

TEST(Puma560InverseKinematics, JointSixTakesTheRepresentativeNearestTheCurrentValue) {
  // q6 spans 532°: 200° and −160° are both inside, and the choice follows the current q6.
  JointVector q = {0.1, 0.6, -1.2, 0.3, 0.8, 200.0 * std::numbers::pi / 180.0};
  const Pose X = puma560_fk(q);
  EXPECT_NEAR(puma560_ik_nearest(X, q).q[5], q[5], kJointTol);
  JointVector q_low = q;
  q_low[5] -= 2.0 * std::numbers::pi;
  EXPECT_NEAR(puma560_ik_nearest(X, q_low).q[5], q_low[5], kJointTol);
  bool inside = false;
  EXPECT_NEAR(wrap_into_limits(3.0, 5, -3.0, &inside), 3.0 - 2.0 * std::numbers::pi, 1e-15);
  EXPECT_TRUE(inside);
  EXPECT_NEAR(wrap_into_limits(3.0, 0, 0.0, &inside), 3.0, 1e-15);  // 172° > q1's 160°
  EXPECT_FALSE(inside);
  EXPECT_NEAR(wrap_into_limits(-3.0, 1, 0.0, &inside), 2.0 * std::numbers::pi - 3.0, 1e-15);
  EXPECT_TRUE(inside) << "q2's range −45…225° holds −172° as 188°";
}

TEST(Puma560InverseKinematics, StatusNamesAreSnakeCase) {
  EXPECT_EQ(to_string(IkStatus::kOk), "ok");
  EXPECT_EQ(to_string(IkStatus::kOutOfReachInsideShoulderCylinder),
            "out_of_reach_inside_shoulder_cylinder");
  EXPECT_EQ(to_string(IkStatus::kOutOfReachBeyondStretchedArm),
            "out_of_reach_beyond_stretched_arm");
  EXPECT_EQ(to_string(IkStatus::kSingularWrist), "singular_wrist");
  EXPECT_EQ(to_string(IkStatus::kSingularShoulder), "singular_shoulder");
  EXPECT_EQ(to_string(IkStatus::kSingularElbow), "singular_elbow");
  EXPECT_EQ(to_string(IkStatus::kNoSolutionWithinLimits), "no_solution_within_limits");
}

}  // namespace
}  // namespace trackgrasp::control

#include "trackgrasp/control/puma560.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Pose;
using core::Vec3;

// PUMA560.md's values are printed to 1e-6 m at most; its exact ones (qz, qr, qs: sums of table
// entries) are checked to 1e-9 m, qn to its printed precision.
constexpr double kExactTol = 1e-9;
constexpr double kPrintedTol = 1e-6;  // qn's position is printed with 6 decimals
constexpr double kChainTol = 1e-12;   // products of a few unit-sized matrices

void expect_pose(const Pose& X, const Mat3& R, const Vec3& p, double tol, const char* name) {
  SCOPED_TRACE(name);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(X.linear()(r, c), R(r, c), kExactTol) << r << "," << c;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(X.translation()[i], p[i], tol) << "p[" << i << "]";
}

Mat3 rows(double a, double b, double c, double d, double e, double f, double g, double h,
          double i) {
  Mat3 R;
  R << a, b, c, d, e, f, g, h, i;
  return R;
}

// A_i from Eigen's primitive transforms, independent of the multiplied-out dh_transform().
Pose dh_reference(const DhRow& row, double theta) {
  Pose X = Pose::Identity();
  X.rotate(Eigen::AngleAxisd(theta, Vec3::UnitZ()));
  X.translate(Vec3(0, 0, row.d_m));
  X.translate(Vec3(row.a_m, 0, 0));
  X.rotate(Eigen::AngleAxisd(row.alpha_rad, Vec3::UnitX()));
  return X;
}

JointVector random_q(std::mt19937& rng) {
  JointVector q;
  for (int i = 0; i < 6; ++i) {
    std::uniform_real_distribution<double> d(kPuma560Joints[i].min_rad, kPuma560Joints[i].max_rad);
    q[i] = d(rng);
  }
  return q;
}

TEST(Puma560Fk, ZeroPoseQzMatchesTheReferenceTable) {
  expect_pose(puma560_fk(kPuma560Qz), Mat3::Identity(), Vec3(0.4521, -0.15005, 0.4318), kExactTol,
              "qz");
}

TEST(Puma560Fk, ReadyPoseQrMatchesTheReferenceTable) {
  expect_pose(puma560_fk(kPuma560Qr), Mat3::Identity(), Vec3(0.0203, -0.15005, 0.8636), kExactTol,
              "qr");
}

TEST(Puma560Fk, StretchedPoseQsMatchesTheReferenceTable) {
  expect_pose(puma560_fk(kPuma560Qs), rows(0, 0, 1, 0, 1, 0, -1, 0, 0),
              Vec3(0.8636, -0.15005, -0.0203), kExactTol, "qs");
}

TEST(Puma560Fk, NominalPoseQnMatchesTheReferenceTable) {
  expect_pose(puma560_fk(kPuma560Qn), rows(0, 0, 1, 0, 1, 0, -1, 0, 0),
              Vec3(0.596303, -0.15005, -0.014354), kPrintedTol, "qn");
  // And to 1e-9 against the closed form in the arm plane (x forward, z up; q1 = 0): link 2
  // points at q2 = 45°, link 3's x axis at q2 + q3 = 225° and its z axis (d4's direction, α3 =
  // −90°) at 225° + 90° = 315°, i.e. (s, −c): p = a2·(c, s) + a3·(−c, −s) + d4·(s, −c).
  const double c = std::cos(std::numbers::pi / 4), s = std::sin(std::numbers::pi / 4);
  const double a2 = 0.4318, a3 = 0.0203, d4 = 0.4318;
  EXPECT_NEAR(puma560_fk(kPuma560Qn).translation().x(), a2 * c - a3 * c + d4 * s, kExactTol);
  EXPECT_NEAR(puma560_fk(kPuma560Qn).translation().z(), a2 * s - a3 * s - d4 * c, kExactTol);
}

TEST(Puma560Fk, LinkFramesChainByTheDhTransforms) {
  std::mt19937 rng(20240601);
  for (int n = 0; n < 200; ++n) {
    const JointVector q = random_q(rng);
    const auto X_SL = puma560_link_poses(q);
    EXPECT_TRUE(X_SL[0].isApprox(Pose::Identity(), 0.0)) << "seed 20240601, sample " << n;
    for (int i = 1; i <= 6; ++i) {
      const Pose expected = X_SL[i - 1] * dh_reference(kPuma560Dh[i - 1], q[i - 1]);
      EXPECT_LT((X_SL[i].matrix() - expected.matrix()).cwiseAbs().maxCoeff(), kChainTol)
          << "link " << i << ", seed 20240601, sample " << n;
    }
    EXPECT_TRUE(puma560_fk(q).matrix() == X_SL[6].matrix()) << "fk is the last link frame";
  }
}

TEST(Puma560Fk, DhTransformEqualsRzTzTxRxProduct) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-4.0, 4.0);
  for (const DhRow& row : kPuma560Dh)
    for (int n = 0; n < 20; ++n) {
      const double theta = angle(rng);
      EXPECT_LT((dh_transform(row, theta).matrix() - dh_reference(row, theta).matrix())
                    .cwiseAbs()
                    .maxCoeff(),
                kChainTol);
    }
}

TEST(Puma560Fk, WristCentreDependsOnTheFirstThreeJointsOnly) {
  // a4 = a5 = a6 = d5 = d6 = 0 (PUMA560.md): the T6 origin is the wrist centre.
  std::mt19937 rng(11);
  for (int n = 0; n < 50; ++n) {
    JointVector q = random_q(rng);
    const Vec3 p = puma560_fk(q).translation();
    const JointVector other = random_q(rng);
    q[3] = other[3];
    q[4] = other[4];
    q[5] = other[5];
    EXPECT_LT((puma560_fk(q).translation() - p).norm(), kChainTol) << "seed 11, sample " << n;
  }
}

TEST(Puma560Fk, WristCentreStaysBetweenTheShoulderCylinderAndTheStretchedArm) {
  // The reach bounds used to place the track (PUMA560.md): for every q the wrist centre lies at
  // ρ ≥ d3 from axis 1 (the arm plane is offset by d3), and within the stretched arm of the
  // shoulder measured in that plane: √(ρ² − d3² + z²) ≤ a2 + √(a3² + d4²).
  std::mt19937 rng(13);
  constexpr double kTol = 1e-12;
  for (int n = 0; n < 2000; ++n) {
    const Vec3 p = puma560_fk(random_q(rng)).translation();
    const double rho2 = p.x() * p.x() + p.y() * p.y();
    const double d3 = kPuma560ShoulderOffsetM;
    EXPECT_GE(std::sqrt(rho2), d3 - kTol);
    EXPECT_LE(std::sqrt(rho2 - d3 * d3 + p.z() * p.z()), puma560_stretched_reach_m() + kTol);
  }
  EXPECT_NEAR(puma560_stretched_reach_m(), 0.86408, 1e-5);  // PUMA560.md's rounded figure
  // Fully stretched: the elbow-to-wrist vector a3·x3 + d4·z3 lies along link 2, which takes
  // q3 = −atan2(d4, a3) (qs, q3 = −90°, is 0.24 mm short of it because of a3).
  const JointVector q_stretched = {0, 0, -std::atan2(0.4318, 0.0203), 0, 0, 0};
  const Vec3 p = puma560_fk(q_stretched).translation();
  EXPECT_NEAR(std::hypot(p.x(), p.z()), puma560_stretched_reach_m(), kExactTol);
}

TEST(Puma560Limits, NominalPosesQzQrQsLieWithinTheJointLimits) {
  for (const JointVector& q : {kPuma560Qz, kPuma560Qr, kPuma560Qs}) {
    for (int i = 0; i < 6; ++i) {
      EXPECT_GE(q[i], kPuma560Joints[i].min_rad) << "joint " << i + 1;
      EXPECT_LE(q[i], kPuma560Joints[i].max_rad) << "joint " << i + 1;
    }
  }
  for (const JointLimits& j : kPuma560Joints) {
    EXPECT_LT(j.min_rad, j.max_rad);
    EXPECT_GT(j.max_speed_radps, 0.0);
    EXPECT_GT(j.max_accel_radps2, 0.0);
  }
  EXPECT_NEAR(kPuma560Joints[5].max_rad, 266.0 * std::numbers::pi / 180.0, 1e-15);
}

}  // namespace
}  // namespace trackgrasp::control

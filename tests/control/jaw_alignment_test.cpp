// Joint 6's jaw alignment (control/jaw_alignment.hpp): the jaws close perpendicular to the
// heading, q6 is the half-turn equivalent nearest the current one, a lap of the track turns q6
// continuously, and the choice stays inside q6's limits.
#include "trackgrasp/control/jaw_alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "trackgrasp/control/ik.hpp"
#include "trackgrasp/control/transform_equation.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Vec3;

constexpr double kPi = std::numbers::pi;
// Perpendicularity to rounding: a handful of ulps of unit vectors and angles of order 10.
constexpr double kAcrossTol = 1e-12;

Vec3 heading_vec(double psi) { return Vec3(std::cos(psi), std::sin(psi), 0.0); }
Mat3 Rz(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }

// The jaws' closing direction y_T after joint 6 turns from q6_at to q6 (R_WT(q6) = R·Rz(Δ)).
Vec3 jaw_axis(const Mat3& R_WT_at, double q6_at, double q6) {
  return (R_WT_at * Rz(q6 - q6_at)).col(1);
}

TEST(JawPose, DownwardToolHasJawsAcrossTheHeading) {
  for (double psi = -4.0; psi <= 4.0; psi += 0.37) {
    const Mat3 R = R_WT_down_jaws_across(psi);
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
    EXPECT_NEAR((R.col(2) + Vec3::UnitZ()).norm(), 0.0, 1e-15);     // pointing down
    EXPECT_NEAR((R.col(0) - heading_vec(psi)).norm(), 0.0, 1e-15);  // x_T along the heading
    EXPECT_NEAR(R.col(1).dot(heading_vec(psi)), 0.0, 1e-15);        // jaws across it
  }
}

TEST(JawAlignment, JawsClosePerpendicularToHeadingsAroundTheCircle) {
  // The tool pointing down at an arbitrary yaw φ, headings all round: the chosen q6 puts y_T
  // across the heading, and is the equivalent nearest the current q6 (|turn| ≤ π/2).
  const double q6_at = 0.4;
  for (double phi = -3.0; phi <= 3.0; phi += 0.5) {
    const Mat3 R = R_WT_down_jaws_across(phi);
    for (int k = 0; k < 72; ++k) {
      const double psi = -kPi + k * (2 * kPi / 72);
      const JawAlignment j = jaw_q6_from_tool(psi, R, q6_at, q6_at);
      ASSERT_EQ(j.status, JawAlignStatus::kOk);
      EXPECT_NEAR(jaw_axis(R, q6_at, j.q6_rad).dot(heading_vec(psi)), 0.0, kAcrossTol)
          << "phi " << phi << ", psi " << psi;
      EXPECT_LE(std::abs(j.turn_rad), kPi / 2 + 1e-12) << "phi " << phi << ", psi " << psi;
      EXPECT_FALSE(j.limit_forced);
    }
  }
}

TEST(JawAlignment, TiltedToolStillClosesAcrossTheHeading) {
  // Any orientation with the heading not along z_T: y_T' ⟂ z_T and ⟂ the heading's part across
  // z_T, so y_T' ⟂ the heading itself.
  constexpr std::uint32_t kSeed = 77;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int n = 0; n < 500; ++n) {
    const Mat3 R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const double psi = u(rng), q6_at = u(rng), ref = q6_at + 0.3 * u(rng);
    const JawAlignment j = jaw_q6_from_tool(psi, R, q6_at, ref);
    if (j.status != JawAlignStatus::kOk) continue;
    EXPECT_NEAR(jaw_axis(R, q6_at, j.q6_rad).dot(heading_vec(psi)), 0.0, kAcrossTol)
        << "seed " << kSeed << ", n " << n;
    // The nearest equivalent, unless q6's limits ruled it out (a reference near ±π + π/2).
    if (!j.limit_forced)
      EXPECT_LE(std::abs(j.turn_rad), kPi / 2 + 1e-12) << "seed " << kSeed << ", n " << n;
    else
      EXPECT_GT(std::abs(ref) + kPi / 2, kPuma560Joints[5].max_rad);
  }
}

TEST(JawAlignment, TakesTheHalfTurnEquivalentNearestTheCurrentQ6) {
  // Down at yaw 0 at q6 = 0: heading 0 needs q6* = 0 (mod π). A current q6 near each multiple
  // of π gets that multiple; up to π/2 away, it still gets the nearer one. z_T points down,
  // so turning q6 by +δ turns the jaws by −δ seen from above: heading ψ needs q6* = −ψ.
  const Mat3 R = R_WT_down_jaws_across(0.0);
  for (int k = -1; k <= 1; ++k) {
    for (double off : {-1.4, -0.2, 0.0, 0.3, 1.5}) {
      const double ref = k * kPi + off;
      const JawAlignment j = jaw_q6_from_tool(0.0, R, 0.0, ref);
      EXPECT_NEAR(j.q6_rad, k * kPi, 1e-12) << "ref " << ref;
      EXPECT_NEAR(j.turn_rad, -off, 1e-12) << "ref " << ref;
    }
  }
  // Heading −0.3 rad: q6 = 0.3 + kπ.
  EXPECT_NEAR(jaw_q6_from_tool(-0.3, R, 0.0, 2.9).q6_rad, 0.3 + kPi, 1e-12);
  EXPECT_NEAR(jaw_q6_from_tool(-0.3, R, 0.0, -1.0).q6_rad, 0.3, 1e-12);
  EXPECT_NEAR(jaw_q6_from_tool(-0.3, R, 0.0, -1.5).q6_rad, 0.3 - kPi, 1e-12);
}

TEST(JawAlignment, NearestEquivalentOutsideTheLimitsGivesWayToTheNextInside) {
  const Mat3 R = R_WT_down_jaws_across(0.0);
  const double hi = kPuma560Joints[5].max_rad;  // 266° = 4.6426 rad
  // Heading −1.6: equivalents 1.6 + kπ; 4.742 is nearest q6 = 4.6 but beyond 266°.
  const JawAlignment j = jaw_q6_from_tool(-1.6, R, 0.0, 4.6);
  EXPECT_NEAR(j.q6_rad, 1.6, 1e-12);
  EXPECT_TRUE(j.limit_forced);
  EXPECT_LE(j.q6_rad, hi);
  // With a margin the admissible range shrinks: 4.4 is inside 266° but not 0.3 rad inside.
  JawAlignmentOptions o;
  o.limit_margin_rad = 0.3;
  const JawAlignment m = jaw_q6_from_tool(kPi - 4.4, R, 0.0, 4.4, o);
  EXPECT_NEAR(m.q6_rad, 4.4 - kPi, 1e-12);
  EXPECT_TRUE(m.limit_forced);
  EXPECT_FALSE(jaw_q6_from_tool(kPi - 4.4, R, 0.0, 4.4).limit_forced);
}

// The TRACK lap in the default scene: the tool hovering over the 0.15 m circle, IK from the last
// joints, q6 from the jaw alignment; headings increase by 2π over the lap.
struct Lap {
  std::vector<double> q6;
  std::vector<bool> forced;
};
Lap run_laps(int laps, double q6_start_offset) {
  const world::WorldParams wp = world::default_world_params();
  const TransformEquation eq = TransformEquation::with_gripper(wp.X_WS, wp.gripper_length_m);
  const Vec3 centre = wp.track.centre_W + Vec3(0, 0, wp.train.height_m + 0.08);
  const int ticks_per_lap = 157;  // 0.94 m at 0.3 m/s in 20 ms ticks
  auto pose = [&](double a) {
    return core::make_pose(R_WT_down_jaws_across(a + kPi / 2),
                           Vec3(centre + 0.15 * Vec3(std::cos(a), std::sin(a), 0.0)));
  };
  const IkSolutions first = puma560_ik(eq.X_ST6_for_tool(pose(0.0)), kPuma560Qz);
  JointVector q = kPuma560Qz;
  for (int k = 0; k < first.count; ++k) {
    const IkSolution& s = first.solution[static_cast<std::size_t>(k)];
    if (s.arm == Arm::kRight && s.elbow == Elbow::kUp && s.wrist == Wrist::kNoFlip) q = s.q;
  }
  q[5] += q6_start_offset;  // a half-turn equivalent start (same jaws)
  Lap lap;
  for (int n = 0; n <= laps * ticks_per_lap; ++n) {
    const double a = 2 * kPi * n / ticks_per_lap;
    IkChoice c = ik_for_tool(eq, pose(a), q);
    EXPECT_TRUE(ik_status_has_joints(c.status)) << "tick " << n;
    const JawAlignment j = jaw_q6_for_heading(a + kPi / 2, eq.X_WS().linear(), c.q, q[5]);
    EXPECT_EQ(j.status, JawAlignStatus::kOk);
    const Mat3 R_WT =
        eq.X_WT(puma560_fk({c.q[0], c.q[1], c.q[2], c.q[3], c.q[4], j.q6_rad})).linear();
    EXPECT_NEAR(R_WT.col(1).dot(heading_vec(a + kPi / 2)), 0.0, 1e-9) << "tick " << n;
    EXPECT_GE(j.q6_rad, kPuma560Joints[5].min_rad);
    EXPECT_LE(j.q6_rad, kPuma560Joints[5].max_rad);
    c.q[5] = j.q6_rad;
    q = c.q;
    lap.q6.push_back(q[5]);
    lap.forced.push_back(j.limit_forced);
  }
  return lap;
}

TEST(JawAlignment, FullLapTurnsQ6ContinuouslyWithoutAJump) {
  const Lap lap = run_laps(1, 0.0);
  const double dpsi = 2 * kPi / 157;
  for (std::size_t n = 1; n < lap.q6.size(); ++n) {
    // The tool turns with the heading: q6 changes by about the heading's step, never by π.
    EXPECT_LT(std::abs(lap.q6[n] - lap.q6[n - 1]), 1.5 * dpsi) << "tick " << n;
    EXPECT_FALSE(lap.forced[n]) << "tick " << n;
  }
  EXPECT_NEAR(std::abs(lap.q6.back() - lap.q6.front()), 2 * kPi, 1e-9);  // one full turn
}

TEST(JawAlignment, FlippedStartUsesTheHalfTurnAndLapsOnWithinTheLimits) {
  // Starting half a turn round (same jaws, q6 − π), the first lap would leave q6's range: the
  // half-turn symmetry moves q6 back by π where the limit forces it, and only there, and never
  // by more. Three laps: q6 alternates within its 532°.
  const Lap lap = run_laps(3, -kPi);
  const double dpsi = 2 * kPi / 157;
  int jumps = 0;
  for (std::size_t n = 1; n < lap.q6.size(); ++n) {
    const double d = std::abs(lap.q6[n] - lap.q6[n - 1]);
    if (lap.forced[n] && d > 1.5 * dpsi) {
      ++jumps;
      EXPECT_NEAR(d, kPi, 1.5 * dpsi) << "tick " << n;
    } else {
      EXPECT_LT(d, 1.5 * dpsi) << "tick " << n;
    }
  }
  EXPECT_GE(jumps, 1);
  EXPECT_LE(jumps, 3 * 2);  // at most one half-turn per half lap of heading
}

TEST(JawAlignment, DegenerateAndInvalidInputsKeepTheReference) {
  // The tool pointing horizontally along the heading: nothing to put the jaws across.
  Mat3 R;
  R.col(2) = Vec3::UnitX();
  R.col(0) = Vec3::UnitY();
  R.col(1) = R.col(2).cross(R.col(0));
  const JawAlignment d = jaw_q6_from_tool(0.0, R, 0.0, 1.2);
  EXPECT_EQ(d.status, JawAlignStatus::kHeadingAlongApproach);
  EXPECT_EQ(d.q6_rad, 1.2);
  const JawAlignment n = jaw_q6_from_tool(NAN, R_WT_down_jaws_across(0.0), 0.0, 9.0);
  EXPECT_EQ(n.status, JawAlignStatus::kInvalidInput);
  EXPECT_EQ(n.q6_rad, kPuma560Joints[5].max_rad);  // the reference, clamped: never NaN
  const JawAlignment nq =
      jaw_q6_for_heading(0.0, Mat3::Identity(), {0, 0, NAN, 0, 0, 0}, std::nan(""));
  EXPECT_EQ(nq.status, JawAlignStatus::kInvalidInput);
  EXPECT_EQ(nq.q6_rad, 0.0);
  JawAlignmentOptions bad;
  bad.limit_margin_rad = -0.1;
  EXPECT_THROW(jaw_q6_from_tool(0.0, R, 0.0, 0.0, bad), core::Error);
}

}  // namespace
}  // namespace trackgrasp::control

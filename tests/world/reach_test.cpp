// The default track against the PUMA 560's reach (PUMA560.md, "Where to put the track").
// world/ does not use control/, but its tests may: this is where the two must agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

// Keep every wrist centre 5 cm clear of both reach boundaries: the shoulder cylinder is a
// singularity (the arm branches merge) and the stretched arm is the elbow singularity, and the
// tracker's prediction errors and the INTERCEPT overshoot must not push the arm onto either.
constexpr double kMarginM = 0.05;
constexpr double kSampleM = 0.01;  // 1 cm along the track

TEST(DefaultWorld, EveryTrackPointIsReachableWithTheGripperPointingDown) {
  const WorldParams p = default_world_params();
  const Track track(p.track);
  const double d3 = control::kPuma560ShoulderOffsetM;
  const double reach = control::puma560_stretched_reach_m();
  // Tool tip from the rail top (fingers reaching below the train's top) up to 0.10 m above it
  // (hovering over the 0.06 m train during TRACK).
  for (const double clearance_m : {0.0, 0.03, 0.06, 0.10}) {
    double min_rho = 1e9, max_dist = 0.0;
    for (double s = 0.0; s < track.length_m(); s += kSampleM) {
      // Pointing down: T6's z is −z_W, so the wrist centre is above the tool tip.
      const Vec3 p_W_wrist = track.at(s).p_W + (p.gripper_length_m + clearance_m) * Vec3::UnitZ();
      const Vec3 p_S = p.X_WS.inverse() * p_W_wrist;
      const double rho = std::hypot(p_S.x(), p_S.y());  // from axis 1
      // In the arm plane (offset d3 from axis 1): horizontal √(ρ² − d3²), vertical z.
      const double dist = std::sqrt(rho * rho - d3 * d3 + p_S.z() * p_S.z());
      min_rho = std::min(min_rho, rho);
      max_dist = std::max(max_dist, dist);
      EXPECT_GT(rho, d3 + kMarginM) << "s " << s << ", clearance " << clearance_m;
      EXPECT_LT(dist, reach - kMarginM) << "s " << s << ", clearance " << clearance_m;
    }
    const std::string tag = "tip_" + std::to_string(std::lround(clearance_m * 1000)) + "mm_up";
    RecordProperty(tag + "_min_rho_m", std::to_string(min_rho));
    RecordProperty(tag + "_max_arm_plane_distance_m", std::to_string(max_dist));
  }
}

// The distance test above is necessary, not sufficient: the joints must also stay inside
// their limits (PUMA560.md) and the wrist away from its singularity. Solve q1..q3 for the wrist
// centre in closed form (left arm, elbow up, as the arm would hover over the table), check the
// solution with forward kinematics, then check the limits and q5 = the angle between the
// forearm (z3) and the gripper's approach (−z_W).
TEST(DefaultWorld, EveryTrackPointHasAnElbowUpSolutionInsideTheJointLimits) {
  const WorldParams p = default_world_params();
  const Track track(p.track);
  const auto& dh = control::kPuma560Dh;
  const double d3 = dh[2].d_m, a2 = dh[1].a_m, a3 = dh[2].a_m, d4 = dh[3].d_m;
  const double l = std::hypot(a3, d4);     // elbow to wrist centre
  const double beta = std::atan2(d4, a3);  // that vector's angle from link 3's x axis
  constexpr double kFkTol = 1e-9;          // the closed form is exact; FK agrees to rounding
  // q5 is smallest (about 11°) on the near straight, where the forearm points most steeply
  // down. Holding q4 = 0 there is fine (PUMA560.md: pointing down, q4 = 0 and yaw is q6's); the
  // margin keeps q5 from crossing zero, where the IK would have to choose a wrist flip.
  constexpr double kWristSingularMarginRad = 5.0 * std::numbers::pi / 180.0;
  constexpr double kLimitMarginRad = 5.0 * std::numbers::pi / 180.0;
  double min_q5 = 1e9;
  for (const double clearance_m : {0.0, 0.03, 0.06, 0.10}) {
    for (double s = 0.0; s < track.length_m(); s += kSampleM) {
      const Vec3 p_S =
          p.X_WS.inverse() * (track.at(s).p_W + (p.gripper_length_m + clearance_m) * Vec3::UnitZ());
      const double rho = std::hypot(p_S.x(), p_S.y());
      // Left arm: with q1 = 0 the arm plane is at y = −d3 (PUMA560.md's qz: y = −0.15005).
      const double q1 = std::atan2(p_S.y(), p_S.x()) + std::asin(d3 / rho);
      const double r = std::sqrt(rho * rho - d3 * d3), z = p_S.z();
      const double cos_phi = (r * r + z * z - a2 * a2 - l * l) / (2 * a2 * l);
      const double phi = -std::acos(cos_phi);  // elbow up: the forearm bends down from link 2
      const double q2 = std::atan2(z, r) - std::atan2(l * std::sin(phi), a2 + l * std::cos(phi));
      const double q3 = phi - beta;
      const control::JointVector q = {q1, q2, q3, 0, 0, 0};
      const auto X_SL = control::puma560_link_poses(q);
      ASSERT_LT((X_SL[6].translation() - p_S).norm(), kFkTol) << "s " << s;
      const double q5 = std::acos(std::clamp(-X_SL[3].linear().col(2).z(), -1.0, 1.0));
      min_q5 = std::min(min_q5, q5);
      EXPECT_GT(q5, kWristSingularMarginRad) << "s " << s;
      for (int i = 0; i < 3; ++i) {
        EXPECT_GT(q[i], control::kPuma560Joints[i].min_rad + kLimitMarginRad) << i << " s " << s;
        EXPECT_LT(q[i], control::kPuma560Joints[i].max_rad - kLimitMarginRad) << i << " s " << s;
      }
    }
  }
  RecordProperty("min_q5_deg", std::to_string(min_q5 * 180.0 / std::numbers::pi));
}

TEST(DefaultWorld, WristCentreSitsTenToTwentyCentimetresBelowTheShoulder) {
  // PUMA560.md: with the wrist centre 0.1–0.2 m below the shoulder the oval fits; the grasp
  // heights above (tool tip 0–0.05 m above the rail top) keep it there.
  const WorldParams p = default_world_params();
  const double rail_below_shoulder = p.X_WS.translation().z() - p.track.centre_W.z();
  EXPECT_NEAR(rail_below_shoulder, 0.30, 1e-12);
  for (const double clearance_m : {0.0, 0.05}) {
    const double wrist_below = rail_below_shoulder - p.gripper_length_m - clearance_m;
    EXPECT_GE(wrist_below, 0.10 - 1e-12);
    EXPECT_LE(wrist_below, 0.20 + 1e-12);
  }
}

TEST(DefaultWorld, TrainStaysOnTheTableAndTheTableClearsTheRobot) {
  const WorldParams p = default_world_params();
  const Track track(p.track);
  const Vec3 lo = p.table.centre_W - 0.5 * Vec3(p.table.size_x_m, p.table.size_y_m, 0.0);
  const Vec3 hi = p.table.centre_W + 0.5 * Vec3(p.table.size_x_m, p.table.size_y_m, 0.0);
  // The train's footprint corners (half length along the tangent, half width across) at every
  // track point lie on the table, 5 cm in from its edges.
  constexpr double kEdgeM = 0.05;
  for (double s = 0.0; s < track.length_m(); s += kSampleM) {
    const TrackPoint tp = track.at(s);
    const Vec3 t(std::cos(tp.heading_rad), std::sin(tp.heading_rad), 0.0);
    const Vec3 n(-t.y(), t.x(), 0.0);
    for (const double a : {-0.5, 0.5})
      for (const double b : {-0.5, 0.5}) {
        const Vec3 c = tp.p_W + a * p.train.length_m * t + b * p.train.width_m * n;
        EXPECT_GT(c.x(), lo.x() + kEdgeM) << s;
        EXPECT_LT(c.x(), hi.x() - kEdgeM) << s;
        EXPECT_GT(c.y(), lo.y() + kEdgeM) << s;
        EXPECT_LT(c.y(), hi.y() - kEdgeM) << s;
      }
  }
  // Axis 1 (W origin) is off the table's near edge, so the pedestal does not stand in it.
  EXPECT_GT(lo.x(), 0.2);
  EXPECT_EQ(p.table.centre_W.z(), 0.0);                   // W's origin is in the table surface
  EXPECT_GT(p.track.centre_W.z(), p.table.centre_W.z());  // rails on the table
}

}  // namespace
}  // namespace trackgrasp::world

// The grasp schema (grasp_schema.hpp): every transition with a scripted object — a point on a
// circle of radius 0.3 m at 0.2 m/s with exact predictions — and scripted residual sequences.
#include "trackgrasp/control/grasp_schema.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "bench/alloc_counter.hpp"
#include "grasp_states.hpp"  // kGraspEdges (control/src)
#include "support/stadium.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

/// The defaults, with the 0.4 s intercept these timelines were written for (the default is
/// 0.6 s since `trackgrasp arm` measured 0.4 s beyond the joints' acceleration limits), and the
/// paper's schema they test: open loop, and INTERCEPT as soon as tracking is stable (no
/// tracked distance first; the defaults are closed loop and 0.8 m since the model-vision sweeps).
GraspSchemaParams test_params() {
  GraspSchemaParams p;
  p.intercept_s = 0.4;
  p.closed_loop_intercept = false;
  p.min_track_m = 0.0;
  p.approach_s = 0.0;
  return p;
}

using core::Mat3;
using core::Pose;
using core::Ticks;
using core::Vec3;

constexpr Ticks kPeriod = 20 * core::kTicksPerMillisecond;  // the default trajectory period
// Exact predictions: what is left is rounding in a few dozen products and trig calls on
// sub-metre values (~1e-15); 1e-9 m leaves room and is still 6 orders below the 1 mm the brief
// asks of the contact pose.
constexpr double kTol = 1e-9;
constexpr double kQuiet = 0.001;  // a residual well below the 0.005 m stable threshold
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// With the defaults and predictions from step 0 on a quiet residual (see NominalRunTimeline):
constexpr int kInterceptStep = 24;  // the 25th stable TRACK step (step 0 is the first)
constexpr int kContactStep = 44;    // + 0.4 s = 20 periods
constexpr int kLiftStep = 52;       // first step ≥ contact + 0.15 s (7.5 periods)
constexpr int kDoneStep = 77;       // + 0.5 s = 25 periods

/// A point running counter-clockwise round a circle at constant speed: the "train".
struct CircleObject {
  Vec3 centre = Vec3(0.58, 0.0, 0.01);
  double radius_m = 0.3;
  double speed_mps = 0.2;
  double angle0_rad = -0.5 * std::numbers::pi;

  double angle(Ticks t) const {
    return angle0_rad + speed_mps / radius_m * core::ticks_to_seconds(t);
  }
  ObjectPrediction at(Ticks t) const {
    const double a = angle(t);
    ObjectPrediction p;
    p.t = t;
    p.p_W = centre + radius_m * Vec3(std::cos(a), std::sin(a), 0.0);
    p.v_W = speed_mps * Vec3(-std::sin(a), std::cos(a), 0.0);
    p.heading_rad = std::remainder(a + 0.5 * std::numbers::pi, 2.0 * std::numbers::pi);
    p.curvature_1pm = 1.0 / radius_m;
    return p;
  }
  /// The true grasp (or, with the safety height, hover) pose at t.
  Pose X_WT_true(Ticks t, const GraspSchemaParams& params, double above_grasp_m = 0.0) const {
    Pose X = X_WO_of(at(t)) * X_OG_of(params);
    X.translation().z() += above_grasp_m;
    return X;
  }
};

double pose_error(const Pose& A, const Pose& B) {
  return (A.matrix() - B.matrix()).topRows<3>().cwiseAbs().maxCoeff();
}

Pose start_pose() { return core::make_pose(R_O_tool_down(), Vec3(0.45, -0.1, 0.35)); }

/// What the host sends at step k.
struct Script {
  CircleObject object;
  std::function<bool(int)> has_prediction = [](int) { return true; };
  std::function<double(int)> residual = [](int) { return kQuiet; };
  std::function<Vec3(int)> prediction_offset = [](int) { return Vec3::Zero(); };
  std::function<double(int)> heading_offset = [](int) { return 0.0; };  // rad
  std::function<std::optional<Pose>(int)> measured = [](int) { return std::nullopt; };
  std::function<double(int)> prediction_age = [](int) { return -0.09; };  // the loop's usual

  GraspSchemaInput input(int k) const {
    GraspSchemaInput in;
    in.t = k * kPeriod;
    if (has_prediction(k)) {
      ObjectPrediction p = object.at(in.t);
      p.p_W += prediction_offset(k);
      p.heading_rad += heading_offset(k);
      in.prediction = p;
    }
    in.residual_m = residual(k);
    in.X_WT_measured = measured(k);
    in.prediction_age_s = prediction_age(k);
    return in;
  }
};

std::vector<GraspSchemaOutput> run(GraspSchema& schema, const Script& script, int steps) {
  std::vector<GraspSchemaOutput> out;
  out.reserve(steps);
  for (int k = 0; k < steps; ++k) out.push_back(schema.step(script.input(k)));
  return out;
}

int first_step_in(const std::vector<GraspSchemaOutput>& outs, GraspState s) {
  for (std::size_t k = 0; k < outs.size(); ++k) {
    if (outs[k].state == s) return static_cast<int>(k);
  }
  return -1;
}

// ---------------------------------------------------------------------------------------------

TEST(GraspSchema, NominalRunTimeline) {
  GraspSchema schema(test_params(), start_pose());
  const auto outs = run(schema, Script{}, 90);
  for (int k = 0; k < 90; ++k) {
    SCOPED_TRACE(k);
    const GraspState want = k < kInterceptStep ? GraspState::kTrack
                            : k < kContactStep ? GraspState::kIntercept
                            : k < kLiftStep    ? GraspState::kGrasp
                            : k < kDoneStep    ? GraspState::kLift
                                               : GraspState::kDone;
    EXPECT_EQ(outs[k].state, want);
    EXPECT_EQ(outs[k].gripper, k < kContactStep ? GripperCommand::kOpen : GripperCommand::kClose);
    EXPECT_LT(pose_error(outs[k].X_WT, outs[k].X_WF * outs[k].X_FT), 1e-15);
  }
  ASSERT_TRUE(schema.contact_tick().has_value());
  EXPECT_EQ(*schema.contact_tick(), kContactStep * kPeriod);
}

TEST(GraspSchema, AcquireHoldsTheStartPoseUntilTheFirstValidPrediction) {
  Script script;
  script.has_prediction = [](int k) { return k >= 3; };
  GraspSchema schema(test_params(), start_pose());
  for (int k = 0; k < 3; ++k) {
    GraspSchemaInput in = script.input(k);
    if (k == 1) {  // a prediction with a non-finite field is no prediction
      in.prediction = script.object.at(in.t);
      in.prediction->heading_rad = kNaN;
    }
    const GraspSchemaOutput o = schema.step(in);
    EXPECT_EQ(o.state, GraspState::kAcquire) << k;
    EXPECT_EQ(o.gripper, GripperCommand::kOpen);
    EXPECT_LT(pose_error(o.X_WT, start_pose()), 1e-15);
  }
  EXPECT_TRUE(schema.log().empty());
  EXPECT_FALSE(schema.contact_tick().has_value());
  const GraspSchemaOutput o = schema.step(script.input(3));
  EXPECT_EQ(o.state, GraspState::kTrack);
  ASSERT_EQ(schema.log().size(), 1u);
  EXPECT_EQ(schema.log()[0].tick, 3 * kPeriod);
  EXPECT_EQ(schema.log()[0].from, GraspState::kAcquire);
  EXPECT_EQ(schema.log()[0].to, GraspState::kTrack);
  EXPECT_EQ(schema.log()[0].reason, "first valid prediction");
}

TEST(GraspSchema, TrackHoversSafetyHeightAboveThePredictedGraspPointJawsAcrossTheHeading) {
  const GraspSchemaParams params = test_params();
  GraspSchema schema(params, start_pose());
  const Script script;
  const auto outs = run(schema, script, kInterceptStep);
  for (int k = 0; k < kInterceptStep; ++k) {
    SCOPED_TRACE(k);
    const GraspSchemaOutput& o = outs[k];
    ASSERT_EQ(o.state, GraspState::kTrack);
    const ObjectPrediction p = script.object.at(k * kPeriod);
    // The grasp point G: the train's origin on the rail top raised by the grasp height.
    const Vec3 p_WG = p.p_W + Vec3(0, 0, params.grasp_height_m);
    EXPECT_LT((o.X_WT.translation() - (p_WG + Vec3(0, 0, 0.08))).norm(), kTol);
    const Mat3 R = o.X_WT.linear();
    EXPECT_LT((R.col(0) - Vec3(std::cos(p.heading_rad), std::sin(p.heading_rad), 0)).norm(), kTol)
        << "x_T along the heading";
    EXPECT_LT((R.col(2) - Vec3(0, 0, -1)).norm(), kTol) << "z_T down";
    EXPECT_LT(std::abs(R.col(1).dot(p.v_W.normalized())), kTol) << "jaws close across it";
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), kTol);
    EXPECT_NEAR(R.determinant(), 1.0, kTol);
    EXPECT_EQ(o.gripper, GripperCommand::kOpen);
    EXPECT_EQ(o.stable_count, k + 1);
  }
}

TEST(GraspSchema, ACoastingPredictionAbortsTheInterceptAndIsNeverStable) {
  // From step 30 (INTERCEPT since step 24) no setpoint: the prediction runs 20 ms further past
  // the newest one each step; above abort_coast_s (0.1 s) the intercept aborts, and while it
  // coasts no TRACK step counts as stable, so the next intercept waits for setpoints again.
  Script script;
  script.prediction_age = [](int k) { return k < 30 || k >= 60 ? -0.09 : -0.09 + 0.02 * (k - 29); };
  GraspSchema schema(test_params(), start_pose());
  const auto outs = run(schema, script, 120);
  const int abort_step = first_step_in(outs, GraspState::kAbort);
  EXPECT_EQ(first_step_in(outs, GraspState::kIntercept), kInterceptStep);
  EXPECT_EQ(abort_step, 39);  // −0.09 + 0.02·10 = 0.11 > 0.1; step 38: 0.09
  bool said_why = false;
  for (const auto& tr : schema.log())
    said_why |=
        tr.reason.find("past the newest setpoint > 0.1 s: not trusted") != std::string::npos;
  EXPECT_TRUE(said_why);
  // Back in TRACK after the retreat (10 steps), the count restarts only at step 60.
  for (int k = abort_step; k < 60 + 24; ++k) EXPECT_NE(outs[k].state, GraspState::kIntercept) << k;
  EXPECT_EQ(outs[60 + 24].state, GraspState::kIntercept);
}

TEST(GraspSchema, InterceptStartsExactlyAtTheNthConsecutiveStableStep) {
  {
    GraspSchema schema(test_params(), start_pose());
    const auto outs = run(schema, Script{}, kContactStep);
    EXPECT_EQ(first_step_in(outs, GraspState::kIntercept), kInterceptStep);
    EXPECT_EQ(outs[kInterceptStep - 1].state, GraspState::kTrack);
  }
  {
    GraspSchemaParams params = test_params();
    params.stable_steps = 7;
    Script script;
    script.has_prediction = [](int k) { return k >= 5; };
    GraspSchema schema(params, start_pose());
    const auto outs = run(schema, script, 30);
    EXPECT_EQ(first_step_in(outs, GraspState::kTrack), 5);
    EXPECT_EQ(first_step_in(outs, GraspState::kIntercept), 5 + 7 - 1);
  }
  {  // N = 1: the first prediction's own step is stable, so it tracks and intercepts at once.
    GraspSchemaParams params = test_params();
    params.stable_steps = 1;
    GraspSchema schema(params, start_pose());
    const auto outs = run(schema, Script{}, 2);
    EXPECT_EQ(outs[0].state, GraspState::kIntercept);
    ASSERT_EQ(schema.log().size(), 2u);
    EXPECT_EQ(schema.log()[1].tick, 0);
  }
}

TEST(GraspSchema, AFlickeringResidualNeverStartsTheIntercept) {
  Script script;
  // Unstable on every 25th step: never 25 stable in a row. The threshold itself is unstable
  // (strictly below counts), as is a missing (non-finite) residual.
  script.residual = [](int k) {
    if (k >= 200) return kQuiet;
    if (k % 25 == 24) return k % 50 == 24 ? 0.005 : 0.006;
    if (k == 110) return kNaN;
    return kQuiet;
  };
  GraspSchema schema(test_params(), start_pose());
  const auto outs = run(schema, script, 260);
  // Last unstable step 199: the 25th stable one after it is step 224.
  EXPECT_EQ(first_step_in(outs, GraspState::kIntercept), 224);
  for (int k = 0; k < 224; ++k) ASSERT_EQ(outs[k].state, GraspState::kTrack) << k;
  EXPECT_EQ(outs[110].stable_count, 0);
  EXPECT_EQ(outs[111].stable_count, 1);
}

TEST(GraspSchema, AResidualSpikeDuringInterceptAbortsAndReturnsToTrack) {
  Script script;
  script.residual = [](int k) {
    if (k >= 26 && k <= 29) return 0.012;  // above the stable threshold, below the abort one
    if (k == 30) return 0.02;
    return kQuiet;
  };
  // The host's corrected predictions (the reason for the spike) sit 3 mm off from step 30 on.
  const Vec3 kShift(0.002, 0.002, 0.001);
  script.prediction_offset = [&](int k) { return k >= 30 ? kShift : Vec3::Zero(); };
  GraspSchema schema(test_params(), start_pose());
  const auto outs = run(schema, script, 120);
  for (int k = kInterceptStep; k < 30; ++k) EXPECT_EQ(outs[k].state, GraspState::kIntercept) << k;
  // Retreat 0.2 s = 10 periods, then TRACK with the count restarted at its entry step.
  for (int k = 30; k < 40; ++k) {
    EXPECT_EQ(outs[k].state, GraspState::kAbort) << k;
    EXPECT_EQ(outs[k].gripper, GripperCommand::kOpen);
  }
  EXPECT_EQ(outs[40].state, GraspState::kTrack);
  EXPECT_EQ(outs[40].stable_count, 1);
  EXPECT_EQ(first_step_in(outs, GraspState::kGrasp), 40 + 24 + 20);
  for (int k = 40; k < 64; ++k) EXPECT_EQ(outs[k].state, GraspState::kTrack) << k;
  EXPECT_EQ(outs[64].state, GraspState::kIntercept);

  // The retreat starts where the open-loop intercept would have been and ends at the hover
  // above the latest prediction.
  GraspSchema quiet(test_params(), start_pose());
  const auto ref = run(quiet, Script{}, 31);
  EXPECT_LT(pose_error(outs[30].X_WT, ref[30].X_WT), kTol);
  const GraspSchemaParams params = test_params();
  Pose X_WH = script.object.X_WT_true(40 * kPeriod, params, 0.08);
  X_WH.translation() += kShift;
  EXPECT_LT(pose_error(outs[40].X_WT, X_WH), kTol);
  // Step 39 is 9/10 of the retreat: 1 − r(0.9) ≈ 0.0086 of the ~1.4 cm left at the abort.
  EXPECT_LT(pose_error(outs[39].X_WT, outs[39].X_WF * X_OH_of(params)), 2e-4);
  for (int k = 31; k < 40; ++k) {  // going up in the object's frame, towards the hover
    const double z_prev = (outs[k - 1].X_WF.inverse() * outs[k - 1].X_WT).translation().z();
    const double z = (outs[k].X_WF.inverse() * outs[k].X_WT).translation().z();
    EXPECT_GT(z, z_prev) << k;
  }
}

TEST(GraspSchema, ContactPoseIsTheObjectsTruePoseAtContactTime) {
  const GraspSchemaParams params = test_params();
  GraspSchema schema(params, start_pose());
  const Script script;
  const auto outs = run(schema, script, kContactStep + 1);
  const Ticks t_c = kContactStep * kPeriod;
  ASSERT_EQ(outs[kContactStep - 1].state, GraspState::kIntercept);
  ASSERT_EQ(outs[kContactStep].state, GraspState::kGrasp);
  EXPECT_EQ(outs[kContactStep].gripper, GripperCommand::kClose);
  EXPECT_LT(outs[kContactStep - 1].r, 1.0);
  // The brief asks < 1 mm; exact predictions on the circle give rounding only.
  EXPECT_LT(pose_error(outs[kContactStep].X_WT, script.object.X_WT_true(t_c, params)), kTol);
  // The last INTERCEPT step already is nearly there (quintic: 1 − r ≈ 1e-3 of 8 cm).
  EXPECT_LT((outs[kContactStep - 1].X_WT.translation() -
             script.object.X_WT_true(kContactStep * kPeriod - kPeriod, params).translation())
                .norm(),
            1e-3);

  // The test can fail: a straight-line extrapolation of the intercept's start prediction
  // misses the contact point by the sagitta, (0.08 m)²/(2·0.3 m) ≈ 1 cm.
  ObjectPrediction straight = script.object.at(kInterceptStep * kPeriod);
  straight.curvature_1pm = 0.0;
  const Vec3 miss = extrapolate_prediction(straight, t_c).p_W - script.object.at(t_c).p_W;
  EXPECT_GT(miss.norm(), 0.01);
}

TEST(GraspSchema, ContactBetweenPeriodsIsTheFirstStepAfterItOnTheObject) {
  GraspSchemaParams params = test_params();
  params.intercept_s = 0.41;  // 20.5 periods: contact at step 24 + 20.5
  GraspSchema schema(params, start_pose());
  const Script script;
  const auto outs = run(schema, script, 50);
  EXPECT_EQ(*schema.contact_tick(), kInterceptStep * kPeriod + core::seconds_to_ticks(0.41));
  EXPECT_EQ(first_step_in(outs, GraspState::kGrasp), 45);
  EXPECT_LT(pose_error(outs[45].X_WT, script.object.X_WT_true(45 * kPeriod, params)), kTol);
}

TEST(GraspSchema, InterceptIsAStraightLineInThePredictedObjectFrame) {
  for (const DriveProfile profile : {DriveProfile::kQuintic, DriveProfile::kCosine}) {
    SCOPED_TRACE(static_cast<int>(profile));
    GraspSchemaParams params = test_params();
    params.profile = profile;
    GraspSchema schema(params, start_pose());
    const Script script;
    const auto outs = run(schema, script, kContactStep + 1);
    const double z_hover = params.grasp_height_m + params.safety_height_m;
    double z_prev = z_hover;
    for (int k = kInterceptStep; k <= kContactStep; ++k) {
      SCOPED_TRACE(k);
      const Ticks t = k * kPeriod;
      const Pose X_OT = X_WO_of(script.object.at(t)).inverse() * outs[k].X_WT;
      const double s = static_cast<double>(k - kInterceptStep) / (kContactStep - kInterceptStep);
      const double r = drive_profile_r(profile, s);
      if (k < kContactStep) {
        EXPECT_NEAR(outs[k].r, r, 1e-15);
      }
      // On the segment from the hover down to G, at the fraction r of it; orientation fixed.
      EXPECT_LT(std::abs(X_OT.translation().x()), kTol);
      EXPECT_LT(std::abs(X_OT.translation().y()), kTol);
      EXPECT_NEAR(X_OT.translation().z(), z_hover - r * params.safety_height_m, kTol);
      EXPECT_LT((X_OT.linear() - R_O_tool_down()).norm(), kTol);
      EXPECT_LE(X_OT.translation().z(), z_prev + kTol);
      z_prev = X_OT.translation().z();
      EXPECT_EQ(outs[k].gripper, k < kContactStep ? GripperCommand::kOpen : GripperCommand::kClose)
          << "fingers spread during the move";
    }
    // Continuous at the start: the first INTERCEPT command is TRACK's hover of that tick.
    EXPECT_LT(pose_error(outs[kInterceptStep].X_WT,
                         script.object.X_WT_true(kInterceptStep * kPeriod, params, 0.08)),
              kTol);
  }
  EXPECT_DOUBLE_EQ(drive_profile_r(DriveProfile::kQuintic, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(drive_profile_r(DriveProfile::kCosine, 0.5), 0.5);
  EXPECT_EQ(drive_profile_r(DriveProfile::kQuintic, kNaN), 0.0);
  EXPECT_EQ(drive_profile_r(DriveProfile::kQuintic, 2.0), 1.0);
  EXPECT_EQ(drive_profile_r(DriveProfile::kCosine, -1.0), 0.0);
}

TEST(GraspSchema, InterceptIsOpenLoopNewPredictionsDoNotMoveIt) {
  Script moved;
  // From the step after the intercept starts, the host's predictions shift by 4 mm (the
  // residual stays below the abort threshold): the open-loop move must not follow them.
  moved.prediction_offset = [](int k) {
    return k > kInterceptStep ? Vec3(0.004, -0.003, 0.0) : Vec3::Zero();
  };
  GraspSchema a(test_params(), start_pose()), b(test_params(), start_pose());
  const auto ref = run(a, Script{}, kLiftStep);
  const auto outs = run(b, moved, kLiftStep);
  for (int k = 0; k < kLiftStep; ++k) {
    EXPECT_EQ(outs[k].state, ref[k].state) << k;
    EXPECT_TRUE(outs[k].X_WT.matrix() == ref[k].X_WT.matrix()) << k;
  }
}

TEST(GraspSchema, GraspClosesWhileFollowingTheObjectThenLifts) {
  const GraspSchemaParams params = test_params();
  GraspSchema schema(params, start_pose());
  const Script script;
  const auto outs = run(schema, script, kLiftStep + 1);
  // 0.15 s = 7.5 periods: GRASP holds for 8 steps, LIFT at the first step past the closing time.
  for (int k = kContactStep; k < kLiftStep; ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(outs[k].state, GraspState::kGrasp);
    EXPECT_EQ(outs[k].gripper, GripperCommand::kClose);
    EXPECT_LT(pose_error(outs[k].X_WT, script.object.X_WT_true(k * kPeriod, params)), kTol);
  }
  EXPECT_EQ(outs[kLiftStep].state, GraspState::kLift);
  EXPECT_GE(kLiftStep * kPeriod - kContactStep * kPeriod, core::seconds_to_ticks(params.close_s));
  EXPECT_LT((kLiftStep - 1) * kPeriod - kContactStep * kPeriod,
            core::seconds_to_ticks(params.close_s));
}

TEST(GraspSchema, LiftRaisesTheToolByTheLiftHeightThenHolds) {
  GraspSchemaParams params = test_params();
  GraspSchema schema(params, start_pose());
  const Script script;
  const auto outs = run(schema, script, kDoneStep + 10);
  const Pose X_W0 = script.object.X_WT_true(kLiftStep * kPeriod, params);
  EXPECT_LT(pose_error(outs[kLiftStep].X_WT, X_W0), kTol) << "continuous with GRASP";
  double z_prev = X_W0.translation().z();
  for (int k = kLiftStep; k < kDoneStep + 10; ++k) {
    SCOPED_TRACE(k);
    const Pose& X = outs[k].X_WT;
    EXPECT_EQ(outs[k].state, k < kDoneStep ? GraspState::kLift : GraspState::kDone);
    EXPECT_EQ(outs[k].gripper, GripperCommand::kClose);
    EXPECT_LT((X.translation().head<2>() - X_W0.translation().head<2>()).norm(), kTol);
    EXPECT_LT((X.linear() - X_W0.linear()).norm(), kTol);
    EXPECT_GE(X.translation().z(), z_prev - kTol);
    z_prev = X.translation().z();
  }
  EXPECT_NEAR(outs[kDoneStep].X_WT.translation().z(), X_W0.translation().z() + 0.1, kTol);
  EXPECT_NEAR(outs[kDoneStep + 9].X_WT.translation().z(), X_W0.translation().z() + 0.1, kTol);

  params.lift_height_m = 0.05;
  GraspSchema lower(params, start_pose());
  const auto low = run(lower, script, kDoneStep + 1);
  EXPECT_NEAR(low[kDoneStep].X_WT.translation().z(), X_W0.translation().z() + 0.05, kTol);
}

TEST(GraspSchema, TheLogListsEveryTransitionWithItsTickAndReason) {
  Script script;
  script.has_prediction = [](int k) { return k >= 2; };
  script.residual = [](int k) { return k == 30 ? 0.02 : kQuiet; };
  GraspSchema schema(test_params(), start_pose());
  run(schema, script, 130);
  struct Want {
    int step;
    GraspState from, to;
    std::string reason_has;
  };
  // First prediction at step 2 → intercept at 26; spike at 30; back at 40; intercept at 64,
  // contact at 84, closed at 92, lifted at 117.
  const std::vector<Want> want = {
      {2, GraspState::kAcquire, GraspState::kTrack, "first valid prediction"},
      {26, GraspState::kTrack, GraspState::kIntercept, "for 25 consecutive steps; contact at tick"},
      {30, GraspState::kIntercept, GraspState::kAbort, "residual 0.02 m > abort threshold 0.015"},
      {40, GraspState::kAbort, GraspState::kTrack, "retreat"},
      {64, GraspState::kTrack, GraspState::kIntercept, "contact at tick 10080000"},
      {84, GraspState::kIntercept, GraspState::kGrasp, "contact time reached (tick 10080000)"},
      {92, GraspState::kGrasp, GraspState::kLift, "jaws closed after 0.15 s"},
      {117, GraspState::kLift, GraspState::kDone, "lifted 0.1 m"},
  };
  const auto& log = schema.log();
  ASSERT_EQ(log.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(log[i].tick, want[i].step * kPeriod);
    EXPECT_STREQ(to_string(log[i].from), to_string(want[i].from));
    EXPECT_STREQ(to_string(log[i].to), to_string(want[i].to));
    EXPECT_NE(log[i].reason.find(want[i].reason_has), std::string::npos) << log[i].reason;
  }
  EXPECT_EQ(*schema.contact_tick(), 84 * kPeriod);
}

TEST(GraspSchema, IsDeterministic) {
  Script script;
  script.has_prediction = [](int k) { return k % 4 != 1; };
  script.residual = [](int k) { return k == 33 ? 0.03 : 0.0001 * (k % 7); };
  GraspSchema a(test_params(), start_pose()), b(test_params(), start_pose());
  const auto oa = run(a, script, 150), ob = run(b, script, 150);
  for (int k = 0; k < 150; ++k) {
    ASSERT_EQ(oa[k].state, ob[k].state) << k;
    ASSERT_TRUE(oa[k].X_WT.matrix() == ob[k].X_WT.matrix()) << k;
    ASSERT_EQ(oa[k].gripper, ob[k].gripper) << k;
  }
  ASSERT_EQ(a.log().size(), b.log().size());
  EXPECT_EQ(a.log().size(), 8u);  // the run aborts once and completes
  for (std::size_t i = 0; i < a.log().size(); ++i) {
    EXPECT_EQ(a.log()[i].tick, b.log()[i].tick);
    EXPECT_EQ(a.log()[i].reason, b.log()[i].reason);
  }
}

TEST(GraspSchema, MissingPredictionsAreExtrapolatedAlongTheCircle) {
  const GraspSchemaParams params = test_params();
  Script script;
  script.has_prediction = [](int k) { return k % 5 == 0; };
  GraspSchema schema(params, start_pose());
  const auto outs = run(schema, script, kDoneStep);
  for (int k = 0; k < kInterceptStep; ++k) {
    EXPECT_LT(pose_error(outs[k].X_WT, script.object.X_WT_true(k * kPeriod, params, 0.08)), kTol)
        << k;
  }
  EXPECT_LT(
      pose_error(outs[kContactStep].X_WT, script.object.X_WT_true(kContactStep * kPeriod, params)),
      kTol);
}

TEST(GraspSchema, ExtrapolationFollowsTheCircleBothWaysAndTheLineWhenStraight) {
  const CircleObject ccw;
  for (const Ticks dt :
       {Ticks{0}, kPeriod, 20 * kPeriod, -7 * kPeriod, 6 * core::kTicksPerSecond}) {
    SCOPED_TRACE(dt);
    const Ticks t0 = 3 * kPeriod;
    const ObjectPrediction e = extrapolate_prediction(ccw.at(t0), t0 + dt);
    const ObjectPrediction want = ccw.at(t0 + dt);
    EXPECT_EQ(e.t, t0 + dt);
    EXPECT_LT((e.p_W - want.p_W).norm(), kTol);
    EXPECT_LT((e.v_W - want.v_W).norm(), kTol);
    EXPECT_NEAR(std::remainder(e.heading_rad - want.heading_rad, 2 * std::numbers::pi), 0, kTol);
    EXPECT_LE(std::abs(e.heading_rad), std::numbers::pi);

    ObjectPrediction p = ccw.at(t0);  // run backwards along the same circle: κ flips sign
    p.v_W = -p.v_W;
    p.heading_rad += std::numbers::pi;
    p.curvature_1pm = -p.curvature_1pm;
    const ObjectPrediction back = extrapolate_prediction(p, t0 + dt);
    EXPECT_LT((back.p_W - ccw.at(t0 - dt).p_W).norm(), kTol);
  }
  ObjectPrediction line;
  line.p_W = Vec3(0.1, 0.2, 0.3);
  line.v_W = Vec3(0.3, -0.4, 0.01);
  line.heading_rad = std::atan2(-0.4, 0.3);
  const ObjectPrediction l = extrapolate_prediction(line, 2 * core::kTicksPerSecond);
  EXPECT_LT((l.p_W - (line.p_W + 2.0 * line.v_W)).norm(), 1e-12);
  EXPECT_LT((l.v_W - line.v_W).norm(), 1e-15);
  line.curvature_1pm = 1e-300;  // δ underflows: still the line, no NaN
  EXPECT_LT((extrapolate_prediction(line, 2 * core::kTicksPerSecond).p_W - l.p_W).norm(), 1e-12);
}

TEST(GraspSchema, ArmSettlingGatesTheStableCountWhenTheToolIsMeasured) {
  const GraspSchemaParams params = test_params();
  Script script;
  script.measured = [&](int k) -> std::optional<Pose> {
    Pose X = script.object.X_WT_true(k * kPeriod, params, 0.08);  // at the hover command
    if (k < 40) X.translation().x() += 0.05;                      // still on its way
    if (k == 41) X.translation().y() += 0.009;                    // within 1 cm: settled
    return X;
  };
  GraspSchema schema(params, start_pose());
  const auto outs = run(schema, script, 70);
  EXPECT_EQ(outs[39].stable_count, 0);
  EXPECT_EQ(first_step_in(outs, GraspState::kIntercept), 40 + 24);
}

TEST(GraspSchema, ANonFiniteResidualDuringInterceptAborts) {
  Script script;
  script.residual = [](int k) {
    return k == 30 ? std::numeric_limits<double>::infinity() : kQuiet;
  };
  GraspSchema schema(test_params(), start_pose());
  const auto outs = run(schema, script, 32);
  EXPECT_EQ(outs[29].state, GraspState::kIntercept);
  EXPECT_EQ(outs[30].state, GraspState::kAbort);
}

TEST(GraspSchema, TimeGoingBackwardsIsAnError) {
  GraspSchema schema(test_params(), start_pose());
  const Script script;
  schema.step(script.input(5));
  schema.step(script.input(5));  // the same tick again is fine
  try {
    schema.step(script.input(4));
    FAIL() << "expected core::Error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), "grasp");
    EXPECT_EQ(e.field(), "t");
  }
}

TEST(GraspSchema, BadParamsNameTheField) {
  struct Case {
    std::string field;
    std::function<void(GraspSchemaParams&)> set;
  };
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Case> cases = {
      {"safety_height_m", [](auto& p) { p.safety_height_m = 0.0; }},
      {"safety_height_m", [](auto& p) { p.safety_height_m = kNaN; }},
      {"grasp_height_m", [](auto& p) { p.grasp_height_m = -0.01; }},
      {"grasp_height_m", [&](auto& p) { p.grasp_height_m = inf; }},
      {"stable_residual_m", [](auto& p) { p.stable_residual_m = 0.0; }},
      {"stable_residual_m", [](auto& p) { p.stable_residual_m = kNaN; }},
      {"stable_steps", [](auto& p) { p.stable_steps = 0; }},
      {"stable_steps", [](auto& p) { p.stable_steps = -3; }},
      {"settle_tolerance_m", [](auto& p) { p.settle_tolerance_m = -1.0; }},
      {"abort_residual_m", [](auto& p) { p.abort_residual_m = 0.004; }},  // < stable threshold
      {"abort_residual_m", [](auto& p) { p.abort_residual_m = kNaN; }},
      {"intercept_s", [](auto& p) { p.intercept_s = 0.0; }},
      {"intercept_s", [](auto& p) { p.intercept_s = 1e-9; }},  // under one tick
      {"intercept_s", [&](auto& p) { p.intercept_s = inf; }},
      {"profile", [](auto& p) { p.profile = static_cast<DriveProfile>(7); }},
      {"abort_retreat_s", [](auto& p) { p.abort_retreat_s = -0.1; }},
      {"close_s", [](auto& p) { p.close_s = kNaN; }},
      {"close_s", [](auto& p) { p.close_s = 6.0; }},
      {"lift_height_m", [](auto& p) { p.lift_height_m = 0.0; }},
      {"lift_height_m", [](auto& p) { p.lift_height_m = 0.6; }},
      {"lift_s", [](auto& p) { p.lift_s = kNaN; }},
      {"settle_jaw_tolerance_rad", [](auto& p) { p.settle_jaw_tolerance_rad = 0.0; }},
      {"settle_jaw_tolerance_rad", [](auto& p) { p.settle_jaw_tolerance_rad = 2.0; }},
      {"straight_curvature_1pm", [](auto& p) { p.straight_curvature_1pm = -1.0; }},
      {"straight_entry_s", [](auto& p) { p.straight_entry_s = 6.0; }},
      {"straight_entry_s", [](auto& p) { p.straight_entry_s = kNaN; }},
      {"close_jaw_tolerance_rad", [](auto& p) { p.close_jaw_tolerance_rad = 2.0; }},
      {"close_wait_s", [](auto& p) { p.close_wait_s = kNaN; }},
      {"approach_s", [](auto& p) { p.approach_s = -0.1; }},
      {"approach_s", [](auto& p) { p.approach_s = 11.0; }},
      {"min_track_m", [](auto& p) { p.min_track_m = -0.1; }},
      {"min_track_m", [](auto& p) { p.min_track_m = kNaN; }},
      {"q6_room_margin_rad", [](auto& p) { p.q6_room_margin_rad = -0.1; }},
      {"q6_room_margin_rad", [](auto& p) { p.q6_room_margin_rad = 4.0; }},
      {"consistency_lag_s", [](auto& p) { p.consistency_lag_s = 1.5; }},
      {"consistency_heading_rad", [](auto& p) { p.consistency_heading_rad = 0.0; }},
      {"consistency_m", [](auto& p) { p.consistency_m = kNaN; }},
  };
  EXPECT_NO_THROW(GraspSchemaParams{}.validate());
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    GraspSchemaParams p;
    c.set(p);
    try {
      GraspSchema schema(p, start_pose());
      ADD_FAILURE() << "expected core::Error";
    } catch (const core::Error& e) {
      EXPECT_EQ(e.source(), "grasp");
      EXPECT_EQ(e.field(), c.field);
      EXPECT_FALSE(e.expected().empty());
    }
  }
  Pose bad = start_pose();
  bad.translation().x() = kNaN;
  try {
    GraspSchema schema({}, bad);
    ADD_FAILURE() << "expected core::Error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.field(), "X_WT_start");
  }
}

TEST(GraspSchema, StepsWithoutATransitionDoNotAllocate) {
  Script script;
  script.has_prediction = [](int k) { return k >= 2 && k % 3 != 0; };
  script.residual = [](int k) { return k == 30 ? 0.02 : kQuiet; };
  script.measured = [&](int k) -> std::optional<Pose> {
    return script.object.X_WT_true(k * kPeriod, test_params(), 0.08);
  };
  GraspSchema schema(test_params(), start_pose());
  std::int64_t steady_allocs = 0, transition_allocs = 0;
  int steady_steps = 0;
  for (int k = 0; k < 140; ++k) {
    const GraspSchemaInput in = script.input(k);
    const std::size_t log_before = schema.log().size();
    const auto before = bench::operator_new_calls();
    const GraspSchemaOutput o = schema.step(in);
    const auto allocs = bench::operator_new_calls() - before;
    if (schema.log().size() == log_before) {
      steady_allocs += allocs;
      ++steady_steps;
    } else {
      transition_allocs += allocs;
    }
    ASSERT_TRUE(o.X_WT.matrix().allFinite());
  }
  EXPECT_EQ(schema.state(), GraspState::kDone);
  EXPECT_GT(steady_steps, 120);
  EXPECT_EQ(steady_allocs, 0);
  EXPECT_GT(transition_allocs, 0) << "the counter is live: a log entry allocates its reason";
}

}  // namespace
}  // namespace trackgrasp::control

namespace trackgrasp::control {
namespace {

// Open loop (the paper's) ignores a prediction that changes during INTERCEPT; closed loop
// follows it. A straight run along +x at 0.2 m/s; from the 5th intercept step on the host's
// prediction moves 2 cm across (residual kept below the abort threshold).
TEST(GraspSchema, ClosedLoopInterceptFollowsAChangedPredictionOpenLoopDoesNot) {
  auto contact_y = [](bool closed) {
    GraspSchemaParams p;
    p.closed_loop_intercept = closed;
    p.min_track_m = 0.0;
    p.approach_s = 0.0;
    GraspSchema schema(p, core::make_pose(R_O_tool_down(), core::Vec3(0.5, 0.0, 0.2)));
    const core::Ticks period = 20 * core::kTicksPerMillisecond;
    int intercept_steps = 0;
    double y = 0.0;
    for (int k = 0; k < 200; ++k) {
      const core::Ticks t = k * period;
      GraspSchemaInput in;
      in.t = t;
      const double shift = intercept_steps >= 5 ? 0.02 : 0.0;
      in.prediction =
          ObjectPrediction{t, core::Vec3(0.4 + 0.2 * core::ticks_to_seconds(t), shift, 0.01),
                           core::Vec3(0.2, 0, 0), 0.0, 0.0};
      const GraspSchemaOutput out = schema.step(in);
      if (out.state == GraspState::kIntercept) ++intercept_steps;
      if (out.state == GraspState::kGrasp) {
        y = out.X_WT.translation().y();
        break;
      }
    }
    return y;
  };
  EXPECT_NEAR(contact_y(false), 0.0, 1e-9);
  EXPECT_NEAR(contact_y(true), 0.02, 1e-9);
}

// --- ours, past the paper: q6 room, jaws settled, heading consistency, tracked distance ---

/// The script's circle turns the heading counter-clockwise by κ·u·(intercept + close) =
/// (0.2/0.3)·(0.4 + 0.15) = 0.367 rad during an intercept; with the 0.3 rad margin it needs
/// 0.667 rad of room.
GraspSchemaInput with_room(GraspSchemaInput in, double ccw_rad, double cw_rad) {
  in.jaw_room = GraspSchemaInput::JawRoom{ccw_rad, cw_rad};
  return in;
}

TEST(GraspSchema, RefusesTheInterceptWhileQ6LacksRoomAndSaysWhyInItsLog) {
  const Script script;
  GraspSchema schema(test_params(), start_pose());
  int refusals = 0;
  for (int k = 0; k < 80; ++k) {
    const GraspSchemaOutput o = schema.step(with_room(script.input(k), 0.6, 8.0));
    ASSERT_NE(o.state, GraspState::kIntercept) << "step " << k;
    EXPECT_EQ(o.stable_count, 0) << "the count restarts on every step without room";
    if (o.jaw_half_turn != 0) {
      EXPECT_EQ(o.jaw_half_turn, +1) << "room is wanted counter-clockwise";
      ++refusals;
    }
  }
  EXPECT_EQ(refusals, 80);  // every TRACK step asks, the first logs it
  ASSERT_EQ(schema.log().size(), 2u);
  const GraspTransition& tr = schema.log()[1];
  EXPECT_EQ(tr.from, GraspState::kTrack);
  EXPECT_EQ(tr.to, GraspState::kTrack);
  EXPECT_NE(tr.reason.find("q6 has 0.6 rad of room counter-clockwise"), std::string::npos)
      << tr.reason;
  EXPECT_NE(tr.reason.find("half turn"), std::string::npos) << tr.reason;
  // Enough room (0.7 rad ≥ 0.667): the nominal timeline.
  GraspSchema roomy(test_params(), start_pose());
  int intercept = -1;
  for (int k = 0; k < 40 && intercept < 0; ++k)
    if (roomy.step(with_room(script.input(k), 0.7, 8.0)).state == GraspState::kIntercept)
      intercept = k;
  EXPECT_EQ(intercept, kInterceptStep);
  // The gate off (the 1993 schema): room is not looked at.
  GraspSchemaParams off = test_params();
  off.q6_room_gate = false;
  GraspSchema paper(off, start_pose());
  intercept = -1;
  for (int k = 0; k < 40 && intercept < 0; ++k)
    if (paper.step(with_room(script.input(k), 0.0, 0.0)).state == GraspState::kIntercept)
      intercept = k;
  EXPECT_EQ(intercept, kInterceptStep);
}

TEST(GraspSchema, NoLimitForcedHalfTurnOfTheJawsFromInterceptToDone) {
  for (const bool gate : {true, false}) {
    SCOPED_TRACE(gate);
    GraspSchemaParams p = test_params();
    p.q6_room_gate = gate;
    GraspSchema schema(p, start_pose());
    const Script script;
    for (int k = 0; k <= kDoneStep + 5; ++k) {
      const GraspSchemaOutput o = schema.step(with_room(script.input(k), 8.0, 8.0));
      const bool fingers_near = o.state == GraspState::kIntercept ||
                                o.state == GraspState::kGrasp || o.state == GraspState::kLift ||
                                o.state == GraspState::kDone;
      EXPECT_EQ(o.allow_limit_half_turn, !(gate && fingers_near)) << "step " << k;
      EXPECT_EQ(o.jaw_half_turn, 0) << "step " << k;
    }
    EXPECT_EQ(schema.state(), GraspState::kDone);
  }
}

TEST(GraspSchema, JawsStillTurningAreNotStableJawsHalfATurnAroundAre) {
  const GraspSchemaParams params = test_params();
  auto intercept_step = [&](double jaw_offset_rad) {
    Script script;
    script.measured = [&, jaw_offset_rad](int k) -> std::optional<Pose> {
      Pose X = script.object.X_WT_true(k * kPeriod, params, params.safety_height_m);
      X.linear() = X.linear() * Eigen::AngleAxisd(jaw_offset_rad, Vec3::UnitZ()).matrix();
      return X;
    };
    GraspSchema schema(params, start_pose());
    for (int k = 0; k < 60; ++k)
      if (schema.step(script.input(k)).state == GraspState::kIntercept) return k;
    return -1;
  };
  EXPECT_EQ(intercept_step(0.0), kInterceptStep);
  EXPECT_EQ(intercept_step(0.16), kInterceptStep);  // within 0.17 rad
  EXPECT_EQ(intercept_step(0.3), -1);
  EXPECT_EQ(intercept_step(std::numbers::pi), kInterceptStep);  // the jaws are symmetric
}

TEST(GraspSchema, TheInterceptWaitsUntilThePredictionsRanTheMinimumTrackDistance) {
  GraspSchemaParams params = test_params();
  params.min_track_m = 0.49;  // at 0.2 m/s: 2.45 s, reached at step 123
  GraspSchema schema(params, start_pose());
  const Script script;
  int intercept = -1;
  for (int k = 0; k < 200 && intercept < 0; ++k)
    if (schema.step(script.input(k)).state == GraspState::kIntercept) intercept = k;
  EXPECT_EQ(intercept, 123);
}

TEST(GraspSchema, TheFirstHoverIsReachedByADriveFromTheStartPoseNotAJump) {
  GraspSchemaParams params = test_params();
  params.approach_s = 0.4;  // 20 periods
  GraspSchema schema(params, start_pose());
  const Script script;
  const auto outs = run(schema, script, 80);
  // Step 0 enters TRACK at r = 0: still the start pose.
  EXPECT_EQ(outs[0].state, GraspState::kTrack);
  EXPECT_LT(pose_error(outs[0].X_WT, start_pose()), kTol);
  // Then a straight, smooth move (no step larger than the quintic's peak speed allows) ...
  const double d = (script.object.X_WT_true(0, params, params.safety_height_m).translation() -
                    start_pose().translation())
                       .norm();
  for (int k = 1; k <= 20; ++k) {
    const double step = (outs[k].X_WT.translation() - outs[k - 1].X_WT.translation()).norm();
    EXPECT_LT(step, 1.875 * d / 20.0 + 0.2 * 0.02 + 1e-9) << k;  // peak dr/ds 1.875, + the object
    if (k < 20) {
      EXPECT_EQ(outs[k].stable_count, 0) << "no stable step while approaching, " << k;
    }
  }
  // ... that ends on the hover, and the stable count starts then.
  EXPECT_LT(pose_error(outs[20].X_WT,
                       script.object.X_WT_true(20 * kPeriod, params, params.safety_height_m)),
            kTol);
  EXPECT_EQ(first_step_in(outs, GraspState::kIntercept), 20 + kInterceptStep);
}

TEST(GraspSchema, ParkedTrackingHoldsTheStartPoseUntilThePredictionsAreStableAndFarEnough) {
  GraspSchemaParams params = test_params();
  params.park_until_stable = true;
  params.approach_s = 0.4;   // 20 periods
  params.min_track_m = 0.2;  // at 0.2 m/s: 1 s, 50 periods
  Script script;
  // Noisy until step 60, then quiet; a coasting prediction at steps 70..74 restarts the count.
  script.residual = [](int k) { return k < 60 ? 0.02 : kQuiet; };
  script.prediction_age = [](int k) { return k >= 70 && k < 75 ? 0.5 : -0.09; };
  GraspSchema schema(params, start_pose());
  const auto outs = run(schema, script, 200);
  // Stable from 75 on: the 25th stable step is 99 (75 + 24); min_track was run long before.
  const int track = first_step_in(outs, GraspState::kTrack);
  EXPECT_EQ(track, 99);
  for (int k = 0; k < track; ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(outs[k].state, GraspState::kAcquire);
    EXPECT_LT(pose_error(outs[k].X_WT, start_pose()), 1e-15) << "the arm stays parked";
  }
  ASSERT_FALSE(schema.log().empty());
  EXPECT_EQ(schema.log()[0].from, GraspState::kAcquire);
  EXPECT_NE(schema.log()[0].reason.find("parked until stable"), std::string::npos)
      << schema.log()[0].reason;
  // Then the approach (no stable step during it) and TRACK's own 25 stable steps.
  EXPECT_EQ(first_step_in(outs, GraspState::kIntercept), track + 20 + kInterceptStep);

  // Without parking the same script leaves ACQUIRE on the first valid prediction.
  params.park_until_stable = false;
  GraspSchema eager(params, start_pose());
  EXPECT_EQ(first_step_in(run(eager, script, 5), GraspState::kTrack), 0);
}

TEST(GraspSchema, ParkedTrackingAlsoWaitsForTheMinimumTrackDistance) {
  GraspSchemaParams params = test_params();
  params.park_until_stable = true;
  params.min_track_m = 0.49;  // at 0.2 m/s: 2.45 s, reached at step 123 (as unparked)
  GraspSchema schema(params, start_pose());
  const auto outs = run(schema, Script{}, 200);
  EXPECT_EQ(first_step_in(outs, GraspState::kTrack), 123);
}

// Contact on a straight: the schema records the predictions' positions per cm run, and once it
// has a lap it starts the INTERCEPT only when the contact, and the closing after it, fall on a
// straight of the lap before. A stadium (two 0.3 m straights, half circles of 0.15 m) at
// 0.2 m/s: unplanned, the contact lands in a bend; planned, on the next straight.
/// The stadium (tests/support/stadium.hpp) run at 0.2 m/s from t = 0, placed on the table.
struct StadiumObject {
  static constexpr double kSpeed = 0.2, kStraight = testing::Stadium::kStraightM;
  static double lap() { return testing::Stadium::kLapM; }
  /// Where arc length s lies: 0 / 2 the straights, 1 / 3 the bends, and how far into it.
  static int part(double s, double& into) {
    const testing::Stadium::Point o = testing::Stadium::at(s);
    into = o.into_m;
    return o.part;
  }
  static ObjectPrediction at(Ticks t) {
    const testing::Stadium::Point o = testing::Stadium::at(kSpeed * core::ticks_to_seconds(t));
    ObjectPrediction p;
    p.t = t;
    p.p_W = Vec3(0.45, 0.0, 0.01) + o.p;
    p.v_W = kSpeed * Vec3(std::cos(o.heading_rad), std::sin(o.heading_rad), 0.0);
    p.heading_rad = std::remainder(o.heading_rad, 2.0 * std::numbers::pi);
    p.curvature_1pm = o.curvature_1pm;
    return p;
  }
};

TEST(GraspSchema, ThePlannedContactFallsOnAStraightOfTheRecordedLap) {
  // The contact's arc length, and where on the stadium it lies.
  auto contact_s = [](double straight_curvature_1pm, double straight_entry_s = 0.0) {
    GraspSchemaParams params = test_params();
    params.min_track_m = 2.0;  // 10 s: unplanned, the contact (+0.4 s) is 0.54 m into a lap
    params.straight_curvature_1pm = straight_curvature_1pm;
    params.straight_entry_s = straight_entry_s;
    GraspSchema schema(params, start_pose());
    for (int k = 0; k < 1500; ++k) {
      GraspSchemaInput in;
      in.t = k * kPeriod;
      in.prediction = StadiumObject::at(in.t);
      in.residual_m = kQuiet;
      if (schema.step(in).state == GraspState::kIntercept)
        return StadiumObject::kSpeed * core::ticks_to_seconds(in.t + core::seconds_to_ticks(0.4));
    }
    return -1.0;
  };
  double into = 0.0;
  const double unplanned = contact_s(0.0);
  ASSERT_GT(unplanned, 1.9);
  EXPECT_EQ(StadiumObject::part(unplanned, into), 1) << "unplanned: in the first bend";
  const double planned = contact_s(3.0);
  ASSERT_GT(planned, unplanned);
  EXPECT_LT(planned, unplanned + StadiumObject::lap()) << "the next straight, not a lap later";
  EXPECT_EQ(StadiumObject::part(planned, into), 2) << "planned: on the second straight";
  EXPECT_GE(into, 0.02 - 0.01);  // the margin, to a bin
  EXPECT_LE(into + StadiumObject::kSpeed * 0.15, StadiumObject::kStraight - 0.02 + 0.01);
  // With an entry time the contact waits until the train is that long into the straight:
  // 0.5 s at 0.2 m/s = 10 cm, on the same straight.
  const double entered = contact_s(3.0, 0.5);
  EXPECT_EQ(StadiumObject::part(entered, into), 2) << "entered: on the second straight";
  EXPECT_GE(into, 0.10 - 0.01);
  EXPECT_LE(into, 0.10 + 0.02);
  EXPECT_LE(into + StadiumObject::kSpeed * 0.15, StadiumObject::kStraight - 0.02 + 0.01);
}

// A parked arm that misses its straight drives back to the park rather than hover (the host
// coasts while the arm is near) and plans again. The stadium at 0.2 m/s, parked: the first
// planned approach is spoilt by an unsteady second in TRACK (the stable count restarts, the
// straight passes); the arm returns to the park over approach_s, leaves it again for a later
// straight, and its contact falls on that one.
TEST(GraspSchema, AMissedStraightSendsTheParkedArmBackToItsPark) {
  GraspSchemaParams params = test_params();
  params.park_until_stable = true;
  params.min_track_m = 2.0;
  params.approach_s = 0.4;
  params.straight_curvature_1pm = 3.0;
  GraspSchema schema(params, start_pose());
  int first_track = -1, back = -1, second_track = -1, intercept = -1;
  double max_return_step_m = 0.0;
  Pose previous = start_pose();
  for (int k = 0; k < 2000 && intercept < 0; ++k) {
    GraspSchemaInput in;
    in.t = k * kPeriod;
    in.prediction = StadiumObject::at(in.t);
    // Unsteady for 1 s from 0.4 s after the approach (20 steps): the count restarts and the
    // planned straight (30 cm, 1.5 s at 0.2 m/s) passes.
    const bool unsteady =
        first_track >= 0 && back < 0 && k >= first_track + 40 && k < first_track + 90;
    in.residual_m = unsteady ? 0.05 : kQuiet;
    const GraspSchemaOutput o = schema.step(in);
    if (o.state == GraspState::kTrack && first_track < 0) first_track = k;
    if (o.state == GraspState::kAcquire && first_track >= 0 && back < 0) back = k;
    if (o.state == GraspState::kAcquire && back >= 0)
      max_return_step_m =
          std::max(max_return_step_m, (o.X_WT.translation() - previous.translation()).norm());
    if (o.state == GraspState::kTrack && back >= 0 && second_track < 0) {
      second_track = k;
      EXPECT_LT((previous.translation() - start_pose().translation()).norm(), 1e-9)
          << "parked again before the second approach";
    }
    if (o.state == GraspState::kIntercept) intercept = k;
    previous = o.X_WT;
  }
  ASSERT_GE(first_track, 0);
  ASSERT_GT(back, first_track) << "the missed straight sends the arm back";
  ASSERT_GT(second_track, back);
  ASSERT_GT(intercept, second_track);
  // The return is a drive, not a jump: the park is ~0.4 m from the hover, and a quintic over
  // 0.4 s moves at most 1.875 × 0.4 m / 0.4 s × 20 ms ≈ 3.8 cm per period.
  EXPECT_LT(max_return_step_m, 0.05);
  const auto& log = schema.log();
  const auto it = std::find_if(log.begin(), log.end(), [](const GraspTransition& tr) {
    return tr.from == GraspState::kTrack && tr.to == GraspState::kAcquire;
  });
  ASSERT_NE(it, log.end());
  EXPECT_NE(it->reason.find("back to the park"), std::string::npos) << it->reason;
  double into = 0.0;
  const double contact = StadiumObject::kSpeed *
                         core::ticks_to_seconds(intercept * kPeriod + core::seconds_to_ticks(0.4));
  const int part = StadiumObject::part(contact, into);
  EXPECT_TRUE(part == 0 || part == 2) << "contact " << contact << " m, part " << part;
}

// The close gate: at the contact time the jaws close only once the measured jaws are within
// close_jaw_tolerance_rad of the command; until then INTERCEPT holds the grasp pose, and
// close_wait_s after the contact time it aborts. The measured tool is the previous step's
// command (one period behind: ≤ 4 mm at 0.2 m/s) turned about z_T by `offset(k)`.
TEST(GraspSchema, TheCloseGateWaitsForTheJawsAndAbortsWhenTheyNeverAlign) {
  struct Result {
    int grasp = -1, abort = -1;
    std::string abort_reason;
  };
  auto run_gate = [](double tolerance_rad, const std::function<double(int)>& offset) {
    GraspSchemaParams params = test_params();
    params.close_jaw_tolerance_rad = tolerance_rad;
    params.close_wait_s = 0.3;  // 15 periods
    const Script script;
    GraspSchema schema(params, start_pose());
    std::optional<Pose> measured;
    Result r;
    for (int k = 0; k < 80; ++k) {
      GraspSchemaInput in = script.input(k);
      in.X_WT_measured = measured;
      const GraspSchemaOutput o = schema.step(in);
      if (o.state == GraspState::kGrasp && r.grasp < 0) r.grasp = k;
      if (o.state == GraspState::kAbort && r.abort < 0) {
        r.abort = k;
        r.abort_reason = schema.log().back().reason;
      }
      if (o.state == GraspState::kIntercept && k > kContactStep) {
        // Waiting: the grasp pose on the moving object, fingers still open.
        EXPECT_LT(pose_error(o.X_WT, X_WO_of(script.object.at(o.t)) * X_OG_of(params)), 1e-6)
            << "step " << k;
        EXPECT_EQ(o.gripper, GripperCommand::kOpen);
      }
      measured = o.X_WT;
      measured->linear() =
          measured->linear() * Eigen::AngleAxisd(offset(k), Vec3::UnitZ()).matrix();
    }
    return r;
  };
  const auto aligned = [](int) { return 0.0; };
  const auto late = [](int k) { return k < kContactStep + 5 ? 0.1 : 0.0; };
  const auto never = [](int) { return 0.1; };
  EXPECT_EQ(run_gate(0.05, aligned).grasp, kContactStep);
  EXPECT_EQ(run_gate(0.05, [](int) { return std::numbers::pi; }).grasp, kContactStep);
  // Aligned from step contact + 5 on: measured one step later, the close on the step after.
  EXPECT_EQ(run_gate(0.05, late).grasp, kContactStep + 6);
  const Result r = run_gate(0.05, never);
  EXPECT_EQ(r.grasp, -1);
  EXPECT_EQ(r.abort, kContactStep + 15);
  EXPECT_NE(r.abort_reason.find("not closed"), std::string::npos) << r.abort_reason;
  EXPECT_EQ(run_gate(0.0, never).grasp, kContactStep);  // off: closes at the contact time
  EXPECT_EQ(run_gate(0.2, never).grasp, kContactStep);  // 0.1 rad is within 0.2
}

// Prediction consistency (consistency_lag_s = 0.1 s, 5 periods): a TRACK step is stable only
// once a prediction 5 steps old exists and agrees with the latest; a heading that jumps by
// 0.2 rad (> 0.05) is disagreement for the 5 steps until the held one has jumped too; at the
// contact time the jaws wait for agreement, and abort close_wait_s after it when it never comes.
TEST(GraspSchema, PredictionConsistencyHoldsTheCountAndTheClose) {
  auto run_with = [](double lag_s, const std::function<double(int)>& heading_offset) {
    GraspSchemaParams params = test_params();
    params.consistency_lag_s = lag_s;
    params.close_wait_s = 0.3;  // 15 periods
    Script script;
    script.heading_offset = heading_offset;
    GraspSchema schema(params, start_pose());
    const std::vector<GraspSchemaOutput> outs = run(schema, script, 90);
    struct {
      int intercept, grasp, abort;
      std::string abort_reason;
    } r{first_step_in(outs, GraspState::kIntercept), first_step_in(outs, GraspState::kGrasp),
        first_step_in(outs, GraspState::kAbort), ""};
    for (const GraspTransition& tr : schema.log())
      if (tr.to == GraspState::kAbort && r.abort_reason.empty()) r.abort_reason = tr.reason;
    return r;
  };
  const auto none = [](int) { return 0.0; };
  EXPECT_EQ(run_with(0.0, none).intercept, kInterceptStep);  // off
  const auto steady = run_with(0.1, none);
  EXPECT_EQ(steady.intercept, kInterceptStep + 5);  // no prediction 0.1 s old before step 5
  EXPECT_EQ(steady.grasp, kInterceptStep + 5 + 20);
  // A jump at step 10: steps 10..14 disagree, the count starts again at 15.
  EXPECT_EQ(run_with(0.1, [](int k) { return k >= 10 ? 0.2 : 0.0; }).intercept,
            15 + kInterceptStep);
  // A jump two steps before the contact (step 49): the close waits until step 47 + 5.
  const auto late = run_with(0.1, [](int k) { return k >= 47 ? 0.2 : 0.0; });
  EXPECT_EQ(late.intercept, 29);
  EXPECT_EQ(late.grasp, 52);
  // A heading that keeps jumping from step 40 on: never closed, aborted 15 steps after contact.
  const auto never = run_with(0.1, [](int k) { return k >= 40 ? 0.2 * (k % 2) : 0.0; });
  EXPECT_EQ(never.grasp, -1);
  EXPECT_EQ(never.abort, 49 + 15);
  EXPECT_NE(never.abort_reason.find("disagree"), std::string::npos) << never.abort_reason;
}

TEST(GraspSchema, TheNewTestsAllocateNothingOnStepsWithoutATransition) {
  // Approach, q6 room (refused for a while, then given), jaws settled.
  GraspSchemaParams params = test_params();
  params.approach_s = 0.3;
  params.min_track_m = 0.2;
  Script script;
  script.measured = [&](int k) -> std::optional<Pose> {
    return script.object.X_WT_true(k * kPeriod, params, params.safety_height_m);
  };
  GraspSchema schema(params, start_pose());
  std::int64_t steady_allocs = 0;
  int steady_steps = 0;
  for (int k = 0; k < 200; ++k) {
    const GraspSchemaInput in = with_room(script.input(k), k < 60 ? 0.2 : 8.0, 8.0);
    const std::size_t log_before = schema.log().size();
    const auto before = bench::operator_new_calls();
    schema.step(in);
    if (schema.log().size() == log_before) {
      steady_allocs += bench::operator_new_calls() - before;
      ++steady_steps;
    }
  }
  EXPECT_EQ(schema.state(), GraspState::kDone);
  EXPECT_GT(steady_steps, 180);
  EXPECT_EQ(steady_allocs, 0);
}

TEST(GraspSchema, EveryLoggedTransitionIsAnEdgeOfTheTransitionsTable) {
  // A run through every state, an abort included, against grasp_states.hpp's kGraspEdges.
  Script script;
  script.residual = [](int k) { return k == 30 ? 0.02 : kQuiet; };  // aborts the intercept
  GraspSchema schema(test_params(), start_pose());
  run(schema, script, 120);
  ASSERT_EQ(schema.log().size(), 8u);
  EXPECT_EQ(schema.state(), GraspState::kDone);
  for (const GraspTransition& tr : schema.log()) {
    EXPECT_TRUE(is_grasp_edge(tr.from, tr.to)) << to_string(tr.from) << " -> " << to_string(tr.to);
  }
}

}  // namespace
}  // namespace trackgrasp::control

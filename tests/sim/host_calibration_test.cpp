// The host's own calibration (sim/host_calibration.hpp) and the oracles a run lists (DESIGN §10,
// issue 23): chessboards rendered through the true cameras at the scenario's 256 x 256 with its
// sensor model, the rig calibrated from them and anchored to W by a board on the table.
#include "trackgrasp/sim/host_calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

render::RenderParams board_view_params(const SimScenario& s) {
  render::RenderParams p = s.run.render;
  p.sensor = s.run.render_vision.sensor;
  return p;
}

TEST(HostCalibration, CalibratesTheTrueCamerasFromRenderedBoardsToAFewMillimetres) {
  const SimScenario s = load_sim_scenario("default");
  const core::StereoRig truth = render::default_rig(s.run.world, 256, 256);
  const HostCalibration a = calibrate_host_rig(s.run.world, truth, board_view_params(s), {});
  const RigError& e = a.error;
  std::printf(
      "host calibration: %d views, RMS %.3f/%.3f px, stereo %.3f px; centres %.1f/%.1f mm, "
      "rotations %.2f/%.2f deg, fx %+.2f/%+.2f %%, track %.2f mm RMS (max %.2f)\n",
      a.views_used, a.rms_px[0], a.rms_px[1], a.stereo_rms_px, e.centre_mm[0], e.centre_mm[1],
      e.rotation_deg[0], e.rotation_deg[1], e.focal_percent[0], e.focal_percent[1], e.track_rms_mm,
      e.track_max_mm);
  EXPECT_GE(a.views_used, 10);
  EXPECT_LT(a.stereo_rms_px, 0.5);
  // A calibration, not a copy of the truth: the camera centres are off by millimetres, the
  // track's points triangulate within a few (3.4 mm RMS when written).
  EXPECT_GT(e.centre_mm[0], 0.1);
  EXPECT_LT(std::max(e.centre_mm[0], e.centre_mm[1]), 40.0);
  EXPECT_LT(e.track_rms_mm, 6.0);
  EXPECT_LT(e.track_max_mm, 10.0);
  // Deterministic.
  const HostCalibration b = calibrate_host_rig(s.run.world, truth, board_view_params(s), {});
  EXPECT_EQ(a.rig.cameras[0].X_WC.matrix(), b.rig.cameras[0].X_WC.matrix());
  EXPECT_EQ(a.rig.cameras[1].fx, b.rig.cameras[1].fx);
}

TEST(HostCalibration, AReferenceBoardOutOfViewIsAnErrorNamingIt) {
  const SimScenario s = load_sim_scenario("default");
  HostCalibrationParams p;
  p.reference_corner_W = core::Vec3(5.0, 5.0, 0.0);
  try {
    calibrate_host_rig(s.run.world, render::default_rig(s.run.world, 256, 256),
                       board_view_params(s), p);
    ADD_FAILURE() << "expected core::Error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.field(), "reference_corner_W");
  }
}

bool lists(const std::vector<std::string>& v, const std::string& k) {
  return std::find(v.begin(), v.end(), k) != v.end();
}

TEST(HostCalibration, ARunListsEveryOracleThatWasOnAndReportsItsOwnCalibration) {
  SimScenario oracle = load_sim_scenario("default", {"duration=1"});
  const ArmRunResult with = run_arm(oracle.run);
  EXPECT_TRUE(lists(with.summary.oracles, "true_rig"));
  EXPECT_FALSE(with.summary.host_calibration.has_value());

  SimScenario honest = load_sim_scenario("default", {"duration=1", "oracle.true_rig=false"});
  EXPECT_FALSE(honest.run.uses_true_rig());
  const ArmRunResult without = run_arm(honest.run);
  EXPECT_TRUE(without.summary.oracles.empty());
  ASSERT_TRUE(without.summary.host_calibration.has_value());
  EXPECT_LT(without.summary.host_calibration->error.track_rms_mm, 6.0);

  // The render mode's ego render and bias synthesis are oracles too (both off by default); its
  // rig's default (auto) is the host's own, true_rig=true hands it the truth.
  SimScenario plain = load_sim_scenario("default", {"mode=render", "duration=0.05"});
  EXPECT_TRUE(run_arm(plain.run).summary.oracles.empty());
  SimScenario render = load_sim_scenario(
      "default", {"mode=render", "oracle.ego_render=true", "oracle.bias_synthesis=true"});
  render.run.duration_s = 0.05;
  const ArmRunResult r = run_arm(render.run);
  EXPECT_TRUE(lists(r.summary.oracles, "ego_render"));
  EXPECT_TRUE(lists(r.summary.oracles, "bias_synthesis"));
  EXPECT_FALSE(lists(r.summary.oracles, "true_rig"));
  EXPECT_TRUE(r.summary.host_calibration.has_value());
  SimScenario told = load_sim_scenario("default", {"mode=render", "oracle.true_rig=true"});
  told.run.duration_s = 0.05;
  EXPECT_TRUE(lists(run_arm(told.run).summary.oracles, "true_rig"));

  SimScenario perfect = load_sim_scenario("default", {"duration=1", "mode=perfect"});
  EXPECT_EQ(run_arm(perfect.run).summary.oracles, std::vector<std::string>{"perfect_vision"});
}

TEST(HostCalibration, TheOracleSectionRejectsUnknownKeys) {
  try {
    load_sim_scenario("default", {"oracle.world_state=true"});
    ADD_FAILURE() << "expected core::Error";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("oracle"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trackgrasp::sim

// `trackgrasp sim` scenarios (sim/scenario.hpp): the built-in default, overrides, the strict
// `sim:` section and its errors.
#include "trackgrasp/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::sim {
namespace {

namespace fs = std::filesystem;

using testing::repo_scenario;

std::string error_of(const std::string& file, const std::vector<std::string>& sets) {
  try {
    load_sim_scenario(file, sets);
  } catch (const core::Error& e) {
    return e.what();
  }
  return "";
}

// The error that these overrides of the default scenario give names `part` (a field, a hint).
::testing::AssertionResult default_error_names(const std::vector<std::string>& sets,
                                               const std::string& part) {
  const std::string e = error_of("default", sets);
  if (e.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "the error \"" << e << "\" does not name " << part;
}

class SimScenarioFile : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_scratch_dir("sim_scenario"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    const fs::path p = dir_ / "s.yaml";
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

TEST(SimScenario, TheBuiltInDefaultIsTheRepositoryFile) {
  std::ifstream in(repo_scenario("default.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_TRUE(builtin_scenario_yaml("default").has_value());
  EXPECT_EQ(std::string(*builtin_scenario_yaml("default")), text.str());
}

TEST(SimScenario, TheBuiltInRenderScenarioIsTheRepositoryFile) {
  std::ifstream in(repo_scenario("render.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_TRUE(builtin_scenario_yaml("render").has_value());
  EXPECT_EQ(std::string(*builtin_scenario_yaml("render")), text.str());
  EXPECT_FALSE(builtin_scenario_yaml("render.yaml").has_value());
  EXPECT_EQ(load_sim_scenario("render").resolved_yaml,
            load_sim_scenario(repo_scenario("render.yaml").string()).resolved_yaml);
}

TEST(SimScenario, TheDefaultIsThePapersExperiment) {
  const SimScenario s = load_sim_scenario("default");
  EXPECT_EQ(s.run.vision, HostVision::kModel);
  EXPECT_EQ(s.run.latency_cycles, 15);
  ASSERT_EQ(s.run.world.train.speed.knots.size(), 1u);
  EXPECT_DOUBLE_EQ(s.run.world.train.speed.knots[0].v_mps, 0.2);
  EXPECT_DOUBLE_EQ(s.run.control.trajectory.period_s, 0.02);
  // Latency 0.25 s + the paper's 100 ms look-ahead.
  EXPECT_NEAR(s.run.control.trajectory.host_horizon_s, 0.35, 1e-12);
  EXPECT_EQ(s.render.width, 256);
  ASSERT_TRUE(s.run.rig.has_value());
  EXPECT_EQ(s.run.rig->cameras[0].width, 256);
  EXPECT_EQ(s.run.filter, "best");
}

TEST(SimScenario, ShortAndDottedOverridesApplyBeforeValidation) {
  const SimScenario s =
      load_sim_scenario("default", {"speed=0.3", "filter=paper", "seed=7", "world.train.s0_m=0.25",
                                    "sim.latency_cycles=10", "control.link.drop_probability=0.1"});
  ASSERT_EQ(s.run.world.train.speed.knots.size(), 1u);
  EXPECT_DOUBLE_EQ(s.run.world.train.speed.knots[0].v_mps, 0.3);
  EXPECT_EQ(s.run.filter, "paper");
  EXPECT_EQ(s.run.seed, 7u);
  EXPECT_DOUBLE_EQ(s.run.world.train.s0_m, 0.25);
  EXPECT_NEAR(s.run.control.trajectory.host_horizon_s, 10.0 / 60.0 + 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(s.run.control.link.drop_probability, 0.1);
  EXPECT_NE(s.resolved_yaml.find("paper"), std::string::npos);
}

TEST(SimScenario, OverrideErrorsNameTheKey) {
  EXPECT_TRUE(default_error_names({"sim.filtr=best"}, "sim.filtr"));
  EXPECT_TRUE(default_error_names({"sim.filtr=best"}, "filter"));
  EXPECT_TRUE(default_error_names({"simm.seed=1"}, "did you mean 'sim'"));
  EXPECT_TRUE(default_error_names({"speed"}, "KEY=VALUE"));
  EXPECT_TRUE(default_error_names({"speed=fast"}, "v_mps"));
  EXPECT_TRUE(default_error_names({"filter=kalmann"}, "sim.filter"));
  EXPECT_TRUE(default_error_names({"mode=dream"}, "sim.mode"));
  EXPECT_TRUE(default_error_names({"sim.duration_s=-1"}, "sim.duration_s"));
  EXPECT_TRUE(default_error_names({"sim.seed.x=1"}, "parents are mappings"));
}

TEST(SimScenario, TheHostAndRenderLoopKnobsAreReadAndChecked) {
  // Defaults (scenarios/default.yaml): the filtered height in the packets, 30 warm-up
  // measurements.
  const SimScenario d = load_sim_scenario("default");
  EXPECT_FALSE(d.run.altitude_from_track);
  EXPECT_EQ(d.run.warmup_measurements, 30);
  EXPECT_FALSE(d.run.render_vision.ego_render) << "an oracle: off by default";
  const SimScenario s =
      load_sim_scenario("default", {"sim.altitude=track", "sim.warmup_measurements=45",
                                    "oracle.ego_render=true", "vision.ego_dilate_px=5"});
  EXPECT_TRUE(s.run.altitude_from_track);
  EXPECT_EQ(s.run.altitude_sight_share, 0.0);
  EXPECT_EQ(load_sim_scenario("default", {"sim.altitude_sight_share=0.5"}).run.altitude_sight_share,
            0.5);
  EXPECT_TRUE(default_error_names({"sim.altitude_sight_share=1.5"}, "sim.altitude_sight_share"));
  EXPECT_EQ(s.run.warmup_measurements, 45);
  EXPECT_TRUE(s.run.render_vision.ego_render);
  EXPECT_EQ(s.run.render_vision.ego_dilate_px, 5);
  EXPECT_TRUE(default_error_names({"sim.altitude=sky"}, "sim.altitude"));
  EXPECT_TRUE(d.run.start_q6_most_room);
  EXPECT_FALSE(load_sim_scenario("default", {"sim.start_q6=mid_range"}).run.start_q6_most_room);
  EXPECT_TRUE(default_error_names({"sim.start_q6=top"}, "sim.start_q6"));
  EXPECT_TRUE(default_error_names({"sim.warmup_measurements=0"}, "sim.warmup_measurements"));
  // Superseded and removed (issue 21): each is now an unknown key, named in the error.
  for (const char* removed :
       {"sim.ego_gate_mps", "control.grasp.hover_along_m", "control.grasp.hover_cross_m",
        "control.grasp.stable_heading_window_steps", "control.grasp.stable_heading_rad",
        "control.trajectory.lead_s", "vision.arm_mask", "vision.shadow_mask",
        "vision.shadow_band_px", "vision.mask_margin_m", "vision.mask_margin_px"})
    EXPECT_TRUE(default_error_names({std::string(removed) + "=0"}, removed)) << removed;
  EXPECT_TRUE(default_error_names({"vision.ego_dilate_px=99"}, "vision.ego_dilate_px"));
}

TEST(SimScenario, TheParkedTrackingKnobsAreReadAndChecked) {
  const SimScenario d = load_sim_scenario("default");
  EXPECT_EQ(d.run.arm_coast_m, 0.0);
  EXPECT_FALSE(d.run.start_tool_W.has_value());
  EXPECT_FALSE(d.run.control.grasp.park_until_stable);
  const SimScenario s =
      load_sim_scenario("default", {"sim.arm_coast_m=0.25", "sim.start_tool_W=[0.2, -0.45, 0.3]",
                                    "control.grasp.park_until_stable=true"});
  EXPECT_DOUBLE_EQ(s.run.arm_coast_m, 0.25);
  ASSERT_TRUE(s.run.start_tool_W.has_value());
  EXPECT_DOUBLE_EQ(s.run.start_tool_W->y(), -0.45);
  EXPECT_TRUE(s.run.control.grasp.park_until_stable);
  EXPECT_TRUE(default_error_names({"sim.arm_coast_m=-0.1"}, "sim.arm_coast_m"));
  EXPECT_TRUE(default_error_names({"sim.start_tool_W=[0.2, 0.1]"}, "sim.start_tool_W"));
  EXPECT_TRUE(default_error_names({"sim.start_tool_W=here"}, "sim.start_tool_W"));
  EXPECT_TRUE(default_error_names({"control.grasp.park_until_stable=3"},
                                  "control.grasp.park_until_stable"));
  // The bias synthesis (off by default, on in the render scenario).
  EXPECT_FALSE(d.run.bias_synthesis);
  const SimScenario b =
      load_sim_scenario("default", {"oracle.bias_synthesis=true", "sim.bias_calibrate_after_m=3",
                                    "sim.bias_calibration_m=2", "sim.bias_cell_m=0.03"});
  EXPECT_TRUE(b.run.bias_synthesis);
  EXPECT_EQ(b.run.bias_calibrate_after_m, 3.0);
  EXPECT_EQ(b.run.bias_calibration_m, 2.0);
  EXPECT_EQ(b.run.bias_cell_m, 0.03);
  EXPECT_TRUE(default_error_names({"oracle.bias_synthesis=2"}, "oracle.bias_synthesis"));
  EXPECT_TRUE(default_error_names({"sim.bias_synthesis=true"}, "sim.bias_synthesis"))
      << "moved to the oracle section: the old key says so";
  EXPECT_TRUE(default_error_names({"sim.bias_calibrate_after_m=-1"}, "sim.bias_calibrate_after_m"));
  EXPECT_TRUE(default_error_names({"sim.bias_calibration_m=0"}, "sim.bias_calibration_m"));
  EXPECT_TRUE(default_error_names({"sim.bias_cell_m=1"}, "sim.bias_cell_m"));
  // The host's own calibration scene (honest), not together with the oracle's.
  EXPECT_FALSE(d.run.bias_model);
  const SimScenario m =
      load_sim_scenario("default", {"sim.bias_model=true", "sim.bias_model_texture_m=0.01"});
  EXPECT_TRUE(m.run.bias_model);
  EXPECT_EQ(m.run.bias_model_texture_m, 0.01);
  EXPECT_EQ(m.run.bias_model_samples, 4);
  EXPECT_EQ(load_sim_scenario("default", {"sim.bias_model_samples=1"}).run.bias_model_samples, 1);
  EXPECT_TRUE(default_error_names({"sim.bias_model_samples=0"}, "sim.bias_model_samples"));
  EXPECT_TRUE(default_error_names({"sim.bias_model_samples=17"}, "sim.bias_model_samples"));
  EXPECT_TRUE(default_error_names({"sim.bias_model=3"}, "sim.bias_model"));
  EXPECT_TRUE(default_error_names({"sim.bias_model_texture_m=2"}, "sim.bias_model_texture_m"));
  EXPECT_TRUE(
      default_error_names({"sim.bias_model=true", "oracle.bias_synthesis=true"}, "bias_model"));
  EXPECT_TRUE(default_error_names({"sim.bias_smoothing_cycles=8"}, "sim.bias_smoothing_cycles"))
      << "the old synthesis' key is gone";
  // The shipped render scenario: the render mode with parked tracking and the honest host.
  const SimScenario r = load_sim_scenario(repo_scenario("render.yaml").string());
  EXPECT_EQ(r.run.vision, HostVision::kRender);
  EXPECT_TRUE(r.run.control.grasp.park_until_stable);
  EXPECT_GT(r.run.arm_coast_m, 0.0);
  EXPECT_FALSE(r.run.bias_synthesis);
  EXPECT_FALSE(r.run.render_vision.ego_render);
  EXPECT_TRUE(r.run.bias_model);
  EXPECT_TRUE(r.run.start_tool_W.has_value());
  EXPECT_TRUE(r.run.altitude_from_track);
}

// scenarios/paper1993.yaml (docs/ladder.md's rung 0): the 1993 system as the project builds it.
TEST(SimScenario, ThePaper1993ScenarioIsThe1993System) {
  const SimScenario p = load_sim_scenario(repo_scenario("paper1993.yaml").string());
  EXPECT_EQ(p.run.vision, HostVision::kRender);
  EXPECT_EQ(p.run.filter, "paper");
  const control::GraspSchemaParams& g = p.run.control.grasp;
  EXPECT_FALSE(g.closed_loop_intercept);
  EXPECT_FALSE(g.park_until_stable);  // the arm hovers over the train while it tracks
  EXPECT_FALSE(g.q6_room_gate);
  EXPECT_EQ(g.min_track_m, 0.0);
  EXPECT_EQ(g.straight_curvature_1pm, 0.0);
  EXPECT_EQ(g.close_jaw_tolerance_rad, 0.0);
  // DESIGN §4's pipe1993 program at its defaults.
  const pipe_emu::PipeParams d = pipe_emu::default_params(pipe_emu::Profile::kPipe1993);
  const pipe_emu::PipeParams& q = p.run.render_vision.pipe;
  EXPECT_EQ(q.smooth_kernel, d.smooth_kernel);
  EXPECT_EQ(q.temporal_pair, d.temporal_pair);
  EXPECT_EQ(q.lut_gain, d.lut_gain);
  EXPECT_EQ(q.threshold, d.threshold);
  EXPECT_EQ(q.it_floor, d.it_floor);
  // No oracle: its own rig, no ego render, no bias synthesis.
  EXPECT_FALSE(p.run.uses_true_rig());
  EXPECT_FALSE(p.run.render_vision.ego_render);
  EXPECT_FALSE(p.run.bias_synthesis);
}

TEST_F(SimScenarioFile, UnknownSectionsAndKeysAreErrorsWithTheFile) {
  const std::string f = write("sim:\n  pixel_noise: 1\n");
  const std::string e = error_of(f, {});
  EXPECT_NE(e.find(f), std::string::npos) << e;
  EXPECT_NE(e.find("sim.pixel_noise"), std::string::npos) << e;
  EXPECT_NE(e.find("pixel_noise_px"), std::string::npos) << e;
  EXPECT_NE(error_of(write("simm: {}\n"), {}).find("did you mean 'sim'"), std::string::npos);
}

TEST_F(SimScenarioFile, TheHostHorizonIsDerivedNotSet) {
  const std::string e = error_of(write("control:\n  trajectory: {host_horizon_s: 0.3}\n"), {});
  EXPECT_NE(e.find("control.trajectory.host_horizon_s"), std::string::npos) << e;
  EXPECT_NE(e.find("lookahead_s"), std::string::npos) << e;
}

TEST_F(SimScenarioFile, DropoutsAreReadAndChecked) {
  const SimScenario s =
      load_sim_scenario(write("sim:\n  dropouts:\n    - {start_s: 5, duration_s: 0.5}\n"
                              "    - {start_s: 9, duration_s: 1, camera: 1}\n"));
  ASSERT_EQ(s.run.dropouts.size(), 2u);
  EXPECT_EQ(s.run.dropouts[0].camera, -1);
  EXPECT_DOUBLE_EQ(s.run.dropouts[0].duration_s, 0.5);
  EXPECT_EQ(s.run.dropouts[1].camera, 1);
  EXPECT_NE(error_of(write("sim:\n  dropouts: [{start_s: 5}]\n"), {}).find("sim.dropouts[0]"),
            std::string::npos);
  EXPECT_NE(error_of(write("sim:\n  dropouts: [{start_s: 5, duration_s: 1, camera: 2}]\n"), {})
                .find("sim.dropouts[0].camera"),
            std::string::npos);
  EXPECT_NE(error_of(write("sim:\n  dropouts: 3\n"), {}).find("sim.dropouts"), std::string::npos);
}

TEST(SimScenario, EveryShippedScenarioLoads) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(repo_scenario("").parent_path())) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(load_sim_scenario(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 6);  // default, speed_10, speed_30, reversal, packet_loss, dropouts (+ arm_bend)
}

TEST(SimScenario, ADocumentInMemoryLoadsLikeTheFile) {
  const SimScenario a = load_sim_scenario(repo_scenario("dropouts.yaml").string());
  const SimScenario b = load_sim_scenario_document(
      repo_scenario("dropouts.yaml").string(),
      YAML::Load(testing::read_file_bytes(repo_scenario("dropouts.yaml"))));
  EXPECT_EQ(a.resolved_yaml, b.resolved_yaml);
  EXPECT_EQ(a.run.dropouts.size(), b.run.dropouts.size());
  EXPECT_EQ(a.run.seed, b.run.seed);
}

// fuzz/regressions/fuzz_scenario/: inputs that once escaped with something other than a
// core::Error (or crashed); each must now load or fail with core::Error naming the source.
TEST(SimScenario, EveryFuzzRegressionInputEndsInAScenarioOrAnError) {
  for (const auto& file : testing::fuzz_regression_inputs("fuzz_scenario")) {
    SCOPED_TRACE(file.string());
    YAML::Node doc;
    try {
      doc = YAML::Load(testing::read_file_bytes(file));
    } catch (const YAML::ParserException&) {
      continue;
    }
    try {
      load_sim_scenario_document("/nonexistent/s.yaml", doc);
    } catch (const core::Error& e) {
      EXPECT_FALSE(e.source().empty()) << e.what();
    }
  }
}

TEST(SimScenario, AMissingFileIsNamed) {
  const std::string e = error_of("/nonexistent/scenario.yaml", {});
  EXPECT_NE(e.find("/nonexistent/scenario.yaml"), std::string::npos) << e;
}

// A parameter set (--params) is the overrides its nested keys stand for, in the file's order,
// leaves in YAML flow style; the --set items after them win; a file that is not a map of keys
// fails naming itself.
TEST(SimScenario, AParameterSetIsItsKeysAsOverridesBeforeTheSetItems) {
  const fs::path dir = testing::make_scratch_dir("param_set");
  const fs::path file = dir / "set.yaml";
  std::ofstream(file) << "control:\n  grasp: {min_track_m: 0, consistency_lag_s: 0.1}\n"
                         "sim:\n  start_tool_W: [0.25, -0.45, 0.3]\n  filter: local\n";
  const std::vector<std::string> items = parameter_set_overrides(file.string());
  const std::vector<std::string> expected = {
      "control.grasp.min_track_m=0", "control.grasp.consistency_lag_s=0.1",
      "sim.start_tool_W=[0.25, -0.45, 0.3]", "sim.filter=local"};
  EXPECT_EQ(items, expected);
  std::vector<std::string> sets = items;
  sets.push_back("control.grasp.min_track_m=1.5");  // a later --set wins
  const SimScenario s = load_sim_scenario("default", sets);
  EXPECT_EQ(s.run.control.grasp.min_track_m, 1.5);
  EXPECT_EQ(s.run.control.grasp.consistency_lag_s, 0.1);
  ASSERT_TRUE(s.run.start_tool_W.has_value());
  EXPECT_EQ(s.run.start_tool_W->y(), -0.45);
  // The shipped set loads over every shipped layout.
  const std::vector<std::string> first_sight =
      parameter_set_overrides(testing::repo_scenario("params/first_sight.yaml").string());
  EXPECT_EQ(load_sim_scenario("default", first_sight).run.control.grasp.min_track_m, 0.0);
  // The honest host's set over the render scenario changes nothing (render.yaml carries it);
  // the oracles' set turns both render oracles on and the honest bias model off.
  const std::string render = testing::repo_scenario("render.yaml").string();
  const SimScenario honest = load_sim_scenario(
      render, parameter_set_overrides(testing::repo_scenario("params/honest_host.yaml").string()));
  const SimScenario plain = load_sim_scenario(render);
  EXPECT_TRUE(honest.run.bias_model && plain.run.bias_model);
  EXPECT_EQ(honest.run.bias_model_samples, plain.run.bias_model_samples);
  EXPECT_EQ(honest.run.altitude_sight_share, plain.run.altitude_sight_share);
  EXPECT_GT(honest.run.altitude_sight_share, 0.0);
  EXPECT_FALSE(honest.run.render_vision.ego_render);
  EXPECT_FALSE(honest.run.bias_synthesis);
  const SimScenario oracles = load_sim_scenario(
      render,
      parameter_set_overrides(testing::repo_scenario("params/render_oracles.yaml").string()));
  EXPECT_TRUE(oracles.run.render_vision.ego_render);
  EXPECT_TRUE(oracles.run.bias_synthesis);
  EXPECT_FALSE(oracles.run.bias_model);
  EXPECT_EQ(oracles.run.altitude_sight_share, 0.0);
  EXPECT_FALSE(honest.run.uses_true_rig());
  for (const char* bad : {"[1, 2]\n", "{}\n", "control: {grasp: {}}\n", "a: [\n"}) {
    std::ofstream(file) << bad;
    try {
      parameter_set_overrides(file.string());
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const core::Error& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(parameter_set_overrides((dir / "absent.yaml").string()), core::Error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::sim

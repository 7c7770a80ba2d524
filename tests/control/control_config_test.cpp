// The `control:` scenario section (control/control_config.hpp): defaults, every part read,
// and malformed or out-of-range values named by file and dotted key.
#include "trackgrasp/control/control_config.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

class ControlConfig : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_scratch_dir("control_config"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& text) {
    const auto p = dir_ / "scenario.yml";
    std::ofstream(p) << text;
    return p;
  }
  std::filesystem::path dir_;
};

TEST_F(ControlConfig, AbsentSectionGivesTheDefaults) {
  const ControlParams p = load_control_params(write("world: {}\n"));
  EXPECT_EQ(p.link.baud, 38400);
  EXPECT_EQ(p.trajectory.period_s, 0.02);
  EXPECT_EQ(p.gripper.closing_time_s, 0.15);
  EXPECT_EQ(p.grasp.stable_steps, 25);
  EXPECT_NO_THROW(p.validate());
}

TEST_F(ControlConfig, EveryPartIsRead) {
  const ControlParams p = load_control_params(
      write("control:\n"
            "  link: {baud: 9600, latency_s: 0.003, jitter_s: 0.001, drop_probability: 0.05,\n"
            "         corrupt_probability: 0.01, seed: 7}\n"
            "  trajectory: {period_s: 0.03, host_horizon_s: 0.3, abg_theta: 0.6,\n"
            "               max_extrapolation_s: 0.4}\n"
            "  servo: {step_us: 500, natural_frequency_radps: 30, damping_ratio: 1.2}\n"
            "  gripper: {open_width_m: 0.1, closing_time_s: 0.2}\n"
            "  grasp: {safety_height_m: 0.06, stable_steps: 10, profile: cosine, lift_height_m: "
            "0.12, closed_loop_intercept: true}\n"));
  EXPECT_EQ(p.link.baud, 9600);
  EXPECT_EQ(p.link.seed, 7u);
  EXPECT_EQ(p.link.drop_probability, 0.05);
  EXPECT_EQ(p.trajectory.period_s, 0.03);
  EXPECT_EQ(p.servo.step_ticks, 500 * core::kTicksPerMicrosecond);
  EXPECT_EQ(p.servo.natural_frequency_radps[5], 30.0);
  EXPECT_EQ(p.servo.damping_ratio[0], 1.2);
  EXPECT_EQ(p.gripper.open_width_m, 0.1);
  EXPECT_EQ(p.grasp.close_s, 0.2);  // the gripper's closing time
  EXPECT_EQ(p.grasp.safety_height_m, 0.06);
  EXPECT_EQ(p.grasp.stable_steps, 10);
  EXPECT_EQ(p.grasp.profile, DriveProfile::kCosine);
  EXPECT_TRUE(p.grasp.closed_loop_intercept);
  EXPECT_NO_THROW(p.validate());
}

TEST_F(ControlConfig, BadValuesNameFileAndDottedKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"control: {lnk: {}}", "control.lnk"},
      {"control: {link: {baud: 0}}", "control.link.baud"},
      {"control: {link: {baud: fast}}", "control.link.baud"},
      {"control: {link: {latency_s: -0.1}}", "control.link.latency_s"},
      {"control: {link: {drop_probability: 1.5}}", "control.link.drop_probability"},
      {"control: {trajectory: {period_s: 0.0205}}", "control.trajectory.period_s"},
      {"control: {trajectory: {abg_theta: .nan}}", "control.trajectory.abg_theta"},
      {"control: {servo: {step_us: 2000}}", "control.servo.step_us"},
      {"control: {gripper: {closing_time_s: 0}}", "control.gripper.closing_time_s"},
      {"control: {grasp: {profile: linear}}", "control.grasp.profile"},
      {"control: {grasp: {stable_steps: 2.5}}", "control.grasp.stable_steps"},
      {"control: {grasp: {closed_loop_intercept: yes please}}",
       "control.grasp.closed_loop_intercept"},
      {"control: {grasp: {safty_height_m: 0.1}}", "control.grasp.safty_height_m"},
      {"control: []", "control"},
  };
  for (const auto& [text, key] : cases) {
    SCOPED_TRACE(text);
    const auto file = write(text + "\n");
    try {
      load_control_params(file);
      ADD_FAILURE() << "no error";
    } catch (const core::Error& e) {
      EXPECT_EQ(e.source(), file.string());
      EXPECT_EQ(e.field(), key) << e.what();
    }
  }
  try {
    load_control_params(write("control: {grasp: {safty_height_m: 0.1}}\n"));
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'safety_height_m'"), std::string::npos);
  }
}

}  // namespace
}  // namespace trackgrasp::control

// `trackgrasp arm` end to end, and a bad scenario.
#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.hpp"

namespace trackgrasp {
namespace {

using testing::run_command;

TEST(ArmCli, RunsTheMotorProgramsAndWritesItsFiles) {
  const auto dir = testing::make_scratch_dir("arm_cli");
  const auto out = dir / "arm";
  // 16 s: the defaults wait until the train has run 2.5 m (12.5 s) before the intercept.
  const auto r = run_command({TRACKGRASP_CLI, "arm", "--out", out.string(), "--duration", "16"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("LIFT      -> DONE"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("m tracked (min 2.5 m)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("schema done;"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("SUCCESS"), std::string::npos) << r.out;  // closed loop (the default)
  for (const char* f : {"timeseries.csv", "transitions.csv", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  std::filesystem::remove_all(dir);
}

TEST(ArmCli, ABadControlKeyFailsNamingItAndWritesNothing) {
  const auto dir = testing::make_scratch_dir("arm_cli_bad");
  const auto scenario = dir / "s.yml";
  std::ofstream(scenario) << "control:\n  grasp: {intercept: 0.5}\n";
  const auto out = dir / "arm";
  const auto r =
      run_command({TRACKGRASP_CLI, "arm", "--scenario", scenario.string(), "--out", out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("control.grasp.intercept"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("intercept_s"), std::string::npos) << r.err;  // the nearest valid key
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp

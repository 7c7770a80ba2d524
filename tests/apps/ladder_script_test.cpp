// scripts/ladder.py (docs/ladder.md): the rungs climb from scenarios/paper1993.yaml to
// scenarios/render.yaml one change at a time, each rung's --sets extending the one before it.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/subprocess.hpp"

namespace trackgrasp {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(LadderScript, RungsClimbFromPaper1993ToRenderYamlOneChangeAtATime) {
  if (!core::program_on_path("python3")) GTEST_SKIP() << "python3 is not installed";
  const auto r =
      testing::run_command({"python3", std::string(TRACKGRASP_SOURCE_DIR) + "/scripts/ladder.py",
                            "--list", "--seeds", "3", "--out", "L"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> rungs = lines_of(r.out);
  ASSERT_EQ(rungs.size(), 12u) << r.out;
  EXPECT_EQ(rungs.front().rfind("trackgrasp sweep --scenario scenarios/paper1993.yaml --vary", 0),
            0u)
      << rungs.front();
  EXPECT_EQ(rungs[7],
            "trackgrasp sweep --scenario scenarios/render.yaml --vary speed=0.1,0.2,0.3 --seeds 3 "
            "--threads 2 --out L/rung7");
  EXPECT_NE(rungs[8].find("--set oracle.true_rig=true"), std::string::npos) << rungs[8];
  // The honest bias model holds the no-oracle rung and adds the host's own scene.
  const std::string no_oracle = rungs[9].substr(0, rungs[9].find(" --vary"));
  EXPECT_EQ(rungs[10].rfind(no_oracle + " --set sim.bias_model=true --vary", 0), 0u) << rungs[10];
  // The honest host: the model with the honest set's two more settings — the parameter set
  // scenarios/params/honest_host.yaml over scenarios/render.yaml.
  const std::string model = rungs[10].substr(0, rungs[10].find(" --vary"));
  EXPECT_EQ(rungs[11].rfind(model + " --set sim.bias_model_samples=1 --set "
                                    "sim.altitude_sight_share=0.5 --vary",
                            0),
            0u)
      << rungs[11];
  // Within the paper1993 rungs each command holds the one before it (less its --vary tail).
  for (std::size_t k = 1; k < 7; ++k) {
    const std::string prev = rungs[k - 1].substr(0, rungs[k - 1].find(" --vary"));
    EXPECT_EQ(rungs[k].rfind(prev + " --set ", 0), 0u) << "rung " << k << ": " << rungs[k];
  }
  // --rungs: those rungs only, the same commands.
  const auto some =
      testing::run_command({"python3", std::string(TRACKGRASP_SOURCE_DIR) + "/scripts/ladder.py",
                            "--list", "--seeds", "3", "--out", "L", "--rungs", "9-10"});
  ASSERT_EQ(some.exit_code, 0) << some.err;
  EXPECT_EQ(lines_of(some.out), (std::vector<std::string>{rungs[9], rungs[10]}));
  EXPECT_EQ(
      testing::run_command({"python3", std::string(TRACKGRASP_SOURCE_DIR) + "/scripts/ladder.py",
                            "--list", "--rungs", "12"})
          .exit_code,
      2);
  const auto bad = testing::run_command(
      {"python3", std::string(TRACKGRASP_SOURCE_DIR) + "/scripts/ladder.py", "--seeds", "0"});
  EXPECT_EQ(bad.exit_code, 2);
}

}  // namespace
}  // namespace trackgrasp

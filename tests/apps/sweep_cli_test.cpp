// `trackgrasp sweep` and `sweep-merge` end to end, and bad plans that must leave no output.
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <sstream>

#include "support/test_support.hpp"

namespace trackgrasp {
namespace {

using testing::run_command;

TEST(SweepCli, RunsShardsAndMergesThem) {
  const auto dir = testing::make_scratch_dir("sweep_cli");
  for (const char* shard : {"0/2", "1/2"}) {
    const auto out = dir / (std::string("s") + shard[0]);
    const auto r = run_command({TRACKGRASP_CLI, "sweep", "--vary", "speed=0.1,0.2", "--seeds", "2",
                                "--set", "duration=3", "--shard", shard, "--out", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("2 of 2 runs"), std::string::npos) << r.out;
    for (const char* f : {"results.csv", "summary.md", "sweep.json", "timing.json"})
      EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  }
  const auto r = run_command({TRACKGRASP_CLI, "sweep-merge", "--out", (dir / "all").string(),
                              (dir / "s0").string(), (dir / "s1").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("4 runs from 2 shards"), std::string::npos) << r.out;
  std::ifstream in(dir / "all" / "results.csv");
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 5);
  std::filesystem::remove_all(dir);
}

TEST(SweepCli, BadPlansFailBeforeAnyRunAndWriteNothing) {
  const auto dir = testing::make_scratch_dir("sweep_cli_bad");
  const auto out = dir / "sw";
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--vary", "speed"},
                                                {"--vary", "filter=best,nofilter"},
                                                {"--shard", "2/2"},
                                                {"--seeds", "0"},
                                                {"--vary", "sim.nokey=1"}}) {
    std::vector<std::string> args = {TRACKGRASP_CLI, "sweep", "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_command(args);
    EXPECT_NE(r.exit_code, 0) << extra.back();
    EXPECT_FALSE(r.err.empty()) << extra.back();
    EXPECT_FALSE(std::filesystem::exists(out)) << extra.back();
  }
  std::filesystem::remove_all(dir);
}

TEST(SweepCli, SigintStopsCleanlyAndKeepsTheFinishedRuns) {
  const auto dir = testing::make_scratch_dir("sweep_cli_sigint");
  const auto out = dir / "sw";
  // Runs of 1 simulated second (a millisecond or two each, tens under ASan): hundreds finish
  // before the signal at 3 s, and the one in flight ends at once — no wall-clock race with a
  // long run. 100 000 of them are far more than finish in 3 s on any machine (≥ 0.3 ms each).
  const auto r = testing::run_command_then_signal(
      {TRACKGRASP_CLI, "sweep", "--seeds", "100000", "--set", "duration=1", "--threads", "2",
       "--quiet", "--out", out.string()},
      3.0, SIGINT);
  EXPECT_EQ(r.exit_code, 130) << r.err;
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
  std::ifstream in(out / "results.csv");
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_GT(lines, 1);       // some runs finished and were kept
  EXPECT_LT(lines, 100001);  // not all of them
  std::ifstream js(out / "sweep.json");
  std::stringstream text;
  text << js.rdbuf();
  EXPECT_NE(text.str().find("\"interrupted\": true"), std::string::npos) << text.str();
  for (const auto& e : std::filesystem::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp

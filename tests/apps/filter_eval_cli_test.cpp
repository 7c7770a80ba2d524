// `trackgrasp filter-eval` end to end: a small grid writes every file; bad flags fail cleanly.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "support/test_support.hpp"

namespace trackgrasp {
namespace {

using testing::run_command;

class FilterEvalCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_scratch_dir("filter_eval_cli"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(FilterEvalCli, QuickGridWritesTablesAndPlotData) {
  const auto out = dir_ / "eval";  // does not exist yet
  const auto r =
      run_command({TRACKGRASP_CLI, "filter-eval", "--out", out.string(), "--quick", "--filters",
                   "ctrv,best", "--cases", "steady,reversal", "--duration", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("filter-eval: 16 rows"), std::string::npos) << r.out;  // 2·2·2·1·2
  for (const char* f : {"results.csv", "results.md", "tuned_params.csv", "xy_trajectory.dat"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  std::ifstream md(out / "results.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("## reversal, horizon 0.10 s"), std::string::npos);
  EXPECT_NE(text.str().find("| ctrv |"), std::string::npos);
}

TEST_F(FilterEvalCli, BadFlagsFailNamingTheCulpritAndWriteNothing) {
  const auto out = dir_ / "never";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--speeds", "0.2,-0.1"}, "speeds"},      {{"--filters", "ctrv,kalmann"}, "kalmann"},
      {{"--cases", "steady,wobble"}, "wobble"},  {{"--seeds", "0"}, "seeds"},
      {{"--duration", "1", "--quick"}, "settl"},
  };
  for (const auto& [flags, culprit] : cases) {
    std::vector<std::string> args = {TRACKGRASP_CLI, "filter-eval", "--out", out.string()};
    args.insert(args.end(), flags.begin(), flags.end());
    const auto r = run_command(args);
    SCOPED_TRACE(r.err);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find(culprit), std::string::npos) << "should name " << culprit;
    EXPECT_FALSE(std::filesystem::exists(out)) << "a failed run left output behind";
  }
}

TEST_F(FilterEvalCli, TrackFlagEvaluatesOnTheScenariosTrackAndResultsNameIt) {
  const auto scenario = dir_ / "eight.yaml";  // a figure-eight; other sections are ignored
  std::ofstream(scenario) << "cameras: {anything: 1}\nworld:\n  train: {s0_m: 9}\n  track:\n"
                             "    kind: segments\n    segments:\n"
                             "      - {length_m: 1.5707963267948966, curvature_1pm: 4}\n"
                             "      - {length_m: 1.5707963267948966, curvature_1pm: -4}\n";
  const auto out = dir_ / "eval";
  const auto r =
      run_command({TRACKGRASP_CLI, "filter-eval", "--out", out.string(), "--quick", "--filters",
                   "ctrv", "--cases", "steady", "--duration", "10", "--track", scenario.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream md(out / "results.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("Track: `world.track` of `" + scenario.string() + "`"),
            std::string::npos)
      << text.str().substr(0, 400);
  EXPECT_NE(text.str().find("closed path of 2 segment(s)"), std::string::npos);
}

TEST_F(FilterEvalCli, BadTrackFileExitsTwoNamingTheFileAndKeyAndWritesNothing) {
  const auto out = dir_ / "never";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"world: {track: {radius_m: -0.1}}\n", "world.track.radius_m"},
      {"world: {track: {kind: segments, segments: [{length_m: 1}]}}\n", "world.track.segments"},
      {"world: {track: {kind: segments, closed: false, segments: [{length_m: 0.3}]}}\n",
       "world.track"},  // open and too short to score at 30 cm/s
      {"render: {}\n", "world.track"},
      {"world: [1, 2\n", "bad.yaml"},  // not YAML
  };
  for (const auto& [yaml, key] : cases) {
    SCOPED_TRACE(yaml);
    const auto file = dir_ / "bad.yaml";
    std::ofstream(file) << yaml;
    const auto r = run_command(
        {TRACKGRASP_CLI, "filter-eval", "--out", out.string(), "--track", file.string()});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  const auto r = run_command({TRACKGRASP_CLI, "filter-eval", "--out", out.string(), "--track",
                              (dir_ / "missing.yaml").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace trackgrasp

// scripts/ladder.py (docs/ladder.md): the rungs climb from scenarios/paper1993.yaml to
// scenarios/render.yaml one change at a time, each rung's --sets extending the one before it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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
  // The oracles' rung: the honest render scenario with the oracles' set, as --sets.
  EXPECT_EQ(rungs[7].rfind("trackgrasp sweep --scenario scenarios/render.yaml --set "
                           "oracle.ego_render=true --set oracle.bias_synthesis=true --set "
                           "sim.bias_model=false",
                           0),
            0u)
      << rungs[7];
  EXPECT_NE(rungs[8].find("--set oracle.true_rig=true"), std::string::npos) << rungs[8];
  // No oracle: the render scenario without its model and with no oracle set.
  EXPECT_EQ(rungs[9].find("oracle."), std::string::npos) << rungs[9];
  // The honest bias model holds the no-oracle rung and adds the host's own scene.
  const std::string no_oracle = rungs[9].substr(0, rungs[9].find(" --vary"));
  EXPECT_EQ(rungs[10].rfind(no_oracle + " --set sim.bias_model=true --vary", 0), 0u) << rungs[10];
  // The top rung is the committed render scenario itself (the honest host).
  EXPECT_EQ(rungs[11],
            "trackgrasp sweep --scenario scenarios/render.yaml --vary speed=0.1,0.2,0.3 --seeds 3 "
            "--threads 2 --out L/rung11");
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

// --keep-others: the rungs run now are recomputed from their results, every other row is kept
// from the existing table as it was, and a note says which rows were rerun.
TEST(LadderScript, KeepOthersRecomputesTheRungsRunAndKeepsTheOtherRows) {
  if (!core::program_on_path("python3")) GTEST_SKIP() << "python3 is not installed";
  const std::filesystem::path dir = testing::make_scratch_dir("ladder_keep");
  std::filesystem::create_directories(dir / "OUT" / "rung0");
  {  // rung 0's sweep, finished: 1 seed at each speed, one grasp (so not run again)
    std::ofstream csv(dir / "OUT" / "rung0" / "results.csv");
    csv << "run,speed,seed,success,failure_reason,closure_cross_mm,time_to_closure_s,"
           "host_prediction_rms_mm,safety_violations,error\n"
           "0,0.1,1,1,,2.5,30.0,20,0,\n"
           "1,0.2,1,0,tracking never became stable,0,-1,50,3,\n"
           "2,0.3,1,0,tracking never became stable,0,-1,60,0,\n";
  }
  const std::filesystem::path table = dir / "ladder.md";
  std::filesystem::copy_file(std::filesystem::path(TRACKGRASP_SOURCE_DIR) / "docs" / "ladder.md",
                             table);
  const std::vector<std::string> before = lines_of(testing::read_file_bytes(table));
  const auto r = testing::run_command(
      {"env", std::string("TRACKGRASP=") + TRACKGRASP_CLI, "python3",
       std::string(TRACKGRASP_SOURCE_DIR) + "/scripts/ladder.py", "--seeds", "1", "--rungs", "0",
       "--keep-others", "--out", (dir / "OUT").string(), "--table", table.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> after = lines_of(testing::read_file_bytes(table));
  const auto row = [](const std::vector<std::string>& lines, int k) {
    for (const std::string& l : lines)
      if (l.rfind("| " + std::to_string(k) + " ", 0) == 0) return l;
    return std::string();
  };
  const std::string rerun = row(after, 0);  // from the results.csv above
  EXPECT_NE(rerun.find("| 100 %, 2.5 mm, 30.0 s; RMS 20 mm | 0 %; RMS 50 mm (1: tracking never "
                       "became stable) |"),
            std::string::npos)
      << rerun;
  EXPECT_NE(rerun.find("| 3 | none |"), std::string::npos) << rerun;
  for (int k = 1; k < 12; ++k) {  // the other rows: their cells as they were
    const std::string b = row(before, k), a = row(after, k);
    ASSERT_FALSE(a.empty()) << "rung " << k;
    const auto tail = [](const std::string& l) {  // the cells after the change column
      std::size_t at = 0;
      for (int bar = 0; bar < 2; ++bar) at = l.find(" | ", at) + 3;
      return l.substr(at);
    };
    EXPECT_EQ(tail(a), tail(b)) << "rung " << k;
  }
  EXPECT_NE(testing::read_file_bytes(table).find("Rungs 0 rerun on"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp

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

/// A sweep far too long to finish, stopped by `signal` after `after_s`: runs of 1 simulated
/// second (a millisecond or two each, tens under ASan), so hundreds finish before the signal
/// and the one in flight ends at once — no wall-clock race with a long run. 100 000 of them
/// are far more than finish in seconds on any machine (≥ 0.3 ms each).
testing::CommandResult interrupted_sweep(const std::filesystem::path& out, double after_s,
                                         int signal) {
  return testing::run_command_then_signal(
      {TRACKGRASP_CLI, "sweep", "--seeds", "100000", "--set", "duration=1", "--threads", "2",
       "--quiet", "--out", out.string()},
      after_s, signal);
}

TEST(SweepCli, SigintStopsCleanlyAndKeepsTheFinishedRuns) {
  const auto dir = testing::make_scratch_dir("sweep_cli_sigint");
  const auto out = dir / "sw";
  const auto r = interrupted_sweep(out, 3.0, SIGINT);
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

TEST(SweepCli, SigtermStopsLikeSigintAndResumeFinishesTheSweep) {
  const auto dir = testing::make_scratch_dir("sweep_cli_sigterm");
  const auto out = dir / "sw";
  const auto r = interrupted_sweep(out, 2.0, SIGTERM);  // a batch system's time limit
  EXPECT_EQ(r.exit_code, 128 + SIGTERM) << r.err;
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  std::ifstream journal(out / "journal.csv");
  std::string line;
  int rows = -1;
  while (std::getline(journal, line)) ++rows;
  EXPECT_GT(rows, 0);
  // Resume, end to end, on a small sweep whose journal lost its last runs (as if killed).
  const std::vector<std::string> plan = {"--vary", "speed=0.1,0.2", "--seeds",   "3",
                                         "--set",  "duration=3",    "--threads", "2",
                                         "--quiet"};
  std::vector<std::string> args = {TRACKGRASP_CLI, "sweep", "--out", (dir / "a").string()};
  args.insert(args.end(), plan.begin(), plan.end());
  ASSERT_EQ(run_command(args).exit_code, 0);
  args[3] = (dir / "b").string();
  ASSERT_EQ(run_command(args).exit_code, 0);
  {
    std::ifstream in(dir / "b" / "journal.csv");
    std::string kept, l;
    for (int i = 0; i < 3 && std::getline(in, l); ++i) kept += l + "\n";
    std::ofstream(dir / "b" / "journal.csv") << kept << "4,0.2,2";  // + a torn line
  }
  const auto resumed =
      run_command({TRACKGRASP_CLI, "sweep", "--resume", (dir / "b").string(), "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("6 of 6 runs"), std::string::npos) << resumed.out;
  EXPECT_EQ(testing::read_file_bytes(dir / "b" / "results.csv"),
            testing::read_file_bytes(dir / "a" / "results.csv"));
  // --resume of a folder without a sweep: one line naming the file, exit 2.
  const auto bad = run_command({TRACKGRASP_CLI, "sweep", "--resume", (dir / "none").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("sweep.json"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
}

TEST(SweepCli, ACrashedOrHungWorkerIsThatRunsFailureAndTheSweepGoesOn) {
  // The worker's test hooks: run 4 aborts its worker process, run 1 hangs until --run-timeout.
  const auto dir = testing::make_scratch_dir("sweep_cli_workers");
  const std::vector<std::string> plan = {"--vary", "speed=0.1,0.2", "--seeds",   "3",
                                         "--set",  "duration=3",    "--threads", "2",
                                         "--quiet"};
  std::vector<std::string> reference = {TRACKGRASP_CLI, "sweep", "--in-process", "--out",
                                        (dir / "ref").string()};
  reference.insert(reference.end(), plan.begin(), plan.end());
  ASSERT_EQ(run_command(reference).exit_code, 0);
  std::vector<std::string> args = {"env",
                                   "TRACKGRASP_TEST_ABORT_RUN=4",
                                   "TRACKGRASP_TEST_HANG_RUN=1",
                                   TRACKGRASP_CLI,
                                   "sweep",
                                   "--run-timeout",
                                   "3",
                                   "--out",
                                   (dir / "w").string()};
  args.insert(args.end(), plan.begin(), plan.end());
  const auto r = run_command(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("6 of 6 runs"), std::string::npos) << r.out;
  std::istringstream got(testing::read_file_bytes(dir / "w" / "results.csv"));
  std::istringstream want(testing::read_file_bytes(dir / "ref" / "results.csv"));
  std::string g, w;
  for (int row = -1; std::getline(want, w); ++row) {
    ASSERT_TRUE(std::getline(got, g)) << row;
    if (row == 4) {
      EXPECT_NE(g.find("killed by signal 6"), std::string::npos) << g;
    } else if (row == 1) {
      EXPECT_NE(g.find("timed out after 3 s"), std::string::npos) << g;
    } else {
      EXPECT_EQ(g, w) << "row " << row;  // every other run as in one process
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(SweepCli, SlurmScriptSubmitsAnArrayAndAMergeThatDependsOnIt) {
  // scripts/slurm_sweep.sh against a stand-in sbatch that runs each job at once (the array's
  // tasks one after the other, with Slurm's array variables) and prints a job id: the script's
  // command lines, --shard auto and the merge, end to end; the merged results.csv must equal an
  // unsharded local sweep's. (A real single-node Slurm is not started here.)
  const auto dir = testing::make_scratch_dir("sweep_cli_slurm");
  const auto fake = dir / "sbatch";
  std::ofstream(fake) << R"(#!/usr/bin/env bash
array= wrap= dep=
for a in "$@"; do
  case $a in --array=*) array=${a#--array=} ;; --wrap=*) wrap=${a#--wrap=} ;;
             --dependency=*) dep=${a#--dependency=} ;; esac
done
echo "$dep" >> "$(dirname "$0")/dependencies"
if [ -n "$array" ]; then
  lo=${array%-*} hi=${array#*-}
  for ((i = lo; i <= hi; i++)); do
    SLURM_ARRAY_TASK_ID=$i SLURM_ARRAY_TASK_MIN=$lo SLURM_ARRAY_TASK_COUNT=$((hi - lo + 1)) \
      bash -c "$wrap" > /dev/null || exit 1
  done
  echo 4242
else
  bash -c "$wrap" > /dev/null || exit 1
  echo 4243
fi
)";
  std::filesystem::permissions(fake, std::filesystem::perms::owner_all);
  const std::vector<std::string> plan = {"--vary", "speed=0.1,0.2", "--seeds",
                                         "3",      "--set",         "duration=3"};
  std::vector<std::string> args = {"env",
                                   "SBATCH=" + fake.string(),
                                   std::string("TRACKGRASP=") + TRACKGRASP_CLI,
                                   "bash",
                                   std::string(TRACKGRASP_SOURCE_DIR) + "/scripts/slurm_sweep.sh",
                                   (dir / "merged").string(),
                                   "4",
                                   "00:05:00",
                                   "1",
                                   "--"};
  args.insert(args.end(), plan.begin(), plan.end());
  const auto r = run_command(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("array job 4242 (4 tasks), merge job 4243"), std::string::npos) << r.out;
  EXPECT_EQ(testing::read_file_bytes(dir / "dependencies"), "\nafterok:4242\n");
  std::vector<std::string> local = {TRACKGRASP_CLI, "sweep", "--quiet", "--out",
                                    (dir / "local").string()};
  local.insert(local.end(), plan.begin(), plan.end());
  ASSERT_EQ(run_command(local).exit_code, 0);
  EXPECT_EQ(testing::read_file_bytes(dir / "merged" / "results.csv"),
            testing::read_file_bytes(dir / "local" / "results.csv"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp

// `trackgrasp sweep` / `sweep-merge` (sim/sweep.hpp): the grid, shards, merging, the same
// files whatever the thread count, stopping early, bad plans.
#include "trackgrasp/sim/sweep.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::sim {
namespace {

namespace fs = std::filesystem;

SweepPlan small_plan() {
  SweepPlan p;
  p.sets = {"duration=3"};
  p.axes = {parse_sweep_axis("speed=0.1,0.3"), parse_sweep_axis("filter=abg,best")};
  p.seeds = 3;
  return p;
}

TEST(Sweep, AxesAndShardsParseAndBadOnesAreErrors) {
  const SweepAxis a = parse_sweep_axis("speed=0.1,0.2,0.3");
  EXPECT_EQ(a.key, "speed");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0.1", "0.2", "0.3"}));
  const SweepAxis y = parse_sweep_axis("sim.dropouts=[{start_s: 1, duration_s: 0.5}];[]");
  EXPECT_EQ(y.values, (std::vector<std::string>{"[{start_s: 1, duration_s: 0.5}]", "[]"}));
  EXPECT_THROW(parse_sweep_axis("speed"), core::Error);
  EXPECT_THROW(parse_sweep_axis("speed=0.1,,0.3"), core::Error);
  int i = 0, n = 0;
  parse_shard("2/4", i, n);
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 4);
  for (const char* bad : {"4/4", "-1/2", "1", "a/b", "1/0", "1/2x"})
    EXPECT_THROW(parse_shard(bad, i, n), core::Error) << bad;
  SweepPlan p = small_plan();
  p.axes.push_back(parse_sweep_axis("sim.filtr=x"));
  EXPECT_THROW(p.validate(), core::Error);  // every cell is loaded before anything runs
  p = small_plan();
  p.axes.push_back(parse_sweep_axis("speed=0.2"));
  EXPECT_THROW(p.validate(), core::Error);  // a key twice
}

TEST(Sweep, RunsEveryCellAndSeedInOrderWhateverTheThreads) {
  const fs::path dir = testing::make_scratch_dir("sweep_threads");
  const SweepPlan p = small_plan();
  const SweepOutcome one = run_sweep(p, 1), two = run_sweep(p, 2);
  ASSERT_EQ(one.records.size(), 12u);
  EXPECT_FALSE(one.interrupted);
  for (std::size_t i = 0; i < one.records.size(); ++i) {
    EXPECT_EQ(one.records[i].run, i);
    EXPECT_EQ(one.records[i].seed, 1 + i % 3);
    EXPECT_EQ(one.records[i].values[0], i < 6 ? "0.1" : "0.3");
    EXPECT_EQ(one.records[i].values[1], (i / 3) % 2 ? "best" : "abg");
    EXPECT_TRUE(one.records[i].error.empty()) << one.records[i].error;
  }
  write_sweep(p, one, dir / "a");
  write_sweep(p, two, dir / "b");
  for (const char* f : {"results.csv", "sweep.json"})
    EXPECT_EQ(testing::read_file_bytes(dir / "a" / f), testing::read_file_bytes(dir / "b" / f))
        << f;
  const std::string md = testing::read_file_bytes(dir / "a" / "summary.md");
  EXPECT_NE(md.find("| 0.3 | best | 3 |"), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(Sweep, ShardsMergeIntoTheUnshardedSweep) {
  const fs::path dir = testing::make_scratch_dir("sweep_merge");
  SweepPlan p = small_plan();
  write_sweep(p, run_sweep(p, 2), dir / "whole");
  p.shard_count = 3;
  std::vector<fs::path> shards;
  for (int i = 0; i < 3; ++i) {
    p.shard_index = i;
    const SweepOutcome o = run_sweep(p, 1);
    EXPECT_EQ(o.records.size(), 4u);
    for (const auto& r : o.records) EXPECT_EQ(r.run % 3, std::size_t(i));
    shards.push_back(dir / ("shard" + std::to_string(i)));
    write_sweep(p, o, shards.back());
  }
  EXPECT_EQ(merge_sweeps(shards, dir / "merged"), 12u);
  EXPECT_EQ(testing::read_file_bytes(dir / "merged" / "results.csv"),
            testing::read_file_bytes(dir / "whole" / "results.csv"));
  EXPECT_EQ(testing::read_file_bytes(dir / "merged" / "sweep.json"),
            testing::read_file_bytes(dir / "whole" / "sweep.json"));
  // A shard twice, a missing shard reported, a foreign sweep refused.
  EXPECT_THROW(merge_sweeps({shards[0], shards[0]}, dir / "m2"), core::Error);
  EXPECT_EQ(merge_sweeps({shards[0], shards[2]}, dir / "m3"), 8u);
  EXPECT_NE(testing::read_file_bytes(dir / "m3" / "summary.md").find("4 runs missing"),
            std::string::npos);
  SweepPlan other = small_plan();
  other.seeds = 2;
  other.shard_count = 3;
  other.shard_index = 1;
  write_sweep(other, run_sweep(other, 1), dir / "other");
  EXPECT_THROW(merge_sweeps({shards[0], dir / "other"}, dir / "m4"), core::Error);
  // A corrupt results.csv names the file and the line.
  std::ofstream(shards[1] / "results.csv", std::ios::app) << "999,0.1,abg,1,x\n";
  try {
    merge_sweeps(shards, dir / "m5");
    ADD_FAILURE() << "no error";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("results.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 6"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "m5" / "results.csv"));
  fs::remove_all(dir);
}

TEST(Sweep, AStopFlagKeepsTheFinishedRuns) {
  SweepPlan p = small_plan();
  std::atomic<bool> stop{false};
  const SweepOutcome o = run_sweep(
      p, 1, [&](std::size_t done, std::size_t) { stop = done >= 5; }, &stop);
  EXPECT_TRUE(o.interrupted);
  EXPECT_EQ(o.records.size(), 5u);
  for (std::size_t i = 1; i < o.records.size(); ++i)
    EXPECT_LT(o.records[i - 1].run, o.records[i].run);  // run order, whichever finished
}

TEST(Sweep, AKeptSweepStoppedAndResumedGivesTheSameResults) {
  const fs::path dir = testing::make_scratch_dir("sweep_resume");
  const SweepPlan p = small_plan();
  const SweepOutcome whole = run_sweep_kept(p, dir / "whole", 2, {}, nullptr, false);
  write_sweep(p, whole, dir / "whole");
  // Stopped after 5 runs: the journal has them (fsynced as they finished), sweep.json the plan.
  std::atomic<bool> stop{false};
  const SweepOutcome part = run_sweep_kept(
      p, dir / "kept", 1, [&](std::size_t done, std::size_t) { stop = done >= 5; }, &stop, false);
  EXPECT_TRUE(part.interrupted);
  write_sweep(p, part, dir / "kept");
  const std::string journal = testing::read_file_bytes(dir / "kept" / "journal.csv");
  EXPECT_EQ(std::count(journal.begin(), journal.end(), '\n'), 6);  // header + 5 runs
  // A kill in the middle of a write leaves a torn last line: it is dropped, and run again.
  std::ofstream(dir / "kept" / "journal.csv", std::ios::app) << "7,0.3,abg,2,1,,1,1";
  const SweepPlan again = read_sweep_plan(dir / "kept");
  EXPECT_EQ(again.total_runs(), p.total_runs());
  std::size_t reported = 0;
  const SweepOutcome rest = run_sweep_kept(
      again, dir / "kept", 2, [&](std::size_t done, std::size_t) { reported = done; }, nullptr,
      true);
  EXPECT_FALSE(rest.interrupted);
  EXPECT_EQ(rest.records.size(), 12u);
  EXPECT_EQ(reported, 12u);  // the resumed runs count from the journal's 5
  write_sweep(again, rest, dir / "kept");
  for (const char* f : {"results.csv", "sweep.json"})
    EXPECT_EQ(testing::read_file_bytes(dir / "kept" / f),
              testing::read_file_bytes(dir / "whole" / f))
        << f;
  fs::remove_all(dir);
}

TEST(Sweep, AWorkerThatAnswersTwoRowsInOneWriteIsReadWhole) {
  // A stand-in worker that answers only in pairs, both rows in one write: the master must take
  // both from one read (the second row is followed by no more data until it sends more runs).
  const fs::path dir = testing::make_scratch_dir("sweep_pairs");
  const fs::path worker = dir / "worker.sh";
  std::ofstream(worker) << "#!/usr/bin/env bash\n"
                           "row=',0.1,abg,1,0,none,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,1,'\n"
                           "while read -r a && read -r b; do printf '%s%s\\n%s%s\\n' "
                           "\"$a\" \"$row\" \"$b\" \"$row\"; done\n";
  fs::permissions(worker, fs::perms::owner_all);
  const SweepPlan p = small_plan();
  SweepWorkers w;
  w.program = worker.string();
  const SweepOutcome o = run_sweep_kept(p, dir / "sw", 1, {}, nullptr, false, w);
  ASSERT_EQ(o.records.size(), 12u);
  EXPECT_FALSE(o.interrupted);
  for (std::size_t i = 0; i < o.records.size(); ++i) {
    EXPECT_EQ(o.records[i].run, i);
    EXPECT_EQ(o.records[i].failure_reason, "none");
  }
  fs::remove_all(dir);
}

TEST(Sweep, ProvenanceIsRecordedAndADifferentOneIsRefused) {
  const fs::path dir = testing::make_scratch_dir("sweep_provenance");
  SweepPlan p = small_plan();
  p.shard_count = 2;
  for (int i = 0; i < 2; ++i) {
    p.shard_index = i;
    const fs::path d = dir / ("s" + std::to_string(i));
    write_sweep(p, run_sweep_kept(p, d, 1, {}, nullptr, false), d);
  }
  std::string json = testing::read_file_bytes(dir / "s1" / "sweep.json");
  for (const char* field : {"\"version\"", "\"commit\"", "\"scenario_sha256\""})
    EXPECT_NE(json.find(field), std::string::npos) << field;
  EXPECT_EQ(merge_sweeps({dir / "s0", dir / "s1"}, dir / "m"), 12u);
  // A shard built from another commit: refused with the reason on one line.
  const std::size_t at = json.find("\"commit\": \"") + 11;
  json.replace(at, 4, "beef");
  std::ofstream(dir / "s1" / "sweep.json") << json;
  try {
    merge_sweeps({dir / "s0", dir / "s1"}, dir / "m2");
    ADD_FAILURE() << "no error";
  } catch (const core::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("provenance"), std::string::npos) << what;
    EXPECT_NE(what.find("commit"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  // … and so is resuming it with this binary.
  EXPECT_THROW(read_sweep_plan(dir / "s1"), core::Error);
  EXPECT_NO_THROW(read_sweep_plan(dir / "s0"));
  EXPECT_THROW(read_sweep_plan(dir / "nothing"), core::Error);
  fs::remove_all(dir);
}

TEST(Sweep, RunsListAsSimCommandsAndShardAutoReadsSlurm) {
  SweepPlan p = small_plan();
  p.sets.push_back("sim.dropouts=[]");
  const std::vector<std::string> lines = sweep_run_commands(p, "/bin/trackgrasp", "out");
  ASSERT_EQ(lines.size(), 12u);
  EXPECT_EQ(lines[4],
            "/bin/trackgrasp sim --scenario default --set duration=3 --set 'sim.dropouts=[]' --set "
            "speed=0.1 --set filter=best --set seed=2 --out out/run_000004");
  p.shard_count = 5;
  p.shard_index = 4;
  EXPECT_EQ(sweep_run_commands(p, "t", "o").size(), 2u);  // runs 4 and 9
  int i = -1, n = -1;
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  EXPECT_THROW(parse_shard("auto", i, n), core::Error);
  ::setenv("SLURM_ARRAY_TASK_ID", "7", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "5", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  parse_shard("auto", i, n);
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 4);
  ::setenv("SLURM_ARRAY_TASK_ID", "9", 1);  // 9 − 5 = 4: outside 4 tasks
  EXPECT_THROW(parse_shard("auto", i, n), core::Error);
  for (const char* v : {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_COUNT"})
    ::unsetenv(v);
}

}  // namespace
}  // namespace trackgrasp::sim

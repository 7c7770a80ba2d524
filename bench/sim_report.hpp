#pragma once
// `trackgrasp bench sim`: simulated time over wall time of the closed loop (`trackgrasp sim`
// on the built-in default scenario) for each vision mode, on one thread, against the issue's
// targets (model ≥ 500x real time, render ≥ 30x). The median of `runs` runs (min, max kept:
// the spread shows the other jobs on a shared machine), and for the median run where each
// vision cycle's time went (sim::LoopTimes): the scene render, the ego-mask render, read-back,
// sensor model, search window and ego mask, PIPE, repairs, host, bias lap, arm, the rest, and
// the set-up (once per run, not per cycle). llvmpipe on the calling thread (LP_NUM_THREADS=0,
// set unless the environment has a value): the whole loop on one core.
#include <ostream>
#include <string>
#include <vector>

#include "trackgrasp/sim/arm_run.hpp"

namespace trackgrasp::bench {

struct SimBenchOptions {
  double duration_s = 30.0;  // simulated seconds per run
  int runs = 3;
  bool quick = false;  // one run of 10 s per mode: a smoke run
};

struct SimBenchRecord {
  std::string mode;
  double sim_s = 0;
  double wall_s_median = 0, wall_s_min = 0, wall_s_max = 0;
  double ratio = 0;   // sim_s / wall_s_median
  double target = 0;  // required ratio
  bool met = false;
  bool success = false;  // the run grasped (a sanity check that the loop did its job)
  sim::LoopTimes times;  // the median run's breakdown
};

/// One line of the per-cycle breakdown: microseconds per vision cycle.
struct CycleShare {
  const char* name;
  double us;
};
/// The median run's breakdown of `record`, µs per vision cycle (setup: µs per cycle too, spread
/// over the run), in the table's order; its entries add up to the wall time per cycle.
std::vector<CycleShare> cycle_breakdown_us(const SimBenchRecord& record);

struct SimReport {
  std::string cpu_model, utc, version;
  std::string lp_num_threads;  // the LP_NUM_THREADS environment variable, "" when unset
  double load_average = -1;
  std::vector<SimBenchRecord> records;
};

SimReport run_sim_bench(const SimBenchOptions& options, std::ostream* progress);
void print_sim_table(const SimReport& report, std::ostream& out);
std::string sim_report_json(const SimReport& report);

}  // namespace trackgrasp::bench

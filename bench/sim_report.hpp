#pragma once
// `trackgrasp bench sim`: simulated time over wall time of the closed loop (`trackgrasp sim`
// on the built-in default scenario) for each vision mode, on one thread, against the issue's
// targets (model ≥ 500x real time, render ≥ 5x). The median of `runs` runs (min, max kept:
// the spread shows the other jobs on a shared machine).
#include <ostream>
#include <string>
#include <vector>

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
};

struct SimReport {
  std::string cpu_model, utc, version;
  double load_average = -1;
  std::vector<SimBenchRecord> records;
};

SimReport run_sim_bench(const SimBenchOptions& options, std::ostream* progress);
void print_sim_table(const SimReport& report, std::ostream& out);
std::string sim_report_json(const SimReport& report);

}  // namespace trackgrasp::bench

#pragma once
// `trackgrasp sweep` and `sweep-merge`: many closed-loop runs over a grid of scenario
// overrides × seeds, in parallel (TBB), split into shards that can run on separate machines
// (a batch scheduler's job array) and be merged afterwards.
//
// The grid: every combination of the axes' values (the first axis varies slowest), each run
// with seeds first_seed .. first_seed + seeds − 1 (seed fastest). Run i of the whole grid
// belongs to shard i mod shard_count: shards interleave, so each holds a share of every cell.
// Rows are written in run order whatever the thread count: the files are bit-identical for the
// same plan (the wall-clock figures go to timing.json only).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace trackgrasp::sim {

struct SweepAxis {
  std::string key;                  // an override key (scenario.hpp): speed, filter, sim.x.y
  std::vector<std::string> values;  // YAML values
};

struct SweepPlan {
  std::string scenario = "default";
  std::vector<std::string> sets;  // fixed overrides, applied before the axes'
  std::vector<SweepAxis> axes;
  int seeds = 10;
  std::uint64_t first_seed = 1;
  int shard_index = 0, shard_count = 1;
  /// Throws core::Error("--vary" / "--seeds" / "--shard", ...), and loads the scenario of every
  /// cell once so that a bad value fails before any run.
  void validate() const;
  std::size_t total_runs() const;
};

/// Parses "KEY=v1,v2,v3" (--vary; with a ';' anywhere the values are separated by ';', for
/// YAML values that hold commas: "sim.dropouts=[{start_s: 4, duration_s: 0.1}];[]") and "i/N"
/// (--shard, 0 ≤ i < N).
SweepAxis parse_sweep_axis(const std::string& text);
/// "auto" takes the shard from a Slurm job array: SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN
/// (0 when unset) of SLURM_ARRAY_TASK_COUNT; an Error when they are not set.
void parse_shard(const std::string& text, int& index, int& count);

/// One finished run: the row of results.csv.
struct SweepRecord {
  std::size_t run = 0;              // index in the whole grid
  std::vector<std::string> values;  // one per axis
  std::uint64_t seed = 0;
  bool success = false, intercepted = false, closed = false, lifted = false;
  std::string failure_reason;  // commas replaced: one CSV cell
  double time_to_stable_s = -1, time_of_closure_s = -1;
  double time_to_closure_s = -1;  // from the host's first measurement (ArmSummary)
  double closure_cross_mm = 0, closure_along_mm = 0, closure_3d_mm = 0, closure_jaw_deg = 0;
  double track_cross_rms_mm = 0, track_cross_max_mm = 0, host_prediction_rms_mm = 0;
  double host_heading_rms_deg = 0;
  std::uint64_t packets_sent = 0, packets_lost = 0;
  std::uint64_t safety_violations = 0;  // servo steps with an invariant broken (safety.hpp)
  double sim_s = 0;
  std::string error;  // the run threw (the row counts as a failure)
};

/// Run `run` of the grid (in this process): its record; a run that throws is a failed record
/// with the exception's text as its error.
SweepRecord run_sweep_run(const SweepPlan& plan, std::size_t run);
/// The record of a run that did not finish normally (a worker that crashed or timed out):
/// success false, failure_reason "error", error `why`.
SweepRecord failed_record(const SweepPlan& plan, std::size_t run, const std::string& why);

struct SweepOutcome {
  std::vector<SweepRecord> records;  // finished runs of this shard, in run order
  std::size_t planned = 0;           // runs in this shard
  bool interrupted = false;          // stopped by the flag: records hold the finished runs
  double wall_s = 0, sim_s = 0;
};

/// A sweep that continues: the runs already finished (not run again, returned with the new
/// ones) and a callback for each run as it finishes (serialised with `progress`).
struct SweepContinuation {
  std::vector<SweepRecord> finished;
  std::function<void(const SweepRecord&)> on_finished;
};

/// Runs this shard's runs on `threads` threads (0: all cores). `progress(done, planned)` is
/// called from worker threads (serialised) after each run; a set `stop` flag makes the workers
/// finish their current run and start no new one. The outcome's records are in run order.
SweepOutcome run_sweep(const SweepPlan& plan, int threads,
                       const std::function<void(std::size_t, std::size_t)>& progress = {},
                       const std::atomic<bool>* stop = nullptr,
                       const SweepContinuation& continuation = {});

/// Where a sweep's runs run: in this process's threads (TBB; program empty), or in worker
/// processes — `program sweep-worker --plan DIR/sweep.json`, one per slot, each taking run
/// numbers on stdin and answering results rows on stdout — so that a crash or a hang of one
/// run is that run's failure (with its reason) and the sweep goes on, and render runs do not
/// share one process's GL state.
struct SweepWorkers {
  std::string program;       // this binary (empty: threads)
  double run_timeout_s = 0;  // > 0: a run still going after this long is killed (processes)
};

/// The runs of this shard in worker processes (`slots` of them; 0: all cores), as run_sweep.
SweepOutcome run_sweep_in_workers(const SweepPlan& plan, const SweepWorkers& workers,
                                  const std::filesystem::path& plan_file, int slots,
                                  const std::function<void(std::size_t, std::size_t)>& progress,
                                  const std::atomic<bool>* stop,
                                  const SweepContinuation& continuation);

/// `trackgrasp sweep-worker`: reads the plan from plan_file, then run numbers from `in`, one a
/// line, and writes each run's results row to `out` (flushed) until `in` ends.
int run_sweep_worker(const std::filesystem::path& plan_file, std::istream& in, std::ostream& out);

/// The sweep kept in `dir` as it runs: sweep.json (the plan and its provenance) is written
/// before the first run, and every run is appended to journal.csv and fsynced as it finishes,
/// so a sweep stopped by a signal, a crash or a batch system's time limit loses only the runs
/// in progress. With `resume` the plan comes from dir/sweep.json (read_sweep_plan) and the
/// journal's runs are kept and not run again (a torn last line, from a kill mid-write, is
/// dropped). Write the outputs with write_sweep(plan, outcome, dir) afterwards.
SweepOutcome run_sweep_kept(const SweepPlan& plan, const std::filesystem::path& dir, int threads,
                            const std::function<void(std::size_t, std::size_t)>& progress,
                            const std::atomic<bool>* stop, bool resume,
                            const SweepWorkers& workers = {});

/// The plan of the sweep kept in dir (its sweep.json). Throws core::Error naming the file when
/// it is missing or malformed, or ("provenance") when this binary's version or commit or the
/// scenario's content differs from those that started the sweep.
SweepPlan read_sweep_plan(const std::filesystem::path& dir);

/// The `trackgrasp sim` command line of each run of this shard, one per line, outputs under
/// out_prefix/run_NNNNNN (for GNU parallel, HTCondor, Dask: `sweep --list`). Arguments are
/// quoted for a POSIX shell where they need it.
std::vector<std::string> sweep_run_commands(const SweepPlan& plan, const std::string& program,
                                            const std::string& out_prefix);

/// Writes results.csv, summary.md (success rate per cell with a 95% Wilson interval, closure
/// errors, failure reasons), success_rate.png (gnuplot), sweep.json (the plan, for merging)
/// and timing.json into dir, each atomically.
void write_sweep(const SweepPlan& plan, const SweepOutcome& outcome,
                 const std::filesystem::path& dir);

/// Reads the shards' sweep.json and results.csv, checks that they are shards of one plan,
/// without overlaps, and writes the merged results as one unsharded sweep into out_dir.
/// Returns the number of runs merged; missing runs are reported in summary.md.
std::size_t merge_sweeps(const std::vector<std::filesystem::path>& shard_dirs,
                         const std::filesystem::path& out_dir);

}  // namespace trackgrasp::sim

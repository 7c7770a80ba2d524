// `trackgrasp sweep` and `trackgrasp sweep-merge` (sim/sweep.hpp).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_parse.hpp"
#include "commands.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/sweep.hpp"

namespace trackgrasp::apps {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
extern "C" void on_stop_signal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

struct SweepFlags {
  std::string scenario = "default", out, shard = "0/1", resume;
  std::vector<std::string> params, sets, vary;
  int seeds = 10, threads = 0;
  std::uint64_t first_seed = 1;
  double run_timeout_s = 0;
  bool quiet = false, list = false, in_process = false;
};

/// This binary's absolute path (the workers and --list name it), or "trackgrasp".
std::string self_path() {
  std::error_code ec;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  return ec || self.empty() ? "trackgrasp" : self;
}

/// A progress bar with an ETA on a terminal (stderr); nothing when stderr is a file or pipe.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled && ::isatty(2)) {}
  void update(std::size_t done, std::size_t total) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const double eta = done ? el * double(total - done) / double(done) : 0.0;
    constexpr int kWidth = 30;
    const int fill = total ? int(kWidth * done / total) : kWidth;
    std::fprintf(stderr, "\r[%.*s%.*s] %zu/%zu runs %3.0f%%  ETA %dm%02ds ", fill,
                 "##############################", kWidth - fill, "..............................",
                 done, total, total ? 100.0 * double(done) / double(total) : 100.0, int(eta) / 60,
                 int(eta) % 60);
    if (done == total) std::fputc('\n', stderr);
  }

 private:
  bool enabled_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now(), last_{};
};

sim::SweepPlan plan_of(const SweepFlags& f) {
  if (!f.resume.empty()) return sim::read_sweep_plan(f.resume);
  if (f.out.empty()) throw core::Error("sweep", "--out", "an output directory (or --resume DIR)");
  sim::SweepPlan plan;
  plan.scenario = f.scenario;
  plan.sets = with_parameter_sets(f.params, f.sets);
  for (const auto& v : f.vary) plan.axes.push_back(sim::parse_sweep_axis(v));
  plan.seeds = f.seeds;
  plan.first_seed = f.first_seed;
  sim::parse_shard(f.shard, plan.shard_index, plan.shard_count);
  plan.validate();  // every cell's scenario, before anything runs or is written
  return plan;
}

int run_sweep_cmd(const SweepFlags& f) {
  const sim::SweepPlan plan = plan_of(f);
  const std::string out = f.resume.empty() ? f.out : f.resume;
  if (f.list) {
    for (const std::string& line : sim::sweep_run_commands(plan, self_path(), out))
      std::printf("%s\n", line.c_str());
    return 0;
  }
  ProgressBar bar(!f.quiet);
  g_stop = false;
  g_signal = 0;
  const auto previous_int = std::signal(SIGINT, on_stop_signal);
  const auto previous_term = std::signal(SIGTERM, on_stop_signal);
  sim::SweepWorkers workers;
  if (!f.in_process) workers.program = self_path();
  workers.run_timeout_s = f.run_timeout_s;
  const sim::SweepOutcome o = sim::run_sweep_kept(
      plan, out, f.threads, [&](std::size_t d, std::size_t t) { bar.update(d, t); }, &g_stop,
      !f.resume.empty(), workers);
  std::signal(SIGINT, previous_int);
  std::signal(SIGTERM, previous_term);
  sim::write_sweep(plan, o, out);
  std::size_t ok = 0;
  for (const auto& r : o.records) ok += r.success;
  std::printf("sweep: %zu of %zu runs, %zu grasped (%.1f%%), %.0fx real time; wrote %s\n",
              o.records.size(), o.planned, ok,
              o.records.empty() ? 0.0 : 100.0 * double(ok) / double(o.records.size()),
              o.wall_s > 0 ? o.sim_s / o.wall_s : 0.0, out.c_str());
  if (o.interrupted) {
    std::fprintf(stderr,
                 "sweep: interrupted; the %zu finished runs are in %s/results.csv "
                 "(trackgrasp sweep --resume %s runs the rest)\n",
                 o.records.size(), out.c_str(), out.c_str());
    return 128 + (g_signal.load() ? g_signal.load() : SIGINT);
  }
  return 0;
}

}  // namespace

void add_sweep_commands(CLI::App& app) {
  auto f = std::make_shared<SweepFlags>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Many closed-loop runs (`trackgrasp sim`) over a grid of scenario overrides x seeds, in\n"
      "parallel, with a progress bar; results.csv (one row per run), summary.md (success rate\n"
      "per cell with a 95% Wilson interval), success_rate.png, sweep.json, timing.json.");
  cmd->footer(
      "Runs of the grid are numbered cell-major (the first --vary slowest, seed fastest);\n"
      "--shard I/N takes runs I, I+N, I+2N, ... so shards can run on separate machines\n"
      "(--shard auto in a Slurm job array: SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT) and be\n"
      "merged with sweep-merge. Every run is appended to OUT/journal.csv (fsynced) as it ends:\n"
      "Ctrl-C or SIGTERM (a batch system's time limit) stops cleanly — the finished runs are\n"
      "written, exit status 128 + the signal — and --resume OUT runs the rest; its results.csv\n"
      "is byte-identical to an uninterrupted sweep's. --list prints one `trackgrasp sim`\n"
      "command per run instead of running them (for GNU parallel, HTCondor, Dask).\n"
      "Runs go to worker processes (`trackgrasp sweep-worker`, --threads of them): a run that\n"
      "crashes or outlives --run-timeout is recorded as that run's failure and the sweep goes on.\n"
      "Examples:\n"
      "  trackgrasp sweep --vary speed=0.1,0.2,0.3 --vary filter=paper,best --seeds 100 --out sw/\n"
      "  trackgrasp sweep --scenario scenarios/packet_loss.yaml --vary "
      "control.link.drop_probability=0,0.2,0.5 --seeds 20 --out loss/\n"
      "  trackgrasp sweep --vary speed=0.1,0.3 --seeds 50 --shard 1/4 --out shard1/\n"
      "  trackgrasp sweep --scenario scenarios/kidney.yaml --params "
      "scenarios/params/first_sight.yaml "
      "--vary speed=0.1,0.2,0.3 --seeds 100 --out first/\n"
      "  trackgrasp sweep --resume sw/\n"
      "  trackgrasp sweep --vary speed=0.1,0.3 --seeds 5 --list --out runs/ | parallel -j 8");
  cmd->add_option("--out", f->out, "Output directory (created if absent)");
  cmd->add_option("--resume", f->resume,
                  "Finish the sweep kept in this directory (its sweep.json is the plan; the "
                  "runs in its journal.csv are not run again)")
      ->excludes("--out");
  cmd->add_option("--scenario", f->scenario,
                  "Scenario YAML, or a built-in one: 'default' (scenarios/default.yaml) or "
                  "'render' (scenarios/render.yaml)")
      ->capture_default_str();
  cmd->add_option("--vary", f->vary, "An axis KEY=V1,V2,... (keys as for sim --set)");
  cmd->add_option("--params", f->params,
                  "A named parameter set (as for sim --params), before any --set");
  cmd->add_option("--set", f->sets, "A fixed override KEY=VALUE (as for sim --set)");
  cmd->add_option("--seeds", f->seeds, "Seeds per cell")->capture_default_str();
  cmd->add_option("--first-seed", f->first_seed, "The first seed")->capture_default_str();
  cmd->add_option("--shard", f->shard, "This shard I/N (0 <= I < N), or auto (a Slurm job array)")
      ->capture_default_str();
  cmd->add_option("--threads", f->threads, "Runs at a time: worker processes (0: all cores)")
      ->capture_default_str();
  cmd->add_flag("--in-process", f->in_process,
                "Run in this process's threads instead of worker processes (no isolation: a "
                "crash ends the sweep; render runs share one GL context lock)");
  cmd->add_option("--run-timeout", f->run_timeout_s,
                  "Seconds a run may take in its worker before it is killed and recorded as "
                  "timed out (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", f->quiet, "No progress bar");
  cmd->add_flag("--list", f->list,
                "Print the runs as `trackgrasp sim` commands (outputs OUT/run_NNNNNN) and exit");
  cmd->callback([f] {
    const int rc = run_sweep_cmd(*f);
    if (rc != 0) {  // interrupted: the outputs are written; the shell sees 128 + SIGINT
      std::fflush(stdout);
      std::exit(rc);
    }
  });

  auto plan_file = std::make_shared<std::string>();
  CLI::App* worker =
      app.add_subcommand("sweep-worker",
                         "A sweep's worker process (started by `trackgrasp sweep`): run numbers on "
                         "stdin, one results row per run on stdout.");
  worker->group("");  // not in the help: users start sweeps, not workers
  worker->add_option("--plan", *plan_file, "The sweep's sweep.json")->required();
  worker->callback(
      [plan_file] { std::exit(sim::run_sweep_worker(*plan_file, std::cin, std::cout)); });

  auto out = std::make_shared<std::string>();
  auto shards = std::make_shared<std::vector<std::string>>();
  CLI::App* merge = app.add_subcommand(
      "sweep-merge",
      "Combines the output folders of `trackgrasp sweep --shard I/N` runs of one sweep into one\n"
      "(results.csv, summary.md, success_rate.png, sweep.json); refuses shards of different\n"
      "sweeps, a shard given twice, and runs outside their shard; reports missing runs.");
  merge->footer("Example:\n  trackgrasp sweep-merge --out all/ shard0/ shard1/ shard2/ shard3/");
  merge->add_option("--out", *out, "Output directory (created if absent)")->required();
  merge->add_option("shards", *shards, "The shards' output folders")->required();
  merge->callback([out, shards] {
    std::vector<std::filesystem::path> dirs(shards->begin(), shards->end());
    const std::size_t n = sim::merge_sweeps(dirs, *out);
    std::printf("sweep-merge: %zu runs from %zu shards; wrote %s\n", n, dirs.size(), out->c_str());
  });
}

}  // namespace trackgrasp::apps

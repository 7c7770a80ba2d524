#pragma once
// `trackgrasp bench pipe`: the PIPE's headline table (DESIGN §9) — per stage and for the whole
// cycle of two cameras, at several image sizes, our scalar reference, SIMD, SIMD + TBB on
// 2 threads and the OpenCV peer, measured in one run and compared as ratios.
//
// Usage (what the CLI does):
//     PipeBenchOptions opt{.sizes = parse_sizes("256,512", "--sizes"), .quick = true};
//     PipeReport r = run_pipe_bench(opt, &std::cerr);   // minutes at full size, seconds quick
//     print_pipe_table(r, std::cout);
//     file.stream() << pipe_report_json(r);              // file: a core::AtomicFile
//
// Timing (TimingMethod): std::chrono::steady_clock around batches of back-to-back calls of
// one workload (pipe_workloads.hpp); first the workload's own warm-up calls and a timed
// warm-up, which also sizes a batch to last at least `min_batch_ms`; then `batches` batches,
// and the figure is the median over batches of the mean time per call (min and max kept).
// The median resists the other engineers' jobs on a shared machine; the spread shows them.
//
// Units: µs per cycle = the time of one 1/60 s cycle's work for both cameras; headroom =
// (1/60 s) / that time; ratio to OpenCV = OpenCV's time / ours, at the same size, stage and
// thread count (OpenCV under cv::setNumThreads(threads)); ratio to Halide = the Halide peer's
// time / ours, at the same size and stage, one thread each. A Halide figure is reported only
// where the peer was bit-exact on that size's frames (HalideStatus). ratio to bound = the
// cycle_noisy time / the lower bound probed at that size in the same run (bound_probe.hpp).
// The targets are judged on cycle_noisy, the dense frames; cycle is reported beside it.
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "bench/bound_probe.hpp"
#include "bench/pipe_workloads.hpp"

namespace trackgrasp::bench {

inline constexpr double kCycleBudgetUs = 1e6 / 60.0;  // one vision cycle, 1/60 s

struct PipeBenchOptions {
  std::vector<int> sizes;  // square images, side in pixels; empty = default_pipe_sizes(quick)
  bool quick = false;      // few repetitions (CI smoke run)
};

/// 256, 512, 1024, 2048; quick mode leaves 2048 out (ask for it with --sizes).
std::vector<int> default_pipe_sizes(bool quick);

/// Parses a comma-separated list of sides ("256,512,1024"); each must be a whole number in
/// pipe_emu's kMinSide..kMaxWideSide. Duplicates are dropped, order kept. Throws core::Error
/// naming `flag` on anything else (empty items, 0, signs, trailing junk).
std::vector<int> parse_sizes(std::string_view text, const std::string& flag);

struct TimingMethod {
  int batches = 11;
  double min_batch_ms = 20.0;
  double warmup_ms = 50.0;
  /// One sentence for the table and the JSON.
  std::string describe() const;
};
TimingMethod timing_method(bool quick);

/// One measured (stage, impl, size, threads).
struct PipeRecord {
  std::string stage;  // a name of stage_names(); "cycle" = the whole cycle
  std::string impl;   // scalar, simd, simd_tbb, opencv, halide
  int width = 0;
  int height = 0;
  int threads = 1;
  double us_per_cycle = 0.0;  // median over batches
  double us_min = 0.0;
  double us_max = 0.0;
  long calls_per_batch = 0;
  std::string profile;  // pipe1993 or wide
};

/// One of the issues' targets, evaluated honestly: a target whose size was not measured in
/// this run is reported as not met, with a note saying why. Every target is judged on
/// cycle_noisy, the dense frames a real camera gives (DESIGN §9, issue 26); the same check on the
/// noise-free frames (stage "cycle", where the fused schedule skips still rows) is kept beside it.
struct TargetResult {
  std::string name;
  std::string description;
  std::string comparison;  // "<=" or ">="
  double limit = 0.0;
  std::string unit;
  std::optional<double> measured;  // the judged figure: on the noisy frames (stage "cycle_noisy")
  bool met = false;
  std::string note;
  std::optional<double> clean_measured;  // the same check on stage "cycle"
  bool clean_met = false;
};

/// The lower bound of the whole cycle at one size (bound_probe.hpp), probed in this run.
struct BoundAtSize {
  int side = 0;
  PipeCost cost;
  ProbeResult probe;
  LowerBound bound;  // for both cameras
};

struct PipeReport {
  std::string trackgrasp_version;
  std::string date_utc;  // ISO 8601
  std::string cpu_model;
  int logical_cpus = 0;
  double load_average_start = -1.0;  // 1-minute load average before and after (-1: unknown)
  double load_average_end = -1.0;
  std::string simd_target;
  std::string highway_version;
  std::vector<std::string> highway_targets;  // compiled in and supported here, best first
  std::string opencv_version;
  bool quick = false;
  std::vector<int> sizes;
  TimingMethod timing;
  std::vector<PipeRecord> records;
  std::vector<TargetResult> targets;
  bool halide_built = false;  // TRACKGRASP_HAVE_HALIDE
  struct HalideAtSize {
    int side = 0;
    HalideStatus status;
  };
  std::vector<HalideAtSize> halide;  // per measured size, in `sizes` order (built only)
  std::vector<BoundAtSize> bounds;   // per measured size, in `sizes` order

  /// The bound at `side`, or nullptr.
  const BoundAtSize* bound_at(int side) const;

  /// The record for (stage, impl, side, threads), or nullptr.
  const PipeRecord* find(std::string_view stage, std::string_view impl, int side,
                         int threads) const;
};

/// Measures every workload of PipeFixture::specs() at every size. One progress line per
/// workload goes to `progress` when it is not null. Throws core::Error on a bad option.
PipeReport run_pipe_bench(const PipeBenchOptions& options, std::ostream* progress);

/// The human-readable table: one block per size, then the targets.
void print_pipe_table(const PipeReport& report, std::ostream& out);

/// The same as JSON (pretty-printed, ends with a newline).
std::string pipe_report_json(const PipeReport& report);

}  // namespace trackgrasp::bench

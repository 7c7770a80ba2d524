#include "bench/pipe_report.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core/version.hpp>
#include <thread>

#include "bench/machine_info.hpp"
#include "bench/pipe_workloads.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/kernels.hpp"
#include "trackgrasp/pipe_emu/params.hpp"
#include "trackgrasp/pipe_emu/simd_targets.hpp"

namespace trackgrasp::bench {
namespace {

using Clock = std::chrono::steady_clock;

// The issues' targets (one thread, two cameras), all judged on cycle_noisy. Issue 26 item 2
// ("the dense path"): at 256² and 2048² at most half the Halide peer's time, and at 256² at most
// 30 µs.
constexpr double kTargetNoisySmallUs = 30.0;
constexpr double kTargetHalideTimeRatio = 0.5;  // ours / the Halide peer's time
// The earlier issue's targets.
constexpr int kTargetSmallSide = 256;
constexpr double kTargetSmallCycleUs = 25.0;
constexpr double kTargetSmallHeadroom = 650.0;
constexpr int kTargetLargeSide = 2048;
constexpr double kTargetLargeCycleUs = 2500.0;
constexpr double kTargetOpenCvRatio = 15.0;
const std::vector<int>& issue_sizes() {
  static const std::vector<int> kSizes = {256, 512, 1024, 2048};
  return kSizes;
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Timing {
  double median_us, min_us, max_us;
  long calls_per_batch;
};

Timing time_workload(Workload& w, const TimingMethod& m) {
  for (int i = 0; i < w.warmup_calls(); ++i) w.run();
  // Timed warm-up: caches, branch predictors and clocks settle; it also sizes the batches.
  long n = 0;
  const Clock::time_point t0 = Clock::now();
  double elapsed_ms = 0.0;
  do {
    w.run();
    ++n;
    elapsed_ms = ms_since(t0);
  } while (elapsed_ms < m.warmup_ms);
  const double per_call_ms = elapsed_ms / static_cast<double>(n);
  const long calls = std::max(1L, static_cast<long>(std::ceil(m.min_batch_ms / per_call_ms)));

  std::vector<double> per_call_us;
  per_call_us.reserve(static_cast<std::size_t>(m.batches));
  for (int b = 0; b < m.batches; ++b) {
    const Clock::time_point start = Clock::now();
    for (long i = 0; i < calls; ++i) w.run();
    per_call_us.push_back(ms_since(start) * 1000.0 / static_cast<double>(calls));
  }
  std::sort(per_call_us.begin(), per_call_us.end());
  const std::size_t k = per_call_us.size();
  const double median =
      k % 2 == 1 ? per_call_us[k / 2] : 0.5 * (per_call_us[k / 2 - 1] + per_call_us[k / 2]);
  return {median, per_call_us.front(), per_call_us.back(), calls};
}

// The targets the kernels were compiled for that this CPU runs, best first.
std::vector<std::string> highway_targets() {
  std::vector<std::string> names;
  for (const pipe_emu::SimdTarget& t : pipe_emu::attainable_simd_targets()) names.push_back(t.name);
  return names;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "none" : out;
}

std::string fmt_us(double us) {
  if (us < 10.0) return fmt("%.3f", us);
  if (us < 1000.0) return fmt("%.2f", us);
  return fmt("%.0f", us);
}

std::string fmt_ratio(double r) { return r < 100.0 ? fmt("%.1fx", r) : fmt("%.0fx", r); }

// OpenCV's time for the peer of (stage, threads), or nothing. cycle_stagewise is compared with
// the OpenCV whole cycle; ramp_and and histogram alone have no peer.
const PipeRecord* opencv_peer_of(const PipeReport& r, const PipeRecord& rec) {
  // Both arms as views: `? "cycle" : rec.stage` would make a temporary std::string, and the
  // view would dangle (clang's -Wdangling-gsl found it).
  const std::string_view stage =
      rec.stage == "cycle_stagewise" ? std::string_view("cycle") : std::string_view(rec.stage);
  return r.find(stage, "opencv", rec.width, rec.threads);
}

// A target's figure for the whole cycle `stage` ("cycle_noisy", the judged one, or "cycle" for
// the same check on the noise-free frames), or nothing when this run did not measure it.
using Measure = std::function<std::optional<double>(std::string_view stage)>;

TargetResult make_target(std::string name, std::string description, std::string comparison,
                         double limit, std::string unit, const Measure& measure) {
  TargetResult t;
  t.name = std::move(name);
  t.description = std::move(description);
  t.comparison = std::move(comparison);
  t.limit = limit;
  t.unit = std::move(unit);
  const auto passes = [&t](double v) { return t.comparison == "<=" ? v <= t.limit : v >= t.limit; };
  t.measured = measure("cycle_noisy");
  t.met = t.measured && passes(*t.measured);
  if (!t.measured) t.note = "not measured in this run (size not in --sizes, or no Halide peer)";
  t.clean_measured = measure("cycle");
  t.clean_met = t.clean_measured && passes(*t.clean_measured);
  return t;
}

std::vector<TargetResult> evaluate_targets(const PipeReport& r) {
  const auto us = [&r](int side) -> Measure {
    return [&r, side](std::string_view stage) -> std::optional<double> {
      if (const PipeRecord* rec = r.find(stage, "simd", side, 1)) return rec->us_per_cycle;
      return std::nullopt;
    };
  };
  const auto headroom = [&r](int side) -> Measure {
    return [&r, side](std::string_view stage) -> std::optional<double> {
      if (const PipeRecord* rec = r.find(stage, "simd", side, 1))
        return kCycleBudgetUs / rec->us_per_cycle;
      return std::nullopt;
    };
  };
  const auto peer_over_ours = [&r](std::string_view peer, int side) -> Measure {
    return [&r, peer, side](std::string_view stage) -> std::optional<double> {
      const PipeRecord* ours = r.find(stage, "simd", side, 1);
      const PipeRecord* other = r.find(stage, peer, side, 1);
      if (ours != nullptr && other != nullptr) return other->us_per_cycle / ours->us_per_cycle;
      return std::nullopt;
    };
  };
  const auto vs_opencv = [&](int side) { return peer_over_ours("opencv", side); };
  // ours / Halide's time, the inverse of the table's hl/simd column.
  const auto vs_halide = [&](int side) -> Measure {
    return [inverse = peer_over_ours("halide", side)](std::string_view stage) {
      const std::optional<double> v = inverse(stage);
      return v ? std::optional<double>(1.0 / *v) : std::nullopt;
    };
  };
  const auto sq = [](int side) { return std::to_string(side) + "x" + std::to_string(side); };

  std::vector<TargetResult> out;
  out.push_back(make_target("noisy_256_us",
                            "whole cycle on noisy frames, 2 cameras at 256x256, simd (fused), "
                            "1 thread (issue 26)",
                            "<=", kTargetNoisySmallUs, "us_per_cycle", us(kTargetSmallSide)));
  for (const int side : {kTargetSmallSide, kTargetLargeSide})
    out.push_back(make_target("noisy_vs_halide_" + std::to_string(side),
                              "our time / the Halide peer's, whole cycle on noisy frames at " +
                                  sq(side) + ", both 1 thread (issue 26)",
                              "<=", kTargetHalideTimeRatio, "x", vs_halide(side)));
  out.push_back(make_target("cycle_256_us",
                            "whole cycle, 2 cameras at 256x256, simd (fused), 1 thread",
                            "<=", kTargetSmallCycleUs, "us_per_cycle", us(kTargetSmallSide)));
  out.push_back(make_target("cycle_256_headroom",
                            "(1/60 s) / time of the whole cycle, 2 cameras at 256x256, simd, "
                            "1 thread",
                            ">=", kTargetSmallHeadroom, "x", headroom(kTargetSmallSide)));
  // ">= 15x faster than the OpenCV peer at every size": one entry per size, then the verdict
  // over all of them (met only when every size was measured and met).
  const Measure worst = [&](std::string_view stage) -> std::optional<double> {
    std::optional<double> w;
    for (const int side : issue_sizes()) {
      const std::optional<double> v = vs_opencv(side)(stage);
      if (!v) return std::nullopt;
      w = w ? std::min(*w, *v) : *v;
    }
    return w;
  };
  for (const int side : issue_sizes())
    out.push_back(make_target(
        "cycle_vs_opencv_" + std::to_string(side),
        "OpenCV peer time / ours, whole cycle at " + sq(side) + ", simd vs opencv, both 1 thread",
        ">=", kTargetOpenCvRatio, "x", vs_opencv(side)));
  TargetResult every = make_target("cycle_vs_opencv_every_size",
                                   "smallest OpenCV peer / ours ratio of the whole cycle over "
                                   "256, 512, 1024 and 2048, 1 thread",
                                   ">=", kTargetOpenCvRatio, "x", worst);
  if (!every.measured) {
    std::string missing;
    for (const int side : issue_sizes())
      if (!vs_opencv(side)("cycle_noisy"))
        missing += (missing.empty() ? "" : ", ") + std::to_string(side);
    every.note = "sizes not measured in this run: " + missing;
  }
  out.push_back(every);
  out.push_back(make_target("cycle_2048_us",
                            "whole cycle, 2 cameras at 2048x2048, simd (fused), 1 thread",
                            "<=", kTargetLargeCycleUs, "us_per_cycle", us(kTargetLargeSide)));
  return out;
}

const char* kOpenCvThreadsNote =
    "impl opencv with threads 1 ran under cv::setNumThreads(1) (single-threaded, the 1-thread "
    "comparison); with threads 2 under cv::setNumThreads(2) (OpenCV's own parallel_for, compared "
    "with simd_tbb)";

const char* kImplNotes[][2] = {
    {"scalar", "scalar reference kernels; the cycle is BackendKind::kScalar (stage by stage)"},
    {"simd",
     "Highway kernels (runtime dispatch); the cycle is BackendKind::kFused on 1 thread, "
     "cycle_stagewise is BackendKind::kSimd"},
    {"simd_tbb",
     "as simd with EmulatorOptions.threads = 2 (the cycle) or the two cameras' "
     "kernel calls run concurrently in a TBB arena of 2 threads (a stage)"},
    {"opencv", "the equivalent composed of OpenCV calls (bench/opencv_peer.hpp), 2 cameras"},
    {"halide",
     "the Halide 14 peer (bench/halide_peer.hpp), JIT-compiled once per size, 1 thread (no "
     "parallel loop), bit-exact with the scalar reference (checked on the run's frames before "
     "timing); the cycle is two HalideCamera (ingest + fused measure + host centroid), a stage "
     "its own pipeline per camera"},
};

const char* kHalideNotBuilt = "Halide peer: not built (libhalide14-0-dev missing)";

// The Halide peer's time for (stage, side) on one thread, or nullptr.
const PipeRecord* halide_peer_of(const PipeReport& r, const PipeRecord& rec) {
  return r.find(rec.stage, "halide", rec.width, 1);
}

const char* kNoiseNote =
    "cycle_noisy = cycle on the same frames plus seeded Gaussian sensor noise (sigma 1 grey "
    "level), the dense frames a real camera gives: every target is judged on it (DESIGN §9, "
    "issue 26); cycle (noise-free synthetic frames, It = 0 on the still background, which lets "
    "the fused schedule skip rows without motion) is shown beside it";

// What became of the Halide peer at one size, in one line.
std::string halide_status_line(const HalideStatus& h) {
  if (!h.skipped.empty()) return "not run (" + h.skipped + ")";
  const std::string compiled = "compiled in " + fmt("%.0f", h.compile_ms) + " ms (not timed)";
  const std::string check = " (check " + fmt("%.0f", h.check_ms) + " ms)";
  if (h.exact) return compiled + ", bit-exact with the scalar reference" + check;
  return compiled + ", NOT bit-exact (" + h.mismatches.front() + "): figures withheld" + check;
}

// The Halide peer's provenance for the table: version, target, and per size what became of it.
void print_halide_notes(const PipeReport& r, std::ostream& out) {
  if (!r.halide_built) {
    out << kHalideNotBuilt << ".\n";
    return;
  }
  std::string version, target, sizes;
  for (const PipeReport::HalideAtSize& h : r.halide) {
    if (!h.status.version.empty()) version = h.status.version, target = h.status.target;
    sizes += "; at " + std::to_string(h.side) + " " + halide_status_line(h.status);
  }
  out << "Halide: " << version << ", target " << target << ", 1 thread (no parallel loop)" << sizes
      << ".\n";
}

nlohmann::ordered_json halide_json(const PipeReport& r) {
  using json = nlohmann::ordered_json;
  if (!r.halide_built) return {{"built", false}, {"note", kHalideNotBuilt}};
  json sizes = json::array();
  std::string version, target;
  for (const PipeReport::HalideAtSize& h : r.halide) {
    if (!h.status.version.empty()) version = h.status.version, target = h.status.target;
    sizes.push_back({{"side", h.side},
                     {"skipped", h.status.skipped.empty() ? json(nullptr) : json(h.status.skipped)},
                     {"compile_ms", h.status.compile_ms},
                     {"check_ms", h.status.check_ms},
                     {"bit_exact", h.status.exact},
                     {"mismatches", h.status.mismatches}});
  }
  return {{"built", true},
          {"version", version},
          {"target", target},
          {"threads", 1},
          {"ratio",
           "ratio_vs_halide = the Halide peer's time / the record's time, same size and "
           "stage, 1 thread; records of impl halide exist only where bit_exact"},
          {"sizes", std::move(sizes)}};
}

// The lower bound at the fixture's size, its probes timed now, in this run. The working set is
// what a cycle of the emulator workload streams over: both cameras' ring of captured frames
// and their frame buffers (3 digitized + 3 smoothed planes).
BoundAtSize probe_bound(const PipeFixture& fx, const TimingMethod& timing) {
  const double pixels = static_cast<double>(fx.width()) * fx.height();
  const std::size_t planes = PipeFixture::kCameras * (PipeFixture::kDefaultRingFrames + 6);
  BoundAtSize b;
  b.side = fx.width();
  b.cost = pipe_cost(fx.params());
  b.probe = run_bound_probe(planes * static_cast<std::size_t>(pixels), timing.min_batch_ms);
  b.bound = lower_bound(b.cost, b.probe, PipeFixture::kCameras * pixels);
  return b;
}

// One line per size under the table: the judged figure, its companions and the bound.
void print_judged_line(const PipeReport& r, int side, std::ostream& out) {
  const PipeRecord* noisy = r.find("cycle_noisy", "simd", side, 1);
  const PipeRecord* clean = r.find("cycle", "simd", side, 1);
  const PipeRecord* hl = r.find("cycle_noisy", "halide", side, 1);
  const BoundAtSize* b = r.bound_at(side);
  if (noisy == nullptr) return;
  out << "judged: cycle_noisy (simd, 1 thread) " << fmt_us(noisy->us_per_cycle) << " us";
  if (clean != nullptr) out << " (cycle " << fmt_us(clean->us_per_cycle) << " us)";
  if (hl != nullptr)
    out << "; ours / Halide " << fmt("%.2f", noisy->us_per_cycle / hl->us_per_cycle) << "x (Halide "
        << fmt_us(hl->us_per_cycle) << " us)";
  if (b != nullptr && b->bound.bound_us > 0.0) {
    out << "; lower bound " << fmt_us(b->bound.bound_us) << " us = max(memory "
        << fmt_us(b->bound.memory_us) << " us: " << fmt("%.1f", b->cost.bytes_per_pixel)
        << " B/px at " << fmt("%.1f", b->probe.copy_bytes_per_ns) << " GB/s over "
        << fmt("%.1f", static_cast<double>(b->probe.working_set_bytes) / 1e6) << " MB, compute "
        << fmt_us(b->bound.compute_us) << " us: " << fmt("%.3f", b->cost.vector_ops_per_pixel)
        << " vector ops/px at " << fmt("%.2f", b->probe.vector_ops_per_ns) << " ops/ns x "
        << b->probe.lanes16 << " lanes); ratio to bound "
        << fmt("%.2f", noisy->us_per_cycle / b->bound.bound_us) << "x";
  }
  out << "\n";
}

nlohmann::ordered_json bound_json(const BoundAtSize& b, const PipeReport& r) {
  using json = nlohmann::ordered_json;
  const auto ratio = [&](std::string_view stage) {
    const PipeRecord* rec = r.find(stage, "simd", b.side, 1);
    return rec != nullptr && b.bound.bound_us > 0.0 ? json(rec->us_per_cycle / b.bound.bound_us)
                                                    : json(nullptr);
  };
  return {{"side", b.side},
          {"cameras", PipeFixture::kCameras},
          {"bytes_per_pixel", b.cost.bytes_per_pixel},
          {"vector_ops_per_pixel", b.cost.vector_ops_per_pixel},
          {"ops_lanes", 16},
          {"derivation", b.cost.derivation},
          {"probe",
           {{"working_set_bytes", b.probe.working_set_bytes},
            {"copy_gb_per_s", b.probe.copy_bytes_per_ns},
            {"vector_ops_per_ns", b.probe.vector_ops_per_ns},
            {"lanes16", b.probe.lanes16}}},
          {"memory_us", b.bound.memory_us},
          {"compute_us", b.bound.compute_us},
          {"bound_us", b.bound.bound_us},
          // Only the dense frames do all the work the bound counts: the noise-free cycle skips
          // still rows, so the bound is no bound for it.
          {"ratio_to_bound", {{"cycle_noisy", ratio("cycle_noisy")}}}};
}

}  // namespace

std::vector<int> default_pipe_sizes(bool quick) {
  if (quick) return {256, 512, 1024};
  return issue_sizes();
}

std::vector<int> parse_sizes(std::string_view text, const std::string& flag) {
  const std::string expected = "expected a comma-separated list of sides in " +
                               std::to_string(pipe_emu::kMinSide) + ".." +
                               std::to_string(pipe_emu::kMaxWideSide) + ", e.g. 256,512,1024";
  std::vector<int> sizes;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    const std::string_view item =
        text.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
    int side = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), side);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size())
      throw core::Error(flag, "'" + std::string(item) + "'", expected);
    if (side < pipe_emu::kMinSide || side > pipe_emu::kMaxWideSide)
      throw core::Error(flag, std::to_string(side), expected);
    if (std::find(sizes.begin(), sizes.end(), side) == sizes.end()) sizes.push_back(side);
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return sizes;
}

std::string TimingMethod::describe() const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "std::chrono::steady_clock; per workload: its warm-up calls (the emulator: latency "
                "+ 1 steps) and >= %.0f ms of timed warm-up that sizes a batch to >= %.0f ms "
                "(>= 1 call), then %d batches; figure = median over batches of the mean time per "
                "call (min and max kept)",
                warmup_ms, min_batch_ms, batches);
  return buf;
}

TimingMethod timing_method(bool quick) {
  TimingMethod m;
  if (quick) {
    m.batches = 3;
    m.min_batch_ms = 2.0;
    m.warmup_ms = 2.0;
  }
  return m;
}

const BoundAtSize* PipeReport::bound_at(int side) const {
  for (const BoundAtSize& b : bounds)
    if (b.side == side) return &b;
  return nullptr;
}

const PipeRecord* PipeReport::find(std::string_view stage, std::string_view impl, int side,
                                   int threads) const {
  for (const PipeRecord& r : records)
    if (r.stage == stage && r.impl == impl && r.width == side && r.height == side &&
        r.threads == threads)
      return &r;
  return nullptr;
}

PipeReport run_pipe_bench(const PipeBenchOptions& options, std::ostream* progress) {
  PipeReport report;
  report.trackgrasp_version = trackgrasp_version();
  report.date_utc = utc_now_iso8601();
  report.cpu_model = cpu_model();
  report.logical_cpus = static_cast<int>(std::thread::hardware_concurrency());
  report.simd_target = pipe_emu::simd::active_target_name();
  report.highway_version = pipe_emu::highway_version();
  report.highway_targets = highway_targets();
  report.opencv_version = CV_VERSION;
  report.quick = options.quick;
  report.sizes = options.sizes.empty() ? default_pipe_sizes(options.quick) : options.sizes;
  report.timing = timing_method(options.quick);
  report.load_average_start = load_average_1min();
  for (const int side : report.sizes)
    if (side < pipe_emu::kMinSide || side > pipe_emu::kMaxWideSide)
      throw core::Error("--sizes", std::to_string(side),
                        "expected a side in " + std::to_string(pipe_emu::kMinSide) + ".." +
                            std::to_string(pipe_emu::kMaxWideSide));

  report.halide_built = TRACKGRASP_HAVE_HALIDE;
  for (const int side : report.sizes) {
    const PipeFixture fixture(side, side);  // one size at a time: 2048² needs ~0.5 GB
    const std::string profile(pipe_emu::profile_name(fixture.params().profile));
    const HalideStatus& halide = fixture.halide();
    if (halide.built) {
      report.halide.push_back({side, halide});
      if (progress != nullptr)
        *progress << "bench pipe: " << side << "x" << side << " halide peer "
                  << halide_status_line(halide) << "\n"
                  << std::flush;
    }
    report.bounds.push_back(probe_bound(fixture, report.timing));
    if (progress != nullptr)
      *progress << "bench pipe: " << side << "x" << side << " lower bound "
                << fmt_us(report.bounds.back().bound.bound_us) << " us\n"
                << std::flush;
    for (const WorkloadSpec& spec : PipeFixture::specs()) {
      if (spec.impl == Impl::kHalide && !halide.exact) continue;  // not exact (or not run)
      Timing t{};
      {
        const std::unique_ptr<Workload> w = fixture.make(spec);
        t = time_workload(*w, report.timing);
      }
      PipeRecord rec;
      rec.stage = spec.stage;
      rec.impl = std::string(impl_name(spec.impl));
      rec.width = side;
      rec.height = side;
      rec.threads = spec.threads;
      rec.us_per_cycle = t.median_us;
      rec.us_min = t.min_us;
      rec.us_max = t.max_us;
      rec.calls_per_batch = t.calls_per_batch;
      rec.profile = profile;
      if (progress != nullptr)
        *progress << "bench pipe: " << side << "x" << side << " " << rec.stage << " " << rec.impl
                  << " threads " << rec.threads << ": " << fmt_us(rec.us_per_cycle) << " us\n"
                  << std::flush;
      report.records.push_back(std::move(rec));
    }
  }
  report.load_average_end = load_average_1min();
  report.targets = evaluate_targets(report);
  return report;
}

void print_pipe_table(const PipeReport& r, std::ostream& out) {
  out << "PIPE benchmark — two cameras, µs per 1/60 s cycle (budget " << fmt("%.0f", kCycleBudgetUs)
      << " µs)\n"
      << "CPU: " << r.cpu_model << " (" << r.logical_cpus << " logical CPUs); SIMD target "
      << r.simd_target << " (attainable: " << join(r.highway_targets) << "); Highway "
      << r.highway_version << "; OpenCV " << r.opencv_version << "; trackgrasp "
      << r.trackgrasp_version << "; " << r.date_utc << (r.quick ? "; --quick" : "") << "\n"
      << "Load average (1 min) " << fmt("%.2f", r.load_average_start) << " before, "
      << fmt("%.2f", r.load_average_end) << " after (other jobs on this machine slow us down)\n"
      << "Timing: " << r.timing.describe() << ".\n"
      << "OpenCV: " << kOpenCvThreadsNote << ".\n"
      << "Noise: " << kNoiseNote << ".\n";
  print_halide_notes(r, out);
  const auto cell = [&](std::string_view stage, std::string_view impl, int side, int threads) {
    const PipeRecord* rec = r.find(stage, impl, side, threads);
    return rec ? fmt_us(rec->us_per_cycle) : std::string("-");
  };
  const auto ratio = [&](std::string_view stage, std::string_view num_impl, int num_threads,
                         std::string_view den_impl, int den_threads, int side) {
    // cycle_stagewise is compared with OpenCV's whole cycle.
    const std::string_view num_stage =
        num_impl == "opencv" && stage == "cycle_stagewise" ? "cycle" : stage;
    const PipeRecord* n = r.find(num_stage, num_impl, side, num_threads);
    const PipeRecord* d = r.find(stage, den_impl, side, den_threads);
    return n && d ? fmt_ratio(n->us_per_cycle / d->us_per_cycle) : std::string("-");
  };
  const auto headroom = [&](std::string_view stage, std::string_view impl, int side, int threads) {
    const PipeRecord* rec = r.find(stage, impl, side, threads);
    return rec ? fmt_ratio(kCycleBudgetUs / rec->us_per_cycle) : std::string("-");
  };
  char line[256];
  for (const int side : r.sizes) {
    const PipeRecord* any = r.find("cycle", "simd", side, 1);
    out << "\n" << side << " x " << side << (any ? " (profile " + any->profile + ")" : "") << "\n";
    std::snprintf(line, sizeof line, "%-16s %9s %9s %9s %9s %9s %9s | %8s %9s %9s %8s %8s %8s\n",
                  "stage", "scalar", "simd", "simd_tbb", "opencv", "opencv2t", "halide", "simd/sc",
                  "head:simd", "head:tbb", "cv/simd", "cv2t/tbb", "hl/simd");
    out << line;
    for (const std::string& stage : stage_names()) {
      std::snprintf(line, sizeof line, "%-16s %9s %9s %9s %9s %9s %9s | %8s %9s %9s %8s %8s %8s\n",
                    stage.c_str(), cell(stage, "scalar", side, 1).c_str(),
                    cell(stage, "simd", side, 1).c_str(), cell(stage, "simd_tbb", side, 2).c_str(),
                    cell(stage, "opencv", side, 1).c_str(), cell(stage, "opencv", side, 2).c_str(),
                    cell(stage, "halide", side, 1).c_str(),
                    ratio(stage, "scalar", 1, "simd", 1, side).c_str(),
                    headroom(stage, "simd", side, 1).c_str(),
                    headroom(stage, "simd_tbb", side, 2).c_str(),
                    ratio(stage, "opencv", 1, "simd", 1, side).c_str(),
                    ratio(stage, "opencv", 2, "simd_tbb", 2, side).c_str(),
                    ratio(stage, "halide", 1, "simd", 1, side).c_str());
      out << line;
    }
    if (r.find("cycle", "halide", side, 1) != nullptr)
      out << "ours (simd) vs Halide, 1 thread: cycle "
          << ratio("cycle", "halide", 1, "simd", 1, side) << ", cycle_noisy "
          << ratio("cycle_noisy", "halide", 1, "simd", 1, side)
          << " (Halide time / ours; > 1x = ours faster)\n";
    print_judged_line(r, side, out);
  }
  out << "\nColumns: µs per cycle for scalar, simd (1 thread), simd_tbb (2 threads), opencv "
         "(1 thread), opencv2t (2 threads), halide (the Halide peer, 1 thread); simd/sc = scalar "
         "time / simd time; head = (1/60 s) / time; cv/simd = OpenCV time / simd time (1 thread "
         "each); cv2t/tbb = the same on 2 threads; hl/simd = Halide time / simd time (1 thread "
         "each). cycle = fused schedule, cycle_stagewise = stage by stage, cycle_noisy = "
         "cycle on the same frames with sigma-1 sensor noise.\n";
  out << "\nTargets (one thread, two cameras; judged on cycle_noisy, the noisy frames; cycle, "
         "the noise-free frames, shown beside them):\n";
  const auto value = [](const TargetResult& t, const std::optional<double>& v) {
    if (!v) return std::string("-");
    if (t.unit != "x") return fmt_us(*v) + " us";
    return *v < 1.0 ? fmt("%.2fx", *v) : fmt_ratio(*v);
  };
  for (const TargetResult& t : r.targets) {
    const std::string limit = t.unit == "x" ? value(t, t.limit) : fmt_us(t.limit) + " us";
    const char* verdict = t.met ? "met" : (t.measured ? "MISSED" : "not met (not measured)");
    const char* clean_verdict = t.clean_met ? "met" : (t.clean_measured ? "MISSED" : "-");
    std::snprintf(line, sizeof line, "  %-28s %s %-10s cycle_noisy %-11s %-23s (cycle %-11s %s)\n",
                  t.name.c_str(), t.comparison.c_str(), limit.c_str(), value(t, t.measured).c_str(),
                  verdict, value(t, t.clean_measured).c_str(), clean_verdict);
    out << line;
    if (!t.note.empty()) out << "      (" << t.note << ")\n";
  }
}

std::string pipe_report_json(const PipeReport& r) {
  using json = nlohmann::ordered_json;  // keeps the fields in the order written here
  json j;
  j["benchmark"] = "pipe";
  j["trackgrasp_version"] = r.trackgrasp_version;
  j["date"] = r.date_utc;
  j["cpu_model"] = r.cpu_model;
  j["logical_cpus"] = r.logical_cpus;
  j["load_average_1min"] = {{"before", r.load_average_start}, {"after", r.load_average_end}};
  j["simd_target"] = r.simd_target;
  j["highway_version"] = r.highway_version;
  j["highway_targets"] = r.highway_targets;
  j["opencv_version"] = r.opencv_version;
  j["opencv_threads"] = kOpenCvThreadsNote;
  j["noisy_frames"] = kNoiseNote;
  j["cameras"] = PipeFixture::kCameras;
  j["threads"] = json::array({1, 2});
  j["quick"] = r.quick;
  j["sizes"] = r.sizes;
  j["budget_us_per_cycle"] = kCycleBudgetUs;
  j["timing_method"] = {{"clock", "std::chrono::steady_clock"},
                        {"batches", r.timing.batches},
                        {"min_batch_ms", r.timing.min_batch_ms},
                        {"warmup_ms", r.timing.warmup_ms},
                        {"statistic", "median over batches of the mean time per call"},
                        {"description", r.timing.describe()}};
  json impls = json::object();
  for (const auto& [name, note] : kImplNotes) impls[name] = note;
  j["impls"] = impls;
  json stages = json::object();
  for (const std::string& s : stage_names()) stages[s] = stage_description(s);
  j["stages"] = stages;
  json records = json::array();
  for (const PipeRecord& rec : r.records) {
    json o = {{"stage", rec.stage},
              {"impl", rec.impl},
              {"width", rec.width},
              {"height", rec.height},
              {"threads", rec.threads},
              {"us_per_cycle", rec.us_per_cycle},
              {"us_min", rec.us_min},
              {"us_max", rec.us_max},
              {"calls_per_batch", rec.calls_per_batch},
              {"profile", rec.profile},
              {"headroom", kCycleBudgetUs / rec.us_per_cycle}};
    const PipeRecord* cv = opencv_peer_of(r, rec);
    o["ratio_vs_opencv"] =
        cv != nullptr ? json(cv->us_per_cycle / rec.us_per_cycle) : json(nullptr);
    const PipeRecord* hl = rec.threads == 1 ? halide_peer_of(r, rec) : nullptr;
    o["ratio_vs_halide"] =
        hl != nullptr ? json(hl->us_per_cycle / rec.us_per_cycle) : json(nullptr);
    if (rec.stage == "cycle_noisy") {
      const BoundAtSize* b = r.bound_at(rec.width);
      o["ratio_to_bound"] = b != nullptr && b->bound.bound_us > 0.0
                                ? json(rec.us_per_cycle / b->bound.bound_us)
                                : json(nullptr);
    }
    records.push_back(std::move(o));
  }
  j["records"] = std::move(records);
  j["halide"] = halide_json(r);
  json bounds = json::array();
  for (const BoundAtSize& b : r.bounds) bounds.push_back(bound_json(b, r));
  j["lower_bound"] = {{"model",
                       "bound_us = max(bytes_per_pixel x pixels / copy bandwidth, "
                       "vector_ops_per_pixel x pixels x 16 / lanes16 / vector_ops_per_ns), "
                       "pixels = cameras x side^2; both probes timed in this run "
                       "(bench/bound_probe.hpp, bench/README.md)"},
                      {"sizes", std::move(bounds)}};
  json targets = json::object();
  for (const TargetResult& t : r.targets) {
    json o = {{"description", t.description},
              {"comparison", t.comparison},
              {"limit", t.limit},
              {"unit", t.unit},
              {"measured", t.measured ? json(*t.measured) : json(nullptr)},
              {"met", t.met}};
    if (!t.note.empty()) o["note"] = t.note;
    o["judged_stage"] = "cycle_noisy";
    o["on_clean_frames"] = {
        {"stage", "cycle"},
        {"measured", t.clean_measured ? json(*t.clean_measured) : json(nullptr)},
        {"met", t.clean_met}};
    // The judged figure again, under the name older reports used for it.
    o["on_noisy_frames"] = {{"stage", "cycle_noisy"},
                            {"measured", t.measured ? json(*t.measured) : json(nullptr)},
                            {"met", t.met}};
    targets[t.name] = std::move(o);
  }
  j["targets"] = std::move(targets);
  return j.dump(2) + "\n";
}

}  // namespace trackgrasp::bench

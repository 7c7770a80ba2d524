#pragma once
// `trackgrasp bench render`: what a vision cycle of rendering costs (DESIGN §9, issue 3) —
// both cameras of the default scene drawn, read back (and, in a second column, given the
// sensor's noise and flicker) at 256², 512² and 1024², with each GL backend, aliased (msaa 0,
// the default) and with 4x multisampling; compared with the 1/60 s budget.
//
// Usage (what the CLI does):
//     RenderBenchOptions opt{.quick = true};
//     RenderReport r = run_render_bench(opt, &std::cerr);
//     print_render_table(r, std::cout);
//     file.stream() << render_report_json(r);            // file: a core::AtomicFile
//
// Workload: render::Renderer::render_stereo for world::world_state_at(default world, cycle k)
// with the arm at world::kHoverPoseQ and the default rig scaled to the size (fx = 300 px at
// 256, so every size sees the same scene); k advances every call, so the train moves and the
// sensor's noise is new each cycle, as in a run. The static background is drawn once before
// timing (as in a run: cycle 0 draws it).
// Timing: std::chrono::steady_clock around batches of back-to-back cycles; a warm-up that also
// sizes a batch to last at least `min_batch_ms`; the figure is the median over `batches`
// batches of the mean time per cycle (min and max kept): the median resists the other jobs on
// a shared machine, the spread shows them.
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace trackgrasp::bench {

inline constexpr double kRenderCycleBudgetUs = 1e6 / 60.0;  // one vision cycle, 1/60 s
inline constexpr double kRenderTargetUs = 1500.0;           // issue 3: both cameras at 256²

struct RenderBenchOptions {
  std::vector<int> sizes = {256, 512, 1024};  // square images, side in pixels
  std::vector<int> msaa = {0, 4};
  bool quick = false;  // 3 short batches: a smoke run
};

struct RenderBackendInfo {
  std::string backend;  // osmesa, egl
  bool available = false;
  std::string vendor, renderer, version;  // glGetString; empty when not available
  std::string error;                      // why not, when not available
};

/// One measured (backend, size, msaa).
struct RenderRecord {
  std::string backend;
  int side = 0;
  int msaa = 0;
  double us_per_cycle = 0.0;  // both cameras rendered and read back: median over batches
  double us_min = 0.0;
  double us_max = 0.0;
  double us_with_sensor = 0.0;  // the same plus pixel noise and gain flicker (median)
  long cycles_per_batch = 0;
};

struct RenderTarget {
  std::string backend;
  std::optional<double> measured_us;  // 256², msaa 0, without the sensor
  bool met = false;
  std::string note;
};

struct RenderReport {
  std::string trackgrasp_version;
  std::string date_utc;
  std::string cpu_model;
  int logical_cpus = 0;
  std::string lp_num_threads;  // the LP_NUM_THREADS environment variable, "" when unset
  double load_average_start = -1.0;
  double load_average_end = -1.0;
  bool quick = false;
  int batches = 0;
  double min_batch_ms = 0.0;
  std::vector<RenderBackendInfo> backends;
  std::vector<RenderRecord> records;
  std::vector<RenderTarget> targets;
};

/// Measures every (backend, size, msaa). A backend that cannot create a context is reported
/// as unavailable, not as an error. One progress line per record goes to `progress`.
RenderReport run_render_bench(const RenderBenchOptions& options, std::ostream* progress);

/// The human-readable table, then the target.
void print_render_table(const RenderReport& report, std::ostream& out);

/// The same as JSON (pretty-printed, ends with a newline).
std::string render_report_json(const RenderReport& report);

}  // namespace trackgrasp::bench

// `trackgrasp bench pipe`: the PIPE benchmark table (bench/pipe_report.hpp), optionally as JSON.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "bench/pipe_report.hpp"
#include "bench/render_report.hpp"
#include "bench/sim_report.hpp"
#include "commands.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::apps {
namespace {

struct BenchPipeFlags {
  std::string json;
  std::string sizes;
  bool sizes_given = false;  // `--sizes ''` is an error, not "the default"
  bool quick = false;
};

// Opens the JSON output before anything is measured, so that a bad path fails in a second,
// not after minutes; the temporary is removed if the run fails (no file left behind).
std::unique_ptr<core::AtomicFile> open_json(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (fs::is_directory(target, ec))
    throw core::Error("--json", path, "is a folder (expected a file path)");
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(parent, ec))
    throw core::Error("--json", path,
                      "its folder does not exist (expected a path in an existing folder)");
  try {
    return std::make_unique<core::AtomicFile>(target);
  } catch (const core::Error&) {
    throw core::Error("--json", path, "cannot open for writing (expected a writable path)");
  }
}

void run_bench_pipe(const BenchPipeFlags& flags) {
  bench::PipeBenchOptions options;
  options.quick = flags.quick;
  if (flags.sizes_given) options.sizes = bench::parse_sizes(flags.sizes, "--sizes");
  std::unique_ptr<core::AtomicFile> json;
  if (!flags.json.empty()) json = open_json(flags.json);

  const bench::PipeReport report = bench::run_pipe_bench(options, &std::cerr);
  bench::print_pipe_table(report, std::cout);
  if (json) {
    json->stream() << bench::pipe_report_json(report);
    json->commit();
    std::cout << "\nwrote " << flags.json << "\n";
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  CLI::App* bench =
      app.add_subcommand("bench", "Benchmarks (DESIGN §9); see `trackgrasp bench pipe --help`");
  bench->require_subcommand(1);

  auto flags = std::make_shared<BenchPipeFlags>();
  CLI::App* pipe = bench->add_subcommand(
      "pipe",
      "PIPE benchmark: per stage and whole cycle of two cameras — scalar reference, SIMD, SIMD + "
      "TBB on 2 threads and an equivalent composed of OpenCV calls — measured in one run. Prints "
      "µs per cycle, headroom = (1/60 s) / time and the ratio to OpenCV, and checks the issue's "
      "targets.");
  pipe->add_option("--json", flags->json,
                   "Also write the results as JSON to this file (records {stage, impl, width, "
                   "height, threads, us_per_cycle}, machine, timing method, targets)");
  CLI::Option* sizes = pipe->add_option(
      "--sizes", flags->sizes,
      "Comma-separated square image sides (default 256,512,1024,2048; with --quick "
      "256,512,1024)");
  pipe->add_flag("--quick", flags->quick,
                 "Few repetitions (3 short batches) and no 2048 unless --sizes asks: a smoke run");
  pipe->footer(
      "Example:\n"
      "  trackgrasp bench pipe --quick --sizes 256,512 --json pipe_bench.json\n"
      "Sizes up to 256 use the pipe1993 profile, larger ones the wide profile. The table goes to\n"
      "stdout, progress to stderr; the JSON is written atomically (complete or absent).");
  pipe->callback([flags, sizes] {
    flags->sizes_given = sizes->count() > 0;
    run_bench_pipe(*flags);
  });

  // `trackgrasp bench render` (bench/render_report.hpp).
  auto rflags = std::make_shared<BenchPipeFlags>();  // uses json and quick
  CLI::App* rnd = bench->add_subcommand(
      "render",
      "Render benchmark: both cameras of the default scene rendered and read back per 1/60 s "
      "cycle at 256, 512 and 1024 pixels a side, with each GL backend, aliased and 4x MSAA, "
      "without and with the sensor's noise; the ratio to the budget and the 1.5 ms target.");
  rnd->add_option("--json", rflags->json, "Also write the results as JSON to this file");
  rnd->add_flag("--quick", rflags->quick, "Few repetitions (3 short batches): a smoke run");
  rnd->footer("Example:\n  trackgrasp bench render --json render_bench.json");
  rnd->callback([rflags] {
    std::unique_ptr<core::AtomicFile> json;
    if (!rflags->json.empty()) json = open_json(rflags->json);
    bench::RenderBenchOptions options;
    options.quick = rflags->quick;
    const bench::RenderReport report = bench::run_render_bench(options, &std::cerr);
    bench::print_render_table(report, std::cout);
    if (json) {
      json->stream() << bench::render_report_json(report);
      json->commit();
      std::cout << "\nwrote " << rflags->json << "\n";
    }
  });

  // `trackgrasp bench sim` (bench/sim_report.hpp).
  auto sflags = std::make_shared<BenchPipeFlags>();  // uses json and quick
  CLI::App* sim = bench->add_subcommand(
      "sim",
      "Closed-loop benchmark: simulated time over wall time of `trackgrasp sim`, one thread, for "
      "each vision mode — the model and perfect modes on the default scenario, the render mode "
      "on the built-in render scenario (scenarios/render.yaml) — against the targets (model "
      ">= 500x real time, render >= 30x); with the per-cycle breakdown and references (whole "
      "frames, the ego-mask oracle, the default scenario's hovering arm).");
  sim->add_option("--json", sflags->json, "Also write the results as JSON to this file");
  sim->add_flag("--quick", sflags->quick, "One 10 s run per mode: a smoke run");
  sim->footer("Example:\n  trackgrasp bench sim --json sim_bench.json");
  sim->callback([sflags] {
    std::unique_ptr<core::AtomicFile> json;
    if (!sflags->json.empty()) json = open_json(sflags->json);
    bench::SimBenchOptions options;
    options.quick = sflags->quick;
    const bench::SimReport report = bench::run_sim_bench(options, &std::cerr);
    bench::print_sim_table(report, std::cout);
    if (json) {
      json->stream() << bench::sim_report_json(report);
      json->commit();
      std::cout << "\nwrote " << sflags->json << "\n";
    }
  });
}

}  // namespace trackgrasp::apps

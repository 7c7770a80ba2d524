#include "trackgrasp/pipe_emu/run.hpp"

#include <charconv>
#include <chrono>

#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/stage_dump.hpp"

namespace trackgrasp::pipe_emu {

namespace {
// Shortest round-trip decimal form: exact, locale-free, deterministic.
void put_double(std::ostream& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.write(buf, r.ptr - buf);
}
}  // namespace

void write_measurement_row(std::ostream& out, const CameraMeasurement& m) {
  out << m.cycle_out << ',' << m.cycle_captured << ',' << m.camera << ',' << m.count << ',';
  if (m.valid) {
    put_double(out, m.cx_px);
    out << ',';
    put_double(out, m.cy_px);
  } else {
    out << ',';
  }
  out << '\n';
}

PipeRunSummary run_pipe(PipeRunRequest req) {
  const int ncam = static_cast<int>(req.sources.size());
  if (ncam < 1) throw core::Error("pipe", "input", "expected at least one camera");
  if (req.max_cycles && *req.max_cycles < 0) throw core::Error("--cycles", "", "expected ≥ 0");
  if (req.dump_dir && req.dump_first > req.dump_last)
    throw core::Error("--dump-cycles", "", "expected A:B with A ≤ B");

  // Everything that can reject the input is constructed before any output exists.
  PipeEmulator pipe(req.params, req.width, req.height,
                    {.cameras = ncam, .backend = req.backend, .threads = req.threads});
  std::vector<core::Plane<std::uint8_t>> frames(static_cast<std::size_t>(ncam));
  std::vector<core::ConstImageView<std::uint8_t>> views(static_cast<std::size_t>(ncam));
  for (int c = 0; c < ncam; ++c) {
    frames[static_cast<std::size_t>(c)].reset(req.width, req.height);
    views[static_cast<std::size_t>(c)] = frames[static_cast<std::size_t>(c)].cview();
  }
  std::vector<StageImages> stages;
  std::unique_ptr<StageDumpWriter> dump;
  if (req.dump_dir) {
    for (int c = 0; c < ncam; ++c) stages.emplace_back(req.params, req.width, req.height);
    dump =
        std::make_unique<StageDumpWriter>(*req.dump_dir, req.params, req.width, req.height, ncam);
  }
  std::unique_ptr<core::AtomicFile> csv;
  if (req.csv) {
    csv = std::make_unique<core::AtomicFile>(*req.csv);
    csv->stream() << kMeasurementCsvHeader << '\n';
  }

  PipeRunSummary summary;
  summary.rows.assign(static_cast<std::size_t>(ncam), 0);
  summary.valid.assign(static_cast<std::size_t>(ncam), 0);
  double step_seconds = 0.0;
  for (;;) {
    if (req.max_cycles && summary.cycles >= *req.max_cycles) break;
    bool all = true;
    for (int c = 0; c < ncam && all; ++c)
      all = req.sources[static_cast<std::size_t>(c)]->next(
          frames[static_cast<std::size_t>(c)].view());
    if (!all) break;
    // Keep the stages of the measurement this step computes (cycle_captured = n − 2).
    const core::Cycles computes = pipe.next_cycle() - 2;
    const bool keep = dump && computes >= req.dump_first && computes <= req.dump_last;
    const auto t0 = std::chrono::steady_clock::now();
    const auto out =
        pipe.step(views, keep ? std::span<StageImages>(stages) : std::span<StageImages>());
    step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++summary.cycles;
    if (keep) {
      dump->write(pipe.computed_cycle_captured(), stages);
      ++summary.dumped_cycles;
    }
    for (const auto& m : out) {
      ++summary.rows[static_cast<std::size_t>(m.camera)];
      if (m.valid) ++summary.valid[static_cast<std::size_t>(m.camera)];
      if (csv) write_measurement_row(csv->stream(), m);
    }
  }
  if (summary.cycles == 0) throw core::Error("pipe", "input", "no frame was read");
  if (csv) csv->commit();
  summary.host_us_per_cycle = 1e6 * step_seconds / static_cast<double>(summary.cycles);
  return summary;
}

}  // namespace trackgrasp::pipe_emu

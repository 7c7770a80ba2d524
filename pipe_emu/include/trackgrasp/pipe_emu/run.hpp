#pragma once
// A whole PIPE run: frame sources → emulator → centroid CSV (+ stage dumps).
// This is what `trackgrasp pipe` does once its flags are parsed.
//
// Output contract: the CSV (header `cycle_out,cycle_captured,camera,count,cx_px,cy_px`, one
// row per camera per cycle from cycle L on, cx/cy empty for "no measurement") is written to a
// temporary name and renamed only when the run completes: a failed run leaves no CSV. The run
// is deterministic: same sources and parameters, byte-identical CSV.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/frame_source.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::pipe_emu {

inline constexpr const char* kMeasurementCsvHeader =
    "cycle_out,cycle_captured,camera,count,cx_px,cy_px";

/// One CSV row (with newline) for `m`, in the header's column order.
void write_measurement_row(std::ostream& out, const CameraMeasurement& m);

struct PipeRunRequest {
  std::vector<std::unique_ptr<FrameSource>> sources;  // one per camera
  PipeParams params;
  int width = 256;
  int height = 256;
  BackendKind backend = BackendKind::kFused;
  int threads = 1;
  std::optional<std::int64_t> max_cycles;    // stop after this many captures
  std::optional<std::filesystem::path> csv;  // centroid CSV
  std::optional<std::filesystem::path> dump_dir;
  core::Cycles dump_first = 0;  // cycle_captured range to dump, inclusive
  core::Cycles dump_last = 4;
};

struct PipeRunSummary {
  std::int64_t cycles = 0;          // frames captured per camera
  std::vector<std::int64_t> rows;   // measurement rows per camera
  std::vector<std::int64_t> valid;  // rows with a centroid per camera
  std::int64_t dumped_cycles = 0;
  double host_us_per_cycle = 0.0;  // wall time of step(), all cameras (not in the CSV)
};

/// Runs to the end of the shortest source or max_cycles. Throws core::Error on bad input.
PipeRunSummary run_pipe(PipeRunRequest request);

}  // namespace trackgrasp::pipe_emu

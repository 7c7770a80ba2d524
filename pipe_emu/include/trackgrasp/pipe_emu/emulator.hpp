#pragma once
// The PIPE emulator: N cameras, one frame each per 1/60 s cycle, centroids out 15 cycles later.
//
// Timing contract (DESIGN §3–4), with L = params.latency.total() (15 by default):
//   step() number n captures frame n of every camera (stages 1–2 run on it at once);
//   once frames n−2, n−1, n are buffered (stage 3) the measurement of cycle_captured = n−2 is
//   computed and enters a delay line; step n returns the measurements with cycle_out == n,
//   i.e. those with cycle_captured = n − L. Steps 0 .. L−1 return nothing (the pipe is filling);
//   from step L on every step returns exactly one measurement per camera.
// The frame buffer's two cycles are physical — its two newer frames arrive one per cycle — so
// L ≥ 2 always (params validation); all other stage latencies only lengthen the delay line.
//
// Usage:
//     PipeEmulator pipe(default_params(Profile::kPipe1993), 256, 256, {.cameras = 2});
//     std::array<ConstImageView<uint8_t>, 2> frames = {left, right};
//     for (auto& m : pipe.step(frames)) use(m);
//
// Nothing is allocated per cycle: every buffer is sized in the constructor.
// Threads: with options.threads > 1 the cameras (and, in the fused backend, row bands of large
// images) run in parallel in a TBB arena of that many threads. Results do not depend on it.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "trackgrasp/core/image.hpp"
#include "trackgrasp/core/ticks.hpp"
#include "trackgrasp/pipe_emu/backend.hpp"
#include "trackgrasp/pipe_emu/histogram.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::pipe_emu {

/// One camera's output of one cycle: a centroid, or "no measurement" (`valid == false`).
struct CameraMeasurement {
  core::Cycles cycle_out = 0;
  core::Cycles cycle_captured = 0;  // capture cycle of the oldest frame used (I0)
  int camera = 0;
  std::int64_t count = 0;  // moving pixels (X histogram, bins ≥ 1)
  bool valid = false;
  double cx_px = 0.0;
  double cy_px = 0.0;
};

struct EmulatorOptions {
  int cameras = 2;
  BackendKind backend = BackendKind::kFused;
  int threads = 1;
};

class PipeEmulator {
 public:
  /// Throws core::Error (source "pipe") when params or sizes are invalid.
  PipeEmulator(const PipeParams& params, int width, int height, EmulatorOptions options = {});
  ~PipeEmulator();
  PipeEmulator(const PipeEmulator&) = delete;
  PipeEmulator& operator=(const PipeEmulator&) = delete;

  /// Runs one cycle on `frames` (one view per camera, each width x height). If `stages` is not
  /// empty (one StageImages per camera), the intermediates of the measurement *computed* this
  /// step (cycle_captured == computed_cycle_captured()) are written into it.
  /// If `keep` is not empty (one view per camera, each width x height), it is stage 10's mask
  /// input for the measurement computed this step (cycle_captured = next_cycle() − 2, the
  /// frames captured at next_cycle() − 2 .. next_cycle()): pixels whose keep byte is 0 are
  /// dropped from the histograms (FrameSet::keep). A view with data == nullptr keeps all.
  /// The returned span stays valid until the next call.
  std::span<const CameraMeasurement> step(
      std::span<const core::ConstImageView<std::uint8_t>> frames,
      std::span<StageImages> stages = {},
      std::span<const core::ConstImageView<std::uint8_t>> keep = {});

  /// Cycle number the next step() will capture.
  core::Cycles next_cycle() const { return next_cycle_; }
  /// cycle_captured of the measurement the last step computed, or −1 if it computed none.
  core::Cycles computed_cycle_captured() const { return computed_captured_; }
  int latency_cycles() const { return latency_; }
  const PipeParams& params() const { return params_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int cameras() const { return options_.cameras; }
  BackendKind backend() const { return options_.backend; }

 private:
  struct Camera;
  void process_camera(int c, core::ConstImageView<std::uint8_t> frame, StageImages* stages,
                      core::ConstImageView<std::uint8_t> keep);

  PipeParams params_;
  int width_;
  int height_;
  EmulatorOptions options_;
  int latency_;
  core::Cycles next_cycle_ = 0;
  core::Cycles computed_captured_ = -1;
  std::vector<std::unique_ptr<Camera>> cameras_;
  // Delay line: slot (cycle_out mod (L + 1)) x camera. Filled flags say whether a slot holds a
  // measurement for the cycle it is read at.
  std::vector<CameraMeasurement> delay_;
  std::vector<std::uint8_t> delay_filled_;
  std::vector<CameraMeasurement> out_;
  struct Arena;
  std::unique_ptr<Arena> arena_;
};

}  // namespace trackgrasp::pipe_emu

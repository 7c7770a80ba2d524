#pragma once
// The Halide peer: the PIPE's stages 1–11 written in Halide 14 (Debian's libhalide14-0-dev),
// JIT-compiled once per (params, size) and hand-scheduled — the benchmark's second yardstick
// beside the OpenCV peer (DESIGN §9). Built only when CMake finds Halide
// (TRACKGRASP_HAVE_HALIDE = 1); bench/README.md says how it is scheduled and why.
//
// Unlike the OpenCV peer it is bit-exact: every stage computes kernels.hpp's definitions with
// the same integer types, rounding and borders, and `check_halide_peer` compares each stage
// image and both histograms with the scalar reference. The benchmark runs that check on its
// own frames before it times anything, and reports no Halide figure that is not exact.
//
// Usage:
//     HalidePeer peer(params, 256, 256);              // JIT compile: seconds, compile_ms()
//     HalideCamera cam(peer);                         // one per camera, allocates its buffers
//     cam.ingest(frame);                              // stages 1–2 (per captured frame)
//     if (cam.ready()) use(cam.measure());            // stages 4–11 + the host centroid (12)
//     std::unique_ptr<HalideStageRun> s = peer.bind_stage("lut", in, out);
//     s->run();                                       // stage 7 alone: out.v from in.it, in.d
//
// Two pipelines make the whole cycle: `ingest` (digitize + smooth: the frame's copy and its
// smoothed image, into the 3-frame buffer) and `measure` (stages 4–11 fused into one loop nest
// over row strips; its outputs are the two histograms). Stage 12 is the host's
// centroid_from_histograms, as for ours. measure folds stages 7–8 into one exact compare and
// stages 10–11 into column / row counts of the stage-9 mask — the same algebra as our fused
// schedule (docs/pipe_emu.md); the per-stage pipelines compute every stage as written
// (stage 7 reads the 64K table).
//
// Threads: no schedule here has a parallel loop, so the JIT code runs on the calling thread
// only (Halide starts its thread pool only for a parallel loop): the 1-thread comparison.
// Not supported: FrameSet::keep (the benchmark does not use it).
// Allocation: construction allocates and compiles; run / ingest / measure write only into
// buffers allocated here, but Halide's JIT realize marshals its arguments into small
// std::vectors on every call (a few heap allocations per call, not counted by pipe_bench).
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "trackgrasp/core/image.hpp"
#include "trackgrasp/pipe_emu/backend.hpp"
#include "trackgrasp/pipe_emu/histogram.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::bench {

/// One stage pipeline bound to its input and output planes (wrapped once, at binding).
class HalideStageRun {
 public:
  virtual ~HalideStageRun() = default;
  /// Realizes the stage once (one camera).
  virtual void run() = 0;
};

class HalidePeer {
 public:
  /// Smallest width and height: a row holds at least one AVX-512 vector of u8 and a strip of
  /// rows (the schedules' last vector and strip shift inwards rather than being guarded, which
  /// would scalarize them).
  static constexpr int kMinSide = 64;
  /// JIT-compiles every pipeline for `params` (validated here) at width x height, for the
  /// host's Halide target. Throws core::Error (source "halide") on invalid params, sizes below
  /// kMinSide, or when Halide fails to compile.
  HalidePeer(const pipe_emu::PipeParams& params, int width, int height);
  ~HalidePeer();
  HalidePeer(const HalidePeer&) = delete;
  HalidePeer& operator=(const HalidePeer&) = delete;

  const pipe_emu::PipeParams& params() const;
  int width() const;
  int height() const;
  /// Wall time of constructing the Funcs and JIT-compiling every pipeline, ms.
  double compile_ms() const;
  /// The Halide target the code was compiled for, e.g. "x86-64-linux-avx-avx2-f16c-fma-sse41".
  std::string target() const;
  /// Halide's version, "14.0.0".
  static std::string version();
  /// The Halide target of this CPU (what a peer made here compiles for).
  static std::string host_target();

  /// The pipeline of one kernel stage (a name of stage_names() from "digitize" to "histogram",
  /// or "centroid" = stages 10–11 from the mask, as the benchmark's "centroid" row), reading
  /// the stage's input from `in` and writing its output into `out`, as a per-stage step of
  /// measure_stages would: digitize digitized[2] → digitized[2], smooth digitized[2] →
  /// smoothed[2], temporal (params' pair of smoothed) → it, spatial smoothed[1] → ix, iy,
  /// denominator ix, iy → d, lut it, d → v, threshold v → m, isolated m → isolated, ramp_and
  /// isolated → ramp_* (8-bit for pipe1993, 16-bit for wide), histogram ramp_* → hist,
  /// centroid isolated → hist. Both must be this peer's size and outlive the run; throws
  /// core::Error on another stage name.
  std::unique_ptr<HalideStageRun> bind_stage(std::string_view stage,
                                             const pipe_emu::StageImages& in,
                                             pipe_emu::StageImages& out) const;

  struct Pipelines;  // halide_peer.cpp
  Pipelines& pipelines() const { return *p_; }

 private:
  std::unique_ptr<Pipelines> p_;
};

/// One camera's whole Halide pipeline, the counterpart of one camera of PipeEmulator (and of
/// OpenCvPeer): a frame in per cycle, and once three are buffered the measurement of the
/// newest three (I0 = the oldest). No delay line: the benchmark times work, not latency.
/// The peer must outlive it; cameras of one peer must not run concurrently.
class HalideCamera {
 public:
  explicit HalideCamera(const HalidePeer& peer);
  ~HalideCamera();
  HalideCamera(HalideCamera&&) noexcept;
  HalideCamera& operator=(HalideCamera&&) = delete;
  /// Stages 1–2 on a new frame (the peer's size, any stride) into the 3-frame buffer.
  void ingest(core::ConstImageView<std::uint8_t> captured);
  /// True once three frames have been ingested.
  bool ready() const;
  /// Stages 4–11 on the buffered frames, then the host centroid (stage 12); requires ready().
  pipe_emu::Centroid measure();
  /// Stage 11's output of the last measure().
  const pipe_emu::Histograms& histograms() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// Bit-exactness of the peer against the scalar reference on one camera's `frames` (≥ 3, the
/// peer's size): the scalar PipeEmulator's stage images of the measurement of the last three
/// frames, against (1) every bind_stage pipeline fed that reference's own inputs and (2) a
/// HalideCamera's histograms and centroid after ingesting all the frames. Returns one line per
/// mismatching image or histogram (stage, how many pixels, the first one); empty = exact.
std::vector<std::string> check_halide_peer(
    const HalidePeer& peer, const std::vector<core::ConstImageView<std::uint8_t>>& frames);

}  // namespace trackgrasp::bench

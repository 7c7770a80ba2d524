#pragma once
// The timed units of the PIPE benchmark, shared by `trackgrasp bench pipe` (pipe_report.cpp,
// steady_clock batches) and the Google Benchmark binary (pipe_bench.cpp).
//
// Usage:
//     PipeFixture fx(512, 512);                       // renders frames, computes stage inputs
//     for (const WorkloadSpec& s : PipeFixture::specs()) {
//       std::unique_ptr<Workload> w = fx.make(s);     // allocates everything it will touch
//       for (int i = 0; i < w->warmup_calls(); ++i) w->run();
//       ... time w->run() ...                         // one cycle of `s.stage`, both cameras
//     }
//
// What one run() is (always both cameras of the default synthetic scene, kCameras = 2):
//  - stage "cycle": one PipeEmulator::step — stages 1–2 on a new frame per camera, 4–11 on the
//    three buffered frames, stage 12 (host centroid) and the delay line. Frames come from a
//    pre-rendered ring, so rendering is not timed. impl scalar = BackendKind::kScalar,
//    simd = kFused on 1 thread, simd_tbb = kFused with EmulatorOptions.threads = 2,
//    opencv = two OpenCvPeer (ingest + measure), halide = two HalideCamera (ingest + measure,
//    bench/halide_peer.hpp; built only with Halide).
//  - stage "cycle_stagewise": as "cycle" with BackendKind::kSimd (every stage a full image).
//  - stage "cycle_noisy": as "cycle" on the same frames plus seeded Gaussian sensor noise
//    (sigma 1 grey level, as a camera has, DESIGN §5). Noise-free synthetic frames have It = 0
//    on the whole still background, which flatters a schedule that skips rows without motion;
//    this row shows the cost when every pixel flickers a little.
//  - a kernel stage ("smooth", "lut", ...): that kernel of kernels.hpp, per camera, on the
//    stage's real input (the scene's intermediates at a cycle where the block moves);
//    simd_tbb runs the two cameras' calls concurrently in a TBB arena of 2 threads; opencv is
//    the peer's call(s) for that stage (opencv_peer.hpp); halide is the Halide peer's pipeline
//    of that stage (HalidePeer::bind_stage), per camera.
//  - stage "centroid": stages 10–12 together (ramp-AND, both histograms, host centroid), whose
//    single OpenCV counterpart is cv::moments.
// Our workloads never allocate in run() (pipe_bench counts operator new to show it); the
// OpenCV ones may, inside OpenCV, and the Halide ones do, in Halide's JIT realize.
// The Halide peer is compiled, and checked bit-exact against the scalar reference on this
// fixture's frames (noise-free and noisy, both cameras), when the fixture is made;
// PipeFixture::halide() says how that went, and make() refuses a Halide workload that is not
// exact.
//
// Sizes: up to 256 x 256 the `pipe1993` profile (the 1993 hardware), beyond it `wide`.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::bench {

enum class Impl { kScalar, kSimd, kSimdTbb, kOpenCv, kHalide };
/// "scalar", "simd", "simd_tbb", "opencv", "halide" — the JSON's impl values.
std::string_view impl_name(Impl impl);

struct WorkloadSpec {
  std::string stage;  // a name of stage_names()
  Impl impl = Impl::kScalar;
  int threads = 1;  // 1 or 2; for opencv, what cv::setNumThreads is set to
};

/// Stage names in table order: the kernels of stages 1–11, "centroid" (10–12), then
/// "cycle_stagewise", "cycle" and "cycle_noisy".
const std::vector<std::string>& stage_names();
/// One line: what ours and the OpenCV peer run for `stage` (for the JSON and --help).
std::string_view stage_description(std::string_view stage);

/// The profile the benchmark uses at a size (pipe1993 up to 256 x 256, wide above).
pipe_emu::Profile profile_for_size(int width, int height);

class Workload {
 public:
  virtual ~Workload() = default;
  /// One cycle of the stage for both cameras.
  virtual void run() = 0;
  /// Calls before timing starts: the emulator's first steps do less (its frame buffer fills),
  /// so it asks for its latency + 1 steps, after which every step does the full work.
  virtual int warmup_calls() const { return 1; }
};

namespace detail {
struct FixtureInputs;  // pipe_workloads.cpp
}  // namespace detail

/// The Halide peer at one fixture's size (all empty / false when it is not built).
struct HalideStatus {
  bool built = false;       // TRACKGRASP_HAVE_HALIDE
  bool exact = false;       // check_halide_peer found nothing on this fixture's frames
  double compile_ms = 0.0;  // building and JIT-compiling its pipelines (not timed per cycle)
  double check_ms = 0.0;    // the bit-exactness check (scalar reference included)
  std::string version;      // Halide's, e.g. "14.0.0"
  std::string target;       // the Halide target compiled for
  std::vector<std::string> mismatches;  // check_halide_peer's lines, prefixed with the frames
  std::string skipped;  // why the peer was not made at this size (below its kMinSide), or empty
};

class PipeFixture {
 public:
  static constexpr int kCameras = 2;
  static constexpr int kDefaultRingFrames = 8;
  /// Renders `ring_frames` frames per camera and the per-stage inputs. Throws core::Error on
  /// a size the pipe rejects.
  PipeFixture(int width, int height, int ring_frames = kDefaultRingFrames);
  ~PipeFixture();
  PipeFixture(const PipeFixture&) = delete;
  PipeFixture& operator=(const PipeFixture&) = delete;

  int width() const;
  int height() const;
  const pipe_emu::PipeParams& params() const;
  const HalideStatus& halide() const;

  /// Every (stage, impl, threads) the benchmark measures, in table order; the same at every size
  /// (halide ones only when the peer is built).
  static const std::vector<WorkloadSpec>& specs();
  /// A ready-to-run workload for `spec` (sets cv::setNumThreads for opencv ones). It refers to
  /// this fixture, which must outlive it.
  std::unique_ptr<Workload> make(const WorkloadSpec& spec) const;

 private:
  std::unique_ptr<detail::FixtureInputs> in_;
};

}  // namespace trackgrasp::bench

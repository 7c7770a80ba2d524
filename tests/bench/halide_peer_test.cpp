// The Halide peer of the PIPE benchmark is bit-exact: every stage image, both histograms and
// the centroid equal the scalar reference's, on the synthetic scene with and without sensor
// noise, at 256² and at an odd size, for pipe1993 and for other parameter sets.
#include <gtest/gtest.h>

#if TRACKGRASP_HAVE_HALIDE

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "bench/halide_peer.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::bench {
namespace {

using pipe_emu::PipeParams;

constexpr std::uint32_t kNoiseSeed = 26;  // printed by the failing test's trace

// `count` frames of camera `camera` of the synthetic scene; with noise_sigma > 0 plus seeded
// Gaussian noise (grey levels), rounded and clamped to 0..255.
std::vector<core::Plane<std::uint8_t>> scene_frames(int w, int h, int camera, int count,
                                                    double noise_sigma) {
  const pipe_emu::SyntheticScene scene(pipe_emu::default_synthetic_scene(w, h, camera));
  std::mt19937 rng(kNoiseSeed + static_cast<std::uint32_t>(camera));
  std::normal_distribution<double> noise(0.0, std::max(noise_sigma, 1e-9));
  std::vector<core::Plane<std::uint8_t>> frames;
  for (int k = 0; k < count; ++k) {
    core::Plane<std::uint8_t>& f = frames.emplace_back(w, h);
    scene.render(k, f.view());
    if (noise_sigma <= 0.0) continue;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        f.row(y)[x] =
            static_cast<std::uint8_t>(std::clamp(std::lround(f.row(y)[x] + noise(rng)), 0L, 255L));
  }
  return frames;
}

std::vector<core::ConstImageView<std::uint8_t>> views(
    const std::vector<core::Plane<std::uint8_t>>& frames) {
  std::vector<core::ConstImageView<std::uint8_t>> v;
  for (const auto& f : frames) v.push_back(f.cview());
  return v;
}

// Every stage and the cycle of one peer, on both cameras, noise-free and noisy (sigma 1 and 8:
// the dense case, where nearly every pixel has It > 0).
void expect_exact(const HalidePeer& peer) {
  const int w = peer.width(), h = peer.height();
  for (const int camera : {0, 1})
    for (const double sigma : {0.0, 1.0, 8.0}) {
      SCOPED_TRACE("camera " + std::to_string(camera) + ", noise sigma " + std::to_string(sigma) +
                   ", seed " + std::to_string(kNoiseSeed));
      const auto frames = scene_frames(w, h, camera, 5, sigma);
      const std::vector<std::string> bad = check_halide_peer(peer, views(frames));
      for (const std::string& line : bad) ADD_FAILURE() << line;
    }
}
void expect_exact(const PipeParams& params, int w, int h) {
  expect_exact(HalidePeer(params, w, h));
}

// The pipe1993 peer at 256², compiled once for the tests that use it (JIT compile: seconds).
const HalidePeer& pipe1993_peer_256() {
  static const HalidePeer kPeer(pipe_emu::default_params(pipe_emu::Profile::kPipe1993), 256, 256);
  return kPeer;
}

TEST(HalidePeer, EveryStageAndTheCycleAreBitExact_Pipe1993At256) {
  expect_exact(pipe1993_peer_256());
}

TEST(HalidePeer, EveryStageAndTheCycleAreBitExact_Pipe1993AtOddSize250x190) {
  expect_exact(pipe_emu::default_params(pipe_emu::Profile::kPipe1993), 250, 190);
}

// The other branch of every parameter: 5x5 smoothing, zero border, I0 − I2, another shift,
// gain, threshold and noise floor, 16-bit ramps and 32-bit bins (wide).
TEST(HalidePeer, EveryStageAndTheCycleAreBitExact_Wide5x5ZeroBorderAtOddSize250x190) {
  PipeParams p = pipe_emu::default_params(pipe_emu::Profile::kWide);
  p.smooth_kernel = pipe_emu::SmoothKernel::kBinomial5x5;
  p.border = pipe_emu::Border::kZero;
  p.temporal_pair = pipe_emu::TemporalPair::kI0I2;
  p.gradient_shift = 1;
  p.lut_gain = 37;
  p.threshold = 3;
  p.it_floor = 2;
  expect_exact(p, 250, 190);
}

// Stages 7–8 folded into one compare in the cycle: its edge cases T = 0 (everything passes,
// D = 0 included) and T = 256 (nothing passes) are exact too.
TEST(HalidePeer, CycleIsBitExactAtTheThresholdsEdges) {
  for (const int t : {0, 256}) {
    SCOPED_TRACE("threshold " + std::to_string(t));
    PipeParams p = pipe_emu::default_params(pipe_emu::Profile::kPipe1993);
    p.threshold = t;
    expect_exact(p, 100, 70);
  }
}

// Many cycles through the 3-frame ring: every centroid equals the scalar PipeEmulator's for the
// same captured frames, exactly (same histograms, same host arithmetic).
TEST(HalideCamera, CentroidEveryCycleEqualsTheScalarEmulators) {
  const PipeParams params = pipe_emu::default_params(pipe_emu::Profile::kPipe1993);
  constexpr int kSide = 256, kFrames = 24;
  const HalidePeer& peer = pipe1993_peer_256();
  const auto frames = scene_frames(kSide, kSide, 0, kFrames, 1.0);
  HalideCamera cam(peer);
  std::vector<pipe_emu::Centroid> ours_by_capture(kFrames);
  for (int n = 0; n < kFrames; ++n) {
    cam.ingest(frames[static_cast<std::size_t>(n)].cview());
    if (cam.ready()) ours_by_capture[static_cast<std::size_t>(n - 2)] = cam.measure();
  }
  pipe_emu::PipeEmulator pipe(params, kSide, kSide,
                              {.cameras = 1, .backend = pipe_emu::BackendKind::kScalar});
  int compared = 0;
  for (int n = 0; n < kFrames; ++n) {
    const core::ConstImageView<std::uint8_t> f = frames[static_cast<std::size_t>(n)].cview();
    for (const pipe_emu::CameraMeasurement& m : pipe.step(std::span(&f, 1))) {
      const pipe_emu::Centroid& h = ours_by_capture[static_cast<std::size_t>(m.cycle_captured)];
      SCOPED_TRACE("captured " + std::to_string(m.cycle_captured));
      EXPECT_EQ(h.valid, m.valid);
      EXPECT_EQ(h.count, m.count);
      EXPECT_EQ(h.cx_px, m.cx_px);  // bit-exact: the same bins, the same host sum
      EXPECT_EQ(h.cy_px, m.cy_px);
      ++compared;
    }
  }
  EXPECT_EQ(compared, kFrames - pipe.latency_cycles());
}

TEST(HalidePeer, RejectsAnInvalidSizeWithCoreError) {
  EXPECT_THROW(HalidePeer(pipe_emu::default_params(pipe_emu::Profile::kPipe1993), 512, 512),
               core::Error);
}

}  // namespace
}  // namespace trackgrasp::bench

#else

TEST(HalidePeer, NotBuiltWithoutHalide) {
  GTEST_SKIP() << "the Halide peer is not built (libhalide14-0-dev missing)";
}

#endif

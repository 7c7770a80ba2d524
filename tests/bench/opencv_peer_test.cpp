// The OpenCV peer of the PIPE benchmark computes the same kind of result as pipe_emu: its
// stages are the same operators (up to the rounding its header lists) and its centroid on the
// synthetic scene lies within a few pixels of ours.
#include "bench/opencv_peer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <opencv2/core.hpp>

#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/kernels.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::bench {
namespace {

using pipe_emu::PipeParams;

// The stage images of one measurement of both cameras at `side`, from the scalar reference.
std::vector<pipe_emu::StageImages> reference_stages(const PipeParams& params, int side,
                                                    int cycles) {
  std::vector<pipe_emu::StageImages> stages;
  for (int c = 0; c < 2; ++c) stages.emplace_back(params, side, side);
  pipe_emu::PipeEmulator pipe(params, side, side,
                              {.cameras = 2, .backend = pipe_emu::BackendKind::kScalar});
  const pipe_emu::SyntheticScene s0(pipe_emu::default_synthetic_scene(side, side, 0));
  const pipe_emu::SyntheticScene s1(pipe_emu::default_synthetic_scene(side, side, 1));
  core::Plane<std::uint8_t> f0(side, side), f1(side, side);
  for (int n = 0; n < cycles; ++n) {
    s0.render(n, f0.view());
    s1.render(n, f1.view());
    const std::array<core::ConstImageView<std::uint8_t>, 2> frames = {f0.cview(), f1.cview()};
    pipe.step(frames, n == cycles - 1 ? std::span<pipe_emu::StageImages>(stages)
                                      : std::span<pipe_emu::StageImages>());
  }
  return stages;
}

int max_abs_difference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  double mx = 0.0;
  cv::minMaxLoc(d, nullptr, &mx);
  return static_cast<int>(mx);
}

TEST(OpenCvPeer, StagesAreTheSameOperatorsAsOurs) {
  const PipeParams params = pipe_emu::default_params(pipe_emu::Profile::kPipe1993);
  const auto stages = reference_stages(params, 256, 6);
  for (const auto& s : stages) {
    cv::Mat out, gx, gy, ax, ay, d, nb;
    // Smoothing: OpenCV's 3x3 Gaussian with sigma 0 is the same fixed-point binomial filter.
    opencv_peer::smooth(as_mat(s.digitized[1].cview()), out, params);
    EXPECT_EQ(max_abs_difference(out, as_mat(s.smoothed[1].cview())), 0) << "smooth";
    opencv_peer::temporal(as_mat(s.smoothed[0].cview()), as_mat(s.smoothed[1].cview()), out);
    EXPECT_EQ(max_abs_difference(out, as_mat(s.it.cview())), 0) << "temporal";
    // Sobel: the same G before our sign(G)·min(255, |G| >> 2) reduction.
    opencv_peer::spatial(as_mat(s.smoothed[1].cview()), gx, gy, params);
    int mismatches = 0;
    for (int y = 0; y < 256; ++y)
      for (int x = 0; x < 256; ++x)
        for (const auto& [g, ours] : {std::pair{&gx, &s.ix}, std::pair{&gy, &s.iy}}) {
          const int v = g->at<std::int16_t>(y, x);
          const int mag = std::min(255, std::abs(v) >> params.gradient_shift);
          mismatches += (v < 0 ? -mag : mag) != ours->cview().row(y)[x];
        }
    EXPECT_EQ(mismatches, 0) << "spatial";
    // D: convertScaleAbs rounds |G|/4 where we truncate: at most 1 per term.
    opencv_peer::denominator(gx, gy, ax, ay, d, params);
    EXPECT_LE(max_abs_difference(d, as_mat(s.d.cview())), 2) << "denominator";
    // V: divide rounds half to even where the LUT rounds half up: at most 1 code unit.
    opencv_peer::lut(as_mat(s.it.cview()), as_mat(s.d.cview()), out, params);
    EXPECT_LE(max_abs_difference(out, as_mat(s.v.cview())), 1) << "lut";
    opencv_peer::threshold(as_mat(s.v.cview()), out, params);
    EXPECT_EQ(max_abs_difference(out, as_mat(s.m.cview())), 0) << "threshold";
    opencv_peer::isolated(as_mat(s.m.cview()), nb, out);
    EXPECT_EQ(max_abs_difference(out, as_mat(s.isolated.cview())), 0) << "isolated";
    EXPECT_GT(cv::countNonZero(out), 0) << "the scene should have moving pixels";
  }
}

// Tolerance: the peer's rounding (above) flips pixels whose V lies near the threshold, and
// cv::moments counts column / row 0, which our histograms leave in the ignored bin 0. On this
// scene that moves the centroid by at most 0.18 px (measured at 256 and 512); one pixel keeps
// the check meaningful (a wrong stage moves it by many) without pinning OpenCV's rounding.
constexpr double kCentroidTolPx = 1.0;

void expect_centroids_agree(pipe_emu::Profile profile, int side) {
  const PipeParams params = pipe_emu::default_params(profile);
  pipe_emu::PipeEmulator pipe(params, side, side,
                              {.cameras = 2, .backend = pipe_emu::BackendKind::kScalar});
  std::array<pipe_emu::SyntheticScene, 2> scenes = {
      pipe_emu::SyntheticScene(pipe_emu::default_synthetic_scene(side, side, 0)),
      pipe_emu::SyntheticScene(pipe_emu::default_synthetic_scene(side, side, 1))};
  std::array<OpenCvPeer, 2> peers = {OpenCvPeer(params, side, side),
                                     OpenCvPeer(params, side, side)};
  std::array<core::Plane<std::uint8_t>, 2> frames = {core::Plane<std::uint8_t>(side, side),
                                                     core::Plane<std::uint8_t>(side, side)};
  std::map<std::pair<int, core::Cycles>, pipe_emu::Centroid> peer_by_capture;
  int compared = 0;
  for (core::Cycles n = 0; n < 40; ++n) {
    for (int c = 0; c < 2; ++c) {
      scenes[c].render(n, frames[c].view());
      peers[c].ingest(frames[c].cview());
      if (peers[c].ready()) peer_by_capture[{c, n - 2}] = peers[c].measure();
    }
    const std::array<core::ConstImageView<std::uint8_t>, 2> views = {frames[0].cview(),
                                                                     frames[1].cview()};
    for (const pipe_emu::CameraMeasurement& m : pipe.step(views)) {
      const auto it = peer_by_capture.find({m.camera, m.cycle_captured});
      ASSERT_NE(it, peer_by_capture.end());
      const pipe_emu::Centroid& p = it->second;
      SCOPED_TRACE("camera " + std::to_string(m.camera) + " captured " +
                   std::to_string(m.cycle_captured));
      ASSERT_TRUE(m.valid);
      ASSERT_TRUE(p.valid);
      EXPECT_NEAR(p.cx_px, m.cx_px, kCentroidTolPx);
      EXPECT_NEAR(p.cy_px, m.cy_px, kCentroidTolPx);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 2 * (40 - pipe.latency_cycles()));
}

TEST(OpenCvPeer, CentroidOnSyntheticSceneIsWithinAFewPixelsOfOurs_Pipe1993At256) {
  expect_centroids_agree(pipe_emu::Profile::kPipe1993, 256);
}

TEST(OpenCvPeer, CentroidOnSyntheticSceneIsWithinAFewPixelsOfOurs_WideAt512) {
  expect_centroids_agree(pipe_emu::Profile::kWide, 512);
}

}  // namespace
}  // namespace trackgrasp::bench

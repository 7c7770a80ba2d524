// The emulator's timing contract (DESIGN §3–4) and what it measures on the synthetic scene.
#include "trackgrasp/pipe_emu/emulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::pipe_emu {
namespace {

struct Run {
  std::vector<CameraMeasurement> out;  // every measurement, in order
  std::vector<core::Cycles> step_of;   // the step (cycle) each was returned at
};

Run run_scene(const SyntheticSceneParams& sp, const PipeParams& params, int steps,
              BackendKind backend = BackendKind::kScalar) {
  PipeEmulator pipe(params, sp.width, sp.height, {.cameras = 1, .backend = backend});
  SyntheticScene scene(sp);
  core::Plane<std::uint8_t> frame(sp.width, sp.height);
  Run r;
  for (int n = 0; n < steps; ++n) {
    scene.render(n, frame.view());
    const std::array<core::ConstImageView<std::uint8_t>, 1> frames = {frame.cview()};
    for (const auto& m : pipe.step(frames)) {
      r.out.push_back(m);
      r.step_of.push_back(n);
    }
  }
  return r;
}

SyntheticSceneParams still_until(core::Cycles c) {
  SyntheticSceneParams sp;
  sp.motion_start = c;
  sp.vx_px_per_cycle = 3.0;
  sp.vy_px_per_cycle = 0.0;
  return sp;
}

TEST(PipeEmulatorLatency, FirstOutputIsCycleZerosMeasurementAtCycleFifteen) {
  const auto r = run_scene(still_until(0), default_params(Profile::kPipe1993), 20);
  ASSERT_EQ(r.out.size(), 5u);  // steps 15..19
  for (std::size_t i = 0; i < r.out.size(); ++i) {
    EXPECT_EQ(r.out[i].cycle_out, r.step_of[i]);
    EXPECT_EQ(r.out[i].cycle_out, r.out[i].cycle_captured + 15);
    EXPECT_EQ(r.out[i].cycle_captured, static_cast<core::Cycles>(i));
  }
}

TEST(PipeEmulatorLatency, MotionStartingAtCycleCIsFirstMeasuredWithCycleCapturedC) {
  // Frames 0..c are identical; frame c+1 is the first that moved, so the pair (I0, I1) =
  // (c, c+1) is the first to see it: cycle_captured = c, out at exactly c + 15.
  const core::Cycles c = 7;
  const auto r = run_scene(still_until(c), default_params(Profile::kPipe1993), 40);
  const CameraMeasurement* first = nullptr;
  for (const auto& m : r.out) {
    if (m.valid) {
      first = &m;
      break;
    }
    EXPECT_EQ(m.count, 0) << "a still scene must give no moving pixel at cycle "
                          << m.cycle_captured;
  }
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->cycle_captured, c);
  EXPECT_EQ(first->cycle_out, c + 15);
}

TEST(PipeEmulatorLatency, DifferencingI1AndI2SeesTheMotionOneCaptureEarlier) {
  // With |I1 − I2| the pair (c, c+1) sits in I1, I2 when I0 = c − 1.
  PipeParams p = default_params(Profile::kPipe1993);
  p.temporal_pair = TemporalPair::kI1I2;
  const auto r = run_scene(still_until(7), p, 40);
  for (const auto& m : r.out) {
    if (!m.valid) continue;
    EXPECT_EQ(m.cycle_captured, 6);
    EXPECT_EQ(m.cycle_out, 6 + 15);
    break;
  }
}

TEST(PipeEmulatorLatency, ChangingOneStageLatencyShiftsTheOutputByThatAmount) {
  for (int stage = 0; stage < kStageCount; ++stage) {
    PipeParams p = default_params(Profile::kPipe1993);
    p.latency.cycles[static_cast<std::size_t>(stage)] += 3;
    const auto r = run_scene(still_until(7), p, 40);
    SCOPED_TRACE(std::string(stage_name(static_cast<Stage>(stage))));
    ASSERT_FALSE(r.out.empty());
    EXPECT_EQ(r.out.front().cycle_out, 18);  // cycle 0's measurement, 15 + 3
    for (std::size_t i = 0; i < r.out.size(); ++i) {
      EXPECT_EQ(r.out[i].cycle_out, r.out[i].cycle_captured + 18);
      EXPECT_EQ(r.out[i].cycle_out, r.step_of[i]);
    }
  }
}

TEST(PipeEmulatorLatency, ShortestPossibleLatencyIsTheFrameBuffersTwoCycles) {
  PipeParams p = default_params(Profile::kPipe1993);
  p.latency.cycles.fill(0);
  p.latency[Stage::kFrameBuffer] = 2;
  const auto r = run_scene(still_until(0), p, 6);
  ASSERT_EQ(r.out.size(), 4u);
  EXPECT_EQ(r.out.front().cycle_out, 2);
  EXPECT_EQ(r.out.front().cycle_captured, 0);
  p.latency[Stage::kFrameBuffer] = 1;  // cannot be: the buffer's frames arrive one per cycle
  EXPECT_THROW(PipeEmulator(p, 256, 256), core::Error);
}

TEST(PipeEmulatorAccuracy, StillSceneGivesNoMeasurement) {
  SyntheticSceneParams sp;
  sp.vx_px_per_cycle = 0;
  sp.vy_px_per_cycle = 0;
  const auto r = run_scene(sp, default_params(Profile::kPipe1993), 30);
  ASSERT_EQ(r.out.size(), 15u);
  for (const auto& m : r.out) {
    EXPECT_FALSE(m.valid);
    EXPECT_EQ(m.count, 0);
  }
}

// The motion-energy centroid of |I0 − I1| sits between the block's positions in the two
// frames: it is compared with the block centre at the mean capture time cycle_captured + 0.5
// (DESIGN §4: a measurement is time-stamped at the mean capture time of its two frames).
// The moving-pixel set is the union of the block at both positions, thinned where the normal
// flow K·It/D falls under T. D comes from I1, whose gradients are stronger on the block's fine
// texture (leading edge) than on the coarser background it uncovers (trailing edge), so the
// centroid lags the truth by 0.6–1.0 px along the motion (measured, docs/pipe_emu.md).
// Tolerance 2.5 px ≈ 5 % of the 48 px block: measured worst case 2.4 px over all runs below.
double centroid_tolerance_px(double /*speed_px_per_cycle*/) { return 2.5; }

TEST(PipeEmulatorAccuracy, CentroidFollowsATexturedBlockAtSeveralSpeedsAndDirections) {
  for (const double speed : {2.0, 3.0, 5.0}) {
    double worst = 0.0;
    for (int dir = 0; dir < 8; ++dir) {
      const double a = dir * M_PI / 4;
      SyntheticSceneParams sp;
      sp.seed = 11 + static_cast<std::uint32_t>(dir);
      sp.block_x0_px = 104;
      sp.block_y0_px = 112;
      sp.vx_px_per_cycle = speed * std::cos(a);
      sp.vy_px_per_cycle = speed * std::sin(a);
      const SyntheticScene scene(sp);
      for (const Profile profile : {Profile::kPipe1993, Profile::kWide}) {
        const auto r = run_scene(sp, default_params(profile), 15 + 12);
        SCOPED_TRACE("speed " + std::to_string(speed) + " direction " + std::to_string(dir) +
                     " profile " + std::string(profile_name(profile)));
        ASSERT_EQ(r.out.size(), 12u);
        for (const auto& m : r.out) {
          ASSERT_TRUE(m.valid) << "cycle " << m.cycle_captured;
          double tx, ty;
          scene.block_centre(static_cast<double>(m.cycle_captured) + 0.5, tx, ty);
          EXPECT_NEAR(m.cx_px, tx, centroid_tolerance_px(speed)) << "cycle " << m.cycle_captured;
          EXPECT_NEAR(m.cy_px, ty, centroid_tolerance_px(speed)) << "cycle " << m.cycle_captured;
          worst = std::max({worst, std::abs(m.cx_px - tx), std::abs(m.cy_px - ty)});
          EXPECT_GT(m.count, 100);
        }
      }
    }
    std::printf("speed %.0f px/cycle: worst centroid error %.2f px (tolerance %.2f)\n", speed,
                worst, centroid_tolerance_px(speed));
  }
}

TEST(PipeEmulator, BackendsAndThreadCountsGiveIdenticalMeasurements) {
  const int w = 200, h = 150;
  const auto reference = [&] {
    SyntheticSceneParams sp = default_synthetic_scene(w, h, 0);
    return run_scene(sp, default_params(Profile::kWide), 30, BackendKind::kScalar).out;
  }();
  for (const BackendKind b : {BackendKind::kSimd, BackendKind::kFused}) {
    for (const int threads : {1, 2}) {
      PipeEmulator pipe(default_params(Profile::kWide), w, h,
                        {.cameras = 2, .backend = b, .threads = threads});
      SyntheticScene s0(default_synthetic_scene(w, h, 0)), s1(default_synthetic_scene(w, h, 1));
      core::Plane<std::uint8_t> f0(w, h), f1(w, h);
      std::size_t k = 0;
      for (int n = 0; n < 30; ++n) {
        s0.render(n, f0.view());
        s1.render(n, f1.view());
        const std::array<core::ConstImageView<std::uint8_t>, 2> frames = {f0.cview(), f1.cview()};
        for (const auto& m : pipe.step(frames)) {
          if (m.camera != 0) continue;
          SCOPED_TRACE(std::string(backend_name(b)) + " threads " + std::to_string(threads));
          ASSERT_LT(k, reference.size());
          EXPECT_EQ(m.cycle_out, reference[k].cycle_out);
          EXPECT_EQ(m.count, reference[k].count);
          EXPECT_EQ(m.cx_px, reference[k].cx_px);  // bit-identical, not merely close
          EXPECT_EQ(m.cy_px, reference[k].cy_px);
          ++k;
        }
      }
      EXPECT_EQ(k, reference.size());
    }
  }
}

TEST(PipeEmulator, RejectsBadSizesProfilesAndFrames) {
  EXPECT_THROW(PipeEmulator(default_params(Profile::kPipe1993), 0, 256), core::Error);
  EXPECT_THROW(PipeEmulator(default_params(Profile::kPipe1993), 7, 256), core::Error);
  EXPECT_THROW(PipeEmulator(default_params(Profile::kPipe1993), 512, 512), core::Error);
  EXPECT_NO_THROW(PipeEmulator(default_params(Profile::kWide), 512, 512, {.cameras = 1}));
  EXPECT_THROW(parse_profile("pipe1994", "--profile"), core::Error);
  PipeEmulator pipe(default_params(Profile::kPipe1993), 64, 64, {.cameras = 2});
  core::Plane<std::uint8_t> wrong(32, 32);
  const std::array<core::ConstImageView<std::uint8_t>, 2> frames = {wrong.cview(), wrong.cview()};
  EXPECT_THROW(pipe.step(frames), core::Error);
}

}  // namespace
}  // namespace trackgrasp::pipe_emu

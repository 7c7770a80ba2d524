// Windowed rendering in the render vision mode (render_vision.hpp, "Windowed rendering"): drawing
// only what the PIPE's measurements can count gives the centroids of whole-frame rendering bit
// for bit — while tracking, when the window jumps (a repair), when it is lost and while
// acquiring — allocating nothing per cycle, and the closed loop's summary and time series do
// not change.
#include <gtest/gtest.h>

#include "bench/alloc_counter.hpp"
#include "render_vision_eval.hpp"
#include "support/test_support.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/render_vision.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

using testing::ArmMotion;

// The prediction handed to cycle k: following the train with a slow drift; jumps across and
// along the track (the window's box then reaches past what the older frames drew: repairs);
// out of view (the window lost: whole frames); none (acquiring: whole frames).
std::optional<TrainPrediction> prediction_for(const world::WorldParams& wp,
                                              const world::WorldState& w, int k) {
  if (k < 4 || (k >= 40 && k < 43)) return std::nullopt;
  if (k >= 30 && k < 33) return TrainPrediction{core::Vec3(5.0, 5.0, 0.8), 0.0};  // not in view
  const double drift = 0.002 * (k % 11);
  const double jump = (k == 20 || k == 50) ? 0.12 : (k == 25 ? -0.08 : 0.0);
  return testing::prediction_of(wp, w, drift + jump, k == 55 ? 0.1 : 0.0);
}

TEST(RenderWindow, CentroidsEqualWholeFrameRenderingBitForBit) {
  const world::WorldParams wp = testing::world_at_speed(0.3);
  const world::Track track(wp.track);
  const core::StereoRig rig = render::default_rig(wp);
  const control::TransformEquation eq =
      control::TransformEquation::with_gripper(wp.X_WS, wp.gripper_length_m);
  RenderVisionParams whole_p = default_render_vision_params();
  whole_p.render_window = false;
  whole_p.ego_render = true;  // the ego-motion mask's render windowed too
  RenderVisionParams window_p = whole_p;
  window_p.render_window = true;
  RenderCentroidSource whole(wp, rig, {}, whole_p), windowed(wp, rig, {}, window_p);
  control::JointVector q{};
  std::copy(world::kHoverPoseQ.begin(), world::kHoverPoseQ.end(), q.begin());
  int outputs = 0, seen = 0;
  std::int64_t allocations = 0;  // in the windowed source's cycles, repairs included
  for (int k = 0; k < 75; ++k) {
    const core::Ticks t = core::cycles_to_ticks(k);
    world::WorldState w = world::world_state_at(wp, track, t, world::ArmState{});
    w.arm = testing::arm_for(wp, eq, ArmMotion::kFollow, k, w, q);  // the arm moves in view
    const std::optional<TrainPrediction> p = prediction_for(wp, w, k);
    const auto a = whole.cycle(t, w, p);
    const auto before = bench::operator_new_calls();
    const auto b = windowed.cycle(t, w, p);
    if (k >= 3) allocations += bench::operator_new_calls() - before;
    ASSERT_EQ(a.has_value(), b.has_value()) << k;
    if (!a) continue;
    ++outputs;
    for (std::size_t c = 0; c < 2; ++c) {
      EXPECT_EQ(a->pixels[c], b->pixels[c]) << "cycle " << k << ", camera " << c;
      ASSERT_EQ(a->uv[c].has_value(), b->uv[c].has_value()) << "cycle " << k << ", camera " << c;
      if (!a->uv[c]) continue;
      ++seen;
      EXPECT_EQ(a->uv[c]->x(), b->uv[c]->x()) << "cycle " << k << ", camera " << c;  // bit for bit
      EXPECT_EQ(a->uv[c]->y(), b->uv[c]->y()) << "cycle " << k << ", camera " << c;
    }
  }
  EXPECT_EQ(outputs, 75 - 15);
  EXPECT_GT(seen, 60);  // the comparison is not between empty measurements
  const RenderVisionTimes& tw = windowed.times();
  const RenderVisionTimes& tf = whole.times();
  EXPECT_GT(tw.repairs, 0) << "the jumps must exercise the repair";
  EXPECT_EQ(allocations, 0) << "allocations inside the windowed cycle()";
  EXPECT_EQ(tf.repairs, 0);
  // While tracking a frame is a small part of the image.
  EXPECT_LT(tw.scene_pixels, tf.scene_pixels / 2);
  EXPECT_EQ(tf.scene_pixels, 75 * 2 * 256 * 256);
}

TEST(RenderWindow, AShortClosedLoopRenderRunWritesTheSameFilesAsWholeFrames) {
  const std::filesystem::path dir = trackgrasp::testing::make_scratch_dir("render_window_loop");
  // The ego-motion mask on (an oracle): its render is windowed too, and with the hovering arm's
  // own motion masked the train is tracked through windows.
  const std::vector<std::string> base = {"mode=render", "duration=5", "oracle.ego_render=true"};
  std::vector<std::string> whole_sets = base;
  whole_sets.emplace_back("vision.render_window=false");
  const ArmRunResult whole = run_arm(load_sim_scenario("default", whole_sets).run);
  const ArmRunResult windowed = run_arm(load_sim_scenario("default", base).run);
  write_arm_run(whole, dir / "whole");
  write_arm_run(windowed, dir / "windowed");
  for (const char* f : {"summary.json", "timeseries.csv", "transitions.csv"}) {
    const std::string a = trackgrasp::testing::read_file_bytes(dir / "whole" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, trackgrasp::testing::read_file_bytes(dir / "windowed" / f)) << f;
  }
  ASSERT_TRUE(whole.times.render && windowed.times.render);
  const RenderVisionTimes& tw = *windowed.times.render;
  const RenderVisionTimes& tf = *whole.times.render;
  // Half of these 5 s acquire (whole frames), the rest track with a window.
  EXPECT_LT(tw.scene_pixels, tf.scene_pixels * 3 / 4);
  EXPECT_EQ(tf.repairs, 0);
  int measured = 0;
  for (const ArmRow& row : windowed.rows) measured += row.measured;
  EXPECT_GT(measured, 100);  // it tracked: the windows were in use
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::sim

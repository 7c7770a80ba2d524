// The render vision mode (sim/render_vision.hpp): the PIPE's latency through the source, the
// centroids of a moving train on the default scene, the arm's motion masked, determinism, no
// allocation per cycle, parameter and scenario errors. Needs OSMesa (as tests/render does).
#include "trackgrasp/sim/render_vision.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "bench/alloc_counter.hpp"
#include "render_vision_eval.hpp"
#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::sim {
namespace {

using testing::ArmMotion;
using testing::EvalConfig;
using testing::EvalResult;

world::ArmState parked_arm(const world::WorldParams& wp) {
  control::JointVector q{};
  std::copy(world::kHoverPoseQ.begin(), world::kHoverPoseQ.end(), q.begin());
  return world::arm_state_from_links(wp.X_WS, control::puma560_link_poses(q), wp.gripper_length_m,
                                     q, 0.09);
}

TEST(RenderVisionLatency, CallNReturnsTheMeasurementCapturedAtCallNMinusFifteen) {
  const world::WorldParams wp = testing::world_at_speed(0.2);
  const world::Track track(wp.track);
  RenderCentroidSource src(wp, render::default_rig(wp), {}, default_render_vision_params());
  ASSERT_EQ(src.latency_cycles(), 15);
  const core::Ticks t0 = core::cycles_to_ticks(40);  // any cycle may be the first
  for (int n = 0; n < 22; ++n) {
    const core::Ticks t = t0 + core::cycles_to_ticks(n);
    const auto c = src.cycle(t, world::world_state_at(wp, track, t, parked_arm(wp)));
    if (n < 15) {
      EXPECT_FALSE(c.has_value()) << n;  // the pipe is filling
      continue;
    }
    ASSERT_TRUE(c.has_value()) << n;
    EXPECT_EQ(c->capture_tick, t - core::cycles_to_ticks(15));
    // I0−I2: stamped at the mean capture time of the differenced frames, I0 + 1 cycle.
    EXPECT_EQ(c->measurement_tick, c->capture_tick + core::kTicksPerCycle);
  }
}

TEST(RenderVisionLatency, MotionStartingAfterCycleCIsFirstSeenInTheMeasurementOfCycleCMinusOne) {
  // The train stands until tick c·T and then runs at 1 m/s (3 px per frame): frames 0..c are
  // identical, frame c + 1 the first that differs. The pair (I0, I2) = (c − 1, c + 1) is the
  // first that sees it, so its centroid — captured at c − 1 — comes out at call c − 1 + 15.
  // Sensor noise off: still frames are then exactly still and nothing can be measured early.
  constexpr int c = 20;
  world::WorldParams wp = world::default_world_params();
  wp.train.speed.knots = {
      {0, 0.0}, {core::cycles_to_ticks(c), 0.0}, {core::cycles_to_ticks(c) + 1, 1.0}};
  const world::Track track(wp.track);
  RenderVisionParams v = default_render_vision_params();
  v.sensor.noise_sigma_grey = 0.0;
  v.sensor.gain_flicker = 0.0;
  RenderCentroidSource src(wp, render::default_rig(wp), {}, v);
  for (int n = 0; n <= c + 16; ++n) {
    const core::Ticks t = core::cycles_to_ticks(n);
    const world::WorldState w = world::world_state_at(wp, track, t, parked_arm(wp));
    const auto out = src.cycle(t, w, testing::prediction_of(wp, w));
    if (!out) continue;
    const core::Cycles captured = out->capture_tick / core::kTicksPerCycle;
    EXPECT_EQ(captured, n - 15);
    const bool seen = out->uv[0].has_value() && out->uv[1].has_value();
    if (captured < c - 1) {
      EXPECT_FALSE(out->uv[0].has_value() || out->uv[1].has_value()) << "captured " << captured;
      EXPECT_EQ(out->pixels[0] + out->pixels[1], 0) << "captured " << captured;
    } else {
      EXPECT_TRUE(seen) << "captured " << captured;
    }
  }
}

TEST(RenderVisionCentroids, MovingTrainGivesBothCentroidsNearItsProjectedCentre) {
  // 20 cm/s, arm parked, 4 s of outputs. Measured: per camera the motion centroid sits
  // 2.8 / 2.8 px from the projected centre on average and at most 6.0 / 6.9 px (2.0 / 3.4 and
  // 5.5 / 8.0 px with the arm following) — it is the centroid of the moving edges and
  // texture of the side each camera sees (and of the train's shadow), not the body's centre;
  // the train is ~35 x 12 px.
  constexpr double kMeanTolPx = 4.0;
  constexpr double kMaxTolPx = 10.0;
  EvalConfig cfg;
  cfg.speed_mps = 0.2;
  cfg.arm = ArmMotion::kParked;
  cfg.cycles = 255;
  const EvalResult r = testing::evaluate(cfg);
  ASSERT_EQ(r.outputs, 240);
  EXPECT_EQ(r.both_valid, r.outputs);
  for (int cam = 0; cam < 2; ++cam) {
    double sum = 0, worst = 0;
    int n = 0;
    for (const auto& row : r.rows) {
      const auto& uv = row.uv[static_cast<std::size_t>(cam)];
      if (!uv) continue;
      const double e = (*uv - row.truth_uv[static_cast<std::size_t>(cam)]).norm();
      sum += e;
      worst = std::max(worst, e);
      ++n;
    }
    ASSERT_GT(n, 0);
    EXPECT_LT(sum / n, kMeanTolPx) << "camera " << cam;
    EXPECT_LT(worst, kMaxTolPx) << "camera " << cam;
  }
}

TEST(RenderVisionArmMask, FollowingArmDoesNotPullTheTrackedPointOff) {
  // Tracking (a prediction, so the search window): the gripper 0.08 m above the train, moving
  // with it. Measured at 10–30 cm/s over 10 s (docs/render_vision.md): the mean error moves
  // by at most 14 mm per axis from the parked arm's (along track at 20 cm/s; 10 mm up) and the
  // RMS stays under 18 mm per axis.
  constexpr double kMaxExtraBiasMm = 20.0;  // |bias(follow) − bias(parked)| per axis
  constexpr double kMaxRmsMm = 25.0;        // per axis, follow
  // The narrow window without the rendered mask (the tables of docs/render_vision.md): with the
  // arm following the *true* train it is the more accurate one; the rendered mask (default)
  // measured RMS 53 / 26 / 28 mm here, but in the closed loop, where the arm follows the
  // prediction, it is the one that does not feed the prediction back.
  EvalConfig cfg;
  cfg.vision.ego_render = false;
  cfg.vision.window_radius_m = 0.07;
  cfg.vision.window_half_length_m = 0.09;
  cfg.vision.min_pixels = 6;
  cfg.speed_mps = 0.2;
  // More than one lap (1.54 m): the error depends on where on the oval the train is (which
  // sides the cameras see, where the shadows fall), so shorter runs compare different parts
  // of the track.
  cfg.cycles = 600;
  cfg.arm = ArmMotion::kParked;
  const EvalResult parked = testing::evaluate(cfg);
  cfg.arm = ArmMotion::kFollow;
  const EvalResult follow = testing::evaluate(cfg);
  EXPECT_GE(follow.valid_fraction(), 0.98);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(follow.bias_mm[i] - parked.bias_mm[i]), kMaxExtraBiasMm) << "axis " << i;
    EXPECT_LT(follow.rms_mm[i], kMaxRmsMm) << "axis " << i;
  }
}

TEST(RenderVisionEgoMask, TheRenderedMaskKeepsTheFollowingArmAndItsShadowOut) {
  // The oracle: the host's train-less rendering drops what the arm and its shadow change.
  // Acquiring (the whole image) with the gripper following: without it the point is pulled
  // ~0.2 m up; with it the error is about the parked arm's.
  EvalConfig cfg;
  cfg.vision.ego_render = true;
  cfg.speed_mps = 0.2;
  cfg.cycles = 300;
  cfg.arm = ArmMotion::kFollow;
  cfg.prediction_offset_m.reset();
  const EvalResult ego = testing::evaluate(cfg);
  cfg.vision.ego_render = false;
  const EvalResult none = testing::evaluate(cfg);
  EXPECT_GT(none.bias_mm.z(), 100.0);
  EXPECT_GE(ego.valid_fraction(), 0.9);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(ego.bias_mm[i]), 35.0) << "axis " << i;
  EXPECT_LT(ego.rms_mm.norm(), 0.4 * none.rms_mm.norm());
}

TEST(RenderVisionEgoMask, AStillArmDropsNothing) {
  // The arm parked: its train-less image does not change, so the mask keeps every pixel and
  // the centroids are bit for bit those without it.
  EvalConfig cfg;
  cfg.vision.ego_render = true;
  cfg.speed_mps = 0.2;
  cfg.cycles = 60;
  cfg.arm = ArmMotion::kParked;
  const EvalResult ego = testing::evaluate(cfg);
  cfg.vision.ego_render = false;
  const EvalResult none = testing::evaluate(cfg);
  ASSERT_EQ(ego.rows.size(), none.rows.size());
  for (std::size_t i = 0; i < ego.rows.size(); ++i)
    for (std::size_t c = 0; c < 2; ++c) {
      ASSERT_EQ(ego.rows[i].uv[c].has_value(), none.rows[i].uv[c].has_value());
      if (ego.rows[i].uv[c]) {
        EXPECT_EQ(*ego.rows[i].uv[c], *none.rows[i].uv[c]);
      }
      EXPECT_EQ(ego.rows[i].pixels[c], none.rows[i].pixels[c]);
    }
}

TEST(RenderVisionDeterminism, TwoSourcesGiveIdenticalCentroidsForTheSameInputs) {
  EvalConfig cfg;
  cfg.arm = ArmMotion::kFollow;
  cfg.cycles = 40;
  const EvalResult a = testing::evaluate(cfg), b = testing::evaluate(cfg);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_EQ(a.rows.size(), 25u);
  for (std::size_t i = 0; i < a.rows.size(); ++i)
    for (std::size_t c = 0; c < 2; ++c) {
      ASSERT_EQ(a.rows[i].uv[c].has_value(), b.rows[i].uv[c].has_value());
      if (a.rows[i].uv[c]) {
        EXPECT_EQ(a.rows[i].uv[c]->x(), b.rows[i].uv[c]->x());  // bit for bit
        EXPECT_EQ(a.rows[i].uv[c]->y(), b.rows[i].uv[c]->y());
      }
      EXPECT_EQ(a.rows[i].pixels[c], b.rows[i].pixels[c]);
    }
}

TEST(RenderVisionHotPath, CycleAllocatesNothingAfterTheFirstCycles) {
  const world::WorldParams wp = testing::world_at_speed(0.2);
  const world::Track track(wp.track);
  const control::TransformEquation eq =
      control::TransformEquation::with_gripper(wp.X_WS, wp.gripper_length_m);
  RenderCentroidSource src(wp, render::default_rig(wp), {}, default_render_vision_params());
  control::JointVector q{};
  std::copy(world::kHoverPoseQ.begin(), world::kHoverPoseQ.end(), q.begin());
  std::int64_t during = 0;
  int outputs = 0;
  for (int k = 0; k < 30; ++k) {
    const core::Ticks t = core::cycles_to_ticks(k);
    world::WorldState w = world::world_state_at(wp, track, t, world::ArmState{});
    w.arm = testing::arm_for(wp, eq, ArmMotion::kFollow, k, w, q);  // a moving arm
    // Tracking (a window) and acquiring (the whole image, arm masked) in turn.
    std::optional<TrainPrediction> predicted;
    if (k % 2 == 0) predicted = testing::prediction_of(wp, w);
    const auto before = bench::operator_new_calls();
    outputs += src.cycle(t, w, predicted).has_value();
    if (k >= 3) during += bench::operator_new_calls() - before;
  }
  EXPECT_EQ(outputs, 15);
  EXPECT_EQ(during, 0) << "allocations inside cycle()";
}

TEST(RenderVisionSource, RejectsATickThatIsNotTheNextCycle) {
  const world::WorldParams wp = world::default_world_params();
  RenderCentroidSource src(wp, render::default_rig(wp), {}, default_render_vision_params());
  const world::WorldState w = world::world_state_at(wp, 0, parked_arm(wp));
  EXPECT_THROW(src.cycle(1, w), core::Error);  // not a cycle boundary
  src.cycle(0, w);
  EXPECT_THROW(src.cycle(core::cycles_to_ticks(2), w), core::Error);  // skipped a cycle
  EXPECT_NO_THROW(src.cycle(core::cycles_to_ticks(1), w));
}

std::string error_field(const RenderVisionParams& p) {
  try {
    p.validate();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), "vision");
    return e.field();
  }
  return "";
}

TEST(RenderVisionParamsTest, DefaultsAreValidAndEachBadFieldIsNamed) {
  EXPECT_EQ(error_field(default_render_vision_params()), "");
  const auto bad = [](auto set) {
    RenderVisionParams p = default_render_vision_params();
    set(p);
    return error_field(p);
  };
  EXPECT_EQ(bad([](auto& p) { p.pipe.lut_gain = 0; }), "pipe.lut_gain");
  EXPECT_EQ(bad([](auto& p) { p.pipe.threshold = 300; }), "pipe.threshold");
  EXPECT_EQ(bad([](auto& p) { p.pipe.it_floor = -1; }), "pipe.it_floor");
  EXPECT_EQ(bad([](auto& p) { p.pipe.gradient_shift = 9; }), "pipe.gradient_shift");
  EXPECT_EQ(bad([](auto& p) { p.sensor.noise_sigma_grey = -1; }), "sensor.noise_sigma_grey");
  EXPECT_EQ(bad([](auto& p) { p.sensor.gain_flicker = std::nan(""); }), "sensor.gain_flicker");
  EXPECT_EQ(bad([](auto& p) { p.window_radius_m = 3; }), "window_radius_m");
  EXPECT_EQ(bad([](auto& p) { p.window_half_length_m = -1; }), "window_half_length_m");
  EXPECT_EQ(bad([](auto& p) { p.min_pixels = 0; }), "min_pixels");
  EXPECT_EQ(bad([](auto& p) { p.ego_threshold_grey = 300; }), "ego_threshold_grey");
  EXPECT_EQ(bad([](auto& p) { p.ego_dilate_px = -1; }), "ego_dilate_px");
}

class RenderVisionYaml : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = trackgrasp::testing::make_scratch_dir("render_vision_yaml"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& text) {
    const auto p = dir_ / "scenario.yml";
    std::ofstream(p) << text;
    return p;
  }
  std::string error_of(const std::string& text) {
    try {
      load_render_vision_params(write(text));
    } catch (const core::Error& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;
};

TEST_F(RenderVisionYaml, AbsentSectionGivesTheDefaults) {
  const RenderVisionParams p = load_render_vision_params(write("world: {}\n"));
  const RenderVisionParams d = default_render_vision_params();
  EXPECT_EQ(p.pipe.threshold, d.pipe.threshold);
  EXPECT_EQ(p.pipe.temporal_pair, d.pipe.temporal_pair);
  EXPECT_EQ(p.sensor.noise_sigma_grey, d.sensor.noise_sigma_grey);
  EXPECT_EQ(p.window_radius_m, d.window_radius_m);
}

TEST_F(RenderVisionYaml, EveryFieldIsRead) {
  const RenderVisionParams p = load_render_vision_params(
      write("vision:\n"
            "  sensor: {noise_sigma_grey: 2, gain_flicker: 0.01, seed: 9}\n"
            "  pipe: {profile: wide, smooth: 3x3, border: zero, temporal: I0-I1,\n"
            "         gradient_shift: 3, lut_gain: 16, threshold: 10, it_floor: 4}\n"
            "  backend: scalar\n"
            "  ego_threshold_grey: 20\n"
            "  ego_dilate_px: 2\n"
            "  window_radius_m: 0\n"
            "  window_half_length_m: 0.2\n"
            "  min_pixels: 3\n"));
  EXPECT_EQ(p.sensor.noise_sigma_grey, 2.0);
  EXPECT_EQ(p.sensor.gain_flicker, 0.01);
  EXPECT_EQ(p.sensor.seed, 9u);
  EXPECT_EQ(p.pipe.profile, pipe_emu::Profile::kWide);
  EXPECT_EQ(p.pipe.smooth_kernel, pipe_emu::SmoothKernel::kBinomial3x3);
  EXPECT_EQ(p.pipe.border, pipe_emu::Border::kZero);
  EXPECT_EQ(p.pipe.temporal_pair, pipe_emu::TemporalPair::kI0I1);
  EXPECT_EQ(p.pipe.gradient_shift, 3);
  EXPECT_EQ(p.pipe.lut_gain, 16);
  EXPECT_EQ(p.pipe.threshold, 10);
  EXPECT_EQ(p.pipe.it_floor, 4);
  EXPECT_EQ(p.backend, pipe_emu::BackendKind::kScalar);
  EXPECT_EQ(p.ego_threshold_grey, 20);
  EXPECT_EQ(p.ego_dilate_px, 2);
  EXPECT_EQ(p.window_radius_m, 0.0);
  EXPECT_EQ(p.window_half_length_m, 0.2);
  EXPECT_EQ(p.min_pixels, 3);
}

TEST_F(RenderVisionYaml, TheCapsuleMaskKeysAreGone) {
  // The capsule ego-motion mask and its shadow band were replaced by the rendered mask
  // (ego_render): their keys are unknown now, not silently ignored.
  for (const char* key : {"arm_mask: always", "shadow_mask: edges", "shadow_band_px: 3",
                          "mask_margin_m: 0", "mask_margin_px: 1"}) {
    const std::string e = error_of(std::string("vision:\n  ") + key + "\n");
    const std::string name = std::string(key).substr(0, std::string(key).find(':'));
    EXPECT_NE(e.find("vision." + name), std::string::npos) << e;
  }
}

TEST_F(RenderVisionYaml, UnknownKeyIsNamedWithTheNearestKnownOne) {
  const std::string e = error_of("vision:\n  ego_dilate: 3\n");
  EXPECT_NE(e.find("vision.ego_dilate"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'ego_dilate_px'"), std::string::npos) << e;
  // The ego render is an oracle now: its old key says where it went.
  const std::string moved = error_of("vision:\n  ego_render: true\n");
  EXPECT_NE(moved.find("oracle.ego_render"), std::string::npos) << moved;
  const std::string e2 = error_of("vision:\n  pipe: {treshold: 8}\n");
  EXPECT_NE(e2.find("vision.pipe.treshold"), std::string::npos) << e2;
  EXPECT_NE(e2.find("'threshold'"), std::string::npos) << e2;
}

TEST_F(RenderVisionYaml, BadValuesNameTheDottedKey) {
  EXPECT_NE(error_of("vision:\n  pipe: {temporal: I0-I3}\n").find("vision.pipe.temporal"),
            std::string::npos);
  EXPECT_NE(error_of("vision:\n  backend: gpu\n").find("vision.backend"), std::string::npos);
  EXPECT_NE(error_of("vision:\n  min_pixels: 0\n").find("vision.min_pixels"), std::string::npos);
  EXPECT_NE(error_of("vision:\n  sensor: {gain_flicker: 0.9}\n").find("vision.sensor.gain_flicker"),
            std::string::npos);
  EXPECT_NE(error_of("vision:\n  window_radius_m: -1\n").find("vision.window_radius_m"),
            std::string::npos);
}

}  // namespace
}  // namespace trackgrasp::sim

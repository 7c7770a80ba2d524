// What the rendered scene shows: the train moves the way it runs, its shadow falls where the
// light puts it, the gripper appears where forward kinematics puts it; frames are
// deterministic; the two GL backends live in one process and agree.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <thread>

#include "render_test_support.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/render/renderer.hpp"

namespace trackgrasp::render {
namespace {

using testing::arm_at;
using testing::centroid;
using testing::clean_params;
using testing::render_camera;
using testing::state_at;

SceneLayers only(bool train, bool gripper, bool flat) {
  SceneLayers l;
  l.floor = l.table = l.track = l.arm = l.shadows = false;
  l.train = train;
  l.gripper = gripper;
  l.flat = flat;
  return l;
}

// Σ I·(x, y) / Σ I over the whole image.
core::Vec2 image_centroid(core::ConstImageView<std::uint8_t> img) {
  return *centroid(img, core::Vec2(img.width / 2, img.height / 2), std::max(img.width, img.height));
}

TEST(Scene, SameSeedGivesByteIdenticalFramesAcrossRenderersAndOrder) {
  const world::WorldParams w = world::default_world_params();
  RenderParams p;  // default sensor: σ = 2 grey levels, 1 % flicker, seed 1
  Renderer a(w, default_rig(w), p);
  Renderer b(w, default_rig(w), p);  // uploads the mip levels a's driver generated (renderer.cpp)
  const auto s7 = state_at(w, 7), s8 = state_at(w, 8);
  const auto a7 = render_camera(a, s7, 0, 7);
  render_camera(b, s8, 0, 8);  // a different frame first: no hidden state carries over
  const auto b7 = render_camera(b, s7, 0, 7);
  EXPECT_TRUE(core::equal_pixels<std::uint8_t>(a7.view(), b7.view()));
  EXPECT_TRUE(core::equal_pixels<std::uint8_t>(render_camera(a, s7, 1, 7).view(),
                                               render_camera(b, s7, 1, 7).view()));
}

TEST(Scene, RenderersMadeAndUsedOnTwoThreadsAtOnceDrawWhatOneDrawsAlone) {
  // What `trackgrasp sweep --threads 2` does in the render mode: a context per run, created,
  // used and destroyed on its worker, two at the same moment (Renderer serialises the set-up
  // and the tear-down of contexts; docs/reliability.md).
  const world::WorldParams w = world::default_world_params();
  const RenderParams p;
  const auto s = state_at(w, 7);
  core::Plane<std::uint8_t> alone;
  {
    Renderer r(w, default_rig(w), p);
    alone = render_camera(r, s, 0, 7);
  }
  std::array<core::Plane<std::uint8_t>, 2> out;
  for (int round = 0; round < 3; ++round) {
    std::array<std::thread, 2> workers;
    for (std::size_t i = 0; i < 2; ++i)
      workers[i] = std::thread([&, i] {
        Renderer r(w, default_rig(w), p);
        out[i] = render_camera(r, s, 0, 7);
      });
    for (auto& t : workers) t.join();
    for (const auto& o : out) EXPECT_TRUE(core::equal_pixels<std::uint8_t>(o.view(), alone.view()));
  }
}

TEST(Scene, AnotherSeedChangesOnlyTheNoise) {
  const world::WorldParams w = world::default_world_params();
  const auto s = state_at(w, 3);
  RenderParams p = clean_params();
  p.sensor.seed = 1;
  Renderer clean1(w, default_rig(w), p);
  p.sensor.seed = 99;
  Renderer clean99(w, default_rig(w), p);
  const auto c1 = render_camera(clean1, s, 0, 3);
  // σ = 0 and no flicker: the seed has nothing to change.
  EXPECT_TRUE(core::equal_pixels<std::uint8_t>(c1.view(), render_camera(clean99, s, 0, 3).view()));

  p.sensor.noise_sigma_grey = 2.0;
  p.sensor.seed = 1;
  Renderer noisy1(w, default_rig(w), p);
  p.sensor.seed = 99;
  Renderer noisy99(w, default_rig(w), p);
  const auto n1 = render_camera(noisy1, s, 0, 3), n99 = render_camera(noisy99, s, 0, 3);
  EXPECT_FALSE(core::equal_pixels<std::uint8_t>(n1.view(), n99.view()));
  // Both differ from the clean frame by zero-mean noise of σ = 2 (clipping at 0 and 255 is
  // rare in this scene); the two noises are independent.
  double sum = 0, sum2 = 0, cross = 0;
  const int N = c1.width() * c1.height();
  for (int y = 0; y < c1.height(); ++y)
    for (int x = 0; x < c1.width(); ++x) {
      const double e1 = n1.row(y)[x] - c1.row(y)[x], e99 = n99.row(y)[x] - c1.row(y)[x];
      sum += e1;
      sum2 += e1 * e1;
      cross += e1 * e99;
    }
  const double mean = sum / N, sd = std::sqrt(sum2 / N - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.05);  // 65536 samples: the mean's σ is 0.008
  EXPECT_NEAR(sd, 2.0, 0.1);     // rounding adds 1/12 to the variance: sd ≈ 2.02
  EXPECT_NEAR(cross / N, 0.0, 0.1);
}

TEST(Scene, TheTrainsImageMovesInItsDirectionOfMotion) {
  const world::WorldParams w = world::default_world_params();
  Renderer r(w, default_rig(w), clean_params(GlBackend::kOsmesa, 4));
  r.set_layers(only(/*train=*/true, /*gripper=*/false, /*flat=*/true));
  // 10 cycles at 0.2 m/s: 3.3 cm along the first straight.
  const auto s0 = state_at(w, 20), s1 = state_at(w, 30);
  for (int cam = 0; cam < 2; ++cam) {
    const core::PinholeCamera& c = r.rig().cameras[static_cast<std::size_t>(cam)];
    const core::Vec2 m0 = image_centroid(render_camera(r, s0, cam).view());
    const core::Vec2 m1 = image_centroid(render_camera(r, s1, cam).view());
    core::Vec2 p0, p1;
    // The train's centre, half its height up: where its silhouette's centroid should be.
    ASSERT_TRUE(c.project(s0.train.X_WTrain * core::Vec3(0, 0, 0.03), p0));
    ASSERT_TRUE(c.project(s1.train.X_WTrain * core::Vec3(0, 0, 0.03), p1));
    const core::Vec2 moved = m1 - m0, expected = p1 - p0;
    ASSERT_GT(expected.norm(), 3.0) << "the test needs a motion of several pixels";
    const double along = moved.dot(expected.normalized());
    const double across =
        std::abs(moved.x() * expected.normalized().y() - moved.y() * expected.normalized().x());
    // The silhouette is a perspective view of a 3-D body, so its centroid is not exactly the
    // projected centre: allow 15 % of the motion along it and 0.5 px across it.
    EXPECT_NEAR(along, expected.norm(), 0.15 * expected.norm()) << "camera " << cam;
    EXPECT_LT(across, 0.5) << "camera " << cam;
    EXPECT_LT((m0 - p0).norm(), 3.0) << "camera " << cam << ": the train is drawn elsewhere";
  }
}

TEST(Scene, TheTrainsShadowFallsWhereTheLightPutsIt) {
  const world::WorldParams w = world::default_world_params();
  Renderer r(w, default_rig(w), clean_params(GlBackend::kOsmesa, 4));
  const auto s = state_at(w, 40);
  // Of the points well inside the cab (a box), the one whose shadow point — where the light's
  // ray through it meets the table — lands farthest beside the train: a spot of table that
  // must be in shadow, with shadow around it.
  const double L = w.train.length_m, hw = 0.5 * w.train.width_m, H = w.train.height_m;
  core::Vec3 shadow = core::Vec3::Zero(), source = core::Vec3::Zero();
  double best_out = -1;
  for (double x = -0.45 * L; x <= -0.2 * L; x += 0.01)
    for (const double y : {-0.8 * hw, 0.8 * hw})
      for (double z = 0.5 * H; z <= 0.9 * H; z += 0.1 * H) {
        const core::Vec3 p = s.train.X_WTrain * core::Vec3(x, y, z);
        core::Vec3 on_table;
        ASSERT_TRUE(r.shadow_point(p, on_table));
        const double out = std::abs((s.train.X_WTrain.inverse() * on_table).y()) - 1.2 * hw;
        if (out > best_out) best_out = out, shadow = on_table, source = p;
      }
  ASSERT_GT(best_out, 0.004) << "the light is too high for a shadow beside the train";
  // Mirrored to the lit side, twice as far out so that the train does not hide it.
  const core::Vec3 c(s.train.X_WTrain.translation().x(), s.train.X_WTrain.translation().y(),
                     shadow.z());
  const core::Vec3 lit_side = c - 2.0 * (shadow - c);

  SceneLayers no_shadow;
  no_shadow.shadows = false;
  SceneLayers no_train = no_shadow;
  no_train.train = false;
  int lit_side_checks = 0;
  for (int cam = 0; cam < 2; ++cam) {
    const core::PinholeCamera& cc = r.rig().cameras[static_cast<std::size_t>(cam)];
    r.set_layers(SceneLayers{});
    const auto with = render_camera(r, s, cam);
    r.set_layers(no_shadow);
    const auto without = render_camera(r, s, cam);
    r.set_layers(no_train);
    const auto empty = render_camera(r, s, cam);
    for (const bool in_shadow : {true, false}) {
      core::Vec2 uv;
      ASSERT_TRUE(cc.project(in_shadow ? shadow : lit_side, uv));
      const double lit = testing::mean_around(without.view(), uv, 0);
      // The spot is table or track, not hidden by the train in this view (the lit-side spot
      // may be: the train stands between it and one of the cameras).
      const bool hidden = std::abs(lit - testing::mean_around(empty.view(), uv, 0)) > 2.0;
      if (in_shadow) {
        ASSERT_FALSE(hidden) << "camera " << cam << ": the shadow spot is hidden";
      }
      if (hidden) continue;
      const double ratio = testing::mean_around(with.view(), uv, 0) / lit;
      if (in_shadow) {
        // In shadow the table keeps its ambient share: 0.35 / (0.35 + 0.65 · l_z) ≈ 0.37.
        EXPECT_LT(ratio, 0.5) << "camera " << cam << " at (" << uv.transpose() << ")";
        EXPECT_GT(ratio, 0.25) << "camera " << cam;
      } else {
        EXPECT_GT(ratio, 0.97) << "camera " << cam << ": shadow on the side of the light";
        ++lit_side_checks;
      }
    }
  }
  EXPECT_GE(lit_side_checks, 1) << "no camera sees the lit side";
}

TEST(Scene, TheGripperAtQzAppearsWhereForwardKinematicsPutsIt) {
  const world::WorldParams w = world::default_world_params();
  const std::array<double, 6> qz = {0, 0, 0, 0, 0, 0};
  const world::ArmState arm = arm_at(w, qz, 0.09);
  // PUMA560.md: at qz the wrist centre is (0.4521, −0.15005, 0.4318) in S, z6 up.
  const core::Vec3 p_ST6 = w.X_WS.inverse() * arm.X_WL[6].translation();
  ASSERT_NEAR(p_ST6.x(), 0.4521, 1e-4);
  ASSERT_NEAR(p_ST6.y(), -0.15005, 1e-5);
  ASSERT_NEAR(p_ST6.z(), 0.4318, 1e-4);
  // Two cameras 1 m from the tool point, looking at it across the jaws (y_T = y_W here).
  const core::Vec3 tool = arm.X_WT.translation();
  core::StereoRig rig = default_rig(w);
  rig.cameras[0].X_WC = core::look_at(tool + core::Vec3(1.0, 0.0, 0.25), tool);
  rig.cameras[1].X_WC = core::look_at(tool + core::Vec3(0.7, 0.35, -0.6), tool);
  Renderer r(w, rig, clean_params(GlBackend::kOsmesa, 4));
  r.set_layers(only(/*train=*/false, /*gripper=*/true, /*flat=*/true));
  world::WorldState s = state_at(w, 0);
  s.arm = arm;
  const double half = 0.5 * arm.jaw_opening_m;
  for (int cam = 0; cam < 2; ++cam) {
    const core::PinholeCamera& c = rig.cameras[static_cast<std::size_t>(cam)];
    const auto img = render_camera(r, s, cam);
    // Each finger's middle is drawn; the tool point between the jaw tips is not.
    for (const double side : {-1.0, 1.0}) {
      core::Vec2 uv;
      ASSERT_TRUE(c.project(arm.X_WT * core::Vec3(0, side * (half + 0.004), -0.025), uv));
      EXPECT_GT(testing::mean_around(img.view(), uv, 0), 200)
          << "camera " << cam << " finger " << side;
    }
    core::Vec2 tip;
    ASSERT_TRUE(c.project(tool, tip));
    EXPECT_LT(testing::mean_around(img.view(), tip, 1), 30) << "camera " << cam;
  }
}

TEST(Scene, TheDefaultArmPoseHoversOverTheNearStraightPointingDown) {
  const world::WorldParams w = world::default_world_params();
  const world::ArmState arm = arm_at(w, world::kHoverPoseQ);
  const world::Track track(w.track);
  const double s_mid =
      w.track.straight_m + std::numbers::pi * w.track.radius_m + 0.5 * w.track.straight_m;
  const world::TrackPoint tp = track.at(s_mid);
  const core::Vec3 want = tp.p_W + core::Vec3(0, 0, world::kHoverHeightM);
  EXPECT_LT((arm.X_WT.translation() - want).norm(), 1e-6);
  EXPECT_NEAR(arm.X_WT.linear().col(2).dot(core::Vec3(0, 0, -1)), 1.0, 1e-9);  // z_T down
  // x_T along the track: the jaws (±y_T) close across it.
  EXPECT_NEAR(std::abs(arm.X_WT.linear().col(0).dot(
                  core::Vec3(std::cos(tp.heading_rad), std::sin(tp.heading_rad), 0))),
              1.0, 1e-9);
}

TEST(Scene, DefaultRigSeesTheWholeTrackAndPartOfTheArmFromOnePointSixMetres) {
  const world::WorldParams w = world::default_world_params();
  const core::StereoRig rig = default_rig(w);
  const world::Track track(w.track);
  EXPECT_NEAR(rig.T().norm(), 1.0, 1e-9);  // the baseline
  const world::ArmState arm = arm_at(w, world::kHoverPoseQ);
  for (const auto& c : rig.cameras) {
    const double d = (c.X_WC.translation() - w.track.centre_W).norm();
    EXPECT_GE(d, 1.2);
    EXPECT_LE(d, 1.8);
    EXPECT_NEAR(c.fx, 300.0, 1e-12);
    EXPECT_EQ(c.width, 256);
    for (int k = 0; k < 200; ++k) {
      const world::TrackPoint tp = track.at(track.length_m() * k / 200.0);
      for (const double side : {-0.04, 0.04}) {  // the ties' ends
        const core::Vec3 p =
            tp.p_W + side * core::Vec3(-std::sin(tp.heading_rad), std::cos(tp.heading_rad), 0);
        core::Vec2 uv;
        ASSERT_TRUE(c.project(p, uv));
        EXPECT_GT(std::min(uv.x(), uv.y()), 10.0) << "s = " << k;
        EXPECT_LT(std::max(uv.x(), uv.y()), 245.0) << "s = " << k;
      }
    }
    int arm_points_in_view = 0;
    for (const auto& X : arm.X_WL) {
      core::Vec2 uv;
      if (c.project(X.translation(), uv) && uv.x() >= 0 && uv.y() >= 0 && uv.x() < 256 &&
          uv.y() < 256)
        ++arm_points_in_view;
    }
    EXPECT_GE(arm_points_in_view, 1);
    EXPECT_LT(arm_points_in_view, 7) << "the whole arm: the cameras are too far away";
  }
}

TEST(Scene, OsmesaAndEglRenderersLiveInOneProcessAndDrawTheSameFrames) {
  const world::WorldParams w = world::default_world_params();
  const auto s = state_at(w, 12);
  Renderer os(w, default_rig(w), clean_params(GlBackend::kOsmesa, 4));
  Renderer egl(w, default_rig(w), clean_params(GlBackend::kEgl, 4));
  std::printf("[ gl ] osmesa: %s | %s\n[ gl ] egl:    %s | %s\n", os.gl_info().renderer.c_str(),
              os.gl_info().version.c_str(), egl.gl_info().renderer.c_str(),
              egl.gl_info().version.c_str());
  const auto a = render_camera(os, s, 0);
  const auto b = render_camera(egl, s, 0);
  const auto a2 = render_camera(os, s, 0);  // back to OSMesa after EGL was current
  EXPECT_TRUE(core::equal_pixels<std::uint8_t>(a.view(), a2.view()));
  // Both are Mesa's llvmpipe here; allow a grey level anywhere for another driver's rounding.
  int worst = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      worst = std::max(worst, std::abs(a.row(y)[x] - b.row(y)[x]));
  EXPECT_LE(worst, 1);
}

TEST(Scene, WrongImageSizesAndBadParametersAreErrorsNotCrashes) {
  const world::WorldParams w = world::default_world_params();
  Renderer r(w, default_rig(w), clean_params());
  core::Plane<std::uint8_t> small(128, 128);
  EXPECT_THROW(r.render(state_at(w, 0), 0, 0, small.view()), core::Error);
  EXPECT_THROW(r.render(state_at(w, 0), 2, 0, small.view()), core::Error);
  RenderParams bad = clean_params();
  bad.msaa_samples = -1;
  EXPECT_THROW(Renderer(w, default_rig(w), bad), core::Error);
  bad = clean_params();
  bad.sensor.noise_sigma_grey = -1;
  EXPECT_THROW(Renderer(w, default_rig(w), bad), core::Error);
  core::StereoRig tiny = default_rig(w);
  tiny.cameras[1].width = 4;
  EXPECT_THROW(Renderer(w, tiny, clean_params()), core::Error);
  EXPECT_THROW(default_rig(w, 5000, 256), core::Error);
}

}  // namespace
}  // namespace trackgrasp::render

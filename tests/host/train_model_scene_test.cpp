// The host's own bias-calibration scene (host/train_model_scene.hpp).
#include "trackgrasp/host/train_model_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bench/alloc_counter.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/triangulation.hpp"

namespace trackgrasp::host {
namespace {

using core::Vec3;

const Vec3 kTrackCentre(0.58, 0.0, 0.01);

/// Two cameras 1.17 m in front of the track's centre, 0.94 m up, 1 m apart (the default rig's
/// geometry), 256 x 256, and the render mode's PIPE program (I0−I2, 5x5, K 32, T 8, floor 3).
TrainModelSceneParams scene_params() {
  TrainModelSceneParams p;
  for (int i = 0; i < 2; ++i) {
    core::PinholeCamera& cam = p.rig.cameras[static_cast<std::size_t>(i)];
    cam.fx = cam.fy = 300.0;
    const Vec3 eye = kTrackCentre + Vec3(1.17, (i == 0 ? -0.5 : 0.5), 0.94);
    cam.X_WC = core::look_at(eye, kTrackCentre);
  }
  p.pipe.temporal_pair = pipe_emu::TemporalPair::kI0I2;
  p.pipe.smooth_kernel = pipe_emu::SmoothKernel::kBinomial5x5;
  p.pipe.lut_gain = 32;
  p.pipe.threshold = 8;
  p.pipe.it_floor = 3;
  return p;
}

struct Drive {
  std::vector<Vec3> error;  // triangulated point − the box's centre at the measurement's tick
  int readouts = 0;
  Vec3 mean = Vec3::Zero();
  double spread_m = 0.0;  // the largest distance of an error from the mean
};

/// The box driven across the cameras' view (along W y, through the track's centre) at
/// `speed` m/s for `cycles` vision cycles.
Drive drive(TrainModelScene& scene, const TrainModelSceneParams& p, double speed, int cycles) {
  const double heading = 0.5 * M_PI;
  const Vec3 start = kTrackCentre - Vec3(0.0, 0.5 * speed * cycles / 60.0, 0.0);
  const auto centre_at = [&](core::Ticks t) {
    return Vec3(start + Vec3(0.0, speed * core::ticks_to_seconds(t), 0.0));
  };
  Drive d;
  for (int k = 0; k < cycles; ++k) {
    const core::Ticks t = k * core::kTicksPerCycle;
    const auto r = scene.cycle(t, centre_at(t), heading, TrainPrediction{});
    if (!r) continue;
    ++d.readouts;
    const tracking::Triangulation tri =
        tracking::triangulate(p.rig, r->uv[0], r->uv[1], tracking::TriangulationMethod::kMidpoint);
    if (!tri.ok()) continue;
    d.error.push_back(tri.p_W - (centre_at(r->measurement_tick) + Vec3(0, 0, 0.5 * p.height_m)));
  }
  for (const Vec3& e : d.error) d.mean += e / static_cast<double>(d.error.size());
  for (const Vec3& e : d.error) d.spread_m = std::max(d.spread_m, (e - d.mean).norm());
  return d;
}

TEST(TrainModelScene, AMovingBoxTriangulatesNearItsCentreWithASteadyBias) {
  // At 20 cm/s every readout after the PIPE's latency has both centroids; the box's point
  // lies within a train's size of its centre (each camera sees the end and the side facing
  // it: the centroids move apart, and the point away from the cameras and down) and steady
  // from one readout to the next — a bias the map can hold, not noise.
  const TrainModelSceneParams p = scene_params();
  TrainModelScene scene(p);
  const Drive d = drive(scene, p, 0.2, 240);
  EXPECT_EQ(d.readouts, 240 - 15);
  ASSERT_EQ(d.error.size(), 225u);
  EXPECT_LT(d.mean.norm(), 0.03) << d.mean.transpose();
  EXPECT_LT(d.mean.x(), 0.0) << "away from the cameras (they look from +x)";
  EXPECT_LT(d.spread_m, 0.02);
}

TEST(TrainModelScene, SurfaceDetailPullsTheCentroidTowardsTheBoxsMiddle) {
  // Plain faces give motion energy only along the outline and the face edges; the detail
  // spreads it over the visible surface, and the point comes nearer the centre.
  TrainModelSceneParams plain = scene_params(), detailed = scene_params();
  plain.texture_cell_m = 0.0;
  TrainModelScene a(plain), b(detailed);
  const Drive d_plain = drive(a, plain, 0.2, 240), d_detailed = drive(b, detailed, 0.2, 240);
  ASSERT_EQ(d_plain.error.size(), 225u);
  ASSERT_EQ(d_detailed.error.size(), 225u);
  EXPECT_LT(d_detailed.mean.norm(), 0.8 * d_plain.mean.norm());
}

TEST(TrainModelScene, IsDeterministicAndACycleAllocatesNothing) {
  const TrainModelSceneParams p = scene_params();
  TrainModelScene a(p), b(p);
  const Drive first = drive(a, p, 0.2, 60);
  const auto before = bench::operator_new_calls();
  for (int k = 0; k < 60; ++k)
    b.cycle(k * core::kTicksPerCycle, kTrackCentre + Vec3(0, 0.003 * k, 0), 0.5 * M_PI, {});
  EXPECT_EQ(bench::operator_new_calls() - before, 0);
  TrainModelScene c(p);
  const Drive again = drive(c, p, 0.2, 60);
  ASSERT_EQ(again.error.size(), first.error.size());
  for (std::size_t i = 0; i < first.error.size(); ++i) EXPECT_EQ(again.error[i], first.error[i]);
}

TEST(TrainModelScene, BadParametersNameTheirField) {
  const auto field = [](TrainModelSceneParams p) {
    try {
      TrainModelScene s(p);
    } catch (const core::Error& e) {
      return e.field();
    }
    return std::string("none");
  };
  TrainModelSceneParams p = scene_params();
  p.width_m = 0.0;
  EXPECT_EQ(field(p), "bias_model.length_m");
  p = scene_params();
  p.texture_cell_m = -1.0;
  EXPECT_EQ(field(p), "bias_model.texture_cell_m");
  p = scene_params();
  p.samples_per_axis = 0;
  EXPECT_EQ(field(p), "bias_model.samples_per_axis");
  p = scene_params();
  p.rig.cameras[1].width = 128;
  EXPECT_EQ(field(p), "bias_model.rig");
}

}  // namespace
}  // namespace trackgrasp::host

// The host (host/host.hpp) on its own inputs only: centroids with capture ticks, encoder angles
// and its parameters. This binary links core, pipe_emu, tracking, control and host — not world
// or render (tests/CMakeLists.txt checks the host target's link closure at configure time).
#include "trackgrasp/host/host.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::host {
namespace {

using core::Ticks;
using core::Vec2;
using core::Vec3;

constexpr double kTrainHeightM = 0.06;

/// Two cameras 1.2 m apart looking at the table's middle from 1.5 m up.
core::StereoRig test_rig() {
  core::StereoRig rig;
  for (int i = 0; i < 2; ++i) {
    core::PinholeCamera& c = rig.cameras[static_cast<std::size_t>(i)];
    c.width = 512;
    c.height = 480;
    c.fx = c.fy = 600.0;
    c.cx = 255.5;
    c.cy = 239.5;
    c.X_WC = core::look_at(Vec3(0.9 + (i == 0 ? -0.6 : 0.6), -1.2, 1.5), Vec3(0.9, 0.0, 0.0));
  }
  return rig;
}

HostParams test_params() {
  HostParams p;
  p.rig = test_rig();
  p.train_height_m = kTrainHeightM;
  p.filter = "abg";
  p.warmup_measurements = 30;
  p.host_horizon_s = 0.35;
  return p;
}

/// The train's rail-top point at tick t: 0.2 m/s along x from (0.7, 0, 0).
Vec3 train_at(Ticks t) { return Vec3(0.7 + 0.2 * core::ticks_to_seconds(t), 0.0, 0.0); }

CentroidReadout readout_of(const core::StereoRig& rig, const Vec3& rail_top, Ticks capture) {
  CentroidReadout r;
  r.capture_tick = capture;
  for (std::size_t i = 0; i < 2; ++i) {
    Vec2 uv;
    if (rig.cameras[i].project(rail_top + Vec3(0, 0, 0.5 * kTrainHeightM), uv, true)) r.uv[i] = uv;
  }
  return r;
}

/// The arm parked far from the train (its tool ~0.6 m from the PUMA's base).
control::JointVector parked() { return control::kPuma560Qz; }

TEST(Host, SendsThePredictionForCapturePlusHorizonAfterTheWarmUp) {
  const HostParams p = test_params();
  Host host(p);
  const int latency = 15;
  std::uint16_t seq = 0;
  int first_sent = -1;
  for (int n = 0; n < 120; ++n) {
    const Ticks t = n * core::kTicksPerCycle;
    std::optional<CentroidReadout> r;
    if (n >= latency) {
      const Ticks capture = t - latency * core::kTicksPerCycle;
      r = readout_of(p.rig, train_at(capture), capture);
    }
    const auto packet = host.cycle(t, r, parked(), seq);
    EXPECT_EQ(host.last().readout, r.has_value());
    if (!packet) continue;
    if (first_sent < 0) first_sent = n;
    EXPECT_EQ(packet->seq, seq);
    EXPECT_EQ(packet->capture_tick, r->capture_tick);
    const Vec3 truth = train_at(r->capture_tick + core::seconds_to_ticks(p.host_horizon_s));
    EXPECT_NEAR((packet->p_W - truth).norm(), 0.0, 2e-3) << "cycle " << n;
    EXPECT_NEAR(packet->heading_rad, 0.0, 1e-3);
    ++seq;
  }
  // The first packet on the 30th measurement: readouts from cycle 15 on.
  EXPECT_EQ(first_sent, latency + p.warmup_measurements - 1);
  EXPECT_EQ(host.counters().gated, 0u);
}

TEST(Host, TheSearchWindowFollowsTheFilterAndIsDroppedWhenTheTrainIsLost) {
  const HostParams p = test_params();
  Host host(p);
  EXPECT_FALSE(host.search_window(0));
  Ticks t = 0;
  for (int n = 0; n < 20; ++n, t += core::kTicksPerCycle)
    host.cycle(t, readout_of(p.rig, train_at(t), t), parked(), 0);
  const std::optional<TrainPrediction> w = host.search_window(t);
  ASSERT_TRUE(w);
  // The window is the train's centre (rail top + half its height) predicted for t.
  EXPECT_NEAR((w->p_W - (train_at(t) + Vec3(0, 0, 0.5 * kTrainHeightM))).norm(), 0.0, 2e-3);
  // Ten cycles without a centroid: lost, the whole image again.
  for (int n = 0; n < 10; ++n, t += core::kTicksPerCycle) {
    CentroidReadout none;
    none.capture_tick = t;
    host.cycle(t, none, parked(), 0);
  }
  EXPECT_FALSE(host.search_window(t));
}

TEST(Host, TheEpipolarGateRefusesAPairThatSeesTwoPoints) {
  const HostParams p = test_params();
  Host host(p);
  CentroidReadout r = readout_of(p.rig, train_at(0), 0);
  const Vec2 seen = r.uv[1].value_or(Vec2::Zero());
  r.uv[1] = Vec2(seen + Vec2(0, 40));  // camera 1's centroid on something else
  host.cycle(0, r, parked(), 0);
  EXPECT_FALSE(host.last().measurement_W);
  EXPECT_EQ(host.last().dropped, "ray_gap");
  EXPECT_GT(host.last().ray_gap_m, p.ray_gap_max_m);
  EXPECT_EQ(host.counters().ray_gap_rejected, 1u);
}

TEST(Host, AMeasurementSlidesAlongItsLineOfSightToTheKnownHeight) {
  // A centroid pair that both see the train 3 cm too far along the cameras' line of sight (the
  // depth error of a stereo point): with the whole height error taken along the line of sight
  // (height_error_along_sight 1) the host slides the point back along it to the train's known
  // centre height, and finds the rail top; with the height alone replaced (0) it keeps the
  // horizontal error.
  HostParams p = test_params();
  p.altitude_from_track = true;
  const Vec3 rail = train_at(0);
  const Vec3 centre = rail + Vec3(0, 0, 0.5 * kTrainHeightM);
  const Vec3 eye =
      0.5 * (p.rig.cameras[0].X_WC.translation() + p.rig.cameras[1].X_WC.translation());
  const Vec3 seen = centre + 0.03 * (centre - eye).normalized();
  const CentroidReadout r = readout_of(p.rig, seen - Vec3(0, 0, 0.5 * kTrainHeightM), 0);
  Host height_only(p);
  height_only.cycle(0, r, parked(), 0);
  ASSERT_TRUE(height_only.last().measurement_W);
  EXPECT_GT((*height_only.last().measurement_W - rail).head<2>().norm(), 0.015);
  p.height_error_along_sight = 1.0;
  Host along_ray(p);
  along_ray.cycle(0, r, parked(), 0);
  ASSERT_TRUE(along_ray.last().measurement_W);
  EXPECT_LT((*along_ray.last().measurement_W - rail).norm(), 1e-6)
      << along_ray.last().measurement_W->transpose();
  // A point higher than the train's own top is not the train's centroid alone (the arm moving
  // above it): it keeps its horizontal place.
  const Vec3 above = centre + Vec3(0, 0, 0.04) + 0.01 * (centre - eye).normalized();
  const CentroidReadout r_above = readout_of(p.rig, above - Vec3(0, 0, 0.5 * kTrainHeightM), 0);
  Host high(p);
  high.cycle(0, r_above, parked(), 0);
  ASSERT_TRUE(high.last().measurement_W);
  EXPECT_LT((high.last().measurement_W->head<2>() - above.head<2>()).norm(), 1e-6);
}

TEST(Host, TheValidationGateDropsAnOutlierOnceTheFilterIsWarm) {
  const HostParams p = test_params();
  Host host(p);
  Ticks t = 0;
  for (int n = 0; n < 40; ++n, t += core::kTicksPerCycle)
    host.cycle(t, readout_of(p.rig, train_at(t), t), parked(), 0);
  host.cycle(t, readout_of(p.rig, train_at(t) + Vec3(0, 0.2, 0), t), parked(), 0);
  EXPECT_EQ(host.last().dropped, "gate");
  EXPECT_FALSE(host.last().measurement_W);
  EXPECT_EQ(host.counters().gated, 1u);
}

TEST(Host, ThePacketsNeverGoBelowTheTableTop) {
  HostParams p = test_params();
  p.table.centre_W.z() = 0.05;  // the table top above the train's rail top
  p.hold_altitude = false;
  Host host(p);
  std::uint64_t sent = 0;
  for (int n = 0; n < 60; ++n) {
    const Ticks t = n * core::kTicksPerCycle;
    if (const auto packet = host.cycle(t, readout_of(p.rig, train_at(t), t), parked(), 0)) {
      EXPECT_GE(packet->p_W.z(), 0.05);
      ++sent;
    }
  }
  EXPECT_GT(sent, 0u);
  EXPECT_EQ(host.counters().packets_below_table, sent);
}

TEST(Host, BiasSynthesisNeedsASyntheticScene) {
  HostParams p = test_params();
  p.bias_synthesis = true;
  EXPECT_THROW(Host{p}, core::Error);
  p.bias_synthesis = false;
  p.filter = "no-such-filter";
  EXPECT_THROW(Host{p}, core::Error);
}

}  // namespace
}  // namespace trackgrasp::host

// The host of the loop (vision_host.hpp).
#include "vision_host.hpp"

#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/tracking/triangulation.hpp"

namespace trackgrasp::sim::detail {

using core::Ticks;
using core::Vec3;

namespace {
// The host sends nothing until its filter has this many measurements: a filter's first
// predictions 0.35 s ahead come from a two-point velocity and put the set point metres off
// (measured: 0.3 m under the table at t = 0.3 s).
constexpr int kHostWarmupMeasurements = 30;
}  // namespace

VisionHost::VisionHost(const ArmRunConfig& c, const world::OvalTrack&)
    : c_(c),
      rig_(c.rig ? *c.rig : render::default_rig(c.world)),
      filter_(tracking::make_filter(c.filter, c.filter_params)),
      delay_(static_cast<std::size_t>(c.latency_cycles) + 1),
      rng_(c.seed ^ 0x9e3779b97f4a7c15ULL) {}

bool VisionHost::occluded(Ticks capture, int camera) const {
  for (const Dropout& d : c_.dropouts) {
    if (d.camera >= 0 && d.camera != camera) continue;
    const Ticks a = core::seconds_to_ticks(d.start_s);
    if (capture >= a && capture < a + core::seconds_to_ticks(d.duration_s)) return true;
  }
  return false;
}

std::optional<CentroidPair> VisionHost::model_centroids(Ticks t, const world::WorldState& now) {
  CentroidPair cap;
  cap.capture_tick = t;
  const Vec3 centre = now.train.X_WTrain * Vec3(0, 0, 0.5 * c_.world.train.height_m);
  std::normal_distribution<double> n(0.0, c_.pixel_noise_px);
  for (int i = 0; i < 2; ++i) {
    const core::PinholeCamera& cam = rig_.cameras[static_cast<std::size_t>(i)];
    core::Vec2 uv;
    if (cam.project(centre, uv, true)) {
      // Two statements, not Vec2(n(rng_), n(rng_)): the order in which function arguments are
      // evaluated is unspecified (GCC right to left, clang left to right), so one seed gave
      // two runs. The order kept is GCC's (v first), so existing results stay bit for bit.
      const double dv = n(rng_);
      const double du = n(rng_);
      uv += core::Vec2(du, dv);
      if (uv.x() >= 0 && uv.y() >= 0 && uv.x() < cam.width && uv.y() < cam.height)
        cap.uv[static_cast<std::size_t>(i)] = uv;
    }
  }
  delay_[static_cast<std::size_t>(count_ % delay_.size())] = cap;
  ++count_;
  if (count_ < delay_.size()) return std::nullopt;  // the first result is still in the pipe
  return delay_[static_cast<std::size_t>(count_ % delay_.size())];
}

std::optional<control::SetpointPacket> VisionHost::cycle(Ticks t, const world::WorldState& now,
                                                         std::uint16_t seq) {
  log_ = HostCycleLog{};
  std::optional<CentroidPair> pair = model_centroids(t, now);
  if (!pair) return std::nullopt;
  for (int i = 0; i < 2; ++i)
    if (occluded(pair->capture_tick, i)) pair->uv[static_cast<std::size_t>(i)].reset();
  log_.readout = true;
  log_.capture_tick = pair->capture_tick;
  log_.uv = pair->uv;
  std::optional<Vec3> m;
  if (pair->uv[0] && pair->uv[1]) {
    const tracking::Triangulation tri = tracking::triangulate(
        rig_, *pair->uv[0], *pair->uv[1], tracking::TriangulationMethod::kMidpoint);
    // The centroid sits at the train's centre; the schema wants the rail top under it.
    if (tri.ok()) m = tri.p_W - Vec3(0, 0, 0.5 * c_.world.train.height_m);
  }
  filter_->update(pair->capture_tick, m);
  log_.measurement_W = m;
  if (m) ++measurements_;
  const tracking::FilterOutput est = filter_->predict(pair->capture_tick);
  if (est.initialised) {
    log_.estimate_valid = true;
    log_.estimate_p_W = est.p_W;
    log_.estimate_v_W = est.v_W;
  }
  if (measurements_ < kHostWarmupMeasurements) return std::nullopt;
  const tracking::FilterOutput out = filter_->predict(
      pair->capture_tick + core::seconds_to_ticks(c_.control.trajectory.host_horizon_s));
  if (!out.initialised) return std::nullopt;
  control::SetpointPacket p;
  p.seq = seq;
  p.capture_tick = pair->capture_tick;
  p.p_W = out.p_W;
  p.v_W = out.v_W;
  p.heading_rad = out.heading_rad;
  p.curvature_1pm = out.curvature_1pm;
  log_.sent = true;
  log_.predicted_W = out.p_W;
  return p;
}

}  // namespace trackgrasp::sim::detail

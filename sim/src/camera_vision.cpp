// The simulator's cameras and PIPE (camera_vision.hpp).
#include "camera_vision.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace trackgrasp::sim::detail {

using core::Ticks;
using core::Vec3;

CameraVision::CameraVision(const ArmRunConfig& c, const core::StereoRig& rig,
                           const core::StereoRig& host_rig)
    : c_(c),
      rig_(rig),
      latency_(static_cast<std::size_t>(c.latency_cycles)),
      window_ring_(static_cast<std::size_t>(c.latency_cycles) + 64),
      rng_(c.seed ^ 0x9e3779b97f4a7c15ULL),
      fault_rng_(c.seed ^ 0xd1b54a32d192ed03ULL) {
  if (c.vision == HostVision::kRender) {
    source_ = std::make_unique<RenderCentroidSource>(c.world, rig_, c.render, c.render_vision);
    source_->set_window_rig(host_rig);
    // What a video, a window, the snapshots or a recording show is the whole frame.
    if (!c.video_path.empty() || c.view || !c.snapshot_dir.empty() || !c.record_path.empty())
      source_->set_whole_frames(true);
    if (!c.dump_dir.empty())
      source_->set_stage_dump(c.dump_dir, c.dump_first_cycle, c.dump_last_cycle);
  }
}

std::optional<host::CentroidReadout> CameraVision::cycle(
    Ticks t, const world::WorldState& now, const std::optional<TrainPrediction>& window) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t cycle_no = t / core::kTicksPerCycle;
  window_ring_[static_cast<std::size_t>(cycle_no % std::ssize(window_ring_))] = window;
  std::optional<host::CentroidReadout> r =
      source_ ? rendered_centroids(t, now, window) : model_centroids(t, now);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r) return std::nullopt;
  inject_faults(*r);
  for (int i = 0; i < 2; ++i)
    if (occluded(r->capture_tick, i)) r->uv[static_cast<std::size_t>(i)].reset();
  return r;
}

std::optional<host::CentroidReadout> CameraVision::rendered_centroids(
    Ticks t, const world::WorldState& now, const std::optional<TrainPrediction>& window) {
  const std::optional<StereoCentroids> sc = source_->cycle(t, now, window);
  if (!sc) return std::nullopt;
  // Time-stamped at the mean capture time of the two frames the PIPE differenced.
  return host::CentroidReadout{sc->measurement_tick, sc->uv};
}

std::optional<host::CentroidReadout> CameraVision::model_centroids(Ticks t,
                                                                   const world::WorldState& now) {
  host::CentroidReadout cap;
  cap.capture_tick = t;
  const Vec3 centre = now.train.X_WTrain * Vec3(0, 0, 0.5 * c_.world.train.height_m);
  std::normal_distribution<double> n(0.0, c_.pixel_noise_px);
  for (int i = 0; i < 2; ++i) {
    const core::PinholeCamera& cam = rig_.cameras[static_cast<std::size_t>(i)];
    core::Vec2 uv;
    if (cam.project(centre, uv, true)) {
      // Two statements, not Vec2(n(rng_), n(rng_)): the order in which function arguments are
      // evaluated is unspecified (GCC right to left, clang left to right), and one seed must
      // give one run with every compiler (the order kept: v first).
      const double dv = n(rng_);
      const double du = n(rng_);
      uv += core::Vec2(du, dv);
      if (uv.x() >= 0 && uv.y() >= 0 && uv.x() < cam.width && uv.y() < cam.height)
        cap.uv[static_cast<std::size_t>(i)] = uv;
    }
  }
  return latency_.push(cap);  // nullopt while the first result is still in the pipe
}

void CameraVision::inject_faults(host::CentroidReadout& r) {
  const FaultParams& f = c_.faults;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (f.frame_drop_probability > 0.0 && u(fault_rng_) < f.frame_drop_probability) {
    r.uv = {};
    ++frames_dropped_;
    return;
  }
  if (f.distractor_weight > 0.0 && f.distractor.contains(r.capture_tick)) mix_distractor(r);
  if (f.outlier_probability > 0.0)
    for (int i = 0; i < 2; ++i) {
      auto& uv = r.uv[static_cast<std::size_t>(i)];
      if (uv && u(fault_rng_) < f.outlier_probability) {
        const core::PinholeCamera& cam = rig_.cameras[static_cast<std::size_t>(i)];
        *uv = core::Vec2(u(fault_rng_) * (cam.width - 1), u(fault_rng_) * (cam.height - 1));
        ++outliers_;
      }
    }
}

void CameraVision::mix_distractor(host::CentroidReadout& r) {
  const FaultParams& f = c_.faults;
  const double s = core::ticks_to_seconds(r.capture_tick) * f.distractor_speed_mps;
  const double a = s / f.distractor_radius_m;
  const Vec3 p =
      f.distractor_centre_W + f.distractor_radius_m * Vec3(std::cos(a), std::sin(a), 0.0);
  // Its motion energy reaches the histogram only through the search window the host gave the
  // PIPE for that frame: within window_radius_m of the segment centre ± window_half_length_m
  // along the heading.
  const std::int64_t cycle = r.capture_tick / core::kTicksPerCycle;
  const std::optional<TrainPrediction>& w =
      window_ring_[static_cast<std::size_t>(cycle % std::ssize(window_ring_))];
  const RenderVisionParams& rv = c_.render_vision;
  bool inside = true;
  if (w && rv.window_radius_m > 0.0) {
    const Vec3 axis(std::cos(w->heading_rad), std::sin(w->heading_rad), 0.0);
    const double along =
        std::clamp((p - w->p_W).dot(axis), -rv.window_half_length_m, rv.window_half_length_m);
    inside = (p - (w->p_W + along * axis)).norm() <= rv.window_radius_m;
  }
  if (!inside) return;
  ++distractor_cycles_;
  for (int i = 0; i < 2; ++i) {
    auto& uv = r.uv[static_cast<std::size_t>(i)];
    core::Vec2 d;
    if (uv && rig_.cameras[static_cast<std::size_t>(i)].project(p, d, true))
      *uv = (1.0 - f.distractor_weight) * *uv + f.distractor_weight * d;
  }
}

bool CameraVision::occluded(Ticks capture, int camera) const {
  for (const Dropout& d : c_.dropouts) {
    if (d.camera >= 0 && d.camera != camera) continue;
    const Ticks a = core::seconds_to_ticks(d.start_s);
    if (capture >= a && capture < a + core::seconds_to_ticks(d.duration_s)) return true;
  }
  return false;
}

}  // namespace trackgrasp::sim::detail

// The host computer (host.hpp): triangulate → gate → filter → packet.
#include "trackgrasp/host/host.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/triangulation.hpp"

namespace trackgrasp::host {

using core::Ticks;
using core::Vec3;

namespace {
// The host sends nothing until its filter has HostParams::warmup_measurements: a filter's
// first predictions 0.35 s ahead come from a two-point velocity and put the set point metres
// off. The search window follows the filter once it has this many measurements, and is dropped
// (the whole image again: re-acquisition) after this many cycles without a readout.
constexpr int kWindowAfterMeasurements = 10;
constexpr int kLostCycles = 10;
constexpr int kMaxGatedInARow = 30;  // 0.5 s of measurements off the track: lost
// The gate works from this many measurements on (a young filter's prediction is rough, but an
// outlier among the first measurements spoils its start).
constexpr int kGateAfterMeasurements = 10;
constexpr double kStillM = 0.5e-3;  // tool travel over a measurement's 2 cycles: the arm still
}  // namespace

Host::Host(const HostParams& p, SyntheticScene* scene)
    : p_(p),
      eq_(control::TransformEquation::with_gripper(p.X_WS, p.gripper_length_m)),
      scene_(scene),
      filter_(tracking::make_filter(p.filter, p.filter_params)),
      tool_ring_(static_cast<std::size_t>(p.latency_cycles) + 64, Vec3::Zero()) {
  if (p.bias_synthesis) {
    if (!scene) throw core::Error("host", "bias_synthesis", "a synthetic scene to calibrate in");
    synth_puts_.reserve(kMaxCalibrationCycles);
    synth_headings_.reserve(kMaxCalibrationCycles);
    next_calibration_m_ = p.bias_calibrate_after_m;
    bias_map_ = std::make_unique<BiasMap>(p.table, p.bias_cell_m);
  }
}

Host::~Host() = default;

Vec3 Host::centre_over_rail(const Vec3& rail_top_W) const {
  return rail_top_W + Vec3(0, 0, 0.5 * p_.train_height_m);
}

Vec3 Host::rail_under_centre(const Vec3& centre_W) const {
  return centre_W - Vec3(0, 0, 0.5 * p_.train_height_m);
}

Vec3 Host::slid_to_centre_height(const Vec3& p_W) const {
  if (!p_.altitude_from_track || p_.height_error_along_sight <= 0.0) return p_W;
  const Vec3 eye =
      0.5 * (p_.rig.cameras[0].X_WC.translation() + p_.rig.cameras[1].X_WC.translation());
  const Vec3 sight = p_W - eye;
  // A line of sight within ~6° of the table's plane would slide the point far: keep it.
  if (!(std::abs(sight.z()) > 0.1 * sight.norm())) return p_W;
  const double centre_z = centre_over_rail(Vec3(0, 0, p_.rail_top_z_m)).z();
  // A point outside the train's own height is not the train's centroid alone (the arm's
  // motion above it, say): its height says nothing of its depth error.
  if (!(std::abs(p_W.z() - centre_z) <= 0.5 * p_.train_height_m)) return p_W;
  Vec3 slid = p_W - sight * (p_.height_error_along_sight * (p_W.z() - centre_z) / sight.z());
  slid.z() = centre_z;  // the rest of the height error: a vertical one
  return slid;
}

Host::RailTopPoint Host::rail_top_point(const core::Vec2& uv0, const core::Vec2& uv1) const {
  RailTopPoint r;
  const tracking::Triangulation tri =
      tracking::triangulate(p_.rig, uv0, uv1, tracking::TriangulationMethod::kMidpoint);
  if (!tri.ok()) return r;
  r.ray_gap_m = tri.ray_gap_m;
  r.gap_rejected = p_.ray_gap_max_m > 0.0 && tri.ray_gap_m > p_.ray_gap_max_m;
  // The centroid sits at the train's centre; the schema wants the rail top under it.
  if (!r.gap_rejected) r.p_W = rail_under_centre(slid_to_centre_height(tri.p_W));
  return r;
}

std::optional<TrainPrediction> Host::search_window(Ticks t) const {
  if (measurements_ < kWindowAfterMeasurements || cycles_without_readout_ >= kLostCycles)
    return std::nullopt;
  const tracking::FilterOutput p = filter_->predict(t);
  if (!p.initialised) return std::nullopt;
  return TrainPrediction{centre_over_rail(p.p_W), p.heading_rad};
}

std::optional<Vec3> Host::measure(const CentroidReadout& r, const tracking::FilterOutput& prior) {
  if (!r.uv[0] || !r.uv[1]) return std::nullopt;
  const RailTopPoint pt = rail_top_point(*r.uv[0], *r.uv[1]);
  log_.ray_gap_m = pt.ray_gap_m;
  if (pt.gap_rejected) {
    ++n_.ray_gap_rejected;
    log_.dropped = "ray_gap";
  }
  std::optional<Vec3> m = pt.p_W;
  // The calibrated error of a point measured there (none before the calibration).
  if (m && calibrated_ && prior.initialised)
    if (const std::optional<Vec3> b = bias_map_->at(prior.p_W)) {
      *m -= *b;
      log_.bias_valid = true;
      log_.bias_W = *b;
      ++n_.bias_corrected;
    }
  return m;
}

bool Host::arm_near_train(const CentroidReadout& r, std::int64_t cycle_no,
                          const tracking::FilterOutput& prior) const {
  // The tool over the measurement's frames (I0 at capture_tick − 1 cycle .. I2 at + 1 cycle
  // of the measurement tick); none before the ring holds them. While the tool moves within
  // arm_coast_m (horizontally) of the filter's train in any of those frames, the arm is in the
  // train's image — its motion energy, its shadow, the gripper hiding the train — and the
  // measurement is not trusted: the filter coasts on what it has learned. A still arm makes
  // no motion energy: parked beside the track it leaves the measurements alone.
  const std::int64_t k = r.capture_tick / core::kTicksPerCycle;
  const std::int64_t n = std::ssize(tool_ring_);
  const bool tool_known = k - 1 >= 0 && cycle_no - (k - 1) < n && k + 1 <= cycle_no;
  const auto tool_at = [&](std::int64_t cycle) -> const Vec3& {
    return tool_ring_[static_cast<std::size_t>(cycle % n)];
  };
  if (!(tool_known && p_.arm_coast_m > 0.0 && measurements_ >= p_.warmup_measurements &&
        (tool_at(k + 1) - tool_at(k - 1)).norm() > kStillM && prior.initialised))
    return false;
  double nearest = std::numeric_limits<double>::infinity();
  for (std::int64_t j = k - 1; j <= k + 1; ++j)
    nearest = std::min(nearest, (tool_at(j) - prior.p_W).head<2>().norm());
  return nearest < p_.arm_coast_m;
}

void Host::gate(std::optional<Vec3>& m, const tracking::FilterOutput& prior) {
  // Once the filter is warm, a measurement farther than gate_m from its prediction for the
  // capture instant is an outlier (spurious motion, the arm) and is not given to the filter;
  // after kMaxGatedInARow of them the track is deemed lost: the filter restarts from the
  // measurements (re-acquisition; `best` keeps its learned path).
  if (!(m && p_.gate_m > 0.0 && measurements_ >= kGateAfterMeasurements)) return;
  if (!(prior.initialised && (*m - prior.p_W).head<2>().norm() > p_.gate_m)) {
    gated_in_a_row_ = 0;
    return;
  }
  ++n_.gated;
  if (++gated_in_a_row_ < kMaxGatedInARow) {
    m.reset();
    log_.dropped = "gate";
    return;
  }
  filter_->reacquire();
  measurements_ = 0;
  ++n_.reacquisitions;
  gated_in_a_row_ = 0;
}

std::optional<control::SetpointPacket> Host::cycle(Ticks t,
                                                   const std::optional<CentroidReadout>& readout,
                                                   const control::JointVector& q_encoders,
                                                   std::uint16_t seq) {
  log_ = HostCycleLog{};
  const std::int64_t cycle_no = t / core::kTicksPerCycle;
  tool_ring_[static_cast<std::size_t>(cycle_no % std::ssize(tool_ring_))] =
      eq_.X_WT(control::puma560_fk(q_encoders)).translation();
  if (!readout) return std::nullopt;
  const CentroidReadout& r = *readout;
  log_.readout = true;
  log_.capture_tick = r.capture_tick;
  log_.uv = r.uv;
  // The filter's prediction for the capture instant, before this measurement: the bias map's
  // place and the gates test the measurement against it (predict has no side effect).
  const tracking::FilterOutput prior = filter_->predict(r.capture_tick);
  std::optional<Vec3> m = measure(r, prior);
  bool arm_coasted = false;
  if (m && arm_near_train(r, cycle_no, prior)) {
    m.reset();
    arm_coasted = true;
    ++n_.arm_coasted;
    log_.dropped = "arm";
  }
  gate(m, prior);
  // A measurement dropped for the arm is not a lost train: the window stays.
  cycles_without_readout_ = m || arm_coasted ? 0 : cycles_without_readout_ + 1;
  // With altitude_from_track the filter tracks in the track's plane: its height is the train's
  // centre over the rail top, known from the setup, not the triangulated one, whose noise a
  // path-learning filter would learn as vertical jitter.
  std::optional<Vec3> m_filter = m;
  if (m_filter && p_.altitude_from_track) m_filter->z() = p_.rail_top_z_m;
  filter_->update(r.capture_tick, m_filter);
  log_.measurement_W = m;
  if (m) ++measurements_;
  const tracking::FilterOutput est = filter_->predict(r.capture_tick);
  if (est.initialised) {
    log_.estimate_valid = true;
    log_.estimate_p_W = est.p_W;
    log_.estimate_v_W = est.v_W;
  }
  maybe_calibrate(t, m.has_value(), est);
  if (measurements_ < p_.warmup_measurements) return std::nullopt;
  return packet(r, est, seq);
}

std::optional<control::SetpointPacket> Host::packet(const CentroidReadout& r,
                                                    const tracking::FilterOutput& est,
                                                    std::uint16_t seq) {
  const tracking::FilterOutput out =
      filter_->predict(r.capture_tick + core::seconds_to_ticks(p_.host_horizon_s));
  if (!out.initialised) return std::nullopt;
  control::SetpointPacket p;
  p.seq = seq;
  p.capture_tick = r.capture_tick;
  p.p_W = out.p_W;
  p.v_W = out.v_W;
  if (p_.hold_altitude && est.initialised) {
    // The train runs on the table: its height does not change, so the packet carries the
    // filtered height at capture (or the rail top's, altitude_from_track) and no vertical
    // speed — extrapolating a noisy vz over the horizon moves the hover.
    p.p_W.z() = p_.altitude_from_track ? p_.rail_top_z_m : est.p_W.z();
    p.v_W.z() = 0.0;
  }
  // Nothing the host tracks is under the table top: an estimate below it is the filter's
  // error, and the hover would follow it down to the tool floor.
  const double table_top = p_.table.centre_W.z();
  if (p.p_W.z() < table_top) {
    p.p_W.z() = table_top;
    p.v_W.z() = std::max(0.0, p.v_W.z());
    ++n_.packets_below_table;
  }
  p.heading_rad = out.heading_rad;
  p.curvature_1pm = out.curvature_1pm;
  log_.sent = true;
  log_.predicted_W = p.p_W;
  log_.predicted_heading_rad = p.heading_rad;
  return p;
}

}  // namespace trackgrasp::host

#pragma once
// The trajectories `trackgrasp filter-eval` scores the tracking filters on (issue 4): a train
// on a path sampled from world/'s Track, measured at the 60 Hz vision rate with noise that has
// the shape of the real system's (along and across the track, correlated in time).
//
//     const EvalTrack track;                               // straights 0.5 m, radius 0.3 m, ...
//     const EvalTrack any(world::load_track_params(file)); // or any world::Track (DESIGN §11)
//     const EvalRun run = make_eval_run(track, {EvalCaseKind::kSteady, 0.3, 0.005, 1});
//     for (const EvalSample& s : run.samples) filter.update(s.t, s.meas_W);
//     const TruthPoint p = run.truth_at(t);                // the truth at any tick
//
// Geometry (docs/filter_eval.md). The default, EvalTrackParams: the stadium of world::Track
// (straights 0.5 m, half circles of radius 0.3 m, long axis rotated 10° in the table plane),
// its plane then tilted 3° about the horizontal axis through its centre perpendicular to the
// long axis, so that height changes by ±2.9 cm along the track and no filter can treat z as
// constant. From a world::TrackParams (any kind, stadium included): the track as the world
// has it, untilted — the plane is the track's, z = its rail-top height.
//
// An open path (issue 22): the train starts at s = 0 and the run ends when it reaches an end —
// samples are taken only while it is on the path (EvalRun::path_end_t), so a run is at most
// length / speed long whatever the case's duration.
//
// Noise: e_k = ρ e_{k−1} + √(1 − ρ²) σ w_k per component (AR(1), lag-one correlation ρ = 0.15,
// stationary σ), along the true tangent and the in-plane normal; optionally along the plane's
// normal too. The correlation models consecutive PIPE centroids sharing frames of the
// 3-frame temporal buffer.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/ticks.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim {

using core::Vec3;

struct EvalTrackParams {
  double straight_m = 0.5;
  double radius_m = 0.3;
  double yaw_rad = 0.17453292519943295;   // 10°: long axis rotated in the plane
  double tilt_rad = 0.05235987755982989;  // 3°: plane tilted about its short axis
  Vec3 centre_W = Vec3(0.58, 0.0, 0.01);
};

/// Where on the track an error is scored (see zone_between()).
enum class Zone : int { kStraight = 0, kCurve = 1, kTransition = 2 };
std::string_view zone_name(Zone z);

struct TruthPoint {
  Vec3 p_W;                  // on the centre line
  Vec3 tangent_W;            // unit, direction of increasing s
  Vec3 normal_W;             // unit, in the track plane, left of the tangent
  Vec3 up_W;                 // unit, the track plane's normal
  double s_m = 0.0;          // arc length, wrapped into [0, length) (open: clamped to [0, length])
  double travelled_m = 0.0;  // signed distance since t = 0 (not wrapped)
  double speed_mps = 0.0;
};

/// The path the train runs on: the tilted oval, or any world::Track. Immutable; copyable.
class EvalTrack {
 public:
  /// The default: the 3°-tilted stadium. Throws core::Error("filter-eval", "tilt_rad", …).
  explicit EvalTrack(const EvalTrackParams& params = {});
  /// Any track, untilted. Throws core::Error("world.track", field, …) as world::Track does.
  explicit EvalTrack(const world::TrackParams& track);
  double length_m() const { return path_.length_m(); }
  bool closed() const { return path_.closed(); }
  const world::Track& path() const { return path_; }
  /// The point at arc length s (any finite s: wraps on a closed track, clamps on an open one).
  TruthPoint at(double s_m) const;
  /// The zone of a prediction whose object ran from `from_m` to `to_m` (unwrapped travelled
  /// distances, either order): kTransition when a junction (a change of curvature class, see
  /// curvature_class()) lies within [min − kJunctionMarginM, max + kJunctionMarginM], else
  /// kStraight or kCurve by the class at `to_m`. The margin covers the stretch the filters'
  /// memory still remembers behind the object.
  Zone zone_between(double from_m, double to_m) const;
  static constexpr double kJunctionMarginM = 0.05;
  /// |κ| below this counts as straight: over the 0.35 s horizon at 30 cm/s (≈ 0.1 m) such a
  /// path leaves its chord by at most κ·d²/8 ≈ 0.13 mm, far inside the noise. 1/m.
  static constexpr double kStraightCurvature1pm = 0.1;
  /// The curvature classes a junction separates: 0 straight (|κ| < kStraightCurvature1pm),
  /// +1 turning left, −1 turning right. (A bend that keeps its sign but changes its radius is
  /// one class: no junction.)
  static int curvature_class(double curvature_1pm);
  /// Where the class changes, arc lengths in [0, length]: the stadium's four straight/curve
  /// joints exactly; for a world::TrackParams found on a grid of ≤ 1 mm (a class that lasts
  /// less than a step can be missed) and bisected to 1e-9 m.
  const std::vector<double>& junctions_m() const { return junctions_m_; }

 private:
  world::Track path_;
  Vec3 centre_W_ = Vec3::Zero();                // the tilt's pivot
  core::Mat3 R_tilt_ = core::Mat3::Identity();  // about centre_W_; identity for any world track
  std::vector<double> junctions_m_;
};

enum class EvalCaseKind : int {
  kSteady = 0,    // constant speed
  kReversal = 1,  // constant speed, then at half time a 1 s ramp to the opposite speed
  kDropout = 2,   // constant speed; 5% of measurements lost at random, and a 0.5 s gap every 10 s
};
std::string_view case_name(EvalCaseKind k);
/// kSteady for "steady", ...; throws core::Error(source, field, ...) for anything else.
EvalCaseKind parse_case_name(std::string_view name, const std::string& source,
                             const std::string& field);

struct EvalCase {
  EvalCaseKind kind = EvalCaseKind::kSteady;
  double speed_mps = 0.2;
  double sigma_m = 0.005;  // per component (tangential, normal; and plane normal if z_noise)
  std::uint64_t seed = 1;
  bool z_noise = false;
  double duration_s = 60.0;
  double correlation = 0.15;  // lag-one correlation of the noise
};

struct EvalSample {
  core::Ticks t = 0;           // capture tick of cycle k
  std::optional<Vec3> meas_W;  // nullopt: no measurement this cycle (dropout)
};

struct EvalRun {
  EvalCase c;
  EvalTrack track;
  world::SpeedProfile speed;
  std::vector<EvalSample> samples;  // one per vision cycle, 0 .. duration (open: .. path_end_t)
  /// An open path: the last sample's tick, the last cycle the train was on the path (the next
  /// would be past an end). No truth after it is scored. Absent on a closed track.
  std::optional<core::Ticks> path_end_t;
  /// The truth at tick t (t may lie beyond the last sample: the profile is held; on an open
  /// path the point then clamps to the end).
  TruthPoint truth_at(core::Ticks t) const;
  /// Whether the truth at t is on the path the run sampled (always on a closed track).
  bool on_path(core::Ticks t) const { return !path_end_t || t <= *path_end_t; }
};

/// Generates the case. Deterministic: the same case gives the same bits.
/// Throws core::Error("filter-eval", field, ...) for a non-positive speed, negative σ,
/// duration or correlation outside [0, 1). An open path stops sampling at the first cycle
/// whose travelled distance leaves [0, length].
EvalRun make_eval_run(const EvalTrack& track, const EvalCase& c);

}  // namespace trackgrasp::sim

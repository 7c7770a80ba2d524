#pragma once
// The trajectories `trackgrasp filter-eval` scores the tracking filters on (issue 4): a train
// on an oval sampled from world/'s Track, measured at the 60 Hz vision rate with noise
// that has the shape of the real system's (along and across the track, correlated in time).
//
//     const EvalTrack track;                               // straights 0.5 m, radius 0.3 m, ...
//     const EvalRun run = make_eval_run(track, {EvalCaseKind::kSteady, 0.3, 0.005, 1});
//     for (const EvalSample& s : run.samples) filter.update(s.t, s.meas_W);
//     const TruthPoint p = run.truth_at(t);                // the truth at any tick
//
// Geometry (docs/filter_eval.md): the stadium of world::Track (straights 0.5 m, half
// circles of radius 0.3 m, long axis rotated 10° in the table plane), its plane then tilted
// 3° about the horizontal axis through its centre perpendicular to the long axis, so that
// height changes by ±2.9 cm along the track and no filter can treat z as constant.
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
  double s_m = 0.0;          // arc length, wrapped into [0, length)
  double travelled_m = 0.0;  // signed distance since t = 0 (not wrapped)
  double speed_mps = 0.0;
};

/// The tilted oval. Immutable; cheap to copy.
class EvalTrack {
 public:
  explicit EvalTrack(const EvalTrackParams& params = {});
  double length_m() const { return oval_.length_m(); }
  /// The point at arc length s (any finite s: wraps).
  TruthPoint at(double s_m) const;
  /// The zone of a prediction whose object ran from `from_m` to `to_m` (unwrapped travelled
  /// distances, either order): kTransition when a straight/curve junction lies within
  /// [min − kJunctionMarginM, max + kJunctionMarginM], else the zone at `to_m`. The margin
  /// covers the stretch the filters' memory still remembers behind the object.
  Zone zone_between(double from_m, double to_m) const;
  static constexpr double kJunctionMarginM = 0.05;
  const EvalTrackParams& params() const { return params_; }

 private:
  EvalTrackParams params_;
  world::Track oval_;
  core::Mat3 R_tilt_;  // about the track centre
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
  std::vector<EvalSample> samples;  // one per vision cycle, 0 .. duration
  /// The truth at tick t (t may lie beyond the last sample: the profile is held).
  TruthPoint truth_at(core::Ticks t) const;
};

/// Generates the case. Deterministic: the same case gives the same bits.
/// Throws core::Error("filter-eval", field, ...) for a non-positive speed, negative σ,
/// duration or correlation outside [0, 1).
EvalRun make_eval_run(const EvalTrack& track, const EvalCase& c);

}  // namespace trackgrasp::sim

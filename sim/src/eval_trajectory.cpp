// The evaluation trajectories of `trackgrasp filter-eval` (eval_trajectory.hpp).
#include "trackgrasp/sim/eval_trajectory.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::sim {
namespace {

world::TrackParams oval_params(const EvalTrackParams& p) {
  world::TrackParams t;
  t.straight_m = p.straight_m;
  t.radius_m = p.radius_m;
  t.centre_W = p.centre_W;
  t.yaw_rad = p.yaw_rad;
  t.long_axis_yaw0_rad = 0.0;  // the long axis at yaw_rad from W x
  return t;
}

}  // namespace

std::string_view zone_name(Zone z) {
  switch (z) {
    case Zone::kStraight:
      return "straight";
    case Zone::kCurve:
      return "curve";
    case Zone::kTransition:
      return "transition";
  }
  return "?";
}

EvalTrack::EvalTrack(const EvalTrackParams& params)
    : path_(oval_params(params)), centre_W_(params.centre_W) {
  if (!std::isfinite(params.tilt_rad) || std::abs(params.tilt_rad) > 0.5) {
    throw core::Error("filter-eval", "tilt_rad", "a finite tilt within ±0.5 rad");
  }
  // Horizontal axis perpendicular to the long axis: tilting about it makes the height change
  // along the straights.
  const Vec3 axis(-std::sin(params.yaw_rad), std::cos(params.yaw_rad), 0.0);
  R_tilt_ = Eigen::AngleAxisd(params.tilt_rad, axis).toRotationMatrix();
  const double a = params.straight_m;
  const double half = std::numbers::pi * params.radius_m;
  junctions_m_ = {0.0, a, a + half, 2.0 * a + half};
}

EvalTrack::EvalTrack(const world::TrackParams& track) : path_(track) {
  // Sampled on a grid of at most 1 mm (coarser only for paths over 100 m, to bound the work),
  // each change of class bisected. The sample at s = length is s = 0 again on a closed track,
  // so a junction at the seam is found at ≈ length (≡ 0 for zone_between).
  const double L = path_.length_m();
  const auto n = static_cast<long>(std::ceil(L / std::max(1e-3, L / 1e5)));
  auto class_at = [&](double s) { return curvature_class(path_.at(s).curvature_1pm); };
  double prev_s = 0.0;
  int prev_c = class_at(0.0);
  for (long i = 1; i <= n; ++i) {
    const double s = i == n ? L : L * static_cast<double>(i) / static_cast<double>(n);
    const int c = class_at(s);
    if (c != prev_c) {
      double lo = prev_s, hi = s;
      while (hi - lo > 1e-9) {
        const double mid = 0.5 * (lo + hi);
        (class_at(mid) == prev_c ? lo : hi) = mid;
      }
      junctions_m_.push_back(0.5 * (lo + hi));
    }
    prev_s = s;
    prev_c = c;
  }
}

int EvalTrack::curvature_class(double curvature_1pm) {
  if (std::abs(curvature_1pm) < kStraightCurvature1pm) return 0;
  return curvature_1pm > 0.0 ? 1 : -1;
}

TruthPoint EvalTrack::at(double s_m) const {
  const world::TrackPoint tp = path_.at(s_m);
  const Vec3& c = centre_W_;
  TruthPoint out;
  out.p_W = c + R_tilt_ * (tp.p_W - c);
  out.tangent_W = R_tilt_ * Vec3(std::cos(tp.heading_rad), std::sin(tp.heading_rad), 0.0);
  out.up_W = R_tilt_ * Vec3::UnitZ();
  out.normal_W = out.up_W.cross(out.tangent_W);
  out.s_m = path_.wrap(s_m);
  out.travelled_m = s_m;
  return out;
}

Zone EvalTrack::zone_between(double from_m, double to_m) const {
  const double lo = std::min(from_m, to_m) - kJunctionMarginM;
  const double hi = std::max(from_m, to_m) + kJunctionMarginM;
  const double L = length_m();
  for (const double j : junctions_m_) {
    if (!closed()) {
      if (j >= lo && j <= hi) return Zone::kTransition;
      continue;
    }
    // The first copy j + nL at or above lo.
    const double n = std::ceil((lo - j) / L);
    if (j + n * L <= hi) return Zone::kTransition;
  }
  return curvature_class(path_.at(to_m).curvature_1pm) == 0 ? Zone::kStraight : Zone::kCurve;
}

std::string_view case_name(EvalCaseKind k) {
  switch (k) {
    case EvalCaseKind::kSteady:
      return "steady";
    case EvalCaseKind::kReversal:
      return "reversal";
    case EvalCaseKind::kDropout:
      return "dropout";
  }
  return "?";
}

EvalCaseKind parse_case_name(std::string_view name, const std::string& source,
                             const std::string& field) {
  for (const auto k : {EvalCaseKind::kSteady, EvalCaseKind::kReversal, EvalCaseKind::kDropout}) {
    if (case_name(k) == name) return k;
  }
  throw core::Error(source, field,
                    "one of steady, reversal, dropout (got '" + std::string(name) + "')");
}

TruthPoint EvalRun::truth_at(core::Ticks t) const {
  TruthPoint p = track.at(speed.distance_at(t));
  p.speed_mps = speed.speed_at(t);
  return p;
}

EvalRun make_eval_run(const EvalTrack& track, const EvalCase& c) {
  if (!(c.speed_mps > 0.0) || !std::isfinite(c.speed_mps))
    throw core::Error("filter-eval", "speed", "a positive speed in m/s");
  if (!(c.sigma_m >= 0.0) || !std::isfinite(c.sigma_m))
    throw core::Error("filter-eval", "sigma", "a noise σ ≥ 0 in metres");
  if (!(c.duration_s > 0.0) || !std::isfinite(c.duration_s))
    throw core::Error("filter-eval", "duration", "a positive duration in seconds");
  if (!(c.correlation >= 0.0 && c.correlation < 1.0))
    throw core::Error("filter-eval", "correlation", "a lag-one correlation in [0, 1)");

  EvalRun run{c, track, {}, {}, std::nullopt};
  const core::Ticks half = core::seconds_to_ticks(0.5 * c.duration_s);
  const core::Ticks ramp_half = core::seconds_to_ticks(0.5);
  if (c.kind == EvalCaseKind::kReversal) {
    run.speed.knots = {
        {0, c.speed_mps}, {half - ramp_half, c.speed_mps}, {half + ramp_half, -c.speed_mps}};
  } else {
    run.speed.knots = {{0, c.speed_mps}};
  }

  std::mt19937_64 rng(c.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double innovation = c.sigma_m * std::sqrt(1.0 - c.correlation * c.correlation);
  // Start the AR(1) process in its stationary distribution.
  double e_t = c.sigma_m * gauss(rng), e_n = c.sigma_m * gauss(rng), e_z = c.sigma_m * gauss(rng);

  const auto n_cycles = static_cast<core::Cycles>(std::floor(c.duration_s * 60.0)) + 1;
  const bool open = !track.closed();
  run.samples.reserve(static_cast<std::size_t>(n_cycles));
  for (core::Cycles k = 0; k < n_cycles; ++k) {
    if (k > 0) {
      e_t = c.correlation * e_t + innovation * gauss(rng);
      e_n = c.correlation * e_n + innovation * gauss(rng);
      e_z = c.correlation * e_z + innovation * gauss(rng);
    }
    const double u = uniform(rng);  // drawn every cycle so the noise does not depend on kind
    EvalSample s;
    s.t = core::cycles_to_ticks(k);
    if (open) {  // the run ends where the path does
      const double d = run.speed.distance_at(s.t);
      if (d < 0.0 || d > track.length_m()) break;
      run.path_end_t = s.t;
    }
    bool measured = true;
    if (c.kind == EvalCaseKind::kDropout) {
      const double ts = core::ticks_to_seconds(s.t);
      const double phase = std::fmod(ts, 10.0);
      measured = u >= 0.05 && !(phase >= 5.0 && phase < 5.5);
    }
    if (measured) {
      const TruthPoint p = run.truth_at(s.t);
      Vec3 m = p.p_W + e_t * p.tangent_W + e_n * p.normal_W;
      if (c.z_noise) m += e_z * p.up_W;
      s.meas_W = m;
    }
    run.samples.push_back(s);
  }
  return run;
}

}  // namespace trackgrasp::sim

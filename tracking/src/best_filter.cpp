// `best`: a path-learning arc-length tracker — our own design (issue 4, filter 6).
//
// Idea. The train runs round the same closed path again and again. The paper's filter models
// motion locally by arc length and bending; we keep its state variables (distance along the
// path, speed, curvature) but learn the path itself on line, so that the prediction no longer
// extrapolates a local model across a straight/curve junction — the largest error of every
// local filter — but walks along the path the train has been seen to follow. No prior
// knowledge of the track is used (the 1993 system had none).
//
// Phases.
//  1. Learning. An inner `ctrv` filter tracks and predicts. Its filtered positions, spaced at
//     least `node_m` apart in travelled distance, form a trail. When the newest trail point
//     comes back within `gate_m` of a trail point at least `min_lap_m` of trail earlier, with
//     the direction of motion agreeing, the lap is closed: the trail between the two points,
//     resampled to N = round(L/node_m) nodes at equal arc spacing h = L/N, becomes the path (a
//     closed polyline, periodic in the arc coordinate u with period L). A reversal during
//     learning restarts the trail (a folded trail is not a path), and so does a measurement
//     far from the inner filter's estimate, five in a row (it is still settling). The closure scan
//     skips trail points that the triangle inequality rules out (|p_i − p_k| ≥ |p_i − p_j| − |d_j −
//     d_k|), so it costs about L/gate distance tests per new trail point.
//  2. Tracking. u (unwrapped arc coordinate) and u̇ run in a 1-D two-model IMM (imm_mixing.hpp)
//     of constant-velocity Kalman filters: a steady model (q_steady) for constant speed and a
//     manoeuvre model (q_manoeuvre) for speed changes and reversals. Each measurement is
//     projected onto the path in a window around the predicted u (never onto the other side of
//     the oval): the foot of the perpendicular gives u_m, the measurement of u; the residual
//     perpendicular to the path refines the path: every node within 3·kernel_m of u_m moves by
//     g·w·r⊥, w the Gaussian kernel weight, g = w/(W + w) the running-mean gain of the node's
//     accumulated weight W (capped at kMaxNodeWeight so that the path can still adapt). The
//     same residuals estimate the measurement noise σ̂ (exponential average of |r⊥|²), which
//     is the 1-D filter's measurement noise: `best` needs no noise setting per cell.
//  3. Prediction walks the path: u(t) from the IMM, position = path(u) (3-D: the path carries
//     the height, so a tilted track is no special case; the walk's path is the nodes' local
//     quadratic fit, fit_m, see refit()), velocity = u̇ · tangent, curvature from
//     the path's heading change over ±kCurvatureBaseM, signed along the motion. The tangent is
//     the chord over ±kTangentHalfM (7 cm): the learned nodes keep a millimetre or two of
//     waviness, which over the first design's ±1 cm chord gave heading errors of ±7° on a
//     straight (the jaws need < 5°); a symmetric chord of a circle is parallel to its tangent,
//     so the bends lose nothing, and only within 7 cm of a straight/bend junction does the
//     chord lean (up to 6° at the junction itself, the 0.15 m bends). Measured in the closed
//     loop (docs/control.md, "Heading"): ±1 / ±2 / ±4 / ±7 / ±10 cm.
//  Along-track map. The path's arc coordinate u is the measurements' — where a measurement's
//  foot falls — and a vision error along the track that varies round the path (the rendered
//  centroids: ±25 mm within 0.2 m, the train's shadow) stretches and squeezes it: a train at
//  constant speed then moves at a varying u̇ (±31 % there), and a constant-speed walk drifts
//  ahead or behind within a second of coasting. So the arc filter runs in σ = u − b(u), with b
//  a map per node learned from the filter's own innovations in σ while the steady model
//  dominates (the same kernel and running-mean weights as the path's nodes; its mean is kept
//  at zero, a phase shift). The walk is linear in σ; u = σ + b(u) by fixed-point iteration,
//  u̇ = σ̇ / (1 − b'(u)). The map's reference, the "clock", is a third Kalman filter of σ at
//  near-constant speed; beyond one score horizon past the newest measurement (a coast) the
//  walk takes its σ and σ̇ from the clock, not from the IMM, whose manoeuvre model follows
//  the noise.
//  Self-scoring. The path walk is not trusted blindly: a path learned from one noisy lap at
//  low speed can predict worse than the inner ctrv, whose short-horizon extrapolation is good
//  there. Every measurement scores the predictions both made kScoreHorizonS earlier for its
//  instant (exponential averages of the squared errors, mse_path and mse_inner, less the
//  measurement noise both contain) and the output is the inverse-MSE blend
//  w·path + (1 − w)·inner with w = mse_inner / (mse_inner + mse_path) — optimal for
//  independent errors, and never far from the better of the two. w = 0 until the path walk
//  has kMinScores scores.
//  Losing the path. A measurement more than max(gate_m, 5 σ̂) off the path is not used; after
//  kOffPathLimit such measurements in a row the path is dropped and learning starts again
//  (the inner ctrv is tracking all the time, so the output never stalls). After a gap longer
//  than kMaxCoastS the arc filter re-acquires u by projecting onto the whole path.
//
// Allocation: the trail and path buffers are reserved at construction (max_path_m / node_m
// points); update() and predict() allocate nothing. A path longer than max_path_m never
// closes, and `best` stays the inner ctrv.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "best_tuning.hpp"
#include "ctrv_filter.hpp"
#include "filters_internal.hpp"
#include "imm_mixing.hpp"
#include "kalman_poly.hpp"
#include "local_path_filter.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::tracking {
namespace {

using core::Vec3;

struct BestParams {
  double node_m = 0.005;       // path node spacing
  double gate_m = 0.02;        // lap-closure distance and minimum off-path gate
  double min_lap_m = 1.0;      // shortest lap that may close
  double kernel_m = 0.03;      // σ of the path-refinement kernel
  double q_steady = 1e-5;      // m²/s³, the arc filter's steady model
  double q_manoeuvre = 0.002;  // m²/s³, its manoeuvre model
  double p_stay = 0.995;       // per cycle
  double r_m = 0.005;          // initial measurement noise guess (σ̂ takes over)
  double max_path_m = 40.0;    // longest learnable lap
  double fit_m = 0.05;         // σ of the walk's local quadratic fit (0: the nodes themselves)
  // The inner ctrv (learning phase and fallback).
  double ctrv_q_a = 1e-5, ctrv_q_w = 0.3;
  bool inner_local = false;       // the inner predictor: `local` (true) or `ctrv`
  detail::LocalPathParams local;  // its parameters (local_*)
};

constexpr double kMaxNodeWeight = 200.0;
// The along-track map (see "Along-track map" above; its kernel is the path's, kernel_m).
constexpr double kAlongSlopeBaseM = 0.02;  // b'(u) over ±2 cm
constexpr double kMinAlongStretch = 0.5;   // 1 − b' is kept above this
// The tuned constants: best_tuning.hpp (a named set with the evaluations that chose them).
constexpr double kAlongStartWeight = detail::kBestTuning.along_start_weight;
constexpr double kClockQ = detail::kBestTuning.clock_q;
constexpr double kAlongGateM = 0.05;  // a clock innovation beyond this is not learned
constexpr double kCoastPhaseAverage = detail::kBestTuning.coast_phase_average;
// reparametrise(): the arc length is measured along the nodes smoothed by this many passes of
// a [1 2 1]/4 kernel (a Gaussian of σ = 4 node spacings, 2 cm). The nodes themselves are not
// smoothed (that shrinks the bends); only the arc coordinate u is spread along the path as the
// smoothed path runs. Node-to-node jitter of a millimetre or two (the rendered points at
// 10 cm/s) made the learned lap 12–16 % longer than the track's, unevenly, and a train at
// constant speed moved at a u̇ that varied from place to place.
constexpr int kArcSmoothPasses = 32;
constexpr double kSigmaAverage = 0.01;  // weight of a new residual in σ̂²
constexpr double kSigmaFloorM = 5e-4;
constexpr int kOffPathLimit = 30;
constexpr int kSettleOutliers = 5;
constexpr double kSettleTrailM = 0.3;    // learning: a trail this long has a settled inner filter
constexpr double kTrailStepM = 0.02;     // learning: the trail's spacing (trail_step_m())
constexpr double kReversalBaseM = 0.03;  // learning: the trail direction a reversal is judged by
constexpr int kReversalVotes = 30;  // learning: measurements in a row against the trail (0.5 s)
constexpr double kCurvatureBaseM = 0.02;
constexpr double kTangentHalfM = 0.07;  // half the chord the path's tangent is read over
// ... and on a straight (tangent_at()): best_tuning.hpp.
constexpr double kStraightTangentHalfM = detail::kBestTuning.straight_tangent_half_m;
constexpr double kStraightChordRad = detail::kBestTuning.straight_chord_rad;
constexpr double kProjectWindowM = 0.06;       // half-width of the projection search (minimum)
constexpr int kReparametriseEvery = 60;        // measurements (1 s at 60 Hz)
constexpr double kScoreHorizonS = 0.35;        // self-scoring look-ahead: the system's (issue 4)
constexpr double kScoreAverage = 0.01;         // weight of a new squared error (~1.7 s memory)
constexpr double kColdInnerMse = 0.05 * 0.05;  // reacquire(): a cold inner ctrv's record, m²
constexpr int kMinScores = 60;                 // path predictions scored before it is trusted

/// The taps c_j, j = −K..K (K = ⌈3 σ⌉), that give the value at 0 of the least-squares
/// quadratic through samples at the integers j weighted by a Gaussian of σ samples: with
/// symmetric weights w_j and moments S0 = Σw, S2 = Σw j², S4 = Σw j⁴,
/// c_j = w_j (S4 − S2 j²) / (S0 S4 − S2²). A straight and a circle's arc pass unchanged (to
/// second order); a wave of wavelength λ is scaled by about e^{−x}(1 + x), x = 2π²σ²/λ².
/// Empty for σ = 0.
std::vector<double> local_quadratic_taps(double sigma) {
  if (!(sigma > 0.0)) return {};
  const auto half = static_cast<long>(std::ceil(3.0 * sigma));
  std::vector<double> w(static_cast<std::size_t>(2 * half + 1));
  double s0 = 0.0, s2 = 0.0, s4 = 0.0;
  for (long j = -half; j <= half; ++j) {
    const double wj = std::exp(-0.5 * static_cast<double>(j * j) / (sigma * sigma));
    w[static_cast<std::size_t>(j + half)] = wj;
    s0 += wj;
    s2 += wj * static_cast<double>(j * j);
    s4 += wj * static_cast<double>(j * j * j * j);
  }
  const double det = s0 * s4 - s2 * s2;
  for (long j = -half; j <= half; ++j)
    w[static_cast<std::size_t>(j + half)] *= (s4 - s2 * static_cast<double>(j * j)) / det;
  return w;
}

class BestFilter final : public TrackingFilter {
 public:
  explicit BestFilter(const BestParams& p)
      : p_(p),
        inner_(p.inner_local
                   ? std::unique_ptr<TrackingFilter>(std::make_unique<detail::LocalBank>(p.local))
                   : make_ctrv_filter({{"q_a", p.ctrv_q_a}, {"q_w", p.ctrv_q_w}, {"r_m", p.r_m}})),
        models_{detail::PolyKalman<2, 1>(p.q_steady, p.r_m),
                detail::PolyKalman<2, 1>(p.q_manoeuvre, p.r_m)},
        clock_(kClockQ, p.r_m),
        rate_per_s_(detail::imm_rate_per_s(p.p_stay)) {
    const auto capacity = static_cast<std::size_t>(std::ceil(p.max_path_m / p.node_m)) + 2;
    trail_p_.reserve(capacity);
    trail_d_.reserve(capacity);
    nodes_.reserve(capacity);
    weight_.reserve(capacity);
    along_.reserve(capacity);
    along_weight_.reserve(capacity);
    scratch_nodes_.reserve(capacity);
    smooth_a_.reserve(capacity);
    smooth_b_.reserve(capacity);
    scratch_weight_.reserve(capacity);
    scratch_along_.reserve(capacity);
    scratch_along_weight_.reserve(capacity);
    cum_.reserve(capacity + 1);
    fitted_.reserve(capacity);
    fit_coeff_ = local_quadratic_taps(p.fit_m / p.node_m);
    reset();
  }

  std::string_view name() const override { return "best"; }

  void reset() override {
    restart_learning();
    has_last_ = false;
    nodes_.clear();
    fitted_.clear();
    weight_.clear();
    along_.clear();
    along_weight_.clear();
    sigma2_ = p_.r_m * p_.r_m;
    resume_speed_ = 0.0;
    mse_inner_ = mse_path_ = p_.r_m * p_.r_m;
    forget_path_scores();
  }

  /// Lost and found again (TrackingFilter::reacquire): the learned path stays. The inner ctrv
  /// and the learning trail start over; at the next measurement the arc filter finds u on the
  /// whole path and moves on at the speed it had (the host losing the train does not change
  /// the train's speed). The cold inner ctrv's record is set poor, so that the blend trusts
  /// the path until the inner has earned its weight back. Measured: the render mode's host
  /// re-acquired 6 times in a 30 s run, and each reset threw the learned path away.
  void reacquire() override {
    if (nodes_.empty()) {
      reset();
      return;
    }
    resume_speed_ = 0.0;
    if (arc_running_)
      for (int j = 0; j < 2; ++j) resume_speed_ += mu_[j] * models_[j].state()(1, 0);
    restart_learning();
    mse_inner_ = std::max(mse_inner_, kColdInnerMse);
  }

  void measurements_recalibrated() override {
    // The path keeps its shape as a start, but each node counts as freshly learned: the new
    // measurements move it as the first lap's did (kAlongStartWeight), not as one more of the
    // up to kMaxNodeWeight measurements it has averaged.
    for (double& w : weight_) w = std::min(w, kAlongStartWeight);
    for (double& w : along_weight_) w = std::min(w, kAlongStartWeight);
  }

  void update(core::Ticks t, const std::optional<Vec3>& z) override {
    detail::check_update(name(), t_last_, has_last_, t, z);
    inner_->update(t, z);
    has_last_ = true;
    t_last_ = t;
    if (!z) return;
    if (has_meas_ && detail::seconds_between(t_meas_, t) > detail::kMaxCoastS) {
      trail_p_.clear();
      trail_d_.clear();
      arc_running_ = false;
    }
    has_meas_ = true;
    t_meas_ = t;
    if (nodes_.empty()) {
      learn(t, *z);
    } else {
      track(t, *z);
    }
    score(t, *z);
  }

  FilterOutput predict(core::Ticks t_future) const override {
    const FilterOutput inner = inner_->predict(t_future);
    const double w = path_weight(t_future);
    if (w <= 0.0) return inner;
    const FilterOutput path = path_predict(t_future);
    FilterOutput out;
    out.initialised = true;
    out.p_W = w * path.p_W + (1.0 - w) * inner.p_W;
    out.v_W = w * path.v_W + (1.0 - w) * inner.v_W;
    out.heading_rad = std::atan2(out.v_W.y(), out.v_W.x());
    out.curvature_1pm = w * path.curvature_1pm + (1.0 - w) * inner.curvature_1pm;
    return out;
  }

 private:
  /// What reset() and reacquire() both start over: the inner ctrv, the learning trail and its
  /// counters, the arc filter (it finds u again on the whole path) and the pending scores.
  void restart_learning() {
    inner_->reset();
    trail_p_.clear();
    trail_d_.clear();
    arc_running_ = false;
    off_path_ = learn_outliers_ = reversal_votes_ = 0;
    pending_head_ = pending_count_ = 0;
  }

  /// The weight of the path walk in the output for t_future: inverse-MSE weighting of the two
  /// predictors' self-scored errors (see "Self-scoring" above); 0 until the path predictor has
  /// a record.
  double path_weight(core::Ticks t_future) const {
    if (nodes_.empty() || !arc_running_ || path_scores_ < kMinScores) return 0.0;
    // The scores compare with measurements, so both include the measurement noise, about
    // 2σ̂² (along + across; σ̂ is the across-track residual); take it out, or the weights
    // drift towards ½ as the noise grows. Kept below the smaller score so both stay positive.
    const double noise = std::min(2.0 * sigma2_, 0.9 * std::min(mse_inner_, mse_path_));
    double e_inner = mse_inner_ - noise;
    const double e_path = mse_path_ - noise;
    // The scores are for kScoreHorizonS past the newest measurement. Further out (a coast: the
    // host drops measurements while the arm is near the train) the inner ctrv's error grows
    // as the horizon squared (a heading or turn-rate error; a bend it does not know of), the
    // path walk's only linearly (a speed error along a known path): in MSE the inner loses a
    // factor (H / kScoreHorizonS)² against the path. Measured in the render mode: a 2–3 s
    // coast on the plain blend put the estimate 85–145 mm off the train.
    const double h = detail::seconds_between(t_meas_, t_future) / kScoreHorizonS;
    if (h > 1.0) e_inner *= h * h * h * h;
    return e_inner / (e_inner + e_path);
  }

  /// The path walk alone.
  FilterOutput path_predict(core::Ticks t_future) const {
    const double tau = detail::seconds_between(t_arc_, t_future);
    double sigma = 0.0, sigma_dot = 0.0;
    for (int j = 0; j < 2; ++j) {
      const auto x = models_[j].extrapolated(tau);
      sigma += mu_[j] * x(0, 0);
      sigma_dot += mu_[j] * x(1, 0);
    }
    // Beyond the score horizon past the newest measurement (a coast), the clock's steady speed
    // takes over from the IMM's, whose manoeuvre model follows the noise: at 10 cm/s with
    // rendered points its speed wandered by ±30 % and 1.5 s coasts ended ±40–50 mm off along
    // the track. Blended in over one more score horizon; not while the clock is restarting.
    // Its σ is the clock's plus the recent mean of the clock's innovations: the stiff clock
    // sits behind or ahead of the measurements wherever the along-track map is not yet right
    // (30 mm at 10 cm/s), and a coast that took the clock's σ alone jumped by that much.
    if (clock_misses_ == 0 && has_meas_) {
      const double h = detail::seconds_between(t_meas_, t_future) / kScoreHorizonS;
      const double c = std::clamp(h - 1.0, 0.0, 1.0);
      if (c > 0.0) {
        const auto x = clock_.extrapolated(tau);
        sigma = (1.0 - c) * sigma + c * (x(0, 0) + coast_phase_);
        sigma_dot = (1.0 - c) * sigma_dot + c * x(1, 0);
      }
    }
    // σ = u − b(u): u̇ = σ̇ / (1 − b'(u)), b' over ±kAlongSlopeBaseM (bounded: b is smooth).
    const double u = path_u(sigma);
    const double slope = (along_at(u + kAlongSlopeBaseM) - along_at(u - kAlongSlopeBaseM)) /
                         (2.0 * kAlongSlopeBaseM);
    const double v = sigma_dot / std::max(1.0 - slope, kMinAlongStretch);
    FilterOutput out;
    out.initialised = true;
    out.p_W = path_at(u);
    const Vec3 tangent = tangent_at(u);
    out.v_W = v * tangent;
    out.heading_rad = std::atan2(out.v_W.y(), out.v_W.x());
    if (std::abs(v) >= detail::kMinSpeedMps) {
      const Vec3 a = tangent_at(u - kCurvatureBaseM), b = tangent_at(u + kCurvatureBaseM);
      const double turn = detail::wrap_angle(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x()));
      out.curvature_1pm = turn / (2.0 * kCurvatureBaseM);  // along +u; same sign backwards
    }
    return out;
  }

  // --- self-scoring ---
  /// Scores the predictions that were made for this instant against the measurement z, then
  /// records both predictors' predictions for t + kScoreHorizonS.
  void score(core::Ticks t, const Vec3& z) {
    const core::Ticks half_cycle = core::kTicksPerCycle / 2;
    while (pending_count_ > 0) {
      const Pending& p = pending_[pending_head_];
      if (p.t_target > t + half_cycle) break;
      if (p.t_target >= t - half_cycle) {
        mse_inner_ =
            (1.0 - kScoreAverage) * mse_inner_ + kScoreAverage * (p.inner - z).squaredNorm();
        if (p.has_path) {
          mse_path_ =
              (1.0 - kScoreAverage) * mse_path_ + kScoreAverage * (p.path - z).squaredNorm();
          ++path_scores_;
        }
      }
      pending_head_ = (pending_head_ + 1) % pending_.size();
      --pending_count_;
    }
    if (pending_count_ == pending_.size()) {  // full (measurements much faster than 60 Hz)
      pending_head_ = (pending_head_ + 1) % pending_.size();
      --pending_count_;
    }
    const core::Ticks target = t + core::seconds_to_ticks(kScoreHorizonS);
    Pending& slot = pending_[(pending_head_ + pending_count_) % pending_.size()];
    ++pending_count_;
    slot.t_target = target;
    slot.inner = inner_->predict(target).p_W;
    slot.has_path = !nodes_.empty() && arc_running_;
    if (slot.has_path) slot.path = path_predict(target).p_W;
  }

  void forget_path_scores() {
    path_scores_ = 0;
    mse_path_ = mse_inner_;
    for (auto& p : pending_) p.has_path = false;
  }

  // --- learning ---
  void learn(core::Ticks t, const Vec3& z) {
    const FilterOutput est = inner_->predict(t);
    if (!est.initialised) return;
    if (est.v_W.head<2>().norm() < 0.01) return;  // (nearly) standing: no direction to learn
    const Vec3& p = est.p_W;
    // The inner filter is still settling (after its cold start): a trail of its transient
    // would be a wrong path. Start again. kSettleOutliers in a row: one alone is the noise's
    // tail (at σ = 10 mm, 4% of residuals exceed 25 mm), five are not. Only while the trail is
    // short (kSettleTrailM): later, a run of outliers is the measurement's, not the filter's
    // (rendered centroids: the gripper over the train pulls them 8–10 cm off for a second),
    // and restarting then threw away nearly whole laps (render mode, 20 cm/s: at 1.26 m of
    // a 1.54 m lap); they are skipped instead, and the path, once closed, is refined anyway.
    if ((z - p).norm() > std::max(p_.gate_m, 5.0 * std::sqrt(sigma2_))) {
      if (++learn_outliers_ >= kSettleOutliers && trail_length_m() < kSettleTrailM) {
        trail_p_.clear();
        trail_d_.clear();
      }
      return;
    }
    learn_outliers_ = 0;
    if (trail_p_.empty()) {
      push_trail(p, 0.0);
      return;
    }
    // A reversal folds the trail: start it again. The inner filter's velocity is compared
    // with the trail's direction over its last kReversalBaseM, and only kReversalVotes (0.5 s)
    // disagreements in a row count: a single 5 mm step of the filtered trail points backwards
    // often at 1 px of noise (the first design's test, step against step, restarted the
    // trail 21 times in 30 s at 20 cm/s and the lap never closed), and rendered centroids
    // that jump 5–8 cm where the parked arm hides the train turned the inner ctrv round for
    // up to a quarter of a second (five votes restarted the trail 5 times in 30 s).
    if (trail_p_.size() >= 2) {
      const std::size_t back =
          std::min(trail_p_.size() - 1,
                   static_cast<std::size_t>(std::ceil(kReversalBaseM / trail_step_m())));
      const Vec3 dir = trail_p_.back() - trail_p_[trail_p_.size() - 1 - back];
      if (est.v_W.dot(dir) < 0.0) {
        if (++reversal_votes_ >= kReversalVotes) {
          reversal_votes_ = 0;
          trail_p_.clear();
          trail_d_.clear();
          push_trail(p, 0.0);
        }
        return;
      }
    }
    reversal_votes_ = 0;
    const Vec3 step = p - trail_p_.back();
    const double dist = step.norm();
    if (dist < trail_step_m()) return;
    if (trail_p_.size() == trail_p_.capacity()) {  // longer than max_path_m: start again
      trail_p_.clear();
      trail_d_.clear();
      push_trail(p, 0.0);
      return;
    }
    push_trail(p, trail_d_.back() + dist);
    try_close(est);
  }

  /// The trail's spacing: coarser than the nodes, because the travelled distance is summed
  /// over steps between noisy points, and each step's noise lengthens it (≈ σ²/step): at 1 px
  /// (σ ≈ 5 mm in the inner filter's output) 5 mm steps made the first lap 12% long (2 px:
  /// 33%), 2 cm steps ~2%; a 2 cm chord of the 0.15 m bends is 0.3 mm inside the arc.
  double trail_step_m() const { return std::max(p_.node_m, kTrailStepM); }

  double trail_length_m() const { return trail_d_.empty() ? 0.0 : trail_d_.back(); }

  void push_trail(const Vec3& p, double d) {
    trail_p_.push_back(p);
    trail_d_.push_back(d);
  }

  void try_close(const FilterOutput& est) {
    const std::size_t i = trail_p_.size() - 1;
    const Vec3& pi = trail_p_[i];
    const Vec3 dir_i = pi - trail_p_[i - 1];
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_j = 0;
    std::size_t j = 0;
    while (j + 1 < i && trail_d_[i] - trail_d_[j] >= p_.min_lap_m) {
      const double dist = (pi - trail_p_[j]).norm();
      if (dist < best && dir_i.dot(trail_p_[j + 1] - trail_p_[j]) > 0.0) {
        best = dist;
        best_j = j;
      }
      // No trail point within (dist − gate) of travelled distance can be inside the gate.
      const double skip = dist - p_.gate_m;
      std::size_t k = j + 1;
      while (skip > 0.0 && k + 1 < i && trail_d_[k] - trail_d_[j] < skip) ++k;
      j = k;
    }
    if (best > p_.gate_m) return;
    // Where exactly the lap began: the foot of the newest point on the trail's segments next
    // to the nearest point (the trail is kTrailStepM coarse; the seam would otherwise be up to
    // half a step long or short).
    std::size_t seg = best_j;
    double f_seg = 0.0;
    double best_foot = std::numeric_limits<double>::infinity();
    for (std::size_t a = best_j > 0 ? best_j - 1 : 0; a <= best_j; ++a) {
      const Vec3 ab = trail_p_[a + 1] - trail_p_[a];
      const double len2 = ab.squaredNorm();
      const double f = len2 > 0.0 ? std::clamp((pi - trail_p_[a]).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const double d2 = (pi - trail_p_[a] - f * ab).squaredNorm();
      if (d2 < best_foot) {
        best_foot = d2;
        seg = a;
        f_seg = f;
      }
    }
    const double d_start = trail_d_[seg] + f_seg * (trail_d_[seg + 1] - trail_d_[seg]);
    close_lap(seg, d_start, i, est);
  }

  /// The trail from d_start (on the segment after trail point j) to its newest point i becomes
  /// the path.
  void close_lap(std::size_t j, double d_start, std::size_t i, const FilterOutput& est) {
    const double L = trail_d_[i] - d_start;
    const auto n = static_cast<std::size_t>(std::max(16.0, std::round(L / p_.node_m)));
    h_ = L / static_cast<double>(n);
    since_reparametrise_ = 0;
    nodes_.clear();
    weight_.clear();
    along_.clear();
    along_weight_.clear();
    std::size_t k = j;
    for (std::size_t m = 0; m < n; ++m) {
      const double d = d_start + static_cast<double>(m) * h_;
      while (k + 1 < i && trail_d_[k + 1] < d) ++k;
      const double span = trail_d_[k + 1] - trail_d_[k];
      const double f = span > 0.0 ? (d - trail_d_[k]) / span : 0.0;
      nodes_.push_back((1.0 - f) * trail_p_[k] + f * trail_p_[k + 1]);
      weight_.push_back(1.0);
      along_.push_back(0.0);
      along_weight_.push_back(kAlongStartWeight);
    }
    trail_p_.clear();
    trail_d_.clear();
    refit();
    // The train is at the end of the trail: u = L (≡ 0), moving forward at the inner speed.
    start_arc(t_meas_, L, est.v_W.head<2>().norm());
    forget_path_scores();
  }

  // --- tracking ---
  /// u on the path; the arc filter runs in σ = u − b(u) (see "Along-track map").
  void start_arc(core::Ticks t, double u, double v) {
    Eigen::Matrix<double, 2, 1> x(u - along_at(u), v);
    Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
    P(0, 0) = sigma2_ + 1e-4;
    P(1, 1) = 0.05 * 0.05;
    for (auto& m : models_) m.set(x, P);
    clock_.set(x, P);
    coast_phase_ = 0.0;
    clock_misses_ = 0;
    mu_ = {0.5, 0.5};
    t_arc_ = t;
    arc_running_ = true;
  }

  void track(core::Ticks t, const Vec3& z) {
    if (!arc_running_) {  // after a long gap: find u on the whole path
      const double u = project(z, 0.0, 0.5 * path_length() + h_).u;
      start_arc(t, u, resume_speed_);
      resume_speed_ = 0.0;
      return;
    }
    const double T = detail::seconds_between(t_arc_, t);
    const auto mix = detail::mix_two_models(state_array(), cov_array(), mu_, rate_per_s_, T);
    for (int j = 0; j < 2; ++j) {
      models_[j].set(mix.x0[j], mix.P0[j]);
      models_[j].advance(T);
    }
    t_arc_ = t;
    double sigma_pred = 0.0, var_pred = 0.0;
    for (int j = 0; j < 2; ++j) sigma_pred += mix.cbar[j] * models_[j].state()(0, 0);
    for (int j = 0; j < 2; ++j) var_pred = std::max(var_pred, models_[j].covariance()(0, 0));
    const Projection pr =
        project(z, path_u(sigma_pred), std::max(kProjectWindowM, 4.0 * std::sqrt(var_pred)));
    const double off = pr.residual.norm();
    if (off > std::max(p_.gate_m, 5.0 * std::sqrt(sigma2_))) {
      if (++off_path_ > kOffPathLimit) drop_path();
      return;  // an outlier (or the path is wrong): coast
    }
    off_path_ = 0;
    sigma2_ = std::max((1.0 - kSigmaAverage) * sigma2_ + kSigmaAverage * off * off,
                       kSigmaFloorM * kSigmaFloorM);
    const double r = std::sqrt(sigma2_);
    std::array<double, 2> log_l{};
    const double sigma_m = pr.u - along_at(pr.u);
    const Eigen::Matrix<double, 1, 1> zu(sigma_m);
    for (int j = 0; j < 2; ++j) {
      models_[j].set_measurement_sigma(r);
      log_l[j] = models_[j].correct(zu);
    }
    // The along-track map learns from the clock: a near-constant-speed filter of σ whose
    // innovation is σ's deviation from steady running (the IMM follows part of it).
    clock_.advance(T);
    const double clock_innovation = sigma_m - clock_.state()(0, 0);
    const bool learn_along = std::abs(clock_innovation) < kAlongGateM;
    if (learn_along) {
      clock_misses_ = 0;
    } else if (++clock_misses_ > kOffPathLimit) {  // the speed changed: restart the clock
      clock_.set(models_[0].state(), models_[0].covariance());
      coast_phase_ = 0.0;
      clock_misses_ = 0;
    }
    clock_.set_measurement_sigma(r);
    clock_.correct(Eigen::Matrix<double, 1, 1>(sigma_m));
    if (learn_along)
      coast_phase_ += kCoastPhaseAverage * (sigma_m - clock_.state()(0, 0) - coast_phase_);
    mu_ = detail::posterior_two_models(mix.cbar, log_l);
    refine(pr, learn_along ? clock_innovation : 0.0);
    if (++since_reparametrise_ >= kReparametriseEvery) reparametrise();
  }

  /// Re-spaces the nodes at equal arc length of the path as it now is, and maps the arc
  /// filter's u (and u̇, and their covariances) onto the new spacing. Without this the node
  /// spacing keeps the unevenness of the learning trail (the inner filter cuts the bends, so
  /// its trail is short there) and refinement, which moves nodes only across the path, never
  /// evens it out: a constant true speed then looks like a varying u̇ and the prediction lands
  /// ahead of or behind the train.
  void reparametrise() {
    since_reparametrise_ = 0;
    const std::size_t n = nodes_.size();
    smooth_a_.assign(nodes_.begin(), nodes_.end());
    smooth_b_.resize(n);
    for (int pass = 0; pass < kArcSmoothPasses; ++pass) {
      for (std::size_t k = 0; k < n; ++k)
        smooth_b_[k] =
            0.25 * (smooth_a_[(k + n - 1) % n] + 2.0 * smooth_a_[k] + smooth_a_[(k + 1) % n]);
      smooth_a_.swap(smooth_b_);
    }
    cum_.resize(n + 1);
    cum_[0] = 0.0;
    for (std::size_t k = 0; k < n; ++k)
      cum_[k + 1] = cum_[k] + (smooth_a_[(k + 1) % n] - smooth_a_[k]).norm();
    const double L = cum_[n];
    if (!(L > 0.0)) return;
    const double h_new = L / static_cast<double>(n);
    scratch_nodes_.resize(n);
    scratch_weight_.resize(n);
    scratch_along_.resize(n);
    scratch_along_weight_.resize(n);
    std::size_t k = 0;
    for (std::size_t m = 0; m < n; ++m) {
      const double c = static_cast<double>(m) * h_new;
      while (k + 1 < n && cum_[k + 1] < c) ++k;
      const double seg = cum_[k + 1] - cum_[k];
      const double f = seg > 0.0 ? (c - cum_[k]) / seg : 0.0;
      scratch_nodes_[m] = (1.0 - f) * nodes_[k] + f * nodes_[(k + 1) % n];
      scratch_weight_[m] = weight_[f < 0.5 ? k : (k + 1) % n];
      scratch_along_[m] = (1.0 - f) * along_[k] + f * along_[(k + 1) % n];
      scratch_along_weight_[m] = along_weight_[f < 0.5 ? k : (k + 1) % n];
    }
    // The map's mean is a phase shift of σ against u, nothing learned: keep it at zero, and
    // move σ by what is taken out (σ = u − b), so that u stays where it was.
    double mean = 0.0;
    for (const double b : scratch_along_) mean += b;
    mean /= static_cast<double>(n);
    for (double& b : scratch_along_) b -= mean;
    // Map each model's u: q whole laps plus the arc length at the remainder. u̇ and the
    // covariances scale with the whole path's stretch L/L_old, not the local segment's: a
    // single 5 mm segment's length is as noisy as the nodes, and the speed is a property of
    // the whole lap.
    const double L_old = path_length();
    const double stretch = L / L_old;
    for (detail::PolyKalman<2, 1>* model : {&models_[0], &models_[1], &clock_}) {
      auto x = model->state();
      auto P = model->covariance();
      const double u = x(0, 0);
      const double laps = std::floor(u / L_old);
      const double r = (u - laps * L_old) / h_;
      const auto seg = std::min(static_cast<std::size_t>(r), n - 1);
      const double f = r - static_cast<double>(seg);
      x(0, 0) = laps * L + cum_[seg] + f * (cum_[seg + 1] - cum_[seg]) + mean;
      x(1, 0) *= stretch;
      P *= stretch * stretch;
      model->set(x, P);
    }
    nodes_.swap(scratch_nodes_);
    weight_.swap(scratch_weight_);
    along_.swap(scratch_along_);
    along_weight_.swap(scratch_along_weight_);
    h_ = h_new;
    refit();
  }

  struct Projection {
    double u = 0.0;  // arc coordinate of the foot of the perpendicular (unwrapped near u0)
    Vec3 residual;   // z − path(u)
    Vec3 tangent;    // of the segment
  };

  /// The nearest point of the path to z among segments within ±half_window of u0.
  Projection project(const Vec3& z, double u0, double half_window) const {
    const auto n = static_cast<long>(nodes_.size());
    const long k0 = static_cast<long>(std::floor(u0 / h_));
    const long K = std::min<long>(static_cast<long>(std::ceil(half_window / h_)), n / 2);
    Projection best;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (long k = k0 - K; k <= k0 + K; ++k) {
      const Vec3& a = nodes_[wrap_index(k)];
      const Vec3& b = nodes_[wrap_index(k + 1)];
      const Vec3 ab = b - a;
      const double len2 = ab.squaredNorm();
      const double f = len2 > 0.0 ? std::clamp((z - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const Vec3 foot = a + f * ab;
      const double d2 = (z - foot).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best.u = (static_cast<double>(k) + f) * h_;
        best.residual = z - foot;
        best.tangent = len2 > 0.0 ? Vec3(ab / std::sqrt(len2)) : Vec3(Vec3::UnitX());
      }
    }
    return best;
  }

  /// The nodes within 3 kernels of the measurement's foot move by the residual across the
  /// path, and their along-track offsets b by the clock's innovation (0: none), each with
  /// its running-mean weight.
  void refine(const Projection& pr, double along_innovation) {
    const Vec3 r_perp = pr.residual - pr.residual.dot(pr.tangent) * pr.tangent;
    const long kc = static_cast<long>(std::floor(pr.u / h_));
    const long K = static_cast<long>(std::ceil(3.0 * p_.kernel_m / h_));
    const double inv2s2 = 0.5 / (p_.kernel_m * p_.kernel_m);
    for (long k = kc - K; k <= kc + K + 1; ++k) {
      const double du = static_cast<double>(k) * h_ - pr.u;
      const double w = std::exp(-du * du * inv2s2);
      const std::size_t i = wrap_index(k);
      const double g = w / (weight_[i] + w);
      nodes_[i] += g * r_perp;
      weight_[i] = std::min(weight_[i] + w, kMaxNodeWeight);
      if (along_innovation != 0.0) {
        along_[i] += w / (along_weight_[i] + w) * along_innovation;
        along_weight_[i] = std::min(along_weight_[i] + w, kMaxNodeWeight);
      }
    }
  }

  /// A per-node quantity at arc coordinate u, linear between nodes (periodic).
  template <typename T>
  T interpolate(const std::vector<T>& per_node, double u) const {
    const double x = u / h_;
    const double fl = std::floor(x);
    const auto k = static_cast<long>(fl);
    const double f = x - fl;
    return (1.0 - f) * per_node[wrap_index(k)] + f * per_node[wrap_index(k + 1)];
  }

  /// b(u); 0 without a path.
  double along_at(double u) const { return along_.empty() ? 0.0 : interpolate(along_, u); }

  /// The path coordinate u of the arc filter's σ: u = σ + b(u), by fixed-point iteration (b
  /// varies by far less than the node spacing per node: |b'| < 1, a contraction).
  double path_u(double sigma) const {
    double u = sigma;
    for (int it = 0; it < 3; ++it) u = sigma + along_at(u);
    return u;
  }

  void drop_path() {
    forget_path_scores();
    nodes_.clear();
    fitted_.clear();
    weight_.clear();
    along_.clear();
    along_weight_.clear();
    arc_running_ = false;
    off_path_ = 0;
  }

  double path_length() const { return h_ * static_cast<double>(nodes_.size()); }

  std::size_t wrap_index(long k) const {
    const auto n = static_cast<long>(nodes_.size());
    return static_cast<std::size_t>(((k % n) + n) % n);
  }

  /// The path the walk reports: the nodes, or (fit_m > 0) their local quadratic fit as of
  /// the latest refit().
  Vec3 path_at(double u) const {
    return fitted_.size() == nodes_.size() ? interpolate(fitted_, u) : interpolate(nodes_, u);
  }

  /// fitted_[k] = Σ_j c_j · node(k + j), j = −K..K: the walk's path, recomputed when the lap
  /// closes and at every reparametrise() (1 s) rather than per prediction — 61 taps at each
  /// of the ~16 path points a prediction reads cost 15 µs per update + predict
  /// (filter_bench: 18.0 against 2.7 µs), the whole path once a second 0.4–0.5 µs (3.24
  /// against 2.74–2.82). The refinement moves a converged path's nodes by 1/200 of a residual
  /// per measurement, so a second's lag of the fit is negligible there.
  void refit() {
    const auto n = static_cast<long>(nodes_.size());
    const auto taps = static_cast<long>(fit_coeff_.size());
    if (taps == 0 || taps > n) {
      fitted_.clear();
      return;
    }
    const long half = taps / 2;
    fitted_.resize(nodes_.size());
    for (long k = 0; k < n; ++k) {
      Vec3 sum = Vec3::Zero();
      for (long j = -half; j <= half; ++j) {
        long i = k + j;
        if (i < 0) i += n;
        if (i >= n) i -= n;
        sum += fit_coeff_[static_cast<std::size_t>(j + half)] * nodes_[static_cast<std::size_t>(i)];
      }
      fitted_[static_cast<std::size_t>(k)] = sum;
    }
  }

  Vec3 tangent_at(double u) const {
    // On a straight — the two halves of the long chord within kStraightChordRad of each
    // other — the tangent is read over the long chord: there the learned path keeps a few
    // millimetres of the rendered points' waviness, which over ±7 cm turned the heading by
    // up to ±4° during a coast (the jaws need < 5°).
    const Vec3 c = path_at(u);
    const Vec3 back = c - path_at(u - kStraightTangentHalfM);
    const Vec3 ahead = path_at(u + kStraightTangentHalfM) - c;
    const double nb = back.norm(), na = ahead.norm();
    if (nb > 0.0 && na > 0.0 && back.dot(ahead) > std::cos(kStraightChordRad) * nb * na) {
      const Vec3 d = back + ahead;
      return Vec3(d / d.norm());
    }
    const Vec3 d = path_at(u + kTangentHalfM) - path_at(u - kTangentHalfM);
    const double len = d.norm();
    return len > 0.0 ? Vec3(d / len) : Vec3(Vec3::UnitX());
  }

  std::array<Eigen::Matrix<double, 2, 1>, 2> state_array() const {
    return {models_[0].state(), models_[1].state()};
  }
  std::array<Eigen::Matrix2d, 2> cov_array() const {
    return {models_[0].covariance(), models_[1].covariance()};
  }

  BestParams p_;
  std::unique_ptr<TrackingFilter> inner_;
  bool has_last_ = false;
  core::Ticks t_last_ = 0;
  bool has_meas_ = false;
  core::Ticks t_meas_ = 0;

  std::vector<Vec3> trail_p_;    // learning: filtered positions ...
  std::vector<double> trail_d_;  // ... and the travelled distance at each

  std::vector<Vec3> nodes_;           // the learned closed path (empty: not learned)
  std::vector<double> weight_;        // accumulated kernel weight per node
  std::vector<double> along_;         // along-track map b per node (σ = u − b(u)), m
  std::vector<double> along_weight_;  // its accumulated kernel weight per node
  double h_ = 0.0;                    // node spacing; the path's length is h_ · nodes_.size()
  int since_reparametrise_ = 0;
  std::vector<Vec3> scratch_nodes_;        // reparametrise(): the new nodes, swapped in
  std::vector<Vec3> smooth_a_, smooth_b_;  // reparametrise(): the smoothed nodes (arc length)
  std::vector<double> scratch_weight_;
  std::vector<double> scratch_along_, scratch_along_weight_;
  std::vector<double> cum_;        // reparametrise(): arc length at each node
  std::vector<double> fit_coeff_;  // refit(): the local quadratic fit's taps (empty: off)
  std::vector<Vec3> fitted_;       // refit(): the walk's path (empty: the nodes themselves)

  std::array<detail::PolyKalman<2, 1>, 2> models_;  // steady, manoeuvre: (σ, σ̇)
  detail::PolyKalman<2, 1> clock_;  // the along-track map's reference: σ at near-constant speed
  int clock_misses_ = 0;
  double coast_phase_ = 0.0;  // the recent mean of the clock's innovations (kCoastPhaseAverage)
  std::array<double, 2> mu_{0.5, 0.5};
  double rate_per_s_;
  bool arc_running_ = false;
  core::Ticks t_arc_ = 0;
  double sigma2_ = 0.0;
  int off_path_ = 0;
  int learn_outliers_ = 0;     // consecutive measurements far from the inner filter (learning)
  int reversal_votes_ = 0;     // consecutive measurements moving against the trail (learning)
  double resume_speed_ = 0.0;  // u̇ to restart the arc filter with (after reacquire())

  struct Pending {  // a prediction waiting for the measurement of its target time
    core::Ticks t_target = 0;
    Vec3 inner = Vec3::Zero();
    Vec3 path = Vec3::Zero();
    bool has_path = false;
  };
  std::array<Pending, 64> pending_{};  // ring: > kScoreHorizonS at 60 Hz
  std::size_t pending_head_ = 0, pending_count_ = 0;
  double mse_inner_ = 0.0, mse_path_ = 0.0;  // exponential averages of squared errors
  int path_scores_ = 0;
};

}  // namespace

std::unique_ptr<TrackingFilter> make_best_filter(const FilterParams& params) {
  detail::ParamReader r("best", params);
  BestParams p;
  p.node_m = r.get("node_m", p.node_m, 0.001, 0.05);
  p.gate_m = r.get("gate_m", p.gate_m, 0.001, 0.5);
  p.min_lap_m = r.get("min_lap_m", p.min_lap_m, 0.1, 100.0);
  p.kernel_m = r.get("kernel_m", p.kernel_m, 0.001, 0.2);
  p.q_steady = r.get("q_steady", p.q_steady, 0.0, 1e3, true);
  p.q_manoeuvre = r.get("q_manoeuvre", p.q_manoeuvre, 0.0, 1e3, true);
  p.p_stay = r.get("p_stay", p.p_stay, 0.5, 1.0, false, true);
  p.r_m = r.get("r_m", p.r_m, 0.0, 1.0, true);
  p.max_path_m = r.get("max_path_m", p.max_path_m, 0.5, 1000.0);
  p.fit_m = r.get("fit_m", p.fit_m, 0.0, 0.5);
  p.ctrv_q_a = r.get("ctrv_q_a", p.ctrv_q_a, 0.0, 1e6, true);
  p.ctrv_q_w = r.get("ctrv_q_w", p.ctrv_q_w, 0.0, 1e6, true);
  p.inner_local = r.get("inner_local", 0.0, 0.0, 1.0) != 0.0;
  p.local = detail::read_local_params(r, "local_");
  r.finish();
  if (p.min_lap_m <= 2.0 * p.gate_m)
    throw core::Error("--param", "min_lap_m", "a shortest lap longer than twice gate_m");
  return std::make_unique<BestFilter>(p);
}

}  // namespace trackgrasp::tracking

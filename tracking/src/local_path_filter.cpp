// `local`: the first-sight predictor (local_path_filter.hpp).
#include "local_path_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include "ctrv_filter.hpp"
#include "filters_internal.hpp"

namespace trackgrasp::tracking::detail {
namespace {

using core::Vec3;

constexpr std::size_t kMaxPoints = 512;  // the ring (the window is ≤ max_window_s of it)
constexpr std::size_t kMaxGrid = 512;    // arc-length grid nodes of one fit
constexpr double kGridStepM = 0.002;     // the grid's spacing (larger when the window is long)
constexpr int kMinGaussNewtonPoints = 6;
constexpr int kFirstFitSteps = 4;              // Gauss–Newton steps of the first fit (later: one)
constexpr double kSigmaFloorM = 2e-4;          // σ̂ never below this
constexpr double kCurvaturePriorSigma = 50.0;  // κ0's prior about 0 (1/m): only a damping
// The junction cut (junction_sigmas > 0): the CUSUM's allowance per measurement (σ̂), the σ̂ it
// never divides by less than (m), the speed below which it does not watch (m/s), and the
// points a cut window keeps however recent the junction (0.2 s at 60 Hz).
constexpr double kJunctionDrift = 0.5;
constexpr double kJunctionSigmaFloorM = 5e-4;
constexpr double kJunctionMinSpeedMps = 0.05;
constexpr std::size_t kMinPointsAfterCut = 12;
// Step damping (Levenberg): a stopped train leaves θ0 and κ0 unobserved; these keep one step
// from throwing them (rad, 1/m).
constexpr double kHeadingStepSigma = 0.3;
constexpr double kCurvatureStepSigma = 5.0;

Eigen::Vector2d unit(double theta) { return {std::cos(theta), std::sin(theta)}; }
Eigen::Vector2d normal(double theta) { return {-std::sin(theta), std::cos(theta)}; }

}  // namespace

LocalPathFilter::LocalPathFilter(const LocalPathParams& p) : p_(p) {
  ring_.reserve(kMaxPoints);
  grid_.reserve(kMaxGrid + 2);
  reset();
}

void LocalPathFilter::reset() {
  ring_.clear();
  grid_.clear();
  has_last_ = fitted_ = false;
  q_.setZero();
  cov_.setZero();
  z0_ = vz_ = 0.0;
  sigma_ = p_.r_m;
  fit_points_ = 0;
  cusum_pos_ = cusum_neg_ = 0.0;
  has_cut_ = false;
}

void LocalPathFilter::watch_for_junction(core::Ticks t, const Vec3& z) {
  // A two-sided CUSUM of the new measurement's cross-track innovation against the fit carried
  // to it, in units of the fit's σ̂: a junction (a step in κ) makes it one-signed. Crossing
  // junction_sigmas cuts the window at the tick the crossing sum started from.
  if (p_.junction_sigmas <= 0.0 || !fitted_ || fit_points_ < kMinGaussNewtonPoints) return;
  if (std::abs(q_(5)) < kJunctionMinSpeedMps) {  // a (near) stop: no heading to be across
    cusum_pos_ = cusum_neg_ = 0.0;
    return;
  }
  const FilterOutput o = predict(t);
  const double e = (z.head<2>() - o.p_W.head<2>()).dot(normal(o.heading_rad));
  const double u = e / std::max(sigma_, kJunctionSigmaFloorM);
  if (cusum_pos_ == 0.0) pos_start_ = t;
  if (cusum_neg_ == 0.0) neg_start_ = t;
  cusum_pos_ = std::max(0.0, cusum_pos_ + u - kJunctionDrift);
  cusum_neg_ = std::max(0.0, cusum_neg_ - u - kJunctionDrift);
  if (cusum_pos_ > p_.junction_sigmas || cusum_neg_ > p_.junction_sigmas) {
    t_cut_ = cusum_pos_ > p_.junction_sigmas ? pos_start_ : neg_start_;
    has_cut_ = true;
    cusum_pos_ = cusum_neg_ = 0.0;
  }
}

void LocalPathFilter::push(core::Ticks t, const Vec3& p) {
  if (ring_.size() == kMaxPoints) ring_.erase(ring_.begin());
  ring_.push_back({0.0, t, p});
  // Points older than the longest window are never used again.
  const core::Ticks oldest = t - core::seconds_to_ticks(p_.max_window_s);
  std::size_t k = 0;
  while (k + 1 < ring_.size() && ring_[k].t < oldest) ++k;
  if (k > 0) ring_.erase(ring_.begin(), ring_.begin() + static_cast<std::ptrdiff_t>(k));
}

template <class Get>
auto LocalPathFilter::fit_line(std::size_t first, Get value) const {
  // value(τ) = a + b·τ by least squares over ring_[first..]; b = 0 when the τ are all equal.
  using V = decltype(value(ring_.front()));
  double s0 = 0, s1 = 0, s2 = 0;
  V m0 = value(ring_.front()) * 0.0, m1 = m0;
  for (std::size_t i = first; i < ring_.size(); ++i) {
    const double tau = ring_[i].tau;
    const V x = value(ring_[i]);
    s0 += 1;
    s1 += tau;
    s2 += tau * tau;
    m0 += x;
    m1 += tau * x;
  }
  const double det = s0 * s2 - s1 * s1;
  const V b = det > 1e-12 ? V((s0 * m1 - s1 * m0) / det) : V(m0 * 0.0);
  return std::pair<V, V>(V((m0 - s1 * b) / s0), b);
}

std::size_t LocalPathFilter::window_begin() const {
  const double speed = fitted_ ? std::abs(q_(5)) : 0.0;
  const double span =
      std::clamp(p_.window_m / std::max(speed, 1e-3), p_.min_window_s, p_.max_window_s);
  std::size_t first = ring_.size() - 1;
  while (first > 0 && ring_[first - 1].tau >= -span) --first;
  if (has_cut_) {  // nothing from before the last junction, but at least kMinPointsAfterCut
    std::size_t cut = first;
    while (cut < ring_.size() && ring_[cut].t < t_cut_) ++cut;
    cut = std::min(cut, ring_.size() > kMinPointsAfterCut ? ring_.size() - kMinPointsAfterCut : 0);
    first = std::max(first, cut);
  }
  return first;
}

void LocalPathFilter::start_line_fit(std::size_t first) {
  // A straight line at constant speed through the window: p = p0 + v·τ (least squares).
  const auto [p0, v] =
      fit_line(first, [](const Sample& x) -> Eigen::Vector2d { return x.p.head<2>(); });
  q_.setZero();
  q_(0) = p0.x();
  q_(1) = p0.y();
  q_(2) = std::atan2(v.y(), v.x());
  q_(5) = v.norm();
}

void LocalPathFilter::carry_forward(core::Ticks t_new) {
  // The previous fit moved to the new reference instant: the same curve, seen from s(τ).
  const double tau = seconds_between(t_ref_, t_new);
  const double s = arc_at(tau);
  const CurvePoint c = integrate_to(s, false);
  q_(0) += c.p.x();
  q_(1) += c.p.y();
  q_(2) = c.theta;
  q_(3) += q_(4) * s;
  q_(5) += q_(6) * tau;
  z0_ += vz_ * tau;
}

LocalPathFilter::CurvePoint LocalPathFilter::integrate_to(double s, bool clamp) const {
  // Trapezoid rule in steps of ≤ kGridStepM (heading changes ≤ 0.03 rad a step at 15 1/m).
  const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(s) / kGridStepM)));
  const double h = s / steps;
  const double k_max = p_.max_curvature_1pm;
  const auto kappa = [&](double u) {
    const double k = q_(3) + q_(4) * u;
    return clamp ? std::clamp(k, -k_max, k_max) : k;
  };
  CurvePoint c;
  double theta = q_(2), u = 0.0;
  for (int j = 0; j < steps; ++j) {
    const double k_a = kappa(u), k_b = kappa(u + h);
    const double theta_b = theta + 0.5 * h * (k_a + k_b);
    const Eigen::Vector2d na = normal(theta), nb = normal(theta_b);
    c.p += 0.5 * h * (unit(theta) + unit(theta_b));
    c.n1 += 0.5 * h * (u * na + (u + h) * nb);
    c.n2 += 0.25 * h * (u * u * na + (u + h) * (u + h) * nb);
    theta = theta_b;
    u += h;
  }
  c.theta = theta;
  return c;
}

void LocalPathFilter::build_grid(std::size_t first) {
  // The curve's integrals at s = k·h, k from below the window's lowest s to above its highest,
  // accumulated outward from s = 0 (where they are 0) by the trapezoid rule.
  double lo = 0.0, hi = 0.0;
  for (std::size_t i = first; i < ring_.size(); ++i) {
    const double s = arc_at(ring_[i].tau);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  grid_h_ = std::max(kGridStepM, (hi - lo) / static_cast<double>(kMaxGrid - 4));
  const long k_lo = static_cast<long>(std::floor(lo / grid_h_)) - 1;
  const long k_hi = static_cast<long>(std::ceil(hi / grid_h_)) + 1;
  grid_.assign(static_cast<std::size_t>(k_hi - k_lo + 1), CurvePoint{});
  grid_s0_ = static_cast<double>(k_lo) * grid_h_;
  grid_zero_ = static_cast<std::size_t>(-k_lo);
  const auto theta_at = [&](double u) { return q_(2) + q_(3) * u + 0.5 * q_(4) * u * u; };
  const auto fill = [&](std::size_t from, std::size_t to) {
    const double u_a = grid_s0_ + static_cast<double>(from) * grid_h_;
    const double u_b = grid_s0_ + static_cast<double>(to) * grid_h_;
    const double h = u_b - u_a;
    const double ta = theta_at(u_a), tb = theta_at(u_b);
    const CurvePoint& a = grid_[from];
    CurvePoint& b = grid_[to];
    b.theta = tb;
    b.p = a.p + 0.5 * h * (unit(ta) + unit(tb));
    b.n1 = a.n1 + 0.5 * h * (u_a * normal(ta) + u_b * normal(tb));
    b.n2 = a.n2 + 0.25 * h * (u_a * u_a * normal(ta) + u_b * u_b * normal(tb));
  };
  grid_[grid_zero_].theta = q_(2);
  for (std::size_t k = grid_zero_; k + 1 < grid_.size(); ++k) fill(k, k + 1);
  for (std::size_t k = grid_zero_; k > 0; --k) fill(k, k - 1);
}

LocalPathFilter::CurvePoint LocalPathFilter::grid_at(double s) const {
  const double x = (s - grid_s0_) / grid_h_;
  const auto k = std::clamp<std::size_t>(static_cast<std::size_t>(std::max(0.0, std::floor(x))), 0,
                                         grid_.size() - 2);
  const double f = x - static_cast<double>(k);
  const CurvePoint &a = grid_[k], &b = grid_[k + 1];
  CurvePoint c;
  c.p = a.p + f * (b.p - a.p);
  c.n1 = a.n1 + f * (b.n1 - a.n1);
  c.n2 = a.n2 + f * (b.n2 - a.n2);
  c.theta = q_(2) + q_(3) * s + 0.5 * q_(4) * s * s;
  return c;
}

void LocalPathFilter::gauss_newton_step(std::size_t first) {
  build_grid(first);
  ParamMatrix A = ParamMatrix::Zero();
  ParamVector b = ParamVector::Zero();
  double rss = 0.0;
  const Eigen::Vector2d p0(q_(0), q_(1));
  for (std::size_t i = first; i < ring_.size(); ++i) {
    const double tau = ring_[i].tau;
    const CurvePoint c = grid_at(arc_at(tau));
    const Eigen::Vector2d r = ring_[i].p.head<2>() - (p0 + c.p);
    const Eigen::Vector2d t = unit(c.theta);
    Eigen::Matrix<double, 2, kParams> J;
    J << Eigen::Matrix2d::Identity(), Eigen::Vector2d(-c.p.y(), c.p.x()), c.n1, c.n2, t * tau,
        t * (0.5 * tau * tau);
    A.noalias() += J.transpose() * J;
    b.noalias() += J.transpose() * r;
    rss += r.squaredNorm();
  }
  // Priors (κ0 weakly, κ1 and a about 0) and the step damping, in units of the noise.
  const double s2 = std::max(sigma_, kSigmaFloorM) * std::max(sigma_, kSigmaFloorM);
  const ParamVector prior =
      (ParamVector() << 0, 0, 0, 1.0 / (kCurvaturePriorSigma * kCurvaturePriorSigma),
       1.0 / (p_.curvature_rate_sigma * p_.curvature_rate_sigma), 0,
       1.0 / (p_.accel_sigma * p_.accel_sigma))
          .finished() *
      s2;
  ParamVector damping = ParamVector::Zero();
  damping(2) = s2 / (kHeadingStepSigma * kHeadingStepSigma);
  damping(3) = s2 / (kCurvatureStepSigma * kCurvatureStepSigma);
  A += (prior + damping).asDiagonal();
  b -= prior.cwiseProduct(q_);
  const Eigen::LDLT<ParamMatrix> ldlt(A);
  const ParamVector delta = ldlt.solve(b);
  if (!delta.allFinite()) return;
  q_ += delta;
  q_(2) = wrap_angle(q_(2));
  const int n = static_cast<int>(ring_.size() - first);
  fit_points_ = n;
  const double rss_after = std::max(0.0, rss - delta.dot(b));
  const int dof = std::max(1, 2 * n - kParams);
  sigma_ = std::max(kSigmaFloorM, std::sqrt(rss_after / dof));
  cov_ = (sigma_ * sigma_) * ldlt.solve(ParamMatrix::Identity());
}

void LocalPathFilter::fit_height(std::size_t first) {
  std::tie(z0_, vz_) = fit_line(first, [](const Sample& x) { return x.p.z(); });
}

void LocalPathFilter::update(core::Ticks t, const std::optional<Vec3>& z) {
  check_update(name(), t_last_, has_last_, t, z);
  has_last_ = true;
  t_last_ = t;
  if (!z) return;
  if (!ring_.empty() && seconds_between(ring_.back().t, t) > kMaxCoastS) reset(), has_last_ = true;
  watch_for_junction(t, *z);
  push(t, *z);
  if (fitted_) carry_forward(t);
  t_ref_ = t;
  for (Sample& s : ring_) s.tau = seconds_between(t_ref_, s.t);
  const std::size_t first = window_begin();
  fit_height(first);
  if (!fitted_) {
    if (ring_.size() - first < 2) return;
    start_line_fit(first);
    fitted_ = true;
  }
  if (static_cast<int>(ring_.size() - first) < kMinGaussNewtonPoints) return;
  const int steps = fit_points_ == 0 ? kFirstFitSteps : 1;
  for (int k = 0; k < steps; ++k) gauss_newton_step(first);
}

FilterOutput LocalPathFilter::predict(core::Ticks t_future) const {
  FilterOutput out;
  if (ring_.empty()) return out;
  out.initialised = true;
  if (!fitted_) {
    out.p_W = ring_.back().p;
    return out;
  }
  const double tau = seconds_between(t_ref_, t_future);
  const CurvePoint c = integrate_to(arc_at(tau), true);
  const double speed = q_(5) + q_(6) * tau;
  const Eigen::Vector2d t = unit(c.theta);
  out.p_W = Vec3(q_(0) + c.p.x(), q_(1) + c.p.y(), z0_ + vz_ * tau);
  out.v_W = Vec3(speed * t.x(), speed * t.y(), vz_);
  out.heading_rad = std::atan2(out.v_W.y(), out.v_W.x());
  if (std::abs(speed) >= kMinSpeedMps) {
    const double s = arc_at(tau);
    const double k = std::clamp(q_(3) + q_(4) * s, -p_.max_curvature_1pm, p_.max_curvature_1pm);
    out.curvature_1pm = speed > 0.0 ? k : -k;  // along the motion
  }
  if (fit_points_ > 0) {
    Eigen::Matrix<double, 2, kParams> J;
    J << Eigen::Matrix2d::Identity(), Eigen::Vector2d(-c.p.y(), c.p.x()), c.n1, c.n2, t * tau,
        t * (0.5 * tau * tau);
    const Eigen::Matrix<double, 1, kParams> g = normal(c.theta).transpose() * J;
    out.sigma_cross_m = std::sqrt(std::max(0.0, (g * cov_ * g.transpose())(0, 0)));
  }
  return out;
}

namespace {
constexpr double kScoreHorizonS = 0.35;  // the system's look-ahead (issue 4), as `best`'s
constexpr double kScoreAverage = 0.02;   // weight of a new squared error (~0.8 s memory)
constexpr int kMinScores = 30;           // scores before the blend trusts a window's record
constexpr std::array<double, LocalBank::kWindows> kWindowScale = {0.5, 1.0, 2.0};

LocalPathParams scaled(LocalPathParams p, double k) {
  p.window_m *= k;
  p.min_window_s = std::min(p.min_window_s * k, p.max_window_s);
  return p;
}

/// Member k's parameters: window kWindowScale[k mod 3]; the clothoid prior from k = 3 on.
LocalPathParams member_params(const LocalPathParams& p, std::size_t k) {
  LocalPathParams m = scaled(p, kWindowScale[k % LocalBank::kWindows]);
  if (k >= LocalBank::kWindows && p.clothoid_rate_sigma > 0.0)
    m.curvature_rate_sigma = p.clothoid_rate_sigma;
  return m;
}
}  // namespace

LocalBank::LocalBank(const LocalPathParams& p)
    : p_(p),
      members_{Member{LocalPathFilter(member_params(p, 0))},
               Member{LocalPathFilter(member_params(p, 1))},
               Member{LocalPathFilter(member_params(p, 2))},
               Member{LocalPathFilter(member_params(p, 3))},
               Member{LocalPathFilter(member_params(p, 4))},
               Member{LocalPathFilter(member_params(p, 5))}},
      count_(p.clothoid_rate_sigma > 0.0 ? kMaxMembers : kWindows) {
  reset();
}

void LocalBank::reset() {
  for (Member& m : members()) {
    m.filter.reset();
    m.head = m.count = 0;
    m.mse = m.mse_cross = p_.r_m * p_.r_m;
    m.scores = 0;
  }
}

void LocalBank::score(Member& m, core::Ticks t, const Vec3& z) {
  const core::Ticks half_cycle = core::kTicksPerCycle / 2;
  while (m.count > 0) {
    const Pending& p = m.pending[m.head];
    if (p.t_target > t + half_cycle) break;
    if (p.t_target >= t - half_cycle) {
      const Vec3 e = p.p - z;
      const double cross = e.head<2>().dot(normal(p.heading_rad));
      m.mse = (1.0 - kScoreAverage) * m.mse + kScoreAverage * e.squaredNorm();
      m.mse_cross = (1.0 - kScoreAverage) * m.mse_cross + kScoreAverage * cross * cross;
      ++m.scores;
    }
    m.head = (m.head + 1) % m.pending.size();
    --m.count;
  }
  if (m.count == m.pending.size()) {  // full (measurements much faster than 60 Hz)
    m.head = (m.head + 1) % m.pending.size();
    --m.count;
  }
}

void LocalBank::update(core::Ticks t, const std::optional<Vec3>& z) {
  for (Member& m : members()) {
    m.filter.update(t, z);
    if (!z) continue;
    if (m.filter.window_points() == 0) m.scores = 0;  // restarted after a long gap
    score(m, t, *z);
    const core::Ticks target = t + core::seconds_to_ticks(kScoreHorizonS);
    const FilterOutput o = m.filter.predict(target);
    Pending& slot = m.pending[(m.head + m.count) % m.pending.size()];
    ++m.count;
    slot = {target, o.p_W, o.heading_rad};
  }
}

std::array<double, LocalBank::kMaxMembers> LocalBank::weights() const {
  std::array<double, kMaxMembers> w{};
  bool scored = true;
  for (const Member& m : members()) scored = scored && m.scores >= kMinScores;
  if (!scored) {
    w[1] = 1.0;  // the middle window until every member has a record
    return w;
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < count_; ++k) sum += w[k] = 1.0 / std::max(members_[k].mse, 1e-12);
  for (double& x : w) x /= sum;
  return w;
}

FilterOutput LocalBank::predict(core::Ticks t_future) const {
  const std::array<double, kMaxMembers> w = weights();
  FilterOutput out;
  double mse_cross = 0.0, noise = 0.0;
  bool scored = true;
  for (std::size_t k = 0; k < count_; ++k) {
    if (w[k] == 0.0) continue;
    const FilterOutput o = members_[k].filter.predict(t_future);
    if (!o.initialised) return o;
    out.initialised = true;
    out.p_W += w[k] * o.p_W;
    out.v_W += w[k] * o.v_W;
    out.curvature_1pm += w[k] * o.curvature_1pm;
    mse_cross += w[k] * members_[k].mse_cross;
    noise += w[k] * members_[k].filter.sigma_m();
    scored = scored && members_[k].scores >= kMinScores;
  }
  out.heading_rad = std::atan2(out.v_W.y(), out.v_W.x());
  if (scored) out.sigma_cross_m = std::sqrt(std::max(0.0, mse_cross - noise * noise));
  return out;
}

LocalPathParams read_local_params(ParamReader& r, const std::string& prefix) {
  LocalPathParams p;
  p.window_m = r.get(prefix + "window_m", p.window_m, 0.0, 5.0, true);
  p.min_window_s = r.get(prefix + "min_window_s", p.min_window_s, 0.05, 10.0);
  p.max_window_s = r.get(prefix + "max_window_s", p.max_window_s, p.min_window_s, 8.0);
  p.r_m = r.get(prefix + "r_m", p.r_m, 0.0, 1.0, true);
  p.curvature_rate_sigma =
      r.get(prefix + "curvature_rate_sigma", p.curvature_rate_sigma, 0.0, 1e4, true);
  p.junction_sigmas = r.get(prefix + "junction_sigmas", p.junction_sigmas, 0.0, 1e4);  // 0: off
  p.clothoid_rate_sigma =
      r.get(prefix + "clothoid_rate_sigma", p.clothoid_rate_sigma, 0.0, 1e4);  // 0: off
  p.accel_sigma = r.get(prefix + "accel_sigma", p.accel_sigma, 0.0, 100.0, true);
  p.max_curvature_1pm = r.get(prefix + "max_curvature_1pm", p.max_curvature_1pm, 0.1, 1000.0);
  return p;
}

}  // namespace trackgrasp::tracking::detail

namespace trackgrasp::tracking {

std::unique_ptr<TrackingFilter> make_local_filter(const FilterParams& params) {
  detail::ParamReader r("local", params);
  const detail::LocalPathParams p = detail::read_local_params(r, "");
  r.finish();
  return std::make_unique<detail::LocalBank>(p);
}

}  // namespace trackgrasp::tracking

// `local`, the first-sight predictor (tracking/src/local_path_filter.hpp): its clothoid fit on
// straights, circles and a clothoid, its own uncertainty, a reversal, gaps, parameters, and as
// `best`'s inner predictor.
#include "local_path_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <utility>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::tracking {
namespace {

using core::Ticks;
using core::Vec3;
using Trajectory = std::function<Vec3(double t_s)>;

constexpr double kHorizonS = 0.35;
const Ticks kHorizon = core::seconds_to_ticks(kHorizonS);

struct Scored {
  double rms_m = 0.0, heading_rms_rad = 0.0, curvature_mean = 0.0;
  double sigma_cross_mean_m = 0.0;
  int with_sigma = 0, scored = 0;
};

/// 60 Hz measurements of traj with σ per axis; the kHorizonS prediction scored after settle_s
/// against the truth (position, heading of the truth's displacement, curvature).
Scored run(TrackingFilter& f, const Trajectory& traj, double sigma_m, double duration_s,
           double settle_s = 3.0) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, sigma_m);
  Scored r;
  double e2 = 0, h2 = 0, k_sum = 0, s_sum = 0;
  for (core::Cycles k = 0; core::cycles_to_seconds(k) < duration_s; ++k) {
    const double t = core::cycles_to_seconds(k);
    const Ticks tk = core::cycles_to_ticks(k);
    f.update(tk, traj(t) + Vec3(n(rng), n(rng), 0.0));
    if (t < settle_s) continue;
    const FilterOutput o = f.predict(tk + kHorizon);
    EXPECT_TRUE(o.initialised);
    EXPECT_TRUE(o.p_W.allFinite() && o.v_W.allFinite() && std::isfinite(o.heading_rad));
    const Vec3 truth = traj(t + kHorizonS);
    const Vec3 d = traj(t + kHorizonS + 1e-3) - traj(t + kHorizonS - 1e-3);
    e2 += (o.p_W - truth).squaredNorm();
    const double dh = std::remainder(o.heading_rad - std::atan2(d.y(), d.x()), 2 * M_PI);
    h2 += dh * dh;
    k_sum += o.curvature_1pm;
    if (o.sigma_cross_m >= 0.0) {
      s_sum += o.sigma_cross_m;
      ++r.with_sigma;
    }
    ++r.scored;
  }
  r.rms_m = std::sqrt(e2 / r.scored);
  r.heading_rms_rad = std::sqrt(h2 / r.scored);
  r.curvature_mean = k_sum / r.scored;
  r.sigma_cross_mean_m = r.with_sigma ? s_sum / r.with_sigma : -1.0;
  return r;
}

Vec3 straight(double t) { return Vec3(0.5, -0.2, 0.03) + 0.2 * t * Vec3(0.6, 0.8, 0.0); }

Trajectory circle(double radius, double speed, bool left = true) {
  return [=](double t) {
    const double a = speed * t / radius;
    return Vec3(0.6 + radius * std::sin(a), (left ? 1 : -1) * radius * (1 - std::cos(a)), 0.02);
  };
}

TEST(LocalPathFilter, NoiseFreeStraightAndCircleAreExact) {
  auto f = make_filter("local");
  EXPECT_EQ(f->name(), "local");
  const Scored s = run(*f, straight, 0.0, 6.0);
  EXPECT_LT(s.rms_m, 1e-4);
  EXPECT_LT(s.heading_rms_rad, 1e-3);
  f->reset();
  const Scored c = run(*f, circle(0.15, 0.2), 0.0, 6.0);
  EXPECT_LT(c.rms_m, 5e-4);                       // the circle is in the model
  EXPECT_NEAR(c.curvature_mean, 1 / 0.15, 0.05);  // 6.67 1/m, turning left
  f->reset();
  const Scored cw = run(*f, circle(0.15, 0.2, false), 0.0, 6.0);
  EXPECT_NEAR(cw.curvature_mean, -1 / 0.15, 0.05);
}

/// Curvature rising linearly along the path from 0, κ = c·s (1/m² for c), at speed v.
Trajectory clothoid(double c, double v) {
  return [=](double t) {
    constexpr double h = 1e-4;
    const double s_end = v * t;
    Vec3 p(0.5, 0.0, 0.02);
    for (double s = 0; s < s_end; s += h) {
      const double th = 0.5 * c * (s + 0.5 * h) * (s + 0.5 * h);
      p += std::min(h, s_end - s) * Vec3(std::cos(th), std::sin(th), 0.0);
    }
    return p;
  };
}

TEST(LocalPathFilter, ClothoidIsInTheModel) {
  // c = 20 1/m² (0 → 8 1/m over 0.4 m).
  auto f = make_filter("local");
  const Scored r = run(*f, clothoid(20.0, 0.2), 0.0, 2.0, 1.0);
  EXPECT_LT(r.rms_m, 2e-3);
  EXPECT_LT(r.heading_rms_rad, 0.02);
}

TEST(LocalPathFilter, ClothoidMembersFollowACurvatureThatKeepsChanging) {
  // A near-arc prior on κ1 (σ 1 1/m², first_sight's) fits a window of a clothoid (c = 25 1/m²,
  // a random track's, 10 cm/s, σ 1 mm) as an arc and lags its heading; clothoid members
  // (clothoid_rate_sigma 30) beside the arc ones win the blend there and take most of the lag.
  const FilterParams arcs = {{"curvature_rate_sigma", 1.0}};
  FilterParams both = arcs;
  both["clothoid_rate_sigma"] = 30.0;
  auto near_arcs = make_filter("local", arcs);
  auto with_clothoids = make_filter("local", both);
  const Scored a = run(*near_arcs, clothoid(25.0, 0.1), 0.001, 5.0, 2.0);
  const Scored b = run(*with_clothoids, clothoid(25.0, 0.1), 0.001, 5.0, 2.0);
  EXPECT_LT(b.heading_rms_rad, 0.7 * a.heading_rms_rad);
  EXPECT_LT(b.rms_m, a.rms_m);
  EXPECT_THROW(make_filter("local", {{"clothoid_rate_sigma", -1.0}}), core::Error);
  EXPECT_NO_THROW(make_filter("local", {{"clothoid_rate_sigma", 0.0}}));  // off
  EXPECT_NO_THROW(make_filter("best", {{"inner_local", 1.0}, {"local_clothoid_rate_sigma", 0.0}}));
}

TEST(LocalPathFilter, NoisyTracksAndReportsItsUncertainty) {
  // σ 2 mm per axis on a 0.3 m circle: the 0.35 s prediction within a few mm and a few degrees,
  // better than ctrv's along the slow train's path, and, once every window has a record, a
  // cross-track σ of the size of the prediction's actual error.
  for (const double speed : {0.1, 0.3}) {
    auto f = make_filter("local");
    auto ctrv = make_filter("ctrv");
    const Scored r = run(*f, circle(0.3, speed), 0.002, 20.0);
    const Scored c = run(*ctrv, circle(0.3, speed), 0.002, 20.0);
    EXPECT_LT(r.rms_m, 0.006) << speed;
    EXPECT_LT(r.heading_rms_rad, 4.0 * M_PI / 180.0) << speed;
    if (speed < 0.2) {
      EXPECT_LT(r.rms_m, c.rms_m);
    }
    EXPECT_GT(r.with_sigma, r.scored * 9 / 10) << speed;
    EXPECT_GT(r.sigma_cross_mean_m, 0.5 * r.rms_m) << speed;
    EXPECT_LT(r.sigma_cross_mean_m, 2.0 * r.rms_m) << speed;
  }
}

TEST(LocalPathFilter, SigmaIsMissingUntilScoredAndGrowsAtAJunction) {
  auto f = make_filter("local");
  f->update(0, Vec3(0.5, 0, 0));
  EXPECT_EQ(f->predict(kHorizon).sigma_cross_m, -1.0);
  f->reset();
  // A straight, then a circle of radius 0.1 m: the scored σ after the junction (the 0.35 s
  // predictions made on the straight went off) is well above the straight's.
  constexpr double v = 0.2, r = 0.1, t_j = 4.0;
  const Trajectory junction = [&](double t) {
    if (t <= t_j) return Vec3(0.5 + v * t, 0.0, 0.02);
    const double a = v * (t - t_j) / r;
    return Vec3(0.5 + v * t_j + r * std::sin(a), r * (1 - std::cos(a)), 0.02);
  };
  double on_straight = -1.0, after = 0.0;
  for (core::Cycles k = 0; core::cycles_to_seconds(k) < t_j + 0.8; ++k) {
    const double t = core::cycles_to_seconds(k);
    f->update(core::cycles_to_ticks(k), junction(t));
    const double s = f->predict(core::cycles_to_ticks(k) + kHorizon).sigma_cross_m;
    if (std::abs(t - (t_j - 0.05)) < 0.5 / 60) on_straight = s;
    after = std::max(after, s);
  }
  EXPECT_GE(on_straight, 0.0);
  EXPECT_LT(on_straight, 1e-3);
  EXPECT_GT(after, 5e-3);
}

/// Heading RMS (rad) of the filter's prediction for now, over the 1.5 s after a straight meets
/// a circle of radius 0.15 m at t = 3 s, at 20 cm/s with σ 1 mm; its largest error too.
std::pair<double, double> heading_after_junction(TrackingFilter& f) {
  constexpr double v = 0.2, r = 0.15, t_j = 3.0;
  const auto heading = [&](double t) { return t <= t_j ? 0.0 : v * (t - t_j) / r; };
  const Trajectory junction = [&](double t) {
    if (t <= t_j) return Vec3(0.4 + v * t, -0.1, 0.02);
    return Vec3(0.4 + v * t_j + r * std::sin(heading(t)), -0.1 + r * (1 - std::cos(heading(t))),
                0.02);
  };
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 0.001);
  double h2 = 0.0, worst = 0.0;
  int count = 0;
  for (core::Cycles k = 0; core::cycles_to_seconds(k) < t_j + 1.5; ++k) {
    const double t = core::cycles_to_seconds(k);
    f.update(core::cycles_to_ticks(k), junction(t) + Vec3(n(rng), n(rng), 0.0));
    if (t < t_j) continue;
    const double e =
        std::remainder(f.predict(core::cycles_to_ticks(k)).heading_rad - heading(t), 2 * M_PI);
    h2 += e * e;
    worst = std::max(worst, std::abs(e));
    ++count;
  }
  return {std::sqrt(h2 / count), worst};
}

TEST(LocalPathFilter, TheJunctionCutForgetsTheStraightSooner) {
  // first_sight's windows (0.25 m, at least 1 s, κ1 prior σ 1): without the cut the fit drags
  // the straight into the bend for the window's length; with it the window restarts at the
  // junction.
  const FilterParams set = {
      {"window_m", 0.25}, {"min_window_s", 1.0}, {"curvature_rate_sigma", 1.0}};
  FilterParams cut = set;
  cut["junction_sigmas"] = 11.0;
  auto plain = make_filter("local", set);
  auto with_cut = make_filter("local", cut);
  const auto [plain_rms, plain_worst] = heading_after_junction(*plain);
  const auto [cut_rms, cut_worst] = heading_after_junction(*with_cut);
  EXPECT_LT(cut_rms, 0.7 * plain_rms);
  EXPECT_LT(cut_worst, plain_worst);
  // On a plain straight the cut never fires: the same predictions as without it.
  auto a = make_filter("local", set);
  auto b = make_filter("local", cut);
  const Scored sa = run(*a, straight, 0.001, 6.0);
  const Scored sb = run(*b, straight, 0.001, 6.0);
  EXPECT_NEAR(sb.heading_rms_rad, sa.heading_rms_rad, 0.2 * sa.heading_rms_rad);
  EXPECT_THROW(make_filter("local", {{"junction_sigmas", -1.0}}), core::Error);
}

TEST(LocalPathFilter, ReversalGapsAndStopsStayFinite) {
  auto f = make_filter("local");
  const Trajectory back_and_forth = [](double t) {
    const double s = 0.3 * std::sin(0.5 * t);  // ±0.15 m/s, reversing every 2π s
    return Vec3(0.5 + s, 0.1 * s, 0.0);
  };
  for (core::Cycles k = 0; k < 60 * 20; ++k) {
    if (k % 200 > 150) {
      f->update(core::cycles_to_ticks(k), std::nullopt);  // a gap
    } else {
      f->update(core::cycles_to_ticks(k), back_and_forth(core::cycles_to_seconds(k)));
    }
    const FilterOutput o = f->predict(core::cycles_to_ticks(k) + kHorizon);
    ASSERT_TRUE(o.p_W.allFinite() && o.v_W.allFinite() && std::isfinite(o.heading_rad) &&
                std::isfinite(o.curvature_1pm) && std::isfinite(o.sigma_cross_m))
        << k;
  }
  // A train standing still: the prediction stays where it stands.
  f->reset();
  for (core::Cycles k = 0; k < 120; ++k) f->update(core::cycles_to_ticks(k), Vec3(0.4, 0.2, 0));
  EXPECT_LT((f->predict(core::cycles_to_ticks(119) + kHorizon).p_W - Vec3(0.4, 0.2, 0)).norm(),
            1e-3);
}

TEST(LocalPathFilter, ParametersAreCheckedAndForwardedByBest) {
  EXPECT_NO_THROW(make_filter("local", {{"window_m", 0.3}, {"max_curvature_1pm", 10}}));
  EXPECT_THROW(make_filter("local", {{"window_m", 0.0}}), core::Error);
  EXPECT_THROW(make_filter("local", {{"min_window_s", 3.0}, {"max_window_s", 2.0}}), core::Error);
  EXPECT_THROW(make_filter("local", {{"bogus", 1.0}}), core::Error);
  EXPECT_THROW(make_filter("best", {{"inner_local", 2.0}}), core::Error);
  EXPECT_NO_THROW(make_filter("best", {{"inner_local", 1.0}, {"local_window_m", 0.3}}));
  // `best` with its inner `local`: before a lap is learned its output is `local`'s.
  auto best = make_filter("best", {{"inner_local", 1.0}});
  auto local = make_filter("local");
  for (core::Cycles k = 0; k < 120; ++k) {
    const Vec3 p = straight(core::cycles_to_seconds(k));
    best->update(core::cycles_to_ticks(k), p);
    local->update(core::cycles_to_ticks(k), p);
  }
  const Ticks t = core::cycles_to_ticks(119) + kHorizon;
  EXPECT_EQ(best->predict(t).p_W, local->predict(t).p_W);
  EXPECT_EQ(best->predict(t).sigma_cross_m, local->predict(t).sigma_cross_m);
}

TEST(LocalPathFilter, DeterministicAndNoWindowBeyondMaxWindow) {
  detail::LocalPathParams p;
  detail::LocalPathFilter a(p), b(p);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.002);
  for (core::Cycles k = 0; k < 600; ++k) {
    const Vec3 z = straight(core::cycles_to_seconds(k)) + Vec3(n(rng), n(rng), 0);
    a.update(core::cycles_to_ticks(k), z);
    b.update(core::cycles_to_ticks(k), z);
  }
  EXPECT_EQ(a.predict(core::cycles_to_ticks(700)).p_W, b.predict(core::cycles_to_ticks(700)).p_W);
  // 0.2 m at 0.2 m/s is 1 s of points: about 60, never more than max_window_s (2.5 s) of them.
  EXPECT_GE(a.window_points(), 55);
  EXPECT_LE(a.window_points(), 61);
  EXPECT_GT(a.sigma_m(), 0.001);
  EXPECT_LT(a.sigma_m(), 0.003);
}

}  // namespace
}  // namespace trackgrasp::tracking

// `best` (tracking/src/best_filter.cpp): identical to its inner ctrv until the lap closes,
// then far better on a closed path; reversal, gaps, a moved path; no allocation; determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bench/alloc_counter.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/filter.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::tracking {
namespace {

using core::Ticks;
using core::Vec3;

constexpr Ticks kHorizon = 35 * core::kTicksPerSecond / 100;

/// The oval (straights 0.5 m, radius 0.3 m), flat; s(t) given by `distance`.
struct Oval {
  world::Track track{[] {
    world::TrackParams p;
    p.straight_m = 0.5;
    p.radius_m = 0.3;
    p.centre_W = Vec3(0.58, 0.0, 0.01);
    return p;
  }()};
  Vec3 offset = Vec3::Zero();
  Vec3 at(double s) const { return track.at(s).p_W + offset; }
};

/// The paper's track (the default scenario's): 0.3 m straights, 0.15 m bends, a 1.54 m lap.
world::Track paper_track() {
  world::TrackParams tp;
  tp.straight_m = 0.3;
  tp.radius_m = 0.15;
  tp.centre_W = Vec3(0.58, 0.0, 0.01);
  return world::Track(tp);
}

const FilterParams kInnerCtrv = {{"q_a", 1e-5}, {"q_w", 0.3}, {"r_m", 0.005}};

TEST(BestFilter, UntilTheLapClosesItIsExactlyItsInnerCtrv) {
  const Oval oval;
  auto best = make_filter("best");
  auto ctrv = make_filter("ctrv", kInnerCtrv);
  // 0.3 m/s: one lap of 2.885 m takes 9.6 s; compare over the first 8 s.
  for (core::Cycles k = 0; k < 8 * 60; ++k) {
    const Ticks t = core::cycles_to_ticks(k);
    const Vec3 z = oval.at(0.3 * core::ticks_to_seconds(t));
    best->update(t, z);
    ctrv->update(t, z);
    const FilterOutput a = best->predict(t + kHorizon), b = ctrv->predict(t + kHorizon);
    ASSERT_EQ(a.p_W, b.p_W) << "cycle " << k;
    ASSERT_EQ(a.v_W, b.v_W) << "cycle " << k;
  }
}

struct Score {
  double rms_early_m = 0.0;  // first lap
  double rms_late_m = 0.0;   // after two laps
  bool finite = true;
};

Score run(const std::string& name, const FilterParams& params, double speed, double sigma,
          double duration_s, unsigned seed) {
  const Oval oval;
  auto f = make_filter(name, params);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  const double lap_s = oval.track.length_m() / speed;
  double e2_early = 0, e2_late = 0;
  int n_early = 0, n_late = 0;
  Score s;
  for (core::Cycles k = 0; core::cycles_to_seconds(k) < duration_s; ++k) {
    const Ticks t = core::cycles_to_ticks(k);
    const double ts = core::ticks_to_seconds(t);
    f->update(t, oval.at(speed * ts) + Vec3(n(rng), n(rng), 0.0));
    const FilterOutput o = f->predict(t + kHorizon);
    s.finite = s.finite && o.p_W.allFinite() && o.v_W.allFinite() &&
               std::isfinite(o.curvature_1pm) && std::isfinite(o.heading_rad);
    const double e2 = (o.p_W - oval.at(speed * core::ticks_to_seconds(t + kHorizon))).squaredNorm();
    if (ts > 2.0 && ts < lap_s) e2_early += e2, ++n_early;
    if (ts > 2.0 * lap_s) e2_late += e2, ++n_late;
  }
  s.rms_early_m = std::sqrt(e2_early / std::max(n_early, 1));
  s.rms_late_m = std::sqrt(e2_late / std::max(n_late, 1));
  return s;
}

TEST(BestFilter, NoiseFreeOvalIsPredictedToASubmillimetreOnceThePathIsLearned) {
  const Score s = run("best", {}, 0.3, 0.0, 35.0, 1);
  EXPECT_TRUE(s.finite);
  EXPECT_LT(s.rms_late_m, 1e-3);
  EXPECT_GT(s.rms_early_m, 3.0 * s.rms_late_m);  // the first lap is the inner ctrv's
}

TEST(BestFilter, NoisyOvalBeatsATunedCtrvByFarAfterTwoLaps) {
  for (const unsigned seed : {1u, 2u}) {
    const Score best = run("best", {}, 0.3, 0.005, 40.0, seed);
    const Score ctrv =
        run("ctrv", {{"q_a", 1e-6}, {"q_w", 0.3}, {"r_m", 0.005}}, 0.3, 0.005, 40.0, seed);
    EXPECT_TRUE(best.finite);
    EXPECT_LT(best.rms_late_m, 0.6 * ctrv.rms_late_m)
        << "seed " << seed << ": best " << best.rms_late_m << " ctrv " << ctrv.rms_late_m;
  }
}

TEST(BestFilter, LearnsThePaperTracksPathUnderOnePixelOfNoise) {
  // The paper's track (0.3 m straights, 0.15 m bends: a 1.54 m lap) at 20 cm/s, with 10 mm of
  // noise per axis — what 1 px per centroid triangulates to in the default rig. The lap must
  // close (the first design restarted its trail whenever one 5 mm step of the inner filter's
  // noisy output pointed backwards, and never closed), after which the 0.35 s prediction is
  // far better than the inner ctrv's and the heading good enough for the jaws (< 5°).
  const world::Track track = paper_track();
  const double speed = 0.2, lap_s = track.length_m() / speed;
  for (const unsigned seed : {1u, 2u, 3u}) {
    auto best = make_filter("best");
    auto ctrv = make_filter("ctrv", kInnerCtrv);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 0.01);
    double e2_best = 0, e2_ctrv = 0, h2_best = 0;
    int count = 0;
    for (core::Cycles k = 0; core::cycles_to_seconds(k) < 30.0; ++k) {
      const Ticks t = core::cycles_to_ticks(k);
      const Vec3 z = track.at(speed * core::ticks_to_seconds(t)).p_W + Vec3(n(rng), n(rng), n(rng));
      best->update(t, z);
      ctrv->update(t, z);
      if (core::ticks_to_seconds(t) < 2.0 * lap_s) continue;
      const world::TrackPoint truth = track.at(speed * core::ticks_to_seconds(t + kHorizon));
      const FilterOutput a = best->predict(t + kHorizon), b = ctrv->predict(t + kHorizon);
      e2_best += (a.p_W - truth.p_W).head<2>().squaredNorm();
      e2_ctrv += (b.p_W - truth.p_W).head<2>().squaredNorm();
      const double dh = std::remainder(a.heading_rad - truth.heading_rad, 2.0 * M_PI);
      h2_best += dh * dh;
      ++count;
    }
    ASSERT_GT(count, 0);
    const double rms_best = std::sqrt(e2_best / count), rms_ctrv = std::sqrt(e2_ctrv / count);
    EXPECT_LT(rms_best, 0.4 * rms_ctrv)
        << "seed " << seed << ": best " << rms_best << " ctrv " << rms_ctrv;
    EXPECT_LT(std::sqrt(h2_best / count), 5.0 * M_PI / 180.0) << "seed " << seed;
  }
}

struct WaveScore {
  double straight_cross_rms_m = 0.0;  // across the true straights
  double bend_radial_mean_m = 0.0;    // signed: + outwards of the true bends
};

/// The paper's track at 20 cm/s seen with a systematic cross-track wave (a fixed function of
/// the place, as the rendered points' bias is: 6 mm at a wavelength of 8 cm) and 2 mm of noise;
/// after 3 laps, the walk's position for now (horizon 0) against the true centre line.
WaveScore walk_through_a_wave(const FilterParams& params) {
  const world::Track track = paper_track();
  const double speed = 0.2, lap_s = track.length_m() / speed;
  auto best = make_filter("best", params);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 0.002);
  double cross2 = 0.0, radial = 0.0;
  int n_straight = 0, n_bend = 0;
  for (core::Cycles k = 0; core::cycles_to_seconds(k) < 4.0 * lap_s; ++k) {
    const Ticks t = core::cycles_to_ticks(k);
    const double s = speed * core::ticks_to_seconds(t);
    const world::TrackPoint truth = track.at(s);
    const Vec3 left(-std::sin(truth.heading_rad), std::cos(truth.heading_rad), 0.0);
    const Vec3 z =
        truth.p_W + 0.006 * std::sin(2.0 * M_PI * s / 0.08) * left + Vec3(n(rng), n(rng), n(rng));
    best->update(t, z);
    if (core::ticks_to_seconds(t) < 3.0 * lap_s) continue;
    const double off = (best->predict(t).p_W - truth.p_W).dot(left);  // + to the left
    if (truth.curvature_1pm == 0.0) {
      cross2 += off * off;
      ++n_straight;
    } else {
      radial -= off;  // the bends turn left: outwards is to the right
      ++n_bend;
    }
  }
  WaveScore w;
  w.straight_cross_rms_m = std::sqrt(cross2 / std::max(n_straight, 1));
  w.bend_radial_mean_m = radial / std::max(n_bend, 1);
  return w;
}

TEST(BestFilter, TheWalkSmoothsASystematicWaveAwayAndKeepsTheBendsRadius) {
  // The path learns what the measurements repeat lap after lap, a systematic wave included;
  // the walk reports the path's local quadratic fit (fit_m, σ 5 cm), which a straight and a
  // circle pass and a short wave does not. Measured: 3.9 mm RMS across the straights with the
  // nodes themselves (fit_m = 0), 0.5 mm with the fit; on the bends the fit's mean radial
  // error is −0.3 mm (a Gaussian smoothing of the same σ would pull them in by σ²/2R ≈ 8 mm).
  const WaveScore nodes = walk_through_a_wave({{"fit_m", 0.0}});
  const WaveScore fit = walk_through_a_wave({});
  EXPECT_GT(nodes.straight_cross_rms_m, 0.003);  // the wave is learned into the nodes
  EXPECT_LT(fit.straight_cross_rms_m, 0.3 * nodes.straight_cross_rms_m)
      << "nodes " << nodes.straight_cross_rms_m << " fit " << fit.straight_cross_rms_m;
  EXPECT_LT(std::abs(fit.bend_radial_mean_m), 0.0015);
}

TEST(BestFilter, ReacquireKeepsTheLearnedPathAndFindsTheTrainOnIt) {
  // The host lost the train for 0.5 s (its gate rejected the measurements) and re-acquires:
  // reacquire() keeps the learned path, so 0.5 s later the 0.35 s prediction is back to the
  // path walk's accuracy, while reset() is back to the learning phase (the inner ctrv's,
  // centimetres off in the bends).
  const Oval oval;
  const auto error_after = [&](bool keep_path) {
    auto f = make_filter("best");
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.0, 0.002);
    const double speed = 0.3;
    double e2 = 0.0;
    int count = 0;
    for (core::Cycles k = 0; core::cycles_to_seconds(k) < 40.0; ++k) {
      const Ticks t = core::cycles_to_ticks(k);
      const double ts = core::ticks_to_seconds(t);
      if (ts >= 30.0 && ts < 30.5) {  // lost
        f->update(t, std::nullopt);
        continue;
      }
      if (k == 30 * 60 + 30) keep_path ? f->reacquire() : f->reset();
      f->update(t, oval.at(speed * ts) + Vec3(n(rng), n(rng), 0.0));
      if (ts > 31.0) {
        e2 += (f->predict(t + kHorizon).p_W - oval.at(speed * (ts + 0.35))).squaredNorm();
        ++count;
      }
    }
    return std::sqrt(e2 / count);
  };
  const double kept = error_after(true), restarted = error_after(false);
  EXPECT_LT(kept, 0.003);
  EXPECT_GT(restarted, 3.0 * kept) << "kept " << kept << " restarted " << restarted;
}

TEST(BestFilter, AfterARecalibrationTheLearnedPathGivesWayToTheNewMeasurements) {
  // The host's bias calibration (sim/): for 3 laps the measurements were 10 mm off in x, then
  // they are corrected. measurements_recalibrated() keeps the path but weighs its nodes as
  // freshly learned, so one lap later the walk is back on the train; without it the nodes,
  // averaged over 3 laps, have moved only part of the way.
  const world::Track track = paper_track();
  const auto error_after = [&](bool recalibrate) {
    auto f = make_filter("best");
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, 0.002);
    const double speed = 0.2, lap_s = track.length_m() / speed;
    double e2 = 0.0;
    int count = 0;
    for (core::Cycles k = 0; core::cycles_to_seconds(k) < 4.5 * lap_s; ++k) {
      const Ticks t = core::cycles_to_ticks(k);
      const double ts = core::ticks_to_seconds(t);
      const bool corrected = ts >= 3.0 * lap_s;
      if (k == static_cast<core::Cycles>(std::ceil(3.0 * lap_s * 60.0)) && recalibrate)
        f->measurements_recalibrated();
      const Vec3 offset = corrected ? Vec3::Zero() : Vec3(0.01, 0.0, 0.0);
      f->update(t, track.at(speed * ts).p_W + offset + Vec3(n(rng), n(rng), 0.0));
      if (ts > 4.0 * lap_s) {  // the fourth corrected half lap on
        e2 += (f->predict(t).p_W - track.at(speed * ts).p_W).head<2>().squaredNorm();
        ++count;
      }
    }
    return std::sqrt(e2 / count);
  };
  const double relearnt = error_after(true), averaged = error_after(false);
  EXPECT_LT(relearnt, 0.0035);
  EXPECT_GT(averaged, 1.5 * relearnt) << "relearnt " << relearnt << " averaged " << averaged;
}

TEST(BaselineFilters, ReacquireOfAFilterWithNothingLearnedIsReset) {
  for (const std::string& name : filter_names()) {
    if (name == "best") continue;
    auto a = make_filter(name), b = make_filter(name);
    for (core::Cycles k = 0; k < 120; ++k) {
      const Ticks t = core::cycles_to_ticks(k);
      const Vec3 z(0.5 + 0.001 * k, 0.0, 0.01);
      a->update(t, z);
      b->update(t, z);
      if (k == 60) {
        a->reacquire();
        b->reset();
      }
    }
    EXPECT_EQ(a->predict(core::cycles_to_ticks(130)).p_W,
              b->predict(core::cycles_to_ticks(130)).p_W)
        << name;
  }
}

TEST(BestFilter, FollowsAReversalOnTheLearnedPath) {
  const Oval oval;
  auto f = make_filter("best");
  // 0.3 m/s for 25 s (2.6 laps), then a 1 s ramp to −0.3 m/s; s(t) integrated exactly.
  world::SpeedProfile v;
  v.knots = {{0, 0.3}, {25 * core::kTicksPerSecond, 0.3}, {26 * core::kTicksPerSecond, -0.3}};
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.002);
  double e2 = 0.0;
  int count = 0;
  for (core::Cycles k = 0; core::cycles_to_seconds(k) < 40.0; ++k) {
    const Ticks t = core::cycles_to_ticks(k);
    f->update(t, oval.at(v.distance_at(t)) + Vec3(n(rng), n(rng), 0.0));
    const FilterOutput o = f->predict(t + kHorizon);
    ASSERT_TRUE(o.p_W.allFinite());
    if (core::ticks_to_seconds(t) > 29.0) {
      e2 += (o.p_W - oval.at(v.distance_at(t + kHorizon))).squaredNorm();
      ++count;
      const double h = oval.track.at(v.distance_at(t)).heading_rad;
      EXPECT_LT(o.v_W.dot(Vec3(std::cos(h), std::sin(h), 0.0)), -0.2);  // running backwards
    }
  }
  EXPECT_LT(std::sqrt(e2 / count), 0.01);
}

TEST(BestFilter, CoastsThroughAGapAndReacquiresAfterALongOne) {
  const Oval oval;
  auto f = make_filter("best");
  double worst_after = 0.0;
  for (core::Cycles k = 0; core::cycles_to_seconds(k) < 45.0; ++k) {
    const Ticks t = core::cycles_to_ticks(k);
    const double ts = core::ticks_to_seconds(t);
    const bool gap = (ts > 22.0 && ts < 22.5) || (ts > 30.0 && ts < 33.0);  // 0.5 s, 3 s
    f->update(t, gap ? std::nullopt : std::optional<Vec3>(oval.at(0.3 * ts)));
    const FilterOutput o = f->predict(t + kHorizon);
    ASSERT_TRUE(o.p_W.allFinite()) << ts;
    if (ts > 36.0)
      worst_after = std::max(worst_after,
                             (o.p_W - oval.at(0.3 * core::ticks_to_seconds(t + kHorizon))).norm());
  }
  EXPECT_LT(worst_after, 0.005);
}

TEST(BestFilter, ALongCoastKeepsToTheLearnedPathAndItsPhase) {
  // The render mode's host drops the measurements for ~2 s while the arm is near the train
  // (sim.arm_coast_m). The blend's self-scores are for 0.35 s ahead; further out the inner
  // ctrv's extrapolation (a straight line into the bend here) must lose its weight faster
  // than the path walk. The rendered points carry an along-track error that varies round the
  // oval (±25 mm over 0.2 m, docs/render_vision.md), which spoils the path walk's 0.35 s
  // record and gave the inner ctrv weight: 2–3 s coasts ended 85–145 mm off the train. Here:
  // the oval at 30 cm/s, 2 mm of noise and a ±20 mm along-track error of period
  // 0.4 m; the coast starts 5 cm before a bend and lasts 1.5 s. Measured, mean worst error:
  // 0.073 m; 0.094 m without the along-track map (a constant u̇ along a path whose arc length
  // the along-track error stretches and squeezes), 0.141 m with neither the map nor the
  // horizon-aware blend.
  const Oval oval;
  const double speed = 0.3, lap_s = oval.track.length_m() / speed;
  const double t0 = 3.0 * lap_s + 0.45 / speed, t1 = t0 + 1.5;
  const auto seen = [&](double s) { return oval.at(s + 0.02 * std::sin(2.0 * M_PI * s / 0.4)); };
  double sum_worst = 0.0;
  for (const unsigned seed : {1u, 2u, 3u}) {
    auto best = make_filter("best");
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 0.002);
    double worst = 0.0;
    for (core::Cycles k = 0; core::cycles_to_seconds(k) <= t1; ++k) {
      const Ticks t = core::cycles_to_ticks(k);
      const double ts = core::ticks_to_seconds(t);
      const Vec3 z = seen(speed * ts) + Vec3(n(rng), n(rng), n(rng));
      best->update(t, ts < t0 ? std::optional<Vec3>(z) : std::nullopt);
      if (ts >= t0)
        worst = std::max(worst, (best->predict(t).p_W - seen(speed * ts)).head<2>().norm());
    }
    sum_worst += worst;
  }
  EXPECT_LT(sum_worst / 3.0, 0.085);
}

TEST(BestFilter, DropsALearnedPathThatTheTrainNoLongerFollowsAndLearnsTheNewOne) {
  Oval oval;
  auto f = make_filter("best");
  double worst_late = 0.0;
  for (core::Cycles k = 0; core::cycles_to_seconds(k) < 60.0; ++k) {
    const Ticks t = core::cycles_to_ticks(k);
    const double ts = core::ticks_to_seconds(t);
    oval.offset = ts < 25.0 ? Vec3::Zero() : Vec3(0.0, 0.15, 0.0);  // the track is moved
    f->update(t, oval.at(0.3 * ts));
    const FilterOutput o = f->predict(t + kHorizon);
    ASSERT_TRUE(o.p_W.allFinite());
    if (ts > 50.0)
      worst_late = std::max(worst_late,
                            (o.p_W - oval.at(0.3 * core::ticks_to_seconds(t + kHorizon))).norm());
  }
  EXPECT_LT(worst_late, 0.005);
}

TEST(BestFilter, UpdateAndPredictDoNotAllocate) {
  for (const FilterParams& params : {FilterParams{}, FilterParams{{"inner_local", 1.0}}}) {
    const Oval oval;
    auto f = make_filter("best", params);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.0, 0.005);
    std::int64_t worst = 0;
    for (core::Cycles k = 0; core::cycles_to_seconds(k) < 30.0; ++k) {  // learning and tracking
      const Ticks t = core::cycles_to_ticks(k);
      const Vec3 z = oval.at(0.3 * core::ticks_to_seconds(t)) + Vec3(n(rng), n(rng), 0.0);
      const auto before = bench::operator_new_calls();
      f->update(t, k % 17 == 0 ? std::nullopt : std::optional<Vec3>(z));
      const FilterOutput o = f->predict(t + kHorizon);
      worst = std::max(worst, bench::operator_new_calls() - before);
      ASSERT_TRUE(o.initialised || k == 0);
    }
    EXPECT_EQ(worst, 0);
  }
}

TEST(BestFilter, SameInputGivesTheSameBits) {
  const Score a = run("best", {}, 0.2, 0.005, 30.0, 9);
  const Score b = run("best", {}, 0.2, 0.005, 30.0, 9);
  EXPECT_EQ(a.rms_late_m, b.rms_late_m);
  EXPECT_EQ(a.rms_early_m, b.rms_early_m);
}

TEST(BestFilter, BadParametersAreErrorsNamingThem) {
  EXPECT_THROW(make_filter("best", {{"kernel", 0.02}}), core::Error);
  try {
    make_filter("best", {{"min_lap_m", 0.3}, {"gate_m", 0.2}});
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.field(), "min_lap_m");
  }
  EXPECT_THROW(make_filter("best", {{"node_m", 0.0}}), core::Error);
  EXPECT_NO_THROW(make_filter("best", {{"node_m", 0.01}, {"q_steady", 1e-4}}));
  // The walk's fit: 0 (off) to 0.5 m.
  EXPECT_NO_THROW(make_filter("best", {{"fit_m", 0.0}}));
  try {
    make_filter("best", {{"fit_m", -0.01}});
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.field(), "fit_m");
  }
  EXPECT_THROW(make_filter("best", {{"fit_m", 0.6}}), core::Error);
}

}  // namespace
}  // namespace trackgrasp::tracking

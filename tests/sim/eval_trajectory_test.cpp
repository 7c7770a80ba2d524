// The filter-eval trajectories (sim/eval_trajectory.hpp): geometry of the tilted oval, zones,
// noise statistics (σ, lag-one correlation), reversal and dropout cases, determinism, errors.
#include "trackgrasp/sim/eval_trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::sim {
namespace {

TEST(EvalTrack, IsTheIssuesOvalTiltedThreeDegrees) {
  const EvalTrack track;
  EXPECT_NEAR(track.length_m(), 2 * 0.5 + 2 * std::numbers::pi * 0.3, 1e-12);
  double zmin = 1e9, zmax = -1e9;
  for (double s = 0; s < track.length_m(); s += 0.01) {
    const TruthPoint p = track.at(s);
    EXPECT_NEAR(p.tangent_W.norm(), 1.0, 1e-12);
    EXPECT_NEAR(p.normal_W.norm(), 1.0, 1e-12);
    EXPECT_NEAR(p.tangent_W.dot(p.normal_W), 0.0, 1e-12);
    EXPECT_NEAR(p.up_W.z(), std::cos(3.0 * std::numbers::pi / 180.0), 1e-12);
    // Every point lies in the tilted plane through the centre.
    EXPECT_NEAR((p.p_W - EvalTrackParams{}.centre_W).dot(p.up_W), 0.0, 1e-12);
    zmin = std::min(zmin, p.p_W.z());
    zmax = std::max(zmax, p.p_W.z());
  }
  // Half the long extent (0.25 + 0.3 m) times sin 3° each way.
  EXPECT_NEAR(zmax - zmin, 2 * 0.55 * std::sin(3.0 * std::numbers::pi / 180.0), 1e-3);
}

TEST(EvalTrack, ZonesMarkTransitionsAroundJunctionsOnly) {
  const EvalTrack track;
  const double a = 0.5, half = std::numbers::pi * 0.3;
  EXPECT_EQ(track.zone_between(0.2, 0.3), Zone::kStraight);
  EXPECT_EQ(track.zone_between(0.3, 0.46), Zone::kTransition);  // junction at 0.5 − margin
  EXPECT_EQ(track.zone_between(a + 0.1, a + 0.2), Zone::kCurve);
  EXPECT_EQ(track.zone_between(a + half - 0.2, a + half - 0.1), Zone::kCurve);
  EXPECT_EQ(track.zone_between(a + half + 0.06, a + half + 0.1), Zone::kStraight);
  // The junction at s = 0 ≡ L, seen from the previous lap and across the wrap.
  const double L = track.length_m();
  EXPECT_EQ(track.zone_between(L - 0.2, L - 0.1), Zone::kCurve);
  EXPECT_EQ(track.zone_between(L - 0.1, L + 0.1), Zone::kTransition);
  EXPECT_EQ(track.zone_between(2 * L + 0.04, 2 * L + 0.2), Zone::kTransition);  // margin
  EXPECT_EQ(track.zone_between(2 * L + 0.2, 2 * L + 0.3), Zone::kStraight);
}

TEST(EvalRun, NoiseHasTheRequestedSigmaAndCorrelationAlongAndAcross) {
  const EvalTrack track;
  EvalCase c;
  c.speed_mps = 0.3;
  c.sigma_m = 0.005;
  c.duration_s = 600.0;  // 36000 samples
  const EvalRun run = make_eval_run(track, c);
  double st = 0, sn = 0, su = 0, ct = 0;
  double prev_t = 0;
  int n = 0;
  for (const auto& s : run.samples) {
    ASSERT_TRUE(s.meas_W);
    const TruthPoint p = run.truth_at(s.t);
    const Vec3 e = *s.meas_W - p.p_W;
    const double et = e.dot(p.tangent_W), en = e.dot(p.normal_W);
    st += et * et;
    sn += en * en;
    su += std::pow(e.dot(p.up_W), 2);
    if (n > 0) ct += et * prev_t;
    prev_t = et;
    ++n;
  }
  EXPECT_NEAR(std::sqrt(st / n), 0.005, 0.0002);
  EXPECT_NEAR(std::sqrt(sn / n), 0.005, 0.0002);
  EXPECT_LT(su / n, 1e-20);  // no z noise unless asked
  EXPECT_NEAR(ct / st, 0.15, 0.03);
}

TEST(EvalRun, TruthRunsAtTheSpeedAndTheCasesDoWhatTheySay) {
  const EvalTrack track;
  EvalCase c;
  c.speed_mps = 0.2;
  c.duration_s = 40.0;
  const EvalRun steady = make_eval_run(track, c);
  EXPECT_EQ(steady.samples.size(), 40u * 60u + 1u);
  EXPECT_NEAR(steady.truth_at(10 * core::kTicksPerSecond).travelled_m, 2.0, 1e-12);

  c.kind = EvalCaseKind::kReversal;
  const EvalRun rev = make_eval_run(track, c);
  EXPECT_DOUBLE_EQ(rev.truth_at(10 * core::kTicksPerSecond).speed_mps, 0.2);
  EXPECT_DOUBLE_EQ(rev.truth_at(30 * core::kTicksPerSecond).speed_mps, -0.2);

  c.kind = EvalCaseKind::kDropout;
  const EvalRun drop = make_eval_run(track, c);
  int missing = 0, missing_in_gap = 0;
  for (const auto& s : drop.samples) {
    if (s.meas_W) continue;
    ++missing;
    const double ts = core::ticks_to_seconds(s.t);
    if (std::fmod(ts, 10.0) >= 5.0 && std::fmod(ts, 10.0) < 5.5) ++missing_in_gap;
  }
  EXPECT_EQ(missing_in_gap, 4 * 30);  // four 0.5 s gaps in 40 s
  const double random_rate = (missing - missing_in_gap) / (40.0 * 60.0 - 120.0);
  EXPECT_NEAR(random_rate, 0.05, 0.015);
  // The same noise draws in every case: a measured sample of `drop` equals `steady`'s.
  EXPECT_EQ(*steady.samples[1].meas_W, drop.samples[1].meas_W.value_or(*steady.samples[1].meas_W));
}

TEST(EvalRun, SameCaseSameBitsOtherSeedOtherNoise) {
  const EvalTrack track;
  EvalCase c;
  c.duration_s = 5.0;
  const EvalRun a = make_eval_run(track, c), b = make_eval_run(track, c);
  c.seed = 2;
  const EvalRun d = make_eval_run(track, c);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i)
    EXPECT_EQ(*a.samples[i].meas_W, *b.samples[i].meas_W);
  EXPECT_NE(*a.samples[10].meas_W, *d.samples[10].meas_W);
}

TEST(EvalRun, BadCasesAreErrorsNamingTheField) {
  const EvalTrack track;
  auto field_of = [&](EvalCase c) {
    try {
      make_eval_run(track, c);
    } catch (const core::Error& e) {
      return e.field();
    }
    return std::string("no error");
  };
  EvalCase c;
  c.speed_mps = 0.0;
  EXPECT_EQ(field_of(c), "speed");
  c = {};
  c.sigma_m = NAN;
  EXPECT_EQ(field_of(c), "sigma");
  c = {};
  c.duration_s = -1;
  EXPECT_EQ(field_of(c), "duration");
  c = {};
  c.correlation = 1.0;
  EXPECT_EQ(field_of(c), "correlation");
  EXPECT_THROW(parse_case_name("steddy", "--cases", "steddy"), core::Error);
  EXPECT_EQ(parse_case_name("dropout", "--cases", "x"), EvalCaseKind::kDropout);
}

}  // namespace
}  // namespace trackgrasp::sim

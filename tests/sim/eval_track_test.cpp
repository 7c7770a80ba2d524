// filter-eval on any world::Track (issue 22): EvalTrack from a world::TrackParams — untilted,
// junctions where the curvature class changes, open paths ending the run — and the whole
// evaluation on a figure-eight, a clothoid track and an open path.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/eval_trajectory.hpp"
#include "trackgrasp/sim/filter_eval.hpp"

namespace trackgrasp::sim {
namespace {

constexpr double kPi = std::numbers::pi;
// The stadium's closed forms and the segments' (straights, arcs: closed form too) differ only
// by rounding, which over a few metres stays far below this.
constexpr double kSamePointM = 1e-9;

world::TrackSegment seg(double length_m, double k_1pm, std::optional<double> k_end = {}) {
  world::TrackSegment g;
  g.length_m = length_m;
  g.curvature_1pm = k_1pm;
  g.curvature_end_1pm = k_end;
  return g;
}

world::TrackParams segments_track(std::vector<world::TrackSegment> segments, bool closed = true) {
  world::TrackParams t;
  t.kind = world::TrackKind::kSegments;
  t.closed = closed;
  t.start_W = Vec3(0.4, -0.2, 0.01);
  t.start_heading_rad = 0.3;
  t.segments = std::move(segments);
  return t;
}

/// EvalTrackParams' default stadium as segments: from its s = 0, (−straight/2, −radius) in K,
/// with K's x along yaw_rad (EvalTrack builds its oval with long_axis_yaw0 = 0).
world::TrackParams default_stadium_as_segments() {
  const EvalTrackParams e;
  const double c = std::cos(e.yaw_rad), s = std::sin(e.yaw_rad);
  const double x = -0.5 * e.straight_m, y = -e.radius_m;
  world::TrackParams t =
      segments_track({seg(e.straight_m, 0.0), seg(kPi * e.radius_m, 1.0 / e.radius_m),
                      seg(e.straight_m, 0.0), seg(kPi * e.radius_m, 1.0 / e.radius_m)});
  t.start_W = e.centre_W + Vec3(c * x - s * y, s * x + c * y, 0.0);
  t.start_heading_rad = e.yaw_rad;
  return t;
}

/// Two circles of radius 0.25 m, left then right, meeting at the start: a level crossing.
world::TrackParams figure_eight() {
  return segments_track({seg(2 * kPi * 0.25, 4.0), seg(2 * kPi * 0.25, -4.0)});
}

/// A stadium whose bends are entered and left through clothoids (curvature 0 → 4 1/m over
/// 0.2 m): each half is the other turned by π, so it closes.
world::TrackParams clothoid_stadium() {
  const double k = 4.0, c = 0.2, arc = kPi / k - c;  // each bend turns k·c + k·arc = π
  return segments_track({seg(0.4, 0.0), seg(c, 0.0, k), seg(arc, k), seg(c, k, 0.0), seg(0.4, 0.0),
                         seg(c, 0.0, k), seg(arc, k), seg(c, k, 0.0)});
}

TEST(EvalTrack, SegmentsWrittenAsTheDefaultStadiumSampleTheUntiltedStadiumsPoints) {
  EvalTrackParams untilted;
  untilted.tilt_rad = 0.0;
  const EvalTrack stadium(untilted), segments(default_stadium_as_segments());
  ASSERT_NEAR(segments.length_m(), stadium.length_m(), kSamePointM);
  for (double s = -1.0; s < 3.0 * stadium.length_m(); s += 0.001) {
    SCOPED_TRACE(s);
    const TruthPoint a = stadium.at(s), b = segments.at(s);
    ASSERT_LT((a.p_W - b.p_W).norm(), kSamePointM);
    ASSERT_LT((a.tangent_W - b.tangent_W).norm(), kSamePointM);
    ASSERT_LT((a.normal_W - b.normal_W).norm(), kSamePointM);
    ASSERT_EQ(a.up_W, b.up_W);
  }
  // The same four junctions (the seam's at ≈ length ≡ 0), so the same zones away from the
  // junctions' margins' edges.
  ASSERT_EQ(segments.junctions_m().size(), 4u);
  for (double from = 0.0; from < 2.0 * stadium.length_m(); from += 0.0123)
    EXPECT_EQ(stadium.zone_between(from, from + 0.1), segments.zone_between(from, from + 0.1))
        << from;
}

TEST(EvalTrack, AnyTrackLiesUntiltedInItsOwnPlaneAtRailTopHeight) {
  const EvalTrack track(figure_eight());
  for (double s = 0.0; s < track.length_m(); s += 0.01) {
    const TruthPoint p = track.at(s);
    EXPECT_EQ(p.p_W.z(), 0.01);
    EXPECT_EQ(p.up_W, Vec3::UnitZ());
    EXPECT_NEAR(p.tangent_W.norm(), 1.0, 1e-12);
    EXPECT_NEAR(p.tangent_W.dot(p.normal_W), 0.0, 1e-12);
  }
}

TEST(EvalTrack, JunctionsSitWhereTheCurvatureClassChanges) {
  // Figure-eight: left to right at the crossing (s = L/2) and right to left at the seam.
  const EvalTrack eight(figure_eight());
  ASSERT_EQ(eight.junctions_m().size(), 2u);
  EXPECT_NEAR(eight.junctions_m()[0], 0.5 * eight.length_m(), 1e-8);
  EXPECT_NEAR(eight.junctions_m()[1], eight.length_m(), 1e-8);
  EXPECT_EQ(eight.zone_between(0.2, 0.3), Zone::kCurve);
  EXPECT_EQ(eight.zone_between(0.5 * eight.length_m() - 0.1, 0.5 * eight.length_m()),
            Zone::kTransition);
  // Clothoids: the class leaves "straight" where κ = 4 s / 0.2 m reaches 0.1 1/m, 5 mm into
  // the entry clothoid, and comes back 5 mm before the exit clothoid ends.
  const EvalTrack clothoid(clothoid_stadium());
  const double k_s = EvalTrack::kStraightCurvature1pm, into = 0.2 * k_s / 4.0;
  ASSERT_EQ(clothoid.junctions_m().size(), 4u);
  EXPECT_NEAR(clothoid.junctions_m()[0], 0.4 + into, 1e-8);
  EXPECT_NEAR(clothoid.junctions_m()[1], 0.4 + 0.2 + (kPi / 4.0 - 0.2) + 0.2 - into, 1e-8);
  EXPECT_EQ(clothoid.zone_between(0.1, 0.2), Zone::kStraight);
  EXPECT_EQ(clothoid.zone_between(0.3, 0.4), Zone::kTransition);
  EXPECT_EQ(clothoid.zone_between(0.7, 0.8), Zone::kCurve);
}

TEST(EvalRun, AnOpenPathsRunStopsWhereThePathEnds) {
  // 1.2 m at 0.2 m/s: on the path for 6 s of the 60 asked for.
  const EvalTrack track(segments_track({seg(0.8, 0.0), seg(0.4, 0.0, 2.0)}, false));
  ASSERT_FALSE(track.closed());
  EvalCase c;
  c.speed_mps = 0.2;
  c.duration_s = 60.0;
  const EvalRun run = make_eval_run(track, c);
  ASSERT_TRUE(run.path_end_t);
  EXPECT_EQ(run.samples.back().t, *run.path_end_t);
  EXPECT_LE(run.speed.distance_at(*run.path_end_t), track.length_m());
  EXPECT_GT(run.speed.distance_at(*run.path_end_t + core::kTicksPerCycle), track.length_m());
  EXPECT_NEAR(core::ticks_to_seconds(*run.path_end_t), 6.0, 1.0 / 60.0);
  EXPECT_FALSE(run.on_path(*run.path_end_t + 1));

  // Scoring stops with the run: every target the filter is scored on is on the path.
  auto filter = tracking::make_filter("ctrv");
  std::vector<std::vector<ErrorSample>> errors;
  score_filter(*filter, run, {0.35}, 2.0, errors);
  std::size_t expected = 0;
  for (const EvalSample& s : run.samples)
    if (s.t >= core::seconds_to_ticks(2.0) && run.on_path(s.t + core::seconds_to_ticks(0.35)))
      ++expected;
  EXPECT_GT(expected, 200u);
  EXPECT_EQ(errors[0].size(), expected);

  // A closed track never ends a run.
  EXPECT_FALSE(make_eval_run(EvalTrack(figure_eight()), c).path_end_t);
}

FilterEvalConfig small_config(const world::TrackParams& t) {
  FilterEvalConfig c;
  c.cases = {EvalCaseKind::kSteady, EvalCaseKind::kReversal};
  c.speeds_mps = {0.3};
  c.sigmas_m = {0.005};
  c.seeds = 1;
  c.duration_s = 20.0;
  c.tune = false;
  c.figure_speed_mps = c.xy_speed_mps = 0.3;
  c.world_track = t;
  return c;
}

TEST(FilterEvalAnyTrack, FigureEightClothoidAndOpenPathGiveFiniteErrorsForEveryFilter) {
  const std::vector<std::pair<const char*, world::TrackParams>> tracks = {
      {"figure-eight", figure_eight()},
      {"clothoid", clothoid_stadium()},
      {"open", segments_track({seg(1.0, 0.0), seg(0.3, 0.0, 3.0), seg(1.5, 3.0)}, false)}};
  for (const auto& [name, t] : tracks) {
    SCOPED_TRACE(name);
    const FilterEvalResult r = run_filter_eval(small_config(t));
    ASSERT_EQ(r.rows.size(), tracking::filter_names().size() * 2 * 2);
    for (const FilterEvalRow& row : r.rows) {
      SCOPED_TRACE(row.filter + " " + std::string(case_name(row.kind)));
      EXPECT_GT(row.e.n, 100u);
      EXPECT_TRUE(std::isfinite(row.e.rms_mm) && std::isfinite(row.e.max_mm));
      EXPECT_GT(row.e.rms_mm, 0.0);
      EXPECT_LT(row.e.rms_mm, 1000.0);  // sane: a metre off would be a broken trajectory
    }
    EXPECT_FALSE(r.xy.t_s.empty());
  }
}

TEST(FilterEvalAnyTrack, AnOpenPathTooShortToScoreIsAnErrorNamingTheTrack) {
  FilterEvalConfig c = small_config(segments_track({seg(0.5, 0.0)}, false));
  c.track_source = "short.yaml";
  try {
    c.validate();
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), "short.yaml");
    EXPECT_EQ(e.field(), "world.track");
  }
  c.world_track = segments_track({seg(0.5, 0.0)});  // closed, but does not close
  EXPECT_THROW(c.validate(), core::Error);
}

}  // namespace
}  // namespace trackgrasp::sim

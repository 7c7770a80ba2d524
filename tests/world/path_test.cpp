// Tracks of any shape (world.hpp, DESIGN §11): segments (straights, arcs, clothoids), open
// paths, random closed tracks.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/arm_geometry.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

constexpr double kPi = std::numbers::pi;

double angle_diff(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

/// The default stadium written as segments from its own s = 0.
TrackParams stadium_as_segments() {
  const TrackParams d;
  const Track stadium(d);
  TrackParams p;
  p.kind = TrackKind::kSegments;
  p.start_W = stadium.at(0.0).p_W;
  p.start_heading_rad = stadium.at(0.0).heading_rad;
  const double k = 1.0 / d.radius_m, bend = kPi * d.radius_m;
  p.segments = {{d.straight_m, 0.0, {}}, {bend, k, {}}, {d.straight_m, 0.0, {}}, {bend, k, {}}};
  return p;
}

/// A stadium eased by clothoids: straight, clothoid 0 → k, arc k, clothoid k → 0, twice. Any
/// half that turns by π, repeated, closes (the second half is the first turned by π).
TrackParams eased_stadium() {
  TrackParams p;
  p.kind = TrackKind::kSegments;
  const double k = 1.0 / 0.13, lc = 0.1, la = (kPi - k * lc) / k;
  for (int half = 0; half < 2; ++half)
    for (const TrackSegment& g : {TrackSegment{0.3, 0.0, {}}, TrackSegment{lc, 0.0, k},
                                  TrackSegment{la, k, {}}, TrackSegment{lc, k, 0.0}})
      p.segments.push_back(g);
  return p;
}

/// A figure-eight through its crossing: lobes of radius R about (±c, 0) of the track frame,
/// the straights leave the crossing at ±α, c·sin α = R.
TrackParams figure_eight() {
  TrackParams p;
  p.kind = TrackKind::kSegments;
  const double r = 0.1, alpha = kPi / 6.0, c = r / std::sin(alpha), l = c * std::cos(alpha);
  const double arc = r * (kPi + 2.0 * alpha);
  p.start_heading_rad = alpha;
  p.segments = {
      {l, 0.0, {}}, {arc, -1.0 / r, {}}, {2.0 * l, 0.0, {}}, {arc, 1.0 / r, {}}, {l, 0.0, {}}};
  return p;
}

TEST(Path, AStadiumWrittenAsSegmentsIsTheStadium) {
  const Track stadium{TrackParams{}};
  const Track segments(stadium_as_segments());
  ASSERT_NEAR(segments.length_m(), stadium.length_m(), 1e-12);
  EXPECT_TRUE(segments.closed());
  for (double s = 0.0; s < stadium.length_m(); s += 0.013) {
    const TrackPoint a = stadium.at(s), b = segments.at(s);
    EXPECT_LT((a.p_W - b.p_W).norm(), 1e-9) << "s " << s;
    EXPECT_NEAR(angle_diff(a.heading_rad, b.heading_rad), 0.0, 1e-9) << "s " << s;
    EXPECT_NEAR(a.curvature_1pm, b.curvature_1pm, 1e-9) << "s " << s;
  }
}

TEST(Path, AClothoidsCurvatureRunsLinearlyAndItsHeadingIsTheIntegral) {
  TrackParams p;
  p.kind = TrackKind::kSegments;
  p.closed = false;
  p.start_heading_rad = 0.0;
  p.segments = {{0.5, 0.0, 4.0}};  // κ from 0 to 4 1/m over 0.5 m: turns by ½·4·0.5 = 1 rad
  const Track t(p);
  EXPECT_NEAR(t.at(0.25).curvature_1pm, 2.0, 1e-12);
  EXPECT_NEAR(t.at(0.5).heading_rad, 1.0, 1e-12);
  // Heading is the tangent: the chord's direction over a short step matches it.
  for (double s = 0.01; s < 0.49; s += 0.05) {
    const Vec3 d = t.at(s + 1e-5).p_W - t.at(s - 1e-5).p_W;
    EXPECT_NEAR(angle_diff(std::atan2(d.y(), d.x()), t.at(s).heading_rad), 0.0, 1e-6) << s;
    EXPECT_NEAR(d.norm(), 2e-5, 1e-10) << "arc length is distance along the curve";
  }
}

TEST(Path, AClosedTrackThatDoesNotCloseIsAnErrorSayingByHowMuch) {
  TrackParams p = stadium_as_segments();
  p.segments[0].length_m += 0.01;  // one straight 1 cm longer
  try {
    const Track t(p);
    FAIL() << "accepted";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.field(), "segments");
    EXPECT_NE(e.expected().find("misses by 10.0"), std::string::npos) << e.expected();
  }
  p.closed = false;  // as an open path it is fine
  EXPECT_NO_THROW(Track{p});
}

TEST(Path, AStadiumEasedByClothoidsClosesWithContinuousCurvature) {
  const Track t(eased_stadium());
  EXPECT_TRUE(t.closed());
  for (double s = 0.0; s < t.length_m(); s += 1e-3) {
    const TrackPoint a = t.at(s), b = t.at(s + 1e-3);
    EXPECT_LT(std::abs(a.curvature_1pm - b.curvature_1pm), 0.08) << "s " << s;
    EXPECT_LT((b.p_W - a.p_W).norm(), 1e-3 + 1e-12) << "s " << s;
  }
}

TEST(Path, AFigureEightClosesAndCrossesItself) {
  const Track t(figure_eight());
  EXPECT_TRUE(t.closed());
  // The crossing: s = 0 and the middle of the long straight are the same point.
  const double l = (0.1 / std::sin(kPi / 6.0)) * std::cos(kPi / 6.0);
  const double s_cross = 2.0 * l + 0.1 * (kPi + kPi / 3.0);
  EXPECT_LT((t.at(s_cross).p_W - t.at(0.0).p_W).norm(), 1e-12);
  EXPECT_NEAR(std::abs(angle_diff(t.at(s_cross).heading_rad, t.at(0.0).heading_rad)),
              2.0 * kPi / 3.0, 1e-12);
}

TEST(Path, AnOpenPathClampsAndTheTrainStopsAtItsEnd) {
  WorldParams w = default_world_params();
  w.track.kind = TrackKind::kSegments;
  w.track.closed = false;
  w.track.segments = {{0.5, 0.0, {}}, {0.3, 5.0, {}}, {0.5, 0.0, {}}};  // a conveyor
  w.train.speed.knots = {{0, 0.2}};
  const Track track(w.track);
  EXPECT_FALSE(track.closed());
  EXPECT_EQ(track.wrap(-1.0), 0.0);
  EXPECT_EQ(track.wrap(5.0), track.length_m());
  const WorldState mid = world_state_at(w, track, core::seconds_to_ticks(2.0), ArmState{});
  EXPECT_FALSE(mid.train.at_end);
  EXPECT_NEAR(mid.train.s_m, 0.4, 1e-12);
  EXPECT_EQ(mid.train.speed_mps, 0.2);
  const WorldState end = world_state_at(w, track, core::seconds_to_ticks(10.0), ArmState{});
  EXPECT_TRUE(end.train.at_end);
  EXPECT_EQ(end.train.s_m, track.length_m());
  EXPECT_EQ(end.train.speed_mps, 0.0);
}

TEST(Path, ARandomTrackIsTheSameForOneSeedClosedSmoothAndWithinItsCurvature) {
  TrackParams p;
  p.kind = TrackKind::kRandom;
  p.random.seed = 7;
  const Track a(p), b(p);
  EXPECT_NEAR(a.length_m(), p.random.length_m, 1e-12);
  EXPECT_TRUE(a.closed());
  double worst_gap = 0.0;
  for (double s = 0.0; s < a.length_m(); s += 0.7e-3) {
    const TrackPoint pa = a.at(s), pb = b.at(s);
    EXPECT_EQ(pa.p_W, pb.p_W);
    EXPECT_LE(std::abs(pa.curvature_1pm), p.random.max_curvature_1pm + 1e-9);
    EXPECT_GT(pa.curvature_1pm, 0.0) << "convex";
    // No jump: a step of 0.1 mm moves the point by 0.1 mm.
    worst_gap = std::max(worst_gap, std::abs((a.at(s + 1e-4).p_W - pa.p_W).norm() - 1e-4));
  }
  EXPECT_LT(worst_gap, 1e-8);
  EXPECT_LT((a.at(0.0).p_W - a.at(a.length_m() - 1e-9).p_W).norm(), 1e-6) << "closes";
  p.random.seed = 8;
  EXPECT_GT((Track(p).at(0.3).p_W - a.at(0.3).p_W).norm(), 1e-3) << "another seed, another track";
}

TEST(Path, ARandomTrackIsDrawnInsideItsRegion) {
  // The loader's region (the tool's reach over the default table) holds every point of every
  // seed's track; a hand-built TrackParams keeps the whole plane, so its draw is the first one.
  const WorldParams w = default_world_params();
  const PlanarRegion reach = tool_reach_region(w);
  EXPECT_EQ(w.track.random.region.min_radius_m, kToolReachMinM);
  EXPECT_EQ(w.track.random.region.max_radius_m, kToolReachMaxM);
  int redrawn = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {  // each draw ~0.2 s
    TrackParams p = w.track;
    p.kind = TrackKind::kRandom;
    p.random.seed = seed;
    const Track in(p);
    for (double s = 0.0; s < in.length_m(); s += 0.01) {
      const Vec3 q = in.at(s).p_W;
      ASSERT_TRUE(reach.contains(q.x(), q.y())) << "seed " << seed << " s " << s;
    }
    p.random.region = PlanarRegion{};
    const Track anywhere(p);
    if ((anywhere.at(0.3).p_W - in.at(0.3).p_W).norm() > 1e-9) ++redrawn;
  }
  EXPECT_GT(redrawn, 0) << "some first draws leave the reach (seeds 2, 4, 5, 6)";
  EXPECT_LT(redrawn, 8) << "the others keep their first draw";
}

TEST(Path, APlanarRegionHoldsWhatLiesInItsRectangleAndRing) {
  PlanarRegion g;
  g.x_min = 0.0, g.x_max = 1.0, g.y_min = -1.0, g.y_max = 1.0;
  g.min_radius_m = 0.4, g.max_radius_m = 0.8;
  EXPECT_TRUE(g.contains(0.6, 0.0));
  EXPECT_FALSE(g.contains(0.3, 0.0));               // inside the ring's hole
  EXPECT_FALSE(g.contains(0.7, 0.5));               // beyond its outer radius
  EXPECT_FALSE(g.contains(-0.1, 0.5));              // off the rectangle
  EXPECT_FALSE(g.contains(0.405, 0.0, 0.01));       // not 1 cm to spare
  EXPECT_TRUE(PlanarRegion{}.contains(-5.0, 7.0));  // the default: the whole plane
}

TEST(Path, ARandomTrackThatCannotMeetItsCurvatureIsAnError) {
  TrackParams p;
  p.kind = TrackKind::kRandom;
  p.random.length_m = 0.5;  // a 0.5 m loop bends at ≥ 4π/0.5 … far above 2 1/m
  p.random.max_curvature_1pm = 2.0;
  EXPECT_THROW(Track{p}, core::Error);
}

}  // namespace
}  // namespace trackgrasp::world

// The bias calibration's map of the rendered point's error per place (host/bias_map.hpp).
#include "trackgrasp/host/bias_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "bench/alloc_counter.hpp"

namespace trackgrasp::host {
namespace {

using core::Vec3;

TablePlane table() {
  TablePlane t;  // x 0.25 .. 1.55, y −0.8 .. 0.8
  return t;
}

TEST(BiasMap, ItAveragesTheSamplesAroundAPlaceWeightedByTheirCounts) {
  BiasMap map(table(), 0.02);
  EXPECT_FALSE(map.at(Vec3(0.9, 0.0, 0.0)));
  // Two samples in one cell, one in its neighbour: below kMinSamples with two.
  map.add(Vec3(0.901, 0.001, 0.0), Vec3(0.010, 0.0, -0.020));
  map.add(Vec3(0.905, 0.005, 0.0), Vec3(0.020, 0.0, -0.010));
  EXPECT_FALSE(map.at(Vec3(0.905, 0.005, 0.0))) << "two samples are too few";
  map.add(Vec3(0.925, 0.005, 0.0), Vec3(0.030, 0.006, 0.0));  // the next cell in x
  ASSERT_EQ(map.samples(), 3u);
  // Within ±1 cell of either: the mean of all three.
  for (const Vec3& p : {Vec3(0.905, 0.005, 0.0), Vec3(0.925, 0.005, 0.0)}) {
    const auto b = map.at(p);
    ASSERT_TRUE(b);
    EXPECT_NEAR(b->x(), 0.020, 1e-12);
    EXPECT_NEAR(b->y(), 0.002, 1e-12);
    EXPECT_NEAR(b->z(), -0.010, 1e-12);
  }
  // Two cells away from the first (the third only as a neighbour): too few again.
  EXPECT_FALSE(map.at(Vec3(0.865, 0.005, 0.0)));
  // Far away: nothing.
  EXPECT_FALSE(map.at(Vec3(0.5, 0.5, 0.0)));
  // The height plays no part in the place.
  EXPECT_TRUE(map.at(Vec3(0.905, 0.005, 0.3)));
}

TEST(BiasMap, OffTheTableAndNonFiniteSamplesAreIgnored) {
  BiasMap map(table(), 0.02);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 5; ++i) {
    map.add(Vec3(0.2, 0.0, 0.0), Vec3(0.01, 0.0, 0.0));   // x below the table
    map.add(Vec3(0.9, 0.81, 0.0), Vec3(0.01, 0.0, 0.0));  // y beyond it
    map.add(Vec3(nan, 0.0, 0.0), Vec3(0.01, 0.0, 0.0));
    map.add(Vec3(0.9, 0.0, 0.0), Vec3(nan, 0.0, 0.0));
  }
  EXPECT_EQ(map.samples(), 0u);
  EXPECT_FALSE(map.at(Vec3(nan, 0.0, 0.0)));
  for (int i = 0; i < 5; ++i) map.add(Vec3(0.26, -0.79, 0.0), Vec3(0.0, 0.01, 0.0));  // a corner
  const auto b = map.at(Vec3(0.26, -0.79, 0.0));
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->y(), 0.01, 1e-12);
}

TEST(BiasMap, AddAndAtAllocateNothing) {
  BiasMap map(table(), 0.02);
  const std::int64_t before = bench::operator_new_calls();
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p(0.3 + 0.001 * i, 0.1, 0.0);
    map.add(p, Vec3(0.01, 0.0, 0.0));
    const auto b = map.at(p);
    EXPECT_TRUE(!b || std::abs(b->x() - 0.01) < 1e-12);
  }
  EXPECT_EQ(bench::operator_new_calls() - before, 0);
}

}  // namespace
}  // namespace trackgrasp::host

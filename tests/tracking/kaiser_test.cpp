#include "trackgrasp/tracking/kaiser.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::tracking {
namespace {

TEST(KaiserDesign, ThirtyDecibelsAndTransitionFiveHundredthsGiveThirtyTapsAndBeta2_1166) {
  const KaiserDesign d = kaiser_design(30.0, 0.05);
  EXPECT_EQ(d.taps, 30);
  // β = 0.5842·9^0.4 + 0.07886·9 = 2.11662…; the issue quotes 2.1166.
  EXPECT_NEAR(d.beta, 2.1166, 5e-5);
  // N = 22 / (2.285 · 2π · 0.05) = 30.647…, truncated to 30.
  EXPECT_NEAR(d.order_exact, 22.0 / (2.285 * 2.0 * std::numbers::pi * 0.05), 1e-12);
  EXPECT_NEAR(d.order_exact, 30.647, 1e-3);
}

TEST(KaiserDesign, BetaFollowsKaisersThreeBranches) {
  EXPECT_EQ(kaiser_beta(20.0), 0.0);
  EXPECT_NEAR(kaiser_beta(21.0), 0.0, 1e-15);
  EXPECT_NEAR(kaiser_beta(60.0), 0.1102 * 51.3, 1e-12);
  EXPECT_NEAR(kaiser_beta(50.0), 0.5842 * std::pow(29.0, 0.4) + 0.07886 * 29.0, 1e-12);
}

TEST(KaiserDesign, RejectsOutOfRangeArguments) {
  EXPECT_THROW(kaiser_design(8.0, 0.05), core::Error);
  EXPECT_THROW(kaiser_design(30.0, 0.0), core::Error);
  EXPECT_THROW(kaiser_design(30.0, 0.6), core::Error);
  EXPECT_THROW(kaiser_design(NAN, 0.05), core::Error);
}

TEST(BesselI0, MatchesTabulatedValues) {
  // Abramowitz & Stegun, Table 9.8 (and I0(β) for the design β computed to 16 digits).
  constexpr double kRelTol = 1e-14;  // the series has only positive terms: a few ulp
  EXPECT_EQ(bessel_i0(0.0), 1.0);
  EXPECT_NEAR(bessel_i0(1.0) / 1.266065877752008, 1.0, kRelTol);
  EXPECT_NEAR(bessel_i0(2.0) / 2.279585302336067, 1.0, kRelTol);
  EXPECT_NEAR(bessel_i0(5.0) / 27.23987182360445, 1.0, kRelTol);
  EXPECT_NEAR(bessel_i0(10.0) / 2815.716628466254, 1.0, kRelTol);
  EXPECT_NEAR(bessel_i0(-3.0) / 4.880792585865024, 1.0, kRelTol);
}

TEST(BesselScaled, SeriesAndAsymptoticBranchesAgreeAndMatchKnownValues) {
  constexpr double kRelTol = 1e-13;
  // e^{−x} I0(x), e^{−x} I1(x) at x = 1, 10 (A&S 9.8); at 50 against the unscaled series.
  EXPECT_NEAR(bessel_i0_scaled(1.0) / 0.4657596075936404, 1.0, kRelTol);
  EXPECT_NEAR(bessel_i1_scaled(1.0) / 0.2079104153497085, 1.0, kRelTol);
  EXPECT_NEAR(bessel_i0_scaled(10.0) / 0.1278333371634286, 1.0, kRelTol);
  EXPECT_NEAR(bessel_i1_scaled(10.0) / 0.1212626813844555, 1.0, kRelTol);
  EXPECT_NEAR(bessel_i0_scaled(50.0) / (bessel_i0(50.0) * std::exp(-50.0)), 1.0, kRelTol);
  EXPECT_EQ(bessel_i1_scaled(-1.0), -bessel_i1_scaled(1.0));
  // Continuity across the branch switch at 20.
  for (double x : {19.999, 20.0, 20.001}) {
    const double series_i0 = bessel_i0(x) * std::exp(-x);
    EXPECT_NEAR(bessel_i0_scaled(x) / series_i0, 1.0, 1e-13) << x;
  }
  EXPECT_TRUE(std::isfinite(bessel_i0_scaled(1e6)));
  EXPECT_TRUE(std::isfinite(bessel_i1_scaled(1e6)));
}

TEST(KaiserWindow, IsSymmetricSumsToOneAndPeaksInTheMiddle) {
  const KaiserDesign d = kaiser_design(30.0, 0.05);
  const std::vector<double> w = kaiser_window(d.taps, d.beta);
  ASSERT_EQ(w.size(), 30u);
  for (std::size_t n = 0; n < w.size(); ++n) EXPECT_EQ(w[n], w[w.size() - 1 - n]) << n;
  EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 1.0, 1e-15);
  // Edge/centre ratio is 1/I0(β) (r = 1 at the ends; the centre pair has r = 1/29).
  const double centre = bessel_i0(d.beta * std::sqrt(1.0 - 1.0 / (29.0 * 29.0)));
  EXPECT_NEAR(w.front() / w[14], 1.0 / centre, 1e-14);
  for (std::size_t n = 1; n < 15; ++n) EXPECT_GT(w[n], w[n - 1]);
}

TEST(KaiserWindow, BetaZeroIsTheRectangularWindow) {
  for (double v : kaiser_window(7, 0.0)) EXPECT_NEAR(v, 1.0 / 7.0, 1e-16);
  EXPECT_EQ(kaiser_window(1, 2.0), std::vector<double>{1.0});
}

TEST(KaiserMovingAverage, FullWindowMeanRefersToTheCentreSample) {
  const KaiserDesign d = kaiser_design(30.0, 0.05);
  KaiserMovingAverage avg(d);
  EXPECT_EQ(avg.mean(), 0.0);
  // A ramp: the symmetric window returns the value at the centre, (M − 1)/2 = 14.5 back.
  for (int k = 0; k < 100; ++k) avg.push(static_cast<double>(k), core::cycles_to_ticks(k));
  EXPECT_NEAR(avg.mean(), 99.0 - 14.5, 1e-12);
  EXPECT_NEAR(avg.mean_time_s(), -14.5 / 60.0, 1e-12);
}

TEST(KaiserMovingAverage, ColdStartIsAConvexCombinationOfTheSamplesSoFar) {
  KaiserMovingAverage avg(kaiser_design(30.0, 0.05));
  avg.push(3.0, 0);
  EXPECT_EQ(avg.mean(), 3.0);
  avg.push(3.0, 1);
  EXPECT_NEAR(avg.mean(), 3.0, 1e-15);
  avg.reset();
  EXPECT_EQ(avg.size(), 0u);
  EXPECT_EQ(avg.mean(), 0.0);
}

}  // namespace
}  // namespace trackgrasp::tracking

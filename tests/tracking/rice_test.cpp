#include "trackgrasp/tracking/rice.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace trackgrasp::tracking {
namespace {

// Composite Simpson of s^k p(s) over [0, s0 + 14σ] (the tail beyond is < e^{−98}).
double rice_numeric_moment(double s0, double sigma, int k) {
  const int n = 40000;  // even
  const double hi = s0 + 14.0 * sigma;
  const double h = hi / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double s = i * h;
    const double f = std::pow(s, k) * rice_density(s, s0, sigma);
    sum += f * ((i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0));
  }
  return sum * h / 3.0;
}

TEST(RiceMoments, MatchNumericalIntegrationOfTheDensity) {
  // Simpson with 40000 panels on a smooth density: error ≪ 1e−10 relative.
  constexpr double kRelTol = 1e-10;
  const double cases[][2] = {{0.0, 1.0},   {0.5, 1.0},   {1.0, 1.0},  {3.0, 1.0},     {10.0, 1.0},
                             {5e-3, 2e-3}, {5e-3, 1e-2}, {40.0, 1.0}, {0.004, 0.0007}};
  for (const auto& c : cases) {
    const double s0 = c[0], sigma = c[1];
    EXPECT_NEAR(rice_numeric_moment(s0, sigma, 0), 1.0, kRelTol) << s0 << " " << sigma;
    EXPECT_NEAR(rice_numeric_moment(s0, sigma, 1) / rice_mean(s0, sigma), 1.0, kRelTol)
        << s0 << " " << sigma;
    EXPECT_NEAR(rice_numeric_moment(s0, sigma, 2) / rice_second_moment(s0, sigma), 1.0, kRelTol)
        << s0 << " " << sigma;
  }
}

TEST(RiceMoments, ZeroS0IsTheRayleighMeanAndLargeRhoTendsToS0) {
  EXPECT_NEAR(rice_mean(0.0, 2.0), 2.0 * std::sqrt(std::numbers::pi / 2.0), 1e-14);
  // E[s] = s0 + σ²/(2 s0) + O(σ⁴/s0³): at ρ = 1000 the relative excess is 5e−7.
  for (double rho : {100.0, 1000.0, 1e5}) {
    const double m = rice_mean(rho, 1.0);
    EXPECT_TRUE(std::isfinite(m));
    EXPECT_NEAR(m / rho - 1.0, 0.5 / (rho * rho), 0.2 / std::pow(rho, 4.0) + 1e-15) << rho;
  }
  EXPECT_EQ(rice_mean(3.0, 0.0), 3.0);
}

TEST(RiceMomentRatio, FallsMonotonicallyFromFourOverPiTowardsOne) {
  EXPECT_NEAR(rice_moment_ratio(0.0), 4.0 / std::numbers::pi, 1e-15);
  double prev = rice_moment_ratio(0.0);
  for (int i = 1; i <= 5000; ++i) {
    const double g = rice_moment_ratio(0.01 * i);
    EXPECT_LT(g, prev) << 0.01 * i;
    prev = g;
  }
  EXPECT_GT(prev, 1.0);
}

TEST(RiceInverter, RoundTripsRhoFromZeroToFifty) {
  const RiceInverter& inv = rice_inverter();
  // ρ ≥ 0.5: ρ, s0 and σ to 1e−9 relative (measured: ~1e−15). Below, g − 4/π ∝ ρ⁴, so a
  // rounding error δg ≈ 2e−16 in g moves ρ by δg/g'(ρ) ∝ 1/ρ³ (about 1e−4 at ρ → 0 in the
  // worst case): there ρ is checked absolutely and the moments relatively.
  double worst_rel = 0.0, worst_small = 0.0;
  for (int i = 0; i <= 5000; ++i) {
    const double rho = 0.01 * i;
    for (double sigma : {1e-3, 1.0}) {
      const double s0 = rho * sigma;
      const RiceEstimate e = inv.invert(rice_mean(s0, sigma), rice_second_moment(s0, sigma));
      if (rho >= 0.5) {
        worst_rel = std::max(worst_rel, std::abs(e.rho - rho) / rho);
        EXPECT_NEAR(e.sigma / sigma, 1.0, 1e-9) << rho;
        EXPECT_NEAR(e.s0 / s0, 1.0, 1e-9) << rho;
      } else {
        worst_small = std::max(worst_small, std::abs(e.rho - rho));
        EXPECT_NEAR(rice_mean(e.s0, e.sigma) / rice_mean(s0, sigma), 1.0, 1e-13) << rho;
        EXPECT_NEAR(e.sigma / sigma, 1.0, 1e-7) << rho;
      }
    }
  }
  EXPECT_LT(worst_rel, 1e-9);
  EXPECT_LT(worst_small, 1e-6);
  std::cout << "round trip: max |Δρ|/ρ for ρ in [0.5, 50] = " << worst_rel
            << ", max |Δρ| for ρ < 0.5 = " << worst_small << "\n";
}

TEST(RiceInverter, BeyondTheTableTheLargeRhoExpansionIsContinuousAndAccurate) {
  const RiceInverter& inv = rice_inverter();
  // (2 − g)/(g − 1) = ρ² + 1/2 + O(ρ⁻²): relative error in ρ of O(ρ⁻⁴), ≤ 1e−6 from ρ = 50.
  for (double rho : {50.0, 50.5, 60.0, 100.0, 300.0}) {
    const double r = inv.rho_from_ratio(rice_moment_ratio(rho));
    EXPECT_NEAR(r / rho, 1.0, 1e-6) << rho;
  }
  // Just past the table's end the result never drops below 50 (monotone in g).
  EXPECT_GE(inv.rho_from_ratio(std::nextafter(rice_moment_ratio(50.0), 0.0)), 50.0);
}

TEST(RiceInverter, RatioAtOrAboveFourOverPiClampsToZeroS0) {
  const RiceInverter& inv = rice_inverter();
  const double s1 = 2.0;
  for (double g : {4.0 / std::numbers::pi, 1.3, 2.0, 10.0}) {
    const RiceEstimate e = inv.invert(s1, g * s1 * s1);
    EXPECT_EQ(e.s0, 0.0) << g;
    EXPECT_TRUE(e.clamped_zero);
    EXPECT_NEAR(e.sigma, std::sqrt(g * s1 * s1 / 2.0), 1e-14) << g;
  }
}

TEST(RiceInverter, NoSpreadAndDegenerateInputNeverGiveNaN) {
  const RiceInverter& inv = rice_inverter();
  RiceEstimate e = inv.invert(0.005, 0.005 * 0.005);  // g = 1: noise-free steps
  EXPECT_EQ(e.s0, 0.005);
  EXPECT_EQ(e.sigma, 0.0);
  e = inv.invert(0.005, 0.005 * 0.005 * (1.0 + 1e-6));  // beyond the table: Gaussian limit
  EXPECT_NEAR(e.s0 / 0.005, 1.0, 1e-6);
  EXPECT_GE(e.rho, RiceInverter::kRhoMax);
  for (auto [s1, s2] :
       {std::pair{0.0, 0.0}, {0.0, 1.0}, {-1.0, 1.0}, {NAN, 1.0}, {1.0, INFINITY}}) {
    e = inv.invert(s1, s2);
    EXPECT_TRUE(std::isfinite(e.s0) && std::isfinite(e.sigma)) << s1 << " " << s2;
  }
}

}  // namespace
}  // namespace trackgrasp::tracking

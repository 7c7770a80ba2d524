#include "trackgrasp/tracking/paper_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::tracking {
namespace {

using core::Vec3;
constexpr core::Ticks kT = core::kTicksPerCycle;  // 1/60 s
constexpr double kTs = 1.0 / 60.0;

PaperFilter make(PaperFilterConfig::Reading reading) {
  PaperFilterConfig c;
  c.reading = reading;
  return PaperFilter(c);
}

// Counter-clockwise circle of radius r about the origin at speed v (sign of v: direction).
Vec3 on_circle(double r, double v, double t_s, double z = 0.1) {
  const double a = v * t_s / r;
  return Vec3(r * std::cos(a), r * std::sin(a), z);
}

TEST(PaperFilterFactory, ReadsItsParametersAndRejectsUnknownOnes) {
  EXPECT_EQ(make_paper_filter({})->name(), "paper");
  EXPECT_NO_THROW(make_paper_filter({{"reading", 0.0}, {"attenuation_db", 40.0}}));
  EXPECT_THROW(make_paper_filter({{"reading", 2.0}}), core::Error);
  EXPECT_THROW(make_paper_filter({{"reading", 0.5}}), core::Error);
  EXPECT_THROW(make_paper_filter({{"theta", 0.5}}), core::Error);
  EXPECT_THROW(make_paper_filter({{"z_theta", 1.0}}), core::Error);
  const PaperFilter f = make(PaperFilterConfig::Reading::kChord);
  EXPECT_EQ(f.design().taps, 30);
}

TEST(PaperFilter, BeforeTheFirstMeasurementPredictsTheOriginUninitialised) {
  PaperFilter f = make(PaperFilterConfig::Reading::kChord);
  f.update(0, std::nullopt);
  const FilterOutput out = f.predict(10 * kT);
  EXPECT_FALSE(out.initialised);
  EXPECT_EQ(out.p_W, Vec3::Zero());
  EXPECT_THROW(f.update(-1, std::nullopt), core::Error);  // time going backwards
}

TEST(PaperFilter, BothReadingsPredictANoiseFreeStraightLineExactly) {
  for (auto reading : {PaperFilterConfig::Reading::kLiteral, PaperFilterConfig::Reading::kChord}) {
    PaperFilter f = make(reading);
    const Vec3 p0(0.1, -0.2, 0.05), v(0.24, -0.18, 0.01);  // 0.3 m/s in XY
    for (int k = 0; k < 100; ++k) f.update(k * kT, p0 + v * (k * kTs));
    const double h = 0.35;
    const FilterOutput out = f.predict(99 * kT + static_cast<core::Ticks>(h * 6e6));
    EXPECT_LT((out.p_W - (p0 + v * (99 * kTs + h))).norm(), 1e-9) << static_cast<int>(reading);
    EXPECT_LT((out.v_W - v).head<2>().norm(), 1e-9);
    EXPECT_NEAR(out.v_W.z(), v.z(), 1e-6);  // α-β-γ: converged from v_z = 0 at θ^k k² rate
    EXPECT_NEAR(out.heading_rad, std::atan2(-0.18, 0.24), 1e-9);
    EXPECT_NEAR(out.curvature_1pm, 0.0, 1e-6);
    EXPECT_NEAR(f.diagnostics().s0_m, 0.3 * kTs, 1e-12);
  }
}

TEST(PaperFilter, AShortGapBreaksTheChainOfStepsButKeepsTheMotion) {
  for (auto reading : {PaperFilterConfig::Reading::kLiteral, PaperFilterConfig::Reading::kChord}) {
    PaperFilter f = make(reading);
    const Vec3 v(0.0, 0.3, 0.0);
    for (int k = 0; k < 60; ++k) f.update(k * kT, v * (k * kTs));
    for (int k = 60; k < 66; ++k) f.update(k * kT, std::nullopt);  // 0.1 s without measurements
    const double s0_before = f.diagnostics().s0_m;
    f.update(66 * kT, v * (66 * kTs));  // spans 7 periods: no s sample from it
    EXPECT_EQ(f.diagnostics().s0_m, s0_before) << static_cast<int>(reading);
    const FilterOutput out = f.predict(66 * kT + 21 * kT);
    EXPECT_NEAR(out.heading_rad, std::numbers::pi / 2, 1e-9) << static_cast<int>(reading);
    EXPECT_LT((out.p_W - v * (87 * kTs)).norm(), 1e-9) << static_cast<int>(reading);
  }
}

TEST(PaperFilter, ANoiseFreeCircleGivesItsCurvatureWithTheSignOfTheTurn) {
  for (double v : {0.3, -0.3}) {  // counter-clockwise, clockwise
    for (auto reading :
         {PaperFilterConfig::Reading::kLiteral, PaperFilterConfig::Reading::kChord}) {
      PaperFilter f = make(reading);
      for (int k = 0; k < 120; ++k) f.update(k * kT, on_circle(0.3, v, k * kTs));
      const double h = 0.35;
      const FilterOutput out = f.predict(119 * kT + static_cast<core::Ticks>(h * 6e6));
      // κ = tan(φ0)/s0 with φ0 = θ, s0 = 2R sin(θ/2): 1/R to O(θ²) = 3e−4 relative.
      EXPECT_NEAR(out.curvature_1pm, (v > 0 ? 1.0 : -1.0) / 0.3, 1e-3 / 0.3);
      const double err = (out.p_W - on_circle(0.3, v, 119 * kTs + h)).norm();
      // Literal: the estimate is the measurement, the walk is exact (vertices on the circle).
      // Chord: the window-averaged start lies inside the arc (2 mm at R = 0.3 m, see docs).
      EXPECT_LT(err, reading == PaperFilterConfig::Reading::kLiteral ? 1e-4 : 3e-3)
          << v << " " << static_cast<int>(reading) << " err " << err;
      std::cout << "circle v=" << v << " reading=" << static_cast<int>(reading)
                << " error at 0.35 s: " << err * 1e3 << " mm\n";
    }
  }
}

struct StepRecovery {
  double s1 = 0, s0_window = 0, sigma_window = 0;  // means over the run of per-window values
  double s0_run = 0, sigma_run = 0;                // inversion of the run-long mean moments
};

// Chord reading on a straight line at `v` with per-axis noise σ; 6000 samples (100 s).
StepRecovery recover_step(double v, double sigma, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  PaperFilter f = make(PaperFilterConfig::Reading::kChord);
  double s0 = 0, s1 = 0, s2 = 0, sig = 0;
  int n = 0;
  for (int k = 0; k < 6000; ++k) {
    // Sequenced draws in GCC's order (y, then x): Vec3(noise(rng), noise(rng), ...) leaves the
    // order to the compiler, and the values pinned below are for this seed's realisation.
    const double ny = noise(rng);
    const double nx = noise(rng);
    f.update(k * kT, Vec3(v * k * kTs + nx, ny, 0.0));
    if (k < 30) continue;
    const PaperFilterDiagnostics& d = f.diagnostics();
    s0 += d.s0_m, s1 += d.s1_m, s2 += d.s2_m2, sig += d.sigma_meas_m;
    ++n;
  }
  StepRecovery r{s1 / n, s0 / n, sig / n, 0, 0};
  const RiceEstimate e = rice_inverter().invert(s1 / n, s2 / n);
  r.s0_run = e.s0;
  r.sigma_run = e.sigma / std::sqrt(2.0);  // σ' = √2 σ in the chord reading
  return r;
}

TEST(PaperFilter, ChordReadingRecoversTheStepWhereTheRiceInversionIsWellConditioned) {
  const std::uint32_t seed = 20261215;
  // 30 cm/s, σ = 2 mm: s0 = 5 mm, σ' = 2.8 mm, ρ = 1.77. Tolerances from the measured values
  // (printed) with margin: window-level s0 is a nonlinear function of noisy moments.
  const double step = 0.3 * kTs;
  const StepRecovery r = recover_step(0.3, 0.002, seed);
  std::cout << "sigma 2 mm: s1 " << r.s1 * 1e3 << " s0(window) " << r.s0_window * 1e3 << " s0(run) "
            << r.s0_run * 1e3 << " sigma(window) " << r.sigma_window * 1e3 << " sigma(run) "
            << r.sigma_run * 1e3 << " mm\n";
  EXPECT_GT(r.s1, 1.1 * step) << "seed " << seed;               // the raw mean is biased ...
  EXPECT_NEAR(r.s0_run, step, 0.03 * step) << "seed " << seed;  // ... the inversion is not
  EXPECT_NEAR(r.sigma_run, 0.002, 0.03 * 0.002) << "seed " << seed;
  EXPECT_NEAR(r.s0_window, step, 0.15 * step) << "seed " << seed;
  EXPECT_NEAR(r.sigma_window, 0.002, 0.15 * 0.002) << "seed " << seed;
}

TEST(PaperFilter, ChordReadingCannotResolveTheStepWhenNoiseDominatesIt) {
  // 30 cm/s, σ = 5 and 10 mm: ρ = 0.71 and 0.35, where g(ρ) differs from 4/π by 6e−3 and
  // 4e−4 relative, less than the sampling noise of g even over the whole run: the inversion
  // clamps (s0 = 0) or guesses. Pinned so that the docs' explanation stays true.
  for (double sigma : {0.005, 0.010}) {
    const StepRecovery r = recover_step(0.3, sigma, 20261215);
    std::cout << "sigma " << sigma * 1e3 << " mm: s1 " << r.s1 * 1e3 << " s0(window) "
              << r.s0_window * 1e3 << " s0(run) " << r.s0_run * 1e3 << " sigma(window) "
              << r.sigma_window * 1e3 << " sigma(run) " << r.sigma_run * 1e3 << " mm\n";
    EXPECT_GT(r.s1, 1.8 * 0.3 * kTs);
    EXPECT_LT(r.s0_run, 0.5 * 0.3 * kTs);          // measured: clamped to 0 for this seed
    EXPECT_NEAR(r.sigma_run, sigma, 0.2 * sigma);  // σ is still found: s2 = s0² + 2σ'²
  }
}

TEST(PaperFilter, GapsReversalsStopsAndDuplicatesNeverGiveNaN) {
  const std::uint32_t seed = 7;
  for (auto reading : {PaperFilterConfig::Reading::kLiteral, PaperFilterConfig::Reading::kChord}) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.003);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    PaperFilter f = make(reading);
    double x = 0.0, v = 0.3;
    for (int k = 0; k < 3000; ++k) {
      const core::Ticks t = k * kT + (k > 2000 ? 300 * kT : 0);  // a 5 s gap: restart
      if (k % 400 == 0) v = -v;                                  // reversals
      if (k >= 1200 && k < 1300) v = 0.0;                        // stopped, noise-free
      if (k == 1300) v = 0.3;
      x += v * kTs;
      const bool drop = u(rng) < 0.2 || (k >= 500 && k < 540);
      std::optional<Vec3> m;
      if (!drop) {
        if (k >= 1200 && k < 1300) {
          m = Vec3(x, 0.0, 0.0);
        } else {  // z, y, x: GCC's order of Vec3(x + noise(rng), noise(rng), noise(rng))
          const double nz = noise(rng), ny = noise(rng), nx = noise(rng);
          m = Vec3(x + nx, ny, nz);
        }
      }
      f.update(t, m);
      if (k % 97 == 0 && m) f.update(t, m);  // a second measurement of the same instant
      for (double h : {0.0, 0.1, 0.35, 2.0}) {
        const FilterOutput out = f.predict(t + static_cast<core::Ticks>(h * 6e6));
        ASSERT_TRUE(out.p_W.allFinite() && out.v_W.allFinite()) << k << " seed " << seed;
        ASSERT_TRUE(std::isfinite(out.heading_rad) && std::isfinite(out.curvature_1pm)) << k;
      }
    }
    f.reset();
    EXPECT_FALSE(f.predict(0).initialised);
  }
}

// The literal reading's along-track error a(k) = P(k) − X(k) on a straight line, linearised:
// s(k) = s0 − a(k) to first order, so ŝ0(k) = Σ_j w_j s(k − j) and
//   a(k+1) = a(k) + ŝ0(k) − s0 = a(k) − Σ_{j=0}^{M−1} w_j a(k − j),
// characteristic polynomial z^M − z^{M−1} + Σ_j w_j z^{M−1−j} (docs/tracking.md).
double literal_loop_spectral_radius(const std::vector<double>& w) {
  const int m = static_cast<int>(w.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, m);
  A(0, 0) = 1.0 - w[0];
  for (int j = 1; j < m; ++j) A(0, j) = -w[static_cast<std::size_t>(j)];
  for (int i = 1; i < m; ++i) A(i, i - 1) = 1.0;
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

TEST(PaperFilter, LiteralReadingErrorLoopHasARootOutsideTheUnitCircle) {
  const KaiserDesign d = kaiser_design(30.0, 0.05);
  const double radius = literal_loop_spectral_radius(kaiser_window(d.taps, d.beta));
  std::cout << "literal error loop: largest root modulus " << radius << "\n";
  // The independent analysis quoted "about 1.058"; this linearisation gives 1.05778.
  EXPECT_NEAR(radius, 1.0578, 5e-4);
}

TEST(PaperFilter, LiteralReadingAmplifiesAnAlongTrackKickAtTheLoopsRootModulus) {
  // Noise-free straight line; one measurement displaced 1 nm along the track. The literal
  // estimate's error must then grow by the spectral radius per step (while still linear).
  PaperFilter f = make(PaperFilterConfig::Reading::kLiteral);
  const double v = 0.3;
  std::vector<double> err;
  for (int k = 0; k < 400; ++k) {
    Vec3 p(v * k * kTs, 0.0, 0.0);
    if (k == 100) p.x() += 1e-9;
    f.update(k * kT, p);
    if (k > 100) err.push_back(std::abs(f.predict(k * kT).p_W.x() - v * k * kTs));
  }
  auto envelope = [&](std::size_t from) {
    double m = 0.0;
    for (std::size_t i = from; i < from + 60; ++i) m = std::max(m, err[i]);
    return m;
  };
  const double growth = std::pow(envelope(200) / envelope(60), 1.0 / 140.0);
  std::cout << "literal: simulated growth per step " << growth << " (|a| at k=400: " << err.back()
            << " m)\n";
  EXPECT_NEAR(growth, 1.0578, 0.01);
}

}  // namespace
}  // namespace trackgrasp::tracking

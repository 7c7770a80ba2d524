// Baseline filters (abg, cv, ca, ctrv, imm) behind make_filter(): accuracy on noise-free and
// noisy straight lines and circles, robustness (gaps, zero dt, reversal), errors, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "abg_filter.hpp"
#include "ctrv_filter.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::tracking {
namespace {

using core::Ticks;
using core::Vec3;

const std::vector<std::string> kBaselines = {"abg", "cv", "ca", "ctrv", "imm"};
constexpr double kSpeedMps = 0.2;
constexpr double kRadiusM = 0.3;
constexpr double kHorizonS = 0.35;   // 15-cycle latency + the paper's 0.1 s (issue 4)
constexpr double kSettleS = 4.0;     // errors are counted after this
constexpr double kDurationS = 12.0;  // 720 samples at 60 Hz
constexpr Ticks kHorizonTicks = static_cast<Ticks>(kHorizonS * core::kTicksPerSecond);

using Trajectory = std::function<Vec3(double t_s)>;

Vec3 straight(double t) {
  const double a = 10.0 * 3.14159265358979 / 180.0;
  return Vec3(0.1, -0.2, 0.05) + kSpeedMps * t * Vec3(std::cos(a), std::sin(a), 0.0);
}
Vec3 circle(double t) {
  const double w = kSpeedMps / kRadiusM;
  return Vec3(kRadiusM * std::cos(w * t), kRadiusM * std::sin(w * t), 0.1);
}

bool finite(const FilterOutput& o) {
  return o.p_W.allFinite() && o.v_W.allFinite() && std::isfinite(o.heading_rad) &&
         std::isfinite(o.curvature_1pm);
}

struct Stats {
  double rms_m = 0.0;
  double max_m = 0.0;
  bool all_finite = true;
};

/// Runs `name` over `traj` at 60 Hz with Gaussian noise σ (per axis) and returns the error of
/// the kHorizonS prediction after kSettleS.
Stats run(const std::string& name, const Trajectory& traj, double sigma_m, unsigned seed) {
  auto f = make_filter(name);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Stats s;
  double sum2 = 0.0;
  int count = 0;
  for (core::Cycles k = 0; core::cycles_to_seconds(k) < kDurationS; ++k) {
    const Ticks t = core::cycles_to_ticks(k);
    const double ts = core::ticks_to_seconds(t);
    const Vec3 z = traj(ts) + sigma_m * Vec3(n(rng), n(rng), n(rng));
    f->update(t, z);
    const FilterOutput o = f->predict(t + kHorizonTicks);
    s.all_finite = s.all_finite && finite(o) && o.initialised;
    if (ts < kSettleS) continue;
    const double e = (o.p_W - traj(core::ticks_to_seconds(t + kHorizonTicks))).norm();
    sum2 += e * e;
    s.max_m = std::max(s.max_m, e);
    ++count;
  }
  s.rms_m = std::sqrt(sum2 / count);
  return s;
}

TEST(BaselineFilters, FilterNamesListsEveryBaselineOnceAndEachNameConstructs) {
  const auto names = filter_names();
  for (const auto& b : kBaselines) {
    EXPECT_EQ(std::count(names.begin(), names.end(), b), 1) << b;
  }
  for (const auto& n : names) {
    auto f = make_filter(n);
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(f->name(), n);
  }
}

TEST(BaselineFilters, UnknownFilterNameThrowsErrorNamingIt) {
  try {
    make_filter("kalmann");
    FAIL() << "no throw";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), "--filter");
    EXPECT_EQ(e.field(), "kalmann");
    EXPECT_NE(std::string(e.what()).find("abg"), std::string::npos);  // lists the choices
  }
}

TEST(BaselineFilters, UnknownOrOutOfRangeParamThrowsErrorNamingIt) {
  for (const auto& name : kBaselines) {
    try {
      make_filter(name, {{"thetta", 0.5}});
      FAIL() << name;
    } catch (const core::Error& e) {
      EXPECT_EQ(e.source(), "--param") << name;
      EXPECT_EQ(e.field(), "thetta") << name;
    }
  }
  EXPECT_THROW(make_filter("abg", {{"theta", 1.0}}), core::Error);
  EXPECT_THROW(make_filter("cv", {{"r_m", -1.0}}), core::Error);
  EXPECT_THROW(make_filter("imm", {{"p_stay", NAN}}), core::Error);
  EXPECT_NO_THROW(make_filter("abg", {{"theta", 0.9}}));
  EXPECT_NO_THROW(make_filter("ctrv", {{"q_w", 1.0}, {"r_m", 0.005}}));
}

TEST(BaselineFilters, BeforeAnyMeasurementPredictReturnsUninitialisedOrigin) {
  for (const auto& name : kBaselines) {
    auto f = make_filter(name);
    f->update(0, std::nullopt);
    const FilterOutput o = f->predict(1000);
    EXPECT_FALSE(o.initialised) << name;
    EXPECT_EQ(o.p_W, Vec3::Zero()) << name;
    f->update(10, Vec3(1, 2, 3));
    EXPECT_TRUE(f->predict(20).initialised) << name;
    f->reset();
    EXPECT_FALSE(f->predict(20).initialised) << name;
  }
}

TEST(BaselineFilters, TimeGoingBackwardsOrNonFiniteMeasurementThrows) {
  for (const auto& name : kBaselines) {
    auto f = make_filter(name);
    f->update(1000, Vec3(0, 0, 0));
    EXPECT_THROW(f->update(999, Vec3(0, 0, 0)), core::Error) << name;
    EXPECT_THROW(f->update(2000, Vec3(NAN, 0, 0)), core::Error) << name;
  }
}

// Noise-free straight line: every model contains constant velocity, so after convergence the
// 0.35 s prediction is essentially exact.
TEST(BaselineFilters, NoiseFreeStraightLinePredictsWithinAMillimetre) {
  constexpr double kTolM = 1e-3;  // well below the 1 cm grasp budget
  for (const auto& name : kBaselines) {
    const Stats s = run(name, straight, 0.0, 1);
    std::printf("straight  %-5s rms %.4f mm  max %.4f mm\n", name.c_str(), 1e3 * s.rms_m,
                1e3 * s.max_m);
    EXPECT_TRUE(s.all_finite) << name;
    EXPECT_LT(s.max_m, kTolM) << name;
  }
}

// Noise-free circle (r = 0.3 m, 0.2 m/s): cv extrapolates along the tangent and misses by
// about the sagitta v²τ²/(2r) ≈ 8 mm; the turn models contain the circle.
TEST(BaselineFilters, NoiseFreeCircleTurnModelsBeatConstantVelocity) {
  std::map<std::string, Stats> s;
  for (const auto& name : kBaselines) {
    s[name] = run(name, circle, 0.0, 1);
    std::printf("circle    %-5s rms %.4f mm  max %.4f mm\n", name.c_str(), 1e3 * s[name].rms_m,
                1e3 * s[name].max_m);
    EXPECT_TRUE(s[name].all_finite) << name;
  }
  EXPECT_GT(s["cv"].rms_m, 4e-3);
  EXPECT_LT(s["ctrv"].rms_m, 0.1 * s["cv"].rms_m);
  EXPECT_LT(s["imm"].rms_m, 0.25 * s["cv"].rms_m);
  EXPECT_LT(s["ctrv"].max_m, 1e-3);
  EXPECT_LT(s["abg"].max_m, 8e-3);  // tracks the centripetal acceleration; lags its rotation
  EXPECT_LT(s["ca"].max_m, 8e-3);
}

TEST(BaselineFilters, NoisyTrajectoriesGiveFiniteReasonableErrors) {
  constexpr double kSigmaM = 0.005;
  constexpr unsigned kSeed = 20240917;
  // Reasonable: a 0.35 s prediction from 5 mm noise should stay within a few σ.
  constexpr double kRmsTolM = 0.025;
  for (const auto& [label, traj] : {std::pair<const char*, Trajectory>{"straight", straight},
                                    std::pair<const char*, Trajectory>{"circle", circle}}) {
    for (const auto& name : kBaselines) {
      const Stats s = run(name, traj, kSigmaM, kSeed);
      std::printf("%-8s σ=5mm %-5s rms %.2f mm  max %.2f mm\n", label, name.c_str(), 1e3 * s.rms_m,
                  1e3 * s.max_m);
      EXPECT_TRUE(s.all_finite) << name << " seed " << kSeed;
      EXPECT_LT(s.rms_m, kRmsTolM) << label << " " << name << " seed " << kSeed;
    }
  }
}

TEST(BaselineFilters, RunsAreDeterministic) {
  for (const auto& name : kBaselines) {
    const Stats a = run(name, circle, 0.005, 7);
    const Stats b = run(name, circle, 0.005, 7);
    EXPECT_EQ(a.rms_m, b.rms_m) << name;
    EXPECT_EQ(a.max_m, b.max_m) << name;
  }
}

// Gaps (short and longer than kMaxCoastS), repeated timestamps and a reversal of direction:
// outputs stay finite, and predictions far into the future too.
TEST(BaselineFilters, NeverNaNThroughGapsZeroDtAndReversal) {
  for (const auto& name : kBaselines) {
    auto f = make_filter(name);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, 0.003);
    bool ok = true;
    auto check = [&](Ticks t) {
      for (Ticks h : {Ticks{0}, kHorizonTicks, Ticks{1000} * core::kTicksPerSecond}) {
        ok = ok && finite(f->predict(t + h));
      }
    };
    // Along x: forward at 0.2 m/s for 3 s, stop, back at 0.2 m/s (a reversal through v = 0).
    auto pos = [](double t) {
      const double x = t < 3.0 ? 0.2 * t : 0.6 - 0.2 * (t - 3.0);
      return Vec3(x, 0.01 * t, 0.0);
    };
    for (core::Cycles k = 0; k < 600; ++k) {
      const Ticks t = core::cycles_to_ticks(k);
      const double ts = core::ticks_to_seconds(t);
      const bool gap = (k >= 100 && k < 130) || (k >= 300 && k < 500);  // 0.5 s and 3.3 s
      if (k == 1) f->update(0, pos(0.0) + Vec3(0.001, 0, 0));           // zero dt at the cold start
      if (gap) {
        f->update(t, std::nullopt);
      } else {
        const Vec3 z = pos(ts) + Vec3(n(rng), n(rng), n(rng));
        f->update(t, z);
        if (k % 50 == 7) f->update(t, z + Vec3(0.002, -0.001, 0.0));  // zero dt, running
      }
      check(t);
    }
    EXPECT_TRUE(ok) << name;
    // After the reversal the velocity points backwards.
    const FilterOutput o = f->predict(core::cycles_to_ticks(599));
    EXPECT_LT(o.v_W.x(), -0.1) << name;
  }
}

TEST(AbgGains, FadingMemoryGainsPutAllThreeClosedLoopPolesAtTheta) {
  // Characteristic polynomial of M = (I − K H) F, K = (α, β/T, γ/T²): z³ − tr z² + m₂ z − det,
  // which must equal (z − θ)³ = z³ − 3θ z² + 3θ² z − θ³.
  for (double theta : {0.5, 0.8, 0.95}) {
    const auto g = detail::abg_gains_from_theta(theta);
    const double T = 1.0 / 60.0;
    Eigen::Matrix3d F;
    F << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
    Eigen::Vector3d K(g.alpha, g.beta / T, g.gamma / (T * T));
    Eigen::Matrix3d IKH = Eigen::Matrix3d::Identity();
    IKH.col(0) -= K;
    const Eigen::Matrix3d M = IKH * F;
    const double tr = M.trace();
    const double m2 = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0) + M(0, 0) * M(2, 2) -
                      M(0, 2) * M(2, 0) + M(1, 1) * M(2, 2) - M(1, 2) * M(2, 1);
    EXPECT_NEAR(tr, 3 * theta, 1e-12) << theta;
    EXPECT_NEAR(m2, 3 * theta * theta, 1e-12) << theta;
    EXPECT_NEAR(M.determinant(), theta * theta * theta, 1e-12) << theta;
  }
}

TEST(TurnCoefficients, SeriesAndClosedFormAgreeAtTheSwitchAndZeroTurnIsExact) {
  const double T = 0.35;
  const auto z = detail::turn_coefficients(0.0, T);
  EXPECT_EQ(z.S, T);
  EXPECT_EQ(z.C, 0.0);
  EXPECT_EQ(z.dC, 0.5 * T * T);
  const double w = detail::kTurnSeriesLimit / T;
  const auto lo = detail::turn_coefficients(w * (1 - 1e-12), T);  // series
  const auto hi = detail::turn_coefficients(w * (1 + 1e-12), T);  // closed form
  EXPECT_NEAR(lo.S, hi.S, 1e-13);
  EXPECT_NEAR(lo.C, hi.C, 1e-13);
  EXPECT_NEAR(lo.dS, hi.dS, 1e-11);
  EXPECT_NEAR(lo.dC, hi.dC, 1e-11);
}

TEST(BaselineFilters, CircleHeadingAndCurvatureOfTurnModelsMatchTheTrack) {
  for (const std::string name : {"ctrv", "imm", "ca", "abg"}) {
    auto f = make_filter(name);
    for (core::Cycles k = 0; k < 600; ++k) f->update(core::cycles_to_ticks(k), circle(k / 60.0));
    const Ticks t = core::cycles_to_ticks(599);
    const FilterOutput o = f->predict(t);
    const double th = kSpeedMps / kRadiusM * core::ticks_to_seconds(t);
    const double heading = std::remainder(th + 3.14159265358979 / 2, 2 * 3.14159265358979);
    EXPECT_NEAR(std::remainder(o.heading_rad - heading, 2 * 3.14159265358979), 0.0, 0.02) << name;
    // imm reports the model-weighted ω̄/|v|: its CV share (μ_CV ≈ 0.2 here) pulls it down.
    const double tol = name == "imm" ? 0.35 / kRadiusM : 0.15 / kRadiusM;  // abg lags ~12 %
    EXPECT_NEAR(o.curvature_1pm, 1.0 / kRadiusM, tol) << name;
  }
}

}  // namespace
}  // namespace trackgrasp::tracking

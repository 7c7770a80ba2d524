// The sensor's gain flicker and pixel noise (render/sensor.hpp).
#include "trackgrasp/render/sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/image.hpp"

namespace trackgrasp::render {
namespace {

core::Plane<std::uint8_t> constant(int w, int h, std::uint8_t v) {
  core::Plane<std::uint8_t> p(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) p.row(y)[x] = v;
  return p;
}

struct Stats {
  double mean = 0, sd = 0;
};
Stats stats(const core::Plane<std::uint8_t>& p, double minus) {
  double s = 0, s2 = 0;
  const double n = static_cast<double>(p.width()) * p.height();
  for (int y = 0; y < p.height(); ++y)
    for (int x = 0; x < p.width(); ++x) {
      const double d = p.row(y)[x] - minus;
      s += d;
      s2 += d * d;
    }
  return {s / n, std::sqrt(s2 / n - (s / n) * (s / n))};
}

TEST(Sensor, NoNoiseAndNoFlickerLeaveTheFrameUntouched) {
  const Sensor sensor(SensorParams{0.0, 0.0, 5});
  auto img = constant(37, 11, 77);
  sensor.apply(0, 3, img.view());
  EXPECT_EQ(stats(img, 77).sd, 0.0);
  EXPECT_EQ(stats(img, 77).mean, 0.0);
  EXPECT_EQ(sensor.gain(1, 9), 1.0);
}

TEST(Sensor, PixelNoiseHasZeroMeanAndTheRequestedSigma) {
  const Sensor sensor(SensorParams{3.0, 0.0, 11});
  auto img = constant(256, 256, 128);
  sensor.apply(1, 42, img.view());
  const Stats s = stats(img, 128);
  // Rounding adds 1/12 to the variance: sd = √(9 + 1/12) = 3.014. With 65536 samples the
  // mean's σ is 0.012 and the sd's 0.008.
  EXPECT_NEAR(s.mean, 0.0, 0.05);
  EXPECT_NEAR(s.sd, 3.014, 0.03);
}

TEST(Sensor, TheSameSeedCameraAndFrameGiveTheSameNoiseAndAnyOtherKeyAnother) {
  const Sensor a(SensorParams{2.0, 0.01, 7});
  const Sensor b(SensorParams{2.0, 0.01, 7});
  const Sensor other_seed(SensorParams{2.0, 0.01, 8});
  const auto run = [](const Sensor& s, int cam, std::int64_t frame) {
    auto img = constant(64, 48, 100);
    s.apply(cam, frame, img.view());
    return img;
  };
  const auto ref = run(a, 0, 5);
  EXPECT_TRUE(core::equal_pixels<std::uint8_t>(ref.view(), run(b, 0, 5).view()));
  EXPECT_FALSE(core::equal_pixels<std::uint8_t>(ref.view(), run(a, 0, 6).view()));
  EXPECT_FALSE(core::equal_pixels<std::uint8_t>(ref.view(), run(a, 1, 5).view()));
  EXPECT_FALSE(core::equal_pixels<std::uint8_t>(ref.view(), run(other_seed, 0, 5).view()));
}

TEST(Sensor, FlickerScalesAWholeFrameByOneGainThatChangesFromFrameToFrame) {
  const Sensor sensor(SensorParams{0.0, 0.05, 3});
  double s = 0, s2 = 0;
  constexpr int kFrames = 4000;
  for (int f = 0; f < kFrames; ++f) {
    const double g = sensor.gain(0, f);
    s += g;
    s2 += g * g;
    if (f < 20) {
      auto img = constant(40, 30, 200);
      sensor.apply(0, f, img.view());
      const double want = std::min(255.0, std::floor(g * 200.0 + 0.5));
      EXPECT_NEAR(stats(img, want).mean, 0.0, 1e-12) << "frame " << f;
      EXPECT_EQ(stats(img, want).sd, 0.0) << "frame " << f;
    }
  }
  const double mean = s / kFrames, sd = std::sqrt(s2 / kFrames - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.005);  // σ of the mean: 0.05 / √4000 = 0.0008
  EXPECT_NEAR(sd, 0.05, 0.004);
  EXPECT_NE(sensor.gain(0, 1), sensor.gain(1, 1)) << "the cameras flicker independently";
}

TEST(Sensor, OutputIsClampedToTheEightBitRangeAndPaddingIsLeftAlone) {
  const Sensor sensor(SensorParams{20.0, 0.0, 1});
  core::Plane<std::uint8_t> img(33, 20);  // stride 64: 31 padding bytes per row
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 33; ++x) img.row(y)[x] = (x % 2) ? 255 : 0;
    for (int x = 33; x < 64; ++x) img.row(y)[x] = 0xAB;
  }
  sensor.apply(0, 0, img.view());
  int dark_lifted = 0, bright_lowered = 0;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 33; ++x) {
      if (x % 2 == 0 && img.row(y)[x] > 0) ++dark_lifted;
      if (x % 2 == 1 && img.row(y)[x] < 255) ++bright_lowered;
    }
    for (int x = 33; x < 64; ++x) ASSERT_EQ(img.row(y)[x], 0xAB) << "padding written at " << x;
  }
  // Half the noise is positive: about half the black pixels rise, half the white ones fall.
  EXPECT_GT(dark_lifted, 100);
  EXPECT_GT(bright_lowered, 100);
}

TEST(Sensor, NegativeOrNonFiniteParametersAreErrors) {
  EXPECT_THROW(Sensor(SensorParams{-1.0, 0.0, 1}), core::Error);
  EXPECT_THROW(Sensor(SensorParams{1.0, -0.1, 1}), core::Error);
  EXPECT_THROW(Sensor(SensorParams{std::nan(""), 0.0, 1}), core::Error);
}

}  // namespace
}  // namespace trackgrasp::render

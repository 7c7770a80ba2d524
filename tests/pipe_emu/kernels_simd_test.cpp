// Every Highway stage kernel (kernels.hpp, `simd::`) equals the scalar reference bit for bit,
// on every Highway target compiled in and supported by this CPU (each one forced in turn).
//
// Images live in tight std::vectors (stride == width, nothing after the last pixel), so a
// kernel that reads or writes past a row's end shows up under ASan / valgrind, and writes
// outside [0, width) of a row corrupt pixels the comparison sees. One case per kernel also uses
// a stride larger than the row. Randomized cases print their seed on failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "trackgrasp/pipe_emu/kernels.hpp"
#include "trackgrasp/pipe_emu/simd_targets.hpp"

namespace trackgrasp::pipe_emu {
namespace {

// An image over a std::vector: stride is width + pad elements, tight when pad == 0.
template <typename T>
struct Img {
  Img(int w, int h, int pad = 0)
      : width(w), height(h), stride(w + pad), data(static_cast<std::size_t>(stride) * h) {}
  ImageView<T> view() {
    return {data.data(), width, height, static_cast<std::ptrdiff_t>(stride * sizeof(T))};
  }
  ConstImageView<T> cview() const {
    return {data.data(), width, height, static_cast<std::ptrdiff_t>(stride * sizeof(T))};
  }
  T& at(int x, int y) { return data[static_cast<std::size_t>(y) * stride + x]; }
  T at(int x, int y) const { return data[static_cast<std::size_t>(y) * stride + x]; }
  int width, height, stride;
  std::vector<T> data;
};

template <typename T>
Img<T> random_img(int w, int h, std::uint32_t seed, int lo, int hi, int pad = 0) {
  Img<T> img(w, h, pad);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dist(lo, hi);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y) = static_cast<T>(dist(rng));
  return img;
}

// A mask: 0 with probability 1 − density, else a random nonzero value (or 255).
Img<std::uint8_t> random_mask(int w, int h, std::uint32_t seed, double density, bool any_value) {
  Img<std::uint8_t> img(w, h);
  std::mt19937 rng(seed);
  std::bernoulli_distribution on(density);
  std::uniform_int_distribution<int> val(1, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at(x, y) = on(rng) ? static_cast<std::uint8_t>(any_value ? val(rng) : 255) : 0;
  return img;
}

template <typename T>
::testing::AssertionResult same_pixels(const Img<T>& expected, const Img<T>& actual) {
  for (int y = 0; y < expected.height; ++y)
    for (int x = 0; x < expected.width; ++x)
      if (expected.at(x, y) != actual.at(x, y))
        return ::testing::AssertionFailure()
               << "first difference at (" << x << ", " << y << "): scalar " << +expected.at(x, y)
               << ", simd " << +actual.at(x, y);
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_bins(const std::vector<std::uint32_t>& expected,
                                     const std::vector<std::uint32_t>& actual) {
  for (std::size_t i = 0; i < expected.size(); ++i)
    if (expected[i] != actual[i])
      return ::testing::AssertionFailure()
             << "bin " << i << ": scalar " << expected[i] << ", simd " << actual[i];
  return ::testing::AssertionSuccess();
}

struct Size {
  int w, h;
};
// 8x8 is narrower than one AVX-512 vector of every lane type; 257x131 leaves a 1-pixel tail.
const std::vector<Size> kSizes = {{8, 8}, {256, 256}, {257, 131}, {640, 480}, {13, 9}};
const Size kLarge = {2048, 2048};

std::string describe(Size s) { return std::to_string(s.w) + "x" + std::to_string(s.h); }

// Runs `fn` once per attainable target with that target forced, tracing its name.
void for_each_target(const std::function<void()>& fn) {
  const std::vector<SimdTarget> targets = attainable_simd_targets();
  ASSERT_FALSE(targets.empty());
  for (const SimdTarget& t : targets) {
    SCOPED_TRACE("target " + t.name);
    ScopedSimdTarget pin(t.bit);
    ASSERT_STREQ(simd::active_target_name(), t.name.c_str());
    fn();
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(SimdTargets, ListsTheBestTargetFirstAndForcingOneMakesDispatchPickIt) {
  const std::vector<SimdTarget> targets = attainable_simd_targets();
  ASSERT_FALSE(targets.empty());
  EXPECT_STREQ(simd::active_target_name(), targets.front().name.c_str());
  for (const SimdTarget& t : targets) {
    {
      ScopedSimdTarget pin(t.bit);
      EXPECT_STREQ(simd::active_target_name(), t.name.c_str());
    }
    EXPECT_STREQ(simd::active_target_name(), targets.front().name.c_str()) << "forcing 0 restores";
  }
  EXPECT_EQ(highway_version().substr(0, 2), "1.");
  std::ostringstream names;
  for (const SimdTarget& t : targets) names << t.name << " ";
  std::cout << "[ targets  ] " << names.str() << "(Highway " << highway_version() << ")\n";
}

TEST(SimdKernels, DigitizeAndTemporalEqualScalarAtEverySize) {
  std::vector<Size> sizes = kSizes;
  sizes.push_back(kLarge);
  for (const Size s : sizes) {
    const std::uint32_t seed = 100 + static_cast<std::uint32_t>(s.w);
    SCOPED_TRACE(describe(s) + " seed " + std::to_string(seed));
    const auto a = random_img<std::uint8_t>(s.w, s.h, seed, 0, 255);
    const auto b = random_img<std::uint8_t>(s.w, s.h, seed + 1, 0, 255);
    Img<std::uint8_t> ref_copy(s.w, s.h), ref_dt(s.w, s.h);
    scalar::digitize(a.cview(), ref_copy.view());
    scalar::temporal(a.cview(), b.cview(), ref_dt.view());
    for_each_target([&] {
      Img<std::uint8_t> copy(s.w, s.h), dt(s.w, s.h);
      simd::digitize(a.cview(), copy.view());
      simd::temporal(a.cview(), b.cview(), dt.view());
      EXPECT_TRUE(same_pixels(ref_copy, copy));
      EXPECT_TRUE(same_pixels(ref_dt, dt));
    });
  }
}

TEST(SimdKernels, SmoothEqualsScalarForBothKernelsAndBordersAtEverySize) {
  for (const Size s : kSizes) {
    const std::uint32_t seed = 200 + static_cast<std::uint32_t>(s.w * 7 + s.h);
    SCOPED_TRACE(describe(s) + " seed " + std::to_string(seed));
    const auto in = random_img<std::uint8_t>(s.w, s.h, seed, 0, 255);
    for (const SmoothKernel k : {SmoothKernel::kBinomial3x3, SmoothKernel::kBinomial5x5}) {
      for (const Border b : {Border::kReplicate, Border::kZero}) {
        SCOPED_TRACE(std::string(k == SmoothKernel::kBinomial3x3 ? "3x3" : "5x5") +
                     (b == Border::kZero ? " zero border" : " replicate border"));
        KernelScratch scratch(s.w);
        Img<std::uint8_t> ref(s.w, s.h);
        scalar::smooth(in.cview(), ref.view(), k, b, scratch);
        for_each_target([&] {
          Img<std::uint8_t> out(s.w, s.h);
          simd::smooth(in.cview(), out.view(), k, b, scratch);
          EXPECT_TRUE(same_pixels(ref, out));
        });
      }
    }
  }
}

TEST(SimdKernels, SmoothOfExtremeImagesAndOfALargeImageEqualsScalar) {
  // All 255 drives the 5x5 sum to its maximum, 65280 + 128, the edge of u16.
  for (const int value : {0, 255}) {
    Img<std::uint8_t> in(67, 9);
    std::fill(in.data.begin(), in.data.end(), static_cast<std::uint8_t>(value));
    for (const SmoothKernel k : {SmoothKernel::kBinomial3x3, SmoothKernel::kBinomial5x5}) {
      for (const Border b : {Border::kReplicate, Border::kZero}) {
        KernelScratch scratch(in.width);
        Img<std::uint8_t> ref(in.width, in.height);
        scalar::smooth(in.cview(), ref.view(), k, b, scratch);
        for_each_target([&] {
          Img<std::uint8_t> out(in.width, in.height);
          simd::smooth(in.cview(), out.view(), k, b, scratch);
          EXPECT_TRUE(same_pixels(ref, out)) << "constant " << value;
        });
      }
    }
  }
  const std::uint32_t seed = 211;
  SCOPED_TRACE("2048x2048 seed " + std::to_string(seed));
  const auto in = random_img<std::uint8_t>(kLarge.w, kLarge.h, seed, 0, 255);
  KernelScratch scratch(kLarge.w);
  Img<std::uint8_t> ref(kLarge.w, kLarge.h);
  scalar::smooth(in.cview(), ref.view(), SmoothKernel::kBinomial5x5, Border::kReplicate, scratch);
  for_each_target([&] {
    Img<std::uint8_t> out(kLarge.w, kLarge.h);
    simd::smooth(in.cview(), out.view(), SmoothKernel::kBinomial5x5, Border::kReplicate, scratch);
    EXPECT_TRUE(same_pixels(ref, out));
  });
}

TEST(SimdKernels, GradientsEqualScalarForEveryShiftAndBorderAtEverySize) {
  for (const Size s : kSizes) {
    const std::uint32_t seed = 300 + static_cast<std::uint32_t>(s.w * 7 + s.h);
    SCOPED_TRACE(describe(s) + " seed " + std::to_string(seed));
    const auto in = random_img<std::uint8_t>(s.w, s.h, seed, 0, 255);
    for (int shift = 0; shift <= 8; ++shift) {
      for (const Border b : {Border::kReplicate, Border::kZero}) {
        SCOPED_TRACE("shift " + std::to_string(shift) +
                     (b == Border::kZero ? " zero" : " replicate"));
        KernelScratch scratch(s.w);
        Img<std::int16_t> rx(s.w, s.h), ry(s.w, s.h);
        scalar::gradients(in.cview(), rx.view(), ry.view(), shift, b, scratch);
        for_each_target([&] {
          Img<std::int16_t> ix(s.w, s.h), iy(s.w, s.h);
          simd::gradients(in.cview(), ix.view(), iy.view(), shift, b, scratch);
          EXPECT_TRUE(same_pixels(rx, ix)) << "Ix";
          EXPECT_TRUE(same_pixels(ry, iy)) << "Iy";
        });
      }
    }
  }
}

TEST(SimdKernels, GradientsOfALargeImageAndOfAPaddedStrideEqualScalar) {
  struct Case {
    Size s;
    int pad;
  };
  for (const Case c : {Case{kLarge, 0}, Case{{300, 70}, 21}}) {
    const std::uint32_t seed = 311;
    SCOPED_TRACE(describe(c.s) + " pad " + std::to_string(c.pad) + " seed " + std::to_string(seed));
    const auto in = random_img<std::uint8_t>(c.s.w, c.s.h, seed, 0, 255, c.pad);
    KernelScratch scratch(c.s.w);
    Img<std::int16_t> rx(c.s.w, c.s.h), ry(c.s.w, c.s.h);
    scalar::gradients(in.cview(), rx.view(), ry.view(), 2, Border::kReplicate, scratch);
    for_each_target([&] {
      Img<std::int16_t> ix(c.s.w, c.s.h, c.pad), iy(c.s.w, c.s.h, c.pad);
      simd::gradients(in.cview(), ix.view(), iy.view(), 2, Border::kReplicate, scratch);
      EXPECT_TRUE(same_pixels(rx, ix));
      EXPECT_TRUE(same_pixels(ry, iy));
    });
  }
}

TEST(SimdKernels, DenominatorEqualsScalarForInRangeAndFullRangeInputs) {
  std::vector<Size> sizes = kSizes;
  sizes.push_back(kLarge);
  for (const Size s : sizes) {
    for (const int range : {255, 32768}) {  // what gradients produce, then any i16 at all
      const std::uint32_t seed = 400 + static_cast<std::uint32_t>(s.w + range);
      SCOPED_TRACE(describe(s) + " range " + std::to_string(range) + " seed " +
                   std::to_string(seed));
      const auto ix = random_img<std::int16_t>(s.w, s.h, seed, -range, std::min(range, 32767));
      const auto iy = random_img<std::int16_t>(s.w, s.h, seed + 1, -range, std::min(range, 32767));
      Img<std::uint8_t> ref(s.w, s.h);
      scalar::denominator(ix.cview(), iy.cview(), ref.view());
      for_each_target([&] {
        Img<std::uint8_t> d(s.w, s.h);
        simd::denominator(ix.cview(), iy.cview(), d.view());
        EXPECT_TRUE(same_pixels(ref, d));
      });
    }
  }
  // The corners of i16: −32768 has no positive counterpart.
  Img<std::int16_t> ix(64, 8), iy(64, 8);
  const std::int16_t corners[] = {-32768, -32767, -256, -255, -1, 0, 1, 255, 256, 32767};
  for (std::size_t i = 0; i < ix.data.size(); ++i) {
    ix.data[i] = corners[i % 10];
    iy.data[i] = corners[(i / 10) % 10];
  }
  Img<std::uint8_t> ref(64, 8);
  scalar::denominator(ix.cview(), iy.cview(), ref.view());
  for_each_target([&] {
    Img<std::uint8_t> d(64, 8);
    simd::denominator(ix.cview(), iy.cview(), d.view());
    EXPECT_TRUE(same_pixels(ref, d));
  });
}

// All 65536 addresses at once: pixel (x, y) = (D, It) = (x, y).
TEST(SimdKernels, LutEqualsTheTableAtAllAddressesForSeveralGainsOnEveryTarget) {
  Img<std::uint8_t> it(256, 256), d(256, 256);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      it.at(x, y) = static_cast<std::uint8_t>(y);
      d.at(x, y) = static_cast<std::uint8_t>(x);
    }
  for (const int gain : {1, 2, 3, 16, 100, 254, 255}) {
    SCOPED_TRACE("gain " + std::to_string(gain));
    const NormalFlowLut lut(gain);
    Img<std::uint8_t> ref(256, 256);
    for (int i = 0; i < 65536; ++i)
      ref.data[static_cast<std::size_t>(i)] = lut.table()[static_cast<std::size_t>(i)];
    for_each_target([&] {
      Img<std::uint8_t> v(256, 256);
      simd::lut(it.cview(), d.cview(), lut, v.view());
      EXPECT_TRUE(same_pixels(ref, v));
    });
  }
}

TEST(SimdKernels, LutEqualsTheTableAtAllAddressesForEveryGainOnTheBestTarget) {
  Img<std::uint8_t> it(256, 256), d(256, 256), v(256, 256);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      it.at(x, y) = static_cast<std::uint8_t>(y);
      d.at(x, y) = static_cast<std::uint8_t>(x);
    }
  for (int gain = 1; gain <= 255; ++gain) {
    const NormalFlowLut lut(gain);
    simd::lut(it.cview(), d.cview(), lut, v.view());
    for (int i = 0; i < 65536; ++i)
      ASSERT_EQ(v.data[static_cast<std::size_t>(i)], lut.table()[static_cast<std::size_t>(i)])
          << "gain " << gain << " It " << i / 256 << " D " << i % 256;
  }
}

TEST(SimdKernels, LutEqualsScalarOnRandomImagesAtEverySize) {
  std::vector<Size> sizes = kSizes;
  sizes.push_back(kLarge);
  const NormalFlowLut lut(16);
  for (const Size s : sizes) {
    const std::uint32_t seed = 500 + static_cast<std::uint32_t>(s.w);
    SCOPED_TRACE(describe(s) + " seed " + std::to_string(seed));
    const auto it = random_img<std::uint8_t>(s.w, s.h, seed, 0, 255);
    const auto d = random_img<std::uint8_t>(s.w, s.h, seed + 1, 0, 255);
    Img<std::uint8_t> ref(s.w, s.h);
    scalar::lut(it.cview(), d.cview(), lut, ref.view());
    for_each_target([&] {
      Img<std::uint8_t> v(s.w, s.h);
      simd::lut(it.cview(), d.cview(), lut, v.view());
      EXPECT_TRUE(same_pixels(ref, v));
    });
  }
}

TEST(SimdKernels, ThresholdEqualsScalarForEveryKindOfT) {
  std::vector<Size> sizes = kSizes;
  sizes.push_back(kLarge);
  for (const Size s : sizes) {
    const std::uint32_t seed = 600 + static_cast<std::uint32_t>(s.w);
    SCOPED_TRACE(describe(s) + " seed " + std::to_string(seed));
    const auto v = random_img<std::uint8_t>(s.w, s.h, seed, 0, 255);
    for (const int t : {-5, 0, 1, 2, 10, 128, 254, 255, 256, 1000}) {
      if (s.w == kLarge.w && t != 10) continue;  // one large case
      SCOPED_TRACE("T " + std::to_string(t));
      Img<std::uint8_t> ref(s.w, s.h);
      scalar::threshold(v.cview(), t, ref.view());
      for_each_target([&] {
        Img<std::uint8_t> m(s.w, s.h);
        simd::threshold(v.cview(), t, m.view());
        EXPECT_TRUE(same_pixels(ref, m));
      });
    }
  }
}

TEST(SimdKernels, IsolatedEqualsScalarOnSparseDenseAndArbitraryMasks) {
  std::vector<Size> sizes = kSizes;
  sizes.push_back(kLarge);
  for (const Size s : sizes) {
    for (const double density : {0.02, 0.1, 0.5, 0.97}) {
      for (const bool any_value : {false, true}) {
        if (s.w == kLarge.w && (density != 0.1 || any_value)) continue;  // one large case
        const std::uint32_t seed =
            700 + static_cast<std::uint32_t>(s.w + 1000 * density) + (any_value ? 1 : 0);
        SCOPED_TRACE(describe(s) + " density " + std::to_string(density) +
                     (any_value ? " any values" : " 255") + " seed " + std::to_string(seed));
        const auto m = random_mask(s.w, s.h, seed, density, any_value);
        KernelScratch scratch(s.w);
        Img<std::uint8_t> ref(s.w, s.h);
        scalar::isolated(m.cview(), ref.view(), scratch);
        for_each_target([&] {
          Img<std::uint8_t> out(s.w, s.h);
          simd::isolated(m.cview(), out.view(), scratch);
          EXPECT_TRUE(same_pixels(ref, out));
        });
      }
    }
  }
}

TEST(SimdKernels, RampAndEqualsScalarForBothRampWidthsIncludingWrappedEightBitRamps) {
  std::vector<Size> sizes = kSizes;
  sizes.push_back(kLarge);  // x, y > 255: the 8-bit ramp wraps
  for (const Size s : sizes) {
    const std::uint32_t seed = 800 + static_cast<std::uint32_t>(s.w);
    SCOPED_TRACE(describe(s) + " seed " + std::to_string(seed));
    const auto m = random_img<std::uint8_t>(s.w, s.h, seed, 0, 255);
    Img<std::uint8_t> rx8(s.w, s.h), ry8(s.w, s.h);
    Img<std::uint16_t> rx16(s.w, s.h), ry16(s.w, s.h);
    scalar::ramp_and(m.cview(), rx8.view(), ry8.view());
    scalar::ramp_and(m.cview(), rx16.view(), ry16.view());
    for_each_target([&] {
      Img<std::uint8_t> x8(s.w, s.h), y8(s.w, s.h);
      Img<std::uint16_t> x16(s.w, s.h), y16(s.w, s.h);
      simd::ramp_and(m.cview(), x8.view(), y8.view());
      simd::ramp_and(m.cview(), x16.view(), y16.view());
      EXPECT_TRUE(same_pixels(rx8, x8));
      EXPECT_TRUE(same_pixels(ry8, y8));
      EXPECT_TRUE(same_pixels(rx16, x16));
      EXPECT_TRUE(same_pixels(ry16, y16));
    });
  }
}

// The histogram's fast path expects ramp-AND images; random values and bins too small for the
// values must take the exact fallback.
TEST(SimdKernels, HistogramEqualsScalarOnRampImagesRandomValuesAndShortBinArrays) {
  std::vector<Size> sizes = kSizes;
  sizes.push_back(kLarge);
  for (const Size s : sizes) {
    const std::uint32_t seed = 900 + static_cast<std::uint32_t>(s.w);
    SCOPED_TRACE(describe(s) + " seed " + std::to_string(seed));
    const auto mask = random_mask(s.w, s.h, seed, 0.3, false);
    const auto mask_any = random_mask(s.w, s.h, seed + 1, 0.3, true);
    KernelScratch scratch(s.w);
    Img<std::uint8_t> iso(s.w, s.h);
    scalar::isolated(mask.cview(), iso.view(), scratch);
    struct Pair {
      Img<std::uint8_t> x8, y8;
      Img<std::uint16_t> x16, y16;
    };
    std::vector<Pair> ramps;
    const std::vector<const Img<std::uint8_t>*> masks = {&iso, &mask_any};
    for (const Img<std::uint8_t>* m : masks) {
      Pair p{Img<std::uint8_t>(s.w, s.h), Img<std::uint8_t>(s.w, s.h), Img<std::uint16_t>(s.w, s.h),
             Img<std::uint16_t>(s.w, s.h)};
      scalar::ramp_and(m->cview(), p.x8.view(), p.y8.view());
      scalar::ramp_and(m->cview(), p.x16.view(), p.y16.view());
      ramps.push_back(std::move(p));
    }
    std::vector<Img<std::uint8_t>> u8 = {ramps[0].x8, ramps[0].y8, ramps[1].x8, ramps[1].y8,
                                         random_img<std::uint8_t>(s.w, s.h, seed + 2, 0, 255)};
    std::vector<Img<std::uint16_t>> u16 = {
        ramps[0].x16,
        ramps[0].y16,
        ramps[1].x16,
        ramps[1].y16,
        random_img<std::uint16_t>(s.w, s.h, seed + 3, 0, 65535),
        random_img<std::uint16_t>(s.w, s.h, seed + 4, 0, 3 * s.w)};
    const std::vector<std::size_t> bin_counts = {
        256, static_cast<std::size_t>(s.w), static_cast<std::size_t>(s.h), 17, 1, 0, 65536};
    const bool large = s.w == kLarge.w;  // fewer cases: the scalar target takes a while
    for (const int bits : {16, 32, 3}) {
      for (const std::size_t nbins : bin_counts) {
        if ((bits == 3 || large) && nbins != 256 && nbins != static_cast<std::size_t>(s.w))
          continue;
        if (large && bits != 16) continue;
        SCOPED_TRACE("bins " + std::to_string(nbins) + " bits " + std::to_string(bits));
        for (std::size_t i = 0; i < u8.size(); ++i) {
          std::vector<std::uint32_t> ref(nbins, 7u), got(nbins, 9u);  // both must clear first
          scalar::histogram(u8[i].cview(), ref, bits);
          for_each_target([&] {
            simd::histogram(u8[i].cview(), got, bits);
            EXPECT_TRUE(same_bins(ref, got)) << "u8 image " << i;
          });
        }
        for (std::size_t i = 0; i < u16.size(); ++i) {
          std::vector<std::uint32_t> ref(nbins, 7u), got(nbins, 9u);
          scalar::histogram(u16[i].cview(), ref, bits);
          for_each_target([&] {
            simd::histogram(u16[i].cview(), got, bits);
            EXPECT_TRUE(same_bins(ref, got)) << "u16 image " << i;
          });
        }
      }
    }
  }
}

TEST(SimdKernels, PaddedStridesGiveTheSameResultsAsTightOnes) {
  const int w = 131, h = 29, pad = 37;
  const std::uint32_t seed = 1000;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const auto a = random_img<std::uint8_t>(w, h, seed, 0, 255, pad);
  const auto b = random_img<std::uint8_t>(w, h, seed + 1, 0, 255, pad);
  KernelScratch scratch(w);
  for_each_target([&] {
    Img<std::uint8_t> ref(w, h), out(w, h, pad);
    scalar::smooth(a.cview(), ref.view(), SmoothKernel::kBinomial5x5, Border::kZero, scratch);
    simd::smooth(a.cview(), out.view(), SmoothKernel::kBinomial5x5, Border::kZero, scratch);
    EXPECT_TRUE(same_pixels(ref, out)) << "smooth";
    scalar::temporal(a.cview(), b.cview(), ref.view());
    simd::temporal(a.cview(), b.cview(), out.view());
    EXPECT_TRUE(same_pixels(ref, out)) << "temporal";
    scalar::isolated(a.cview(), ref.view(), scratch);
    simd::isolated(a.cview(), out.view(), scratch);
    EXPECT_TRUE(same_pixels(ref, out)) << "isolated";
    scalar::threshold(a.cview(), 100, ref.view());
    simd::threshold(a.cview(), 100, out.view());
    EXPECT_TRUE(same_pixels(ref, out)) << "threshold";
    Img<std::uint16_t> rx(w, h), ry(w, h), x16(w, h, pad), y16(w, h, pad);
    scalar::ramp_and(a.cview(), rx.view(), ry.view());
    simd::ramp_and(a.cview(), x16.view(), y16.view());
    EXPECT_TRUE(same_pixels(rx, x16));
    EXPECT_TRUE(same_pixels(ry, y16));
    std::vector<std::uint32_t> hr(w), hs(w);
    scalar::histogram(x16.cview(), hr, 32);
    simd::histogram(x16.cview(), hs, 32);
    EXPECT_TRUE(same_bins(hr, hs));
  });
}

}  // namespace
}  // namespace trackgrasp::pipe_emu

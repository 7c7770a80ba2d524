// The scalar reference kernels *are* the definition of the PIPE; these tests pin that
// definition to hand-computed values (DESIGN §4), so a change of meaning cannot slip in.
#include <gtest/gtest.h>

#include "support/test_support.hpp"
#include "trackgrasp/pipe_emu/histogram.hpp"
#include "trackgrasp/pipe_emu/kernels.hpp"

namespace trackgrasp::pipe_emu {
namespace {

using core::Plane;

Plane<std::uint8_t> constant_u8(int w, int h, std::uint8_t v) {
  Plane<std::uint8_t> p(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) p.row(y)[x] = v;
  return p;
}

TEST(ScalarSmooth, ImpulseGivesBinomialWeightsRoundedToNearest) {
  auto in = constant_u8(9, 9, 0);
  in.row(4)[4] = 160;
  Plane<std::uint8_t> out(9, 9);
  KernelScratch scratch(9);
  scalar::smooth(in.cview(), out.view(), SmoothKernel::kBinomial3x3, Border::kReplicate, scratch);
  EXPECT_EQ(out.row(4)[4], 40);  // 160·4/16
  EXPECT_EQ(out.row(4)[5], 20);  // 160·2/16
  EXPECT_EQ(out.row(3)[3], 10);  // 160·1/16
  EXPECT_EQ(out.row(2)[4], 0);
  // Rounding: 7·4/16 = 1.75 → 2, 7·1/16 = 0.4375 → 0, 8·1/16 = 0.5 → 1 (half up).
  in.row(4)[4] = 7;
  scalar::smooth(in.cview(), out.view(), SmoothKernel::kBinomial3x3, Border::kReplicate, scratch);
  EXPECT_EQ(out.row(4)[4], 2);
  EXPECT_EQ(out.row(3)[3], 0);
  in.row(4)[4] = 8;
  scalar::smooth(in.cview(), out.view(), SmoothKernel::kBinomial3x3, Border::kReplicate, scratch);
  EXPECT_EQ(out.row(3)[3], 1);
}

TEST(ScalarSmooth, FiveByFiveImpulseSpreadsTwoPixels) {
  auto in = constant_u8(11, 11, 0);
  in.row(5)[5] = 255;
  Plane<std::uint8_t> out(11, 11);
  KernelScratch scratch(11);
  scalar::smooth(in.cview(), out.view(), SmoothKernel::kBinomial5x5, Border::kReplicate, scratch);
  EXPECT_EQ(out.row(5)[5], (255 * 36 + 128) >> 8);
  EXPECT_EQ(out.row(3)[3], (255 * 1 + 128) >> 8);
  EXPECT_EQ(out.row(5)[7], (255 * 6 + 128) >> 8);
  EXPECT_EQ(out.row(2)[5], 0);
}

TEST(ScalarSmooth, ReplicateBorderKeepsAConstantImageAndZeroBorderDarkensItsEdge) {
  const auto in = constant_u8(8, 8, 100);
  Plane<std::uint8_t> out(8, 8);
  KernelScratch scratch(8);
  scalar::smooth(in.cview(), out.view(), SmoothKernel::kBinomial3x3, Border::kReplicate, scratch);
  EXPECT_TRUE(core::equal_pixels(in.cview(), out.cview()));
  scalar::smooth(in.cview(), out.view(), SmoothKernel::kBinomial3x3, Border::kZero, scratch);
  EXPECT_EQ(out.row(0)[0], (100 * 9 + 8) >> 4);   // 9 of 16 weights inside
  EXPECT_EQ(out.row(0)[4], (100 * 12 + 8) >> 4);  // 12 of 16
  EXPECT_EQ(out.row(4)[4], 100);
}

TEST(ScalarGradients, HorizontalRampGivesSobelGainOverFour) {
  Plane<std::uint8_t> in(10, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 10; ++x) in.row(y)[x] = static_cast<std::uint8_t>(10 * x);
  Plane<std::int16_t> ix(10, 8), iy(10, 8);
  KernelScratch scratch(10);
  scalar::gradients(in.cview(), ix.view(), iy.view(), 2, Border::kReplicate, scratch);
  EXPECT_EQ(ix.row(4)[5], 20);  // Sobel = 4 · 2 · 10 = 80, >> 2
  EXPECT_EQ(iy.row(4)[5], 0);
  EXPECT_EQ(ix.row(4)[0], 10);  // replicate: in(−1) = in(0), so 4 · 10 >> 2
  // A falling ramp keeps the sign.
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 10; ++x) in.row(y)[x] = static_cast<std::uint8_t>(200 - 10 * x);
  scalar::gradients(in.cview(), ix.view(), iy.view(), 2, Border::kReplicate, scratch);
  EXPECT_EQ(ix.row(4)[5], -20);
  // A step of 255 saturates at shift 0: 4 · 255 = 1020 → 255.
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 10; ++x) in.row(y)[x] = x < 5 ? 0 : 255;
  scalar::gradients(in.cview(), ix.view(), iy.view(), 0, Border::kReplicate, scratch);
  EXPECT_EQ(ix.row(4)[4], 255);
}

TEST(ScalarDenominator, SaturatesTheSumOfMagnitudes) {
  Plane<std::int16_t> ix(8, 8), iy(8, 8);
  Plane<std::uint8_t> d(8, 8);
  ix.row(0)[0] = -100;
  iy.row(0)[0] = 27;
  ix.row(1)[1] = 200;
  iy.row(1)[1] = -200;
  scalar::denominator(ix.cview(), iy.cview(), d.view());
  EXPECT_EQ(d.row(0)[0], 127);
  EXPECT_EQ(d.row(1)[1], 255);
  EXPECT_EQ(d.row(2)[2], 0);
}

TEST(NormalFlowLut, RoundsHalfUpSaturatesAndMapsZeroDenominatorToZero) {
  const NormalFlowLut lut(16);
  EXPECT_EQ(lut(10, 20), 8);    // 16·10/20 = 8
  EXPECT_EQ(lut(17, 32), 9);    // 8.5 → 9
  EXPECT_EQ(lut(1, 3), 5);      // 5.33 → 5
  EXPECT_EQ(lut(255, 1), 255);  // 4080 saturates
  EXPECT_EQ(lut(200, 0), 0);    // D = 0: no gradient, no flow
  EXPECT_EQ(lut(0, 50), 0);
  for (int it = 0; it < 256; ++it)
    for (int d = 0; d < 256; ++d)
      ASSERT_EQ(lut(static_cast<std::uint8_t>(it), static_cast<std::uint8_t>(d)),
                normal_flow_value(16, it, d));
}

TEST(ScalarThreshold, SetsPixelsAtOrAboveT) {
  Plane<std::uint8_t> v(8, 8), m(8, 8);
  v.row(0)[0] = 9;
  v.row(0)[1] = 10;
  v.row(0)[2] = 255;
  scalar::threshold(v.cview(), 10, m.view());
  EXPECT_EQ(m.row(0)[0], 0);
  EXPECT_EQ(m.row(0)[1], 255);
  EXPECT_EQ(m.row(0)[2], 255);
  scalar::threshold(v.cview(), 256, m.view());
  EXPECT_EQ(m.row(0)[2], 0);  // T = 256: nothing moves
}

TEST(ScalarIsolated, RemovesSinglePixelsAndKeepsTwoPixelBlobs) {
  Plane<std::uint8_t> m(12, 12), out(12, 12);
  KernelScratch scratch(12);
  m.row(2)[2] = 255;   // alone
  m.row(6)[6] = 1;     // any non-zero counts as set ...
  m.row(7)[7] = 255;   // ... diagonal neighbours: a two-pixel blob
  m.row(0)[11] = 255;  // corner pixel, alone (outside is clear)
  m.row(10)[0] = 255;
  m.row(11)[0] = 255;  // edge pair
  scalar::isolated(m.cview(), out.view(), scratch);
  EXPECT_EQ(out.row(2)[2], 0);
  EXPECT_EQ(out.row(6)[6], 255);
  EXPECT_EQ(out.row(7)[7], 255);
  EXPECT_EQ(out.row(0)[11], 0);
  EXPECT_EQ(out.row(10)[0], 255);
  EXPECT_EQ(out.row(11)[0], 255);
  int set = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 12; ++x) set += out.row(y)[x] != 0;
  EXPECT_EQ(set, 4);
}

TEST(ScalarRampAnd, KeepsTheCoordinateWhereMoving) {
  Plane<std::uint8_t> m(20, 10), x8(20, 10), y8(20, 10);
  Plane<std::uint16_t> x16(20, 10), y16(20, 10);
  m.row(7)[13] = 255;
  scalar::ramp_and(m.cview(), x8.view(), y8.view());
  scalar::ramp_and(m.cview(), x16.view(), y16.view());
  EXPECT_EQ(x8.row(7)[13], 13);
  EXPECT_EQ(y8.row(7)[13], 7);
  EXPECT_EQ(x16.row(7)[13], 13);
  EXPECT_EQ(y16.row(7)[13], 7);
  EXPECT_EQ(x8.row(7)[12], 0);
  EXPECT_EQ(y16.row(6)[13], 0);
}

TEST(ScalarHistogram, Pipe1993BinsWrapAtTwoToTheSixteen) {
  // A still 256x256 image puts all 65536 pixels in bin 0: a 16-bit bin reads 0.
  Plane<std::uint8_t> still(256, 256);
  std::vector<std::uint32_t> bins(256);
  scalar::histogram(still.cview(), bins, 16);
  EXPECT_EQ(bins[0], 0u);
  scalar::histogram(still.cview(), bins, 32);
  EXPECT_EQ(bins[0], 65536u);
  still.row(3)[3] = 5;
  scalar::histogram(still.cview(), bins, 16);
  EXPECT_EQ(bins[0], 65535u);
  EXPECT_EQ(bins[5], 1u);
}

TEST(ScalarHistogram, DropsValuesBeyondTheLastBin) {
  Plane<std::uint16_t> img(8, 8);
  img.row(0)[0] = 7;
  img.row(0)[1] = 8;  // 8 bins: value 8 is out of range
  std::vector<std::uint32_t> bins(8);
  scalar::histogram(img.cview(), bins, 32);
  EXPECT_EQ(bins[7], 1u);
  EXPECT_EQ(bins[0], 62u);
}

TEST(Centroid, IsTheMeanOfBinsAboveZeroAndAbsentWhenNothingMoves) {
  Histograms h;
  h.x.assign(256, 0);
  h.y.assign(256, 0);
  h.x[0] = 1000;
  h.y[0] = 1000;
  EXPECT_FALSE(centroid_from_histograms(h).valid);
  h.x[10] = 1;
  h.x[20] = 3;
  EXPECT_FALSE(centroid_from_histograms(h).valid);  // moving pixels only in row 0: no y
  h.y[5] = 4;
  const Centroid c = centroid_from_histograms(h);
  ASSERT_TRUE(c.valid);
  EXPECT_EQ(c.count, 4);
  EXPECT_DOUBLE_EQ(c.cx_px, 17.5);
  EXPECT_DOUBLE_EQ(c.cy_px, 5.0);
}

}  // namespace
}  // namespace trackgrasp::pipe_emu

// Region rendering (renderer.hpp "Regions", sensor.hpp): the pixels of a rectangle drawn alone
// equal the whole frame's there bit for bit — GL image, MSAA resolve and sensor noise — and the
// rest of the caller's image is not written.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "render_test_support.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/render/renderer.hpp"
#include "trackgrasp/render/sensor.hpp"

namespace trackgrasp::render {
namespace {

constexpr std::uint8_t kSentinel = 0x5a;  // what the caller's image held before the region

void fill(core::Plane<std::uint8_t>& p, std::uint8_t v) {
  for (int y = 0; y < p.height(); ++y)
    for (int x = 0; x < p.width(); ++x) p.row(y)[x] = v;
}

// The number of pixels inside `r` that differ from `whole`, and outside `r` that are not the
// sentinel.
struct Mismatch {
  int inside = 0, outside = 0;
};
Mismatch compare(const core::Plane<std::uint8_t>& region_img,
                 const core::Plane<std::uint8_t>& whole, const PixelRect& r) {
  Mismatch m;
  for (int y = 0; y < whole.height(); ++y)
    for (int x = 0; x < whole.width(); ++x) {
      const bool in = x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1;
      if (in && region_img.row(y)[x] != whole.row(y)[x]) ++m.inside;
      if (!in && region_img.row(y)[x] != kSentinel) ++m.outside;
    }
  return m;
}

// Regions of each kind: odd sizes and offsets (not multiples of llvmpipe's 4x4 blocks or of the
// sensor's groups of four pixels), touching each border, one pixel, the whole image, none.
const std::vector<std::array<PixelRect, 2>> kRegions = {
    {PixelRect{37, 51, 118, 140}, PixelRect{90, 61, 171, 133}},
    {PixelRect{0, 0, 63, 47}, PixelRect{193, 209, 256, 256}},
    {PixelRect{1, 3, 2, 4}, PixelRect{0, 0, 256, 256}},
    {PixelRect{101, 77, 190, 201}, PixelRect{}},
};

TEST(RenderRegions, PixelsInsideARegionEqualTheWholeFramesBitForBit) {
  const world::WorldParams wp = world::default_world_params();
  const core::StereoRig rig = default_rig(wp);
  for (const int msaa : {0, 4}) {
    RenderParams p;  // the sensor on: σ = 2, 1 % flicker
    p.msaa_samples = msaa;
    Renderer r(wp, rig, p);
    // A moving arm (its mesh rebuilt) and the train with its shadow.
    const world::WorldState s = testing::state_at(wp, 23);
    const world::WorldState other = testing::state_at(wp, 90);
    core::Plane<std::uint8_t> w0(256, 256), w1(256, 256), a0(256, 256), a1(256, 256);
    r.render_stereo(s, 23, w0.view(), w1.view());
    for (const auto& regions : kRegions) {
      // Another frame drawn in between: nothing of it may show through a region.
      core::Plane<std::uint8_t> o0(256, 256), o1(256, 256);
      r.render_stereo(other, 90, o0.view(), o1.view());
      fill(a0, kSentinel);
      fill(a1, kSentinel);
      r.render_stereo(s, 23, a0.view(), a1.view(), regions);
      const Mismatch m0 = compare(a0, w0, regions[0]), m1 = compare(a1, w1, regions[1]);
      EXPECT_EQ(m0.inside, 0) << "msaa " << msaa << ", camera 0";
      EXPECT_EQ(m0.outside, 0) << "msaa " << msaa << ", camera 0";
      EXPECT_EQ(m1.inside, 0) << "msaa " << msaa << ", camera 1";
      EXPECT_EQ(m1.outside, 0) << "msaa " << msaa << ", camera 1";
    }
  }
}

TEST(RenderRegions, ARegionOutsideItsImageIsRefused) {
  const world::WorldParams wp = world::default_world_params();
  Renderer r(wp, default_rig(wp), testing::clean_params(GlBackend::kOsmesa, 0));
  core::Plane<std::uint8_t> a(256, 256), b(256, 256);
  const world::WorldState s = testing::state_at(wp, 0);
  EXPECT_THROW(r.render_stereo(s, 0, a.view(), b.view(), {PixelRect{-1, 0, 10, 10}, PixelRect{}}),
               core::Error);
  EXPECT_THROW(r.render_stereo(s, 0, a.view(), b.view(), {PixelRect{}, PixelRect{0, 0, 257, 10}}),
               core::Error);
  EXPECT_NO_THROW(r.render_stereo(s, 0, a.view(), b.view(), {PixelRect{}, PixelRect{}}));
}

TEST(SensorRegions, ThePixelByPixelHeadAndTheVectorRunGiveTheWholeImagesValues) {
  // A region's pixels before its first whole group of four are sensed one by one, the rest a
  // vector of hashes at a time (render/src/sensor_simd.hpp), the whole image's from pixel 0:
  // every start within a group and every length of a partial last vector against it.
  const Sensor sensor(SensorParams{3.0, 0.02, 11});
  constexpr int kW = 203, kH = 3;
  core::Plane<std::uint8_t> in(kW, kH), whole(kW, kH), part(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      in.row(y)[x] = static_cast<std::uint8_t>((x * 37 + y * 101) & 0xff);
  core::copy_pixels(in.cview(), whole.view());
  sensor.apply(0, 5, whole.view());
  for (int x0 = 0; x0 < 8; ++x0) {
    for (int x1 = x0 + 1; x1 <= x0 + 70 && x1 <= kW; ++x1) {
      core::copy_pixels(in.cview(), part.view());
      sensor.apply(0, 5, part.view(), PixelRect{x0, 1, x1, 2});
      int wrong = 0;
      for (int x = x0; x < x1; ++x) wrong += part.row(1)[x] != whole.row(1)[x];
      ASSERT_EQ(wrong, 0) << "region " << x0 << ".." << x1;
    }
  }
}

TEST(SensorRegions, ARegionGetsExactlyTheWholeImagesValues) {
  constexpr std::uint32_t kSeed = 20261224;
  std::mt19937 rng(kSeed);
  const Sensor sensor(SensorParams{2.0, 0.01, 7});
  for (const auto& [w, h] : {std::pair{256, 256}, std::pair{37, 11}, std::pair{130, 67}}) {
    core::Plane<std::uint8_t> in(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) in.row(y)[x] = static_cast<std::uint8_t>(rng() & 0xff);
    core::Plane<std::uint8_t> whole(w, h);
    core::copy_pixels(in.cview(), whole.view());
    sensor.apply(1, 41, whole.view());
    for (int k = 0; k < 20; ++k) {
      std::uniform_int_distribution<int> ux(0, w), uy(0, h);
      int x0 = ux(rng), x1 = ux(rng), y0 = uy(rng), y1 = uy(rng);
      if (x0 > x1) std::swap(x0, x1);
      if (y0 > y1) std::swap(y0, y1);
      const PixelRect r{x0, y0, x1, y1};
      core::Plane<std::uint8_t> part(w, h);
      core::copy_pixels(in.cview(), part.view());
      sensor.apply(1, 41, part.view(), r);
      int wrong = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const bool inside = x >= x0 && x < x1 && y >= y0 && y < y1;
          wrong += part.row(y)[x] != (inside ? whole.row(y)[x] : in.row(y)[x]);
        }
      EXPECT_EQ(wrong, 0) << "seed " << kSeed << ", " << w << "x" << h << ", region " << x0 << ","
                          << y0 << ".." << x1 << "," << y1;
    }
  }
}

}  // namespace
}  // namespace trackgrasp::render

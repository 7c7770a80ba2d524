// Stage 10's mask input (FrameSet::keep, PipeEmulator::step's `keep`): X = M & keep & x-ramp.
// Every backend must give the same histograms with a mask (random masks, odd sizes, both
// profiles, banded threads), an all-keep mask must equal no mask, and the mask must really
// remove exactly the masked pixels' motion.
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::pipe_emu {
namespace {

struct Out {
  std::vector<CameraMeasurement> m;
};

// Runs `steps` cycles of one camera; mask(n) is the keep mask for step n (nullptr: none).
template <class MaskAt>
Out run(const SyntheticSceneParams& sp, const PipeParams& params, BackendKind b, int threads,
        int steps, const MaskAt& mask_at) {
  PipeEmulator pipe(params, sp.width, sp.height, {.cameras = 1, .backend = b, .threads = threads});
  SyntheticScene scene(sp);
  core::Plane<std::uint8_t> frame(sp.width, sp.height);
  Out o;
  for (int n = 0; n < steps; ++n) {
    scene.render(n, frame.view());
    const std::array<core::ConstImageView<std::uint8_t>, 1> frames = {frame.cview()};
    const core::Plane<std::uint8_t>* k = mask_at(n);
    std::array<core::ConstImageView<std::uint8_t>, 1> keep = {
        k ? k->cview() : core::ConstImageView<std::uint8_t>{}};
    for (const auto& m : pipe.step(frames, {}, keep)) o.m.push_back(m);
  }
  return o;
}

void expect_same(const Out& a, const Out& b) {
  ASSERT_EQ(a.m.size(), b.m.size());
  for (std::size_t i = 0; i < a.m.size(); ++i) {
    EXPECT_EQ(a.m[i].valid, b.m[i].valid) << i;
    EXPECT_EQ(a.m[i].count, b.m[i].count) << i;
    EXPECT_EQ(a.m[i].cx_px, b.m[i].cx_px) << i;  // bit-identical
    EXPECT_EQ(a.m[i].cy_px, b.m[i].cy_px) << i;
  }
}

TEST(PipeKeepMask, AllBackendsAgreeBitForBitOnRandomMasks) {
  constexpr std::uint32_t kSeed = 20261215;
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{256, 256}, {97, 61}, {200, 130}}) {
    for (const Profile profile : {Profile::kPipe1993, Profile::kWide}) {
      if (profile == Profile::kPipe1993 && (w > 256 || h > 256)) continue;
      SCOPED_TRACE("seed " + std::to_string(kSeed) + " size " + std::to_string(w) + "x" +
                   std::to_string(h) + " " + std::string(profile_name(profile)));
      SyntheticSceneParams sp = default_synthetic_scene(w, h, 0);
      std::mt19937 rng(kSeed);
      std::vector<core::Plane<std::uint8_t>> masks;
      for (int n = 0; n < 24; ++n) {
        masks.emplace_back(w, h);
        // Blocky masks (8x8 cells, half dropped) plus random single dropped pixels.
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x)
            masks.back().row(y)[x] = ((x / 8 + y / 8 + n) % 2 == 0 || rng() % 7 == 0) ? 0 : 255;
      }
      const auto at = [&](int n) { return &masks[static_cast<std::size_t>(n)]; };
      const PipeParams p = default_params(profile);
      const Out ref = run(sp, p, BackendKind::kScalar, 1, 24, at);
      int valid = 0;
      for (const auto& m : ref.m) valid += m.valid;
      EXPECT_GT(valid, 0);  // the mask left some motion
      expect_same(ref, run(sp, p, BackendKind::kSimd, 1, 24, at));
      expect_same(ref, run(sp, p, BackendKind::kFused, 1, 24, at));
      expect_same(ref, run(sp, p, BackendKind::kFused, 4, 24, at));
    }
  }
}

TEST(PipeKeepMask, AllKeepEqualsNoMaskAndAllDropMeasuresNothing) {
  const SyntheticSceneParams sp = default_synthetic_scene(256, 256, 1);
  core::Plane<std::uint8_t> keep_all(256, 256), drop_all(256, 256);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      keep_all.row(y)[x] = static_cast<std::uint8_t>(1 + (x + y) % 255);  // any nonzero keeps
      drop_all.row(y)[x] = 0;
    }
  for (const BackendKind b : {BackendKind::kScalar, BackendKind::kSimd, BackendKind::kFused}) {
    SCOPED_TRACE(std::string(backend_name(b)));
    const PipeParams p = default_params(Profile::kPipe1993);
    const Out none = run(sp, p, b, 1, 20, [](int) { return nullptr; });
    expect_same(none, run(sp, p, b, 1, 20, [&](int) { return &keep_all; }));
    const Out dropped = run(sp, p, b, 1, 20, [&](int) { return &drop_all; });
    ASSERT_EQ(dropped.m.size(), 5u);
    for (const auto& m : dropped.m) {
      EXPECT_FALSE(m.valid);
      EXPECT_EQ(m.count, 0);
    }
  }
}

TEST(PipeKeepMask, MaskingTheLeftHalfMovesTheCentroidIntoTheRightHalf) {
  SyntheticSceneParams sp;  // a block moving right across the middle
  sp.block_x0_px = 100;
  sp.vx_px_per_cycle = 3.0;
  sp.vy_px_per_cycle = 0.0;
  core::Plane<std::uint8_t> keep(256, 256);
  const int cut = 124;  // the block spans x ≈ 100 + 3n .. 148 + 3n
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) keep.row(y)[x] = x < cut ? 0 : 255;
  const Out o = run(sp, default_params(Profile::kPipe1993), BackendKind::kFused, 1, 18,
                    [&](int) { return &keep; });
  ASSERT_FALSE(o.m.empty());
  for (const auto& m : o.m) {
    ASSERT_TRUE(m.valid);
    EXPECT_GE(m.cx_px, cut);
  }
}

TEST(PipeKeepMask, WrongMaskCountOrSizeIsAnError) {
  PipeEmulator pipe(default_params(Profile::kPipe1993), 64, 64, {.cameras = 2});
  core::Plane<std::uint8_t> f(64, 64), small(32, 64);
  const std::array<core::ConstImageView<std::uint8_t>, 2> frames = {f.cview(), f.cview()};
  const std::array<core::ConstImageView<std::uint8_t>, 1> one = {f.cview()};
  EXPECT_THROW(pipe.step(frames, {}, one), core::Error);
  const std::array<core::ConstImageView<std::uint8_t>, 2> bad = {f.cview(), small.cview()};
  EXPECT_THROW(pipe.step(frames, {}, bad), core::Error);
}

}  // namespace
}  // namespace trackgrasp::pipe_emu

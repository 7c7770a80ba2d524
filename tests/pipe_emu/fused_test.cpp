// The fused backend (one row-tiled pass over stages 4–11, threshold folded into the LUT, no
// images) equals the stage-by-stage scalar backend bit for bit: the same digitized and smoothed
// frames from ingest, the same two histograms from measure — for both profiles, both borders,
// both smoothing kernels, every temporal pair, every gradient shift, LUT gains and thresholds
// over their whole ranges, odd sizes, every Highway target, and any number of row threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "backend_fused.hpp"
#include "trackgrasp/pipe_emu/backend.hpp"
#include "trackgrasp/pipe_emu/simd_targets.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::pipe_emu {
namespace {

using Frames = std::array<core::Plane<std::uint8_t>, 3>;

Frames random_frames(int w, int h, std::uint32_t seed) {
  Frames f;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dist(0, 255);
  for (auto& p : f) {
    p.reset(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) p.row(y)[x] = static_cast<std::uint8_t>(dist(rng));
  }
  return f;
}

// Smooth value noise (a random lattice every `cell` pixels, bilinear in between) moving by
// (dx, dy) pixels per frame, plus uniform noise of ±`noise`: the motion the PIPE is built for.
Frames moving_frames(int w, int h, std::uint32_t seed, int dx, int dy, int cell, int noise) {
  const int margin = 2 * (std::abs(dx) + std::abs(dy)) + 2;
  const int bw = w + 2 * margin, bh = h + 2 * margin;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> grey(0, 255);
  const int lw = bw / cell + 2, lh = bh / cell + 2;
  std::vector<int> lattice(static_cast<std::size_t>(lw * lh));
  for (auto& v : lattice) v = grey(rng);
  std::vector<int> base(static_cast<std::size_t>(bw * bh));
  for (int y = 0; y < bh; ++y)
    for (int x = 0; x < bw; ++x) {
      const int i = x / cell, j = y / cell, fx = x % cell, fy = y % cell;
      const auto l = [&](int a, int b) { return lattice[static_cast<std::size_t>(b * lw + a)]; };
      const int top = l(i, j) * (cell - fx) + l(i + 1, j) * fx;
      const int bot = l(i, j + 1) * (cell - fx) + l(i + 1, j + 1) * fx;
      base[static_cast<std::size_t>(y * bw + x)] = (top * (cell - fy) + bot * fy) / (cell * cell);
    }
  std::uniform_int_distribution<int> jitter(-noise, noise);
  Frames f;
  for (int k = 0; k < 3; ++k) {
    f[static_cast<std::size_t>(k)].reset(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int v =
            base[static_cast<std::size_t>((y + margin - k * dy) * bw + (x + margin - k * dx))] +
            jitter(rng);
        f[static_cast<std::size_t>(k)].row(y)[x] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
      }
  }
  return f;
}

Frames scene_frames(int w, int h, int camera) {
  SyntheticScene scene(default_synthetic_scene(w, h, camera));
  Frames f;
  for (int k = 0; k < 3; ++k) {
    f[static_cast<std::size_t>(k)].reset(w, h);
    scene.render(k + 3, f[static_cast<std::size_t>(k)].view());
  }
  return f;
}

// The synthetic scene with seeded Gaussian sensor noise of sigma grey levels on rows
// [noisy_from, h) — the dense frames of the benchmark's cycle_noisy (bench/pipe_workloads.cpp),
// where almost every vector has an It ≥ 1 and the fused schedule runs its dense rows. With
// noisy_from > 0 the still rows above stay sparse, so a band switches between the two.
Frames noisy_scene_frames(int w, int h, int camera, std::uint32_t seed, double sigma = 1.0,
                          int noisy_from = 0) {
  Frames f = scene_frames(w, h, camera);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (auto& p : f)
    for (int y = noisy_from; y < h; ++y)
      for (int x = 0; x < w; ++x)
        p.row(y)[x] =
            static_cast<std::uint8_t>(std::clamp(std::lround(p.row(y)[x] + noise(rng)), 0L, 255L));
  return f;
}

std::string describe(const PipeParams& p) {
  return std::string(profile_name(p.profile)) +
         (p.smooth_kernel == SmoothKernel::kBinomial5x5 ? " 5x5" : " 3x3") +
         (p.border == Border::kZero ? " zero" : " replicate") + " pair " +
         std::to_string(static_cast<int>(p.temporal_pair)) + " shift " +
         std::to_string(p.gradient_shift) + " K " + std::to_string(p.lut_gain) + " T " +
         std::to_string(p.threshold) + " floor " + std::to_string(p.it_floor);
}

struct Outcome {
  Histograms hist;
  long moving = 0;  // Σ bins ≥ 1 of X: shows whether the case exercised anything
};

// Ingests the three frames into both backends (their frame buffers compared), then measures.
Outcome expect_fused_equals_scalar(const PipeParams& params, const Frames& captured,
                                   int row_threads = 1) {
  const int w = captured[0].width(), h = captured[0].height();
  const auto scalar = make_backend(BackendKind::kScalar, params, w, h);
  const auto fused = make_backend(BackendKind::kFused, params, w, h, row_threads);
  Frames dig_s, dig_f, sm_s, sm_f;
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(k);
    for (Frames* f : {&dig_s, &dig_f, &sm_s, &sm_f}) (*f)[i].reset(w, h);
    scalar->ingest(captured[i].cview(), dig_s[i].view(), sm_s[i].view());
    fused->ingest(captured[i].cview(), dig_f[i].view(), sm_f[i].view());
    EXPECT_TRUE(core::equal_pixels(dig_s[i].cview(), dig_f[i].cview())) << "digitized frame " << k;
    EXPECT_TRUE(core::equal_pixels(sm_s[i].cview(), sm_f[i].cview())) << "smoothed frame " << k;
  }
  Histograms hs(params, w, h), hf(params, w, h);
  std::fill(hf.x.begin(), hf.x.end(), 12345u);  // measure must overwrite every bin
  std::fill(hf.y.begin(), hf.y.end(), 12345u);
  scalar->measure({sm_s[0].cview(), sm_s[1].cview(), sm_s[2].cview()}, hs);
  fused->measure({sm_f[0].cview(), sm_f[1].cview(), sm_f[2].cview()}, hf);
  EXPECT_EQ(hs.x, hf.x) << "X histogram";
  EXPECT_EQ(hs.y, hf.y) << "Y histogram";
  Outcome out{hf, 0};
  for (std::size_t b = 1; b < hf.x.size(); ++b) out.moving += hf.x[b];
  return out;
}

// One frame kind per seed: random (most pixels move), smooth moving texture, the synthetic
// scene (a block moving over a static background: most rows and vectors skip the Sobel).
void expect_on_all_frame_kinds(const PipeParams& params, int w, int h, std::uint32_t seed) {
  SCOPED_TRACE(describe(params) + " " + std::to_string(w) + "x" + std::to_string(h) + " seed " +
               std::to_string(seed));
  {
    SCOPED_TRACE("random frames");
    expect_fused_equals_scalar(params, random_frames(w, h, seed));
  }
  {
    SCOPED_TRACE("moving texture");
    expect_fused_equals_scalar(params, moving_frames(w, h, seed, 2, 1, 6, 2));
  }
  {
    SCOPED_TRACE("noiseless texture");
    expect_fused_equals_scalar(params, moving_frames(w, h, seed, -1, 3, 4, 0));
  }
  if (w >= 32 && h >= 32) {
    SCOPED_TRACE("synthetic scene");
    expect_fused_equals_scalar(params, scene_frames(w, h, static_cast<int>(seed % 2)));
  }
  if (w >= 32 && h >= 32) {
    SCOPED_TRACE("synthetic scene with sigma-1 sensor noise");
    expect_fused_equals_scalar(params, noisy_scene_frames(w, h, static_cast<int>(seed % 2), seed));
  }
}

struct SizeCase {
  Profile profile;
  int w, h;
};
const std::vector<SizeCase> kSizes = {{Profile::kPipe1993, 8, 8},   {Profile::kPipe1993, 256, 256},
                                      {Profile::kPipe1993, 61, 37}, {Profile::kWide, 8, 8},
                                      {Profile::kWide, 257, 131},   {Profile::kWide, 100, 9}};

// Every parameter varied on its own from the profile's defaults.
std::vector<PipeParams> one_at_a_time(Profile profile) {
  const PipeParams base = default_params(profile);
  std::vector<PipeParams> out = {base};
  auto with = [&](auto set) {
    PipeParams p = base;
    set(p);
    out.push_back(p);
  };
  with([](PipeParams& p) { p.border = Border::kZero; });
  with([](PipeParams& p) { p.smooth_kernel = SmoothKernel::kBinomial5x5; });
  with([](PipeParams& p) {
    p.smooth_kernel = SmoothKernel::kBinomial5x5;
    p.border = Border::kZero;
  });
  with([](PipeParams& p) { p.temporal_pair = TemporalPair::kI1I2; });
  with([](PipeParams& p) { p.temporal_pair = TemporalPair::kI0I2; });
  for (int s = 0; s <= 8; ++s)
    if (s != base.gradient_shift) with([s](PipeParams& p) { p.gradient_shift = s; });
  for (const int k : {1, 2, 5, 255}) with([k](PipeParams& p) { p.lut_gain = k; });
  for (const int t : {0, 1, 2, 17, 100, 255, 256}) with([t](PipeParams& p) { p.threshold = t; });
  for (const int f : {0, 2, 3, 40}) with([f](PipeParams& p) { p.it_floor = f; });
  return out;
}

TEST(FusedBackend, EqualsScalarWhenEachParameterVariesAloneAtEverySize) {
  for (const SizeCase s : kSizes) {
    std::uint32_t seed = 1;
    for (const PipeParams& p : one_at_a_time(s.profile)) {
      expect_on_all_frame_kinds(p, s.w, s.h, seed++);
      if (::testing::Test::HasFailure()) return;  // one readable failure, not hundreds
    }
  }
}

TEST(FusedBackend, EqualsScalarForRandomParameterCombinations) {
  const std::uint32_t seed = 2024;
  std::mt19937 rng(seed);
  const auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  for (int i = 0; i < 40; ++i) {
    const SizeCase s =
        kSizes[static_cast<std::size_t>(pick(0, static_cast<int>(kSizes.size()) - 1))];
    PipeParams p = default_params(s.profile);
    p.border = pick(0, 1) ? Border::kZero : Border::kReplicate;
    p.smooth_kernel = pick(0, 1) ? SmoothKernel::kBinomial5x5 : SmoothKernel::kBinomial3x3;
    p.temporal_pair = static_cast<TemporalPair>(pick(0, 2));
    p.gradient_shift = pick(0, 8);
    p.lut_gain = pick(0, 3) == 0 ? pick(1, 255) : pick(1, 32);
    p.threshold = pick(0, 4) == 0 ? pick(0, 256) : pick(1, 40);
    p.it_floor = pick(0, 2) == 0 ? pick(0, 8) : 1;
    SCOPED_TRACE("combination " + std::to_string(i) + " of generator seed " + std::to_string(seed));
    expect_on_all_frame_kinds(p, s.w, s.h, 5000 + static_cast<std::uint32_t>(i));
    if (::testing::Test::HasFailure()) return;
  }
}

// Sweeps K and T over their whole ranges on frames where It and D take many values, so the
// multiply-compare that replaces stages 7–8 meets every boundary V = T.
TEST(FusedBackend, ThresholdFoldedIntoTheLutMatchesForEveryThresholdAndManyGains) {
  const int w = 96, h = 40;
  const std::uint32_t seed = 77;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Frames frames = random_frames(w, h, seed);
  for (const int gain : {1, 2, 7, 16, 64, 255}) {
    for (int t = 0; t <= 256; ++t) {
      PipeParams p = default_params(Profile::kWide);
      p.lut_gain = gain;
      p.threshold = t;
      p.gradient_shift = (t + gain) % 9;
      SCOPED_TRACE(describe(p));
      expect_fused_equals_scalar(p, frames);
      if (::testing::Test::HasFailure()) return;
    }
  }
}

// The LUT's noise floor (PipeParams::it_floor) against the fused multiply-compare, around
// the boundaries It = floor and It = ⌈T/K⌉.
TEST(FusedBackend, LutNoiseFloorMatchesTheScalarTableForManyFloorsThresholdsAndGains) {
  const int w = 96, h = 40;
  const std::uint32_t seed = 78;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Frames frames = random_frames(w, h, seed);
  for (const int gain : {1, 16, 32, 255})
    for (const int t : {1, 5, 10, 17, 200})
      for (const int floor : {0, 1, 2, 3, 5, 9, 255}) {
        PipeParams p = default_params(Profile::kWide);
        p.lut_gain = gain;
        p.threshold = t;
        p.it_floor = floor;
        SCOPED_TRACE(describe(p));
        expect_fused_equals_scalar(p, frames);
        if (::testing::Test::HasFailure()) return;
      }
}

// The dense path (issue 26): on noisy frames nearly every vector has It ≥ 1, so rows run
// without the per-vector skip test and re-decide every few rows; noise on the lower rows only
// makes a band switch from sparse to dense. Odd sizes leave narrow vectors and single pixels at
// the end of each row; thresholds and floors move the It ≥ it_min conjunct in and out.
TEST(FusedBackend, EqualsScalarOnNoisyFramesWhereTheDenseRowsRun) {
  const std::uint32_t seed = 26;
  SCOPED_TRACE("noise seed " + std::to_string(seed));
  struct Case {
    Profile profile;
    int w, h, noisy_from;
    double sigma;
  };
  for (const Case c :
       {Case{Profile::kPipe1993, 256, 256, 0, 1.0}, Case{Profile::kPipe1993, 61, 37, 0, 1.0},
        Case{Profile::kPipe1993, 203, 97, 40, 1.0}, Case{Profile::kWide, 257, 131, 0, 2.0},
        Case{Profile::kWide, 333, 71, 29, 1.0}}) {
    for (const int camera : {0, 1}) {
      const Frames f = noisy_scene_frames(
          c.w, c.h, camera, seed + static_cast<std::uint32_t>(camera), c.sigma, c.noisy_from);
      for (const auto& [t, floor, gain] :
           {std::array<int, 3>{10, 1, 16}, {10, 3, 16}, {1, 0, 1}, {40, 1, 255}, {255, 2, 16}}) {
        PipeParams p = default_params(c.profile);
        p.threshold = t;
        p.it_floor = floor;
        p.lut_gain = gain;
        SCOPED_TRACE(describe(p) + " " + std::to_string(c.w) + "x" + std::to_string(c.h) +
                     " noisy from row " + std::to_string(c.noisy_from) + " camera " +
                     std::to_string(camera));
        // 256²: two row bands as well (2 row threads), each deciding dense rows on its own.
        const Outcome o = expect_fused_equals_scalar(p, f, c.w * c.h >= 65536 ? 2 : 1);
        if (t == 10 && floor == 1) {
          EXPECT_GT(o.moving, 0) << "noise should set pixels";
        }
        if (::testing::Test::HasFailure()) return;
      }
    }
  }
}

TEST(FusedBackend, StillFramesGiveAnEmptyMotionHistogramWithTheWrappedBinZero) {
  for (const Profile profile : {Profile::kPipe1993, Profile::kWide}) {
    PipeParams p = default_params(profile);
    Frames f = moving_frames(256, 256, 9, 0, 0, 5, 0);  // three identical frames
    const Outcome o = expect_fused_equals_scalar(p, f);
    EXPECT_EQ(o.moving, 0);
    // 65536 still pixels: pipe1993's 16-bit bin 0 wraps to 0, wide's 32-bit bin holds them.
    EXPECT_EQ(o.hist.x[0], profile == Profile::kPipe1993 ? 0u : 65536u);
  }
}

TEST(FusedBackend, EqualsScalarOnEveryHighwayTarget) {
  const std::vector<SimdTarget> targets = attainable_simd_targets();
  for (const SimdTarget& t : targets) {
    SCOPED_TRACE("target " + t.name);
    ScopedSimdTarget pin(t.bit);
    for (const SizeCase s :
         {SizeCase{Profile::kPipe1993, 8, 8}, SizeCase{Profile::kPipe1993, 256, 256},
          SizeCase{Profile::kWide, 257, 131}, SizeCase{Profile::kWide, 75, 11}}) {
      PipeParams p = default_params(s.profile);
      std::uint32_t seed = 31;
      for (const int shift : {0, 2, 8}) {
        p.gradient_shift = shift;
        p.border = shift == 0 ? Border::kZero : Border::kReplicate;
        p.smooth_kernel = shift == 8 ? SmoothKernel::kBinomial5x5 : SmoothKernel::kBinomial3x3;
        expect_on_all_frame_kinds(p, s.w, s.h, seed++);
      }
      p = default_params(s.profile);
      p.threshold = 0;
      expect_on_all_frame_kinds(p, s.w, s.h, seed++);
    }
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(FusedBackend, EqualsScalarAt2048SquareForAFewParameterSets) {
  const int n = 2048;
  const Frames moving = moving_frames(n, n, 3, 3, -2, 7, 1);
  PipeParams base = default_params(Profile::kWide);
  PipeParams other = base;
  other.smooth_kernel = SmoothKernel::kBinomial5x5;
  other.border = Border::kZero;
  other.temporal_pair = TemporalPair::kI0I2;
  other.gradient_shift = 0;
  other.threshold = 40;
  for (const PipeParams& p : {base, other}) {
    SCOPED_TRACE(describe(p));
    const Outcome o = expect_fused_equals_scalar(p, moving);
    EXPECT_GT(o.moving, 0) << "the case should move";
  }
  SCOPED_TRACE("random frames, threshold 0");
  PipeParams all = base;
  all.threshold = 0;
  expect_fused_equals_scalar(all, random_frames(n, n, 4));
}

TEST(FusedBackend, RowThreadsSplitLargeImagesIntoBandsWithoutChangingTheResult) {
  struct Case {
    int w, h;
    std::uint32_t seed;
  };
  for (const Case c : {Case{2048, 2048, 11}, Case{640, 480, 12}, Case{1024, 131, 13}}) {
    SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h) + " seed " +
                 std::to_string(c.seed));
    const PipeParams p = default_params(Profile::kWide);
    const Frames frames = moving_frames(c.w, c.h, c.seed, 2, 2, 6, 3);
    std::vector<Histograms> results;
    for (const int threads : {1, 2, 4, 7}) {
      FusedBackend fused(p, c.w, c.h, threads);
      if (threads == 1) {
        EXPECT_EQ(fused.bands(), 1);
      } else if (c.w * c.h >= 1024 * 1024) {
        EXPECT_GT(fused.bands(), 1) << threads << " threads";
      }
      Frames dig, sm;
      for (std::size_t k = 0; k < 3; ++k) {
        dig[k].reset(c.w, c.h);
        sm[k].reset(c.w, c.h);
        fused.ingest(frames[k].cview(), dig[k].view(), sm[k].view());
      }
      Histograms h(p, c.w, c.h);
      fused.measure({sm[0].cview(), sm[1].cview(), sm[2].cview()}, h);
      results.push_back(h);
    }
    for (std::size_t i = 1; i < results.size(); ++i) {
      EXPECT_EQ(results[0].x, results[i].x) << "X with thread setting " << i;
      EXPECT_EQ(results[0].y, results[i].y) << "Y with thread setting " << i;
    }
  }
  // And bands agree with the scalar reference, not only with each other.
  SCOPED_TRACE("2048x2048 with 4 row threads against scalar");
  expect_fused_equals_scalar(default_params(Profile::kWide),
                             moving_frames(2048, 2048, 14, -3, 1, 5, 2), 4);
}

TEST(FusedBackend, MeasureStagesKeepsEveryStageOfTheScalarScheduleAndTheSameHistograms) {
  for (const SizeCase s :
       {SizeCase{Profile::kPipe1993, 256, 256}, SizeCase{Profile::kWide, 257, 131}}) {
    const PipeParams p = default_params(s.profile);
    const Frames f = moving_frames(s.w, s.h, 21, 2, 1, 6, 2);
    const auto scalar = make_backend(BackendKind::kScalar, p, s.w, s.h);
    const auto fused = make_backend(BackendKind::kFused, p, s.w, s.h);
    StageImages a(p, s.w, s.h), b(p, s.w, s.h);
    const FrameSet frames{f[0].cview(), f[1].cview(), f[2].cview()};
    scalar->measure_stages(frames, a);
    fused->measure_stages(frames, b);
    EXPECT_TRUE(core::equal_pixels(a.it.cview(), b.it.cview()));
    EXPECT_TRUE(core::equal_pixels(a.ix.cview(), b.ix.cview()));
    EXPECT_TRUE(core::equal_pixels(a.iy.cview(), b.iy.cview()));
    EXPECT_TRUE(core::equal_pixels(a.d.cview(), b.d.cview()));
    EXPECT_TRUE(core::equal_pixels(a.v.cview(), b.v.cview()));
    EXPECT_TRUE(core::equal_pixels(a.m.cview(), b.m.cview()));
    EXPECT_TRUE(core::equal_pixels(a.isolated.cview(), b.isolated.cview()));
    EXPECT_EQ(a.hist.x, b.hist.x);
    EXPECT_EQ(a.hist.y, b.hist.y);
    Histograms h(p, s.w, s.h);
    fused->measure(frames, h);
    EXPECT_EQ(h.x, b.hist.x) << "measure and measure_stages agree";
    EXPECT_EQ(h.y, b.hist.y);
  }
}

}  // namespace
}  // namespace trackgrasp::pipe_emu

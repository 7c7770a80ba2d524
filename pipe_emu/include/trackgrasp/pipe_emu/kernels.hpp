#pragma once
// The PIPE's stage kernels: the algorithm, kept apart from the schedule (CONVENTIONS, Halide).
//
// `scalar::` is the reference — the definition of what each stage computes, written for
// clarity. `simd::` computes the same thing with Highway vectors, dispatched at run time to the
// best target the CPU supports (HWY_DYNAMIC_DISPATCH). The two must agree bit for bit on any
// input of any size ≥ 8x8 with any stride; tests/pipe_emu/kernels_simd_test.cpp checks that for
// every target compiled in. A fused schedule (src/backend_fused.hpp) must agree with running these
// one by one.
//
// Contracts shared by every kernel:
//  - inputs and outputs are views of the same width x height (checked by the caller, not here);
//  - outputs never alias inputs;
//  - nothing is allocated: row buffers come from a caller-owned `KernelScratch`.
//
// Per-pixel definitions (x, y pixel indices; `in(x, y)` outside the image follows `Border`:
// replicate = nearest edge pixel, zero = 0):
//  smooth 3x3   out = (Σ b3(i) b3(j) in(x+i, y+j) + 8) >> 4,       b3 = [1 2 1]
//  smooth 5x5   out = (Σ b5(i) b5(j) in(x+i, y+j) + 128) >> 8,     b5 = [1 4 6 4 1]
//  temporal     out = |a − b|
//  gradients    Gx = Σ s(j) (in(x+1, y+j) − in(x−1, y+j)),  s = [1 2 1];  Gy likewise in y;
//               Ix = sign(Gx) · min(255, |Gx| >> shift)    (i16, in −255..255)
//  denominator  D = min(255, |Ix| + |Iy|)
//  lut          V = lut[It · 256 + D] = D == 0 ? 0 : min(255, (2·K·It + D) / (2·D))  (round half
//  up) threshold    M = V ≥ T ? 255 : 0 isolated     out = (m(x, y) ≠ 0 and some 8-neighbour ≠ 0) ?
//  255 : 0; outside the image is 0 ramp_and     X = M & x, Y = M & y  (u16 variant: M is widened to
//  M·0x0101 first) histogram    bins[v] = #{pixels with value v} mod 2^bin_bits; values ≥
//  bins.size() are not
//               counted anywhere
#include <cstdint>
#include <memory>
#include <span>

#include "trackgrasp/core/image.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::pipe_emu {

using core::ConstImageView;
using core::ImageView;

/// Row buffers for the separable stencils, sized once for the widest image a kernel will see.
/// Each row is int16 with kPad spare elements on both sides (index −kPad .. width + kPad − 1).
class KernelScratch {
 public:
  static constexpr int kPad = 64;
  static constexpr int kRows = 6;
  explicit KernelScratch(int max_width);
  int max_width() const { return max_width_; }
  std::int16_t* row_i16(int k) { return rows_.row(k) + kPad; }
  std::uint16_t* row_u16(int k) { return reinterpret_cast<std::uint16_t*>(row_i16(k)); }

 private:
  int max_width_;
  core::Plane<std::int16_t> rows_;
};

/// Stage 7's 64K x 8 table, filled from the gain K at construction (the paper's two-input LUT).
class NormalFlowLut {
 public:
  /// The table of normal_flow_value(gain, it, d, it_floor).
  explicit NormalFlowLut(int gain, int it_floor = 1);
  int gain() const { return gain_; }
  std::uint8_t operator()(std::uint8_t it, std::uint8_t d) const { return table_[it * 256 + d]; }
  std::span<const std::uint8_t> table() const { return {table_.get(), 65536}; }

 private:
  int gain_;
  std::unique_ptr<std::uint8_t[]> table_;
};

/// The exact stage 7 formula, shared by the table builder and by fused kernels' tests.
/// `it_floor` (PipeParams::it_floor): It below it is noise, V = 0.
constexpr std::uint8_t normal_flow_value(int gain, int it, int d, int it_floor = 1) {
  if (d == 0 || it < it_floor) return 0;
  const int q = (2 * gain * it + d) / (2 * d);
  return static_cast<std::uint8_t>(q > 255 ? 255 : q);
}

namespace scalar {
void digitize(ConstImageView<std::uint8_t> in, ImageView<std::uint8_t> out);
void smooth(ConstImageView<std::uint8_t> in, ImageView<std::uint8_t> out, SmoothKernel kernel,
            Border border, KernelScratch& scratch);
void temporal(ConstImageView<std::uint8_t> a, ConstImageView<std::uint8_t> b,
              ImageView<std::uint8_t> out);
void gradients(ConstImageView<std::uint8_t> in, ImageView<std::int16_t> ix,
               ImageView<std::int16_t> iy, int shift, Border border, KernelScratch& scratch);
void denominator(ConstImageView<std::int16_t> ix, ConstImageView<std::int16_t> iy,
                 ImageView<std::uint8_t> d);
void lut(ConstImageView<std::uint8_t> it, ConstImageView<std::uint8_t> d, const NormalFlowLut& lut,
         ImageView<std::uint8_t> v);
void threshold(ConstImageView<std::uint8_t> v, int t, ImageView<std::uint8_t> m);
void isolated(ConstImageView<std::uint8_t> m, ImageView<std::uint8_t> out, KernelScratch& scratch);
void ramp_and(ConstImageView<std::uint8_t> m, ImageView<std::uint8_t> x, ImageView<std::uint8_t> y);
void ramp_and(ConstImageView<std::uint8_t> m, ImageView<std::uint16_t> x,
              ImageView<std::uint16_t> y);
void histogram(ConstImageView<std::uint8_t> img, std::span<std::uint32_t> bins, int bin_bits);
void histogram(ConstImageView<std::uint16_t> img, std::span<std::uint32_t> bins, int bin_bits);
}  // namespace scalar

namespace simd {
/// Name of the Highway target the next dispatched call will use (e.g. "AVX3", "AVX2").
const char* active_target_name();
void digitize(ConstImageView<std::uint8_t> in, ImageView<std::uint8_t> out);
void smooth(ConstImageView<std::uint8_t> in, ImageView<std::uint8_t> out, SmoothKernel kernel,
            Border border, KernelScratch& scratch);
void temporal(ConstImageView<std::uint8_t> a, ConstImageView<std::uint8_t> b,
              ImageView<std::uint8_t> out);
void gradients(ConstImageView<std::uint8_t> in, ImageView<std::int16_t> ix,
               ImageView<std::int16_t> iy, int shift, Border border, KernelScratch& scratch);
void denominator(ConstImageView<std::int16_t> ix, ConstImageView<std::int16_t> iy,
                 ImageView<std::uint8_t> d);
void lut(ConstImageView<std::uint8_t> it, ConstImageView<std::uint8_t> d, const NormalFlowLut& lut,
         ImageView<std::uint8_t> v);
void threshold(ConstImageView<std::uint8_t> v, int t, ImageView<std::uint8_t> m);
void isolated(ConstImageView<std::uint8_t> m, ImageView<std::uint8_t> out, KernelScratch& scratch);
void ramp_and(ConstImageView<std::uint8_t> m, ImageView<std::uint8_t> x, ImageView<std::uint8_t> y);
void ramp_and(ConstImageView<std::uint8_t> m, ImageView<std::uint16_t> x,
              ImageView<std::uint16_t> y);
void histogram(ConstImageView<std::uint8_t> img, std::span<std::uint32_t> bins, int bin_bits);
void histogram(ConstImageView<std::uint16_t> img, std::span<std::uint32_t> bins, int bin_bits);
}  // namespace simd

}  // namespace trackgrasp::pipe_emu

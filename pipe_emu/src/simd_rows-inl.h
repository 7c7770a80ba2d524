// Private: per-target row kernels shared by kernels_simd.cpp and backend_fused.cpp.
//
// Included once per Highway target (hwy/foreach_target.h re-includes the .cpp that includes
// this), so it follows Highway's "-inl.h" convention: the include guard toggles with
// HWY_TARGET_TOGGLE instead of #pragma once, and everything lives in HWY_NAMESPACE.
//
// Contract of every row function here: it reads and writes only [0, w) of a caller row
// (views may have stride == width with nothing after a row), and may read up to
// KernelScratch::kPad elements either side of a scratch row. Row buffers are padded by the
// caller-visible helpers below, so horizontal stencils need no edge cases.
#if defined(TRACKGRASP_PIPE_EMU_SIMD_ROWS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TRACKGRASP_PIPE_EMU_SIMD_ROWS_INL_H_
#undef TRACKGRASP_PIPE_EMU_SIMD_ROWS_INL_H_
#else
#define TRACKGRASP_PIPE_EMU_SIMD_ROWS_INL_H_
#endif

#include <algorithm>
#include <cstdint>

#include "hwy/cache_control.h"
#include "hwy/highway.h"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

HWY_BEFORE_NAMESPACE();
namespace trackgrasp::pipe_emu::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Runs `body(x)` on full vectors of `n` lanes covering [0, w). The last vector is moved back to
// end exactly at w, so it recomputes up to n − 1 pixels: harmless for every caller, whose
// outputs never alias their inputs. Rows narrower than one vector run `pixel(x)` instead.
template <class Body, class Pixel>
HWY_INLINE void for_each_vector(int w, int n, const Body& body, const Pixel& pixel) {
  if (w < n) {
    for (int x = 0; x < w; ++x) pixel(x);
    return;
  }
  int x = 0;
  // Unrolled: the kernels are bound by instructions issued, and the loop control is a third of
  // a short body (measured with callgrind, docs/journal/2026-12-24-dense-path.md).
#pragma GCC unroll 4
  for (; x + n <= w; x += n) body(x);
  if (x < w) body(w - n);
}

// Row `y` of `img` as stage 2 / 5 stencils see it: clamped under replicate, a zero row under
// zero border (`zero_row` holds at least `img.width` zeros).
inline const std::uint8_t* border_row(core::ConstImageView<std::uint8_t> img, int y, Border border,
                                      const std::uint8_t* zero_row) {
  if (y < 0 || y >= img.height) {
    if (border == Border::kZero) return zero_row;
    y = std::clamp(y, 0, img.height - 1);
  }
  return img.row(y);
}

// Extends a row buffer [0, w) by r elements on each side as `border` says: the edge values
// `first` and `last` (replicate) or 0. Vertical passes are linear per column, so padding the
// vertical result is the same as padding the image columns. The callers compute `first` and
// `last` from the source rows rather than reading them back from `v`: a 2-byte load of what a
// full vector store has just written cannot be store-forwarded and stalls every row.
template <typename T>
inline void pad_row(T* v, int w, int r, Border border, T first, T last) {
  const bool rep = border == Border::kReplicate;
  for (int k = 1; k <= r; ++k) {
    v[-k] = rep ? first : T{0};
    v[w - 1 + k] = rep ? last : T{0};
  }
}

// Rows are requested this far ahead of the row a pass starts reading: frames of a megapixel
// or more come from DRAM, where the hardware prefetcher alone left ~7 % of stage 2 on the table
// at 2048² (measured); frames that fit L2 lose a little from it, so they skip it.
inline constexpr int kPrefetchRows = 4;
inline constexpr long kPrefetchMinPixels = 1L << 20;

inline void prefetch_row(core::ConstImageView<std::uint8_t> img, int y) {
  if (y < 0 || y >= img.height) return;
  const std::uint8_t* row = img.row(y);
  for (int x = 0; x < img.width; x += 64) hwy::Prefetch(row + x);
}

// Stage 1: a plain copy of [0, w).
inline void copy_row(const std::uint8_t* src, int w, std::uint8_t* dst) {
  const hn::ScalableTag<std::uint8_t> d;
  const int n = static_cast<int>(hn::Lanes(d));
  for_each_vector(
      w, n, [&](int x) { hn::StoreU(hn::LoadU(d, src + x), d, dst + x); },
      [&](int x) { dst[x] = src[x]; });
}

// Stage 2, vertical pass: v[x] = Σ b(j) rows[j][x] with b = [1 2 1] (R = 1) or [1 4 6 4 1]
// (R = 2). At most 16·255 = 4080, so u16 is exact.
template <int R>
inline std::uint16_t binomial_vertical_at(const std::uint8_t* const* rows, int x) {
  if constexpr (R == 1) {
    return static_cast<std::uint16_t>(rows[0][x] + 2 * rows[1][x] + rows[2][x]);
  } else {
    return static_cast<std::uint16_t>(rows[0][x] + 4 * rows[1][x] + 6 * rows[2][x] +
                                      4 * rows[3][x] + rows[4][x]);
  }
}

template <int R>
inline void binomial_vertical(const std::uint8_t* const* rows, int w, std::uint16_t* v) {
  const hn::ScalableTag<std::uint16_t> d16;
  const hn::Rebind<std::uint8_t, decltype(d16)> d8;
  const int n = static_cast<int>(hn::Lanes(d16));
  const auto at = [&](int j, int x) { return hn::PromoteTo(d16, hn::LoadU(d8, rows[j] + x)); };
  for_each_vector(
      w, n,
      [&](int x) {
        if constexpr (R == 1) {
          const auto b = at(1, x);
          hn::StoreU(hn::Add(hn::Add(at(0, x), at(2, x)), hn::Add(b, b)), d16, v + x);
        } else {
          const auto c = at(2, x);
          const auto outer = hn::Add(at(0, x), at(4, x));
          const auto four = hn::ShiftLeft<2>(hn::Add(hn::Add(at(1, x), at(3, x)), c));
          hn::StoreU(hn::Add(hn::Add(outer, four), hn::Add(c, c)), d16, v + x);
        }
      },
      [&](int x) { v[x] = binomial_vertical_at<R>(rows, x); });
}

// Stage 2, horizontal pass on a padded vertical row: out = (Σ b(i) v[x+i] + half) >> shift.
// 5x5: the sum is at most 16·4080 + 128 = 65408, so u16 holds it without wrapping.
template <int R>
inline void binomial_horizontal(const std::uint16_t* v, int w, std::uint8_t* out) {
  const hn::ScalableTag<std::uint16_t> d16;
  const hn::RebindToSigned<decltype(d16)> di16;
  const hn::Rebind<std::uint8_t, decltype(d16)> d8;
  const int n = static_cast<int>(hn::Lanes(d16));
  for_each_vector(
      w, n,
      [&](int x) {
        const auto c = hn::LoadU(d16, v + x);
        hn::Vec<decltype(d16)> sum;
        if constexpr (R == 1) {
          const auto lr = hn::Add(hn::LoadU(d16, v + x - 1), hn::LoadU(d16, v + x + 1));
          sum = hn::ShiftRight<4>(hn::Add(hn::Add(lr, hn::Add(c, c)), hn::Set(d16, 8)));
        } else {
          const auto outer = hn::Add(hn::LoadU(d16, v + x - 2), hn::LoadU(d16, v + x + 2));
          const auto inner = hn::Add(hn::LoadU(d16, v + x - 1), hn::LoadU(d16, v + x + 1));
          const auto four = hn::ShiftLeft<2>(hn::Add(inner, c));
          const auto all = hn::Add(hn::Add(outer, four), hn::Add(c, c));
          sum = hn::ShiftRight<8>(hn::Add(all, hn::Set(d16, 128)));
        }
        // ≤ 255 after the shift, so the signed-saturating demotion is exact.
        hn::StoreU(hn::DemoteTo(d8, hn::BitCast(di16, sum)), d8, out + x);
      },
      [&](int x) {
        if constexpr (R == 1) {
          out[x] = static_cast<std::uint8_t>((v[x - 1] + 2 * v[x] + v[x + 1] + 8) >> 4);
        } else {
          out[x] = static_cast<std::uint8_t>(
              (v[x - 2] + 4 * v[x - 1] + 6 * v[x] + 4 * v[x + 1] + v[x + 2] + 128) >> 8);
        }
      });
}

// Row buffers for smooth_rows, each with ≥ 2 elements of padding on both sides.
struct SmoothBuffers {
  std::uint16_t* v[2];           // vertical sums of two consecutive output rows
  const std::uint8_t* zero_row;  // under Border::kZero: ≥ width zeros
};

// Stage 2 for output rows [y0, y1) of `in` into `out`, calling after_row(y) once row y is
// written. Software-pipelined: the vertical pass of row y + 1 runs before the horizontal pass
// of row y, so the horizontal loads (at x − R .. x + R, straddling two earlier vector stores)
// never read a store still in flight — such a load cannot be store-forwarded and stalls until
// the store reaches L1.
template <int R, class AfterRow>
inline void smooth_rows(core::ConstImageView<std::uint8_t> in, int y0, int y1, Border border,
                        const SmoothBuffers& buf, core::ImageView<std::uint8_t> out,
                        const AfterRow& after_row) {
  if (y0 >= y1) return;
  const int w = in.width;
  const auto vertical = [&](int y, std::uint16_t* dst) {
    const std::uint8_t* rows[2 * R + 1];
    for (int j = 0; j <= 2 * R; ++j) rows[j] = border_row(in, y - R + j, border, buf.zero_row);
    binomial_vertical<R>(rows, w, dst);
    pad_row(dst, w, R, border, binomial_vertical_at<R>(rows, 0),
            binomial_vertical_at<R>(rows, w - 1));
  };
  const bool prefetch = static_cast<long>(w) * in.height >= kPrefetchMinPixels;
  vertical(y0, buf.v[y0 & 1]);
  for (int y = y0; y < y1; ++y) {
    if (prefetch) prefetch_row(in, y + R + kPrefetchRows);
    if (y + 1 < y1) vertical(y + 1, buf.v[(y + 1) & 1]);
    binomial_horizontal<R>(buf.v[y & 1], w, out.row(y));
    after_row(y);
  }
}

// Stage 5, vertical pass (Sobel is separable): vs = up + 2·mid + down (0..1020) and
// vd = down − up (−255..255), so Gx = vs[x+1] − vs[x−1] and Gy = vd[x−1] + 2·vd[x] + vd[x+1].
// Both rows are padded by one element as `border` says.
inline void sobel_vertical(const std::uint8_t* up, const std::uint8_t* mid,
                           const std::uint8_t* down, int w, Border border, std::uint16_t* vs,
                           std::int16_t* vd) {
  const hn::ScalableTag<std::uint16_t> d16;
  const hn::RebindToSigned<decltype(d16)> di16;
  const hn::Rebind<std::uint8_t, decltype(d16)> d8;
  const int n = static_cast<int>(hn::Lanes(d16));
  for_each_vector(
      w, n,
      [&](int x) {
        const auto a = hn::PromoteTo(d16, hn::LoadU(d8, up + x));
        const auto b = hn::PromoteTo(d16, hn::LoadU(d8, mid + x));
        const auto c = hn::PromoteTo(d16, hn::LoadU(d8, down + x));
        hn::StoreU(hn::Add(hn::Add(a, c), hn::Add(b, b)), d16, vs + x);
        hn::StoreU(hn::BitCast(di16, hn::Sub(c, a)), di16, vd + x);
      },
      [&](int x) {
        vs[x] = static_cast<std::uint16_t>(up[x] + 2 * mid[x] + down[x]);
        vd[x] = static_cast<std::int16_t>(down[x] - up[x]);
      });
  pad_row(vs, w, 1, border, static_cast<std::uint16_t>(up[0] + 2 * mid[0] + down[0]),
          static_cast<std::uint16_t>(up[w - 1] + 2 * mid[w - 1] + down[w - 1]));
  pad_row(vd, w, 1, border, static_cast<std::int16_t>(down[0] - up[0]),
          static_cast<std::int16_t>(down[w - 1] - up[w - 1]));
}

}  // namespace trackgrasp::pipe_emu::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // include guard toggle

// The fused schedule: stages 1–2 (ingest) and 4–11 (measure) in row-tiled Highway passes.
// What is computed, and why it equals the stage-by-stage reference, is in backend_fused.hpp;
// the threshold folding is derived at s_pixel below.
#include "backend_fused.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "backend_fused.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "simd_rows-inl.h"

HWY_BEFORE_NAMESPACE();
namespace trackgrasp::pipe_emu::HWY_NAMESPACE {
namespace {

using fused::BandBuffers;
using fused::IngestJob;
using fused::MeasureJob;
using std::int16_t;
using std::uint16_t;
using std::uint32_t;
using std::uint64_t;
using std::uint8_t;

// Threshold folding (stages 7–8), for 1 ≤ T ≤ 255 and D ≥ 1, with q = ⌊(2K·It + D) / (2D)⌋:
//   V = min(255, q) ≥ T  ⟺  q ≥ T                 (T ≤ 255: q ≥ 255 gives V = 255 ≥ T)
//                        ⟺  2K·It + D ≥ 2D·T      (⌊n/m⌋ ≥ T ⟺ n ≥ T·m for m > 0)
//                        ⟺  K·It ≥ T·D − D/2  ⟺  K·It ≥ T·D − ⌊D/2⌋   (K·It is an integer)
// and D = 0 gives V = 0 < T. Both sides are ≤ 255·255 = 65025, so they fit u16. The vectors
// compare K·It > T·D − (⌊D/2⌋ + 1) instead, where ⌊D/2⌋ + 1 = AverageRound(D, 1): for D ≥ 1 the
// right side is ≥ D − D/2 − 1 ≥ 0, and for D = 0 it wraps to 65535, which K·It never exceeds —
// the D = 0 case without a second compare. The smallest right side over D ≥ 1 is T (D = 1), so
// no pixel with It < ⌈T/K⌉ can be set: rows and vectors where It stays below that are skipped.
// This per-pixel form is the reference formula itself, used for tails.
inline bool s_pixel(const MeasureJob& j, const uint16_t* vs, const int16_t* vd, const uint8_t* a,
                    const uint8_t* b, int x) {
  const int gx = vs[x + 1] - vs[x - 1];
  const int gy = vd[x - 1] + 2 * vd[x] + vd[x + 1];
  const int ax = std::min(255, std::abs(gx) >> j.shift);
  const int ay = std::min(255, std::abs(gy) >> j.shift);
  const int d = std::min(255, ax + ay);
  const int it = std::abs(a[x] - b[x]);
  return it >= j.it_min && normal_flow_value(j.gain, it, d) >= j.threshold;
}

// S for the pixels [x, x + Lanes(du)) into bits (x a multiple of 8, so whole bytes); returns
// whether the vector was skipped (no It reaches it_min). The constants come by value: the byte
// stores into `bits` may alias anything a reference points to, which would make the compiler
// reload (and recompute) them per vector.
//  - kSkip: test first whether any It reaches it_min and skip the Sobel if none does. Where
//    nearly every vector has one (sensor noise), the test is pure cost: dense rows run without.
//  - floor_check: keep the conjunct It ≥ it_min. It is implied by the multiply-compare when
//    it_min = ⌈T/K⌉ (see above), so it only matters when it_floor is larger.
// The compare is written as its complement, clear ⟺ K·It ≤ rhs ⟺ K·It ∸ rhs = 0 (one
// saturating subtract and one compare, where an unsigned greater-than costs two sign flips more).
template <int kShift, bool kSkip, class D>
HWY_INLINE bool s_vector(D du, int it_min, int gain, int threshold, bool floor_check,
                         const uint16_t* vs, const int16_t* vd, const uint8_t* it_row, int x,
                         uint8_t* bits) {
  const hn::RebindToSigned<D> di;
  const hn::Rebind<uint8_t, D> d8;
  const auto it = hn::PromoteTo(du, hn::LoadU(d8, it_row + x));
  // It ≤ 255, so the signed compare is exact (an unsigned one costs two sign flips on x86).
  const auto it_ok = hn::RebindMask(
      du, hn::Gt(hn::BitCast(di, it), hn::Set(di, static_cast<int16_t>(it_min - 1))));
  if constexpr (kSkip) {
    // Nothing below ⌈T/K⌉ can be set.
    constexpr std::size_t kBytes = hn::MaxLanes(D()) / 8;
    if (hn::AllFalse(du, it_ok)) {
      std::memset(bits + x / 8, 0, kBytes);
      return true;
    }
  }
  const auto gx = hn::Sub(hn::BitCast(di, hn::LoadU(du, vs + x + 1)),
                          hn::BitCast(di, hn::LoadU(du, vs + x - 1)));
  const auto c = hn::LoadU(di, vd + x);
  const auto gy =
      hn::Add(hn::Add(hn::LoadU(di, vd + x - 1), hn::LoadU(di, vd + x + 1)), hn::Add(c, c));
  // |G| ≤ 1020: after >> 2 or more it is ≤ 255 and needs no clamp.
  auto ax = hn::ShiftRight<kShift>(hn::BitCast(du, hn::Abs(gx)));
  auto ay = hn::ShiftRight<kShift>(hn::BitCast(du, hn::Abs(gy)));
  if constexpr (kShift < 2) {
    const auto c255 = hn::Set(du, 255);
    ax = hn::Min(ax, c255);
    ay = hn::Min(ay, c255);
  }
  // D = min(255, ax + ay) in one op: ax, ay ≤ 255 have a zero high byte, so a u8 saturating
  // add of their bytes adds the low bytes clamped at 255 and leaves the high bytes 0 + 0 = 0.
  const hn::Repartition<uint8_t, D> dbytes;
  const auto dd =
      hn::BitCast(du, hn::SaturatedAdd(hn::BitCast(dbytes, ax), hn::BitCast(dbytes, ay)));
  const auto lhs = hn::Mul(it, hn::Set(du, static_cast<uint16_t>(gain)));
  const auto rhs = hn::Sub(hn::Mul(dd, hn::Set(du, static_cast<uint16_t>(threshold))),
                           hn::AverageRound(dd, hn::Set(du, 1)));
  const auto clear = hn::Eq(hn::SaturatedSub(lhs, rhs), hn::Zero(du));
  // It ≥ it_min: redundant for it_min = ⌈T/K⌉, the LUT's noise floor when it_floor is larger.
  const auto set = floor_check ? hn::AndNot(clear, it_ok) : hn::Not(clear);
  hn::StoreMaskBits(du, set, bits + x / 8);
  return false;
}

// Stage 4 for row y into `it_out` (u8 lanes), and a cheap first look: does It reach ⌈T/K⌉
// anywhere? The S pass then widens It from there instead of differencing the frames again.
bool temporal_row(const MeasureJob& j, int y, uint8_t* it_out) {
  const int w = j.width;
  const uint8_t* a = j.a.row(y);
  const uint8_t* b = j.b.row(y);
  const int it_min = j.it_min;
  const hn::ScalableTag<uint8_t> d8;
  const int n8 = static_cast<int>(hn::Lanes(d8));
  auto most = hn::Zero(d8);
  int most1 = 0;
  for_each_vector(
      w, n8,
      [&](int x) {
        const auto va = hn::LoadU(d8, a + x);
        const auto vb = hn::LoadU(d8, b + x);
        const auto it = hn::Or(hn::SaturatedSub(va, vb), hn::SaturatedSub(vb, va));
        hn::StoreU(it, d8, it_out + x);
        most = hn::Max(most, it);
      },
      [&](int x) {
        it_out[x] = static_cast<uint8_t>(std::abs(a[x] - b[x]));
        most1 = std::max(most1, int{it_out[x]});
      });
  return most1 >= it_min ||
         !hn::AllFalse(d8, hn::Gt(most, hn::Set(d8, static_cast<uint8_t>(it_min - 1))));
}

// Stage 5's vertical pass for row y into the buffers of y's parity.
void sobel_vertical_row(const MeasureJob& j, BandBuffers& buf, int y) {
  sobel_vertical(border_row(j.i1, y - 1, j.border, buf.zero_row), j.i1.row(y),
                 border_row(j.i1, y + 1, j.border, buf.zero_row), j.width, j.border,
                 buf.sobel_vs[y & 1], buf.sobel_vd[y & 1]);
}

// S row y for 1 ≤ T ≤ 255 into `bits` (all of words [0, buf.words) written), from the
// vertical sums of y (sobel_vertical_row). Whether any bit ended up set is not tracked: a test per
// vector costs more than emit_row's skipping of zero words. Returns how many vectors were
// skipped (always 0 without kSkip).
template <int kShift, bool kSkip>
int s_row(const MeasureJob& j, const BandBuffers& buf, int y, uint64_t* bits) {
  const int w = j.width;
  const uint8_t* a = j.a.row(y);
  const uint8_t* b = j.b.row(y);
  const uint16_t* vs = buf.sobel_vs[y & 1];
  const int16_t* vd = buf.sobel_vd[y & 1];
  int x = 0;
  int skipped = 0;
#if HWY_TARGET != HWY_SCALAR  // one-lane vectors cannot pack whole bytes of bits
  const int gain = j.gain;
  const int t = j.threshold;
  const int it_min = j.it_min;
  const bool floor_check = j.floor_check;
  const uint8_t* it_row = buf.it_row[y & 1];
  uint8_t* bytes = reinterpret_cast<uint8_t*>(bits);
  const hn::ScalableTag<uint16_t> du;
  const int n = static_cast<int>(hn::Lanes(du));
#pragma GCC unroll 4
  for (; x + n <= w; x += n)
    skipped += s_vector<kShift, kSkip>(du, it_min, gain, t, floor_check, vs, vd, it_row, x, bytes);
  if (n > 8) {  // a narrower vector for what is left, then single pixels
    const hn::CappedTag<uint16_t, 8> du8;
    for (; x + 8 <= w; x += 8)
      s_vector<kShift, kSkip>(du8, it_min, gain, t, floor_check, vs, vd, it_row, x, bytes);
  }
#endif
  // The vectors wrote whole bytes up to x (a multiple of 8); the rest, up to the end of the
  // last word, is cleared and then set pixel by pixel.
  const int written = x / 8;
  std::memset(reinterpret_cast<uint8_t*>(bits) + written, 0,
              static_cast<std::size_t>(8 * buf.words - written));
  for (; x < w; ++x)
    if (s_pixel(j, vs, vd, a, b, x)) bits[x >> 6] |= uint64_t{1} << (x & 63);
  return skipped;
}

// Every pixel of [0, w) set (T ≤ 0: V ≥ T always).
void s_row_all(int w, int words, uint64_t* bits) {
  std::fill_n(bits, words, ~uint64_t{0});
  if (w % 64 != 0) bits[words - 1] = (uint64_t{1} << (w % 64)) - 1;
}

// Adds one to the counter of every pixel whose bit is set in `m` (64 pixels from col8).
HWY_INLINE void count_columns(uint64_t m, uint8_t* col8) {
#if HWY_TARGET == HWY_SCALAR
  for (; m != 0; m &= m - 1) ++col8[hwy::Num0BitsBelowLS1Bit_Nonzero64(m)];
#else
  const hn::ScalableTag<uint8_t> d8;
  const int n8 = static_cast<int>(hn::Lanes(d8));
  uint8_t bytes[8];
  std::memcpy(bytes, &m, sizeof(m));  // little-endian: bit i of byte k is pixel 8k + i
  for (int i = 0; i < 64; i += n8) {
    const auto set = hn::LoadMaskBits(d8, bytes + i / 8);
    // A set lane is 0xFF = −1: subtracting it adds one.
    hn::StoreU(hn::Sub(hn::LoadU(d8, col8 + i), hn::VecFromMask(d8, set)), d8, col8 + i);
  }
#endif
}

// Stage 9 + counts for one row: M = S(mid) ∧ (some 8-neighbour in up / mid / down set).
// Each row has a zero word at index −1 and `words`, so the shifts across words need no cases.
// `keep` (nullptr: none) is the row of stage 10's mask input: a set bit of M over a 0 byte is
// cleared. Only set bits are visited (M is sparse), so the mask costs little.
uint32_t emit_row(const uint64_t* up, const uint64_t* mid, const uint64_t* dn, int words,
                  uint8_t* col8, const uint8_t* keep) {
  uint32_t count = 0;
  for (int k = 0; k < words; ++k) {
    if (mid[k] == 0) continue;
    const uint64_t vert = up[k] | dn[k];
    const uint64_t here = vert | mid[k];
    const uint64_t left = up[k - 1] | mid[k - 1] | dn[k - 1];
    const uint64_t right = up[k + 1] | mid[k + 1] | dn[k + 1];
    // Bit i of (here << 1) is pixel i − 1 of this word; bit 0 takes bit 63 of the word before.
    const uint64_t nb = vert | (here << 1) | (left >> 63) | (here >> 1) | (right << 63);
    uint64_t m = mid[k] & nb;
    if (m != 0 && keep != nullptr) {
      for (uint64_t bits = m; bits != 0; bits &= bits - 1) {
        const int i = static_cast<int>(hwy::Num0BitsBelowLS1Bit_Nonzero64(bits));
        if (keep[64 * k + i] == 0) m &= ~(uint64_t{1} << i);
      }
    }
    if (m == 0) continue;
    count += static_cast<uint32_t>(hwy::PopCount(m));
    count_columns(m, col8 + 64 * k);
  }
  return count;
}

void flush_columns(BandBuffers& buf) {
  const hn::ScalableTag<uint32_t> d32;
  const hn::Rebind<uint8_t, decltype(d32)> d8;
  const int n = static_cast<int>(hn::Lanes(d32));
  const int cols = 64 * buf.words;  // both buffers hold this many
  for (int x = 0; x < cols; x += n)
    hn::StoreU(
        hn::Add(hn::LoadU(d32, buf.col32 + x), hn::PromoteTo(d32, hn::LoadU(d8, buf.col8 + x))),
        d32, buf.col32 + x);
  std::fill_n(buf.col8, cols, uint8_t{0});
}

// A row is dense when its per-vector skip test skipped fewer than 1 in kDenseSkipFraction
// vectors; the test is then left out until the next sampled row, kDenseSampleRows later.
// Either way the S bits are the same: the test only avoids computing bits that come out 0.
constexpr int kDenseSkipFraction = 8;
constexpr int kDenseSampleRows = 8;

// Rows [y0, y1) of stages 4–11. S rows y0 − 1 .. y1 are computed (the halo rows by both
// neighbouring bands). Two pipelining rules keep every load away from stores still in flight
// (a load that straddles earlier, narrower stores cannot be store-forwarded and stalls):
//  - the Sobel vertical pass of row r + 1 runs before the horizontal pass of row r
//    (alternating buffers), whenever r + 1 may move;
//  - M(m) is formed one row late, after S(m + 2), from a ring of four S rows.
template <int kShift>
void measure_rows(const MeasureJob& j, BandBuffers& buf, int y0, int y1) {
  const int h = j.height;
  const int words = buf.words;
  std::fill_n(buf.col8, 64 * words, uint8_t{0});
  std::fill_n(buf.col32, 64 * words, uint32_t{0});
  const uint64_t* ring[4] = {buf.zero_bits, buf.zero_bits, buf.zero_bits, buf.zero_bits};
  int since_flush = 0;
  const auto emit = [&](int m, const uint64_t* up, const uint64_t* mid, const uint64_t* dn) {
    uint32_t count = 0;
    if (mid != buf.zero_bits) {
      count =
          emit_row(up, mid, dn, words, buf.col8, j.keep.data != nullptr ? j.keep.row(m) : nullptr);
      if (++since_flush == 255) {  // u8 column counters hold 255 rows
        flush_columns(buf);
        since_flush = 0;
      }
    }
    j.row_counts[m] = count;
  };
  int vertical_done = -2;  // the last row whose Sobel vertical pass is in its buffers
  int lookahead_row = -2;  // the row whose temporal_row answer is in lookahead_moves
  bool lookahead_moves = false;
  const bool formula = j.threshold >= 1 && j.threshold <= 255;
  const int vectors_per_row = j.width / static_cast<int>(hn::Lanes(hn::ScalableTag<uint16_t>()));
  bool dense = false;  // the last sampled row skipped fewer than 1 / kDenseSkipFraction vectors
  for (int r = y0 - 1; r <= y1; ++r) {
    const int slot = (r - y0 + 1) & 3;
    uint64_t* bits = buf.s_rows[slot];
    bool any = false;
    if (r >= 0 && r < h) {
      if (j.threshold <= 0) {
        s_row_all(j.width, words, bits);
        any = true;
      } else if (formula &&
                 (lookahead_row == r ? lookahead_moves : temporal_row(j, r, buf.it_row[r & 1]))) {
        if (vertical_done != r) sobel_vertical_row(j, buf, r);
        if (r + 1 <= y1 && r + 1 < h) {
          lookahead_row = r + 1;
          lookahead_moves = temporal_row(j, r + 1, buf.it_row[(r + 1) & 1]);
          if (lookahead_moves) {
            sobel_vertical_row(j, buf, r + 1);
            vertical_done = r + 1;
          }
        }
        // Dense rows (sensor noise: almost every vector has an It ≥ it_min) drop the
        // per-vector skip test; every kDenseSampleRows-th row runs with it to re-decide.
        if (dense && (r - y0) % kDenseSampleRows != 0) {
          s_row<kShift, false>(j, buf, r, bits);
        } else {
          dense = kDenseSkipFraction * s_row<kShift, true>(j, buf, r, bits) < vectors_per_row;
        }
        any = true;
      }
    }
    ring[slot] = any ? bits : buf.zero_bits;
    // ring[slot] = S(r), ring[slot − 1] = S(r − 1), ...: M(r − 2) from S(r − 3 .. r − 1).
    if (r - 2 >= y0) emit(r - 2, ring[(slot + 1) & 3], ring[(slot + 2) & 3], ring[(slot + 3) & 3]);
  }
  // The band's last row, from S(y1 − 2 .. y1).
  const int last = (y1 - y0 + 1) & 3;
  emit(y1 - 1, ring[(last + 2) & 3], ring[(last + 3) & 3], ring[last]);
  if (since_flush > 0) flush_columns(buf);
}

}  // namespace

void fused_measure_band(const MeasureJob& j, BandBuffers& buf, int y0, int y1) {
  switch (j.shift) {  // a compile-time shift: one instruction, and no clamp for shift ≥ 2
    case 0:
      return measure_rows<0>(j, buf, y0, y1);
    case 1:
      return measure_rows<1>(j, buf, y0, y1);
    case 2:
      return measure_rows<2>(j, buf, y0, y1);
    case 3:
      return measure_rows<3>(j, buf, y0, y1);
    case 4:
      return measure_rows<4>(j, buf, y0, y1);
    case 5:
      return measure_rows<5>(j, buf, y0, y1);
    case 6:
      return measure_rows<6>(j, buf, y0, y1);
    case 7:
      return measure_rows<7>(j, buf, y0, y1);
    default:
      return measure_rows<8>(j, buf, y0, y1);
  }
}

void fused_ingest_band(const IngestJob& j, BandBuffers& buf, int y0, int y1) {
  // Stage 1 right after stage 2 has read the row: it is still in L1. (Streaming stores for
  // this copy, which measure never reads, measured no better.)
  const auto digitize = [&](int y) {
    copy_row(j.captured.row(y), j.captured.width, j.digitized.row(y));
  };
  const SmoothBuffers sb{{buf.smooth_v[0], buf.smooth_v[1]}, buf.zero_row};
  if (j.kernel == SmoothKernel::kBinomial5x5) {
    smooth_rows<2>(j.captured, y0, y1, j.border, sb, j.smoothed, digitize);
  } else {
    smooth_rows<1>(j.captured, y0, y1, j.border, sb, j.smoothed, digitize);
  }
}

}  // namespace trackgrasp::pipe_emu::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace trackgrasp::pipe_emu {

HWY_EXPORT(fused_measure_band);
HWY_EXPORT(fused_ingest_band);

namespace fused {

namespace {
int round_up(int v, int m) { return (v + m - 1) / m * m; }
}  // namespace

BandBuffers::BandBuffers(int w) : width(w), words((w + 63) / 64) {
  // Planes, not vectors: rows start on 64-byte boundaries, so the aligned vector accesses at x
  // (multiples of the lane count) never split across cache lines.
  const int cols = 64 * words;  // counters cover whole words: count_columns writes 64 at a time
  rows16_.reset(round_up(w, 64) + 2 * kPad, 6);
  for (int k = 0; k < 2; ++k) {
    smooth_v[k] = rows16_.row(k) + kPad;
    sobel_vs[k] = rows16_.row(2 + k) + kPad;
    sobel_vd[k] = reinterpret_cast<std::int16_t*>(rows16_.row(4 + k) + kPad);
  }
  bits_.reset(words + 2, 5);
  for (int k = 0; k < 4; ++k) s_rows[k] = bits_.row(k) + 1;
  zero_bits = bits_.row(4) + 1;
  bytes_.reset(std::max(round_up(w, 64), cols) + kPad, 4);
  zero_row = bytes_.row(0);
  col8 = bytes_.row(1);
  it_row[0] = bytes_.row(2);
  it_row[1] = bytes_.row(3);
  col32_.reset(cols + kPad, 1);
  col32 = col32_.row(0);
}

void ingest_band(const IngestJob& job, BandBuffers& buf, int y0, int y1) {
  HWY_DYNAMIC_DISPATCH(fused_ingest_band)(job, buf, y0, y1);
}
void measure_band(const MeasureJob& job, BandBuffers& buf, int y0, int y1) {
  HWY_DYNAMIC_DISPATCH(fused_measure_band)(job, buf, y0, y1);
}

}  // namespace fused

namespace {
// A band must have enough work to outweigh a task hand-off and its two recomputed halo rows.
// Measured on the 2-core AVX-512 machine, two cameras per cycle, 2 row threads against 1:
// 256² (two bands of 32K pixels) random frames 49 → 34 µs, the sparse synthetic scene 23 →
// 22 µs (a wash: its measure is mostly per-row overhead); 512² scene 95 → 55 µs; 2048² scene
// 2.1 → 1.1 ms. Smaller bands were not measured to pay.
constexpr long kMinPixelsPerBand = 32 * 1024;
}  // namespace

FusedBackend::FusedBackend(const PipeParams& params, int width, int height, int row_threads)
    : params_(params),
      width_(width),
      height_(height),
      row_counts_(static_cast<std::size_t>(height), 0u),
      kernels_(KernelSet::simd_set()),
      lut_(params.lut_gain, params.it_floor),
      scratch_(width) {
  const long pixels = static_cast<long>(width) * height;
  int bands = 1;
  if (row_threads > 1)
    bands = static_cast<int>(std::min<long>(row_threads, pixels / kMinPixelsPerBand));
  bands = std::clamp(bands, 1, std::max(1, height / 8));
  for (int k = 0; k <= bands; ++k)
    band_rows_.push_back(static_cast<int>(static_cast<long>(height) * k / bands));
  buffers_.reserve(static_cast<std::size_t>(bands));
  for (int k = 0; k < bands; ++k) buffers_.emplace_back(width);
}

template <class Fn>
void FusedBackend::for_each_band(const Fn& fn) {
  const int n = bands();
  if (n == 1) {
    fn(0);
    return;
  }
  tbb::parallel_for(
      tbb::blocked_range<int>(0, n, 1),
      [&](const tbb::blocked_range<int>& r) {
        for (int k = r.begin(); k != r.end(); ++k) fn(k);
      },
      tbb::simple_partitioner());
}

void FusedBackend::ingest(core::ConstImageView<std::uint8_t> captured,
                          core::ImageView<std::uint8_t> digitized,
                          core::ImageView<std::uint8_t> smoothed) {
  const fused::IngestJob job{captured, digitized, smoothed, params_.smooth_kernel, params_.border};
  for_each_band([&](int k) {
    fused::ingest_band(job, buffers_[static_cast<std::size_t>(k)], band_rows_[k],
                       band_rows_[k + 1]);
  });
}

void FusedBackend::measure(const FrameSet& frames, Histograms& out) {
  fused::MeasureJob job;
  job.a = temporal_minuend(frames, params_.temporal_pair);
  job.b = temporal_subtrahend(frames, params_.temporal_pair);
  job.i1 = frames.i1;
  job.width = width_;
  job.height = height_;
  job.border = params_.border;
  job.shift = params_.gradient_shift;
  job.gain = params_.lut_gain;
  job.threshold = params_.threshold;
  // max(⌈T/K⌉, it_floor), used for 1 ≤ T ≤ 255: no pixel with a smaller It can be set.
  job.it_min = std::max((job.threshold + job.gain - 1) / job.gain, params_.it_floor);
  // The conjunct It ≥ it_min matters only when the floor is above ⌈T/K⌉.
  job.floor_check = job.it_min > (job.threshold + job.gain - 1) / job.gain;
  job.row_counts = row_counts_.data();
  job.keep = frames.keep;
  for_each_band([&](int k) {
    fused::measure_band(job, buffers_[static_cast<std::size_t>(k)], band_rows_[k],
                        band_rows_[k + 1]);
  });

  // Stages 10–11 from the counts (backend_fused.hpp, step 3). Ramp values as the ramp-AND
  // images store them: 8 bits for pipe1993, 16 for wide.
  const std::uint32_t ramp_mask = params_.profile == Profile::kPipe1993 ? 0xFFu : 0xFFFFu;
  const auto fill = [&](std::vector<std::uint32_t>& bins, int n, const auto& count_at) {
    std::fill(bins.begin(), bins.end(), 0u);
    std::uint64_t nonzero = 0;  // set pixels whose ramp value is not 0
    for (int i = 0; i < n; ++i) {
      const std::uint32_t v = static_cast<std::uint32_t>(i) & ramp_mask;
      if (v == 0) continue;
      const std::uint32_t c = count_at(i);
      nonzero += c;
      if (v < bins.size()) bins[v] += c;
    }
    const std::uint64_t all =
        static_cast<std::uint64_t>(width_) * static_cast<std::uint64_t>(height_);
    if (!bins.empty()) bins[0] += static_cast<std::uint32_t>(all - nonzero);
    const int bits = params_.bin_bits();
    if (bits < 32)
      for (auto& b : bins) b &= (1u << bits) - 1u;
  };
  fill(out.x, width_, [&](int x) {
    std::uint32_t c = 0;
    for (const auto& b : buffers_) c += b.col32[x];
    return c;
  });
  fill(out.y, height_, [&](int y) { return row_counts_[static_cast<std::size_t>(y)]; });
}

void FusedBackend::measure_stages(const FrameSet& f, StageImages& s) {
  // Dumps need every stage's image: the stage-by-stage order with the simd kernels.
  run_stages(kernels_, params_, lut_, scratch_, f, s);
}

}  // namespace trackgrasp::pipe_emu
#endif  // HWY_ONCE

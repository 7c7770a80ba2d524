// Highway kernels for every PIPE stage (kernels.hpp, namespace simd), compiled once per target
// by hwy/foreach_target.h and chosen at run time by HWY_DYNAMIC_DISPATCH.
//
// Each kernel computes exactly the scalar reference's formula (kernels_scalar.cpp); the only
// freedom taken is *how*: separable passes through padded KernelScratch rows, and stage 7
// computed arithmetically instead of looked up (proof at simd_lut). Rows of caller views are
// read and written only inside [0, width): the last vector of a row is moved back to end at the
// row's end (for_each_vector), and rows narrower than one vector run the scalar formula.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "trackgrasp/pipe_emu/kernels.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "simd_rows-inl.h"

HWY_BEFORE_NAMESPACE();
namespace trackgrasp::pipe_emu::HWY_NAMESPACE {
namespace {

using std::int16_t;
using std::int32_t;
using std::uint16_t;
using std::uint32_t;
using std::uint8_t;

std::uint8_t* scratch_u8(KernelScratch& s, int k) {
  return reinterpret_cast<uint8_t*>(s.row_i16(k));
}

}  // namespace

std::int64_t simd_target_bit() { return HWY_TARGET; }

void simd_digitize(ConstImageView<uint8_t> in, ImageView<uint8_t> out) {
  for (int y = 0; y < in.height; ++y) copy_row(in.row(y), in.width, out.row(y));
}

void simd_smooth(ConstImageView<uint8_t> in, ImageView<uint8_t> out, SmoothKernel kernel,
                 Border border, KernelScratch& scratch) {
  uint8_t* zero = scratch_u8(scratch, KernelScratch::kRows - 1);
  if (border == Border::kZero) std::fill_n(zero, in.width, uint8_t{0});
  const SmoothBuffers buf{{scratch.row_u16(0), scratch.row_u16(1)}, zero};
  const auto nothing = [](int) {};
  if (kernel == SmoothKernel::kBinomial5x5) {
    smooth_rows<2>(in, 0, in.height, border, buf, out, nothing);
  } else {
    smooth_rows<1>(in, 0, in.height, border, buf, out, nothing);
  }
}

void simd_temporal(ConstImageView<uint8_t> a, ConstImageView<uint8_t> b, ImageView<uint8_t> out) {
  const hn::ScalableTag<uint8_t> d;
  const int n = static_cast<int>(hn::Lanes(d));
  for (int y = 0; y < a.height; ++y) {
    const uint8_t* pa = a.row(y);
    const uint8_t* pb = b.row(y);
    uint8_t* po = out.row(y);
    for_each_vector(
        a.width, n,
        [&](int x) {
          const auto va = hn::LoadU(d, pa + x);
          const auto vb = hn::LoadU(d, pb + x);
          // |a − b| for unsigned lanes: one of the two saturating differences is 0.
          hn::StoreU(hn::Or(hn::SaturatedSub(va, vb), hn::SaturatedSub(vb, va)), d, po + x);
        },
        [&](int x) { po[x] = static_cast<uint8_t>(std::abs(pa[x] - pb[x])); });
  }
}

void simd_gradients(ConstImageView<uint8_t> in, ImageView<int16_t> ix, ImageView<int16_t> iy,
                    int shift, Border border, KernelScratch& scratch) {
  const int w = in.width;
  const hn::ScalableTag<int16_t> di;
  const int n = static_cast<int>(hn::Lanes(di));
  // Two pairs of vertical-pass rows, by row parity: the vertical pass of row y + 1 runs before
  // the horizontal pass of row y, which so never loads what was just stored (smooth_rows).
  uint16_t* const vs[2] = {scratch.row_u16(0), scratch.row_u16(1)};
  int16_t* const vd[2] = {scratch.row_i16(2), scratch.row_i16(3)};
  uint8_t* zero = scratch_u8(scratch, KernelScratch::kRows - 1);
  if (border == Border::kZero) std::fill_n(zero, w, uint8_t{0});
  const auto c255 = hn::Set(di, 255);
  // sign(G)·min(255, |G| >> shift); |G| ≤ 1020, so Abs and the arithmetic shift are exact.
  const auto reduce = [&](hn::Vec<decltype(di)> g) {
    const auto mag = hn::Min(hn::ShiftRightSame(hn::Abs(g), shift), c255);
    return hn::IfNegativeThenElse(g, hn::Neg(mag), mag);
  };
  const auto reduce1 = [shift](int g) {
    const int mag = std::min(255, std::abs(g) >> shift);
    return static_cast<int16_t>(g < 0 ? -mag : mag);
  };
  const auto vertical = [&](int y) {
    sobel_vertical(border_row(in, y - 1, border, zero), in.row(y),
                   border_row(in, y + 1, border, zero), w, border, vs[y & 1], vd[y & 1]);
  };
  vertical(0);
  for (int y = 0; y < in.height; ++y) {
    if (y + 1 < in.height) vertical(y + 1);
    const int16_t* vsi = reinterpret_cast<const int16_t*>(vs[y & 1]);  // 0..1020: same bits
    const int16_t* vdi = vd[y & 1];
    int16_t* ox = ix.row(y);
    int16_t* oy = iy.row(y);
    for_each_vector(
        w, n,
        [&](int x) {
          const auto gx = hn::Sub(hn::LoadU(di, vsi + x + 1), hn::LoadU(di, vsi + x - 1));
          const auto c = hn::LoadU(di, vdi + x);
          const auto gy = hn::Add(hn::Add(hn::LoadU(di, vdi + x - 1), hn::LoadU(di, vdi + x + 1)),
                                  hn::Add(c, c));
          hn::StoreU(reduce(gx), di, ox + x);
          hn::StoreU(reduce(gy), di, oy + x);
        },
        [&](int x) {
          ox[x] = reduce1(vsi[x + 1] - vsi[x - 1]);
          oy[x] = reduce1(vdi[x - 1] + 2 * vdi[x] + vdi[x + 1]);
        });
  }
}

void simd_denominator(ConstImageView<int16_t> ix, ConstImageView<int16_t> iy,
                      ImageView<uint8_t> d) {
  const hn::ScalableTag<int16_t> di;
  const hn::RebindToUnsigned<decltype(di)> du;
  const hn::Rebind<uint8_t, decltype(di)> d8;
  const int n = static_cast<int>(hn::Lanes(di));
  const auto c255 = hn::Set(du, 255);
  // Any i16 input: Abs(−32768) keeps the bits 0x8000, which read as u16 are exactly 32768, so
  // BitCast(u16, Abs(v)) is |v| for every v. Each term is capped at 255 before the sum, which
  // leaves min(255, |a| + |b|) unchanged and keeps the sum ≤ 510.
  const auto mag = [&](hn::Vec<decltype(di)> v) {
    return hn::Min(hn::BitCast(du, hn::Abs(v)), c255);
  };
  for (int y = 0; y < ix.height; ++y) {
    const int16_t* px = ix.row(y);
    const int16_t* py = iy.row(y);
    uint8_t* po = d.row(y);
    for_each_vector(
        ix.width, n,
        [&](int x) {
          const auto sum =
              hn::Min(hn::Add(mag(hn::LoadU(di, px + x)), mag(hn::LoadU(di, py + x))), c255);
          hn::StoreU(hn::DemoteTo(d8, hn::BitCast(di, sum)), d8, po + x);
        },
        [&](int x) {
          po[x] = static_cast<uint8_t>(std::min(255, std::abs(int{px[x]}) + std::abs(int{py[x]})));
        });
  }
}

// Stage 7 without the table: V = D == 0 ? 0 : min(255, ⌊(2K·It + D) / (2D)⌋).
// Exactness of the f32 division: the numerator n = 2K·It + D ≤ 2·255·255 + 255 = 130305 and the
// denominator m = 2D ≤ 510 are integers below 2^24, so both convert to f32 exactly and the
// quotient q = fl(n / m) is n/m correctly rounded. If m divides n, n/m is an integer < 2^24 and
// q is exact. Otherwise n/m = k − r/m for an integer k = ⌈n/m⌉ and 1 ≤ r < m, so n/m lies at
// least 1/m ≥ 1/510 below k; rounding moves it by at most half an ulp ≤ k·2^−24 ≤ 130306·2^−24
// < 0.0078 < 1/510. So q < k, q ≥ k − 1 and truncation gives ⌊n/m⌋ — for every It, D.
// The table is built from the same formula (NormalFlowLut, normal_flow_value); the tests
// compare this against the table at all 65536 addresses.
void simd_lut(ConstImageView<uint8_t> it, ConstImageView<uint8_t> d, const NormalFlowLut& table,
              ImageView<uint8_t> v) {
  const hn::ScalableTag<int32_t> di;
  const hn::RebindToFloat<decltype(di)> df;
  const hn::Rebind<uint8_t, decltype(di)> d8;
  const int n = static_cast<int>(hn::Lanes(di));
  const auto k2 = hn::Set(di, 2 * table.gain());
  const auto one = hn::Set(di, 1);
  const auto c255 = hn::Set(di, 255);
  const auto zero = hn::Zero(di);
  for (int y = 0; y < it.height; ++y) {
    const uint8_t* pi = it.row(y);
    const uint8_t* pd = d.row(y);
    uint8_t* po = v.row(y);
    for_each_vector(
        it.width, n,
        [&](int x) {
          const auto a = hn::PromoteTo(di, hn::LoadU(d8, pi + x));
          const auto dd = hn::PromoteTo(di, hn::LoadU(d8, pd + x));
          const auto num = hn::Add(hn::Mul(a, k2), dd);
          const auto den = hn::Max(hn::Add(dd, dd), one);  // D = 0 is zeroed below
          const auto q = hn::ConvertTo(di, hn::Div(hn::ConvertTo(df, num), hn::ConvertTo(df, den)));
          const auto out = hn::IfThenZeroElse(hn::Eq(dd, zero), hn::Min(q, c255));
          hn::StoreU(hn::DemoteTo(d8, out), d8, po + x);
        },
        [&](int x) { po[x] = table(pi[x], pd[x]); });
  }
}

void simd_threshold(ConstImageView<uint8_t> v, int t, ImageView<uint8_t> m) {
  const hn::ScalableTag<uint8_t> d;
  const int n = static_cast<int>(hn::Lanes(d));
  // V ≥ T for T in 1..255 ⟺ T ⊖ V = 0 (saturating subtraction); T ≤ 0 and T ≥ 256 are
  // constant images.
  const int tc = std::clamp(t, 0, 256);
  const auto tv = hn::Set(d, static_cast<uint8_t>(std::min(tc, 255)));
  const auto all = hn::Set(d, uint8_t{255});
  const auto zero = hn::Zero(d);
  for (int y = 0; y < v.height; ++y) {
    const uint8_t* pv = v.row(y);
    uint8_t* pm = m.row(y);
    for_each_vector(
        v.width, n,
        [&](int x) {
          if (tc == 0) {
            hn::StoreU(all, d, pm + x);
          } else if (tc == 256) {
            hn::StoreU(zero, d, pm + x);
          } else {
            const auto set = hn::Eq(hn::SaturatedSub(tv, hn::LoadU(d, pv + x)), zero);
            hn::StoreU(hn::VecFromMask(d, set), d, pm + x);
          }
        },
        [&](int x) { pm[x] = pv[x] >= t ? 255 : 0; });
  }
}

void simd_isolated(ConstImageView<uint8_t> m, ImageView<uint8_t> out, KernelScratch& scratch) {
  const int w = m.width;
  const int h = m.height;
  const hn::ScalableTag<uint8_t> d;
  const int n = static_cast<int>(hn::Lanes(d));
  // Padded copies of the rows (a ring of four: row y + 2 is copied before row y is formed, so
  // no load reads a store still in flight), and a zero row for outside the image: with element
  // −1 and w cleared, the x ± 1 neighbours need no edge cases.
  uint8_t* ring[4] = {scratch_u8(scratch, 0), scratch_u8(scratch, 1), scratch_u8(scratch, 2),
                      scratch_u8(scratch, 3)};
  uint8_t* zero = scratch_u8(scratch, 4);
  std::fill_n(zero - 1, w + 2, uint8_t{0});
  const auto load_row = [&](int y) {
    uint8_t* r = ring[y & 3];
    copy_row(m.row(y), w, r);
    r[-1] = 0;
    r[w] = 0;
  };
  load_row(0);
  if (h > 1) load_row(1);
  const auto z = hn::Zero(d);
  for (int y = 0; y < h; ++y) {
    if (y + 2 < h) load_row(y + 2);  // into the slot of row y − 2, no longer needed
    const uint8_t* up = y > 0 ? ring[(y - 1) & 3] : zero;
    const uint8_t* mid = ring[y & 3];
    const uint8_t* dn = y + 1 < h ? ring[(y + 1) & 3] : zero;
    uint8_t* po = out.row(y);
    for_each_vector(
        w, n,
        [&](int x) {
          const auto ld = [&](const uint8_t* r, int dx) { return hn::LoadU(d, r + x + dx); };
          const auto above = hn::Or(hn::Or(ld(up, -1), ld(up, 0)), ld(up, 1));
          const auto below = hn::Or(hn::Or(ld(dn, -1), ld(dn, 0)), ld(dn, 1));
          const auto nb = hn::Or(hn::Or(above, below), hn::Or(ld(mid, -1), ld(mid, 1)));
          const auto keep = hn::And(hn::Ne(ld(mid, 0), z), hn::Ne(nb, z));
          hn::StoreU(hn::VecFromMask(d, keep), d, po + x);
        },
        [&](int x) {
          const int nb = up[x - 1] | up[x] | up[x + 1] | mid[x - 1] | mid[x + 1] | dn[x - 1] |
                         dn[x] | dn[x + 1];
          po[x] = (mid[x] != 0 && nb != 0) ? 255 : 0;
        });
  }
}

void simd_ramp_and8(ConstImageView<uint8_t> m, ImageView<uint8_t> xo, ImageView<uint8_t> yo) {
  const hn::ScalableTag<uint8_t> d;
  const int n = static_cast<int>(hn::Lanes(d));
  const auto iota = hn::Iota(d, 0);
  for (int y = 0; y < m.height; ++y) {
    const uint8_t* pm = m.row(y);
    uint8_t* px = xo.row(y);
    uint8_t* py = yo.row(y);
    const auto yv = hn::Set(d, static_cast<uint8_t>(y));  // the 8-bit ramp wraps, as scalar's cast
    for_each_vector(
        m.width, n,
        [&](int x) {
          const auto v = hn::LoadU(d, pm + x);
          const auto ramp = hn::Add(iota, hn::Set(d, static_cast<uint8_t>(x)));  // wraps mod 256
          hn::StoreU(hn::And(v, ramp), d, px + x);
          hn::StoreU(hn::And(v, yv), d, py + x);
        },
        [&](int x) {
          px[x] = static_cast<uint8_t>(pm[x] & x);
          py[x] = static_cast<uint8_t>(pm[x] & y);
        });
  }
}

void simd_ramp_and16(ConstImageView<uint8_t> m, ImageView<uint16_t> xo, ImageView<uint16_t> yo) {
  const hn::ScalableTag<uint16_t> d;
  const hn::Rebind<uint8_t, decltype(d)> d8;
  const int n = static_cast<int>(hn::Lanes(d));
  const auto iota = hn::Iota(d, 0);
  for (int y = 0; y < m.height; ++y) {
    const uint8_t* pm = m.row(y);
    uint16_t* px = xo.row(y);
    uint16_t* py = yo.row(y);
    const auto yv = hn::Set(d, static_cast<uint16_t>(y));
    for_each_vector(
        m.width, n,
        [&](int x) {
          const auto v = hn::PromoteTo(d, hn::LoadU(d8, pm + x));
          const auto wide = hn::Or(hn::ShiftLeft<8>(v), v);  // M·0x0101
          const auto ramp = hn::Add(iota, hn::Set(d, static_cast<uint16_t>(x)));
          hn::StoreU(hn::And(wide, ramp), d, px + x);
          hn::StoreU(hn::And(wide, yv), d, py + x);
        },
        [&](int x) {
          const unsigned wide = pm[x] * 0x0101u;
          px[x] = static_cast<uint16_t>(wide & static_cast<unsigned>(x));
          py[x] = static_cast<uint16_t>(wide & static_cast<unsigned>(y));
        });
  }
}

// Stage 11. A general scatter does not vectorise, but ramp-AND images have structure: in the X
// image every lane is 0 or its own column's ramp value (so a vector's nonzero lanes go to
// consecutive bins, one vector add), in the Y image every lane is 0 or the row's value (one
// scalar add). Vectors that fit neither pattern are counted lane by lane, so any input is
// counted exactly. Counts accumulate mod 2^32 like the scalar ++, then wrap to bin_bits.
template <typename T>
void histogram_impl(ConstImageView<T> img, std::span<uint32_t> bins, int bin_bits) {
  std::fill(bins.begin(), bins.end(), 0u);
  uint32_t* b = bins.data();
  const std::size_t size = bins.size();
  const hn::ScalableTag<T> dt;
  const hn::ScalableTag<uint32_t> d32;
  const hn::Rebind<T, decltype(d32)> dtn;  // T lanes, as many as d32 has
  const int nt = static_cast<int>(hn::Lanes(dt));
  const int n32 = static_cast<int>(hn::Lanes(d32));
  constexpr uint32_t kRampMask = sizeof(T) == 1 ? 0xFFu : 0xFFFFu;  // what the ramp image holds
  const std::size_t ramp_limit = std::min<std::size_t>(size, std::size_t{kRampMask} + 1);
  const auto iota = hn::Iota(d32, 0);
  const auto one = hn::Set(d32, 1u);
  const auto z32 = hn::Zero(d32);
  const auto zt = hn::Zero(dt);
  const auto ramp_mask = hn::Set(d32, kRampMask);
  std::uint64_t zeros = 0;  // pixels of value 0 not yet added to bin 0
  for (int y = 0; y < img.height; ++y) {
    const T* row = img.row(y);
    const uint32_t yv = static_cast<uint32_t>(y) & kRampMask;
    const auto ys = hn::Set(d32, yv);
    const auto lanes = [&](int x, int count) {
      for (int i = 0; i < count; ++i)
        if (row[x + i] < size) ++b[row[x + i]];
    };
    const auto chunk = [&](int x) {  // n32 pixels from x
      const auto v = hn::PromoteTo(d32, hn::LoadU(dtn, row + x));
      const auto is0 = hn::Eq(v, z32);
      if (hn::AllTrue(d32, is0)) {
        zeros += static_cast<std::uint64_t>(n32);
        return;
      }
      const auto on_x =
          hn::Eq(v, hn::And(hn::Add(iota, hn::Set(d32, static_cast<uint32_t>(x))), ramp_mask));
      const std::size_t r0 = static_cast<uint32_t>(x) & kRampMask;
      if (r0 + static_cast<std::size_t>(n32) <= ramp_limit && hn::AllTrue(d32, hn::Or(on_x, is0))) {
        // bins r0 .. r0 + n32 − 1 in order; a lane on ramp value 0 is counted here, in bin 0.
        uint32_t* p = b + r0;
        hn::StoreU(hn::Add(hn::LoadU(d32, p), hn::IfThenElseZero(on_x, one)), d32, p);
        zeros += hn::CountTrue(d32, hn::AndNot(on_x, is0));
        return;
      }
      if (hn::AllTrue(d32, hn::Or(hn::Eq(v, ys), is0))) {
        const std::size_t nz = hn::CountTrue(d32, is0);
        zeros += nz;
        if (yv < size) b[yv] += static_cast<uint32_t>(static_cast<std::size_t>(n32) - nz);
        return;
      }
      lanes(x, n32);
    };
    int x = 0;
    for (; x + nt <= img.width; x += nt) {
      // Most pixels are still: one test on a full vector before looking closer.
      if (hn::AllTrue(dt, hn::Eq(hn::LoadU(dt, row + x), zt))) {
        zeros += static_cast<std::uint64_t>(nt);
        continue;
      }
      for (int k = 0; k < nt; k += n32) chunk(x + k);
    }
    for (; x + n32 <= img.width; x += n32) chunk(x);
    lanes(x, img.width - x);
  }
  if (size > 0) b[0] += static_cast<uint32_t>(zeros);
  if (bin_bits < 32) {
    const uint32_t mask = (1u << bin_bits) - 1u;  // the hardware's bins wrap
    for (auto& v : bins) v &= mask;
  }
}

void simd_histogram8(ConstImageView<uint8_t> img, std::span<uint32_t> bins, int bin_bits) {
  histogram_impl(img, bins, bin_bits);
}
void simd_histogram16(ConstImageView<uint16_t> img, std::span<uint32_t> bins, int bin_bits) {
  histogram_impl(img, bins, bin_bits);
}

}  // namespace trackgrasp::pipe_emu::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace trackgrasp::pipe_emu {

HWY_EXPORT(simd_target_bit);
HWY_EXPORT(simd_digitize);
HWY_EXPORT(simd_smooth);
HWY_EXPORT(simd_temporal);
HWY_EXPORT(simd_gradients);
HWY_EXPORT(simd_denominator);
HWY_EXPORT(simd_lut);
HWY_EXPORT(simd_threshold);
HWY_EXPORT(simd_isolated);
HWY_EXPORT(simd_ramp_and8);
HWY_EXPORT(simd_ramp_and16);
HWY_EXPORT(simd_histogram8);
HWY_EXPORT(simd_histogram16);

namespace simd {

const char* active_target_name() {
  return hwy::TargetName(HWY_DYNAMIC_DISPATCH(simd_target_bit)());
}

void digitize(ConstImageView<std::uint8_t> in, ImageView<std::uint8_t> out) {
  HWY_DYNAMIC_DISPATCH(simd_digitize)(in, out);
}
void smooth(ConstImageView<std::uint8_t> in, ImageView<std::uint8_t> out, SmoothKernel kernel,
            Border border, KernelScratch& scratch) {
  HWY_DYNAMIC_DISPATCH(simd_smooth)(in, out, kernel, border, scratch);
}
void temporal(ConstImageView<std::uint8_t> a, ConstImageView<std::uint8_t> b,
              ImageView<std::uint8_t> out) {
  HWY_DYNAMIC_DISPATCH(simd_temporal)(a, b, out);
}
void gradients(ConstImageView<std::uint8_t> in, ImageView<std::int16_t> ix,
               ImageView<std::int16_t> iy, int shift, Border border, KernelScratch& scratch) {
  HWY_DYNAMIC_DISPATCH(simd_gradients)(in, ix, iy, shift, border, scratch);
}
void denominator(ConstImageView<std::int16_t> ix, ConstImageView<std::int16_t> iy,
                 ImageView<std::uint8_t> d) {
  HWY_DYNAMIC_DISPATCH(simd_denominator)(ix, iy, d);
}
void lut(ConstImageView<std::uint8_t> it, ConstImageView<std::uint8_t> d,
         const NormalFlowLut& table, ImageView<std::uint8_t> v) {
  HWY_DYNAMIC_DISPATCH(simd_lut)(it, d, table, v);
}
void threshold(ConstImageView<std::uint8_t> v, int t, ImageView<std::uint8_t> m) {
  HWY_DYNAMIC_DISPATCH(simd_threshold)(v, t, m);
}
void isolated(ConstImageView<std::uint8_t> m, ImageView<std::uint8_t> out, KernelScratch& scratch) {
  HWY_DYNAMIC_DISPATCH(simd_isolated)(m, out, scratch);
}
void ramp_and(ConstImageView<std::uint8_t> m, ImageView<std::uint8_t> x,
              ImageView<std::uint8_t> y) {
  HWY_DYNAMIC_DISPATCH(simd_ramp_and8)(m, x, y);
}
void ramp_and(ConstImageView<std::uint8_t> m, ImageView<std::uint16_t> x,
              ImageView<std::uint16_t> y) {
  HWY_DYNAMIC_DISPATCH(simd_ramp_and16)(m, x, y);
}
void histogram(ConstImageView<std::uint8_t> img, std::span<std::uint32_t> bins, int bin_bits) {
  HWY_DYNAMIC_DISPATCH(simd_histogram8)(img, bins, bin_bits);
}
void histogram(ConstImageView<std::uint16_t> img, std::span<std::uint32_t> bins, int bin_bits) {
  HWY_DYNAMIC_DISPATCH(simd_histogram16)(img, bins, bin_bits);
}

}  // namespace simd
}  // namespace trackgrasp::pipe_emu
#endif  // HWY_ONCE

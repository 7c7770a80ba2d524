// The ego-motion mask's integer passes, a vector at a time (ego_mask_simd.hpp), compiled per
// target by hwy/foreach_target.h; each loop's last pixels one at a time by the same formula.
#include "ego_mask_simd.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "ego_mask_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace trackgrasp::sim::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void difference_row_simd(const std::uint8_t* a, const std::uint8_t* b, int x0, int x1,
                         std::int32_t* d) {
  const hn::ScalableTag<std::int32_t> di;
  const hn::Rebind<std::uint8_t, decltype(di)> d8;
  const int n = static_cast<int>(hn::Lanes(di));
  int x = x0;
  for (; x + n <= x1; x += n) {
    const auto va =
        hn::BitCast(di, hn::PromoteTo(hn::RebindToUnsigned<decltype(di)>(), hn::LoadU(d8, a + x)));
    const auto vb =
        hn::BitCast(di, hn::PromoteTo(hn::RebindToUnsigned<decltype(di)>(), hn::LoadU(d8, b + x)));
    hn::StoreU(hn::Sub(va, vb), di, d + x);
  }
  for (; x < x1; ++x) d[x] = static_cast<int>(a[x]) - static_cast<int>(b[x]);
}

void binomial5_row_simd(const std::int32_t* d, int x0, int x1, std::int32_t* out) {
  const hn::ScalableTag<std::int32_t> di;
  const int n = static_cast<int>(hn::Lanes(di));
  const auto four = hn::Set(di, 4), six = hn::Set(di, 6);
  int x = x0;
  for (; x + n <= x1; x += n) {
    const auto s =
        hn::Add(hn::Add(hn::LoadU(di, d + x - 2), hn::Mul(four, hn::LoadU(di, d + x - 1))),
                hn::Mul(six, hn::LoadU(di, d + x)));
    hn::StoreU(
        hn::Add(hn::Add(s, hn::Mul(four, hn::LoadU(di, d + x + 1))), hn::LoadU(di, d + x + 2)), di,
        out + x);
  }
  for (; x < x1; ++x) out[x] = d[x - 2] + 4 * d[x - 1] + 6 * d[x] + 4 * d[x + 1] + d[x + 2];
}

void hot_row_simd(const std::int32_t* const t[5], int x0, int x1, std::int32_t threshold,
                  std::uint8_t* hot) {
  const hn::ScalableTag<std::int32_t> di;
  const hn::Rebind<std::uint8_t, decltype(di)> d8;
  const int n = static_cast<int>(hn::Lanes(di));
  const auto four = hn::Set(di, 4), six = hn::Set(di, 6);
  // s ≥ threshold and s ≤ −threshold, as integers: s > threshold − 1 and s < 1 − threshold.
  const auto above = hn::Set(di, threshold - 1), below = hn::Set(di, 1 - threshold);
  const auto one = hn::Set(di, 1), zero = hn::Zero(di);
  int x = x0;
  for (; x + n <= x1; x += n) {
    const auto s = hn::Add(
        hn::Add(
            hn::Add(hn::LoadU(di, t[0] + x), hn::Mul(four, hn::LoadU(di, t[1] + x))),
            hn::Add(hn::Mul(six, hn::LoadU(di, t[2] + x)), hn::Mul(four, hn::LoadU(di, t[3] + x)))),
        hn::LoadU(di, t[4] + x));
    const auto is_hot = hn::Or(hn::Gt(s, above), hn::Lt(s, below));
    hn::StoreU(hn::DemoteTo(d8, hn::IfThenElse(is_hot, one, zero)), d8, hot + x);
  }
  for (; x < x1; ++x) {
    const int sum = t[0][x] + 4 * t[1][x] + 6 * t[2][x] + 4 * t[3][x] + t[4][x];
    hot[x] = (sum >= threshold || sum <= -threshold) ? 1 : 0;
  }
}

}  // namespace trackgrasp::sim::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace trackgrasp::sim::detail {

HWY_EXPORT(difference_row_simd);
HWY_EXPORT(binomial5_row_simd);
HWY_EXPORT(hot_row_simd);

void difference_row(const std::uint8_t* a, const std::uint8_t* b, int x0, int x1, std::int32_t* d) {
  HWY_DYNAMIC_DISPATCH(difference_row_simd)(a, b, x0, x1, d);
}
void binomial5_row(const std::int32_t* d, int x0, int x1, std::int32_t* out) {
  HWY_DYNAMIC_DISPATCH(binomial5_row_simd)(d, x0, x1, out);
}
void hot_row(const std::int32_t* const t[5], int x0, int x1, std::int32_t threshold,
             std::uint8_t* hot) {
  HWY_DYNAMIC_DISPATCH(hot_row_simd)(t, x0, x1, threshold, hot);
}

}  // namespace trackgrasp::sim::detail
#endif

// The sensor's noisy pixels, a vector of SplitMix64 hashes at a time (sensor_simd.hpp), compiled
// per target by hwy/foreach_target.h and chosen at run time. Each hash gives four pixels their
// table indices (16 bits each, lowest first), as in sensor.cpp; the pixel arithmetic is the
// scalar one, multiply then add then add, in single precision, truncated and clamped — this
// file is compiled with -ffp-contract=off (render/CMakeLists.txt) so that no multiply-add is
// fused where the scalar code rounds twice.
#include "sensor_simd.hpp"

#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sensor_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace trackgrasp::render::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

constexpr int kMaxStep = 4 * HWY_MAX_BYTES / 8;  // pixels of one step at the widest vectors

#if HWY_TARGET == HWY_SCALAR
int apply_noisy_run_simd(const NoisyRun&) { return 0; }  // one lane: the caller's loop does it
#else
int apply_noisy_run_simd(const NoisyRun& run) {
  const hn::ScalableTag<std::uint64_t> d64;
  const hn::Repartition<std::uint16_t, decltype(d64)> d16;
  const hn::Half<decltype(d16)> d16h;
  const hn::Repartition<std::uint32_t, decltype(d64)> d32;
  const hn::Repartition<float, decltype(d64)> df;
  const hn::Repartition<std::int32_t, decltype(d64)> di;
  const hn::Rebind<std::uint8_t, decltype(d32)> d8;
  const int groups = static_cast<int>(hn::Lanes(d64));  // hashes per step
  const int half = static_cast<int>(hn::Lanes(d32));    // pixels per half step (2 groups a u32 x4)
  const int step = 4 * groups;
  const auto golden = hn::Set(d64, 0x9E3779B97F4A7C15ULL);
  const auto c1 = hn::Set(d64, 0xBF58476D1CE4E5B9ULL), c2 = hn::Set(d64, 0x94D049BB133111EBULL);
  const auto key = hn::Set(d64, run.key);
  const auto gain = hn::Set(df, run.gain), rounding = hn::Set(df, 0.5f);
  const auto lo = hn::Zero(di), hi = hn::Set(di, 255);
  const auto ones = hn::Iota(d64, 1);
  // One step: the groups from `counter` + 1 on, over `step` pixels at px.
  const auto one_step = [&](std::uint8_t* px, std::uint64_t counter) {
    auto z = hn::Add(key, hn::Mul(hn::Add(hn::Set(d64, counter), ones), golden));
    z = hn::Mul(hn::Xor(z, hn::ShiftRight<30>(z)), c1);
    z = hn::Mul(hn::Xor(z, hn::ShiftRight<27>(z)), c2);
    z = hn::Xor(z, hn::ShiftRight<31>(z));
    const auto fields = hn::BitCast(d16, z);  // pixel order: group g's field k is lane 4g + k
    const auto idx_lo = hn::BitCast(di, hn::PromoteTo(d32, hn::LowerHalf(d16h, fields)));
    const auto idx_hi = hn::BitCast(di, hn::PromoteTo(d32, hn::UpperHalf(d16h, fields)));
    for (int part = 0; part < 2; ++part) {
      const auto noise = hn::GatherIndex(df, run.noise, part == 0 ? idx_lo : idx_hi);
      std::uint8_t* p = px + part * half;
      const auto in = hn::ConvertTo(df, hn::BitCast(di, hn::PromoteTo(d32, hn::LoadU(d8, p))));
      const auto v = hn::Add(hn::Add(hn::Mul(gain, in), noise), rounding);
      const auto out = hn::Min(hn::Max(hn::ConvertTo(di, v), lo), hi);
      hn::StoreU(hn::DemoteTo(d8, out), d8, p);
    }
  };
  int done = 0;
  for (; done + step <= run.count; done += step)
    one_step(run.pixels + done, run.counter + static_cast<std::uint64_t>(done / 4));
  if (done < run.count) {  // the last, partial step through a step-sized copy of its pixels
    HWY_ALIGN std::uint8_t buffer[kMaxStep] = {};
    const auto rest = static_cast<std::size_t>(run.count - done);
    std::memcpy(buffer, run.pixels + done, rest);
    one_step(buffer, run.counter + static_cast<std::uint64_t>(done / 4));
    std::memcpy(run.pixels + done, buffer, rest);
    done = run.count;
  }
  return done;
}
#endif

}  // namespace trackgrasp::render::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace trackgrasp::render::detail {

HWY_EXPORT(apply_noisy_run_simd);

int apply_noisy_run(const NoisyRun& run) { return HWY_DYNAMIC_DISPATCH(apply_noisy_run_simd)(run); }

}  // namespace trackgrasp::render::detail
#endif

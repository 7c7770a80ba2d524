#pragma once
// Simulated time as integers (DESIGN §3).
//
// One tick is 1/6,000,000 s: a base that divides the 1/60 s vision cycle (100,000 ticks),
// 1 ms (6,000 ticks) and 1 µs (6 ticks) exactly. Seconds exist only at the edges (files,
// plots): convert with `ticks_to_seconds` when writing, never accumulate floating time.
#include <cmath>
#include <cstdint>

namespace trackgrasp::core {

using Ticks = std::int64_t;   ///< simulated time in ticks of 1/6,000,000 s
using Cycles = std::int64_t;  ///< vision cycles of 1/60 s, counted from 0

inline constexpr Ticks kTicksPerSecond = 6'000'000;
inline constexpr Ticks kTicksPerCycle = kTicksPerSecond / 60;  // 100,000
inline constexpr Ticks kTicksPerMillisecond = kTicksPerSecond / 1000;
inline constexpr Ticks kTicksPerMicrosecond = kTicksPerSecond / 1'000'000;
static_assert(kTicksPerCycle * 60 == kTicksPerSecond);
static_assert(kTicksPerMicrosecond * 1'000'000 == kTicksPerSecond);

constexpr Ticks cycles_to_ticks(Cycles c) { return c * kTicksPerCycle; }
constexpr double ticks_to_seconds(Ticks t) {
  return static_cast<double>(t) / static_cast<double>(kTicksPerSecond);
}
constexpr double cycles_to_seconds(Cycles c) { return ticks_to_seconds(cycles_to_ticks(c)); }
/// Seconds (from a file or a flag) to the nearest tick. The caller checks that s is finite.
inline Ticks seconds_to_ticks(double s) {
  return static_cast<Ticks>(std::llround(s * static_cast<double>(kTicksPerSecond)));
}

}  // namespace trackgrasp::core

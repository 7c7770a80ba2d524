// The lower-bound probes (bound_probe.hpp): a copy over the cycle's working set and a
// throughput loop of independent 16-bit vector adds at the dispatched Highway target.
#include "bench/bound_probe.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "bench/bound_probe.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace trackgrasp::bench::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// `iterations` rounds of 8 vector adds; each round's adds read only the previous round's values,
// so the loop-carried depth is one add and the rate is the ALU's issue rate, not its latency.
// The mixing (each accumulator adds its neighbour) keeps the compiler from folding the loop.
// Returns a value of the result so that nothing is dead; `lanes` gets the vector's u16 lanes.
std::uint64_t vector_add_rounds(std::int64_t iterations, const std::uint16_t* seed, int* lanes) {
  const hn::ScalableTag<std::uint16_t> d;
  *lanes = static_cast<int>(hn::Lanes(d));
  auto v0 = hn::LoadU(d, seed), v1 = hn::Add(v0, v0), v2 = hn::Add(v1, v0), v3 = hn::Add(v2, v0);
  auto v4 = hn::Add(v3, v0), v5 = hn::Add(v4, v0), v6 = hn::Add(v5, v0), v7 = hn::Add(v6, v0);
  for (std::int64_t i = 0; i < iterations; ++i) {
    const auto t0 = hn::Add(v0, v1), t1 = hn::Add(v1, v2), t2 = hn::Add(v2, v3);
    const auto t3 = hn::Add(v3, v4), t4 = hn::Add(v4, v5), t5 = hn::Add(v5, v6);
    const auto t6 = hn::Add(v6, v7), t7 = hn::Add(v7, v0);
    v0 = t0, v1 = t1, v2 = t2, v3 = t3, v4 = t4, v5 = t5, v6 = t6, v7 = t7;
  }
  const auto all =
      hn::Add(hn::Add(hn::Add(v0, v1), hn::Add(v2, v3)), hn::Add(hn::Add(v4, v5), hn::Add(v6, v7)));
  return hn::GetLane(all);
}

}  // namespace trackgrasp::bench::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace trackgrasp::bench {
namespace {

HWY_EXPORT(vector_add_rounds);

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The fastest of kRepeats repeats of `run(n)`, each sized to last about ms / kRepeats; returns
// seconds per unit of n. The fastest, not the median: a bound must not be slowed by the other
// jobs of a shared machine (the workloads' medians are, so the ratio errs on the high side).
constexpr int kRepeats = 11;
template <class Run>
double seconds_per_unit(double ms, const Run& run) {
  long n = 1;
  for (;;) {  // size a repeat
    const Clock::time_point t0 = Clock::now();
    run(n);
    if (seconds_since(t0) * 1e3 >= ms / kRepeats || n > (1L << 40)) break;
    n *= 2;
  }
  double best = 0.0;
  for (int k = 0; k < kRepeats; ++k) {
    const Clock::time_point t0 = Clock::now();
    run(n);
    const double per = seconds_since(t0) / static_cast<double>(n);
    best = k == 0 ? per : std::min(best, per);
  }
  return best;
}

}  // namespace

PipeCost pipe_cost(const pipe_emu::PipeParams& p) {
  // Vector instructions per 16 pixels of one camera (16 lanes of 16 bits), bench/README.md:
  //  stage 2, 3x3: widen 1, vertical pair sums 2, horizontal pair sums 2, round + shift 2,
  //               narrow 1 = 8;  5x5: widen 1, vertical 4, horizontal 4, round + shift 2,
  //               narrow 1 = 12
  //  stage 4:     |a - b| in u8, 3 per 32 pixels, widen 1 = 2.5
  //  stage 5:     widen 1, vertical pair sums 2 + difference 1, Gx 1, Gy pair sums 2, abs 2,
  //               shift 2 = 11 (+ 2 clamps when the shift is below 2)
  //  stage 6:     one saturating add = 1
  //  stages 7-8:  K·It, T·D, ⌊D/2⌋ + 1, subtract, saturating subtract + compare = 6
  //               (+ 1 for the It floor when it_floor > ⌈T/K⌉); to bits 1.5 (pack, permute,
  //               movemask per 32)
  const bool five = p.smooth_kernel == pipe_emu::SmoothKernel::kBinomial5x5;
  const double smooth = five ? 12.0 : 8.0;
  const double temporal = 2.5;
  const double sobel = 11.0 + (p.gradient_shift < 2 ? 2.0 : 0.0);
  const int it_min = std::max((p.threshold + p.lut_gain - 1) / p.lut_gain, p.it_floor);
  const bool floor_check = it_min > (p.threshold + p.lut_gain - 1) / p.lut_gain;
  const double compare = 6.0 + (floor_check ? 1.0 : 0.0) + 1.5;
  const double per16 = smooth + temporal + sobel + 1.0 + compare;
  PipeCost c;
  c.vector_ops_per_pixel = per16 / 16.0;
  c.bytes_per_pixel = p.temporal_pair == pipe_emu::TemporalPair::kI0I2 ? 6.0 : 5.0;
  char line[256];
  std::snprintf(line, sizeof line,
                "per 16 px and camera: smooth %.0f + temporal %.1f + sobel %.0f + D 1 + "
                "compare and pack %.1f = %.1f vector ops; bytes %.0f per px (frame in, copy "
                "and smoothed out, the measured frames in)",
                smooth, temporal, sobel, compare, per16, c.bytes_per_pixel);
  c.derivation = line;
  return c;
}

ProbeResult run_bound_probe(std::size_t working_set_bytes, double ms) {
  ProbeResult r;
  r.working_set_bytes = std::max<std::size_t>(working_set_bytes, 2 * 4096);
  const std::size_t half = r.working_set_bytes / 2;
  std::vector<std::uint8_t> src(half, 1), dst(half, 0);
  const double copy_s = seconds_per_unit(ms, [&](long n) {
    for (long i = 0; i < n; ++i) {
      std::memcpy(dst.data(), src.data(), half);
      src[static_cast<std::size_t>(i) % half] = dst[half - 1];  // a dependence: no elision
    }
  });
  r.copy_bytes_per_ns = 2.0 * static_cast<double>(half) / (copy_s * 1e9);

  std::uint16_t seed[64];
  for (int i = 0; i < 64; ++i) seed[i] = static_cast<std::uint16_t>(i + 1);
  std::uint64_t sink = 0;
  int lanes = 0;
  const double round_s = seconds_per_unit(
      ms, [&](long n) { sink += HWY_DYNAMIC_DISPATCH(vector_add_rounds)(n, seed, &lanes); });
  seed[0] = static_cast<std::uint16_t>(sink);  // keeps the result observable
  r.vector_ops_per_ns = 8.0 / (round_s * 1e9);
  r.lanes16 = lanes;
  return r;
}

LowerBound lower_bound(const PipeCost& cost, const ProbeResult& probe, double pixels) {
  LowerBound b;
  if (probe.copy_bytes_per_ns > 0.0)
    b.memory_us = cost.bytes_per_pixel * pixels / probe.copy_bytes_per_ns * 1e-3;
  if (probe.vector_ops_per_ns > 0.0 && probe.lanes16 > 0) {
    // The count is for 16 lanes; a target with other widths needs 16 / lanes times as many.
    const double ops = cost.vector_ops_per_pixel * pixels * 16.0 / probe.lanes16;
    b.compute_us = ops / probe.vector_ops_per_ns * 1e-3;
  }
  b.bound_us = std::max(b.memory_us, b.compute_us);
  return b;
}

}  // namespace trackgrasp::bench
#endif  // HWY_ONCE

// Tracking filters under Google Benchmark: one update plus one predict per iteration, per
// filter (issue "tracking", Performance: ≤ 2 µs on one core). The input is a noisy 0.2 m/s
// oval-like trajectory sampled at 60 Hz, pre-generated so only the filter is timed. An
// `allocs_per_update` counter counts global operator new calls inside the timed loop.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "bench/alloc_counter.hpp"
#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::tracking {
namespace {

// 5655 samples are ten laps of the circle to 0.13 samples, so that wrapping round the array
// does not make a jump that `best`, which learns the closed path, would see as a new path.
std::vector<core::Vec3> trajectory(int n) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<core::Vec3> p;
  for (int k = 0; k < n; ++k) {
    const double a = 0.2 * k / 60.0 / 0.3;  // 0.2 m/s on a 0.3 m circle
    p.emplace_back(0.3 * std::cos(a) + noise(rng), 0.3 * std::sin(a) + noise(rng),
                   0.05 + noise(rng));
  }
  return p;
}

void BM_UpdatePredict(benchmark::State& state, const char* name, const FilterParams& params) {
  const auto points = trajectory(5655);
  auto filter = make_filter(name, params);
  const core::Ticks horizon = 35 * core::kTicksPerSecond / 100;
  core::Ticks t = 0;
  std::size_t k = 0;
  std::int64_t allocs = 0;
  double sink = 0.0;
  for (auto _ : state) {
    const std::int64_t before = bench::operator_new_calls();
    filter->update(t, points[k]);
    const FilterOutput out = filter->predict(t + horizon);
    allocs += bench::operator_new_calls() - before;
    sink += out.p_W.x();
    t += core::kTicksPerCycle;
    if (++k == points.size()) k = 0;
  }
  benchmark::DoNotOptimize(sink);
  state.counters["allocs_per_update"] =
      benchmark::Counter(static_cast<double>(allocs) / static_cast<double>(state.iterations()));
}

BENCHMARK_CAPTURE(BM_UpdatePredict, abg, "abg", FilterParams{});
BENCHMARK_CAPTURE(BM_UpdatePredict, cv, "cv", FilterParams{});
BENCHMARK_CAPTURE(BM_UpdatePredict, ca, "ca", FilterParams{});
BENCHMARK_CAPTURE(BM_UpdatePredict, ctrv, "ctrv", FilterParams{});
BENCHMARK_CAPTURE(BM_UpdatePredict, imm, "imm", FilterParams{});
BENCHMARK_CAPTURE(BM_UpdatePredict, paper, "paper", FilterParams{});
BENCHMARK_CAPTURE(BM_UpdatePredict, local, "local", FilterParams{});
BENCHMARK_CAPTURE(BM_UpdatePredict, best, "best", FilterParams{});
// `best` with `local` as its inner predictor instead of ctrv.
BENCHMARK_CAPTURE(BM_UpdatePredict, best_local, "best", FilterParams{{"inner_local", 1.0}});
// `best` walking its nodes rather than their local quadratic fit (fit_m = 0): the fit's cost.
BENCHMARK_CAPTURE(BM_UpdatePredict, best_nodes, "best", FilterParams{{"fit_m", 0.0}});

}  // namespace
}  // namespace trackgrasp::tracking

BENCHMARK_MAIN();

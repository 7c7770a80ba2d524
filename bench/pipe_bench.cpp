// pipe_bench: the PIPE's stages and whole cycle under Google Benchmark (DESIGN §9).
//
// The same workloads as `trackgrasp bench pipe` (bench/pipe_workloads.hpp), two cameras per
// iteration, at 256², 512², 1024² and 2048². Names are pipe/<stage>/<impl>/<side>:
//   kernel stages and "centroid"   scalar, simd, simd_2t (cameras in parallel), opencv, opencv_2t,
//                                  halide (when built)
//   cycle (PipeEmulator::step)     scalar, simd (stage by stage), fused, fused_2t, opencv,
//   opencv_2t, halide (when built)
// Every benchmark of ours reports `allocs_per_cycle`: global operator new calls per
// iteration, counted by the replacement operators of bench/alloc_counter.cpp. It must be 0 — the
// project's proof that the hot path does not allocate (CONVENTIONS "Images"). OpenCV allocates
// through its own allocator, which this counter does not see, and Halide's JIT realize
// allocates its argument lists, so it is not reported for the peers.
//
//     ./pipe_bench --benchmark_filter='pipe/cycle/.*/256'
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>

#include "bench/alloc_counter.hpp"
#include "bench/pipe_workloads.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

namespace {

using trackgrasp::bench::Impl;
using trackgrasp::bench::PipeFixture;
using trackgrasp::bench::Workload;
using trackgrasp::bench::WorkloadSpec;

// Benchmarks run in registration order, so one fixture (one size) and one workload are kept
// at a time: Google Benchmark calls a benchmark several times while it sizes the run, and a
// 2048² emulator is too big to rebuild each time.
class WorkloadCache {
 public:
  Workload& get(int side, const WorkloadSpec& spec, const std::string& key) {
    if (key != key_) {
      workload_.reset();
      key_.clear();
      if (!fixture_ || fixture_->width() != side) {
        fixture_.reset();
        fixture_ = std::make_unique<PipeFixture>(side, side);
      }
      workload_ = fixture_->make(spec);
      for (int i = 0; i < workload_->warmup_calls(); ++i) workload_->run();
      key_ = key;
    }
    return *workload_;
  }
  const PipeFixture& fixture() const { return *fixture_; }

 private:
  std::unique_ptr<PipeFixture> fixture_;
  std::unique_ptr<Workload> workload_;
  std::string key_;
};

// pipe/<stage>/<impl>/<side> with the schedule's name for the whole cycle.
std::string benchmark_name(const WorkloadSpec& s, int side) {
  std::string stage = s.stage;
  std::string impl(trackgrasp::bench::impl_name(s.impl));
  const bool two = s.threads > 1;
  if (s.stage == "cycle_stagewise") {
    stage = "cycle";
    impl = two ? "simd_2t" : "simd";
  } else if ((s.stage == "cycle" || s.stage == "cycle_noisy") && s.impl != Impl::kScalar &&
             s.impl != Impl::kOpenCv && s.impl != Impl::kHalide) {
    impl = two ? "fused_2t" : "fused";
  } else if (two) {
    impl = s.impl == Impl::kSimdTbb ? "simd_2t" : impl + "_2t";  // opencv_2t
  }
  return "pipe/" + stage + "/" + impl + "/" + std::to_string(side);
}

void run_workload(benchmark::State& state, WorkloadCache& cache, int side, const WorkloadSpec& spec,
                  const std::string& key) {
  Workload& w = cache.get(side, spec, key);
  const std::int64_t before = trackgrasp::bench::operator_new_calls();
  for (auto _ : state) w.run();
  const std::int64_t news = trackgrasp::bench::operator_new_calls() - before;
  if (spec.impl != Impl::kOpenCv && spec.impl != Impl::kHalide) {
    state.counters["allocs_per_cycle"] =
        benchmark::Counter(static_cast<double>(news), benchmark::Counter::kAvgIterations);
    if (news != 0)
      std::fprintf(stderr, "pipe_bench: %s allocated %lld times in %lld iterations (expected 0)\n",
                   key.c_str(), static_cast<long long>(news),
                   static_cast<long long>(state.iterations()));
  }
  state.SetLabel(std::string(trackgrasp::pipe_emu::profile_name(cache.fixture().params().profile)) +
                 ", 2 cameras, threads " + std::to_string(spec.threads));
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  WorkloadCache cache;
  for (const int side : {256, 512, 1024, 2048}) {
    for (const WorkloadSpec& spec : PipeFixture::specs()) {
      const std::string name = benchmark_name(spec, side);
      benchmark::RegisterBenchmark(name.c_str(),
                                   [&cache, side, spec, name](benchmark::State& st) {
                                     run_workload(st, cache, side, spec, name);
                                   })
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

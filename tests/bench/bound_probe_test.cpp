// The lower bound of `trackgrasp bench pipe` (bench/bound_probe.hpp): the cost model's counts,
// the arithmetic of the bound, and that both probes measure something.
#include "bench/bound_probe.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace trackgrasp::bench {
namespace {

TEST(BoundProbe, DefaultParametersCostFiveBytesAndThirtyVectorOpsPerSixteenPixels) {
  const PipeCost c = pipe_cost(pipe_emu::default_params(pipe_emu::Profile::kPipe1993));
  EXPECT_DOUBLE_EQ(c.bytes_per_pixel, 5.0);
  EXPECT_DOUBLE_EQ(c.vector_ops_per_pixel * 16.0, 30.0);
  EXPECT_FALSE(c.derivation.empty());
}

TEST(BoundProbe, CostGrowsWithTheParametersThatAddWork) {
  const pipe_emu::PipeParams base = pipe_emu::default_params(pipe_emu::Profile::kWide);
  const double ops = pipe_cost(base).vector_ops_per_pixel * 16.0;
  pipe_emu::PipeParams p = base;
  p.smooth_kernel = pipe_emu::SmoothKernel::kBinomial5x5;
  EXPECT_DOUBLE_EQ(pipe_cost(p).vector_ops_per_pixel * 16.0, ops + 4.0);
  p = base;
  p.gradient_shift = 1;  // the magnitudes need a clamp at 255
  EXPECT_DOUBLE_EQ(pipe_cost(p).vector_ops_per_pixel * 16.0, ops + 2.0);
  p = base;
  p.it_floor = 5;  // above ⌈T/K⌉ = 1: the It ≥ it_min conjunct is no longer implied
  EXPECT_DOUBLE_EQ(pipe_cost(p).vector_ops_per_pixel * 16.0, ops + 1.0);
  p = base;
  p.temporal_pair = pipe_emu::TemporalPair::kI0I2;  // I1 is read as a third frame
  EXPECT_DOUBLE_EQ(pipe_cost(p).bytes_per_pixel, 6.0);
}

TEST(BoundProbe, BoundIsTheLargerOfMemoryAndComputeTime) {
  PipeCost c;
  c.bytes_per_pixel = 5.0;
  c.vector_ops_per_pixel = 2.0;
  ProbeResult p;
  p.copy_bytes_per_ns = 10.0;  // 10 GB/s
  p.vector_ops_per_ns = 4.0;
  p.lanes16 = 8;  // half the 16 lanes the count is for: twice the ops
  const LowerBound b = lower_bound(c, p, 1e6);
  EXPECT_DOUBLE_EQ(b.memory_us, 5e6 / 10.0 * 1e-3);        // 500 us
  EXPECT_DOUBLE_EQ(b.compute_us, 2e6 * 2.0 / 4.0 * 1e-3);  // 1000 us
  EXPECT_DOUBLE_EQ(b.bound_us, b.compute_us);
  p.copy_bytes_per_ns = 1.0;
  EXPECT_DOUBLE_EQ(lower_bound(c, p, 1e6).bound_us, 5000.0);
}

TEST(BoundProbe, ProbesMeasurePositiveFiniteRates) {
  const ProbeResult r = run_bound_probe(1 << 20, 2.0);
  EXPECT_TRUE(std::isfinite(r.copy_bytes_per_ns) && r.copy_bytes_per_ns > 0.0);
  EXPECT_TRUE(std::isfinite(r.vector_ops_per_ns) && r.vector_ops_per_ns > 0.0);
  EXPECT_GE(r.lanes16, 1);
  EXPECT_EQ(r.working_set_bytes, std::size_t{1} << 20);
}

}  // namespace
}  // namespace trackgrasp::bench

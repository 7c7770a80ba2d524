#pragma once
// A lower bound on the time of one PIPE cycle on this CPU, from two probes timed in the same run
// as the cycle (DESIGN §9: ratios in one run, never absolute times from elsewhere).
//
// Usage (what `trackgrasp bench pipe` does per size):
//     const PipeCost cost = pipe_cost(params);                        // per pixel, per camera
//     const ProbeResult probe = run_bound_probe(footprint_bytes, 20.0);
//     const LowerBound b = lower_bound(cost, probe, 2 * w * h);       // both cameras
//     ratio_to_bound = measured_us / b.bound_us;
//
// The model (bench/README.md derives it): a cycle must at least move its bytes through the
// memory level its working set lives in, and at least issue its vector operations; the two can
// overlap, so the bound is the larger of the two times, never their sum.
//  - bytes: per pixel and camera, the new frame read (1), its copy and its smoothed image
//    written (1 + 1), and the frames measure reads: the temporal pair, which holds the gradient
//    frame I1 for the default I0 - I1 and for I1 - I2 (1 + 1), plus I1 itself for I0 - I2 (+1).
//    The stencils' other rows come from L1. 5 bytes by default.
//  - operations: vector instructions per pixel of the cheapest exact AVX2-style schedule we know
//    (stage by stage in bench/README.md), counted at 16 lanes of 16 bits per vector on any
//    target by scaling with its lane count. Loads, stores and the bit-level stages 9-11 (scalar,
//    other ports) are left out: they only make the bound lower.
//  - bandwidth probe: memcpy between two buffers whose total is the cycle's working set, so the
//    figure is that of the cache level (or DRAM) the cycle itself streams from; bytes counted as
//    read + written.
//  - operation probe: independent 16-bit vector adds at the dispatched Highway target, 8 per
//    iteration with a loop-carried depth of one, i.e. the vector ALU's issue rate.
#include <cstddef>
#include <string>

#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::bench {

/// What one pixel of one camera costs at least, for a parameter set.
struct PipeCost {
  double bytes_per_pixel = 0.0;       // bytes that must cross the cache level of the working set
  double vector_ops_per_pixel = 0.0;  // vector ALU / shuffle instructions, 16 lanes of 16 bits
  std::string derivation;             // one line: how the two figures add up
};
PipeCost pipe_cost(const pipe_emu::PipeParams& params);

struct ProbeResult {
  double copy_bytes_per_ns = 0.0;  // read + written bytes per ns over the working set (GB/s)
  double vector_ops_per_ns = 0.0;  // 16-bit vector adds per ns at the dispatched target
  int lanes16 = 0;                 // 16-bit lanes per vector of that target
  std::size_t working_set_bytes = 0;
};
/// Times both probes, each for about `ms` milliseconds (the fastest of 11 repeats: a bound is
/// what the machine can do, not what it did while shared). Allocates its buffers
/// (working_set_bytes in all) and frees them before returning.
ProbeResult run_bound_probe(std::size_t working_set_bytes, double ms);

struct LowerBound {
  double memory_us = 0.0;   // bytes / copy bandwidth
  double compute_us = 0.0;  // vector ops / add rate (ops scaled from 16 lanes to the target's)
  double bound_us = 0.0;    // max of the two
};
/// The bound for `pixels` pixels (both cameras' W x H together).
LowerBound lower_bound(const PipeCost& cost, const ProbeResult& probe, double pixels);

}  // namespace trackgrasp::bench

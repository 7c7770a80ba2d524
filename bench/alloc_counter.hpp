#pragma once
// Counting allocations, the benchmarks' proof that a hot path does not allocate: a binary that
// links the `trackgrasp_alloc_counter` object library has every global operator new counted.
//
//     const auto before = operator_new_calls();
//     pipe.step(frames);
//     state.counters["allocs_per_cycle"] = operator_new_calls() - before;   // must be 0
//
// OpenCV allocates through its own allocator, which this counter does not see.
#include <cstdint>

namespace trackgrasp::bench {

/// Global operator new calls (all forms) since the program started.
std::int64_t operator_new_calls();

}  // namespace trackgrasp::bench

#pragma once
// Which Highway targets the SIMD kernels can run on, and a switch to pin one — for the tests
// (every kernel against the scalar reference on every target) and the benchmark report.
//
//     for (const SimdTarget& t : attainable_simd_targets()) {
//       ScopedSimdTarget pin(t.bit);       // every HWY_DYNAMIC_DISPATCH now picks t
//       ASSERT_STREQ(simd::active_target_name(), t.name.c_str());
//       ...
//     }                                    // back to the best target on leaving the scope
//
// Forcing is process-wide (Highway's dispatch state is global): use it from tests and the
// benchmark driver, never while other threads run kernels.
#include <cstdint>
#include <string>
#include <vector>

namespace trackgrasp::pipe_emu {

struct SimdTarget {
  std::string name;  // hwy::TargetName, e.g. "AVX3", "AVX2", "SSE4", "SSSE3", "SCALAR"
  std::int64_t bit;  // the HWY_* target bit
};

/// Targets compiled into the kernels AND supported by this CPU, best first. Call it while no
/// target is forced (a forced target narrows what Highway reports as supported).
std::vector<SimdTarget> attainable_simd_targets();

/// Makes dynamic dispatch pick `target_bit` (one of attainable_simd_targets()); 0 restores the
/// normal choice (the best supported target).
void force_simd_target(std::int64_t target_bit);

/// "1.0.3": the Highway version the kernels were compiled against.
std::string highway_version();

/// Forces a target for the lifetime of the object, then restores the normal choice.
class ScopedSimdTarget {
 public:
  explicit ScopedSimdTarget(std::int64_t target_bit) { force_simd_target(target_bit); }
  ~ScopedSimdTarget() { force_simd_target(0); }
  ScopedSimdTarget(const ScopedSimdTarget&) = delete;
  ScopedSimdTarget& operator=(const ScopedSimdTarget&) = delete;
};

}  // namespace trackgrasp::pipe_emu

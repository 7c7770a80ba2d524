// The Highway target list and forcing switch (simd_targets.hpp).
//
// HWY_TARGETS here equals HWY_TARGETS in kernels_simd.cpp and backend_fused.cpp: all three are
// compiled with the same flags and include the same Highway headers, so "compiled in" agrees.
#include "trackgrasp/pipe_emu/simd_targets.hpp"

#include "hwy/highway.h"
#include "hwy/targets.h"

namespace trackgrasp::pipe_emu {

std::vector<SimdTarget> attainable_simd_targets() {
  std::vector<SimdTarget> out;
  for (const std::int64_t bit : hwy::SupportedAndGeneratedTargets())  // best (lowest bit) first
    out.push_back({hwy::TargetName(bit), bit});
  return out;
}

void force_simd_target(std::int64_t target_bit) { hwy::SetSupportedTargetsForTest(target_bit); }

std::string highway_version() {
#if defined(HWY_MAJOR) && defined(HWY_MINOR) && defined(HWY_PATCH)
  return std::to_string(HWY_MAJOR) + "." + std::to_string(HWY_MINOR) + "." +
         std::to_string(HWY_PATCH);
#else
  return "unknown";
#endif
}

}  // namespace trackgrasp::pipe_emu

#pragma once
// Private to sim/: the ego-motion mask's integer passes (render_vision.cpp, drop_ego_motion), a
// vector at a time (ego_mask_simd.cpp, Highway, chosen at run time): exactly the scalar sums.
#include <cstdint>

namespace trackgrasp::sim::detail {

/// d[x] = a[x] − b[x] for x in [x0, x1).
void difference_row(const std::uint8_t* a, const std::uint8_t* b, int x0, int x1, std::int32_t* d);
/// out[x] = d[x−2] + 4·d[x−1] + 6·d[x] + 4·d[x+1] + d[x+2] for x in [x0, x1) (d readable over
/// [x0 − 2, x1 + 2)).
void binomial5_row(const std::int32_t* d, int x0, int x1, std::int32_t* out);
/// hot[x] = 1 where |t0 + 4·t1 + 6·t2 + 4·t3 + t4| ≥ threshold at x, else 0, x in [x0, x1).
void hot_row(const std::int32_t* const t[5], int x0, int x1, std::int32_t threshold,
             std::uint8_t* hot);

}  // namespace trackgrasp::sim::detail

#pragma once
// Moments of the Rice distribution and their inversion (DESIGN §6, the paper's eqs. for E[s]
// and E[s²]).
//
//     const RiceInverter& inv = rice_inverter();            // the offline table, built once
//     const RiceEstimate e = inv.invert(s1, s2);             // s1 ≈ E[s], s2 ≈ E[s²]
//
// s = ‖(s0 + n1, n2)‖ with n1, n2 independent N(0, σ²) has the Rice density
//   p(s) = s/σ² · exp(−(s² + s0²)/(2σ²)) · I0(s s0/σ²),  s ≥ 0,
// and the moments
//   E[s]  = σ √(π/2) L½(−s0²/(2σ²)),
//   E[s²] = s0² + 2σ²,
// with L½(−x) = e^{−x/2} [(1 + x) I0(x/2) + x I1(x/2)] (Laguerre polynomial of order ½),
// evaluated with the exponentially scaled Bessel functions so that no term overflows.
// Inversion: g = s2/s1² depends only on ρ = s0/σ,
//   g(ρ) = 2 (ρ² + 2) / (π L½(−ρ²/2)²),
// falling monotonically from 4/π at ρ = 0 towards 1 as ρ → ∞. A table of g over ρ ∈ [0, 50]
// brackets ρ; a safeguarded secant step on the exact g refines it. g ≥ 4/π clamps to ρ = 0;
// g below the table's last entry uses the large-ρ limit ρ² = (2 − g)/(g − 1) − c, c ≈ 1/2
// matched at ρ = 50 (continuous there), no smaller than 50. Then σ = √(s2/(ρ² + 2)), s0 = ρσ.
#include <vector>

namespace trackgrasp::tracking {

/// L½(−x) for x ≥ 0 (≥ 1, ≈ 2√(x/π) for large x).
double laguerre_half_neg(double x);
/// E[s] and E[s²] of Rice(s0, σ); s0 ≥ 0, σ ≥ 0 (σ = 0 gives s0 and s0²).
double rice_mean(double s0, double sigma);
double rice_second_moment(double s0, double sigma);
/// The Rice density at s (0 for s < 0); σ > 0.
double rice_density(double s, double s0, double sigma);
/// g(ρ) = E[s²]/E[s]² as a function of ρ = s0/σ ≥ 0.
double rice_moment_ratio(double rho);

struct RiceEstimate {
  double s0 = 0.0;
  double sigma = 0.0;
  double rho = 0.0;           ///< s0/σ
  bool clamped_zero = false;  ///< g ≥ 4/π (or s1 ≤ 0): s0 set to 0
};

class RiceInverter {
 public:
  static constexpr double kRhoMax = 50.0;
  explicit RiceInverter(int table_size = 2001);
  /// (s0, σ) from s1 ≈ E[s] and s2 ≈ E[s²]. Never NaN: s1 ≤ 0 or s2 ≤ 0 give s0 = 0,
  /// σ = √(max(s2, 0)/2); non-finite input gives zeros.
  RiceEstimate invert(double s1, double s2) const;
  /// ρ for a moment ratio g (the clamps described above).
  double rho_from_ratio(double g) const;

 private:
  std::vector<double> rho_;
  std::vector<double> g_;  // strictly decreasing
  double tail_offset_ = 0.5;
};

/// The shared table (built on first use; immutable afterwards).
const RiceInverter& rice_inverter();

}  // namespace trackgrasp::tracking

#pragma once
// Private: the coordinated-turn integrals shared by `ctrv` and `imm`, exposed for the tests.
//
// Over T seconds at turn rate ω, a velocity of constant magnitude rotates by a = ωT and the
// displacement is ∫₀ᵀ R(ωt) dt · v = [S, −C; C, S] v with
//   S = sin(ωT)/ω,  C = (1 − cos ωT)/ω = 2 sin²(ωT/2)/ω,
// and their ω-derivatives dS = (T cos ωT − S)/ω, dC = (T sin ωT − C)/ω.
// For |ωT| < kTurnSeriesLimit the closed forms lose digits (0/0 at ω = 0); there the Taylor
// series in a = ωT is used: S = T(1 − a²/6 + a⁴/120), C = T(a/2 − a³/24 + a⁵/720),
// dS = T²(−a/3 + a³/30), dC = T²(1/2 − a²/8 + a⁴/144) (truncation error < a⁶/5040 relative,
// i.e. < 2·10⁻¹⁶ at the limit). At ω = 0 exactly: S = T, C = 0, dS = 0, dC = T²/2.
#include <cmath>

namespace trackgrasp::tracking::detail {

inline constexpr double kTurnSeriesLimit = 1e-2;

struct TurnCoefficients {
  double S = 0.0, C = 0.0, dS = 0.0, dC = 0.0;
  double cos_a = 1.0, sin_a = 0.0;  // of a = ωT
};

inline TurnCoefficients turn_coefficients(double omega, double T) {
  TurnCoefficients c;
  const double a = omega * T;
  c.cos_a = std::cos(a);
  c.sin_a = std::sin(a);
  if (std::abs(a) < kTurnSeriesLimit) {
    const double a2 = a * a;
    c.S = T * (1.0 - a2 / 6.0 + a2 * a2 / 120.0);
    c.C = T * a * (0.5 - a2 / 24.0 + a2 * a2 / 720.0);
    c.dS = T * T * a * (-1.0 / 3.0 + a2 / 30.0);
    c.dC = T * T * (0.5 - a2 / 8.0 + a2 * a2 / 144.0);
  } else {
    const double h = std::sin(0.5 * a);
    c.S = c.sin_a / omega;
    c.C = 2.0 * h * h / omega;
    c.dS = (T * c.cos_a - c.S) / omega;
    c.dC = (T * c.sin_a - c.C) / omega;
  }
  return c;
}

/// ψ wrapped to [−π, π).
inline double wrap_angle(double psi) {
  constexpr double kPi = 3.14159265358979323846;
  if (psi >= -kPi && psi < kPi) return psi;
  const double w = std::fmod(psi + kPi, 2.0 * kPi);
  return (w < 0.0 ? w + 2.0 * kPi : w) - kPi;
}

}  // namespace trackgrasp::tracking::detail

#pragma once
// Private: the α-β-γ gains from the fading-memory parameter θ, exposed for the tests.
namespace trackgrasp::tracking::detail {

/// Gains of the update  p += α ε,  v += (β/T) ε,  a += (γ/T²) ε  (ε = z − predicted p).
struct AbgGains {
  double alpha = 0.0;
  double beta = 0.0;
  double gamma = 0.0;
};

/// Fading-memory (critically damped) gains for θ ∈ (0, 1): α = 1 − θ³,
/// β = 1.5 (1 − θ)² (1 + θ), γ = (1 − θ)³. See abg_filter.cpp for the derivation.
AbgGains abg_gains_from_theta(double theta);

}  // namespace trackgrasp::tracking::detail

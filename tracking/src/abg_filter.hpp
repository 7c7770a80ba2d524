#pragma once
// Private: the α-β-γ gains from the fading-memory parameter θ, for the paper filter's altitude
// and the tests. The estimator and its derivation: core/alpha_beta_gamma.hpp.
#include "trackgrasp/core/alpha_beta_gamma.hpp"

namespace trackgrasp::tracking::detail {

using core::AbgGains;
using core::abg_gains_from_theta;

}  // namespace trackgrasp::tracking::detail

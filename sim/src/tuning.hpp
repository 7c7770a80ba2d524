#pragma once
// Private: the parameter grids filter-eval tunes the baselines over, per (speed, σ) cell
// (filter_eval.hpp). A grid lists the values of each parameter; the candidates are their
// Cartesian product. The measurement noise parameter r_m is not searched: it is set to the
// cell's σ (the noise the cell was generated with), which every tuned filter may know.
#include <string>
#include <utility>
#include <vector>

#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::sim::detail {

/// Every candidate parameter set for `filter` in a cell of noise σ. Empty for a filter that is
/// not tuned (`best`: it runs with its defaults). Deterministic order.
std::vector<tracking::FilterParams> tuning_candidates(const std::string& filter, double sigma_m);

/// "k=v;k=v" (shortest round-trip numbers), "" for the defaults.
std::string params_text(const tracking::FilterParams& p);

}  // namespace trackgrasp::sim::detail

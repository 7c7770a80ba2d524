// The tuning grids of filter-eval (tuning.hpp). The ranges bracket each filter's best value
// on every cell of the grid: a chosen value at the edge of its range is a sign that
// the range should grow (filter-eval's tuned_params.csv shows the choices).
#include "tuning.hpp"

#include <algorithm>
#include <map>

#include "trackgrasp/core/csv.hpp"

namespace trackgrasp::sim::detail {
namespace {

using Grid = std::vector<std::pair<std::string, std::vector<double>>>;

Grid grid_for(const std::string& filter) {
  if (filter == "abg")
    return {{"theta", {0.7, 0.75, 0.8, 0.84, 0.87, 0.9, 0.92, 0.94, 0.96, 0.97}}};
  if (filter == "cv") return {{"q", {1e-4, 3e-4, 1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3}}};
  if (filter == "ca") return {{"q", {1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0}}};
  if (filter == "ctrv")
    return {{"q_a", {1e-6, 1e-5, 1e-4, 1e-3, 1e-2}}, {"q_w", {0.01, 0.03, 0.1, 0.3, 1.0, 3.0}}};
  if (filter == "imm")
    return {{"q_cv", {1e-5, 1e-4, 1e-3, 0.01}},
            {"q_a", {1e-5, 1e-4, 1e-3, 0.01}},
            {"q_w", {0.1, 0.3, 1.0, 3.0}},
            {"p_stay", {0.95, 0.98, 0.995}}};
  if (filter == "paper") return {{"transition_width", {0.02, 0.035, 0.05, 0.1, 0.2}}};
  return {};
}

bool takes_r_m(const std::string& filter) {
  return filter == "cv" || filter == "ca" || filter == "ctrv" || filter == "imm";
}

}  // namespace

std::vector<tracking::FilterParams> tuning_candidates(const std::string& filter, double sigma_m) {
  const Grid grid = grid_for(filter);
  if (grid.empty()) return {};
  std::vector<tracking::FilterParams> out(1);
  if (takes_r_m(filter)) out[0]["r_m"] = std::max(sigma_m, 5e-4);  // r_m must be > 0
  for (const auto& [key, values] : grid) {
    std::vector<tracking::FilterParams> next;
    next.reserve(out.size() * values.size());
    for (const auto& base : out) {
      for (const double v : values) {
        tracking::FilterParams p = base;
        p[key] = v;
        next.push_back(std::move(p));
      }
    }
    out = std::move(next);
  }
  return out;
}

std::string params_text(const tracking::FilterParams& p) {
  std::string s;
  for (const auto& [k, v] : p) {
    s += (s.empty() ? "" : ";") + k + "=" + core::shortest_text(v);
  }
  return s;
}

}  // namespace trackgrasp::sim::detail

#pragma once
// A named parameter set of scenarios/params/ as --set overrides, for the sim tests (they link
// trackgrasp::sim; test_support itself links only core).
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::testing {

/// scenarios/params/`set`'s overrides (sim::parameter_set_overrides), then `sets` after them
/// (so that they win, as a user's --set does).
inline std::vector<std::string> with_parameter_set(const std::string& set,
                                                   const std::vector<std::string>& sets = {}) {
  std::vector<std::string> all =
      sim::parameter_set_overrides(repo_scenario("params/" + set).string());
  all.insert(all.end(), sets.begin(), sets.end());
  return all;
}

}  // namespace trackgrasp::testing

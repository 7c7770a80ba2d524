#pragma once
// What this binary is: the project's version and the git commit it was built from (written at
// build time by cmake/BuildInfo.cmake; "<sha>-dirty" when tracked files differed from the
// commit, "unknown" outside a git checkout). Sweeps and runs record both (provenance).
#include <string_view>

namespace trackgrasp::core {

std::string_view version();     // e.g. "0.1.0"
std::string_view git_commit();  // 40 hex digits, optionally "-dirty", or "unknown"

}  // namespace trackgrasp::core

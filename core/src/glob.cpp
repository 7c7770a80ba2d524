#include "trackgrasp/core/glob.hpp"

#include <glob.h>

#include <algorithm>

namespace trackgrasp::core {

std::vector<std::filesystem::path> expand_glob(const std::string& pattern) {
  std::vector<std::filesystem::path> out;
  glob_t g{};
  // No GLOB_NOCHECK: a pattern that matches nothing yields nothing, not the pattern itself.
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0) {
    out.reserve(g.gl_pathc);
    for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  }
  ::globfree(&g);
  // glob(3) sorts by the locale's collation; sort by bytes so the order is the same everywhere.
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.native() < b.native(); });
  return out;
}

}  // namespace trackgrasp::core

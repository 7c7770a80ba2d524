#include "cli_parse.hpp"

#include <charconv>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::apps {
namespace {
template <typename T>
bool parse_whole(const std::string& s, T& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && !s.empty();
}
}  // namespace

Size parse_size(const std::string& text, const std::string& flag) {
  const auto x = text.find('x');
  Size s;
  if (x == std::string::npos || !parse_whole(text.substr(0, x), s.width) ||
      !parse_whole(text.substr(x + 1), s.height))
    throw core::Error(flag, text, "expected WxH, e.g. 256x256");
  if (s.width <= 0 || s.height <= 0)
    throw core::Error(flag, text, "expected a positive width and height");
  return s;
}

Range parse_range(const std::string& text, const std::string& flag) {
  const auto c = text.find(':');
  Range r;
  if (c == std::string::npos || !parse_whole(text.substr(0, c), r.first) ||
      !parse_whole(text.substr(c + 1), r.last) || r.first < 0 || r.first > r.last)
    throw core::Error(flag, text, "expected A:B with 0 ≤ A ≤ B");
  return r;
}

int parse_int(const std::string& text, const std::string& flag) {
  int v = 0;
  if (!parse_whole(text, v)) throw core::Error(flag, text, "expected a whole number");
  return v;
}

tracking::FilterParams parse_filter_params(const std::vector<std::string>& items) {
  tracking::FilterParams p;
  for (const auto& kv : items) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw core::Error("--param", kv, "expected NAME=VALUE");
    const std::string value = kv.substr(eq + 1);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size())
      throw core::Error("--param", kv, "expected a number after '='");
    p[kv.substr(0, eq)] = v;
  }
  return p;
}

std::vector<std::string> with_parameter_sets(const std::vector<std::string>& params,
                                             const std::vector<std::string>& sets) {
  std::vector<std::string> out;
  for (const std::string& file : params) {
    const std::vector<std::string> items = sim::parameter_set_overrides(file);
    // A key no scenario has is the set's mistake: named against its file, not the scenario.
    try {
      sim::load_sim_scenario("default", items);
    } catch (const core::Error& e) {
      if (e.expected().rfind("unknown key", 0) == 0)
        throw core::Error(file, e.field(), e.expected());
    }
    out.insert(out.end(), items.begin(), items.end());
  }
  out.insert(out.end(), sets.begin(), sets.end());
  return out;
}

}  // namespace trackgrasp::apps

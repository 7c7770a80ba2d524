#pragma once
// Small, strict parsers for flag values; each throws core::Error naming the flag.
#include <cstdint>
#include <string>
#include <vector>

#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::apps {

struct Size {
  int width = 0;
  int height = 0;
};
struct Range {
  std::int64_t first = 0;
  std::int64_t last = 0;
};

/// "WxH" with both positive, e.g. "256x256".
Size parse_size(const std::string& text, const std::string& flag);
/// "A:B" with A ≤ B, both ≥ 0.
Range parse_range(const std::string& text, const std::string& flag);
/// A whole decimal number, nothing else.
int parse_int(const std::string& text, const std::string& flag);
/// The overrides of the --params files (sim::parameter_set_overrides, in the files' order)
/// followed by the --set items, which therefore win.
std::vector<std::string> with_parameter_sets(const std::vector<std::string>& params,
                                             const std::vector<std::string>& sets);
/// --param NAME=VALUE items as filter parameters; throws core::Error("--param", item, ...).
tracking::FilterParams parse_filter_params(const std::vector<std::string>& items);

}  // namespace trackgrasp::apps

// Measurement CSVs (`trackgrasp filter --in`, tracking/measurement_csv.hpp): the bytes are the
// file's text. core::Error is the only acceptable outcome of bad input; accepted rows are in
// time order with finite positions, and a filter runs over them without a sanitizer report.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/filter.hpp"
#include "trackgrasp/tracking/measurement_csv.hpp"

namespace tg = trackgrasp;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 65536) return 0;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<tg::tracking::TimedMeasurement> rows;
  try {
    rows = tg::tracking::read_measurement_csv(in, "fuzz.csv");
  } catch (const tg::core::Error&) {
    return 0;
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0 && rows[i].t < rows[i - 1].t) std::abort();
    if (!std::isfinite(rows[i].t_s)) std::abort();
    if (rows[i].p_W && !rows[i].p_W->allFinite()) std::abort();
  }
  // The accepted rows through a filter, as `trackgrasp filter` does (cv: cheap, exercises the
  // time handling: equal times, long gaps, huge coordinates).
  try {
    auto filter = tg::tracking::make_filter("cv", {});
    for (const auto& m : rows) {
      filter->update(m.t, m.p_W);
      (void)filter->predict(m.t + tg::core::seconds_to_ticks(0.35));
    }
  } catch (const tg::core::Error&) {
  }
  return 0;
}

#pragma once
// Measurement files for the filters, and what `trackgrasp filter` does with them.
//
// Input CSV (header required, columns in this order): `t_s,x_m,y_m,z_m` — the capture time of
// each measurement in seconds, rows in non-decreasing time, x/y/z all empty = "no measurement".
// Output CSV: `t_s,t_pred_s,x_m,y_m,z_m,vx_mps,vy_mps,heading_rad,curvature_1pm`, one row per
// input row: the prediction made after that row of the position at t_pred_s = t_s + horizon.
// Before a filter has seen a measurement its prediction cells are empty.
//
// Errors name the file, the line and the field ("meas.csv: line 7, x_m: not a number"); a
// failed run leaves no output file (written to a temporary name and renamed at the end).
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/ticks.hpp"
#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::tracking {

struct TimedMeasurement {
  core::Ticks t = 0;  // capture time, rounded to the nearest tick
  double t_s = 0.0;   // as written in the file (kept for the output's first column)
  std::optional<core::Vec3> p_W;
};

/// Bounds checked while reading, before the rows or a line are stored: 4·10⁶ rows (18.5 h of
/// 60 Hz measurements) and 4096 characters a line (a row is about 60).
inline constexpr std::size_t kMaxMeasurementRows = 4'000'000;
inline constexpr std::size_t kMaxMeasurementLineBytes = 4096;

/// Reads and validates a measurement CSV. Throws core::Error(file, "line N, field", expected).
std::vector<TimedMeasurement> read_measurement_csv(const std::filesystem::path& file);
/// The same from a stream (the text of a file); errors name `file`. `max_rows` lowers the row
/// bound (tests).
std::vector<TimedMeasurement> read_measurement_csv(std::istream& in, const std::string& file,
                                                   std::size_t max_rows = kMaxMeasurementRows);

/// Runs `filter` over `rows`, predicting `horizon_s` ahead after each, and writes the output CSV
/// atomically to `out`.
void run_filter_to_csv(TrackingFilter& filter, const std::vector<TimedMeasurement>& rows,
                       double horizon_s, const std::filesystem::path& out);

}  // namespace trackgrasp::tracking

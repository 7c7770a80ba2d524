#include "trackgrasp/tracking/measurement_csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <sstream>
#include <system_error>

#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::tracking {
namespace {

constexpr const char* kInputHeader = "t_s,x_m,y_m,z_m";
constexpr const char* kOutputHeader =
    "t_s,t_pred_s,x_m,y_m,z_m,vx_mps,vy_mps,heading_rad,curvature_1pm";

/// std::getline that stops at kMaxMeasurementLineBytes: a file without newlines must not be
/// read into one string of its whole size. False at the end of the input.
bool read_line(std::istream& in, std::string& line, const std::string& file, int n) {
  line.clear();
  if (in.peek() == std::char_traits<char>::eof()) return false;
  for (int c = in.get(); c != std::char_traits<char>::eof() && c != '\n'; c = in.get()) {
    if (line.size() == kMaxMeasurementLineBytes)
      throw core::Error(
          file, "line " + std::to_string(n),
          "a line of at most " + std::to_string(kMaxMeasurementLineBytes) + " characters");
    line.push_back(static_cast<char>(c));
  }
  return true;
}

}  // namespace

std::vector<TimedMeasurement> read_measurement_csv(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw core::Error(file, "", "is a folder, expected a measurement CSV");
  std::ifstream in(path);
  if (!in) throw core::Error(file, "", "cannot open (no such file or not readable)");
  return read_measurement_csv(in, file);
}

std::vector<TimedMeasurement> read_measurement_csv(std::istream& in, const std::string& file,
                                                   std::size_t max_rows) {
  std::string line;
  if (!read_line(in, line, file, 1))
    throw core::Error(file, "line 1", "expected the header " + std::string(kInputHeader));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kInputHeader)
    throw core::Error(file, "line 1", "expected the header " + std::string(kInputHeader));
  static constexpr const char* kFields[4] = {"t_s", "x_m", "y_m", "z_m"};
  std::vector<TimedMeasurement> rows;
  for (int n = 2; read_line(in, line, file, n); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string at = "line " + std::to_string(n);
    if (rows.size() >= max_rows)
      throw core::Error(file, at, "at most " + std::to_string(max_rows) + " measurement rows");
    const auto cells = core::split_csv_line(line);
    if (cells.size() != 4)
      throw core::Error(file, at,
                        "expected 4 columns t_s,x_m,y_m,z_m, got " + std::to_string(cells.size()));
    TimedMeasurement m;
    m.t_s = core::parse_csv_number(cells[0], file, at + ", t_s");
    if (std::abs(m.t_s) > 1e7) throw core::Error(file, at + ", t_s", "expected |t| ≤ 1e7 s");
    m.t = core::seconds_to_ticks(m.t_s);
    if (!rows.empty() && m.t < rows.back().t)
      throw core::Error(file, at + ", t_s", "time goes backwards (rows must be in time order)");
    const int empty = static_cast<int>(cells[1].empty()) + static_cast<int>(cells[2].empty()) +
                      static_cast<int>(cells[3].empty());
    if (empty == 3) {
      rows.push_back(m);
      continue;
    }
    if (empty != 0) throw core::Error(file, at, "x_m, y_m, z_m must all be given or all be empty");
    core::Vec3 p;
    for (int k = 0; k < 3; ++k)
      p[k] = core::parse_csv_number(cells[static_cast<std::size_t>(k + 1)], file,
                                    at + ", " + kFields[k + 1]);
    m.p_W = p;
    rows.push_back(m);
  }
  return rows;
}

void run_filter_to_csv(TrackingFilter& filter, const std::vector<TimedMeasurement>& rows,
                       double horizon_s, const std::filesystem::path& out_path) {
  if (!std::isfinite(horizon_s) || horizon_s < 0.0 || horizon_s > 60.0)
    throw core::Error("--horizon", std::to_string(horizon_s), "expected 0..60 s");
  const core::Ticks horizon = core::seconds_to_ticks(horizon_s);
  core::AtomicFile out(out_path);
  out.stream() << kOutputHeader << '\n';
  for (const auto& m : rows) {
    filter.update(m.t, m.p_W);
    const FilterOutput p = filter.predict(m.t + horizon);
    core::write_shortest(out.stream(), m.t_s);
    out.stream() << ',';
    core::write_shortest(out.stream(), m.t_s + horizon_s);
    if (!p.initialised) {
      out.stream() << ",,,,,,,\n";
      continue;
    }
    for (const double v :
         {p.p_W.x(), p.p_W.y(), p.p_W.z(), p.v_W.x(), p.v_W.y(), p.heading_rad, p.curvature_1pm}) {
      out.stream() << ',';
      core::write_shortest(out.stream(), v);
    }
    out.stream() << '\n';
  }
  out.commit();
}

}  // namespace trackgrasp::tracking

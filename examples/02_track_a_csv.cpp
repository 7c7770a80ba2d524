// Example 2: a tracking filter over measured positions. Reads a measurement CSV
// (t_s,x_m,y_m,z_m; empty x,y,z = no measurement this cycle) — or, with no argument, makes one:
// a train at 20 cm/s round a 0.15 m circle with 2 mm noise — runs a filter (`best` by default;
// any name make_filter knows) and prints its RMS error 0.35 s ahead (the paper's 15-cycle
// latency + 0.1 s look-ahead) against the measurements that arrive then.
//
//     02_track_a_csv meas.csv ctrv
#include <cmath>
#include <cstdio>
#include <exception>
#include <random>
#include <sstream>
#include <string>
#include <trackgrasp/tracking/filter.hpp>
#include <trackgrasp/tracking/measurement_csv.hpp>
#include <vector>

namespace {

// 60 s at 60 Hz of a point going round a circle of radius 0.15 m at 0.2 m/s, σ 2 mm per axis.
std::string circle_csv() {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::ostringstream csv;
  csv << "t_s,x_m,y_m,z_m\n";
  for (int k = 0; k < 3600; ++k) {
    const double t = k / 60.0, phi = 0.2 * t / 0.15;
    csv << t << ',' << 0.6 + 0.15 * std::cos(phi) + noise(rng) << ','
        << 0.15 * std::sin(phi) + noise(rng) << ',' << 0.04 << '\n';
  }
  return csv.str();
}

}  // namespace

int main(int argc, char** argv) try {
  using namespace trackgrasp;
  std::vector<tracking::TimedMeasurement> rows;
  if (argc > 1) {
    rows = tracking::read_measurement_csv(argv[1]);
  } else {
    std::istringstream in(circle_csv());
    rows = tracking::read_measurement_csv(in, "circle");
  }
  const std::string name = argc > 2 ? argv[2] : "best";
  auto filter = tracking::make_filter(name);
  const core::Ticks horizon = core::seconds_to_ticks(0.35);
  double sum2 = 0.0;
  int n = 0;
  std::size_t ahead = 0;  // the first row at or after t + horizon
  for (std::size_t i = 0; i < rows.size(); ++i) {
    filter->update(rows[i].t, rows[i].p_W);
    const tracking::FilterOutput p = filter->predict(rows[i].t + horizon);
    while (ahead < rows.size() && rows[ahead].t < rows[i].t + horizon) ++ahead;
    if (!p.initialised || ahead == rows.size() || !rows[ahead].p_W || rows[i].t_s < 10.0) continue;
    sum2 += (p.p_W - *rows[ahead].p_W).squaredNorm();
    ++n;
  }
  if (n == 0) throw std::runtime_error("no prediction could be scored (fewer than 10 s of data?)");
  const double rms_mm = 1e3 * std::sqrt(sum2 / n);
  std::printf("%s: %zu rows, %d predictions scored after 10 s, RMS 0.35 s ahead %.2f mm\n",
              name.c_str(), rows.size(), n, rms_mm);
  return rms_mm < 50.0 ? 0 : 1;  // the built-in circle: every filter tracks it within 5 cm
} catch (const std::exception& e) {
  std::fprintf(stderr, "02_track_a_csv: %s\n", e.what());
  return 2;
}

// `trackgrasp bench sim` (sim_report.hpp).
#include "bench/sim_report.hpp"

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/machine_info.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::bench {

SimReport run_sim_bench(const SimBenchOptions& o, std::ostream* progress) {
  SimReport r;
  r.cpu_model = cpu_model();
  r.utc = utc_now_iso8601();
  r.version = trackgrasp_version();
  r.load_average = load_average_1min();
  const double duration = o.quick ? 10.0 : o.duration_s;
  const int runs = o.quick ? 1 : std::max(1, o.runs);
  struct Mode {
    const char* name;
    const char* mode;
    double target;
    std::vector<std::string> sets;
  };
  // render+cal: the render mode with scenarios/render.yaml's bias calibration, its synthetic
  // lap after 1 m of tracking so that the quick run (10 s) has it too.
  const std::vector<Mode> modes = {
      {"model", "model", 500.0, {}},
      {"render", "render", 5.0, {}},
      {"render+cal", "render", 5.0, {"oracle.bias_synthesis=true", "sim.bias_calibrate_after_m=1"}},
      {"perfect", "perfect", 500.0, {}}};
  for (const Mode& m : modes) {
    std::vector<std::string> sets = {std::string("mode=") + m.mode,
                                     "duration=" + fmt("%.17g", duration)};
    sets.insert(sets.end(), m.sets.begin(), m.sets.end());
    const sim::SimScenario s = sim::load_sim_scenario("default", sets);
    std::vector<double> walls;
    SimBenchRecord rec;
    for (int i = 0; i < runs; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const sim::ArmRunResult res = sim::run_arm(s.run);
      walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      rec.success = res.summary.success;
    }
    std::sort(walls.begin(), walls.end());
    rec.mode = m.name;
    rec.sim_s = duration;
    rec.wall_s_median = walls[walls.size() / 2];
    rec.wall_s_min = walls.front();
    rec.wall_s_max = walls.back();
    rec.ratio = duration / rec.wall_s_median;
    rec.target = m.target;
    rec.met = rec.ratio >= m.target;
    r.records.push_back(rec);
    if (progress) *progress << "bench sim: " << m.name << " done\n";
  }
  return r;
}

void print_sim_table(const SimReport& r, std::ostream& out) {
  out << "closed loop (trackgrasp sim, default scenario), one thread\n"
      << "mode      sim s   wall s median [min..max]      sim/wall   target   grasped\n";
  for (const auto& x : r.records)
    out << x.mode << std::string(10 - std::min<std::size_t>(10, x.mode.size()), ' ')
        << fmt("%5.1f", x.sim_s) << "   " << fmt("%.4f", x.wall_s_median) << " ["
        << fmt("%.4f", x.wall_s_min) << ".." << fmt("%.4f", x.wall_s_max) << "]   "
        << fmt("%8.0fx", x.ratio) << "   >= " << fmt("%.0fx", x.target)
        << (x.met ? " met" : " MISSED") << "   " << (x.success ? "yes" : "no") << "\n";
  out << "machine: " << r.cpu_model << ", load average " << fmt("%.2f", r.load_average) << "\n";
}

std::string sim_report_json(const SimReport& r) {
  nlohmann::ordered_json j;
  j["benchmark"] = "sim";
  j["version"] = r.version;
  j["utc"] = r.utc;
  j["machine"] = {{"cpu_model", r.cpu_model}, {"load_average_1min", r.load_average}};
  j["records"] = nlohmann::ordered_json::array();
  for (const auto& x : r.records)
    j["records"].push_back({{"mode", x.mode},
                            {"sim_s", x.sim_s},
                            {"wall_s_median", x.wall_s_median},
                            {"wall_s_min", x.wall_s_min},
                            {"wall_s_max", x.wall_s_max},
                            {"sim_over_wall", x.ratio},
                            {"target_sim_over_wall", x.target},
                            {"met", x.met},
                            {"grasped", x.success}});
  return j.dump(2) + "\n";
}

}  // namespace trackgrasp::bench

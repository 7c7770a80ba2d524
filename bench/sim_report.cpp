// `trackgrasp bench sim` (sim_report.hpp).
#include "bench/sim_report.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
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
  // One core (the measure): llvmpipe rasterises on the calling thread unless the caller
  // asked for threads. Set before this process makes its first GL context (llvmpipe reads it
  // once); a value already in the environment is kept.
  setenv("LP_NUM_THREADS", "0", 0);
  if (const char* lp = std::getenv("LP_NUM_THREADS")) r.lp_num_threads = lp;
  const double duration = o.quick ? 10.0 : o.duration_s;
  const int runs = o.quick ? 1 : std::max(1, o.runs);
  struct Mode {
    const char* name;
    const char* scenario;  // a built-in one (sim/scenario.hpp)
    const char* mode;
    double target;
    std::vector<std::string> sets;
  };
  // The render mode on the committed render scenario (scenarios/render.yaml, built in: parked
  // tracking, the honest host, its bias lap once 2 m are tracked): render; drawing every frame
  // whole (vision.render_window: false, what the loop did before the windowed rendering; the
  // same centroids): render-whole; with the oracle's ego-motion mask (a second render of the
  // scene without the train each cycle: what that oracle costs): render+ego. render-hover: the
  // default scenario in the render mode, the arm hovering over the train (the host loses the train
  // there and draws whole frames more often). The references have no target.
  const std::vector<Mode> modes = {
      {"model", "default", "model", 500.0, {}},
      {"render-whole", "render", "render", 0.0, {"vision.render_window=false"}},
      {"render", "render", "render", 30.0, {}},
      {"render+ego", "render", "render", 0.0, {"oracle.ego_render=true"}},
      {"render-hover", "default", "render", 0.0, {}},
      {"perfect", "default", "perfect", 500.0, {}}};
  for (const Mode& m : modes) {
    std::vector<std::string> sets = {std::string("mode=") + m.mode,
                                     "duration=" + fmt("%.17g", duration)};
    sets.insert(sets.end(), m.sets.begin(), m.sets.end());
    const sim::SimScenario s = sim::load_sim_scenario(m.scenario, sets);
    std::vector<std::pair<double, sim::LoopTimes>> walls;
    SimBenchRecord rec;
    for (int i = 0; i < runs; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const sim::ArmRunResult res = sim::run_arm(s.run);
      walls.emplace_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), res.times);
      rec.success = res.summary.success;
    }
    std::sort(walls.begin(), walls.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    rec.mode = m.name;
    rec.sim_s = duration;
    rec.wall_s_median = walls[walls.size() / 2].first;
    rec.times = walls[walls.size() / 2].second;
    rec.wall_s_min = walls.front().first;
    rec.wall_s_max = walls.back().first;
    rec.ratio = duration / rec.wall_s_median;
    rec.target = m.target;
    rec.met = rec.ratio >= m.target;
    r.records.push_back(rec);
    if (progress) *progress << "bench sim: " << m.name << " done\n";
  }
  return r;
}

namespace {
std::string padded(const std::string& s, std::size_t width, bool right) {
  const std::string pad(width - std::min(width, s.size()), ' ');
  return right ? pad + s : s + pad;
}
}  // namespace

std::vector<CycleShare> cycle_breakdown_us(const SimBenchRecord& x) {
  const sim::LoopTimes& t = x.times;
  const double n = static_cast<double>(std::max<std::int64_t>(1, t.vision_cycles));
  const auto us = [&](double s) { return 1e6 * s / n; };
  const sim::RenderVisionTimes r = t.render.value_or(sim::RenderVisionTimes{});  // model: zeros
  std::vector<CycleShare> v = {{"scene_render", us(r.scene_gl_s)},
                               {"ego_render", us(r.ego_gl_s)},
                               {"readback", us(r.scene_readback_s + r.ego_readback_s)},
                               {"sensor", us(r.scene_sensor_s + r.ego_sensor_s)},
                               {"window_mask", us(r.mask_s)},
                               {"pipe", us(r.pipe_s)},
                               {"repair", us(r.repair_s)}};
  double parts = 0.0;
  for (const CycleShare& p : v) parts += p.us;
  // The cameras' own bookkeeping (the model mode: all of its vision).
  v.push_back({"vision_other", us(t.vision_s) - parts});
  v.push_back({"host", us(t.host_s)});
  v.push_back({"bias_lap", us(t.bias_lap_s)});
  v.push_back({"arm", us(t.arm_s)});
  // The rest of the run's measured wall time (the loop's bookkeeping, and run_arm's call and
  // return around its own total_s), so that the parts add up to the "total" reported.
  v.push_back(
      {"other", us(x.wall_s_median - t.setup_s - t.vision_s - t.host_s - t.bias_lap_s - t.arm_s)});
  v.push_back({"setup", us(t.setup_s)});
  return v;
}

void print_sim_table(const SimReport& r, std::ostream& out) {
  out << "closed loop (trackgrasp sim; render, render-whole, render+ego: the built-in render "
         "scenario, the others the default one), one thread\n"
      << "mode          sim s   wall s median [min..max]      sim/wall   target   grasped\n";
  for (const auto& x : r.records)
    out << padded(x.mode, 14, false) << fmt("%5.1f", x.sim_s) << "   "
        << fmt("%.4f", x.wall_s_median) << " [" << fmt("%.4f", x.wall_s_min) << ".."
        << fmt("%.4f", x.wall_s_max) << "]   " << fmt("%8.1fx", x.ratio) << "   "
        << (x.target > 0 ? ">= " + fmt("%.0fx", x.target) + (x.met ? " met" : " MISSED")
                         : std::string("(reference)"))
        << "   " << (x.success ? "yes" : "no") << "\n";
  out << "\nus per vision cycle, the median run (setup: once per run, spread over its cycles)\n"
      << padded("part", 14, false);
  std::vector<std::vector<CycleShare>> cols;
  for (const auto& x : r.records) {
    out << padded(x.mode, 12, true);
    cols.push_back(cycle_breakdown_us(x));
  }
  out << "\n";
  const std::size_t parts = cols.empty() ? 0 : cols.front().size();
  for (std::size_t i = 0; i < parts; ++i) {
    out << padded(cols.front()[i].name, 14, false);
    for (const auto& col : cols) out << fmt("%12.1f", col[i].us);
    out << "\n";
  }
  out << padded("total", 14, false);
  for (const auto& x : r.records)
    out << fmt("%12.1f", 1e6 * x.wall_s_median /
                             static_cast<double>(std::max<std::int64_t>(1, x.times.vision_cycles)));
  out << "\n" << padded("pixels drawn", 14, false);
  for (const auto& x : r.records) {
    const double n = static_cast<double>(std::max<std::int64_t>(1, x.times.vision_cycles));
    const double px =
        x.times.render
            ? static_cast<double>(x.times.render->scene_pixels + x.times.render->ego_pixels) / n
            : 0.0;
    out << fmt("%12.0f", px);
  }
  out << "\n" << padded("repairs", 14, false);
  for (const auto& x : r.records)
    out << fmt("%12.0f", x.times.render ? static_cast<double>(x.times.render->repairs) : 0.0);
  out << "\nmachine: " << r.cpu_model << ", load average " << fmt("%.2f", r.load_average)
      << (r.lp_num_threads.empty() ? "" : ", LP_NUM_THREADS=" + r.lp_num_threads) << "\n";
}

std::string sim_report_json(const SimReport& r) {
  nlohmann::ordered_json j;
  j["benchmark"] = "sim";
  j["version"] = r.version;
  j["utc"] = r.utc;
  j["machine"] = {{"cpu_model", r.cpu_model},
                  {"load_average_1min", r.load_average},
                  {"lp_num_threads", r.lp_num_threads}};
  j["records"] = nlohmann::ordered_json::array();
  for (const auto& x : r.records) {
    nlohmann::ordered_json per_cycle;
    for (const CycleShare& p : cycle_breakdown_us(x)) per_cycle[p.name] = p.us;
    const double n = static_cast<double>(std::max<std::int64_t>(1, x.times.vision_cycles));
    per_cycle["total"] = 1e6 * x.wall_s_median / n;
    nlohmann::ordered_json rec = {{"mode", x.mode},
                                  {"sim_s", x.sim_s},
                                  {"wall_s_median", x.wall_s_median},
                                  {"wall_s_min", x.wall_s_min},
                                  {"wall_s_max", x.wall_s_max},
                                  {"sim_over_wall", x.ratio},
                                  {"target_sim_over_wall", x.target},
                                  {"met", x.met},
                                  {"grasped", x.success}};
    if (x.target <= 0) rec["reference"] = true;  // no target of its own
    rec["vision_cycles"] = x.times.vision_cycles;
    rec["us_per_cycle"] = per_cycle;  // the median run: cycle_breakdown_us
    if (x.times.render) {
      rec["pixels_drawn_per_cycle"] =
          static_cast<double>(x.times.render->scene_pixels + x.times.render->ego_pixels) / n;
      rec["repairs"] = x.times.render->repairs;
    }
    j["records"].push_back(rec);
  }
  return j.dump(2) + "\n";
}

}  // namespace trackgrasp::bench

// Example 4: one closed loop — the built-in default scenario (the paper's experiment: model
// vision, the `best` filter, 20 cm/s) or a scenario file, with KEY=VALUE overrides as for
// `trackgrasp sim --set` — and a plot of it: closed_loop.csv (time, the train's and the
// tool's x and y, the tool's height and the cross-track error) and closed_loop.gp, a gnuplot
// script that draws closed_loop.png from it (run `gnuplot closed_loop.gp`).
//
//     04_closed_loop                           # default scenario
//     04_closed_loop scenarios/render.yaml speed=0.3
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <trackgrasp/sim/arm_run.hpp>
#include <trackgrasp/sim/scenario.hpp>
#include <vector>

int main(int argc, char** argv) try {
  using namespace trackgrasp;
  const std::string scenario = argc > 1 ? argv[1] : "default";
  const std::vector<std::string> overrides(argv + std::min(argc, 2), argv + argc);
  const sim::SimScenario s = sim::load_sim_scenario(scenario, overrides);
  const sim::ArmRunResult r = sim::run_arm(s.run);
  std::ofstream csv("closed_loop.csv");
  csv << "t_s,train_x_m,train_y_m,tool_x_m,tool_y_m,tool_z_m,cross_mm\n";
  for (const sim::ArmRow& row : r.rows)
    csv << row.t_s << ',' << row.train_W.x() << ',' << row.train_W.y() << ','
        << row.actual_tool_W.x() << ',' << row.actual_tool_W.y() << ',' << row.actual_tool_W.z()
        << ',' << row.cross_mm << '\n';
  std::ofstream gp("closed_loop.gp");
  gp << "set terminal pngcairo size 1000,450\nset output 'closed_loop.png'\n"
        "set datafile separator ','\nset key autotitle columnhead\nset multiplot layout 1,2\n"
        "set title 'top view (m)'\nset size ratio -1\n"
        "plot 'closed_loop.csv' using 2:3 with lines title 'train', '' using 4:5 with lines "
        "title 'tool'\n"
        "set title 'tool height (m) and cross-track error (mm / 1000)'\nset size noratio\n"
        "plot 'closed_loop.csv' using 1:6 with lines title 'tool z', '' using 1:($7/1000) with "
        "lines title 'cross'\nunset multiplot\n";
  std::printf(
      "%s: %s; closure cross %.2f mm, jaws %.2f deg; wrote closed_loop.csv, closed_loop.gp\n",
      scenario.c_str(), r.summary.success ? "SUCCESS" : r.summary.failure_reason.c_str(),
      r.summary.closure_cross_mm, r.summary.closure_jaw_error_deg);
  return r.summary.success ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "04_closed_loop: %s\n", e.what());
  return 2;
}

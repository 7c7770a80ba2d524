// `trackgrasp filter`: run one tracking filter over a measurement CSV and write its predictions.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_parse.hpp"
#include "commands.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/filter.hpp"
#include "trackgrasp/tracking/measurement_csv.hpp"

namespace trackgrasp::apps {
namespace {

struct FilterFlags {
  std::string in, out, filter;
  double horizon_s = 0.35;
  std::vector<std::string> params;
};

void run(const FilterFlags& f) {
  // Everything is checked before the output is opened: a bad run writes nothing.
  auto filter = tracking::make_filter(f.filter, parse_filter_params(f.params));
  const auto rows = tracking::read_measurement_csv(f.in);
  tracking::run_filter_to_csv(*filter, rows, f.horizon_s, f.out);
  std::size_t valid = 0;
  for (const auto& r : rows) valid += r.p_W.has_value() ? 1 : 0;
  std::printf("filter %s: %zu rows (%zu measurements), horizon %.3f s, wrote %s\n",
              f.filter.c_str(), rows.size(), valid, f.horizon_s, f.out.c_str());
}

}  // namespace

void add_filter_command(CLI::App& app) {
  auto f = std::make_shared<FilterFlags>();
  std::string names;
  for (const auto& n : tracking::filter_names()) names += (names.empty() ? "" : ", ") + n;
  CLI::App* cmd = app.add_subcommand(
      "filter",
      "Run a tracking filter over measured 3-D positions and write, after every row, its\n"
      "prediction of the position H seconds later. Filters: " +
          names + ".");
  cmd->footer(
      "Input:  t_s,x_m,y_m,z_m (capture times in order; empty x,y,z = no measurement)\n"
      "Output: t_s,t_pred_s,x_m,y_m,z_m,vx_mps,vy_mps,heading_rad,curvature_1pm\n"
      "Examples:\n"
      "  trackgrasp filter --in meas.csv --filter ctrv --horizon 0.35 --out pred.csv\n"
      "  trackgrasp filter --in meas.csv --filter abg --param theta=0.85 --out pred.csv");
  cmd->add_option("--in", f->in, "Measurement CSV")->required();
  cmd->add_option("--out", f->out, "Prediction CSV (written atomically)")->required();
  cmd->add_option("--filter", f->filter, "Filter name")->required();
  cmd->add_option("--horizon", f->horizon_s, "Prediction horizon H in seconds")
      ->capture_default_str();
  cmd->add_option("--param", f->params, "Filter parameter NAME=VALUE, repeatable");
  cmd->callback([f] { run(*f); });
}

}  // namespace trackgrasp::apps

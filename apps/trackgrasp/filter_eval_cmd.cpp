// `trackgrasp filter-eval`: every tracking filter on the same trajectories (sim/): the tilted
// oval, or any scenario's track (`--track FILE`).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/filter_eval.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::apps {
namespace {

struct EvalFlags {
  std::string out;
  bool quick = false, z_noise = false, no_tune = false;
  std::vector<std::string> filters, cases, xy_omit;
  std::vector<double> speeds, sigmas;
  std::optional<int> seeds;
  std::optional<double> duration_s;
  std::string track_file;  // empty: the default tilted oval
};

void run(const EvalFlags& f) {
  sim::FilterEvalConfig c = f.quick ? sim::FilterEvalConfig::quick() : sim::FilterEvalConfig{};
  if (!f.filters.empty()) c.filters = f.filters;
  c.xy_omit = f.xy_omit;
  if (!f.cases.empty()) {
    c.cases.clear();
    for (const auto& n : f.cases) c.cases.push_back(sim::parse_case_name(n, "--cases", n));
  }
  if (!f.speeds.empty()) c.speeds_mps = f.speeds;
  if (!f.sigmas.empty()) c.sigmas_m = f.sigmas;
  if (f.seeds) c.seeds = *f.seeds;
  if (f.duration_s) c.duration_s = *f.duration_s;
  c.z_noise = f.z_noise;
  c.tune = !f.no_tune;
  if (!f.track_file.empty()) {  // errors name the file and the key (world.track...)
    c.world_track = world::load_track_params(f.track_file);
    c.track_source = f.track_file;
  }
  c.validate();  // before any work or output
  const sim::FilterEvalResult r = sim::run_filter_eval(c);
  const auto pngs = sim::write_filter_eval(r, f.out);
  std::printf(
      "filter-eval: %zu rows (%zu filters, %zu cases, %zu speeds, %zu sigmas, %d seeds, "
      "%.0f s each) -> %s/results.md, results.csv, tuned_params.csv\n",
      r.rows.size(), c.filters.size(), c.cases.size(), c.speeds_mps.size(), c.sigmas_m.size(),
      c.seeds, c.duration_s, f.out.c_str());
  if (pngs.empty()) {
    std::fprintf(stderr,
                 "filter-eval: gnuplot not found or failed: plot data and scripts (*.dat, *.gp) "
                 "written, PNGs not\n");
  } else {
    std::printf("filter-eval: %zu plots (arc_length.png, rice_histogram.png, xy_trajectory.png)\n",
                pngs.size());
  }
}

}  // namespace

void add_filter_eval_command(CLI::App& app) {
  auto f = std::make_shared<EvalFlags>();
  CLI::App* cmd = app.add_subcommand(
      "filter-eval",
      "Score every tracking filter on the same simulated oval (or --track) trajectories\n"
      "(10/20/30 cm/s, noise σ 2/5/10 mm, steady/reversal/dropout cases) at horizons 0.35 s\n"
      "and 0.1 s, and write the tables (CSV, markdown) and plots (arc length, Rice fit, XY).");
  cmd->footer(
      "Examples:\n"
      "  trackgrasp filter-eval --out eval/\n"
      "  trackgrasp filter-eval --out eval/ --quick\n"
      "  trackgrasp filter-eval --out eval/ --filters ctrv,best --speeds 0.3 --cases steady\n"
      "  trackgrasp filter-eval --out eval/ --quick --xy-omit paper\n"
      "  trackgrasp filter-eval --out eval/ --quick --track scenarios/default.yaml");
  cmd->add_option("--out", f->out, "Output directory (created if absent)")->required();
  cmd->add_flag("--quick", f->quick, "A small grid: 20 and 30 cm/s, σ 5 mm, 2 seeds, 30 s");
  cmd->add_option("--filters", f->filters, "Comma-separated filters (default: all)")
      ->delimiter(',');
  cmd->add_option("--xy-omit", f->xy_omit,
                  "Comma-separated filters the XY plot leaves out, e.g. paper (still evaluated)")
      ->delimiter(',');
  cmd->add_option("--cases", f->cases, "Comma-separated: steady, reversal, dropout")
      ->delimiter(',');
  cmd->add_option("--speeds", f->speeds, "Comma-separated train speeds, m/s")->delimiter(',');
  cmd->add_option("--sigmas", f->sigmas, "Comma-separated noise σ, m")->delimiter(',');
  cmd->add_option("--seeds", f->seeds, "Evaluation seeds per cell (default 3; seed 0 tunes)");
  cmd->add_option("--duration", f->duration_s, "Seconds per run (default 60)");
  cmd->add_flag("--z-noise", f->z_noise, "Also add noise along the track plane's normal");
  cmd->add_flag("--no-tune", f->no_tune, "Run the baselines at their defaults (no tuning)");
  cmd->add_option("--track", f->track_file,
                  "Scenario YAML whose world.track (only) to evaluate on, untilted; any kind, "
                  "closed or open (default: the 3°-tilted oval)");
  cmd->callback([f] { run(*f); });
}

}  // namespace trackgrasp::apps

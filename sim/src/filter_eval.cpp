// filter-eval's computation (filter_eval.hpp): trajectories, tuning, scoring, figure data.
#include "trackgrasp/sim/filter_eval.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/paper_filter.hpp"
#include "trackgrasp/tracking/rice.hpp"
#include "tuning.hpp"

namespace trackgrasp::sim {
namespace {

double rms_mm(double sum2, std::size_t n) {
  return n == 0 ? 0.0 : 1e3 * std::sqrt(sum2 / static_cast<double>(n));
}

/// Nearest-rank percentile of |values| (sorted copy), in mm.
double p95_mm(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size())));
  return 1e3 * v[std::max<std::size_t>(rank, 1) - 1];
}

EvalCase make_case(const FilterEvalConfig& c, EvalCaseKind kind, double speed, double sigma,
                   std::uint64_t seed) {
  EvalCase e;
  e.kind = kind;
  e.speed_mps = speed;
  e.sigma_m = sigma;
  e.seed = seed;
  e.z_noise = c.z_noise;
  e.duration_s = c.duration_s;
  e.correlation = c.correlation;
  return e;
}

double rms_of(tracking::TrackingFilter& f, const EvalRun& run, double horizon_s, double settle_s) {
  std::vector<std::vector<ErrorSample>> errors(1);
  score_filter(f, run, {horizon_s}, settle_s, errors);
  double sum2 = 0.0;
  for (const auto& e : errors[0]) sum2 += e.norm_m * e.norm_m;
  return errors[0].empty() ? std::numeric_limits<double>::infinity()
                           : sum2 / static_cast<double>(errors[0].size());
}

struct Cell {
  double speed, sigma;
};

}  // namespace

ErrorSummary summarise(const std::vector<ErrorSample>& errors) {
  ErrorSummary s;
  s.n = errors.size();
  if (errors.empty()) return s;
  double sum2 = 0, along2 = 0, cross2 = 0, vert2 = 0, zone2[3] = {0, 0, 0};
  std::vector<double> norm, along, cross;
  norm.reserve(errors.size());
  along.reserve(errors.size());
  cross.reserve(errors.size());
  for (const auto& e : errors) {
    sum2 += e.norm_m * e.norm_m;
    along2 += e.along_m * e.along_m;
    cross2 += e.cross_m * e.cross_m;
    vert2 += e.vertical_m * e.vertical_m;
    const int z = static_cast<int>(e.zone);
    zone2[z] += e.norm_m * e.norm_m;
    ++s.zone_n[z];
    norm.push_back(e.norm_m);
    along.push_back(std::abs(e.along_m));
    cross.push_back(std::abs(e.cross_m));
    s.max_mm = std::max(s.max_mm, 1e3 * e.norm_m);
    s.cross_max_mm = std::max(s.cross_max_mm, 1e3 * std::abs(e.cross_m));
  }
  s.rms_mm = rms_mm(sum2, s.n);
  s.along_rms_mm = rms_mm(along2, s.n);
  s.cross_rms_mm = rms_mm(cross2, s.n);
  s.vertical_rms_mm = rms_mm(vert2, s.n);
  for (int z = 0; z < 3; ++z) s.zone_rms_mm[z] = rms_mm(zone2[z], s.zone_n[z]);
  s.p95_mm = p95_mm(std::move(norm));
  s.along_p95_mm = p95_mm(std::move(along));
  s.cross_p95_mm = p95_mm(std::move(cross));
  return s;
}

void score_filter(tracking::TrackingFilter& filter, const EvalRun& run,
                  const std::vector<double>& horizons_s, double settle_s,
                  std::vector<std::vector<ErrorSample>>& errors) {
  if (errors.size() < horizons_s.size()) errors.resize(horizons_s.size());
  std::vector<core::Ticks> horizons;
  for (const double h : horizons_s) horizons.push_back(core::seconds_to_ticks(h));
  const core::Ticks settle = core::seconds_to_ticks(settle_s);
  filter.reset();
  for (const EvalSample& s : run.samples) {
    filter.update(s.t, s.meas_W);
    if (s.t < settle) continue;
    const double from = run.speed.distance_at(s.t);
    for (std::size_t h = 0; h < horizons.size(); ++h) {
      const core::Ticks target = s.t + horizons[h];
      if (!run.on_path(target)) continue;  // an open path: past where the run ended
      const tracking::FilterOutput out = filter.predict(target);
      const TruthPoint truth = run.truth_at(target);
      const Vec3 e = out.p_W - truth.p_W;
      ErrorSample es;
      es.norm_m = e.norm();
      es.along_m = e.dot(truth.tangent_W);
      es.cross_m = e.dot(truth.normal_W);
      es.vertical_m = e.dot(truth.up_W);
      es.zone = run.track.zone_between(from, truth.travelled_m);
      errors[h].push_back(es);
    }
  }
}

FilterEvalConfig FilterEvalConfig::quick() {
  FilterEvalConfig c;
  c.speeds_mps = {0.2, 0.3};
  c.sigmas_m = {0.005};
  c.seeds = 2;
  c.duration_s = 30.0;
  c.xy_speed_mps = 0.3;
  return c;
}

void FilterEvalConfig::validate() const {
  const auto names = tracking::filter_names();
  if (filters.empty()) throw core::Error("filter-eval", "filters", "at least one filter");
  for (const auto& f : filters) {
    if (std::find(names.begin(), names.end(), f) == names.end())
      tracking::make_filter(f);  // throws the standard "unknown filter" error
  }
  for (const auto& f : xy_omit)
    if (std::find(filters.begin(), filters.end(), f) == filters.end())
      throw core::Error("filter-eval", "xy-omit", "a filter that is evaluated, not '" + f + "'");
  if (cases.empty()) throw core::Error("filter-eval", "cases", "at least one case");
  if (speeds_mps.empty()) throw core::Error("filter-eval", "speeds", "at least one speed");
  if (sigmas_m.empty()) throw core::Error("filter-eval", "sigmas", "at least one σ");
  if (horizons_s.empty()) throw core::Error("filter-eval", "horizons", "at least one horizon");
  for (const double v : speeds_mps)
    if (!(v > 0.0 && v <= 5.0)) throw core::Error("filter-eval", "speeds", "speeds in (0, 5] m/s");
  for (const double v : sigmas_m)
    if (!(v >= 0.0 && v <= 0.5)) throw core::Error("filter-eval", "sigmas", "σ in [0, 0.5] m");
  for (const double v : horizons_s)
    if (!(v > 0.0 && v <= 5.0))
      throw core::Error("filter-eval", "horizons", "horizons in (0, 5] s");
  if (seeds < 1 || seeds > 1000) throw core::Error("filter-eval", "seeds", "1 to 1000 seeds");
  if (!(duration_s > 0.0 && duration_s <= 3600.0))
    throw core::Error("filter-eval", "duration", "a duration in (0, 3600] s");
  if (!(settle_s >= 0.0 && settle_s < duration_s))
    throw core::Error("filter-eval", "settle", "a settling time in [0, duration)");
  if (!(correlation >= 0.0 && correlation < 1.0))
    throw core::Error("filter-eval", "correlation", "a lag-one correlation in [0, 1)");
  if (!(figure_speed_mps > 0.0) || !(xy_speed_mps > 0.0) || !(figure_sigma_m >= 0.0) ||
      !(xy_sigma_m >= 0.0))
    throw core::Error("filter-eval", "figure case", "a positive speed and σ ≥ 0");
  if (!world_track) return;
  const std::string source = track_source.empty() ? "filter-eval" : track_source;
  const world::Track path = [&] {
    try {
      return world::Track(*world_track);
    } catch (const core::Error& e) {
      throw core::Error(source, "world.track." + e.field(), e.expected());
    }
  }();
  if (!path.closed()) {
    // Every run must score something: the fastest train reaches the end first, and must still
    // be on the path after settle_s plus the longest horizon.
    const double need_m = *std::max_element(speeds_mps.begin(), speeds_mps.end()) *
                          (settle_s + *std::max_element(horizons_s.begin(), horizons_s.end()));
    const double have_m = path.length_m();
    if (have_m <= need_m)
      throw core::Error(source, "world.track",
                        "an open path longer than the fastest speed covers in the settling "
                        "time plus the longest horizon (" +
                            core::shortest_text(need_m) + " m), got " +
                            core::shortest_text(have_m) + " m");
  }
}

EvalTrack FilterEvalConfig::make_track() const {
  return world_track ? EvalTrack(*world_track) : EvalTrack(track);
}

namespace {

using ChosenParams = std::map<std::pair<std::string, std::size_t>, tracking::FilterParams>;

/// The grid's cells (speed × sigma), speed-major.
std::vector<Cell> grid_cells(const FilterEvalConfig& c) {
  std::vector<Cell> cells;
  for (const double v : c.speeds_mps)
    for (const double s : c.sigmas_m) cells.push_back({v, s});
  return cells;
}

/// Tuning: per (filter, cell), the candidate with the lowest RMS at the first horizon on the
/// steady case, seed 0.
ChosenParams tune_filters(const FilterEvalConfig& config, const EvalTrack& track,
                          const std::vector<Cell>& cells) {
  ChosenParams chosen;
  if (!config.tune) return chosen;
  struct TuneJob {
    std::string filter;
    std::size_t cell;
    std::vector<tracking::FilterParams> candidates;
    tracking::FilterParams best;
  };
  std::vector<TuneJob> jobs;
  for (const auto& f : config.filters)
    for (std::size_t c = 0; c < cells.size(); ++c) {
      auto cand = detail::tuning_candidates(f, cells[c].sigma);
      if (!cand.empty()) jobs.push_back({f, c, std::move(cand), {}});
    }
  std::vector<EvalRun> tune_runs;
  for (const auto& c : cells)
    tune_runs.push_back(
        make_eval_run(track, make_case(config, EvalCaseKind::kSteady, c.speed, c.sigma, 0)));
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t j) {
    TuneJob& job = jobs[j];
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : job.candidates) {
      auto f = tracking::make_filter(job.filter, p);
      const double r = rms_of(*f, tune_runs[job.cell], config.horizons_s[0], config.settle_s);
      if (r < best) {  // strict: ties keep the earlier candidate, deterministically
        best = r;
        job.best = p;
      }
    }
  });
  for (auto& job : jobs) chosen[{job.filter, job.cell}] = std::move(job.best);
  return chosen;
}

tracking::FilterParams params_for(const ChosenParams& chosen, const std::string& f,
                                  std::size_t cell) {
  const auto it = chosen.find({f, cell});
  return it == chosen.end() ? tracking::FilterParams{} : it->second;
}

std::size_t cell_of(const std::vector<Cell>& cells, double speed, double sigma) {
  for (std::size_t c = 0; c < cells.size(); ++c)
    if (cells[c].speed == speed && cells[c].sigma == sigma) return c;
  return cells.size();
}

/// The evaluation runs (shared by every filter) and every filter's error rows on them.
void score_grid(const FilterEvalConfig& config, const EvalTrack& track,
                const std::vector<Cell>& cells, const ChosenParams& chosen,
                FilterEvalResult& result) {
  struct RunKey {
    EvalCaseKind kind;
    std::size_t cell;
  };
  std::vector<RunKey> keys;
  for (const auto kind : config.cases)
    for (std::size_t c = 0; c < cells.size(); ++c) keys.push_back({kind, c});
  std::vector<std::vector<EvalRun>> runs(keys.size());
  tbb::parallel_for(std::size_t{0}, keys.size(), [&](std::size_t k) {
    for (int seed = 1; seed <= config.seeds; ++seed)
      runs[k].push_back(make_eval_run(
          track, make_case(config, keys[k].kind, cells[keys[k].cell].speed,
                           cells[keys[k].cell].sigma, static_cast<std::uint64_t>(seed))));
  });
  const std::size_t nh = config.horizons_s.size();
  const std::size_t n_jobs = config.filters.size() * keys.size();
  result.rows.resize(n_jobs * nh);
  tbb::parallel_for(std::size_t{0}, n_jobs, [&](std::size_t j) {
    const std::string& name = config.filters[j / keys.size()];
    const RunKey& key = keys[j % keys.size()];
    const tracking::FilterParams params = params_for(chosen, name, key.cell);
    auto filter = tracking::make_filter(name, params);
    std::vector<std::vector<ErrorSample>> errors(nh);
    for (const EvalRun& run : runs[j % keys.size()])
      score_filter(*filter, run, config.horizons_s, config.settle_s, errors);
    for (std::size_t h = 0; h < nh; ++h) {
      FilterEvalRow& row = result.rows[j * nh + h];
      row.filter = name;
      row.params = detail::params_text(params);
      row.kind = key.kind;
      row.speed_mps = cells[key.cell].speed;
      row.sigma_m = cells[key.cell].sigma;
      row.horizon_s = config.horizons_s[h];
      row.e = summarise(errors[h]);
    }
  });
}

/// Figure data: the paper filter's arc length and Rice fit (tuned for its cell if that cell is
/// in the grid, else its defaults).
void paper_figures(const FilterEvalConfig& config, const EvalTrack& track,
                   const tracking::FilterParams& params, FilterEvalResult& result) {
  const EvalRun run = make_eval_run(
      track,
      make_case(config, EvalCaseKind::kSteady, config.figure_speed_mps, config.figure_sigma_m, 1));
  auto base = tracking::make_filter("paper", params);
  auto& paper = dynamic_cast<tracking::PaperFilter&>(*base);
  const double period_s = core::ticks_to_seconds(core::kTicksPerCycle);
  result.arc.s_true_m = config.figure_speed_mps * period_s;
  result.rice.s_true_m = result.arc.s_true_m;
  // A chord of two points whose noise has lag-one correlation ρ: variance 2σ²(1 − ρ).
  result.rice.sigma_true_m = std::sqrt(2.0 * (1.0 - config.correlation)) * config.figure_sigma_m;
  const core::Ticks settle = core::seconds_to_ticks(config.settle_s);
  bool has_prev = false;  // (not std::optional<Vec3>: GCC 12 warns maybe-uninitialized)
  Vec3 prev = Vec3::Zero();
  for (const EvalSample& s : run.samples) {
    paper.update(s.t, s.meas_W);
    if (s.meas_W && has_prev) {
      const double chord = (*s.meas_W - prev).head<2>().norm();
      const auto& d = paper.diagnostics();
      result.arc.t_s.push_back(core::ticks_to_seconds(s.t));
      result.arc.s_measured_m.push_back(chord);
      result.arc.s0_recovered_m.push_back(d.s0_m);
      result.arc.s1_mean_m.push_back(d.s1_m);
      if (s.t >= settle) result.rice.s_m.push_back(chord);
    }
    has_prev = s.meas_W.has_value();
    if (has_prev) prev = *s.meas_W;
  }
  // The fit of the whole histogram (as the paper's Figs. 7 and 9): the Rice inversion of the
  // moments of every chord after settling.
  double s1 = 0.0, s2 = 0.0;
  for (const double v : result.rice.s_m) s1 += v, s2 += v * v;
  const double n = std::max<double>(1.0, static_cast<double>(result.rice.s_m.size()));
  const tracking::RiceEstimate fit = tracking::rice_inverter().invert(s1 / n, s2 / n);
  result.rice.s0_m = fit.s0;
  result.rice.sigma_m = fit.sigma;
}

/// XY: the last full lap of the XY case, every filter's first-horizon prediction.
void xy_figure(const FilterEvalConfig& config, const EvalTrack& track,
               const std::vector<Cell>& cells, const ChosenParams& chosen,
               FilterEvalResult& result) {
  const EvalRun run = make_eval_run(
      track, make_case(config, EvalCaseKind::kSteady, config.xy_speed_mps, config.xy_sigma_m, 1));
  const double lap_s = track.length_m() / config.xy_speed_mps;
  // An open path: the run's own end (eval_trajectory.hpp), i.e. the whole path.
  const double end_s = run.path_end_t ? core::ticks_to_seconds(*run.path_end_t) : config.duration_s;
  const double t0 = std::max(config.settle_s, end_s - lap_s - config.horizons_s[0]);
  const core::Ticks h = core::seconds_to_ticks(config.horizons_s[0]);
  const std::size_t xy_cell = cell_of(cells, config.xy_speed_mps, config.xy_sigma_m);
  result.xy.filters = config.filters;
  result.xy.pred_x.resize(config.filters.size());
  result.xy.pred_y.resize(config.filters.size());
  const auto plotted = [&](const EvalSample& s) {
    return core::ticks_to_seconds(s.t) >= t0 && run.on_path(s.t + h);
  };
  for (const EvalSample& s : run.samples) {
    if (!plotted(s)) continue;
    const TruthPoint p = run.truth_at(s.t + h);
    result.xy.t_s.push_back(core::ticks_to_seconds(s.t + h));
    result.xy.true_x.push_back(p.p_W.x());
    result.xy.true_y.push_back(p.p_W.y());
    const auto& m = s.meas_W;
    result.xy.meas_x.push_back(m ? m->x() : std::numeric_limits<double>::quiet_NaN());
    result.xy.meas_y.push_back(m ? m->y() : std::numeric_limits<double>::quiet_NaN());
  }
  tbb::parallel_for(std::size_t{0}, config.filters.size(), [&](std::size_t i) {
    auto f =
        tracking::make_filter(config.filters[i], params_for(chosen, config.filters[i], xy_cell));
    for (const EvalSample& s : run.samples) {
      f->update(s.t, s.meas_W);
      if (!plotted(s)) continue;
      const tracking::FilterOutput out = f->predict(s.t + h);
      result.xy.pred_x[i].push_back(out.p_W.x());
      result.xy.pred_y[i].push_back(out.p_W.y());
    }
  });
}

}  // namespace

FilterEvalResult run_filter_eval(const FilterEvalConfig& config) {
  config.validate();
  FilterEvalResult result;
  result.config = config;
  const EvalTrack track = config.make_track();
  result.track_length_m = track.length_m();
  result.track_junctions = track.junctions_m().size();
  result.track_closed = track.closed();
  const std::vector<Cell> cells = grid_cells(config);
  const ChosenParams chosen = tune_filters(config, track, cells);
  score_grid(config, track, cells, chosen, result);
  paper_figures(
      config, track,
      params_for(chosen, "paper", cell_of(cells, config.figure_speed_mps, config.figure_sigma_m)),
      result);
  xy_figure(config, track, cells, chosen, result);
  return result;
}

}  // namespace trackgrasp::sim

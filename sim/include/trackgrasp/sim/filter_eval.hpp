#pragma once
// `trackgrasp filter-eval`: every tracking filter on the same trajectories (issue 4).
//
//     FilterEvalConfig cfg;                              // the full grid; cfg.quick() for tests
//     const FilterEvalResult r = run_filter_eval(cfg);   // pure computation (TBB in parallel)
//     write_filter_eval(r, "out/");                      // CSV, markdown, plots (gnuplot)
//
// Scoring (docs/filter_eval.md): after the update of every vision cycle k (measured or not:
// the arm needs a set point every cycle) the filter predicts the position at t_k + H for
// H = 0.35 s (the 15-cycle latency plus the paper's 0.1 s look-ahead) and H = 0.1 s (no
// latency). The error is prediction − truth(t_k + H), split into along-track (the true
// tangent at t_k + H), cross-track (the in-plane normal) and vertical; cycles before
// `settle_s` are not scored. Zones come from EvalTrack::zone_between(travelled(t_k),
// travelled(t_k + H)). On an open path only targets the run sampled are scored
// (EvalRun::on_path). Seeds pool: one row per (filter, case, speed, σ, horizon).
//
// Tuning ("baselines tuned per cell", issue 4): with `tune`, each baseline's parameters are
// chosen per (speed, σ) cell from a fixed grid (tuning.hpp) by the lowest 3-D RMS at 0.35 s on
// the steady case with seed 0, which is never an evaluation seed (those are 1..seeds).
// `best` is never tuned: it runs with its defaults everywhere.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trackgrasp/sim/eval_trajectory.hpp"
#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::sim {

/// One scored prediction.
struct ErrorSample {
  double norm_m = 0.0;
  double along_m = 0.0;
  double cross_m = 0.0;
  double vertical_m = 0.0;
  Zone zone = Zone::kStraight;
};

struct ErrorSummary {
  std::size_t n = 0;
  double rms_mm = 0.0, p95_mm = 0.0, max_mm = 0.0;  // of the 3-D error
  double along_rms_mm = 0.0, along_p95_mm = 0.0;    // of |along|
  double cross_rms_mm = 0.0, cross_p95_mm = 0.0, cross_max_mm = 0.0;
  double vertical_rms_mm = 0.0;
  double zone_rms_mm[3] = {0.0, 0.0, 0.0};  // indexed by Zone; 0 where a zone has no sample
  std::size_t zone_n[3] = {0, 0, 0};
};

/// RMS, p95 (nearest rank) and max; zeros for an empty set.
ErrorSummary summarise(const std::vector<ErrorSample>& errors);

/// Runs `filter` (reset first) over `run` and appends the scored errors for each horizon
/// (errors[i] for horizons_s[i]). Cycles with t < settle_s are run but not scored.
void score_filter(tracking::TrackingFilter& filter, const EvalRun& run,
                  const std::vector<double>& horizons_s, double settle_s,
                  std::vector<std::vector<ErrorSample>>& errors);

struct FilterEvalConfig {
  std::vector<std::string> filters = tracking::filter_names();
  std::vector<EvalCaseKind> cases = {EvalCaseKind::kSteady, EvalCaseKind::kReversal,
                                     EvalCaseKind::kDropout};
  std::vector<double> speeds_mps = {0.1, 0.2, 0.3};
  std::vector<double> sigmas_m = {0.002, 0.005, 0.01};
  std::vector<double> horizons_s = {0.35, 0.1};
  int seeds = 3;              // evaluation seeds 1..seeds (seed 0 tunes)
  double duration_s = 60.0;   // per run
  double settle_s = 2.0;      // not scored before this
  double correlation = 0.15;  // lag-one correlation of the noise
  bool z_noise = false;
  bool tune = true;
  EvalTrackParams track;  // the default path: the 3°-tilted stadium
  /// Any world::Track instead (untilted; `--track FILE`). An open path ends each run where it
  /// ends (eval_trajectory.hpp), so it must be long enough to score at the fastest speed.
  std::optional<world::TrackParams> world_track;
  std::string track_source;  // where world_track came from: results.md names it, errors too
  /// EvalTrack(world_track) when set, else EvalTrack(track).
  EvalTrack make_track() const;
  // The figures: paper filter's arc length and Rice fit (Figs. 7, 9, 13) on this case, and
  // the XY plot of every filter's 0.35 s prediction on one lap of it.
  double figure_speed_mps = 0.2;
  double figure_sigma_m = 0.005;
  double xy_speed_mps = 0.3;
  double xy_sigma_m = 0.005;
  /// Filters the XY plot leaves out (their columns stay in xy_trajectory.dat), e.g. {"paper"},
  /// whose forecast off the path would set the plot's scale; each must be in `filters`.
  std::vector<std::string> xy_omit;
  /// A small grid for tests and the CI smoke run: 20 cm/s and 30 cm/s, σ 5 mm, 2 seeds, 30 s.
  static FilterEvalConfig quick();
  /// Throws core::Error("filter-eval", field, ...) for an unknown filter, an empty list, a
  /// non-positive speed/horizon/duration, σ < 0, seeds < 1, settle ≥ duration, an xy_omit
  /// name not in filters; and
  /// core::Error(track_source, "world.track", ...) for an open path shorter than the fastest
  /// speed runs in settle + the longest horizon.
  void validate() const;
};

struct FilterEvalRow {
  std::string filter;
  std::string params;  // "k=v;k=v" as run (empty = defaults)
  EvalCaseKind kind = EvalCaseKind::kSteady;
  double speed_mps = 0.0, sigma_m = 0.0, horizon_s = 0.0;
  ErrorSummary e;
};

/// The data behind the plots.
struct ArcLengthTrace {  // Fig. 13
  std::vector<double> t_s, s_measured_m, s0_recovered_m, s1_mean_m;
  double s_true_m = 0.0;  // v·T of the figure case
};
struct RiceFit {                     // Figs. 7 and 9
  std::vector<double> s_m;           // every measured chord after settling
  double s0_m = 0.0, sigma_m = 0.0;  // Rice inversion of the moments of all of s_m
  double s_true_m = 0.0, sigma_true_m = 0.0;
};
struct XyTrace {
  std::vector<double> t_s, true_x, true_y, meas_x, meas_y;  // at the prediction's target time
  std::vector<std::string> filters;
  std::vector<std::vector<double>> pred_x, pred_y;  // [filter][sample]
};

struct FilterEvalResult {
  FilterEvalConfig config;
  double track_length_m = 0.0;  // of the path evaluated on
  std::size_t track_junctions = 0;
  bool track_closed = true;
  std::vector<FilterEvalRow> rows;  // filters × cases × speeds × σ × horizons, in that order
  ArcLengthTrace arc;
  RiceFit rice;
  XyTrace xy;
};

FilterEvalResult run_filter_eval(const FilterEvalConfig& config);

/// Creates `out_dir` if needed and writes results.csv, results.md, tuned_params.csv, the plot
/// data (*.dat), gnuplot scripts (*.gp) and, when gnuplot is on the PATH, the PNGs. Every file
/// is written to a temporary name and renamed. Returns the PNGs written (empty without gnuplot).
std::vector<std::filesystem::path> write_filter_eval(const FilterEvalResult& result,
                                                     const std::filesystem::path& out_dir);

}  // namespace trackgrasp::sim

// filter-eval's files (filter_eval.hpp): results.csv, results.md, tuned_params.csv, plots.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "plot_scripts.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/filter_eval.hpp"
#include "trackgrasp/tracking/rice.hpp"

namespace trackgrasp::sim {
namespace {

// The independent study's figures the issue quotes (0.35 s, 30 cm/s, steady): the best of
// ctrv/imm per σ; our ctrv/imm may be at most 10% above them.
struct Reference {
  double sigma_m, ctrv_imm_mm, abg_mm;
};
constexpr Reference kReference[] = {{0.002, 10.3, 15.1}, {0.005, 14.4, 21.3}, {0.01, 19.3, 28.4}};
const std::vector<std::string> kBaselines = {"abg", "cv", "ca", "ctrv", "imm", "paper"};

std::string fmt(double v, int decimals = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string num(double v) { return core::shortest_text(v); }  // reads back to the same bits

const FilterEvalRow* find_row(const FilterEvalResult& r, const std::string& filter,
                              EvalCaseKind kind, double speed, double sigma, double horizon) {
  for (const auto& row : r.rows)
    if (row.filter == filter && row.kind == kind && row.speed_mps == speed &&
        row.sigma_m == sigma && row.horizon_s == horizon)
      return &row;
  return nullptr;
}

void write_results_csv(const FilterEvalResult& r, const std::filesystem::path& file) {
  core::AtomicFile out(file);
  auto& os = out.stream();
  os << "filter,params,case,speed_mps,sigma_m,horizon_s,n,rms_mm,p95_mm,max_mm,along_rms_mm,"
        "along_p95_mm,cross_rms_mm,cross_p95_mm,cross_max_mm,vertical_rms_mm,straight_rms_mm,"
        "curve_rms_mm,transition_rms_mm,straight_n,curve_n,transition_n\n";
  for (const auto& row : r.rows) {
    const auto& e = row.e;
    os << row.filter << ',' << row.params << ',' << case_name(row.kind) << ',' << num(row.speed_mps)
       << ',' << num(row.sigma_m) << ',' << num(row.horizon_s) << ',' << e.n << ',' << num(e.rms_mm)
       << ',' << num(e.p95_mm) << ',' << num(e.max_mm) << ',' << num(e.along_rms_mm) << ','
       << num(e.along_p95_mm) << ',' << num(e.cross_rms_mm) << ',' << num(e.cross_p95_mm) << ','
       << num(e.cross_max_mm) << ',' << num(e.vertical_rms_mm);
    for (int z = 0; z < 3; ++z) os << ',' << num(e.zone_rms_mm[z]);
    for (int z = 0; z < 3; ++z) os << ',' << e.zone_n[z];
    os << '\n';
  }
  out.commit();
}

void write_tuned_csv(const FilterEvalResult& r, const std::filesystem::path& file) {
  core::AtomicFile out(file);
  auto& os = out.stream();
  os << "filter,speed_mps,sigma_m,params\n";
  std::map<std::tuple<std::string, double, double>, std::string> seen;
  for (const auto& row : r.rows) seen[{row.filter, row.speed_mps, row.sigma_m}] = row.params;
  for (const auto& f : r.config.filters)
    for (const double v : r.config.speeds_mps)
      for (const double s : r.config.sigmas_m) {
        const auto it = seen.find({f, v, s});
        os << f << ',' << num(v) << ',' << num(s) << ','
           << (it == seen.end() || it->second.empty() ? "defaults" : it->second) << '\n';
      }
  out.commit();
}

std::string cell_label(double v, double s) {
  return fmt(100.0 * v, 0) + " cm/s σ " + fmt(1000.0 * s, 0) + " mm";
}

/// One markdown table: rows = filters, columns = cells, entry = value(row).
template <class F>
void table(std::ostream& os, const FilterEvalResult& r, EvalCaseKind kind, double horizon,
           const std::string& what, F value) {
  os << "\n| " << what << " |";
  for (const double v : r.config.speeds_mps)
    for (const double s : r.config.sigmas_m) os << ' ' << cell_label(v, s) << " |";
  os << "\n|---|";
  for (std::size_t i = 0; i < r.config.speeds_mps.size() * r.config.sigmas_m.size(); ++i)
    os << "---:|";
  os << '\n';
  for (const auto& f : r.config.filters) {
    os << "| " << f << " |";
    for (const double v : r.config.speeds_mps)
      for (const double s : r.config.sigmas_m) {
        const FilterEvalRow* row = find_row(r, f, kind, v, s, horizon);
        os << ' ' << (row ? value(*row) : std::string("–")) << " |";
      }
    os << '\n';
  }
}

/// The targets, checked on the steady case at 30 cm/s and the first horizon.
void targets(std::ostream& os, const FilterEvalResult& r) {
  const double h = r.config.horizons_s[0];
  const bool have_speed = std::count(r.config.speeds_mps.begin(), r.config.speeds_mps.end(), 0.3);
  const bool steady =
      std::count(r.config.cases.begin(), r.config.cases.end(), EvalCaseKind::kSteady);
  os << "\n## Targets (steady, 30 cm/s, " << fmt(h, 2) << " s)\n\n";
  if (!have_speed || !steady || h != 0.35) {
    os << "Not checked: the grid has no 30 cm/s steady cell at 0.35 s.\n";
    return;
  }
  os << "| σ | reference ctrv/imm | ours min(ctrv, imm) | ≤ 1.1 × ref | best baseline | best | "
        "≥ 25% lower | best cross p95 | lowest baseline cross p95 | lower |\n"
        "|---:|---:|---:|:---:|---:|---:|:---:|---:|---:|:---:|\n";
  for (const double s : r.config.sigmas_m) {
    std::optional<double> ref;
    for (const auto& k : kReference)
      if (k.sigma_m == s) ref = k.ctrv_imm_mm;
    auto rms = [&](const std::string& f) -> std::optional<double> {
      const FilterEvalRow* row = find_row(r, f, EvalCaseKind::kSteady, 0.3, s, h);
      return row ? std::optional<double>(row->e.rms_mm) : std::nullopt;
    };
    std::optional<double> ours_ci;
    for (const char* f : {"ctrv", "imm"})
      if (auto v = rms(f)) ours_ci = ours_ci ? std::min(*ours_ci, *v) : *v;
    std::optional<double> best_base, base_cross;
    std::string best_base_name;
    for (const auto& f : kBaselines) {
      const FilterEvalRow* row = find_row(r, f, EvalCaseKind::kSteady, 0.3, s, h);
      if (!row) continue;
      if (!best_base || row->e.rms_mm < *best_base) {
        best_base = row->e.rms_mm;
        best_base_name = f;
      }
      base_cross = base_cross ? std::min(*base_cross, row->e.cross_p95_mm) : row->e.cross_p95_mm;
    }
    const FilterEvalRow* best = find_row(r, "best", EvalCaseKind::kSteady, 0.3, s, h);
    auto yes_no = [](bool b) { return b ? std::string("met") : std::string("**missed**"); };
    os << "| " << fmt(1000 * s, 0) << " mm | " << (ref ? fmt(*ref) : "–") << " | "
       << (ours_ci ? fmt(*ours_ci) : "–") << " | "
       << (ref && ours_ci ? yes_no(*ours_ci <= 1.1 * *ref) : "–") << " | "
       << (best_base ? fmt(*best_base) + " (" + best_base_name + ")" : "–") << " | "
       << (best ? fmt(best->e.rms_mm) : "–") << " | "
       << (best && best_base ? yes_no(best->e.rms_mm <= 0.75 * *best_base) : "–") << " | "
       << (best ? fmt(best->e.cross_p95_mm) : "–") << " | " << (base_cross ? fmt(*base_cross) : "–")
       << " | " << (best && base_cross ? yes_no(best->e.cross_p95_mm < *base_cross) : "–")
       << " |\n";
  }
}

/// results.md's first words for a world track (`--track FILE`): which file, which kind.
std::string track_description(const FilterEvalResult& r) {
  const world::TrackParams& t = *r.config.world_track;
  std::string kind;
  switch (t.kind) {
    case world::TrackKind::kStadium:
      kind =
          "stadium (straights " + fmt(t.straight_m, 2) + " m, radius " + fmt(t.radius_m, 2) + " m)";
      break;
    case world::TrackKind::kSegments:
      kind = std::string(r.track_closed ? "closed" : "open") + " path of " +
             std::to_string(t.segments.size()) + " segment(s)";
      break;
    case world::TrackKind::kRandom:
      kind = "random (seed " + std::to_string(t.random.seed) + ")";
      break;
  }
  std::string s = "Track: `world.track` of " +
                  (r.config.track_source.empty() ? std::string("(in memory)")
                                                 : "`" + r.config.track_source + "`") +
                  ", " + kind + ", " + fmt(r.track_length_m, 3) + " m long, " +
                  std::to_string(r.track_junctions) +
                  " junction(s) (where the curvature changes between straight, left and "
                  "right); its own plane, no tilt.";
  if (!r.track_closed)
    s += " Each run ends where the path does (at most " + fmt(r.track_length_m, 3) + " m / speed).";
  return s;
}

void write_markdown(const FilterEvalResult& r, const std::filesystem::path& file) {
  const auto& c = r.config;
  core::AtomicFile out(file);
  auto& os = out.stream();
  os << "# filter-eval results\n\n";
  if (c.world_track) {
    os << track_description(r);
  } else {
    os << "Oval: straights " << fmt(c.track.straight_m, 2) << " m, radius "
       << fmt(c.track.radius_m, 2) << " m, plane tilted " << fmt(c.track.tilt_rad * 180 / M_PI, 1)
       << "°, rotated " << fmt(c.track.yaw_rad * 180 / M_PI, 1) << "°.";
  }
  os << " Noise along and across the "
     << "track, lag-one correlation " << fmt(c.correlation, 2)
     << (c.z_noise ? ", and along the plane normal" : ", none along the plane normal") << ". "
     << c.seeds << " seed(s) of " << fmt(c.duration_s, 0) << " s per cell, scored after "
     << fmt(c.settle_s, 1) << " s. Baselines "
     << (c.tune ? "tuned per cell (tuned_params.csv)" : "at their defaults")
     << "; `best` at its defaults. Errors in mm; definitions in docs/filter_eval.md.\n";
  targets(os, r);
  for (const auto kind : c.cases)
    for (const double h : c.horizons_s) {
      os << "\n## " << case_name(kind) << ", horizon " << fmt(h, 2) << " s\n";
      table(os, r, kind, h, "RMS / p95 / max", [](const FilterEvalRow& row) {
        return fmt(row.e.rms_mm) + " / " + fmt(row.e.p95_mm) + " / " + fmt(row.e.max_mm);
      });
      table(os, r, kind, h, "along RMS / cross RMS / cross p95", [](const FilterEvalRow& row) {
        return fmt(row.e.along_rms_mm) + " / " + fmt(row.e.cross_rms_mm) + " / " +
               fmt(row.e.cross_p95_mm);
      });
      table(os, r, kind, h, "straight / curve / transition RMS", [](const FilterEvalRow& row) {
        return fmt(row.e.zone_rms_mm[0]) + " / " + fmt(row.e.zone_rms_mm[1]) + " / " +
               fmt(row.e.zone_rms_mm[2]);
      });
    }
  out.commit();
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  core::AtomicFile out(file);
  out.stream() << text;
  out.commit();
}

std::string dat_num(double v) { return std::isfinite(v) ? num(v) : std::string("NaN"); }

}  // namespace

std::vector<std::filesystem::path> write_filter_eval(const FilterEvalResult& r,
                                                     const std::filesystem::path& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir))
    throw core::Error(out_dir.string(), "--out",
                      "a directory that can be created (" + ec.message() + ")");
  write_results_csv(r, out_dir / "results.csv");
  write_tuned_csv(r, out_dir / "tuned_params.csv");
  write_markdown(r, out_dir / "results.md");

  std::vector<std::filesystem::path> pngs;
  auto plot = [&](std::string_view script, const std::string& vars, const std::string& png) {
    if (detail::run_plot(script, out_dir, vars, out_dir / png)) pngs.push_back(out_dir / png);
  };

  {  // Fig. 13
    std::ostringstream d;
    d << "# t_s s_measured_m s0_recovered_m s1_mean_m\n";
    for (std::size_t i = 0; i < r.arc.t_s.size(); ++i)
      d << num(r.arc.t_s[i]) << ' ' << num(r.arc.s_measured_m[i]) << ' '
        << num(r.arc.s0_recovered_m[i]) << ' ' << num(r.arc.s1_mean_m[i]) << '\n';
    write_text(out_dir / "arc_length.dat", d.str());
    plot("arc_length", "datafile='arc_length.dat'; s_true=" + num(r.arc.s_true_m),
         "arc_length.png");
  }
  {  // Figs. 7 and 9
    const auto& s = r.rice.s_m;
    const double hi = s.empty() ? 1.0 : *std::max_element(s.begin(), s.end());
    constexpr int kBins = 40;
    const double w = hi / kBins;
    std::vector<int> count(kBins, 0);
    for (const double v : s) count[std::min(kBins - 1, static_cast<int>(v / w))]++;
    std::ostringstream d;
    d << "# bin_centre_m count fitted_count true_count   (fit s0=" << num(r.rice.s0_m)
      << " sigma'=" << num(r.rice.sigma_m) << "; true s0=" << num(r.rice.s_true_m)
      << " sigma'=" << num(r.rice.sigma_true_m) << ")\n";
    const double total = static_cast<double>(s.size());
    for (int b = 0; b < kBins; ++b) {
      const double x = (b + 0.5) * w;
      const double fit = r.rice.sigma_m > 0
                             ? total * w * tracking::rice_density(x, r.rice.s0_m, r.rice.sigma_m)
                             : 0.0;
      const double truth =
          r.rice.sigma_true_m > 0
              ? total * w * tracking::rice_density(x, r.rice.s_true_m, r.rice.sigma_true_m)
              : 0.0;
      d << num(x) << ' ' << count[b] << ' ' << num(fit) << ' ' << num(truth) << '\n';
    }
    write_text(out_dir / "rice_histogram.dat", d.str());
    plot("rice_histogram", "datafile='rice_histogram.dat'", "rice_histogram.png");
  }
  {  // XY
    std::ostringstream d;
    d << "# t_s true_x true_y meas_x meas_y";
    std::string names;
    for (const auto& f : r.xy.filters) {
      d << ' ' << f << "_x " << f << "_y";
      names += (names.empty() ? "" : " ") + f;
    }
    d << '\n';
    for (std::size_t i = 0; i < r.xy.t_s.size(); ++i) {
      d << num(r.xy.t_s[i]) << ' ' << num(r.xy.true_x[i]) << ' ' << num(r.xy.true_y[i]) << ' '
        << dat_num(r.xy.meas_x[i]) << ' ' << dat_num(r.xy.meas_y[i]);
      for (std::size_t f = 0; f < r.xy.filters.size(); ++f)
        d << ' ' << num(r.xy.pred_x[f][i]) << ' ' << num(r.xy.pred_y[f][i]);
      d << '\n';
    }
    write_text(out_dir / "xy_trajectory.dat", d.str());
    std::string omit;
    for (const auto& f : r.config.xy_omit) omit += (omit.empty() ? "" : " ") + f;
    plot("xy_trajectory",
         "datafile='xy_trajectory.dat'; filters='" + names + "'; omit='" + omit + "'; horizon='" +
             fmt(r.config.horizons_s[0], 2) + "'",
         "xy_trajectory.png");
  }
  return pngs;
}

}  // namespace trackgrasp::sim

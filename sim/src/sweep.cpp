// `trackgrasp sweep` / `sweep-merge` (sweep.hpp).
#include "trackgrasp/sim/sweep.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "plot_scripts.hpp"
#include "sweep_records.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

using detail::cell_values;
using detail::overrides_of;

using core::shortest_text;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto p = s.find(sep, start);
    out.push_back(s.substr(start, p - start));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  return out;
}

/// One CSV cell: no separators, quotes or line breaks.
std::string cell_text(std::string s) {
  for (char& ch : s)
    if (ch == ',' || ch == '\n' || ch == '\r' || ch == '"') ch = ch == ',' ? ';' : ' ';
  return s;
}

std::size_t cell_count(const SweepPlan& p) {
  std::size_t n = 1;
  for (const SweepAxis& a : p.axes) n *= a.values.size();
  return n;
}

/// The axis values of cell c (the last axis fastest).
SweepRecord record_of(std::size_t run, std::vector<std::string> values, std::uint64_t seed,
                      const ArmSummary& s, double sim_s) {
  SweepRecord r;
  r.run = run;
  r.values = std::move(values);
  for (std::string& v : r.values) v = cell_text(v);  // one CSV cell each
  r.seed = seed;
  r.success = s.success;
  r.intercepted = s.intercepted;
  r.closed = s.closed;
  r.lifted = s.lifted;
  r.failure_reason = cell_text(s.failure_reason);
  r.time_to_stable_s = s.time_to_intercept_s;
  r.time_of_closure_s = s.time_of_closure_s;
  r.time_to_closure_s = s.time_to_closure_s;
  r.closure_cross_mm = s.closure_cross_mm;
  r.closure_along_mm = s.closure_along_mm;
  r.closure_3d_mm = s.closure_3d_mm;
  r.closure_jaw_deg = s.closure_jaw_error_deg;
  r.track_cross_rms_mm = s.track_cross_rms_mm;
  r.track_cross_max_mm = s.track_cross_max_mm;
  r.host_prediction_rms_mm = s.host_prediction_rms_mm;
  r.host_heading_rms_deg = s.host_heading_rms_deg;
  r.packets_sent = s.packets_sent;
  r.packets_lost = s.packets_lost;
  r.safety_violations = s.safety.violations();
  r.sim_s = sim_s;
  return r;
}

/// "jaws 16.0 deg off the train's axis (> 5.0)" → "jaws deg off the train's axis": the reason
/// without its numbers, to count failures by kind.
std::string failure_kind(const std::string& reason) {
  std::string out;
  int depth = 0;
  for (const std::string& w : split(reason, ' ')) {
    for (const char ch : w) depth += ch == '(' ? 1 : ch == ')' ? -1 : 0;
    const bool numeric = !w.empty() && (std::isdigit(static_cast<unsigned char>(w[0])) ||
                                        w[0] == '-' || w[0] == '(' || w[0] == '>' || w[0] == '=');
    if (depth > 0 || numeric || w.empty() || w.back() == ')') continue;
    if (!out.empty()) out += ' ';
    out += w;
  }
  while (!out.empty() && (out.back() == ':' || out.back() == ';')) out.pop_back();
  return out.empty() ? reason : out;
}

/// 95% Wilson score interval of k successes in n.
std::pair<double, double> wilson(std::size_t k, std::size_t n) {
  if (n == 0) return {0, 0};
  const double z = 1.959963984540054, p = double(k) / double(n), nn = double(n);
  const double centre = (p + z * z / (2 * nn)) / (1 + z * z / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / (1 + z * z / nn);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

void write_files(const SweepPlan& plan, const std::vector<SweepRecord>& records,
                 std::size_t planned, bool interrupted, const std::filesystem::path& dir,
                 const std::string& note, const nlohmann::ordered_json& provenance) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw core::Error(dir.string(), "--out", "a directory that can be created");
  {
    core::AtomicFile f(dir / "results.csv");
    const std::vector<std::string> header = detail::results_header(plan);
    for (std::size_t i = 0; i < header.size(); ++i) f.stream() << (i ? "," : "") << header[i];
    f.stream() << '\n';
    for (const SweepRecord& r : records) detail::write_record(f.stream(), r);
    f.commit();
  }
  // Cells in grid order.
  std::map<std::vector<std::string>, std::vector<const SweepRecord*>> by_cell;
  for (const SweepRecord& r : records) by_cell[r.values].push_back(&r);
  std::ostringstream md;
  md << "# Sweep: " << plan.scenario;
  for (const auto& s : plan.sets) md << " --set " << s;
  md << "\n\n"
     << records.size() << " of " << planned << " planned runs finished"
     << (interrupted ? " (interrupted: the rest did not run)" : "") << "; seeds " << plan.first_seed
     << ".." << plan.first_seed + plan.seeds - 1;
  if (plan.shard_count > 1) md << "; shard " << plan.shard_index << "/" << plan.shard_count;
  md << ".\n" << note << "\n| ";
  for (const SweepAxis& a : plan.axes) md << a.key << " | ";
  md << "runs | success | rate | 95% CI | median abs closure cross (mm) | p95 (mm) | "
        "host pred. RMS (mm) | host heading RMS (deg) | safety violations | failures |\n|";
  for (std::size_t i = 0; i < plan.axes.size() + 10; ++i) md << "---|";
  md << '\n';
  std::ostringstream dat;
  for (std::size_t c = 0; c < cell_count(plan); ++c) {
    std::vector<std::string> values = cell_values(plan, c);
    for (std::string& v : values) v = cell_text(v);  // as the records hold them
    const auto it = by_cell.find(values);
    if (it == by_cell.end()) continue;
    const auto& rs = it->second;
    std::size_t ok = 0;
    std::vector<double> cross;
    double pred = 0, heading = 0;
    std::uint64_t violations = 0;
    std::map<std::string, int> kinds;
    for (const SweepRecord* r : rs) {
      ok += r->success;
      if (r->closed) cross.push_back(std::abs(r->closure_cross_mm));
      pred += r->host_prediction_rms_mm;
      heading += r->host_heading_rms_deg;
      violations += r->safety_violations;
      if (!r->success)
        ++kinds[r->error.empty() ? failure_kind(r->failure_reason)
                                 : "error: " + failure_kind(r->error)];
    }
    const auto [lo, hi] = wilson(ok, rs.size());
    char buf[256];
    md << "| ";
    for (const auto& v : values) md << v << " | ";
    std::snprintf(buf, sizeof buf, "%zu | %zu | %.1f%% | %.1f–%.1f%% | ", rs.size(), ok,
                  100.0 * ok / rs.size(), 100 * lo, 100 * hi);
    md << buf;
    if (cross.empty()) {
      md << "– | – | ";
    } else {
      std::snprintf(buf, sizeof buf, "%.2f | %.2f | ", percentile(cross, 0.5),
                    percentile(cross, 0.95));
      md << buf;
    }
    std::snprintf(buf, sizeof buf, "%.2f | %.2f | %llu | ", pred / rs.size(), heading / rs.size(),
                  static_cast<unsigned long long>(violations));
    md << buf;
    std::vector<std::pair<int, std::string>> sorted;
    for (const auto& [k, n] : kinds) sorted.push_back({-n, k});
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 0; i < sorted.size(); ++i)
      md << (i ? "; " : "") << -sorted[i].first << "× " << sorted[i].second;
    md << " |\n";
    std::string label;
    for (std::size_t i = 0; i < values.size(); ++i)
      label += (i ? " " : "") + plan.axes[i].key + "=" + values[i];
    if (label.empty()) label = "all";
    std::snprintf(buf, sizeof buf, "\t%.3f\t%.3f\t%.3f\t%zu\n", 100.0 * ok / rs.size(), 100 * lo,
                  100 * hi, rs.size());
    dat << '"' << label << '"' << buf;
  }
  for (const auto& [name, text] :
       {std::pair{"summary.md", md.str()}, {"success_rate.dat", dat.str()}}) {
    core::AtomicFile f(dir / name);
    f.stream() << text;
    f.commit();
  }
  {
    nlohmann::ordered_json j = detail::plan_json(plan);
    j["provenance"] = provenance;
    j["planned_runs"] = planned;
    j["finished_runs"] = records.size();
    j["interrupted"] = interrupted;
    core::AtomicFile f(dir / "sweep.json");
    f.stream() << j.dump(2) << '\n';
    f.commit();
  }
  if (!records.empty())
    detail::run_plot("success_rate", dir, "datafile='success_rate.dat'", dir / "success_rate.png");
}

}  // namespace

SweepRecord run_sweep_run(const SweepPlan& plan, std::size_t run) {
  const std::uint64_t seed = plan.first_seed + run % std::size_t(plan.seeds);
  const std::vector<std::string> values = cell_values(plan, run / std::size_t(plan.seeds));
  try {
    const SimScenario s = load_sim_scenario(plan.scenario, overrides_of(plan, values, seed));
    return record_of(run, values, seed, run_arm(s.run).summary, s.run.duration_s);
  } catch (const std::exception& e) {
    return failed_record(plan, run, cell_text(e.what()));
  }
}

SweepRecord failed_record(const SweepPlan& plan, std::size_t run, const std::string& why) {
  SweepRecord r;
  r.run = run;
  r.values = cell_values(plan, run / std::size_t(plan.seeds));
  for (std::string& v : r.values) v = cell_text(v);
  r.seed = plan.first_seed + run % std::size_t(plan.seeds);
  r.error = cell_text(why);
  r.failure_reason = "error";
  return r;
}

SweepAxis parse_sweep_axis(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw core::Error("--vary", text, "KEY=V1,V2,... (e.g. speed=0.1,0.2,0.3)");
  SweepAxis a;
  a.key = text.substr(0, eq);
  // Values holding commas (YAML lists or mappings) are separated by ';' instead; a single
  // list or mapping needs none.
  const std::string values = text.substr(eq + 1);
  if (values.find(';') != std::string::npos)
    a.values = split(values, ';');
  else if (values.front() == '[' || values.front() == '{')
    a.values = {values};  // one YAML list or mapping
  else
    a.values = split(values, ',');
  for (const auto& v : a.values)
    if (v.empty()) throw core::Error("--vary", text, "values without empty entries");
  return a;
}

void parse_shard(const std::string& text, int& index, int& count) {
  if (text == "auto") {
    const auto env_int = [](const char* name, bool required) {
      const char* v = std::getenv(name);
      if (!v) {
        if (required)
          throw core::Error("--shard", "auto",
                            std::string("a Slurm job array (") + name + " is not set)");
        return 0;
      }
      try {
        std::size_t used = 0;
        const int n = std::stoi(v, &used);
        if (used == std::strlen(v)) return n;
      } catch (const std::exception&) {
      }
      throw core::Error("--shard", "auto", std::string(name) + " an integer, got '" + v + "'");
    };
    index = env_int("SLURM_ARRAY_TASK_ID", true) - env_int("SLURM_ARRAY_TASK_MIN", false);
    count = env_int("SLURM_ARRAY_TASK_COUNT", true);
    if (count < 1 || index < 0 || index >= count)
      throw core::Error(
          "--shard", "auto",
          "SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN in [0, SLURM_ARRAY_TASK_COUNT)");
    return;
  }
  const auto slash = text.find('/');
  try {
    std::size_t u1 = 0, u2 = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no /");
    index = std::stoi(text.substr(0, slash), &u1);
    count = std::stoi(text.substr(slash + 1), &u2);
    if (u1 != slash || u2 != text.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw core::Error("--shard", text, "I/N with 0 <= I < N (e.g. 0/4)");
  }
  if (count < 1 || index < 0 || index >= count)
    throw core::Error("--shard", text, "I/N with 0 <= I < N (e.g. 0/4)");
}

std::size_t SweepPlan::total_runs() const { return cell_count(*this) * std::size_t(seeds); }

void SweepPlan::validate() const {
  if (seeds < 1 || seeds > 100000) throw core::Error("--seeds", std::to_string(seeds), "1..100000");
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count)
    throw core::Error("--shard", std::to_string(shard_index) + "/" + std::to_string(shard_count),
                      "I/N with 0 <= I < N");
  std::set<std::string> keys;
  for (const SweepAxis& a : axes) {
    if (a.values.empty()) throw core::Error("--vary", a.key, "at least one value");
    if (!keys.insert(a.key).second) throw core::Error("--vary", a.key, "each key once");
    if (a.key == "seed") throw core::Error("--vary", a.key, "--seeds for the seeds");
  }
  if (cell_count(*this) > 10000) throw core::Error("--vary", "", "at most 10000 cells");
  for (std::size_t c = 0; c < cell_count(*this); ++c)
    load_sim_scenario(scenario, overrides_of(*this, cell_values(*this, c), first_seed));
}

SweepOutcome run_sweep(const SweepPlan& plan, int threads,
                       const std::function<void(std::size_t, std::size_t)>& progress,
                       const std::atomic<bool>* stop, const SweepContinuation& continuation) {
  plan.validate();
  std::set<std::size_t> have;
  for (const SweepRecord& r : continuation.finished) have.insert(r.run);
  std::vector<std::size_t> runs;
  std::size_t planned = 0;
  for (std::size_t r = std::size_t(plan.shard_index); r < plan.total_runs();
       r += std::size_t(plan.shard_count), ++planned)
    if (!have.count(r)) runs.push_back(r);
  std::vector<SweepRecord> slots(runs.size());
  std::vector<char> finished(runs.size(), 0);
  std::mutex progress_mutex;
  std::size_t done = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, runs.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t i = range.begin(); i != range.end(); ++i) {
            if (stop && stop->load()) return;
            slots[i] = run_sweep_run(plan, runs[i]);
            finished[i] = 1;
            std::lock_guard<std::mutex> lock(progress_mutex);
            ++done;
            if (continuation.on_finished) continuation.on_finished(slots[i]);
            if (progress) progress(done + have.size(), planned);
          }
        },
        tbb::simple_partitioner());
  });
  SweepOutcome out;
  out.planned = planned;
  out.records = continuation.finished;
  for (const SweepRecord& r : out.records) out.sim_s += r.sim_s;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (finished[i]) {
      out.sim_s += slots[i].sim_s;
      out.records.push_back(std::move(slots[i]));
    }
  std::sort(out.records.begin(), out.records.end(),
            [](const SweepRecord& a, const SweepRecord& b) { return a.run < b.run; });
  out.interrupted = out.records.size() < planned;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

void write_sweep(const SweepPlan& plan, const SweepOutcome& o, const std::filesystem::path& dir) {
  char note[160];
  std::snprintf(note, sizeof note, "%.0f s simulated in %.1f s wall (%.0fx real time).\n", o.sim_s,
                o.wall_s, o.wall_s > 0 ? o.sim_s / o.wall_s : 0.0);
  write_files(plan, o.records, o.planned, o.interrupted, dir, note, detail::provenance_json(plan));
  nlohmann::ordered_json j;
  j["wall_s"] = o.wall_s;
  j["sim_s"] = o.sim_s;
  j["sim_over_wall"] = o.wall_s > 0 ? o.sim_s / o.wall_s : 0.0;
  core::AtomicFile f(dir / "timing.json");
  f.stream() << j.dump(2) << '\n';
  f.commit();
}

std::size_t merge_sweeps(const std::vector<std::filesystem::path>& shard_dirs,
                         const std::filesystem::path& out_dir) {
  if (shard_dirs.empty()) throw core::Error("sweep-merge", "SHARD_DIR", "at least one folder");
  SweepPlan plan;
  nlohmann::ordered_json first;
  std::set<int> shards_seen;
  std::map<std::size_t, SweepRecord> merged;
  for (const auto& d : shard_dirs) {
    const std::filesystem::path jf = d / "sweep.json";
    const nlohmann::ordered_json j = detail::read_json(jf);
    nlohmann::ordered_json key = j;
    for (const char* k : {"shard_index", "planned_runs", "finished_runs", "interrupted"})
      key.erase(k);
    const int shard = j.value("shard_index", -1);
    if (first.is_null()) {
      first = key;
      plan = detail::plan_from_json(j, jf.string());
    } else if (const std::string why = detail::provenance_difference(
                   first.value("provenance", nlohmann::ordered_json()),
                   j.value("provenance", nlohmann::ordered_json()));
               !why.empty()) {
      throw core::Error(jf.string(), "provenance",
                        "the build and scenario of " +
                            (shard_dirs.front() / "sweep.json").string() + " (" + why + ")");
    } else if (key != first) {
      throw core::Error(
          jf.string(), "",
          "a shard of the same sweep as " + (shard_dirs.front() / "sweep.json").string());
    }
    if (shard < 0 || shard >= plan.shard_count || !shards_seen.insert(shard).second)
      throw core::Error(jf.string(), "shard_index", "a shard not merged twice");
    const std::filesystem::path rf = d / "results.csv";
    std::istringstream in(detail::read_text(rf));
    std::string line;
    std::getline(in, line);
    if (core::split_csv_line(line) != detail::results_header(plan))
      throw core::Error(rf.string(), "line 1", "the sweep's results.csv header");
    int line_no = 1;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.empty()) continue;
      const std::string where = "line " + std::to_string(line_no);
      SweepRecord r = detail::parse_record(core::split_csv_line(line), plan, rf.string(), where);
      if (r.run >= plan.total_runs() || r.run % std::size_t(plan.shard_count) != std::size_t(shard))
        throw core::Error(rf.string(), where + ", run", "a run of shard " + std::to_string(shard));
      if (!merged.emplace(r.run, std::move(r)).second)
        throw core::Error(rf.string(), where + ", run", "each run once");
    }
  }
  std::vector<SweepRecord> records;
  for (auto& [run, r] : merged) records.push_back(std::move(r));
  const std::size_t total = plan.total_runs();
  SweepPlan whole = plan;
  whole.shard_index = 0;
  whole.shard_count = 1;
  const std::string note =
      "Merged from " + std::to_string(shard_dirs.size()) + " of " +
      std::to_string(plan.shard_count) + " shards" +
      (records.size() < total ? "; " + std::to_string(total - records.size()) + " runs missing"
                              : "") +
      ".\n";
  write_files(whole, records, total, records.size() < total, out_dir, note,
              first.value("provenance", nlohmann::ordered_json()));
  return records.size();
}

}  // namespace trackgrasp::sim

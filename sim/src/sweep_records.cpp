// The sweep's files as data (sweep_records.hpp).
#include "sweep_records.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "trackgrasp/core/build_info.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/sha256.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim::detail {

using core::shortest_text;

const std::vector<std::string> kRecordColumns = {"seed",
                                                 "success",
                                                 "failure_reason",
                                                 "intercepted",
                                                 "closed",
                                                 "lifted",
                                                 "time_to_stable_s",
                                                 "time_of_closure_s",
                                                 "time_to_closure_s",
                                                 "closure_cross_mm",
                                                 "closure_along_mm",
                                                 "closure_3d_mm",
                                                 "closure_jaw_error_deg",
                                                 "track_cross_rms_mm",
                                                 "track_cross_max_mm",
                                                 "host_prediction_rms_mm",
                                                 "host_heading_rms_deg",
                                                 "packets_sent",
                                                 "packets_lost",
                                                 "safety_violations",
                                                 "sim_s",
                                                 "error"};

std::vector<std::string> cell_values(const SweepPlan& p, std::size_t c) {
  std::vector<std::string> v(p.axes.size());
  for (std::size_t i = p.axes.size(); i-- > 0;) {
    v[i] = p.axes[i].values[c % p.axes[i].values.size()];
    c /= p.axes[i].values.size();
  }
  return v;
}

std::vector<std::string> overrides_of(const SweepPlan& p, const std::vector<std::string>& values,
                                      std::uint64_t seed) {
  std::vector<std::string> o = p.sets;
  for (std::size_t i = 0; i < p.axes.size(); ++i) o.push_back(p.axes[i].key + "=" + values[i]);
  o.push_back("seed=" + std::to_string(seed));
  return o;
}

std::vector<std::string> results_header(const SweepPlan& plan) {
  std::vector<std::string> h = {"run"};
  for (const SweepAxis& a : plan.axes) h.push_back(a.key);
  h.insert(h.end(), kRecordColumns.begin(), kRecordColumns.end());
  return h;
}

void write_record(std::ostream& os, const SweepRecord& r) {
  os << r.run;
  for (const auto& v : r.values) os << ',' << v;
  os << ',' << r.seed << ',' << int(r.success) << ',' << r.failure_reason << ','
     << int(r.intercepted) << ',' << int(r.closed) << ',' << int(r.lifted);
  for (const double v :
       {r.time_to_stable_s, r.time_of_closure_s, r.time_to_closure_s, r.closure_cross_mm,
        r.closure_along_mm, r.closure_3d_mm, r.closure_jaw_deg, r.track_cross_rms_mm,
        r.track_cross_max_mm, r.host_prediction_rms_mm, r.host_heading_rms_deg})
    os << ',' << shortest_text(v);
  os << ',' << r.packets_sent << ',' << r.packets_lost << ',' << r.safety_violations << ','
     << shortest_text(r.sim_s) << ',' << r.error << '\n';
}

SweepRecord parse_record(const std::vector<std::string>& c, const SweepPlan& plan,
                         const std::string& file, const std::string& where) {
  const std::vector<std::string> want = results_header(plan);
  if (c.size() != want.size())
    throw core::Error(file, where, std::to_string(want.size()) + " cells");
  const auto num = [&](std::size_t i) {
    return core::parse_csv_number(c[i], file, where + ", " + want[i]);
  };
  const auto count = [&](std::size_t i) {
    const double v = num(i);
    if (v < 0 || v != std::floor(v) || v > 1e15)
      throw core::Error(file, where + ", " + want[i], "a non-negative integer");
    return static_cast<std::uint64_t>(v);
  };
  SweepRecord r;
  std::size_t i = 0;
  r.run = count(i++);
  for (std::size_t a = 0; a < plan.axes.size(); ++a) r.values.push_back(c[i++]);
  r.seed = count(i++);
  r.success = count(i++) != 0;
  r.failure_reason = c[i++];
  r.intercepted = count(i++) != 0;
  r.closed = count(i++) != 0;
  r.lifted = count(i++) != 0;
  for (double* v :
       {&r.time_to_stable_s, &r.time_of_closure_s, &r.time_to_closure_s, &r.closure_cross_mm,
        &r.closure_along_mm, &r.closure_3d_mm, &r.closure_jaw_deg, &r.track_cross_rms_mm,
        &r.track_cross_max_mm, &r.host_prediction_rms_mm, &r.host_heading_rms_deg})
    *v = num(i++);
  r.packets_sent = count(i++);
  r.packets_lost = count(i++);
  r.safety_violations = count(i++);
  r.sim_s = num(i++);
  r.error = c[i++];
  return r;
}

nlohmann::ordered_json plan_json(const SweepPlan& p) {
  nlohmann::ordered_json j;
  j["scenario"] = p.scenario;
  j["sets"] = p.sets;
  j["axes"] = nlohmann::ordered_json::array();
  for (const SweepAxis& a : p.axes) j["axes"].push_back({{"key", a.key}, {"values", a.values}});
  j["seeds"] = p.seeds;
  j["first_seed"] = p.first_seed;
  j["shard_index"] = p.shard_index;
  j["shard_count"] = p.shard_count;
  j["total_runs"] = p.total_runs();
  return j;
}

SweepPlan plan_from_json(const nlohmann::ordered_json& j, const std::string& file) {
  SweepPlan plan;
  try {
    plan.scenario = j.at("scenario").get<std::string>();
    plan.sets = j.at("sets").get<std::vector<std::string>>();
    for (const auto& a : j.at("axes"))
      plan.axes.push_back(
          {a.at("key").get<std::string>(), a.at("values").get<std::vector<std::string>>()});
    plan.seeds = j.at("seeds").get<int>();
    plan.first_seed = j.at("first_seed").get<std::uint64_t>();
    plan.shard_index = j.at("shard_index").get<int>();
    plan.shard_count = j.at("shard_count").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw core::Error(file, "", std::string("a sweep.json (") + e.what() + ")");
  }
  return plan;
}

nlohmann::ordered_json provenance_json(const SweepPlan& p) {
  nlohmann::ordered_json j;
  j["version"] = std::string(core::version());
  j["commit"] = std::string(core::git_commit());
  j["scenario_sha256"] = core::sha256_hex(load_sim_scenario(p.scenario, p.sets).resolved_yaml);
  return j;
}

std::string provenance_difference(const nlohmann::ordered_json& a,
                                  const nlohmann::ordered_json& b) {
  for (const char* k : {"version", "commit", "scenario_sha256"}) {
    const std::string va = a.is_object() ? a.value(k, std::string("(none)")) : "(none)";
    const std::string vb = b.is_object() ? b.value(k, std::string("(none)")) : "(none)";
    if (va != vb) return std::string(k) + " " + va + " vs " + vb;
  }
  return "";
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw core::Error(p.string(), "", "cannot open the file");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::ordered_json read_json(const std::filesystem::path& p) {
  try {
    return nlohmann::ordered_json::parse(read_text(p));
  } catch (const nlohmann::json::exception& e) {
    throw core::Error(p.string(), "", std::string("valid JSON (") + e.what() + ")");
  }
}

}  // namespace trackgrasp::sim::detail

#pragma once
// Private to sim/: the sweep's files as data — a run's row of results.csv (and journal.csv),
// the plan in sweep.json with its provenance — written and read back by `sweep`, `sweep
// --resume` and `sweep-merge` alike (sweep.hpp).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "trackgrasp/sim/sweep.hpp"

namespace trackgrasp::sim::detail {

/// The axes' values of grid cell c (the first axis slowest), and a run's overrides: the fixed
/// ones, the axes' and "seed=N".
std::vector<std::string> cell_values(const SweepPlan& p, std::size_t c);
std::vector<std::string> overrides_of(const SweepPlan& p, const std::vector<std::string>& values,
                                      std::uint64_t seed);

/// results.csv's columns after "run" and the axes' keys.
extern const std::vector<std::string> kRecordColumns;
/// The whole header: run, the axes' keys, kRecordColumns.
std::vector<std::string> results_header(const SweepPlan& plan);
/// One row, '\n'-terminated (the values of the record are single CSV cells already).
void write_record(std::ostream& os, const SweepRecord& r);
/// A row read back: `cells` split from one line of `file`; errors name the file, `where`
/// ("line 12") and the column. Checks only the cells' syntax.
SweepRecord parse_record(const std::vector<std::string>& cells, const SweepPlan& plan,
                         const std::string& file, const std::string& where);

/// sweep.json's plan part, and the plan read back (errors name `file`).
nlohmann::ordered_json plan_json(const SweepPlan& p);
SweepPlan plan_from_json(const nlohmann::ordered_json& j, const std::string& file);
/// What produced a sweep (sweep.json's "provenance"): this binary's version and git commit and
/// the sha256 of the scenario resolved with the fixed overrides (the axes are in the plan).
nlohmann::ordered_json provenance_json(const SweepPlan& p);
/// "" when equal, else a one-line reason naming the first field that differs.
std::string provenance_difference(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b);

/// The file's bytes; Error(file, "", "cannot open the file").
std::string read_text(const std::filesystem::path& p);
/// A JSON file parsed; Error(file, "", "valid JSON (...)").
nlohmann::ordered_json read_json(const std::filesystem::path& p);

}  // namespace trackgrasp::sim::detail

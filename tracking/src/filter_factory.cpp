// make_filter() / filter_names(): one table of named factories (filters_internal.hpp).
#include <array>
#include <cmath>
#include <sstream>

#include "filters_internal.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/paper_filter.hpp"

namespace trackgrasp::tracking {
namespace {

using Factory = std::unique_ptr<TrackingFilter> (*)(const FilterParams&);

struct FactoryEntry {
  std::string_view name;
  Factory make;
};

// The order here is the order of filter_names() (and of the evaluation tables).
constexpr std::array kFactories = {
    FactoryEntry{"abg", &make_abg_filter},     FactoryEntry{"cv", &make_cv_filter},
    FactoryEntry{"ca", &make_ca_filter},       FactoryEntry{"ctrv", &make_ctrv_filter},
    FactoryEntry{"imm", &make_imm_filter},     FactoryEntry{"paper", &make_paper_filter},
    FactoryEntry{"local", &make_local_filter}, FactoryEntry{"best", &make_best_filter},
};

std::string joined_names() {
  std::string s;
  for (const auto& e : kFactories) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

std::string format_double(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

std::unique_ptr<TrackingFilter> make_filter(std::string_view name, const FilterParams& params) {
  for (const auto& e : kFactories) {
    if (e.name == name) return e.make(params);
  }
  throw core::Error("--filter", std::string(name), "expected one of: " + joined_names());
}

std::vector<std::string> filter_names() {
  std::vector<std::string> names;
  names.reserve(kFactories.size());
  for (const auto& e : kFactories) names.emplace_back(e.name);
  return names;
}

namespace detail {

ParamReader::ParamReader(std::string_view filter, const FilterParams& params)
    : filter_(filter), params_(params) {}

double ParamReader::get(const std::string& key, double fallback, double lo, double hi, bool lo_open,
                        bool hi_open) {
  known_.push_back(key);
  const auto it = params_.find(key);
  if (it == params_.end()) return fallback;
  const double v = it->second;
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    throw core::Error("--param", key,
                      "expected a value in " + std::string(lo_open ? "(" : "[") +
                          format_double(lo) + ", " + format_double(hi) + (hi_open ? ")" : "]") +
                          " for filter '" + filter_ + "', got " + format_double(v));
  }
  return v;
}

void ParamReader::finish() const {
  for (const auto& [key, value] : params_) {
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
      std::string list;
      for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
      throw core::Error("--param", key,
                        "not a parameter of filter '" + filter_ + "' (expected one of: " +
                            (list.empty() ? std::string("none") : list) + ")");
    }
  }
}

void check_update(std::string_view filter, core::Ticks t_last, bool has_last, core::Ticks t,
                  const std::optional<core::Vec3>& p_W) {
  if (has_last && t < t_last) {
    throw core::Error(std::string(filter), "t",
                      "non-decreasing time (got tick " + std::to_string(t) + " after tick " +
                          std::to_string(t_last) + ")");
  }
  if (p_W && !p_W->allFinite()) {
    throw core::Error(std::string(filter), "p_W", "a finite measurement (or none)");
  }
}

}  // namespace detail
}  // namespace trackgrasp::tracking

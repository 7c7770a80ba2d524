// core/yaml_reader.hpp.
#include "trackgrasp/core/yaml_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

// A quoted scalar ('0.3') or an explicit !!str is a string, whatever it looks like.
bool is_string_typed(const YAML::Node& n) {
  return n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str";
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string describe_yaml(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      return "\"" + n.Scalar() + "\"";
    default:
      return "an undefined node";
  }
}

std::string nearest_key(const std::string& name, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& k : known) {
    const std::size_t d = edit_distance(name, k);
    if (d < best_d) best_d = d, best = k;
  }
  return best_d <= std::max<std::size_t>(1, name.size() / 2) ? best : std::string();
}

YamlReader::YamlReader(std::filesystem::path file)
    : file_(std::move(file)), file_string_(file_.string()) {}

YamlReader::YamlReader(std::filesystem::path file, YAML::Node document)
    : file_(std::move(file)),
      file_string_(file_.string()),
      document_(YAML::Clone(document)),
      in_memory_(true) {}

YAML::Node YamlReader::load() const {
  if (in_memory_) return YAML::Clone(document_);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file_, ec))
    fail("", "cannot open the file (expected a scenario YAML file)");
  const std::uintmax_t size = std::filesystem::file_size(file_, ec);
  if (!ec && size > kMaxYamlFileBytes)
    fail("", "a scenario file of at most " + std::to_string(kMaxYamlFileBytes) + " bytes, got " +
                 std::to_string(size));
  try {
    return YAML::LoadFile(file_string_);
  } catch (const YAML::Exception& e) {
    fail("", "not valid YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                 std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

YAML::Node YamlReader::section(const YAML::Node& root, const std::string& name) const {
  if (!root.IsDefined() || root.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
  if (!root.IsMap()) fail("", "expected a mapping of sections (world:, render:, ...) at the top");
  YAML::Node found(YAML::NodeType::Undefined);
  int count = 0;
  for (const auto& kv : root)
    if (kv.first.IsScalar() && kv.first.Scalar() == name) {
      found = kv.second;
      ++count;
    }
  if (count > 1) fail(name, "duplicate key");
  return found;
}

void YamlReader::fail(const std::string& key, const std::string& expected) const {
  throw Error(file_string_, key, expected);
}

YamlFields YamlReader::mapping(const YAML::Node& node, const std::string& key,
                               const std::vector<std::string>& known) const {
  YamlFields out;
  if (!node.IsDefined() || node.IsNull()) return out;
  if (!node.IsMap()) fail(key, "expected a mapping, got " + describe_yaml(node));
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) fail(key, "expected plain keys, got " + describe_yaml(kv.first));
    const std::string name = kv.first.Scalar();
    const std::string full = key + "." + name;
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      const std::string near = nearest_key(name, known);
      fail(full, "unknown key" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                     " (expected one of: " + list + ")");
    }
    if (!out.emplace(name, kv.second).second) fail(full, "duplicate key");
  }
  return out;
}

double YamlReader::number(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar() || is_string_typed(n))
    fail(key, std::string("expected a number, got ") + (n.IsScalar() ? "the string " : "") +
                  describe_yaml(n));
  std::string text = n.Scalar();
  if (!text.empty() && text.front() == '+') text.erase(0, 1);
  // YAML's own spellings of the non-finite floats (1.2 core schema), which from_chars lacks.
  for (const char* special :
       {".nan", ".NaN", ".NAN", ".inf", ".Inf", ".INF", "-.inf", "-.Inf", "-.INF"})
    if (text == special) fail(key, "expected a finite number, got " + describe_yaml(n));
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty())
    fail(key, "expected a number, got " + describe_yaml(n));
  if (!std::isfinite(v)) fail(key, "expected a finite number, got " + describe_yaml(n));
  return v;
}

double YamlReader::number_in(const YAML::Node& n, const std::string& key, double lo,
                             double hi) const {
  const double v = number(n, key);
  if (v < lo || v > hi)
    fail(key, "expected a number in [" + fmt(lo) + ", " + fmt(hi) + "], got " + describe_yaml(n));
  return v;
}

std::int64_t YamlReader::integer(const YAML::Node& n, const std::string& key, std::int64_t lo,
                                 std::int64_t hi) const {
  const std::string expected =
      "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got ";
  if (!n.IsScalar() || is_string_typed(n)) fail(key, expected + describe_yaml(n));
  const std::string& text = n.Scalar();
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v, 10);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
    fail(key, expected + describe_yaml(n));
  return v;
}

bool YamlReader::boolean(const YAML::Node& n, const std::string& key) const {
  if (n.IsScalar() && !is_string_typed(n)) {
    const std::string& t = n.Scalar();
    if (t == "true" || t == "True" || t == "TRUE") return true;
    if (t == "false" || t == "False" || t == "FALSE") return false;
  }
  fail(key, "expected true or false, got " + describe_yaml(n));
}

std::string YamlReader::text(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar() || n.Scalar().empty()) fail(key, "expected a string, got " + describe_yaml(n));
  return n.Scalar();
}

std::vector<double> YamlReader::numbers(const YAML::Node& n, const std::string& key,
                                        std::size_t count, const std::string& shape) const {
  if (!n.IsSequence() || n.size() != count)
    fail(key, "expected a list of " + std::to_string(count) + " numbers " + shape + ", got " +
                  describe_yaml(n) + (n.IsSequence() ? " of " + std::to_string(n.size()) : ""));
  std::vector<double> v;
  for (std::size_t i = 0; i < count; ++i)
    v.push_back(number(n[i], key + "[" + std::to_string(i) + "]"));
  return v;
}

Vec3 YamlReader::vec3(const YAML::Node& n, const std::string& key) const {
  const auto v = numbers(n, key, 3, "[x, y, z]");
  return {v[0], v[1], v[2]};
}

void YamlReader::any(const YamlFields& f, const std::string& sec, const char* name,
                     double& out) const {
  if (const auto it = f.find(name); it != f.end()) out = number(it->second, sec + "." + name);
}

void YamlReader::positive(const YamlFields& f, const std::string& sec, const char* name,
                          double& out) const {
  if (const auto it = f.find(name); it != f.end()) {
    const std::string key = sec + "." + name;
    out = number(it->second, key);
    if (!(out > 0.0)) fail(key, "expected a positive number, got " + describe_yaml(it->second));
  }
}

void YamlReader::non_negative(const YamlFields& f, const std::string& sec, const char* name,
                              double& out) const {
  if (const auto it = f.find(name); it != f.end()) {
    const std::string key = sec + "." + name;
    out = number(it->second, key);
    if (!(out >= 0.0)) fail(key, "expected a number >= 0, got " + describe_yaml(it->second));
  }
}

void YamlReader::fraction(const YamlFields& f, const std::string& sec, const char* name,
                          double& out) const {
  in_range(f, sec, name, 0.0, 1.0, out);
}

void YamlReader::in_range(const YamlFields& f, const std::string& sec, const char* name, double lo,
                          double hi, double& out) const {
  if (const auto it = f.find(name); it != f.end())
    out = number_in(it->second, sec + "." + name, lo, hi);
}

void YamlReader::point(const YamlFields& f, const std::string& sec, const char* name,
                       Vec3& out) const {
  if (const auto it = f.find(name); it != f.end()) out = vec3(it->second, sec + "." + name);
}

void YamlReader::seed(const YamlFields& f, const std::string& sec, const char* name,
                      std::uint32_t& out) const {
  if (const auto it = f.find(name); it != f.end())
    out = static_cast<std::uint32_t>(
        integer(it->second, sec + "." + name, 0, std::numeric_limits<std::uint32_t>::max()));
}

}  // namespace trackgrasp::core

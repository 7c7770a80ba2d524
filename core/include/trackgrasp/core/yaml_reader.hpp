#pragma once
// Strict reading of scenario YAML sections, shared by every module that has one (world:,
// render:, cameras:, control:, ...). Strict because a typo in a scenario should stop the run,
// not silently fall back to a default: every key must be known (an unknown one is an error
// that names the nearest valid key), every value of the right type, finite and in range, and
// each error is a core::Error naming the file and the dotted key (world.track.radius_m), so a
// CLI prints one line.
//
//     const YamlReader r(file);
//     const YAML::Node root = r.load();                          // errors: missing, not YAML
//     const YAML::Node n = r.section(root, "control");            // undefined when absent
//     const YamlFields f = r.mapping(n, "control", {"link", "servo"});
//     r.positive(f, "control", "period_s", p.period_s);           // absent: default stays
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::core {

using YamlFields = std::map<std::string, YAML::Node>;

/// A scenario file is a few kB: beyond this size load() refuses it before reading it.
inline constexpr std::uintmax_t kMaxYamlFileBytes = 16u << 20;

/// "nothing", "a list", "a mapping" or the quoted scalar: how an error shows a bad value.
std::string describe_yaml(const YAML::Node& n);

/// Of `known`, the one closest to `name` by edit distance (for "did you mean"); "" if none is
/// within half of name's length.
std::string nearest_key(const std::string& name, const std::vector<std::string>& known);

class YamlReader {
 public:
  explicit YamlReader(std::filesystem::path file);
  /// A document already in memory (a built-in scenario, a file with --set overrides applied):
  /// load() returns a copy of it; errors still name `file` (relative paths in it resolve
  /// against file's folder).
  YamlReader(std::filesystem::path file, YAML::Node document);

  /// The whole file. Throws core::Error(file, "", ...) when it cannot be read, is not YAML or
  /// is larger than kMaxYamlFileBytes.
  YAML::Node load() const;
  /// The top-level section `name` of `root` (undefined when absent or the file is empty).
  /// Throws when root is not a mapping or holds `name` twice.
  YAML::Node section(const YAML::Node& root, const std::string& name) const;

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;

  /// The entries of mapping `node` at `key`, each checked against `known` (unknown keys name
  /// the nearest known one; duplicates are errors). An absent or empty node gives no entries.
  YamlFields mapping(const YAML::Node& node, const std::string& key,
                     const std::vector<std::string>& known) const;

  double number(const YAML::Node& n, const std::string& key) const;  // finite
  double number_in(const YAML::Node& n, const std::string& key, double lo, double hi) const;
  std::int64_t integer(const YAML::Node& n, const std::string& key, std::int64_t lo,
                       std::int64_t hi) const;  // base 10 only (yaml-cpp would read 010 as octal)
  bool boolean(const YAML::Node& n, const std::string& key) const;
  std::string text(const YAML::Node& n, const std::string& key) const;  // non-empty
  /// A named choice: the value of the option whose name n's text is; any other text fails
  /// with "one of NAME, NAME, ..., got 'TEXT'" at `key`. Aliases are further options.
  template <class E>
  E one_of(const YAML::Node& n, const std::string& key,
           std::initializer_list<std::pair<const char*, E>> options) const {
    const std::string t = text(n, key);
    std::string names;
    for (const auto& [name, value] : options) {
      if (t == name) return value;
      names += (names.empty() ? "" : ", ") + std::string(name);
    }
    fail(key, "one of " + names + ", got '" + t + "'");
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& key, std::size_t count,
                              const std::string& shape) const;
  Vec3 vec3(const YAML::Node& n, const std::string& key) const;

  // Field readers: leave `out` at its default when `name` is absent from `f`; `sec` is the
  // dotted key of the mapping `f` came from.
  void any(const YamlFields& f, const std::string& sec, const char* name, double& out) const;
  void positive(const YamlFields& f, const std::string& sec, const char* name, double& out) const;
  void non_negative(const YamlFields& f, const std::string& sec, const char* name,
                    double& out) const;
  void fraction(const YamlFields& f, const std::string& sec, const char* name, double& out) const;
  void in_range(const YamlFields& f, const std::string& sec, const char* name, double lo, double hi,
                double& out) const;
  void point(const YamlFields& f, const std::string& sec, const char* name, Vec3& out) const;
  void seed(const YamlFields& f, const std::string& sec, const char* name,
            std::uint32_t& out) const;

  const std::string& file() const { return file_string_; }
  const std::filesystem::path& path() const { return file_; }

 private:
  std::filesystem::path file_;
  std::string file_string_;
  YAML::Node document_{YAML::NodeType::Undefined};
  bool in_memory_ = false;
};

}  // namespace trackgrasp::core

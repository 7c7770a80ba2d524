// `trackgrasp sim` scenarios (scenario.hpp).
#include "trackgrasp/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>

#include "trackgrasp/control/control_config.hpp"
#include "trackgrasp/core/build_info.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/sha256.hpp"
#include "trackgrasp/core/yaml_reader.hpp"
#include "trackgrasp/render/scenario.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim {

namespace detail {
extern const std::string_view kDefaultScenarioYaml;  // default_scenario_embedded.cpp
extern const std::string_view kRenderScenarioYaml;   // render_scenario_embedded.cpp
}  // namespace detail

namespace {

using core::YamlFields;
using core::YamlReader;

const std::vector<std::string> kSections = {"world", "render", "cameras", "control",
                                            "sim",   "vision", "oracle"};
const std::vector<std::string> kSimKeys = {"mode",
                                           "duration_s",
                                           "seed",
                                           "latency_cycles",
                                           "lookahead_s",
                                           "pixel_noise_px",
                                           "filter",
                                           "filter_params",
                                           "dropouts",
                                           "faults",
                                           "gate_m",
                                           "hold_altitude",
                                           "altitude",
                                           "altitude_sight_share",
                                           "warmup_measurements",
                                           "ray_gap_max_m",
                                           "arm_coast_m",
                                           "start_tool_W",
                                           "start_q6",
                                           "bias_model",
                                           "bias_model_texture_m",
                                           "bias_model_samples",
                                           "bias_calibrate_after_m",
                                           "bias_calibration_m",
                                           "bias_cell_m",
                                           "host_calibration"};

/// `key=value` → (dotted path, YAML value), short keys expanded.
std::pair<std::vector<std::string>, YAML::Node> parse_override(const std::string& item) {
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
    throw core::Error("--set", item, "KEY=VALUE (e.g. world.train.s0_m=0.3 or speed=0.3)");
  std::string key = item.substr(0, eq);
  const std::string text = item.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw core::Error("--set " + key, text, "a YAML value (" + e.msg + ")");
  }
  if (key == "speed") {
    YAML::Node knot;
    knot["t_s"] = 0.0;
    knot["v_mps"] = value;
    YAML::Node knots(YAML::NodeType::Sequence);
    knots.push_back(knot);
    return {{"world", "train", "speed", "knots"}, knots};
  }
  static const std::vector<std::pair<std::string, std::string>> kShort = {
      {"filter", "sim.filter"},
      {"mode", "sim.mode"},
      {"seed", "sim.seed"},
      {"duration", "sim.duration_s"},
      {"pixel_noise", "sim.pixel_noise_px"}};
  for (const auto& [s, full] : kShort)
    if (key == s) key = full;
  std::vector<std::string> path;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot - start);
    if (part.empty()) throw core::Error("--set", item, "a dotted key without empty parts");
    path.push_back(part);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (std::find(kSections.begin(), kSections.end(), path.front()) == kSections.end()) {
    const std::string near = core::nearest_key(path.front(), kSections);
    throw core::Error("--set", item,
                      "a key under world, render, cameras, control, sim or vision" +
                          (near.empty() ? std::string() : " (did you mean '" + near + "'?)"));
  }
  return {path, value};
}

void apply_override(YAML::Node& root, const std::string& item) {
  const auto [path, value] = parse_override(item);
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  // yaml-cpp's operator[] on a non-const node returns a handle into the tree: walk by
  // reassignment of handles, creating mappings where absent.
  std::vector<YAML::Node> chain = {root};
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    YAML::Node parent = chain.back();
    if (!parent.IsMap() && !parent.IsNull())
      throw core::Error("--set", item, "a key whose parents are mappings");
    YAML::Node child = parent[path[i]];
    if (!child.IsDefined() || child.IsNull()) {
      parent[path[i]] = YAML::Node(YAML::NodeType::Map);
      child = parent[path[i]];
    }
    chain.push_back(child);
  }
  YAML::Node parent = chain.back();
  if (!parent.IsMap()) throw core::Error("--set", item, "a key whose parents are mappings");
  parent[path.back()] = value;
}

HostVision parse_mode(const YamlReader& r, const YAML::Node& n) {
  return r.one_of<HostVision>(n, "sim.mode",
                              {{"model", HostVision::kModel},
                               {"render", HostVision::kRender},
                               {"perfect", HostVision::kPerfect}});
}

void read_dropouts(const YamlReader& r, const YAML::Node& n, std::vector<Dropout>& out) {
  if (!n.IsDefined() || n.IsNull()) return;
  if (!n.IsSequence()) r.fail("sim.dropouts", "a list of {start_s, duration_s, camera}");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string key = "sim.dropouts[" + std::to_string(i) + "]";
    const YamlFields f = r.mapping(n[i], key, {"start_s", "duration_s", "camera"});
    Dropout d;
    if (!f.count("start_s") || !f.count("duration_s")) r.fail(key, "both start_s and duration_s");
    r.non_negative(f, key, "start_s", d.start_s);
    r.in_range(f, key, "duration_s", 1e-6, 3600.0, d.duration_s);
    if (const auto it = f.find("camera"); it != f.end())
      d.camera = r.one_of<int>(it->second, key + ".camera", {{"0", 0}, {"1", 1}, {"both", -1}});
    out.push_back(d);
  }
}

TimeWindow read_window(const YamlReader& r, const YamlFields& f, const std::string& key) {
  if (!f.count("start_s") || !f.count("duration_s")) r.fail(key, "both start_s and duration_s");
  TimeWindow w;
  r.non_negative(f, key, "start_s", w.start_s);
  r.in_range(f, key, "duration_s", 1e-6, 3600.0, w.duration_s);
  return w;
}

void read_faults(const YamlReader& r, const YAML::Node& n, FaultParams& p) {
  const std::string sec = "sim.faults";
  const YamlFields f = r.mapping(
      n, sec,
      {"outlier_probability", "frame_drop_probability", "distractor", "link_bursts", "stalls"});
  r.fraction(f, sec, "outlier_probability", p.outlier_probability);
  r.fraction(f, sec, "frame_drop_probability", p.frame_drop_probability);
  if (const auto it = f.find("distractor"); it != f.end()) {
    const std::string key = sec + ".distractor";
    const YamlFields d = r.mapping(
        it->second, key, {"weight", "start_s", "duration_s", "centre_W", "radius_m", "speed_mps"});
    r.fraction(d, key, "weight", p.distractor_weight);
    p.distractor = read_window(r, d, key);
    r.point(d, key, "centre_W", p.distractor_centre_W);
    r.in_range(d, key, "radius_m", 1e-3, 5.0, p.distractor_radius_m);
    r.in_range(d, key, "speed_mps", -5.0, 5.0, p.distractor_speed_mps);
  }
  const auto list = [&](const char* name, auto&& each) {
    const auto it = f.find(name);
    if (it == f.end() || it->second.IsNull()) return;
    const std::string key = sec + "." + name;
    if (!it->second.IsSequence()) r.fail(key, "a list of mappings");
    for (std::size_t i = 0; i < it->second.size(); ++i)
      each(it->second[i], key + "[" + std::to_string(i) + "]");
  };
  list("link_bursts", [&](const YAML::Node& e, const std::string& key) {
    const YamlFields b = r.mapping(
        e, key,
        {"start_s", "duration_s", "drop_probability", "corrupt_probability", "extra_latency_s"});
    LinkBurst lb;
    const TimeWindow w = read_window(r, b, key);
    lb.start_s = w.start_s;
    lb.duration_s = w.duration_s;
    r.fraction(b, key, "drop_probability", lb.drop_probability);
    r.fraction(b, key, "corrupt_probability", lb.corrupt_probability);
    r.in_range(b, key, "extra_latency_s", 0.0, 10.0, lb.extra_latency_s);
    p.link_bursts.push_back(lb);
  });
  list("stalls", [&](const YAML::Node& e, const std::string& key) {
    p.stalls.push_back(read_window(r, r.mapping(e, key, {"start_s", "duration_s"}), key));
  });
}

// sim.host_calibration: the host's own calibration (host_calibration.hpp).
void read_host_calibration(const YamlReader& r, const YAML::Node& n, HostCalibrationParams& p) {
  if (!n.IsDefined() || n.IsNull()) return;
  const std::string s = "sim.host_calibration";
  const YamlFields f =
      r.mapping(n, s, {"views", "square_m", "reference_square_m", "seed", "reference_corner_W"});
  if (const auto it = f.find("views"); it != f.end())
    p.views = static_cast<int>(r.integer(it->second, s + ".views", 3, 200));
  r.in_range(f, s, "square_m", 1e-3, 1.0, p.square_m);
  r.in_range(f, s, "reference_square_m", 1e-3, 1.0, p.reference_square_m);
  if (const auto it = f.find("seed"); it != f.end())
    p.seed = static_cast<std::uint32_t>(r.integer(it->second, s + ".seed", 0, 0xffffffffLL));
  if (const auto it = f.find("reference_corner_W"); it != f.end() && !it->second.IsNull())
    p.reference_corner_W = r.vec3(it->second, s + ".reference_corner_W");
}

// oracle: what the host may be handed beyond DESIGN §10 (summary.json lists each one on).
void read_oracle(const YamlReader& r, const YAML::Node& n, ArmRunConfig& c) {
  if (!n.IsDefined() || n.IsNull()) return;
  const YamlFields f = r.mapping(n, "oracle", {"true_rig", "ego_render", "bias_synthesis"});
  if (const auto it = f.find("ego_render"); it != f.end())
    c.render_vision.ego_render = r.boolean(it->second, "oracle.ego_render");
  if (const auto it = f.find("bias_synthesis"); it != f.end())
    c.bias_synthesis = r.boolean(it->second, "oracle.bias_synthesis");
  if (const auto it = f.find("true_rig"); it != f.end())
    c.oracle_true_rig =
        r.one_of<ArmRunConfig::OracleSwitch>(it->second, "oracle.true_rig",
                                             {{"auto", ArmRunConfig::OracleSwitch::kAuto},
                                              {"true", ArmRunConfig::OracleSwitch::kOn},
                                              {"false", ArmRunConfig::OracleSwitch::kOff}});
}

void read_sim(const YamlReader& r, const YAML::Node& root, SimScenario& s) {
  const YAML::Node n = r.section(root, "sim");
  if (n.IsMap() && n["bias_synthesis"])
    r.fail("sim.bias_synthesis",
           "moved to oracle.bias_synthesis (an oracle: the simulator's renderer; docs/host.md)");
  const YamlFields f = r.mapping(n, "sim", kSimKeys);
  ArmRunConfig& c = s.run;
  c.vision = HostVision::kModel;
  c.duration_s = 30.0;
  const auto node = [&](const char* k) {
    const auto it = f.find(k);
    return it == f.end() ? YAML::Node(YAML::NodeType::Undefined) : it->second;
  };
  if (const YAML::Node m = node("mode"); m.IsDefined()) c.vision = parse_mode(r, m);
  r.in_range(f, "sim", "duration_s", 1e-3, 3600.0, c.duration_s);
  if (const YAML::Node v = node("seed"); v.IsDefined())
    c.seed = static_cast<std::uint64_t>(
        r.integer(v, "sim.seed", 0, std::numeric_limits<std::int64_t>::max()));
  if (const YAML::Node v = node("latency_cycles"); v.IsDefined())
    c.latency_cycles = static_cast<int>(r.integer(v, "sim.latency_cycles", 0, 600));
  double lookahead_s = 0.1;
  r.in_range(f, "sim", "lookahead_s", 0.0, 2.0, lookahead_s);
  r.in_range(f, "sim", "pixel_noise_px", 0.0, 50.0, c.pixel_noise_px);
  if (const YAML::Node v = node("filter"); v.IsDefined()) c.filter = r.text(v, "sim.filter");
  if (const YAML::Node v = node("filter_params"); v.IsDefined()) {
    if (!v.IsMap() && !v.IsNull()) r.fail("sim.filter_params", "a mapping NAME: number");
    if (v.IsMap())
      for (const auto& kv : v) {
        // A key that is a list or a mapping ({[theta]: 1}) has no string form: yaml-cpp's
        // as<std::string> would throw its own exception, without the file (fuzz/regressions).
        if (!kv.first.IsScalar())
          r.fail("sim.filter_params", "plain NAME keys, got " + core::describe_yaml(kv.first));
        const std::string name = kv.first.Scalar();
        c.filter_params[name] = r.number(kv.second, "sim.filter_params." + name);
      }
  }
  try {
    tracking::make_filter(c.filter, c.filter_params);
  } catch (const core::Error& e) {
    r.fail("sim.filter", e.what());
  } catch (const std::exception& e) {
    r.fail("sim.filter", e.what());
  }
  read_dropouts(r, node("dropouts"), c.dropouts);
  read_faults(r, node("faults"), c.faults);
  r.in_range(f, "sim", "gate_m", 0.0, 10.0, c.gate_m);
  r.in_range(f, "sim", "ray_gap_max_m", 0.0, 10.0, c.ray_gap_max_m);
  if (const YAML::Node v = node("hold_altitude"); v.IsDefined())
    c.hold_altitude = r.boolean(v, "sim.hold_altitude");
  if (const YAML::Node v = node("warmup_measurements"); v.IsDefined())
    c.warmup_measurements = static_cast<int>(r.integer(v, "sim.warmup_measurements", 1, 6000));
  r.in_range(f, "sim", "arm_coast_m", 0.0, 10.0, c.arm_coast_m);
  if (const YAML::Node v = node("bias_model"); v.IsDefined())
    c.bias_model = r.boolean(v, "sim.bias_model");
  r.in_range(f, "sim", "bias_model_texture_m", 0.0, 1.0, c.bias_model_texture_m);
  if (const YAML::Node v = node("bias_model_samples"); v.IsDefined())
    c.bias_model_samples = static_cast<int>(r.integer(v, "sim.bias_model_samples", 1, 16));
  r.in_range(f, "sim", "bias_calibrate_after_m", 0.0, 100.0, c.bias_calibrate_after_m);
  r.in_range(f, "sim", "bias_calibration_m", 0.1, 10.0, c.bias_calibration_m);
  r.in_range(f, "sim", "bias_cell_m", 0.005, 0.2, c.bias_cell_m);
  read_host_calibration(r, node("host_calibration"), c.host_calibration);
  // A point [x, y, z], or null / absent: the hover over the train's start.
  if (const YAML::Node v = node("start_tool_W"); v.IsDefined() && !v.IsNull())
    c.start_tool_W = r.vec3(v, "sim.start_tool_W");
  if (const YAML::Node v = node("start_q6"); v.IsDefined())
    c.start_q6_most_room =
        r.one_of<bool>(v, "sim.start_q6", {{"most_room", true}, {"mid_range", false}});
  if (const YAML::Node v = node("altitude"); v.IsDefined())
    c.altitude_from_track =
        r.one_of<bool>(v, "sim.altitude", {{"filtered", false}, {"track", true}});
  r.in_range(f, "sim", "altitude_sight_share", 0.0, 1.0, c.altitude_sight_share);
  // The host predicts capture + latency + look-ahead: the whole vision delay is compensated
  // and the paper's 100 ms goes on top (the trajectory generator's α-β-γ covers its period).
  const YAML::Node ctl = r.section(root, "control");
  if (ctl.IsMap() && ctl["trajectory"] && ctl["trajectory"].IsMap() &&
      ctl["trajectory"]["host_horizon_s"])
    r.fail("control.trajectory.host_horizon_s",
           "no value in a sim scenario: it is sim.latency_cycles / 60 + sim.lookahead_s");
  c.control.trajectory.host_horizon_s =
      c.latency_cycles * core::ticks_to_seconds(core::kTicksPerCycle) + lookahead_s;
}

}  // namespace

namespace {

void flatten_parameter_set(const std::string& file, const std::string& prefix,
                           const YAML::Node& node, std::vector<std::string>& out) {
  for (const auto& item : node) {
    const std::string key = prefix + item.first.as<std::string>();
    const YAML::Node& value = item.second;
    if (value.IsMap() && value.size() > 0) {
      flatten_parameter_set(file, key + ".", value, out);
      continue;
    }
    if (!value.IsDefined() || (value.IsMap() && value.size() == 0))
      throw core::Error(file, key, "a value");
    YAML::Emitter text;
    text << YAML::Flow << value;
    out.push_back(key + "=" + text.c_str());
  }
}

}  // namespace

std::vector<std::string> parameter_set_overrides(const std::string& file) {
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw core::Error(file, "--params", "a readable parameter-set file");
  } catch (const YAML::Exception& e) {
    throw core::Error(file, "line " + std::to_string(e.mark.line + 1), "valid YAML: " + e.msg);
  }
  if (!doc.IsMap() || doc.size() == 0)
    throw core::Error(file, "document", "a map of the scenario keys the set overrides");
  std::vector<std::string> out;
  flatten_parameter_set(file, "", doc, out);
  return out;
}

std::optional<std::string_view> builtin_scenario_yaml(const std::string& name) {
  if (name == "default") return detail::kDefaultScenarioYaml;
  if (name == "render") return detail::kRenderScenarioYaml;
  return std::nullopt;
}

std::string_view to_string(HostVision mode) {
  switch (mode) {
    case HostVision::kPerfect:
      return "perfect";
    case HostVision::kModel:
      return "model";
    case HostVision::kRender:
      return "render";
  }
  return "?";
}

SimScenario load_sim_scenario(const std::string& file_or_default,
                              const std::vector<std::string>& overrides) {
  YAML::Node root;
  if (const std::optional<std::string_view> text = builtin_scenario_yaml(file_or_default)) {
    root = YAML::Load(std::string(*text));
  } else {
    root = YamlReader(file_or_default).load();  // errors: missing, unreadable, not YAML
  }
  return load_sim_scenario_document(file_or_default, root, overrides);
}

SimScenario load_sim_scenario_document(const std::string& file_or_default, YAML::Node root,
                                       const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) apply_override(root, o);
  const YamlReader r(std::filesystem::path(file_or_default), root);
  if (root.IsDefined() && !root.IsNull()) {
    if (!root.IsMap()) r.fail("", "expected a mapping of sections (world:, sim:, ...)");
    for (const auto& kv : root) {
      if (!kv.first.IsScalar())
        r.fail("", "plain section names (world:, sim:, ...), got " + core::describe_yaml(kv.first));
      const std::string k = kv.first.Scalar();
      if (std::find(kSections.begin(), kSections.end(), k) == kSections.end()) {
        const std::string near = core::nearest_key(k, kSections);
        r.fail(k, "a section world, render, cameras, control, sim, vision or oracle" +
                      (near.empty() ? std::string() : " (did you mean '" + near + "'?)"));
      }
    }
  }
  SimScenario s;
  s.source = file_or_default;
  s.overrides = overrides;
  {
    YAML::Emitter e;
    e << root;
    s.resolved_yaml = std::string(e.c_str()) + "\n";
  }
  s.run.world = world::load_world_params(r);
  s.run.control = control::load_control_params(r);
  s.render = render::load_render_params(r);
  s.run.rig = render::load_rig(r, s.run.world, s.render);
  s.run.render = s.render;
  read_sim(r, root, s);
  s.run.render_vision = default_render_vision_params();
  read_render_vision_params(r, r.section(root, "vision"), s.run.render_vision);
  read_oracle(r, r.section(root, "oracle"), s.run);  // after vision: it sets ego_render
  s.run.render_vision.sensor.seed ^= s.run.seed * 0x9e3779b97f4a7c15ULL;
  // One seed varies every random source of the run; each component keeps its own stream.
  s.render.sensor.seed ^= s.run.seed * 0x9e3779b97f4a7c15ULL;
  s.run.render.sensor.seed = s.render.sensor.seed;
  try {
    s.run.validate();
  } catch (const core::Error& e) {
    r.fail("sim", e.what());
  }
  return s;
}

RunProvenance provenance_of(const SimScenario& s) {
  return {std::string(core::version()), std::string(core::git_commit()),
          core::sha256_hex(s.resolved_yaml), s.overrides};
}

}  // namespace trackgrasp::sim

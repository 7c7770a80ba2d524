// The `control:` section of a scenario file (control_config.hpp).
#include "trackgrasp/control/control_config.hpp"

#include <cmath>
#include <limits>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/yaml_reader.hpp"

namespace trackgrasp::control {
namespace {

using core::YamlFields;
using core::YamlReader;

/// Runs a struct's validate() and reports its error under the section's dotted key.
template <class Validate>
void checked(const YamlReader& r, const std::string& sec, Validate validate) {
  try {
    validate();
  } catch (const core::Error& e) {
    r.fail(sec + "." + e.field(), e.expected());
  }
}

void read_link(const YamlReader& r, const YAML::Node& n, SerialLinkParams& p) {
  const std::string s = "control.link";
  const YamlFields f = r.mapping(
      n, s, {"baud", "latency_s", "jitter_s", "drop_probability", "corrupt_probability", "seed"});
  if (const auto it = f.find("baud"); it != f.end())
    p.baud = static_cast<int>(r.integer(it->second, s + ".baud", 1, 10'000'000));
  r.non_negative(f, s, "latency_s", p.latency_s);
  r.non_negative(f, s, "jitter_s", p.jitter_s);
  r.fraction(f, s, "drop_probability", p.drop_probability);
  r.fraction(f, s, "corrupt_probability", p.corrupt_probability);
  if (const auto it = f.find("seed"); it != f.end())
    p.seed = static_cast<std::uint64_t>(
        r.integer(it->second, s + ".seed", 0, std::numeric_limits<std::int64_t>::max()));
  checked(r, s, [&] { p.validate(); });
}

void read_trajectory(const YamlReader& r, const YAML::Node& n, TrajectoryGeneratorParams& p) {
  const std::string s = "control.trajectory";
  const YamlFields f = r.mapping(n, s,
                                 {"period_s", "host_horizon_s", "abg_theta", "max_extrapolation_s",
                                  "heading_alpha", "tool_max_speed_mps", "tool_max_accel_mps2",
                                  "tool_braking_fraction", "tool_joint_fraction"});
  r.positive(f, s, "period_s", p.period_s);
  r.non_negative(f, s, "host_horizon_s", p.host_horizon_s);
  r.any(f, s, "abg_theta", p.abg_theta);
  r.positive(f, s, "max_extrapolation_s", p.max_extrapolation_s);
  r.positive(f, s, "heading_alpha", p.heading_alpha);
  r.positive(f, s, "tool_max_speed_mps", p.tool.max_speed_mps);
  r.non_negative(f, s, "tool_max_accel_mps2", p.tool.max_accel_mps2);
  r.positive(f, s, "tool_braking_fraction", p.tool.braking_fraction);
  r.positive(f, s, "tool_joint_fraction", p.tool.joint_fraction);
  checked(r, s, [&] { p.validate(); });
}

void read_servo(const YamlReader& r, const YAML::Node& n, JointServoParams& p) {
  const std::string s = "control.servo";
  const YamlFields f = r.mapping(n, s,
                                 {"step_us", "natural_frequency_radps", "damping_ratio",
                                  "braking_fraction", "max_extrapolation_s"});
  // 1 kHz or finer (issue 5): a whole number of microseconds up to 1000.
  if (const auto it = f.find("step_us"); it != f.end())
    p.step_ticks = r.integer(it->second, s + ".step_us", 1, 1000) * core::kTicksPerMicrosecond;
  double wn = p.natural_frequency_radps[0], zeta = p.damping_ratio[0];
  r.positive(f, s, "natural_frequency_radps", wn);
  r.positive(f, s, "damping_ratio", zeta);
  p.natural_frequency_radps.fill(wn);  // one value for every joint in the file
  p.damping_ratio.fill(zeta);
  r.any(f, s, "braking_fraction", p.braking_fraction);
  r.non_negative(f, s, "max_extrapolation_s", p.max_extrapolation_s);
  checked(r, s, [&] { p.validate(); });
}

void read_gripper(const YamlReader& r, const YAML::Node& n, GripperParams& p) {
  const std::string s = "control.gripper";
  const YamlFields f = r.mapping(n, s, {"open_width_m", "closing_time_s"});
  r.positive(f, s, "open_width_m", p.open_width_m);
  r.positive(f, s, "closing_time_s", p.closing_time_s);
  checked(r, s, [&] { p.validate(); });
}

void read_grasp(const YamlReader& r, const YAML::Node& n, GraspSchemaParams& p) {
  const std::string s = "control.grasp";
  const YamlFields f = r.mapping(n, s,
                                 {"safety_height_m",
                                  "grasp_height_m",
                                  "stable_residual_m",
                                  "stable_steps",
                                  "settle_tolerance_m",
                                  "abort_residual_m",
                                  "abort_coast_s",
                                  "intercept_s",
                                  "profile",
                                  "abort_retreat_s",
                                  "lift_height_m",
                                  "lift_s",
                                  "closed_loop_intercept",
                                  "settle_jaw_tolerance_rad",
                                  "min_track_m",
                                  "approach_s",
                                  "park_until_stable",
                                  "q6_room_gate",
                                  "q6_room_margin_rad",
                                  "straight_curvature_1pm",
                                  "straight_entry_s",
                                  "close_jaw_tolerance_rad",
                                  "close_wait_s",
                                  "consistency_lag_s",
                                  "consistency_heading_rad",
                                  "consistency_m"});
  r.positive(f, s, "safety_height_m", p.safety_height_m);
  r.non_negative(f, s, "grasp_height_m", p.grasp_height_m);
  r.positive(f, s, "stable_residual_m", p.stable_residual_m);
  if (const auto it = f.find("stable_steps"); it != f.end())
    p.stable_steps = static_cast<int>(r.integer(it->second, s + ".stable_steps", 1, 100000));
  r.positive(f, s, "settle_tolerance_m", p.settle_tolerance_m);
  r.positive(f, s, "abort_residual_m", p.abort_residual_m);
  r.any(f, s, "abort_coast_s", p.abort_coast_s);
  r.positive(f, s, "intercept_s", p.intercept_s);
  if (const auto it = f.find("profile"); it != f.end())
    p.profile = r.one_of<DriveProfile>(
        it->second, s + ".profile",
        {{"quintic", DriveProfile::kQuintic}, {"cosine", DriveProfile::kCosine}});
  r.positive(f, s, "abort_retreat_s", p.abort_retreat_s);
  r.positive(f, s, "lift_height_m", p.lift_height_m);
  r.positive(f, s, "lift_s", p.lift_s);
  if (const auto it = f.find("closed_loop_intercept"); it != f.end())
    p.closed_loop_intercept = r.boolean(it->second, s + ".closed_loop_intercept");
  r.positive(f, s, "settle_jaw_tolerance_rad", p.settle_jaw_tolerance_rad);
  r.non_negative(f, s, "min_track_m", p.min_track_m);
  r.non_negative(f, s, "straight_curvature_1pm", p.straight_curvature_1pm);
  r.non_negative(f, s, "straight_entry_s", p.straight_entry_s);
  r.non_negative(f, s, "close_jaw_tolerance_rad", p.close_jaw_tolerance_rad);
  r.non_negative(f, s, "close_wait_s", p.close_wait_s);
  r.non_negative(f, s, "approach_s", p.approach_s);
  if (const auto it = f.find("park_until_stable"); it != f.end())
    p.park_until_stable = r.boolean(it->second, s + ".park_until_stable");
  if (const auto it = f.find("q6_room_gate"); it != f.end())
    p.q6_room_gate = r.boolean(it->second, s + ".q6_room_gate");
  r.non_negative(f, s, "q6_room_margin_rad", p.q6_room_margin_rad);
  r.non_negative(f, s, "consistency_lag_s", p.consistency_lag_s);
  r.positive(f, s, "consistency_heading_rad", p.consistency_heading_rad);
  r.positive(f, s, "consistency_m", p.consistency_m);
}

}  // namespace

void ControlParams::validate() const {
  link.validate();
  trajectory.validate();
  servo.validate();
  gripper.validate();
  grasp.validate();
  if (grasp.close_s != gripper.closing_time_s)
    throw core::Error("grasp", "close_s", "the gripper's closing_time_s");
}

ControlParams default_control_params() { return ControlParams{}; }

ControlParams load_control_params(const std::filesystem::path& scenario_file) {
  return load_control_params(YamlReader(scenario_file));
}

ControlParams load_control_params(const core::YamlReader& r) {
  ControlParams p = default_control_params();
  const YAML::Node c = r.section(r.load(), "control");
  const YamlFields f = r.mapping(c, "control", {"link", "trajectory", "servo", "gripper", "grasp"});
  const auto node = [&](const char* k) {
    const auto it = f.find(k);
    return it == f.end() ? YAML::Node(YAML::NodeType::Undefined) : it->second;
  };
  read_link(r, node("link"), p.link);
  read_trajectory(r, node("trajectory"), p.trajectory);
  read_servo(r, node("servo"), p.servo);
  read_gripper(r, node("gripper"), p.gripper);
  read_grasp(r, node("grasp"), p.grasp);
  p.grasp.close_s = p.gripper.closing_time_s;  // one closing time
  checked(r, "control.grasp", [&] { p.grasp.validate(); });
  return p;
}

}  // namespace trackgrasp::control

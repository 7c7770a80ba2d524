#pragma once
// The `control:` section of a scenario file: the serial link, the trajectory generator, the
// joint servos, the gripper and the grasp schema, every value with its default in the struct
// it configures (serial_link.hpp, trajectory_generator.hpp, servo.hpp, gripper.hpp,
// grasp_schema.hpp). Schema: scenarios/default.yaml.
//
//     control:
//       link:       {baud: 38400, latency_s: 0.002, jitter_s: 0.001, drop_probability: 0.0,
//                    corrupt_probability: 0.0, seed: 1}
//       trajectory: {period_s: 0.02, host_horizon_s: 0.35, abg_theta: 0.5,
//                    max_extrapolation_s: 0.5}
//       servo:      {step_us: 1000, natural_frequency_radps: 25, damping_ratio: 1,
//                    braking_fraction: 0.8, max_extrapolation_s: 0.1}
//       gripper:    {open_width_m: 0.09, closing_time_s: 0.15}
//       grasp:      {safety_height_m: 0.08, grasp_height_m: 0.03, stable_residual_m: 0.005,
//                    stable_steps: 25, settle_tolerance_m: 0.01, abort_residual_m: 0.015,
//                    intercept_s: 0.6, profile: quintic, abort_retreat_s: 0.2,
//                    lift_height_m: 0.1, lift_s: 0.5, closed_loop_intercept: false}
//
// The schema's closing time is the gripper's (one value, gripper.closing_time_s). Errors are
// core::Error(file, dotted key, expected) — unknown keys name the nearest valid one — and the
// range checks are each struct's own validate(), reported under the dotted key.
#include <filesystem>

#include "trackgrasp/control/grasp_schema.hpp"
#include "trackgrasp/control/gripper.hpp"
#include "trackgrasp/control/serial_link.hpp"
#include "trackgrasp/control/servo.hpp"
#include "trackgrasp/control/trajectory_generator.hpp"

namespace trackgrasp::core {
class YamlReader;
}

namespace trackgrasp::control {

struct ControlParams {
  SerialLinkParams link;
  TrajectoryGeneratorParams trajectory;
  JointServoParams servo;
  GripperParams gripper;
  GraspSchemaParams grasp;
  /// Every part's validate(); the schema's close_s must equal the gripper's closing time.
  void validate() const;
};

/// The defaults (also what an absent `control:` section gives).
ControlParams default_control_params();

/// Reads the `control:` section (other sections are left to their readers).
ControlParams load_control_params(const std::filesystem::path& scenario_file);
/// The same from a reader (a document in memory: core::YamlReader's second constructor).
ControlParams load_control_params(const core::YamlReader& reader);

}  // namespace trackgrasp::control

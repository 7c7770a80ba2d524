#pragma once
// Safety invariants of the closed loop, checked after every servo step (1 kHz by default) of
// every run and counted in summary.json (issue 7): the arm never leaves its joint limits,
// speeds or accelerations (control/puma560.hpp), the jaw tips never go below the table, and the
// tool stays inside the workspace box — the table's footprint grown by kWorkspaceMarginM, from
// the table up to kWorkspaceTopM above the shoulder. A count is the number of servo steps on
// which that invariant failed (one step may fail several); `first` says which and when.
#include <cstdint>
#include <string>

#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/control/transform_equation.hpp"
#include "trackgrasp/core/ticks.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim {

inline constexpr double kWorkspaceMarginM = 0.10;
inline constexpr double kWorkspaceTopM = 0.60;
/// Numerical slack on the speed and acceleration checks: the servo clamps to exactly the limit.
inline constexpr double kLimitSlack = 1e-9;

struct SafetyCounts {
  std::uint64_t steps_checked = 0;
  std::uint64_t joint_limit = 0, speed_limit = 0, accel_limit = 0;
  std::uint64_t tool_below_table = 0, outside_workspace = 0;
  std::string first;  // the first violation, "" if none
  std::uint64_t violations() const {
    return joint_limit + speed_limit + accel_limit + tool_below_table + outside_workspace;
  }
};

class SafetyMonitor {
 public:
  SafetyMonitor(const world::WorldParams& world, const control::TransformEquation& equation);
  /// One servo step's state (joints, speeds, accelerations) at tick t.
  void check(core::Ticks t, const control::JointVector& q, const control::JointVector& qd,
             const control::JointVector& qdd);
  const SafetyCounts& counts() const { return counts_; }

 private:
  void note(core::Ticks t, const std::string& what);
  control::TransformEquation eq_;
  double table_z_, x_lo_, x_hi_, y_lo_, y_hi_, z_hi_;
  SafetyCounts counts_;
};

}  // namespace trackgrasp::sim

// Safety invariants (safety.hpp).
#include "trackgrasp/sim/safety.hpp"

#include <cmath>

#include "trackgrasp/core/csv.hpp"

namespace trackgrasp::sim {

SafetyMonitor::SafetyMonitor(const world::WorldParams& w, const control::TransformEquation& eq)
    : eq_(eq),
      table_z_(w.table.centre_W.z()),
      x_lo_(w.table.centre_W.x() - 0.5 * w.table.size_x_m - kWorkspaceMarginM),
      x_hi_(w.table.centre_W.x() + 0.5 * w.table.size_x_m + kWorkspaceMarginM),
      y_lo_(w.table.centre_W.y() - 0.5 * w.table.size_y_m - kWorkspaceMarginM),
      y_hi_(w.table.centre_W.y() + 0.5 * w.table.size_y_m + kWorkspaceMarginM),
      z_hi_(w.X_WS.translation().z() + kWorkspaceTopM) {}

void SafetyMonitor::note(core::Ticks t, const std::string& what) {
  if (counts_.first.empty())
    counts_.first = what + " at t = " + core::shortest_text(core::ticks_to_seconds(t)) + " s";
}

void SafetyMonitor::check(core::Ticks t, const control::JointVector& q,
                          const control::JointVector& qd, const control::JointVector& qdd) {
  ++counts_.steps_checked;
  bool pos = false, vel = false, acc = false;
  for (std::size_t j = 0; j < 6; ++j) {
    const control::JointLimits& L = control::kPuma560Joints[j];
    if (!(q[j] >= L.min_rad - kLimitSlack && q[j] <= L.max_rad + kLimitSlack)) {
      if (!pos) note(t, "joint " + std::to_string(j + 1) + " beyond its limit");
      pos = true;
    }
    if (!(std::abs(qd[j]) <= L.max_speed_radps * (1 + kLimitSlack))) {
      if (!vel) note(t, "joint " + std::to_string(j + 1) + " beyond its speed limit");
      vel = true;
    }
    if (!(std::abs(qdd[j]) <= L.max_accel_radps2 * (1 + kLimitSlack))) {
      if (!acc) note(t, "joint " + std::to_string(j + 1) + " beyond its acceleration limit");
      acc = true;
    }
  }
  counts_.joint_limit += pos;
  counts_.speed_limit += vel;
  counts_.accel_limit += acc;
  const core::Vec3 p = eq_.X_WT(control::puma560_fk(q)).translation();
  if (!(p.z() >= table_z_)) {
    ++counts_.tool_below_table;
    note(t, "jaw tips below the table");
  }
  if (!(p.x() >= x_lo_ && p.x() <= x_hi_ && p.y() >= y_lo_ && p.y() <= y_hi_ && p.z() <= z_hi_)) {
    ++counts_.outside_workspace;
    note(t, "tool outside the workspace");
  }
}

}  // namespace trackgrasp::sim

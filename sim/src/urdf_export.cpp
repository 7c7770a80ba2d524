// The PUMA 560 with its gripper as URDF (urdf_export.hpp).
#include "trackgrasp/sim/urdf_export.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "arm_solids.hpp"
#include "trackgrasp/control/puma560.hpp"

namespace trackgrasp::sim {
namespace {

using core::Vec3;

// The shortest text that reads back as the same double (std::to_chars); no "-0".
std::string num(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v == 0.0 ? 0.0 : v);
  return std::string(buf, r.ptr);
}

std::string xyz(const Vec3& p) { return num(p.x()) + " " + num(p.y()) + " " + num(p.z()); }

// URDF's rpy (R = Rz(yaw) · Ry(pitch) · Rx(roll)) of a rotation.
Vec3 rpy_of(const core::Mat3& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  if (std::abs(std::cos(pitch)) < 1e-12)  // gimbal lock: roll absorbs the yaw
    return Vec3(std::atan2(-R(1, 2), R(1, 1)), pitch, 0.0);
  return Vec3(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
}

std::string origin(const Vec3& p, const Vec3& rpy) {
  return "<origin xyz=\"" + xyz(p) + "\" rpy=\"" + xyz(rpy) + "\"/>";
}

// One solid as both visual and collision geometry.
void solid(std::ostream& o, const detail::ArmSolid& s) {
  const std::string g = s.kind == detail::ArmSolid::Kind::kCylinder
                            ? "<geometry><cylinder radius=\"" + num(s.size.x()) + "\" length=\"" +
                                  num(s.size.z()) + "\"/></geometry>"
                            : "<geometry><box size=\"" + xyz(s.size) + "\"/></geometry>";
  for (const char* kind : {"visual", "collision"})
    o << "    <" << kind << ">" << origin(s.at, s.rpy) << g << "</" << kind << ">\n";
}

// A link with its solids (arm_solids.hpp).
void link(std::ostream& o, const std::vector<detail::ArmSolid>& solids, int index) {
  o << "  <link name=\"" << detail::kArmLinkNames[static_cast<std::size_t>(index)] << "\">\n";
  for (const detail::ArmSolid& s : solids)
    if (s.link == index) solid(o, s);
  o << "  </link>\n";
}

void revolute(std::ostream& o, int i) {
  const control::JointLimits& lim = control::kPuma560Joints[static_cast<std::size_t>(i - 1)];
  Vec3 p = Vec3::Zero(), rpy = Vec3::Zero();
  if (i >= 2) {
    const control::DhRow& prev = control::kPuma560Dh[static_cast<std::size_t>(i - 2)];
    p = Vec3(prev.a_m, 0, prev.d_m);
    rpy = Vec3(prev.alpha_rad, 0, 0);
  }
  o << "  <joint name=\"joint_" << i << "\" type=\"revolute\">\n"
    << "    <parent link=\""
    << (i == 1 ? std::string("base_link") : "link_" + std::to_string(i - 1))
    << "\"/>\n    <child link=\"link_" << i << "\"/>\n    " << origin(p, rpy)
    << "\n    <axis xyz=\"0 0 1\"/>\n    <limit lower=\"" << num(lim.min_rad) << "\" upper=\""
    << num(lim.max_rad) << "\" velocity=\"" << num(lim.max_speed_radps) << "\" effort=\"0\"/>\n"
    << "  </joint>\n";
}

void fixed(std::ostream& o, const char* name, const char* parent, const char* child, const Vec3& p,
           const Vec3& rpy) {
  o << "  <joint name=\"" << name << "\" type=\"fixed\">\n    <parent link=\"" << parent
    << "\"/>\n    <child link=\"" << child << "\"/>\n    " << origin(p, rpy) << "\n  </joint>\n";
}

// The tool link; the fingers on their prismatic joints.
void gripper(std::ostream& o, const std::vector<detail::ArmSolid>& solids, double open_width_m) {
  link(o, solids, detail::kToolLink);
  for (const int index : {detail::kFingerLeftLink, detail::kFingerRightLink}) {
    const std::string_view name = detail::kArmLinkNames[static_cast<std::size_t>(index)];
    link(o, solids, index);
    o << "  <joint name=\"" << name << "_joint\" type=\"prismatic\">\n"
      << "    <parent link=\"tool\"/>\n    <child link=\"" << name << "\"/>\n    "
      << origin(Vec3::Zero(), Vec3::Zero()) << "\n    <axis xyz=\"0 "
      << num(index == detail::kFingerLeftLink ? 1.0 : -1.0)
      << " 0\"/>\n    <limit lower=\"0\" upper=\"" << num(0.5 * open_width_m)
      << "\" velocity=\"1\" effort=\"0\"/>\n  </joint>\n";
  }
}

}  // namespace

std::string puma560_urdf(const core::Pose& X_WS, double gripper_length_m, double open_width_m) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n"
    << "<!-- The PUMA 560 and its gripper, written by trackgrasp (sim/urdf_export.hpp). -->\n"
    << "<robot name=\"puma560\">\n  <link name=\"world\"/>\n";
  fixed(o, "world_to_base", "world", "base_link", X_WS.translation(), rpy_of(X_WS.linear()));
  const std::vector<detail::ArmSolid> solids = detail::arm_solids(gripper_length_m, open_width_m);
  link(o, solids, 0);
  for (int i = 1; i <= 6; ++i) {
    revolute(o, i);
    link(o, solids, i);
  }
  const control::DhRow& last = control::kPuma560Dh[5];
  fixed(o, "link_6_to_flange", "link_6", "flange", Vec3(last.a_m, 0, last.d_m),
        Vec3(last.alpha_rad, 0, 0));
  o << "  <link name=\"flange\"/>\n";
  fixed(o, "flange_to_tool", "flange", "tool", Vec3(0, 0, gripper_length_m), Vec3::Zero());
  gripper(o, solids, open_width_m);
  o << "</robot>\n";
  return o.str();
}

}  // namespace trackgrasp::sim

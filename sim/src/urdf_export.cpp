// The PUMA 560 with its gripper as URDF (urdf_export.hpp).
#include "trackgrasp/sim/urdf_export.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>

#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/world/arm_geometry.hpp"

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

// A cylinder along the local z axis of the frame `at`/`rpy`, as both visual and collision.
void cylinder(std::ostream& o, const Vec3& at, const Vec3& rpy, double r, double length) {
  const std::string g =
      "<geometry><cylinder radius=\"" + num(r) + "\" length=\"" + num(length) + "\"/></geometry>";
  for (const char* kind : {"visual", "collision"})
    o << "    <" << kind << ">" << origin(at, rpy) << g << "</" << kind << ">\n";
}

void box(std::ostream& o, const Vec3& at, const Vec3& size) {
  const std::string g = "<geometry><box size=\"" + xyz(size) + "\"/></geometry>";
  for (const char* kind : {"visual", "collision"})
    o << "    <" << kind << ">" << origin(at, Vec3::Zero()) << g << "</" << kind << ">\n";
}

// Link i (1..6) in its own frame (DH frame i−1 turned by q_i): the joint's drum on z, the d
// offset along z, the a offset along x at z = d — as render/src/meshes.cpp draws them.
void arm_link(std::ostream& o, int i) {
  const control::DhRow& row = control::kPuma560Dh[static_cast<std::size_t>(i - 1)];
  const double r = world::kArmLinkRadiusM[static_cast<std::size_t>(i)];
  const double drum = r + world::kArmJointDrumExtraM;
  o << "  <link name=\"link_" << i << "\">\n";
  cylinder(o, Vec3::Zero(), Vec3::Zero(), drum, 2.0 * drum);
  if (row.d_m != 0.0) cylinder(o, Vec3(0, 0, 0.5 * row.d_m), Vec3::Zero(), r, std::abs(row.d_m));
  if (row.a_m != 0.0)
    cylinder(o, Vec3(0.5 * row.a_m, 0, row.d_m), Vec3(0, 0.5 * std::numbers::pi, 0), r,
             std::abs(row.a_m));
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

// The tool link: the flange from T6 down to the palm, the palm; the fingers on their joints.
void gripper(std::ostream& o, double length_m, double open_width_m) {
  namespace g = world;
  const double palm_z0 = -g::kFingerLengthM - g::kPalmDepthM, palm_z1 = -g::kFingerLengthM;
  const double reach = 0.5 * open_width_m + g::kFingerThicknessM;
  o << "  <link name=\"tool\">\n";
  cylinder(o, Vec3(0, 0, 0.5 * (-length_m + palm_z0)), Vec3::Zero(), g::kWristRadiusM,
           palm_z0 + length_m);
  box(o, Vec3(0, 0, 0.5 * (palm_z0 + palm_z1)),
      Vec3(2 * g::kPalmHalfXM, 2 * reach, palm_z1 - palm_z0));
  o << "  </link>\n";
  for (const double side : {1.0, -1.0}) {
    const std::string name = side > 0 ? "finger_left" : "finger_right";
    o << "  <link name=\"" << name << "\">\n";
    box(o, Vec3(0, side * 0.5 * g::kFingerThicknessM, -0.5 * g::kFingerLengthM),
        Vec3(g::kFingerWidthM, g::kFingerThicknessM, g::kFingerLengthM));
    o << "  </link>\n  <joint name=\"" << name << "_joint\" type=\"prismatic\">\n"
      << "    <parent link=\"tool\"/>\n    <child link=\"" << name << "\"/>\n    "
      << origin(Vec3::Zero(), Vec3::Zero()) << "\n    <axis xyz=\"0 " << num(side)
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
  const double r0 = world::kArmLinkRadiusM[0];
  const double pedestal = world::kPedestalHeightM - 0.05;  // drawn from −0.672 to −0.05 m
  o << "  <link name=\"base_link\">\n";
  cylinder(o, Vec3(0, 0, -0.05 - 0.5 * pedestal), Vec3::Zero(), r0, pedestal);
  o << "  </link>\n";
  for (int i = 1; i <= 6; ++i) {
    revolute(o, i);
    arm_link(o, i);
  }
  const control::DhRow& last = control::kPuma560Dh[5];
  fixed(o, "link_6_to_flange", "link_6", "flange", Vec3(last.a_m, 0, last.d_m),
        Vec3(last.alpha_rad, 0, 0));
  o << "  <link name=\"flange\"/>\n";
  fixed(o, "flange_to_tool", "flange", "tool", Vec3(0, 0, gripper_length_m), Vec3::Zero());
  gripper(o, gripper_length_m, open_width_m);
  o << "</robot>\n";
  return o.str();
}

}  // namespace trackgrasp::sim

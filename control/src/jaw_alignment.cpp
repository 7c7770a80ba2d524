// Joint 6's jaw alignment across the heading (jaw_alignment.hpp).
#include "trackgrasp/control/jaw_alignment.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

constexpr const char* kSource = "jaw alignment";

void check_options(const JawAlignmentOptions& o) {
  if (!std::isfinite(o.limit_margin_rad) || o.limit_margin_rad < 0.0 || o.limit_margin_rad >= 1.0)
    throw core::Error(kSource, "limit_margin_rad",
                      "expected 0 ≤ margin < 1 rad, got " + std::to_string(o.limit_margin_rad));
  if (!std::isfinite(o.along_approach_tol) || o.along_approach_tol < 0.0 ||
      o.along_approach_tol >= 1.0)
    throw core::Error(kSource, "along_approach_tol",
                      "expected 0 ≤ tol < 1, got " + std::to_string(o.along_approach_tol));
  const JointLimits& l = o.q6_limits;
  if (!std::isfinite(l.min_rad) || !std::isfinite(l.max_rad) ||
      l.max_rad - l.min_rad - 2.0 * o.limit_margin_rad <= std::numbers::pi)
    throw core::Error(kSource, "q6_limits",
                      "expected finite limits spanning more than π plus twice the margin");
}

JawAlignment fallback(double q6_reference_rad, JawAlignStatus status, double lo, double hi) {
  JawAlignment out;
  out.status = status;
  out.q6_rad = std::isfinite(q6_reference_rad) ? std::clamp(q6_reference_rad, lo, hi) : 0.0;
  out.turn_rad = std::isfinite(q6_reference_rad) ? out.q6_rad - q6_reference_rad : 0.0;
  return out;
}

}  // namespace

core::Mat3 R_O_tool_down() { return core::Vec3(1.0, -1.0, -1.0).asDiagonal(); }

core::Mat3 R_WT_down_jaws_across(double heading_rad) {
  // Rz(ψ) · R_down: x_T = (cos ψ, sin ψ, 0) along the heading, z_T = −z_W, y_T = z_T × x_T.
  return Eigen::AngleAxisd(heading_rad, core::Vec3::UnitZ()).toRotationMatrix() * R_O_tool_down();
}

JawAlignment jaw_q6_from_tool(double heading_rad, const core::Mat3& R_WT, double q6_at_R_WT_rad,
                              double q6_reference_rad, const JawAlignmentOptions& options) {
  check_options(options);
  const double lo = options.q6_limits.min_rad + options.limit_margin_rad;
  const double hi = options.q6_limits.max_rad - options.limit_margin_rad;
  if (!std::isfinite(heading_rad) || !R_WT.allFinite() || !std::isfinite(q6_at_R_WT_rad) ||
      !std::isfinite(q6_reference_rad))
    return fallback(q6_reference_rad, JawAlignStatus::kInvalidInput, lo, hi);

  // The heading's component across the approach axis: what the jaws can be put across.
  const core::Vec3 h(std::cos(heading_rad), std::sin(heading_rad), 0.0);
  const core::Vec3 z = R_WT.col(2);
  const core::Vec3 h_across = h - h.dot(z) * z;
  if (h_across.norm() <= options.along_approach_tol)
    return fallback(q6_reference_rad, JawAlignStatus::kHeadingAlongApproach, lo, hi);

  // R_WT·Rz(δ) has x_T' = cos δ·x_T + sin δ·y_T: along h_across for this δ, so y_T' ⟂ h.
  const double delta = std::atan2(h_across.dot(R_WT.col(1)), h_across.dot(R_WT.col(0)));
  const double q6_star = q6_at_R_WT_rad + delta;
  // The half-turn equivalents q6* + kπ; those inside [lo, hi] have k in [k_lo, k_hi] (never
  // empty: the range spans more than π). The nearest the reference is the rounded k, clamped.
  const double pi = std::numbers::pi;
  const double k_nearest = std::round((q6_reference_rad - q6_star) / pi);
  const double k_lo = std::ceil((lo - q6_star) / pi);
  const double k_hi = std::floor((hi - q6_star) / pi);
  const double k = std::clamp(k_nearest, k_lo, k_hi);

  JawAlignment out;
  out.q6_rad = std::clamp(q6_star + k * pi, lo, hi);  // the clamp only guards rounding
  out.turn_rad = out.q6_rad - q6_reference_rad;
  out.limit_forced = k != k_nearest;
  return out;
}

JawAlignment jaw_q6_for_heading(double heading_rad, const core::Mat3& R_WS, const JointVector& q,
                                double q6_reference_rad, const JawAlignmentOptions& options) {
  for (double v : q)
    if (!std::isfinite(v)) {
      check_options(options);
      return fallback(q6_reference_rad, JawAlignStatus::kInvalidInput,
                      options.q6_limits.min_rad + options.limit_margin_rad,
                      options.q6_limits.max_rad - options.limit_margin_rad);
    }
  const core::Mat3 R_WT = R_WS * puma560_fk(q).linear();
  return jaw_q6_from_tool(heading_rad, R_WT, q[5], q6_reference_rad, options);
}

}  // namespace trackgrasp::control

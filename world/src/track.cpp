// OvalTrack: the stadium, arc-length parameterised (see world.hpp for the layout of s).
#include <cmath>
#include <numbers>
#include <string>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

constexpr double kPi = std::numbers::pi;

void require(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) throw core::Error("world::OvalTrack", field, expected);
}

}  // namespace

OvalTrack::OvalTrack(const TrackParams& params) : params_(params) {
  require(std::isfinite(params.radius_m) && params.radius_m > 0.0, "track.radius_m",
          "expected a positive finite radius");
  require(std::isfinite(params.straight_m) && params.straight_m >= 0.0, "track.straight_m",
          "expected a finite length >= 0");
  require(params.centre_W.allFinite(), "track.centre_W", "expected a finite position");
  require(std::isfinite(params.yaw_rad), "track.yaw_rad", "expected a finite angle");
  require(std::isfinite(params.long_axis_yaw0_rad), "track.long_axis_yaw0_rad",
          "expected a finite angle");
  length_m_ = 2.0 * params.straight_m + 2.0 * kPi * params.radius_m;
  const double yaw = params.long_axis_yaw0_rad + params.yaw_rad;
  cos_yaw_ = std::cos(yaw);
  sin_yaw_ = std::sin(yaw);
}

double OvalTrack::wrap(double s_m) const {
  if (!std::isfinite(s_m))
    throw core::Error("world::OvalTrack", "s_m", "expected a finite arc length");
  double s = std::fmod(s_m, length_m_);
  if (s < 0.0) s += length_m_;
  // fmod of a tiny negative number plus the length can round up to the length itself.
  if (s >= length_m_) s = 0.0;
  return s;
}

TrackPoint OvalTrack::at(double s_m) const {
  const double s = wrap(s_m);
  const double half = 0.5 * params_.straight_m;
  const double r = params_.radius_m;
  const double straight = params_.straight_m;
  const double bend = kPi * r;

  // Position (x, y) and heading in K; the four pieces in the order s meets them.
  double x = 0.0, y = 0.0, heading_K = 0.0, curvature = 0.0;
  if (s < straight) {  // first straight, y_K = −r, heading +x_K
    x = -half + s;
    y = -r;
    heading_K = 0.0;
  } else if (s < straight + bend) {  // bend about (+half, 0), from −y_K round to +y_K
    const double phi = (s - straight) / r;
    x = half + r * std::sin(phi);
    y = -r * std::cos(phi);
    heading_K = phi;
    curvature = 1.0 / r;
  } else if (s < 2.0 * straight + bend) {  // second straight, y_K = +r, heading −x_K
    x = half - (s - straight - bend);
    y = r;
    heading_K = kPi;
  } else {  // bend about (−half, 0), from +y_K round to −y_K
    const double phi = (s - 2.0 * straight - bend) / r;
    x = -half - r * std::sin(phi);
    y = r * std::cos(phi);
    heading_K = kPi + phi;
    curvature = 1.0 / r;
  }

  TrackPoint tp;
  tp.p_W = params_.centre_W + Vec3(cos_yaw_ * x - sin_yaw_ * y, sin_yaw_ * x + cos_yaw_ * y, 0.0);
  const double heading_W = heading_K + params_.long_axis_yaw0_rad + params_.yaw_rad;
  tp.heading_rad = std::atan2(std::sin(heading_W), std::cos(heading_W));
  tp.curvature_1pm = curvature;
  return tp;
}

}  // namespace trackgrasp::world

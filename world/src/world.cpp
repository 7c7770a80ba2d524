// The world state at a tick: the train from its speed profile, the arm as the caller gave it.
#include "trackgrasp/world/world.hpp"

#include <cmath>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/arm_geometry.hpp"

namespace trackgrasp::world {

WorldParams default_world_params() {
  WorldParams p;
  p.track.random.region = tool_reach_region(p);
  return p;
}

bool PlanarRegion::contains(double x, double y, double margin_m) const {
  const double r = std::hypot(x - about_x, y - about_y);
  return x >= x_min + margin_m && x <= x_max - margin_m && y >= y_min + margin_m &&
         y <= y_max - margin_m && r >= min_radius_m + margin_m && r <= max_radius_m - margin_m;
}

PlanarRegion tool_reach_region(const WorldParams& p) {
  PlanarRegion g;
  g.x_min = p.table.centre_W.x() - 0.5 * p.table.size_x_m;
  g.x_max = p.table.centre_W.x() + 0.5 * p.table.size_x_m;
  g.y_min = p.table.centre_W.y() - 0.5 * p.table.size_y_m;
  g.y_max = p.table.centre_W.y() + 0.5 * p.table.size_y_m;
  g.about_x = p.X_WS.translation().x();
  g.about_y = p.X_WS.translation().y();
  g.min_radius_m = kToolReachMinM;
  g.max_radius_m = kToolReachMaxM;
  return g;
}

ArmState arm_state_from_links(const Pose& X_WS, const std::array<Pose, 7>& X_SL,
                              double gripper_length_m, const std::array<double, 6>& q,
                              double jaw_opening_m) {
  if (!std::isfinite(gripper_length_m) || gripper_length_m < 0.0)
    throw core::Error("world::arm_state_from_links", "gripper_length_m",
                      "expected a finite length >= 0");
  ArmState arm;
  arm.q = q;
  arm.jaw_opening_m = jaw_opening_m;
  for (std::size_t i = 0; i < X_SL.size(); ++i) arm.X_WL[i] = X_WS * X_SL[i];
  Pose X_T6T = Pose::Identity();
  X_T6T.translation() = Vec3(0.0, 0.0, gripper_length_m);
  arm.X_WT = arm.X_WL[6] * X_T6T;
  return arm;
}

WorldState world_state_at(const WorldParams& params, const Track& track, core::Ticks t,
                          const ArmState& arm) {
  WorldState w;
  w.t = t;
  w.arm = arm;

  TrainState& train = w.train;
  train.travelled_m = params.train.speed.distance_at(t);
  train.speed_mps = params.train.speed.speed_at(t);
  const double s = params.train.s0_m + train.travelled_m;
  train.s_m = track.wrap(s);
  if (!track.closed() && (s >= track.length_m() || s <= 0.0) && s != params.train.s0_m) {
    train.at_end = true;  // run into an end: it stays there
    train.speed_mps = 0.0;
  }
  train.track_point = track.at(train.s_m);
  // The body faces +s whatever the sign of the speed (world.hpp, frame Train).
  train.X_WTrain = train_pose(train.track_point.p_W, train.track_point.heading_rad);
  return w;
}

Pose train_pose(const Vec3& p_W, double heading_rad) {
  const double c = std::cos(heading_rad);
  const double s = std::sin(heading_rad);
  core::Mat3 R_WTrain;
  R_WTrain << c, -s, 0.0,  //
      s, c, 0.0,           //
      0.0, 0.0, 1.0;
  return core::make_pose(R_WTrain, p_W);
}

WorldState world_state_at(const WorldParams& params, core::Ticks t, const ArmState& arm) {
  return world_state_at(params, Track(params.track), t, arm);
}

}  // namespace trackgrasp::world

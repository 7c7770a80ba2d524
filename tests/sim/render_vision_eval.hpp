#pragma once
// The render vision mode's accuracy on the default scene (docs/render_vision.md): a train at a
// constant speed, the arm parked, following above the train or descending onto it, both
// cameras through RenderCentroidSource, midpoint triangulation against the train's true centre
// at the measurement tick. Shared by the tests and by the measurement harness of the doc.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <vector>

#include "trackgrasp/control/jaw_alignment.hpp"
#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/control/transform_equation.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/sim/render_vision.hpp"
#include "trackgrasp/tracking/triangulation.hpp"

namespace trackgrasp::sim::testing {

enum class ArmMotion {
  kParked,   // the arm still at world::kHoverPoseQ (in view, but not moving)
  kFollow,   // tool 0.08 m above the train's grasp point (its centre), jaws across the track
  kDescend,  // 120-cycle periods: 30 hovering, 60 descending to the grasp point, 30 there
};

struct EvalConfig {
  double speed_mps = 0.2;
  ArmMotion arm = ArmMotion::kFollow;
  int cycles = 600;
  RenderVisionParams vision = default_render_vision_params();
  render::RenderParams render{};
  /// The host's prediction handed to cycle() for the search window: the truth at the cycle
  /// plus this offset along the train's heading (a filter's typical lag); nullopt: none.
  std::optional<double> prediction_offset_m = 0.02;
  double prediction_cross_m = 0.0;  // and this across it
  /// Called after every cycle (for dumps); may be empty.
  std::function<void(int, const RenderCentroidSource&, const std::optional<StereoCentroids>&)>
      on_cycle;
};

struct EvalRow {
  core::Ticks measurement_tick = 0;
  std::array<std::optional<core::Vec2>, 2> uv;
  std::array<core::Vec2, 2> truth_uv;  // the train centre projected at the measurement tick
  bool triangulated = false;
  core::Vec3 err_m = core::Vec3::Zero();  // (along, cross, vertical) in the train's frame
  std::array<std::int64_t, 2> pixels = {0, 0};
};

struct EvalResult {
  std::vector<EvalRow> rows;  // one per output cycle
  int outputs = 0, both_valid = 0;
  core::Vec3 bias_mm = core::Vec3::Zero();  // mean (along, cross, vertical)
  core::Vec3 rms_mm = core::Vec3::Zero();
  double p95_norm_mm = 0.0;
  double us_per_cycle = 0.0;  // render + mask + PIPE, both cameras
  double valid_fraction() const { return outputs ? static_cast<double>(both_valid) / outputs : 0; }
};

inline world::WorldParams world_at_speed(double v_mps) {
  world::WorldParams w = world::default_world_params();
  w.train.speed.knots = {world::SpeedKnot{0, v_mps}};
  return w;
}

inline core::Vec3 train_centre_W(const world::WorldParams& wp, const world::WorldState& w) {
  return w.train.X_WTrain * core::Vec3(0, 0, 0.5 * wp.train.height_m);
}

/// A prediction of the train in w: its centre moved along_m along and cross_m across the
/// track, its heading.
inline TrainPrediction prediction_of(const world::WorldParams& wp, const world::WorldState& w,
                                     double along_m = 0.0, double cross_m = 0.0) {
  return {train_centre_W(wp, w) + along_m * w.train.X_WTrain.linear().col(0) +
              cross_m * w.train.X_WTrain.linear().col(1),
          w.train.track_point.heading_rad};
}

/// The arm for ArmMotion at cycle k, with IK seeded by (and updating) q.
inline world::ArmState arm_for(const world::WorldParams& wp, const control::TransformEquation& eq,
                               ArmMotion motion, int k, const world::WorldState& w,
                               control::JointVector& q) {
  if (motion != ArmMotion::kParked) {
    double h = 0.08;  // control::GraspSchemaParams::safety_height_m
    if (motion == ArmMotion::kDescend) {
      const int ph = k % 120;
      h = 0.08 * (1.0 - std::clamp((ph - 30) / 60.0, 0.0, 1.0));
    }
    const core::Vec3 p = w.train.X_WTrain * core::Vec3(0, 0, 0.03 + h);  // grasp_height_m 0.03
    // The jaws are symmetric: when q6 runs into its limit, turn the tool half round.
    for (const double turn : {0.0, std::numbers::pi}) {
      const control::IkChoice c = control::ik_for_tool(
          eq,
          core::make_pose(control::R_WT_down_jaws_across(w.train.track_point.heading_rad + turn),
                          p),
          q);
      if (c.status == control::IkStatus::kOk) {
        q = c.q;
        break;
      }
    }
  }
  return world::arm_state_from_links(wp.X_WS, control::puma560_link_poses(q), wp.gripper_length_m,
                                     q, 0.09);
}

inline EvalResult evaluate(const EvalConfig& cfg) {
  const world::WorldParams wp = world_at_speed(cfg.speed_mps);
  const world::Track track(wp.track);
  const core::StereoRig rig = render::default_rig(wp);
  const control::TransformEquation eq =
      control::TransformEquation::with_gripper(wp.X_WS, wp.gripper_length_m);
  RenderCentroidSource src(wp, rig, cfg.render, cfg.vision);
  control::JointVector q{};
  std::copy(world::kHoverPoseQ.begin(), world::kHoverPoseQ.end(), q.begin());
  EvalResult r;
  double seconds = 0.0;
  core::Vec3 sum = core::Vec3::Zero(), sum2 = core::Vec3::Zero();
  std::vector<double> norms;
  for (int k = 0; k < cfg.cycles; ++k) {
    const core::Ticks t = core::cycles_to_ticks(k);
    world::WorldState w = world::world_state_at(wp, track, t, world::ArmState{});
    w.arm = arm_for(wp, eq, cfg.arm, k, w, q);
    const auto t0 = std::chrono::steady_clock::now();
    std::optional<TrainPrediction> predicted;
    if (cfg.prediction_offset_m)
      predicted = prediction_of(wp, w, *cfg.prediction_offset_m, cfg.prediction_cross_m);
    const std::optional<StereoCentroids> c = src.cycle(t, w, predicted);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (cfg.on_cycle) cfg.on_cycle(k, src, c);
    if (!c) continue;
    ++r.outputs;
    EvalRow row;
    row.measurement_tick = c->measurement_tick;
    row.uv = c->uv;
    row.pixels = c->pixels;
    const world::WorldState truth =
        world::world_state_at(wp, track, c->measurement_tick, world::ArmState{});
    const core::Vec3 p_true = train_centre_W(wp, truth);
    for (int i = 0; i < 2; ++i)
      rig.cameras[static_cast<std::size_t>(i)].project(p_true,
                                                       row.truth_uv[static_cast<std::size_t>(i)]);
    const tracking::Triangulation tri =
        tracking::triangulate(rig, c->uv[0], c->uv[1], tracking::TriangulationMethod::kMidpoint);
    if (tri.ok()) {
      ++r.both_valid;
      row.triangulated = true;
      row.err_m = truth.train.X_WTrain.linear().transpose() * (tri.p_W - p_true);
      sum += 1e3 * row.err_m;
      sum2 += (1e3 * row.err_m).cwiseProduct(1e3 * row.err_m);
      norms.push_back(1e3 * row.err_m.norm());
    }
    r.rows.push_back(row);
  }
  if (r.both_valid > 0) {
    r.bias_mm = sum / r.both_valid;
    r.rms_mm = (sum2 / r.both_valid).cwiseSqrt();
    std::sort(norms.begin(), norms.end());
    r.p95_norm_mm = norms[static_cast<std::size_t>(0.95 * (norms.size() - 1))];
  }
  r.us_per_cycle = 1e6 * seconds / cfg.cycles;
  return r;
}

}  // namespace trackgrasp::sim::testing

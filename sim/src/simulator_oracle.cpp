// The simulator oracle (simulator_oracle.hpp): what the loop's host gets from the simulator.
#include "simulator_oracle.hpp"

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/default_rig.hpp"

namespace trackgrasp::sim::detail {

core::StereoRig true_rig_of(const ArmRunConfig& c) {
  return c.rig ? *c.rig : render::default_rig(c.world);
}

void render_without_train(render::Renderer& renderer, const world::WorldState& w,
                          std::int64_t frame, core::ImageView<std::uint8_t> out0,
                          core::ImageView<std::uint8_t> out1,
                          const std::array<render::PixelRect, 2>& regions) {
  const render::SceneLayers scene = renderer.layers();
  render::SceneLayers no_train = scene;
  no_train.train = false;
  renderer.set_layers(no_train);
  renderer.render_stereo(w, frame, out0, out1, regions);
  renderer.set_layers(scene);
}

SyntheticLap::SyntheticLap(const ArmRunConfig& c, const core::StereoRig& rig) {
  // The same PIPE program and window, but its own sensor noise (a host could not know the
  // real frames' noise) and no ego render (the arm that matters is still: a moving arm near
  // the train drops the measurement, sim.arm_coast_m).
  RenderVisionParams v = c.render_vision;
  v.sensor.seed ^= 0x5eed5eed5eedULL;
  v.ego_render = false;
  source_ = std::make_unique<RenderCentroidSource>(c.world, rig, c.render, v);
}

std::optional<host::SyntheticScene::Readout> SyntheticLap::cycle(
    core::Ticks t, const core::Vec3& put_W, double heading_rad,
    const host::TrainPrediction& window) {
  if (!now_) throw core::Error("oracle", "synthetic lap", "set_world before the host's cycle");
  world::WorldState w = *now_;
  w.train.X_WTrain = world::train_pose(put_W, heading_rad);
  const std::optional<StereoCentroids> sc = source_->cycle(t, w, window);
  if (!sc) return std::nullopt;
  return Readout{sc->capture_tick, sc->measurement_tick, sc->uv};
}

}  // namespace trackgrasp::sim::detail

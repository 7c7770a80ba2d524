#pragma once
// The simulator oracle (private to sim/): every place where the loop's host is handed
// something a real host could not know (DESIGN §10) — one file, so that each access is
// visible. The host module itself (host/) links neither world nor render; what it gets from
// here it gets through its own interfaces (HostParams, host::SyntheticScene).
//
//   true_rig_of           with oracle.true_rig, the host triangulates with the simulator's
//                         true rig (else with its own calibration, host_calibration.hpp)
//   render_without_train  the render mode's ego-motion mask: the true scene (appearance, light,
//                         shadows, the arm at its true q) drawn by the simulator's renderer
//                         without the train
//   SyntheticLap          the bias calibration's synthetic lap (ArmRunConfig::bias_synthesis):
//                         the same renderer and scene with a synthetic train where the host says
#include <memory>
#include <optional>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/host/host.hpp"
#include "trackgrasp/render/renderer.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/render_vision.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::sim::detail {

/// The scenario's true cameras: config.rig, or the default rig of the world. The host gets it
/// only as the oracle `true_rig` (ArmRunConfig::oracle_true_rig); else it calibrates its own.
core::StereoRig true_rig_of(const ArmRunConfig& config);

/// The ego-motion mask's frames (an oracle): `renderer` draws the world `w` without the train,
/// only the pixels of regions[c] of camera c (Renderer::render_stereo's regions).
void render_without_train(render::Renderer& renderer, const world::WorldState& w,
                          std::int64_t frame, core::ImageView<std::uint8_t> out0,
                          core::ImageView<std::uint8_t> out1,
                          const std::array<render::PixelRect, 2>& regions);

/// The bias calibration's synthetic scene (an oracle): the world as it was at the latest
/// set_world (the arm included) with the train put where the host says, rendered and run
/// through a second PIPE of the same program and window — its own sensor noise, no ego render.
class SyntheticLap : public host::SyntheticScene {
 public:
  SyntheticLap(const ArmRunConfig& config, const core::StereoRig& rig);
  /// The scene now (called every vision cycle, before the host's; `now` must outlive that
  /// cycle — the lap is rendered inside it).
  void set_world(const world::WorldState& now) { now_ = &now; }
  std::optional<Readout> cycle(core::Ticks t, const core::Vec3& put_W, double heading_rad,
                               const host::TrainPrediction& window) override;

 private:
  std::unique_ptr<RenderCentroidSource> source_;
  const world::WorldState* now_ = nullptr;
};

}  // namespace trackgrasp::sim::detail

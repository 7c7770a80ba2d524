#pragma once
// The closed loop's `render` vision mode (DESIGN §8): each 1/60 s vision cycle the world —
// train and the moving PUMA with its gripper — is rendered by OSMesa into both cameras, the two
// frames go through the emulated PIPE (pipe_emu::PipeEmulator, its own 15-cycle latency), and
// out come the two motion-energy centroids of the frames captured 15 cycles earlier.
// The tuning and the measured accuracy and speed are in docs/render_vision.md.
//
//     RenderCentroidSource vision(world, rig, render_params, default_render_vision_params());
//     for (Ticks t = 0;; t += core::kTicksPerCycle) {
//       const world::WorldState w = world::world_state_at(world, track, t, arm_now);
//       // The filter's prediction of the train for t (nullopt while acquiring):
//       if (const auto c = vision.cycle(t, w, TrainPrediction{p_W, heading_rad}))
//         tri = tracking::triangulate(rig, c->uv[0], c->uv[1], TriangulationMethod::kMidpoint);
//     }
//
// Timing contract (pipe_emu/emulator.hpp, DESIGN §3–4). Call n (n = 0, 1, ...) must be at tick
// t_n = t_0 + n · kTicksPerCycle (t_0 any multiple of kTicksPerCycle): it captures frame n
// of both cameras; once frames n − 2, n − 1, n are in the PIPE's frame buffer the measurement
// of I0 = frame n − 2 is computed; call n returns the measurement whose I0 is frame n − L,
// L = latency_cycles() (15 by default), so calls 0 .. L − 1 return nullopt and every later call
// returns exactly one StereoCentroids with capture_tick = t_n − L · kTicksPerCycle.
//
// The keep mask handed to the PIPE's ramp-AND stage (stage 10's keep input, pipe_emu/backend.hpp
// FrameSet::keep) for the measurement computed from frames n − 2 .. n:
//   search window   with a predicted train (cycle()'s `predicted`: centre and heading), only
//                   the pixels within window_radius_m of the segment centre ± window_half_
//                   length_m · heading (a capsule along the track, projected) are kept;
//                   without a prediction, all;
//   ego-motion mask (ego_render) the host knows the arm's joint angles, so it renders the
//                   scene without the train (the arm and its shadow at those angles) for each
//                   frame and drops the pixels where that image changes between the
//                   measurement's two frames (smoothed as the PIPE smooths, thresholded at
//                   ego_threshold_grey, grown by ego_dilate_px), inside the window's box.
// The defaults and what they achieve: docs/render_vision.md.
//
// Allocation: everything is sized in the constructor; cycle() allocates nothing, a moving arm
// included (tests/sim/render_vision_test.cpp counts operator new around cycle()).
// Determinism: the same (world, rig, render, vision) parameters and the same sequence of world
// states give identical centroids (the sensor noise is keyed by seed, camera and frame).
// Threads: the source owns a GL context; it belongs to the thread that constructs it.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/core/ticks.hpp"
#include "trackgrasp/core/yaml_reader.hpp"
#include "trackgrasp/host/host.hpp"
#include "trackgrasp/pipe_emu/backend.hpp"
#include "trackgrasp/pipe_emu/params.hpp"
#include "trackgrasp/render/render_params.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::pipe_emu {
class PipeEmulator;
class StageDumpWriter;
}  // namespace trackgrasp::pipe_emu
namespace trackgrasp::render {
class Renderer;  // render/renderer.hpp
}  // namespace trackgrasp::render

namespace trackgrasp::sim {

/// The host's prediction of the train for the search window (host/host.hpp).
using TrainPrediction = host::TrainPrediction;

/// What one PIPE readout gives the host: both cameras' centroids of the same frames.
struct StereoCentroids {
  core::Ticks capture_tick = 0;  // capture of the oldest frame used (I0)
  /// The mean capture time of the two frames the temporal derivative differenced (DESIGN §4:
  /// "a measurement is time-stamped at the mean capture time of the two frames that were
  /// differenced"): capture_tick + 1 cycle for I0−I2, + ½ cycle for I0−I1. Triangulated
  /// points are compared with the truth at this tick (docs/render_vision.md).
  core::Ticks measurement_tick = 0;
  /// Per camera (rig.cameras[0], [1]); nullopt = no motion found (fewer than min_pixels).
  std::array<std::optional<core::Vec2>, 2> uv;
  std::array<std::int64_t, 2> pixels = {0, 0};  // moving pixels each centroid came from
};

/// The render mode's vision parameters. Defaults: default_render_vision_params(), chosen and
/// measured in docs/render_vision.md. Scenario section `vision:` (read_render_vision_params).
struct RenderVisionParams {
  /// The PIPE program. Defaults tuned for the default rig, where the train moves only
  /// 0.3–0.9 px per frame at 10–30 cm/s: temporal pair I0−I2 (twice the displacement),
  /// 5x5 binomial smoothing (less noise in It and D), LUT gain K = 32 and threshold T = 8
  /// (keeps normal flow ≥ ~0.5 px per two frames), LUT noise floor it_floor = 3 (It ≤ 2 is
  /// sensor noise), the rest at DESIGN §4's defaults.
  pipe_emu::PipeParams pipe;
  pipe_emu::BackendKind backend = pipe_emu::BackendKind::kFused;
  /// The cameras' sensor effects in this mode; replaces RenderParams::sensor. Default σ = 1
  /// grey level of pixel noise and 0.2 % gain flicker: the whole image stays clean for
  /// acquisition. The renderer's σ = 2, 1 % works inside the search window (with it_floor 4)
  /// but floods the whole image (docs/render_vision.md).
  render::SensorParams sensor;
  /// Rendered ego-motion mask: the host renders its own model of the scene without the train
  /// (the static table and track, the arm at its known q, the arm's shadow) for every frame and
  /// drops the pixels where that image's difference between the measurement's two frames,
  /// smoothed like the PIPE's (5x5 binomial), reaches ego_threshold_grey (the PIPE's it_floor
  /// is 3), grown by ego_dilate_px (the 3x3 gradient and the capture of the real frames). The
  /// changes of the arm-only image are exactly the arm's and its shadow's motion energy: the
  /// gripper following the prediction no longer pulls the centroid toward it
  /// (docs/render_vision.md). Costs a second render per cycle.
  bool ego_render = true;
  int ego_threshold_grey = 3;
  int ego_dilate_px = 3;
  /// Search window around the predicted image position: when cycle() is given the host's
  /// predicted train, only pixels within window_radius_m of the segment from centre −
  /// window_half_length_m · heading to centre + window_half_length_m · heading count (that
  /// capsule projected: endpoints projected, radius r·f/depth px). Long along the track so
  /// that an along-track prediction error does not cut the train (a round 0.12 m window
  /// echoed 88 % of it into the measurement, this one 16 % with the arm still); narrow across it to
  /// leave out the gripper's shadow beside the train. window_radius_m = 0: no window even with a
  /// prediction.
  double window_radius_m = 0.07;
  double window_half_length_m = 0.09;
  /// A camera's centroid from fewer moving pixels is "no motion found" (nullopt).
  int min_pixels = 6;
  /// Throws core::Error("vision", field, expected).
  void validate() const;
};

RenderVisionParams default_render_vision_params();

/// Reads the optional `vision:` mapping `section` of a scenario into p, strictly (unknown keys
/// are errors naming the nearest known key; bad values name the dotted key):
///   vision:
///     sensor: {noise_sigma_grey: 1, gain_flicker: 0.002, seed: 1}
///     pipe: {profile: pipe1993, smooth: 5x5, border: replicate, temporal: I0-I2,
///            gradient_shift: 2, lut_gain: 32, threshold: 8, it_floor: 3}
///     backend: fused         # scalar | simd | fused
///     ego_render: true       # the rendered ego-motion mask
///     ego_threshold_grey: 3
///     ego_dilate_px: 3
///     window_radius_m: 0.07  # 0: no window
///     window_half_length_m: 0.09
///     min_pixels: 6
/// An absent section leaves p as it is. Then p.validate(), reported under "vision.<field>".
void read_render_vision_params(const core::YamlReader& reader, const YAML::Node& section,
                               RenderVisionParams& p);
/// The `vision:` section of a scenario file on top of default_render_vision_params().
RenderVisionParams load_render_vision_params(const std::filesystem::path& scenario_file);

class RenderCentroidSource {
 public:
  /// Creates the renderer (its GL context: render.gl), the PIPE for the rig's image size (both
  /// cameras must have one size) and the mask buffers. Throws core::Error on bad parameters.
  RenderCentroidSource(const world::WorldParams& world, const core::StereoRig& rig,
                       const render::RenderParams& render, const RenderVisionParams& vision);
  ~RenderCentroidSource();
  RenderCentroidSource(const RenderCentroidSource&) = delete;
  RenderCentroidSource& operator=(const RenderCentroidSource&) = delete;

  /// Vision cycle at tick t (see the timing contract above): renders `w` (train + w.arm: link
  /// poses, tool pose and jaw opening, as world::arm_state_from_links builds them from the
  /// servos' q), draws the arm mask, steps the PIPE, and returns the centroids that come out
  /// this cycle (captured latency_cycles() ago); nullopt while the pipe fills. Throws
  /// core::Error("vision", "t", ...) when t is not the next vision cycle.
  /// `predicted`: the host's prediction of the train for this cycle; with window_radius_m > 0
  /// it restricts the measurement to the search window around it, projected through the
  /// window rig (set_window_rig). nullopt: the whole image (acquisition; much less accurate
  /// with the arm in view, see the doc).
  std::optional<StereoCentroids> cycle(core::Ticks t, const world::WorldState& w,
                                       const std::optional<TrainPrediction>& predicted = {});

  /// The cameras the search window is projected through: the host's own (it programs the
  /// window from its prediction, DESIGN §10), which may differ from the rig the frames are
  /// rendered with; the same image size. Until set: the rendering rig. Throws core::Error for
  /// another image size.
  void set_window_rig(const core::StereoRig& rig);
  /// The camera's frame of the latest cycle (for a --video overlay).
  core::ConstImageView<std::uint8_t> frame(int camera) const;
  /// The keep mask handed to the PIPE this cycle (0 = dropped).
  core::ConstImageView<std::uint8_t> keep_mask(int camera) const;
  int latency_cycles() const;
  /// `trackgrasp sim --dump DIR --dump-cycles A:B`: every stage of both cameras of the
  /// measurements whose oldest frame was captured at vision cycles A..B (counted from the first
  /// call), written by pipe_emu::StageDumpWriter into DIR/cycle_<NNNNNN>/ (docs/stage_dumps.md).
  /// Throws core::Error("--dump", ...) when DIR cannot be created or A > B.
  void set_stage_dump(const std::filesystem::path& dir, std::int64_t first, std::int64_t last);
  std::int64_t dumped_cycles() const { return dumped_; }
  const RenderVisionParams& params() const { return vision_; }
  const render::Renderer& renderer() const { return *renderer_; }

 private:
  struct PixelBox {  // [x0, x1) x [y0, y1)
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  /// ego_render: the train-less frames of this cycle into slot `slot`.
  void render_ego_frames(const world::WorldState& w, std::int64_t frame, std::size_t slot);
  /// Camera c's keep mask set to the search window (or all); returns the box that may keep.
  PixelBox keep_window(int c, const std::optional<TrainPrediction>& predicted);
  /// Drops from camera c's keep mask, inside box, the pixels where the ego frames change.
  void drop_ego_motion(int c, std::size_t slot, const PixelBox& box);
  /// The PIPE's step on this cycle's frames and keep masks (and the stage dump).
  std::optional<StereoCentroids> step_pipe();

  world::WorldParams world_;
  core::StereoRig rig_;         // renders the frames
  core::StereoRig window_rig_;  // projects the search window (set_window_rig)
  RenderVisionParams vision_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<pipe_emu::PipeEmulator> pipe_;
  // Stage dumps (set_stage_dump): the measurements whose I0 was captured in [first, last].
  std::unique_ptr<pipe_emu::StageDumpWriter> dump_;
  std::vector<pipe_emu::StageImages> stages_;
  std::int64_t dump_first_ = 0, dump_last_ = -1, dumped_ = 0;
  std::array<core::Plane<std::uint8_t>, 2> frames_;
  // Per camera, the keep mask of the measurement computed this cycle.
  // ego_render: the train-less frames of the last three cycles (slot = call mod 3), per camera.
  std::array<std::array<core::Plane<std::uint8_t>, 2>, 3> ego_;
  core::Plane<std::int32_t> ego_tmp_;  // the horizontally smoothed difference
  std::array<core::Plane<std::uint8_t>, 2> keep_;
  core::Ticks first_tick_ = 0;
  std::int64_t calls_ = 0;
};

}  // namespace trackgrasp::sim

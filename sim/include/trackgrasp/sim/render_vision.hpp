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
// Windowed rendering (render_window, docs/render_vision.md "Windowed rendering"): each cycle
// draws, reads back and gives the sensor effects to only the rectangle of each frame that the
// PIPE's measurements can reach — the search window's box grown by the PIPE's filter margin
// (pipe_filter_margin_px: smoothing, gradient, isolated-pixel removal) and by
// render_window_slack_px for the next two measurements, which read this frame too; whole frames
// without a window (acquisition, the prediction out of view), with stage dumps and for
// set_whole_frames. A measurement whose window reaches beyond what its three frames had drawn
// is recomputed from frames re-drawn there (the repair: one more backend of the same program,
// overriding what the PIPE's delay line gives out for it). So every centroid equals the
// whole-frame rendering's bit for bit (tests/sim/render_window_test.cpp); the pixels outside
// the drawn rectangles are stale and nobody counts them.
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
  /// (docs/render_vision.md). Costs a second render per cycle. An oracle (the simulator's
  /// renderer and scene: docs/host.md, `oracle.ego_render`), so off by default.
  bool ego_render = false;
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
  /// Windowed rendering (the header's "Windowed rendering"): draw only what the PIPE's
  /// measurements can count; false draws every frame whole (the reference; same centroids).
  bool render_window = true;
  /// Pixels drawn beyond this cycle's window box and filter margin, so that the next two
  /// measurements (their windows a pixel or two further along) find this frame drawn; a window
  /// that moves further costs a repair, not a different result. 0..64.
  int render_window_slack_px = 8;
  /// Throws core::Error("vision", field, expected).
  void validate() const;
};

RenderVisionParams default_render_vision_params();

/// RenderVisionParams::ego_dilate_px's largest value.
inline constexpr int kMaxEgoDilatePx = 16;

/// The pixels around a kept pixel that its PIPE measurement reads in each of the three frames:
/// the smoothing's radius (1 for 3x3, 2 for 5x5), the 3x3 gradient's 1 and the 3x3 isolated-pixel
/// removal's 1 (DESIGN §4, stages 2, 5, 9); the temporal derivative, D, the LUT, the threshold
/// and the ramp-AND are per pixel.
int pipe_filter_margin_px(const pipe_emu::PipeParams& pipe);

/// Where a RenderCentroidSource's time went, summed over its cycles (steady_clock; `trackgrasp
/// bench sim`'s breakdown). Seconds; pixels drawn count both cameras.
struct RenderVisionTimes {
  std::int64_t cycles = 0;
  double scene_gl_s = 0, scene_readback_s = 0, scene_sensor_s = 0;  // the frames the PIPE reads
  double ego_gl_s = 0, ego_readback_s = 0, ego_sensor_s = 0;        // the ego mask's frames
  double mask_s = 0;         // the search window and the ego-motion drop
  double pipe_s = 0;         // the emulated PIPE's step (stages 1–12, both cameras)
  double repair_s = 0;       // re-drawn frames and recomputed measurements (render_window)
  std::int64_t repairs = 0;  // measurements recomputed (per camera)
  std::int64_t scene_pixels = 0, ego_pixels = 0;  // drawn
};

/// Reads the optional `vision:` mapping `section` of a scenario into p, strictly (unknown keys
/// are errors naming the nearest known key; bad values name the dotted key):
///   vision:
///     sensor: {noise_sigma_grey: 1, gain_flicker: 0.002, seed: 1}
///     pipe: {profile: pipe1993, smooth: 5x5, border: replicate, temporal: I0-I2,
///            gradient_shift: 2, lut_gain: 32, threshold: 8, it_floor: 3}
///     backend: fused         # scalar | simd | fused
///     ego_threshold_grey: 3
///     ego_dilate_px: 3
///     window_radius_m: 0.07  # 0: no window
///     window_half_length_m: 0.09
///     min_pixels: 6
///     render_window: true    # draw only what the PIPE counts (false: whole frames)
///     render_window_slack_px: 8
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
  /// Draw every frame whole from the next cycle on (a --video or a window shows frame()), or
  /// back to the windowed rendering of RenderVisionParams::render_window.
  void set_whole_frames(bool whole) { whole_frames_ = whole; }
  const RenderVisionTimes& times() const { return times_; }
  const RenderVisionParams& params() const { return vision_; }
  const render::Renderer& renderer() const { return *renderer_; }

 private:
  using PixelBox = render::PixelRect;
  using Rects = std::array<render::PixelRect, 2>;
  /// What was drawn of the frame of one call (slot = call mod 3), to re-draw it (the repair).
  struct Drawn {
    world::WorldState w;
    std::int64_t frame = 0;  // the sensor's frame number
    Rects scene{}, ego{};    // the rectangles drawn of the PIPE's frame and of the ego frame
  };
  /// The frame of this call drawn over what its windowed rendering needs (or whole).
  void render_scene(const world::WorldState& w, std::int64_t frame, const Rects& boxes,
                    std::size_t slot);
  /// ego_render: the train-less frames of this cycle into slot `slot`, and frame n − 2's where
  /// this cycle's window reaches beyond what it had drawn.
  void render_ego_frames(const world::WorldState& w, std::int64_t frame, std::size_t slot,
                         const Rects& boxes);
  /// Camera c's keep mask set to the search window (or all); returns the box that may keep.
  PixelBox keep_window(int c, const std::optional<TrainPrediction>& predicted);
  /// Drops from camera c's keep mask, inside box, the pixels where the ego frames change.
  void drop_ego_motion(int c, std::size_t slot, const PixelBox& box);
  /// render_window: for each camera whose measurement (frames n − 2 .. n) reads pixels that
  /// frames n − 2 or n − 1 did not draw, that measurement recomputed from frames re-drawn
  /// there; the PIPE's own result for it is replaced when it comes out (step_pipe).
  void repair_measurements(const Rects& boxes, std::size_t slot);
  /// The PIPE's step on this cycle's frames and keep masks (and the stage dump).
  std::optional<StereoCentroids> step_pipe();
  /// The rectangle to draw around a window box (whole frames when not windowing).
  render::PixelRect draw_rect(const PixelBox& box, int margin_px) const;
  bool windowing() const { return vision_.render_window && !whole_frames_ && !dump_; }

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
  core::Plane<std::int32_t> ego_tmp_;   // the horizontally smoothed difference
  core::Plane<std::uint8_t> ego_near_;  // 1 within ego_dilate_px of a hot pixel along its row
  std::vector<std::int32_t> ego_row_;   // one row's difference, its ends replicated (2 a side)
  // One row's hot pixels (smoothed difference at the threshold), kMaxEgoDilatePx zeros a side;
  // one row's vertical OR of ego_near_.
  std::vector<std::uint8_t> ego_hot_row_, ego_any_row_;
  std::array<core::Plane<std::uint8_t>, 2> keep_;
  // The rectangle of each keep mask that may hold non-zero pixels (the rest is 0): the last
  // window's box, or the whole image.
  Rects keep_nonzero_{};
  core::Ticks first_tick_ = 0;
  std::int64_t calls_ = 0;
  // Windowed rendering.
  bool whole_frames_ = false;
  int pipe_margin_px_ = 0;
  std::array<Drawn, 3> drawn_;  // slot = call mod 3
  // The repair: a backend of the PIPE's program, its three frames, the recomputed centroids
  // (slot = cycle captured mod (latency + 1), per camera; captured −1: none).
  struct Override {
    std::int64_t captured = -1;
    bool valid = false;
    std::int64_t count = 0;
    double cx_px = 0, cy_px = 0;
  };
  std::unique_ptr<pipe_emu::Backend> repair_backend_;
  std::array<core::Plane<std::uint8_t>, 3> repair_raw_, repair_digitized_, repair_smoothed_;
  pipe_emu::Histograms repair_hist_;
  std::vector<std::array<Override, 2>> overrides_;
  RenderVisionTimes times_;
};

}  // namespace trackgrasp::sim

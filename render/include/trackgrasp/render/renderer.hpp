#pragma once
// The scene through two cameras (DESIGN §5): draws a world::WorldState — table, oval track,
// locomotive, PUMA 560 with its gripper, the light's planar shadow — for the cameras of a
// core::StereoRig into 8-bit grey images, then adds the sensor's noise and gain flicker.
//
//     const world::WorldParams world = world::default_world_params();
//     const core::StereoRig rig = default_rig(world);
//     Renderer renderer(world, rig, RenderParams{});          // creates the GL context
//     core::Plane<std::uint8_t> left(256, 256), right(256, 256);
//     renderer.render_stereo(state, cycle, left.view(), right.view());
//
// Geometry contract (what the projection test pins to a quarter pixel):
//   A world point p_W lands where the camera's P = K [R | t] puts it: u = (P p)_x / (P p)_z in
//   OpenCV's convention (x right, y DOWN, the centre of the top-left pixel at (0, 0)), row v of
//   the output image is image row v (top row first). The GL clip matrix is built from K, the
//   image size and near/far alone (projection.hpp); nothing is fitted.
//   With RenderParams::distort and a camera with D ≠ 0 the image is the undistorted rendering
//   resampled (bilinear) at core::PinholeCamera::undistort_pixel(uv) for every output pixel, so
//   p_W then appears at project(p_W, uv, with_distortion = true).
// Timing contract: render_stereo() draws both cameras in one GL pass into one framebuffer
// (side by side), reads them back and applies the sensor; it allocates nothing once the arm
// and markers stop changing (the arm mesh is rebuilt only when its link poses change).
// Regions: render_stereo(..., regions) draws, reads back and gives the sensor effects to only
// the pixels of one rectangle per camera (a GL scissor; the viewport and projection stay the
// whole image's), so inside the rectangle the pixels equal the whole frame's bit for bit and
// outside it the caller's image is left as it was (tests/render/region_test.cpp; docs/render.md,
// "Regions"). With distortion a camera is always drawn whole (its pixels sample the whole
// undistorted canvas).
// Determinism: the GL image depends on the world state only; the sensor effects on
// (sensor.seed, camera, frame) only — the same inputs give byte-identical frames (sensor.hpp).
// Threads: a Renderer and its GL context belong to the thread that uses it (gl_context.hpp).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/render/gl_context.hpp"
#include "trackgrasp/render/render_params.hpp"
#include "trackgrasp/render/sensor.hpp"
#include "trackgrasp/world/arm_geometry.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::render {

/// What gets drawn. Tests switch parts off (a black scene with markers, the gripper alone).
struct SceneLayers {
  bool floor = true;  // the floor below the table (the robot's pedestal stands on it)
  bool table = true;
  bool track = true;
  bool train = true;
  bool arm = true;      // pedestal and links 1..6
  bool gripper = true;  // flange, palm and the two fingers
  bool shadows = true;  // the train's and the arm's shadow on the table and track
  /// The chessboard of Renderer::set_chessboard, when one is set.
  bool chessboard = true;
  /// Unlit and untextured: everything drawn is white (255) on black, markers and the
  /// chessboard keep their greys.
  bool flat = false;

  /// The chessboard alone on black (calibration images), optionally on the table.
  static SceneLayers chessboard_only(bool with_table = false) {
    SceneLayers l;
    l.floor = l.track = l.train = l.arm = l.gripper = l.shadows = false;
    l.table = with_table;
    return l;
  }
};

/// Where a renderer's time went, summed over its calls (steady_clock; `trackgrasp bench sim`'s
/// breakdown). `gl_s` is the draw calls and the rasterisation (up to a glFinish), `readback_s`
/// the MSAA resolve and glReadPixels, `sensor_s` the noise and flicker; `pixels` counts the
/// pixels drawn (both cameras).
struct RenderTimes {
  double gl_s = 0.0, readback_s = 0.0, sensor_s = 0.0;
  std::int64_t calls = 0, pixels = 0;
};

/// A small bright sphere at a world point, drawn unlit in `grey` (tests, overlays).
struct Marker {
  core::Vec3 p_W = core::Vec3::Zero();
  double radius_m = 0.005;
  std::uint8_t grey = 255;
};

/// A planar calibration chessboard (calibration images, tests), drawn unlit: one quad textured
/// bilinearly (no mipmaps, 16 texels a square), so each edge is a short ramp centred exactly
/// on the square boundary, perspective-correct (render/README.md, "Chessboard").
/// Its frame B is core::chessboard_points_B's: origin at inner corner 0, x along a row of
/// `inner_cols` corners, y down the `inner_rows` rows, z = x × y; the pattern faces −z (the
/// cameras look at it along +z, as cv::calibrateCamera's object frame does). Inner corner
/// (row i, column j) sits at (j·square, i·square, 0); the square whose corners are inner
/// corners 0, 1, cols, cols + 1 is dark (the order core::find_chessboard_corners returns).
/// The pattern — (cols + 1) x (rows + 1) squares — is surrounded by a light margin one square
/// wide (findChessboardCorners needs the quiet zone); the back (+z side) is mid grey.
struct Chessboard {
  core::Pose X_WB = core::Pose::Identity();
  int inner_cols = 9;  // OpenCV's patternSize.width
  int inner_rows = 6;
  double square_m = 0.025;
  std::uint8_t dark_grey = 16;  // grey levels of the squares as rendered (before the sensor)
  std::uint8_t light_grey = 224;
};

class Renderer {
 public:
  /// Creates the GL context (params.gl), the framebuffers for both cameras, the static scene
  /// (table, track, train mesh, textures). Throws core::Error("--gl", ...) when the context
  /// cannot be made and core::Error("render", field, ...) on bad parameters (image size
  /// outside 8..4096, near/far, msaa, noise).
  Renderer(const world::WorldParams& world, const core::StereoRig& rig, const RenderParams& params);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Both cameras for the world state `state` at `frame` (the sensor's frame counter, normally
  /// the vision cycle). out0/out1 must have the sizes of rig.cameras[0]/[1]; Error otherwise.
  void render_stereo(const world::WorldState& state, std::int64_t frame,
                     core::ImageView<std::uint8_t> out0, core::ImageView<std::uint8_t> out1);
  /// Both cameras, only the pixels of regions[c] of camera c (see "Regions" above): the rest of
  /// out_c is not written. An empty region skips that camera. Throws core::Error when a region
  /// is not inside its image.
  void render_stereo(const world::WorldState& state, std::int64_t frame,
                     core::ImageView<std::uint8_t> out0, core::ImageView<std::uint8_t> out1,
                     const std::array<PixelRect, 2>& regions);
  /// One camera (0 or 1).
  void render(const world::WorldState& state, int camera, std::int64_t frame,
              core::ImageView<std::uint8_t> out);

  void set_layers(const SceneLayers& layers) { layers_ = layers; }
  const SceneLayers& layers() const { return layers_; }
  /// Markers drawn from the next frame on (replaces the previous set; empty: none).
  void set_markers(std::span<const Marker> markers);
  /// The chessboard drawn from the next frame on (SceneLayers::chessboard), or none. Its mesh
  /// (board frame) and texture are rebuilt only when the pattern changes, so moving the board from
  /// frame to frame allocates nothing. Throws core::Error("render", "chessboard", ...) for fewer
  /// than 2 inner corners a side, a square that is not positive and finite, or a non-finite pose.
  void set_chessboard(const std::optional<Chessboard>& board);

  const GlInfo& gl_info() const;
  /// The time spent so far (RenderTimes), from the construction or the last reset_times().
  const RenderTimes& times() const { return times_; }
  void reset_times() { times_ = {}; }
  const core::StereoRig& rig() const { return rig_; }
  const RenderParams& params() const { return params_; }
  /// The shadow point of p_W: where the light's ray through p_W meets the table plane
  /// (what the shadow pass draws); false when p_W is not below the light.
  bool shadow_point(const core::Vec3& p_W, core::Vec3& on_table_W) const;

 private:
  struct Impl;
  /// Deletes the GL objects (the context current); the destructor, under the set-up lock.
  void release_gl();
  void draw_and_read(const world::WorldState& state, std::int64_t frame,
                     const std::array<core::ImageView<std::uint8_t>, 2>& outs,
                     const std::array<PixelRect, 2>& regions);

  world::WorldParams world_;
  core::StereoRig rig_;
  RenderParams params_;
  SceneLayers layers_;
  RenderTimes times_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trackgrasp::render

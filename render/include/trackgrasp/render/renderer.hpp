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
// Determinism: the GL image depends on the world state only; the sensor effects on
// (sensor.seed, camera, frame) only — the same inputs give byte-identical frames (sensor.hpp).
// Threads: a Renderer and its GL context belong to the thread that uses it (gl_context.hpp).
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/render/gl_context.hpp"
#include "trackgrasp/render/sensor.hpp"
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
  /// Unlit and untextured: everything drawn is white (255) on black, markers keep their grey.
  bool flat = false;
};

/// A small bright sphere at a world point, drawn unlit in `grey` (tests, overlays).
struct Marker {
  core::Vec3 p_W = core::Vec3::Zero();
  double radius_m = 0.005;
  std::uint8_t grey = 255;
};

/// How the cameras' images are made. Scenario keys in render/scenario.hpp.
struct RenderParams {
  int width = 256;  // image size for the default rig (a rig from a file carries its own)
  int height = 256;
  GlBackend gl = GlBackend::kOsmesa;
  bool distort = false;  // apply each camera's D (resample the undistorted rendering)
  // Multisampling: 0 = aliased edges (the default: it meets the 1.5 ms budget for both
  // cameras at 256²); 4 = anti-aliased edges at about 2.5x the GL time.
  int msaa_samples = 0;
  double near_m = 0.05;  // clip planes (metres along the optical axis)
  double far_m = 20.0;
  SensorParams sensor;
  /// The arm's pose for `trackgrasp render` (a fixed pose; sim drives the arm instead): joint
  /// angles and jaw opening. Default: kHoverPoseQ — tool pointing down 0.12 m above the
  /// middle of the straight nearest the robot, jaws across the track (default_rig.hpp).
  std::array<double, 6> arm_q_rad = kHoverPoseQ;
  double jaw_opening_m = 0.09;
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
  /// One camera (0 or 1).
  void render(const world::WorldState& state, int camera, std::int64_t frame,
              core::ImageView<std::uint8_t> out);

  void set_layers(const SceneLayers& layers) { layers_ = layers; }
  const SceneLayers& layers() const { return layers_; }
  /// Markers drawn from the next frame on (replaces the previous set; empty: none).
  void set_markers(std::span<const Marker> markers);

  const GlInfo& gl_info() const;
  const core::StereoRig& rig() const { return rig_; }
  const RenderParams& params() const { return params_; }
  /// The shadow point of p_W: where the light's ray through p_W meets the table plane
  /// (what the shadow pass draws); false when p_W is not below the light.
  bool shadow_point(const core::Vec3& p_W, core::Vec3& on_table_W) const;

 private:
  struct Impl;
  void draw_and_read(const world::WorldState& state, std::int64_t frame, bool cam0, bool cam1,
                     core::ImageView<std::uint8_t> out0, core::ImageView<std::uint8_t> out1);

  world::WorldParams world_;
  core::StereoRig rig_;
  RenderParams params_;
  SceneLayers layers_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trackgrasp::render

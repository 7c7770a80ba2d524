#pragma once
// `trackgrasp render` as a function: render a fixed-arm scenario for N cycles and write the
// frames (PNG per camera per cycle, or one MJPG .avi per camera), the ground truth of every
// cycle and the rig the frames were rendered with.
//
//     RenderRunRequest req{.world = w, .rig = rig, .params = p, .arm = arm, .cycles = 120,
//                          .out_dir = "frames"};
//     const RenderRunSummary s = run_render(req);
//
// Files in out_dir (created when missing), each written atomically (a temporary renamed into
// place: complete or absent):
//   cam0_000000.png, cam1_000000.png, ...   8-bit grey, one per camera per cycle (cycle 0 first)
//   cam0.avi, cam1.avi                       instead of the PNGs with `video` (MJPG, 60 fps)
//   ground_truth.csv                         cycle,t_s,train_x_m,train_y_m,train_z_m,
//                                            train_heading_rad,q1_rad,...,q6_rad
//   rig.yml                                  the cameras (core rig file)
//   rig.left.yaml, rig.right.yaml            the same as ROS camera_info, and as OpenCV's
//   rig.intrinsics.yml, rig.extrinsics.yml   stereo_calib pair (core/camera_info.hpp)
// Cycle c is simulated time c/60 s (world::world_state_at at cycles_to_ticks(c)); the sensor's
// frame counter is c. Everything is checked and the GL context created before the first file
// is written, so bad input leaves out_dir untouched.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/render/renderer.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::render {

struct RenderRunRequest {
  world::WorldParams world;
  core::StereoRig rig;
  RenderParams params;
  world::ArmState arm;      // held fixed for the whole run
  std::int64_t cycles = 1;  // ≥ 1
  int camera = -1;          // 0, 1, or −1 for both
  bool video = false;
  std::filesystem::path out_dir;
};

struct RenderRunSummary {
  std::int64_t cycles = 0;
  std::vector<std::filesystem::path> files;  // everything written, in order (frames collapsed
                                             // to their first and last when there are many)
  std::int64_t frames = 0;                   // images written (PNG files or video frames)
  GlInfo gl;
  double render_us_per_cycle = 0.0;  // wall time of render + read-back + sensor per cycle,
                                     // cycle 0 (set-up, shader warm-up) left out
};

/// Throws core::Error naming the flag or file on bad input ("--cycles", "--out", "--video").
RenderRunSummary run_render(const RenderRunRequest& request);

}  // namespace trackgrasp::render

// `trackgrasp render`: frames of the scenario's scene through its two cameras, with the ground
// truth of every cycle (render/render_run.hpp). The arm holds a fixed pose: the scenario's
// render.arm_q_rad, by default a hover pose above the track.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "cli_parse.hpp"
#include "commands.hpp"
#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/render_run.hpp"
#include "trackgrasp/render/scenario.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::apps {
namespace {

struct RenderFlags {
  std::string scenario = "default";
  std::string cycles;
  std::string out;
  std::string camera = "all";
  bool video = false;
  std::string gl;
  bool distort = false;
  std::string msaa;
};

void run(const RenderFlags& f) {
  namespace r = render;
  r::RenderRunRequest req;
  if (f.cycles.empty()) throw core::Error("--cycles", "", "expected a number of cycles, e.g. 60");
  req.cycles = parse_int(f.cycles, "--cycles");
  if (req.cycles < 1) throw core::Error("--cycles", f.cycles, "expected at least 1");
  if (f.out.empty()) throw core::Error("--out", "", "expected an output folder");
  req.out_dir = f.out;
  if (f.camera == "all")
    req.camera = -1;
  else if (f.camera == "0")
    req.camera = 0;
  else if (f.camera == "1")
    req.camera = 1;
  else
    throw core::Error("--camera", f.camera, "expected 0, 1 or all");

  if (f.scenario == "default") {
    req.world = world::default_world_params();
    req.rig = r::default_rig(req.world, req.params.width, req.params.height);
  } else {
    req.world = world::load_world_params(f.scenario);
    req.params = r::load_render_params(f.scenario);
    req.rig = r::load_rig(f.scenario, req.world, req.params);
  }
  if (!f.gl.empty()) req.params.gl = r::parse_gl_backend(f.gl, "--gl");
  if (f.distort) req.params.distort = true;
  if (!f.msaa.empty()) {
    req.params.msaa_samples = parse_int(f.msaa, "--msaa");
    if (req.params.msaa_samples < 0 || req.params.msaa_samples > 16)
      throw core::Error("--msaa", f.msaa, "expected 0..16");
  }
  req.video = f.video;
  const auto& q = req.params.arm_q_rad;
  req.arm = world::arm_state_from_links(req.world.X_WS, control::puma560_link_poses(q),
                                        req.world.gripper_length_m, q, req.params.jaw_opening_m);

  const r::RenderRunSummary s = r::run_render(req);
  std::printf("render: %lld cycles, camera %s, %dx%d, %s (%s, %s), msaa %d%s\n",
              static_cast<long long>(s.cycles), f.camera.c_str(), req.rig.cameras[0].width,
              req.rig.cameras[0].height, std::string(r::gl_backend_name(req.params.gl)).c_str(),
              s.gl.renderer.c_str(), s.gl.version.c_str(), req.params.msaa_samples,
              req.params.distort ? ", distorted" : "");
  std::printf(
      "  %.0f us per cycle to render, read back and add sensor noise (%.1fx the 1/60 s budget)\n",
      s.render_us_per_cycle,
      s.render_us_per_cycle > 0 ? (1e6 / 60.0) / s.render_us_per_cycle : 0.0);
  std::printf("  wrote %lld frame(s) into %s:", static_cast<long long>(s.frames), f.out.c_str());
  for (const auto& file : s.files) std::printf(" %s", file.filename().string().c_str());
  std::printf("\n");
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto f = std::make_shared<RenderFlags>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render the scene (table, oval track, locomotive, PUMA 560 with gripper, shadow) through\n"
      "the scenario's two cameras with OpenGL off screen: 8-bit grey frames with sensor noise\n"
      "and gain flicker, and the ground truth of every cycle (1 cycle = 1/60 s).");
  cmd->footer(
      "Examples:\n"
      "  trackgrasp render --cycles 60 --out frames\n"
      "  trackgrasp render --scenario scenarios/default.yaml --cycles 600 --out run --video\n"
      "  trackgrasp render --cycles 10 --out left --camera 0 --gl egl --distort\n"
      "Writes camN_CCCCCC.png per camera per cycle (or camN.avi with --video, MJPG at 60 fps),\n"
      "ground_truth.csv "
      "(cycle,t_s,train_x_m,train_y_m,train_z_m,train_heading_rad,q1_rad..q6_rad)\n"
      "and rig.yml with, beside it, rig.left.yaml / rig.right.yaml (ROS camera_info) and\n"
      "rig.intrinsics.yml / rig.extrinsics.yml (OpenCV's stereo_calib), each atomically.\n"
      "The arm holds the scenario's render.arm_q_rad (default: a hover pose above the track).");
  cmd->add_option("--scenario", f->scenario,
                  "Scenario YAML (world:, render:, cameras: sections), or 'default'")
      ->capture_default_str();
  cmd->add_option("--cycles", f->cycles, "Number of cycles to render (required), from t = 0");
  cmd->add_option("--out", f->out, "Output folder (required; created when missing)");
  cmd->add_option("--camera", f->camera, "0, 1 or all")->capture_default_str();
  cmd->add_flag("--video", f->video, "One MJPG .avi per camera instead of PNG frames");
  cmd->add_option("--gl", f->gl, "GL backend: osmesa or egl (default: the scenario's, osmesa)");
  cmd->add_flag("--distort", f->distort, "Apply each camera's distortion D to the frames");
  cmd->add_option("--msaa", f->msaa, "Multisample count, 0 (default: the scenario's) .. 16");
  cmd->callback([f] { run(*f); });
}

}  // namespace trackgrasp::apps

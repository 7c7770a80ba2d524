// `trackgrasp arm`: the arm side of the loop with perfect vision (sim/arm_run.hpp).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_parse.hpp"
#include "commands.hpp"
#include "trackgrasp/control/control_config.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::apps {
namespace {

struct ArmFlags {
  std::string out, scenario;
  double duration_s = 15.0;
  double noise_m = 0.0;
  std::uint64_t seed = 1;
  std::string vision = "perfect", filter = "best";
  double pixel_noise_px = 0.5;
  std::vector<std::string> params;
};

void run(const ArmFlags& f) {
  sim::ArmRunConfig c;
  if (!f.scenario.empty()) {
    c.world = world::load_world_params(f.scenario);
    c.control = control::load_control_params(f.scenario);
  }
  c.duration_s = f.duration_s;
  c.host_noise_m = f.noise_m;
  c.seed = f.seed;
  if (f.vision == "model") {
    c.vision = sim::HostVision::kModel;
  } else if (f.vision != "perfect") {
    throw core::Error("--vision", f.vision, "perfect or model");
  }
  c.filter = f.filter;
  c.filter_params = parse_filter_params(f.params);
  c.pixel_noise_px = f.pixel_noise_px;
  c.validate();  // before any output
  const sim::ArmRunResult r = sim::run_arm(c);
  const auto pngs = sim::write_arm_run(r, f.out);
  std::fputs(sim::run_report(r, c.duration_s).c_str(), stdout);
  std::printf("wrote %s\n", f.out.c_str());
  if (pngs.empty())
    std::fprintf(stderr, "arm: gnuplot not found or failed: scripts written, PNGs not\n");
  else
    std::printf("plots: arc_length.png, setpoints_xyz.png, track_xy.png\n");
}

}  // namespace

void add_arm_command(CLI::App& app) {
  auto f = std::make_shared<ArmFlags>();
  CLI::App* cmd = app.add_subcommand(
      "arm",
      "The arm side of the loop with perfect vision: the train's true position, delayed by\n"
      "the vision latency, over the serial link to the trajectory generator (grasp schema,\n"
      "transform equation, IK), the joint servos and the gripper.");
  cmd->footer(
      "Outputs: timeseries.csv (one row per vision cycle), transitions.csv, summary.json in "
      "--out.\n"
      "Examples:\n"
      "  trackgrasp arm --out arm/\n"
      "  trackgrasp arm --scenario scenarios/default.yaml --noise 0.002 --seed 3 --out arm/\n"
      "  trackgrasp arm --vision model --filter best --pixel-noise 0.5 --duration 30 --out arm/");
  cmd->add_option("--out", f->out, "Output directory (created if absent)")->required();
  cmd->add_option("--scenario", f->scenario, "Scenario YAML (world: and control: sections)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--duration", f->duration_s, "Simulated seconds")->capture_default_str();
  cmd->add_option("--noise", f->noise_m, "σ (m) per axis on the host's predictions")
      ->capture_default_str();
  cmd->add_option("--seed", f->seed, "Seed of the noise")->capture_default_str();
  cmd->add_option("--vision", f->vision,
                  "perfect: the truth after the latency; model: projected into the default rig "
                  "with pixel noise, triangulated and filtered")
      ->capture_default_str();
  cmd->add_option("--filter", f->filter, "--vision model: the host's tracking filter")
      ->capture_default_str();
  cmd->add_option("--param", f->params, "--vision model: filter parameter NAME=VALUE");
  cmd->add_option("--pixel-noise", f->pixel_noise_px, "--vision model: σ per image axis, px")
      ->capture_default_str();
  cmd->callback([f] { run(*f); });
}

}  // namespace trackgrasp::apps

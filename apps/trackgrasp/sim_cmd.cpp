// `trackgrasp sim`: the closed loop on a scenario (sim/scenario.hpp, sim/arm_run.hpp).
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_parse.hpp"
#include "commands.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::apps {
namespace {

struct SimFlags {
  std::string scenario = "default", out;
  std::vector<std::string> params, sets;
  bool video = false, view = false, snapshots = false;
  std::string dump, dump_cycles = "30:32";
  std::string record;
  int record_images_every = 6;
};

void run(const SimFlags& f) {
  sim::SimScenario s =
      sim::load_sim_scenario(f.scenario, with_parameter_sets(f.params, f.sets));  // validates all
  if (f.video) {
    std::error_code ec;
    std::filesystem::create_directories(f.out, ec);
    if (ec) throw core::Error(f.out, "--out", "a directory that can be created");
    s.run.video_path = std::filesystem::path(f.out) / "video.avi";
  }
  s.run.view = f.view;
  s.run.record_path = f.record;
  s.run.record_images_every = f.record_images_every;
  if (f.record_images_every < 1 || f.record_images_every > 3600)
    throw core::Error("--record-images-every", std::to_string(f.record_images_every),
                      "an integer in [1, 3600] vision cycles");
  if (f.snapshots) {
    std::error_code ec;
    std::filesystem::create_directories(f.out, ec);
    if (ec) throw core::Error(f.out, "--out", "a directory that can be created");
    s.run.snapshot_dir = f.out;
  }
  if (!f.dump.empty()) {
    if (s.run.vision != sim::HostVision::kRender)
      throw core::Error("--dump", f.dump,
                        "the render mode (--set mode=render): only it has a PIPE");
    const Range r = parse_range(f.dump_cycles, "--dump-cycles");
    s.run.dump_dir = f.dump;
    s.run.dump_first_cycle = r.first;
    s.run.dump_last_cycle = r.last;
  }
  const sim::ArmRunResult r = sim::run_arm(s.run);
  const sim::RunProvenance provenance = sim::provenance_of(s);
  const auto pngs = sim::write_arm_run(r, f.out, &provenance);
  {
    core::AtomicFile out(std::filesystem::path(f.out) / "scenario_resolved.yaml");
    out.stream() << "# " << s.source << (s.overrides.empty() ? "" : " with --set");
    for (const auto& o : s.overrides) out.stream() << ' ' << o;
    out.stream() << "\n" << s.resolved_yaml;
    out.commit();
  }
  {
    // Wall-clock figures apart from summary.json, which is bit-identical for a scenario and seed.
    nlohmann::ordered_json j;
    j["sim_s"] = s.run.duration_s;
    j["sim_over_wall"] = r.summary.sim_over_wall;
    core::AtomicFile out(std::filesystem::path(f.out) / "timing.json");
    out.stream() << j.dump(2) << '\n';
    out.commit();
  }
  std::printf("sim: %s, mode %s, filter %s, seed %llu\n", f.scenario.c_str(),
              std::string(sim::to_string(s.run.vision)).c_str(), s.run.filter.c_str(),
              static_cast<unsigned long long>(s.run.seed));
  std::fputs(sim::run_report(r, s.run.duration_s).c_str(), stdout);
  std::printf("wrote %s (summary.json, timeseries.csv, transitions.csv, timing.json)\n",
              f.out.c_str());
  if (!f.record.empty())
    std::printf("recorded %s (MCAP, Foxglove schemas: docs/interop.md)\n", f.record.c_str());
  if (r.summary.dumped_cycles > 0)
    std::printf("dumped the PIPE stages of %lld measurement(s) into %s\n",
                static_cast<long long>(r.summary.dumped_cycles), f.dump.c_str());
  if (pngs.empty())
    std::fprintf(stderr, "sim: gnuplot not found or failed: scripts written, PNGs not\n");
  else
    std::printf("plots: arc_length.png, setpoints_xyz.png, track_xy.png\n");
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto f = std::make_shared<SimFlags>();
  CLI::App* cmd = app.add_subcommand(
      "sim",
      "The closed loop of the 1993 experiment: vision (a camera model with noise and the\n"
      "PIPE's latency) -> triangulation -> tracking filter -> serial link -> trajectory\n"
      "generator (grasp schema, transform equation, IK) -> joint servos -> gripper, with the\n"
      "grasp contact model. The default scenario is the paper's (scenarios/default.yaml).");
  cmd->footer(
      "Outputs in --out: summary.json (success, failure reason, time to stable tracking,\n"
      "closure time, displacement during TRACK and at closure, jaw error, lifted, packets),\n"
      "timeseries.csv (one row per vision cycle), transitions.csv, timing.json,\n"
      "scenario_resolved.yaml and, with gnuplot, arc_length.png, setpoints_xyz.png, track_xy.png.\n"
      "--record FILE writes the run as an MCAP file with Foxglove's schemas (JSON): both\n"
      "cameras' images with the centroids, prediction and set point as annotations, the 3-D\n"
      "scene, the frames (/tf), the schema state and the key series (docs/interop.md).\n"
      "Examples:\n"
      "  trackgrasp sim --out run/\n"
      "  trackgrasp sim --scenario scenarios/speed_30.yaml --out run30/\n"
      "  trackgrasp sim --set speed=0.1 --set filter=paper --set seed=7 --out run/\n"
      "  trackgrasp sim --set control.link.drop_probability=0.2 --out lossy/\n"
      "  trackgrasp sim --params scenarios/params/first_sight.yaml --out first/\n"
      "  trackgrasp sim --video --set duration=12 --out run/\n"
      "  trackgrasp sim --record run.mcap --out run/      # open run.mcap in Foxglove\n"
      "  xvfb-run -a trackgrasp sim --view --out run/");
  cmd->add_option("--out", f->out, "Output directory (created if absent)")->required();
  cmd->add_option("--scenario", f->scenario,
                  "Scenario YAML, or a built-in one: 'default' (scenarios/default.yaml) or "
                  "'render' (scenarios/render.yaml)")
      ->capture_default_str();
  cmd->add_option("--params", f->params,
                  "A named parameter set (scenarios/params/*.yaml): the file's keys override the "
                  "scenario's, before any --set (docs/sim.md, \"Parameter sets\")");
  cmd->add_option("--set", f->sets,
                  "Override KEY=VALUE: a dotted key (world.train.s0_m=0.3) or speed=, filter=, "
                  "mode=, seed=, duration=, pixel_noise=");
  cmd->add_flag("--video", f->video,
                "Also write video.avi: both camera views (rendered) with the centroids, the "
                "prediction, the set point and the schema state drawn on them");
  cmd->add_flag("--snapshots", f->snapshots,
                "Also write snapshot_NN_STATE.png: both camera views with the overlays at the "
                "first vision cycle of every schema state (the paper's Figs. 4 and 19)");
  cmd->add_flag("--view", f->view,
                "A live window (OpenCV highgui): both views and the XY plot, refreshed every "
                "500 ms of sim time; needs a display (xvfb-run -a works)");
  cmd->add_option("--record", f->record,
                  "Also write the run as an MCAP recording (zstd chunks, indexed) with Foxglove's "
                  "schemas in JSON, to this file; open it in Foxglove and scrub the run");
  cmd->add_option("--record-images-every", f->record_images_every,
                  "--record: both cameras' images (and their annotations) every N vision cycles "
                  "(1: 60 Hz; every other topic is recorded every cycle)")
      ->capture_default_str();
  cmd->add_option("--dump", f->dump,
                  "Render mode: PIPE stage dumps (docs/stage_dumps.md) into this folder");
  cmd->add_option("--dump-cycles", f->dump_cycles,
                  "A:B: the measurements whose oldest frame was captured at cycles A..B")
      ->capture_default_str();
  cmd->callback([f] { run(*f); });
}

}  // namespace trackgrasp::apps

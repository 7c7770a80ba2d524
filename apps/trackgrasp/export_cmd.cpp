// `trackgrasp export urdf`: the scenario's robot in a format robotics tools open (issue 25).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/sim/scenario.hpp"
#include "trackgrasp/sim/urdf_export.hpp"

namespace trackgrasp::apps {
namespace {

struct ExportFlags {
  std::string scenario = "default", out;
  std::vector<std::string> sets;
};

void run_urdf(const ExportFlags& f) {
  const sim::SimScenario s = sim::load_sim_scenario(f.scenario, f.sets);  // validates all
  const std::string xml = sim::puma560_urdf(s.run.world.X_WS, s.run.world.gripper_length_m,
                                            s.run.control.gripper.open_width_m);
  core::write_file_atomically(f.out, std::vector<std::uint8_t>(xml.begin(), xml.end()));
  std::printf(
      "export urdf: the PUMA 560 and its gripper (world, base_link, link_1..6, flange, "
      "tool, fingers), wrote %s\n",
      f.out.c_str());
}

}  // namespace

void add_export_command(CLI::App& app) {
  CLI::App* ex = app.add_subcommand(
      "export", "The scenario's robot in formats robotics tools open; see `export urdf --help`");
  ex->require_subcommand(1);
  auto f = std::make_shared<ExportFlags>();
  CLI::App* urdf = ex->add_subcommand(
      "urdf",
      "The PUMA 560 with its gripper as URDF: the DH chain as revolute joints with their limits\n"
      "(world -> base_link at the scenario's world.X_WS -> link_1..6 -> flange (T6) -> tool at\n"
      "world.gripper_length_m), the links as the renderer draws them (cylinders, drums, palm,\n"
      "fingers on prismatic joints up to half of control.gripper.open_width_m).");
  urdf->footer(
      "base_link -> flange is `trackgrasp kin fk`'s X_ST6; KDL reads the file (tests/interop).\n"
      "Examples:\n"
      "  trackgrasp export urdf --out puma560.urdf\n"
      "  trackgrasp export urdf --scenario scenarios/render.yaml --out puma560.urdf");
  urdf->add_option("--scenario", f->scenario,
                   "Scenario YAML, or a built-in one: 'default' (scenarios/default.yaml) or "
                   "'render' (scenarios/render.yaml)")
      ->capture_default_str();
  urdf->add_option("--set", f->sets, "Override KEY=VALUE, as for `trackgrasp sim`");
  urdf->add_option("--out", f->out, "URDF file to write (atomically)")->required();
  urdf->callback([f] { run_urdf(*f); });
}

}  // namespace trackgrasp::apps

// `trackgrasp kin fk|ik`: PUMA 560 forward and inverse kinematics over CSV files.
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "trackgrasp/control/kin_csv.hpp"

namespace trackgrasp::apps {
namespace {

struct KinFlags {
  std::string in, seeds, out;
};

void run_ik(const KinFlags& f) {
  const auto choices = control::run_kin_ik(f.in, f.seeds, f.out);
  std::map<std::string_view, int> per_status;
  for (const auto& c : choices) ++per_status[control::to_string(c.status)];
  std::string counts;
  for (const auto& [name, n] : per_status) {
    if (!counts.empty()) counts += ", ";
    counts.append(name).append(" ").append(std::to_string(n));
  }
  std::printf("kin ik: %zu rows (%s), wrote %s\n", choices.size(),
              counts.empty() ? "none" : counts.c_str(), f.out.c_str());
}

}  // namespace

void add_kin_command(CLI::App& app) {
  CLI::App* kin = app.add_subcommand(
      "kin", "PUMA 560 kinematics over CSV files (DESIGN §7); see `trackgrasp kin fk --help`");
  kin->require_subcommand(1);

  auto ff = std::make_shared<KinFlags>();
  CLI::App* fk = kin->add_subcommand(
      "fk", "Forward kinematics: joint angles to X_ST6 (the wrist centre in the shoulder frame).");
  fk->footer(
      "Input:  q1,q2,q3,q4,q5,q6 (rad)\n"
      "Output: r11,r12,r13,px,r21,r22,r23,py,r31,r32,r33,pz (metres, base at the shoulder, no "
      "tool)\n"
      "Example:\n"
      "  trackgrasp kin fk --in q.csv --out poses.csv");
  fk->add_option("--in", ff->in, "Joint CSV")->required();
  fk->add_option("--out", ff->out, "Pose CSV (written atomically)")->required();
  fk->callback([ff] {
    const std::size_t n = control::run_kin_fk(ff->in, ff->out);
    std::printf("kin fk: %zu rows, wrote %s\n", n, ff->out.c_str());
  });

  auto fi = std::make_shared<KinFlags>();
  CLI::App* ik = kin->add_subcommand(
      "ik",
      "Inverse kinematics: for each pose row the solution within the joint limits nearest the\n"
      "seed row (all up to 8 closed-form solutions are tried), how many solutions the pose has\n"
      "and why, when there is none (docs/control.md).");
  ik->footer(
      "Input:  poses r11,r12,r13,px,r21,r22,r23,py,r31,r32,r33,pz (X_ST6, metres); seeds\n"
      "        q1,q2,q3,q4,q5,q6 (rad), one row per pose row (e.g. the current joints)\n"
      "Output: q1,q2,q3,q4,q5,q6,n_solutions,status — status ok, singular_wrist,\n"
      "        singular_shoulder, singular_elbow, out_of_reach_inside_shoulder_cylinder,\n"
      "        out_of_reach_beyond_stretched_arm, out_of_reach_folded_arm or\n"
      "        no_solution_within_limits (then q is the seed: the arm would hold)\n"
      "Example:\n"
      "  trackgrasp kin ik --in poses.csv --seeds seeds.csv --out q.csv");
  ik->add_option("--in", fi->in, "Pose CSV")->required();
  ik->add_option("--seeds", fi->seeds, "Seed joint CSV, as many rows as --in")->required();
  ik->add_option("--out", fi->out, "Joint CSV with n_solutions and status (written atomically)")
      ->required();
  ik->callback([fi] { run_ik(*fi); });
}

}  // namespace trackgrasp::apps

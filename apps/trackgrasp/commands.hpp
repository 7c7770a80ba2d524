#pragma once
// Each subcommand lives in its own file and registers itself on the top-level app here.
#include <CLI/CLI.hpp>

namespace trackgrasp::apps {

void add_pipe_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);
void add_filter_command(CLI::App& app);
void add_kin_command(CLI::App& app);
void add_filter_eval_command(CLI::App& app);
void add_arm_command(CLI::App& app);
void add_sim_command(CLI::App& app);
void add_sweep_commands(CLI::App& app);
void add_export_command(CLI::App& app);

}  // namespace trackgrasp::apps
